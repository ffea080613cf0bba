"""What the command line tells the user is true (issue 25): nothing analysable is not "no squeal", salvage is
always said, two modes are two modes, existing outputs are kept, one clock for one run, one status for a missing
path. Each test reproduces a defect of the commands as they were."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from mcap.reader import make_reader

from frictiondamper_ros.bag.reader import BagReader
from frictiondamper_ros.bag.writer import BagWriter
from frictiondamper_ros.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
BAGS = ROOT / "bags"
CONFIG = ROOT / "config" / "squeal_monitor.yaml"


def run_cli(*args: str, timeout: float = 180.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout)


def config_at(path: Path, sample_rate: float) -> Path:
    """The bundled parameter file with another sample_rate [Hz]."""
    text = CONFIG.read_text()
    changed = re.sub(r"(?m)^(\s*sample_rate:\s*)[0-9.]+", rf"\g<1>{sample_rate}", text, count=1)
    assert changed != text
    path.write_text(changed)
    return path


def unstamped(source: Path, path: Path) -> Path:
    """``source``'s /vibration with every chunk's publish (source) time 0, as a broken driver records it."""
    writer = BagWriter(path)
    writer.add_topic("/vibration", "std_msgs/msg/Float32MultiArray")
    for item in BagReader(source).messages(topics=["/vibration"], deserialize=False):
        writer.write("/vibration", bytes(item.data), item.log_time_ns, 0)
    writer.close()
    return path


def damaged_copy(source: Path, path: Path, chunk: int = 1) -> Path:
    """A copy of ``source`` with one bit flipped in the compressed records of its chunk ``chunk``."""
    shutil.copytree(source, path)
    (mcap,) = path.glob("*.mcap")
    with open(mcap, "rb") as stream:
        index = make_reader(stream).get_summary().chunk_indexes[chunk]
    data = bytearray(mcap.read_bytes())
    data[index.chunk_start_offset + index.chunk_length - 20] ^= 0x10
    mcap.write_bytes(bytes(data))
    return path


# -- 25.1: nothing analysable is not "no squeal" -----------------------------------------------------------------

def test_a_recording_at_another_rate_is_nothing_analysed_not_no_squeal(tmp_path, capsys):
    # bags/closed_loop is a 25.6 kHz recording; the bundled parameter file says 51.2 kHz.
    status = main(["analyse", str(BAGS / "closed_loop"), "--config", str(CONFIG)])
    out, err = capsys.readouterr()
    assert status == 1
    assert "no squeal detected" not in out
    assert "NOTHING ANALYSED" in out and "sample_rate" in err and "does the recording's rate match" in err
    # The same for curve_squeal (51.2 kHz) analysed at half its rate.
    status = main(["analyse", str(BAGS / "curve_squeal"), "--config", str(config_at(tmp_path / "half.yaml", 25600.0)),
                   "--json"])
    (summary,) = json.loads(capsys.readouterr().out)
    assert status == 1 and summary["unanalysable"] and summary["squeal"] == summary["quiet"] == 0
    assert "sample_rate = 25600 Hz" in summary["verdict"]


def test_chunks_without_time_stamps_are_nothing_analysed(tmp_path, capsys):
    bag = unstamped(BAGS / "rolling_no_squeal", tmp_path / "unstamped")
    assert main(["analyse", str(bag)]) == 1
    out, err = capsys.readouterr()
    assert "no squeal detected" not in out and "chunks rejected for: chunk has no time stamp" in err


def test_most_windows_rejected_is_a_warning():
    from frictiondamper_ros.analysis.diagnostics import DiagnosticRecord, summarise

    def window(level: int, message: str) -> DiagnosticRecord:
        return DiagnosticRecord(0, level, message, {"kind": "window", "squeal": "false"})

    records = [window(0, "no squeal"), *(window(2, f"chunk time is +{d}.0 ms off the timeline") for d in (40, 60))]
    summary = summarise(records)
    assert not summary.unanalysable
    assert summary.verdict() == ("WARN: 2 of 3 windows rejected; most: all 2 windows rejected for: chunk time is "
                                 "+40.0 ms off the timeline")
    assert summary.format().splitlines()[1] == summary.verdict()
    assert summarise(records[:1]).verdict() is None
    assert "none completed a window" in summarise([]).verdict()  # too short for one window: said, too


# -- 25.1 and 25.2 in a fleet: unanalysable and partial recordings are counted -------------------------------------

@pytest.mark.slow
def test_a_fleet_says_unanalysable_and_partial_and_report_counts_them(tmp_path):
    pytest.importorskip("distributed")
    pytest.importorskip("pyarrow")
    quiet = BAGS / "rolling_no_squeal"
    stampless = unstamped(quiet, tmp_path / "stampless")
    damaged = damaged_copy(BAGS / "curve_squeal", tmp_path / "damaged")
    out = tmp_path / "results"
    done = run_cli("analyse", quiet, stampless, damaged, "-o", out, "--recover", "--workers", "1", "-q")
    assert done.returncode == 1, done.stderr  # an unanalysable recording is not a success
    from frictiondamper_ros.analysis.results import read_results

    rows = {row["recording"]: row for row in read_results(out).rows()}
    by_path = {Path(row["path"]).name: row for row in rows.values()}
    assert by_path["rolling_no_squeal"]["status"] == "analysed" and not by_path["rolling_no_squeal"]["partial"]
    assert by_path["stampless"]["status"] == "unanalysable" and by_path["stampless"]["squeal_fraction"] is None
    assert "no time stamp" in by_path["stampless"]["error"]
    assert by_path["damaged"]["status"] == "analysed" and by_path["damaged"]["partial"] is True
    assert "lost" in by_path["damaged"]["salvage"]
    assert "stampless: unanalysable" in done.stderr and "damaged: PARTIAL" in done.stderr
    report = run_cli("report", out, "--csv-only")
    assert report.returncode == 0, report.stderr
    assert "3 recordings: 1 with squeal, 1 partial, 1 unanalysable, 0 failed" in report.stdout
    failures = (out / "report" / "fleet_failures.csv").read_text()
    assert "unanalysable" in failures and "stampless" in failures


def test_a_recover_that_salvages_nothing_says_so(tmp_path):
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(next((BAGS / "curve_squeal").glob("*.mcap")).read_bytes()[:3000])  # before any chunk ends
    done = run_cli("analyse", cut, "--recover")
    assert done.returncode == 1, done.stderr
    assert "nothing salvageable" in done.stderr and "no topics" not in done.stderr


# -- 25.3: two modes are two modes ---------------------------------------------------------------------------------

def test_two_modes_are_reported_each_over_its_own_windows(capsys):
    assert main(["analyse", str(BAGS / "two_modes_drift"), "--json"]) == 0
    (summary,) = json.loads(capsys.readouterr().out)
    (interval,) = summary["intervals"]
    modes = interval["modes"]
    assert len(modes) == 2 and sum(m["windows"] for m in modes) == interval["windows"]
    # Ground truth (bags/README.md): mode (0,4) 2140 -> 2105 Hz, mode (0,7) 4870 -> 4905 Hz. Each mode's median
    # lies within its drift (plus the estimator's few Hz), never between the two.
    low, high = sorted(modes, key=lambda m: m["frequency"])
    assert 2100 <= low["frequency"] <= 2145 and 4865 <= high["frequency"] <= 4910
    assert low["displacement_amplitude"] > high["displacement_amplitude"]  # same acceleration, lower frequency
    assert interval["frequency"] in (low["frequency"], high["frequency"])  # the interval's numbers: its main mode
    text = run_cli("analyse", BAGS / "two_modes_drift").stdout
    assert "2 modes:" in text and re.search(r"mode 1 \(\d+ windows\): +21\d\d\.\d Hz", text), text


# -- 25.4: existing outputs are kept ------------------------------------------------------------------------------

def test_existing_outputs_are_kept_without_overwrite(tmp_path, capsys):
    quiet = str(BAGS / "rolling_no_squeal")
    folder = tmp_path / "folder"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    assert main(["analyse", quiet, "-o", str(folder), "-q"]) == 2
    assert "exists and is not a bag (--overwrite" in capsys.readouterr().err
    assert sorted(p.name for p in folder.iterdir()) == ["notes.txt"]
    table = tmp_path / "table.csv"
    table.write_text("mine")
    assert main(["analyse", quiet, "--csv", str(table), "-q"]) == 2
    assert table.read_text() == "mine" and "--overwrite" in capsys.readouterr().err
    assert main(["analyse", quiet, "--csv", str(table), "-q", "--overwrite"]) == 0
    assert table.read_text().startswith("stamp [s],")
    # report onto existing files
    out = tmp_path / "out"
    assert main(["analyse", str(BAGS / "curve_squeal"), "-o", str(out), "-q"]) == 0
    charts = tmp_path / "charts"
    charts.mkdir()
    (charts / "report_windows.csv").write_text("mine")
    assert main(["report", str(out), "--out", str(charts), "--csv-only"]) == 2
    assert (charts / "report_windows.csv").read_text() == "mine"
    capsys.readouterr()
    assert main(["report", str(out), "--out", str(charts), "--csv-only", "--overwrite"]) == 0


def test_curves_keep_existing_files(tmp_path, capsys):
    (tmp_path / "fig5.csv").write_text("mine")
    assert main(["curves", "--figure", "5", "--coarse", "--csv-only", "--out", str(tmp_path)]) == 2
    assert (tmp_path / "fig5.csv").read_text() == "mine" and "--overwrite" in capsys.readouterr().err


def test_every_writing_command_has_overwrite():
    from frictiondamper_ros.cli.main import build_parser

    parser = build_parser()
    (commands,) = [action for action in parser._actions if action.dest == "command"]
    writing = ("simulate", "record", "analyse", "curves", "report", "demo")
    missing = [name for name in writing
               if "--overwrite" not in commands.choices[name].format_help()]
    assert missing == []


@pytest.mark.ros
def test_demo_keeps_an_existing_output(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["demo", "-o", str(tmp_path)]) == 2  # before any node starts
    assert "exists (--overwrite" in capsys.readouterr().err and (tmp_path / "notes.txt").read_text() == "mine"


def test_temporary_names_never_show(tmp_path):
    done = run_cli("analyse", BAGS / "rolling_no_squeal", "--csv", tmp_path / "no_such_dir" / "nope.csv")
    assert done.returncode == 2 and ".partial" not in done.stderr and "nope.csv" in done.stderr


# -- 25.5: one line, the flags, one status for a missing path ------------------------------------------------------

@pytest.mark.parametrize("command", [
    ["analyse", "{missing}"], ["info", "{missing}"], ["report", "{missing}", "--out", "{tmp}/r"],
    pytest.param(["play", "{missing}"], marks=pytest.mark.ros),  # without ROS, play says it needs ROS first
    ["simulate", "{missing}", "-o", "{tmp}/s"], ["analyse", "{bag}", "--config", "{missing}"],
    ["evaluate", "--config", "{missing}", "--frequency", "2000", "--displacement-amplitude", "1e-6"],
])
def test_a_missing_path_is_status_2_in_one_line(command, tmp_path, capsys):
    arguments = [a.format(missing=tmp_path / "missing", tmp=tmp_path, bag=BAGS / "rolling_no_squeal")
                 for a in command]
    assert main(arguments) == 2
    lines = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(lines) == 1 and "missing" in lines[0] and "Error:" not in lines[0], lines


def test_a_fleet_failure_names_no_exception_type_and_the_flag(tmp_path):
    pytest.importorskip("distributed")
    from frictiondamper_ros.analysis.fleet import failure_text
    from frictiondamper_ros.bag.reader import BagError

    damaged = damaged_copy(BAGS / "curve_squeal", tmp_path / "damaged")
    with pytest.raises(BagError) as caught:
        list(BagReader(damaged).messages(deserialize=False))
    text = failure_text(caught.value)
    assert not text.startswith("BagError") and "recover" in text


# -- 25.7: one clock for one run ----------------------------------------------------------------------------------

def test_analyse_and_report_give_the_same_times(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["analyse", str(BAGS / "curve_squeal"), "-o", str(out)]) == 0
    analysed = [line for line in capsys.readouterr().out.splitlines() if line.startswith("squeal ")]
    assert main(["report", str(out), "--out", str(tmp_path / "charts"), "--csv-only"]) == 0
    text = capsys.readouterr().out
    reported = [line for line in text.splitlines() if line.startswith("squeal ")]
    assert analysed and reported == analysed and "times from the recording's start" in text
    # The charts' axis is on the same clock: the recording's start, which the output bag names.
    from frictiondamper_ros.analysis import read_diagnostics
    from frictiondamper_ros.analysis.diagnostics import recording_start

    origin = BagReader(BAGS / "curve_squeal").start_time_ns
    assert recording_start(out) == origin
    first_window = next(r for r in read_diagnostics(out) if r.values.get("kind") == "window")
    chart = (tmp_path / "charts" / "report_timeseries.csv").read_text().splitlines()
    assert float(chart[1].split(",")[3]) == pytest.approx((first_window.stamp_ns - origin) / 1e9, abs=1e-9)


def test_a_live_recording_is_reported_from_its_own_start(tmp_path, capsys):
    # bags/closed_loop holds the live node's outputs next to its input: its windows are timed from the
    # recording's start, as `analyse` times that input (it said 1.44 s where analyse said 5.82 s).
    from frictiondamper_ros.analysis import read_diagnostics, summarise

    bag = BAGS / "closed_loop"
    assert main(["report", str(bag), "--out", str(tmp_path), "--csv-only"]) == 0
    first = next(line for line in capsys.readouterr().out.splitlines() if line.startswith("squeal "))
    interval = summarise(read_diagnostics(bag)).intervals[0]
    expected = (interval.start_ns - BagReader(bag).start_time_ns) / 1e9
    assert float(first.split()[1]) == pytest.approx(expected, abs=1e-3)  # printed to the ms


def test_report_times_itself_from_the_command_start(tmp_path, capsys, monkeypatch):
    # "in 0.7 s" against a 3 s wall time: the time counts from the command's start, its set-up included. A fake
    # clock that only the set-up (building the parser, which imports every subcommand) advances, by 2 s.
    import time

    from frictiondamper_ros.cli import main as cli_main

    out = tmp_path / "out"
    assert main(["analyse", str(BAGS / "rolling_no_squeal"), "-o", str(out), "-q"]) == 0
    now = [100.0]
    build_parser = cli_main.build_parser

    def slow_build_parser():
        now[0] += 2.0
        return build_parser()

    monkeypatch.setattr(time, "perf_counter", lambda: now[0])
    monkeypatch.setattr(cli_main, "build_parser", slow_build_parser)
    assert main(["report", str(out), "--out", str(tmp_path / "charts"), "--csv-only"]) == 0
    assert capsys.readouterr().out.rstrip().endswith("in 2.0 s")


# -- 25.9: say what happens ---------------------------------------------------------------------------------------

def _fleet_rows(count: int) -> list[dict]:
    rows = [{"recording": f"train{k:03d}", "status": "analysed", "squeal_fraction": k / count}
            for k in range(count)]
    return [*rows, {"recording": "dead", "status": "failed", "squeal_fraction": None},
            {"recording": "stampless", "status": "unanalysable", "squeal_fraction": None}]


def test_the_fleet_chart_names_its_recordings_and_ranks_in_integers(tmp_path):
    from frictiondamper_ros.charts.fleet import MAX_NAMED_RECORDINGS, fleet_occurrence

    few = fleet_occurrence(_fleet_rows(3), {})
    panel = few.panels[1]
    assert [label for _, label in panel.x_ticks] == ["train002", "train001", "train000", "stampless", "dead"]
    assert [position for position, _ in panel.x_ticks] == [1.0, 2.0, 3.0, 4.0, 5.0] and panel.x_integer
    assert {curve.label for curve in few.curves} >= {"failed (1)", "unanalysable (1)"}
    many = fleet_occurrence(_fleet_rows(MAX_NAMED_RECORDINGS + 1), {})
    assert many.panels[1].x_ticks == () and many.panels[1].x_integer  # too many to name: integer ranks
    pytest.importorskip("matplotlib")
    from frictiondamper_ros.charts.drawing import render

    assert render(few, tmp_path / "fleet.png").stat().st_size > 0


def test_squeal_prints_readable_amplitudes(capsys):
    assert main(["squeal", "--normal-force", "2000"]) == 0
    text = capsys.readouterr().out
    assert "catches squeal of any amplitude" in text and "any m" not in text
    assert not re.search(r"\d\.\d{6,}", text), text  # 4 significant digits, not 16


@pytest.mark.ros
def test_play_says_how_many_loops():
    from frictiondamper_ros.cli.play import published_text
    from frictiondamper_ros.ros.player import PlaybackResult

    def text(loops: int, interrupted: bool, loop: bool = True) -> str:
        return published_text(PlaybackResult(300, {}, loops, interrupted=interrupted), loop=loop)

    assert text(1, True) == "published 300 messages in 1 full loop and part of the next (interrupted)"
    assert text(0, True) == "published 300 messages in part of one loop (interrupted)"
    assert text(2, True) == "published 300 messages in 2 full loops and part of the next (interrupted)"
    assert text(1, False, loop=False) == "published 300 messages"


# -- 25.10: recorded QoS ------------------------------------------------------------------------------------------

def test_every_bundled_recording_carries_the_qos_its_topics_were_offered():
    empty = [f"{bag.name}:{topic.name}" for bag in sorted(BAGS.iterdir()) if (bag / "metadata.yaml").is_file()
             for topic in BagReader(bag).topics.values() if not topic.offered_qos_profiles]
    assert empty == []
    text = run_cli("info", BAGS / "closed_loop").stdout
    assert "QoS: -" not in text


def test_curves_refuse_before_computing_and_know_their_files(tmp_path, capsys, monkeypatch):
    from frictiondamper_ros.charts import figures
    from frictiondamper_ros.cli.curves import DESIGN_MAP_KEYS, FIGURE_NUMBERS

    (tmp_path / "fig10.csv").write_text("mine")
    monkeypatch.setattr(figures, "paper_figure", lambda *a, **k: pytest.fail("computed before refusing"))
    assert main(["curves", "--all", "--coarse", "--csv-only", "--out", str(tmp_path)]) == 2
    assert "fig10.csv exists" in capsys.readouterr().err
    assert 10 in FIGURE_NUMBERS and len(DESIGN_MAP_KEYS) == 2
