"""`frictiondamper analyse`: the command-line wiring of offline analysis (what the pipeline finds is tested with it)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from frictiondamper_ros.bag.reader import BagReader
from frictiondamper_ros.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
QUIET, SQUEAL = ROOT / "bags" / "rolling_no_squeal", ROOT / "bags" / "curve_squeal"


def run_cli(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    """``frictiondamper analyse ARGS`` as its own process (the entry point, start-up and exit status included)."""
    return subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", "analyse", *args],
                          capture_output=True, text=True, timeout=timeout)


class Done:
    """``frictiondamper analyse ARGS`` in this process (a second each, not a Python start-up): status and output."""

    def __init__(self, capsys, *args: str) -> None:
        capsys.readouterr()
        try:
            self.returncode = main(["analyse", *args])
        except SystemExit as error:  # argparse's usage errors
            self.returncode = error.code
        self.stdout, self.stderr = capsys.readouterr()


def test_outputs_csv_and_summary(tmp_path, capsys):
    out, table = tmp_path / "out", tmp_path / "summary.csv"
    done = run_cli(str(QUIET), "-o", str(out), "--csv", str(table))
    assert done.returncode == 0, done.stderr
    assert "windows: " in done.stdout and "no squeal detected" in done.stdout
    assert (out / "metadata.yaml").is_file() and table.read_text().startswith("stamp [s],")
    assert Done(capsys, str(QUIET), "-o", str(out)).returncode == 2  # the output bag exists: bad input, as for record
    assert Done(capsys, str(QUIET), "-o", str(out), "--overwrite").returncode == 0


def test_the_same_outputs_as_the_library(tmp_path, capsys):
    # The command is a thin wrapper: the bytes it writes are analyse_recording's.
    from frictiondamper_ros.analysis import analyse_recording

    analyse_recording(SQUEAL, output=tmp_path / "library")
    assert Done(capsys, str(SQUEAL), "-o", str(tmp_path / "cli"), "-q").returncode == 0

    def messages(bag: Path) -> list[tuple[str, int, int, bytes]]:
        return [(m.topic, m.log_time_ns, m.publish_time_ns, bytes(m.data))
                for m in BagReader(bag).messages(deserialize=False)]

    assert messages(tmp_path / "library") == messages(tmp_path / "cli")


def test_several_recordings_and_json(capsys):
    done = Done(capsys, str(QUIET), str(SQUEAL), "--json")
    assert done.returncode == 0, done.stderr
    summaries = json.loads(done.stdout)
    assert [Path(s["bag"]).name for s in summaries] == ["rolling_no_squeal", "curve_squeal"]
    assert summaries[0]["intervals"] == [] and summaries[0]["squeal"] == 0
    (interval,) = summaries[1]["intervals"]
    # Bag-relative seconds, SI units (the ground truth is 1.5 s .. 4.72 s at 3215-3240 Hz, see README).
    assert 1.0 < interval["start"] < interval["end"] < 5.5
    assert 3200 < interval["frequency"] < 3260 and interval["power"] > 0 and interval["regime"]
    text = Done(capsys, str(QUIET), str(SQUEAL))
    assert text.returncode == 0 and f"{QUIET}:" in text.stdout and f"{SQUEAL}:" in text.stdout


def test_bad_use(capsys, tmp_path):
    never = tmp_path / "never.csv"
    assert Done(capsys, str(QUIET), str(SQUEAL), "--csv", str(never)).returncode == 2  # one CSV, one recording
    assert not never.exists()
    assert Done(capsys, str(QUIET), "--force").returncode == 2  # fleet options need -o OUT
    assert Done(capsys, str(ROOT / "bags" / "nope")).returncode == 2  # a missing path: bad input, in every command
    assert Done(capsys).returncode == 2  # argparse: BAG is required


def _one_line(done) -> str:
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    return lines[0]


def test_an_output_that_cannot_be_written_is_one_line(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    under_a_file = blocker / "out"
    done = Done(capsys, str(QUIET), "-o", str(under_a_file))  # one recording
    assert done.returncode == 2 and str(under_a_file) in _one_line(done)
    done = Done(capsys, str(QUIET), "--csv", str(under_a_file / "summary.csv"))
    assert done.returncode == 2 and str(under_a_file) in _one_line(done)
    # Several recordings: a fleet run, refused before any cluster starts.
    done = Done(capsys, str(QUIET), str(SQUEAL), "-o", str(under_a_file), "-q")
    assert done.returncode == 2 and str(under_a_file) in _one_line(done)


def test_the_closed_loop_recording_on_its_own_parameters_tells_its_story():
    # bags/closed_loop is a 25.6 kHz recording (the defaults are 51.2 kHz): no --config needed, and what the node
    # logged once at INFO (squeal detected, command raised, squeal suppressed) is told offline too.
    done = run_cli(str(ROOT / "bags" / "closed_loop"))
    assert done.returncode == 0, done.stderr
    assert " 0 rejected" in done.stdout, done.stdout
    told = [line.split(": ", 1)[1].split(":")[0].split(" after")[0].split(" (")[0]
            for line in done.stderr.splitlines() if line.startswith("[INFO]")]
    assert told == ["squeal detected", "normal-force control enabled", "normal-force command raised",
                    "squeal suppressed"], done.stderr
