"""`frictiondamper demo`, both modes, with an output it cannot write: one line, exit 2, no node left running."""

from __future__ import annotations

import pytest

from frictiondamper_ros.cli.main import main

pytestmark = pytest.mark.ros  # the nodes over loopback DDS (without ROS: test_without_ros.py)
#: (extra arguments, the progress line's start, the node processes the mode starts)
MODES = [pytest.param([], "replaying ", 1, id="replay"),
         # The closed loop starts the rig only once its recorder is set up: one node here.
         pytest.param(["--closed-loop"], "closed loop: ", 1, id="closed loop")]


@pytest.mark.parametrize(("mode", "progress_start", "nodes"), MODES)
@pytest.mark.parametrize("name", ["a_file", "a_file/out"], ids=["a file", "under a file"])
def test_an_output_that_cannot_be_written_exits_2_before_any_node_starts(tmp_path, node_processes, capsys, name,
                                                                          mode, progress_start, nodes):
    (tmp_path / "a_file").write_text("")
    output = tmp_path / name
    assert main(["demo", *mode, "--output", str(output)]) == 2
    (error,) = capsys.readouterr().err.splitlines()  # one line, no traceback
    assert error.startswith(f"frictiondamper demo: cannot write {output}: ")
    assert node_processes == []


@pytest.mark.parametrize(("mode", "progress_start", "nodes"), MODES)
def test_an_output_the_recorder_cannot_write_exits_2_and_stops_the_nodes(tmp_path, node_processes, capsys,
                                                                         monkeypatch, mode, progress_start, nodes):
    from frictiondamper_ros.ros import recorder

    def unwritable(node, output, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(output / f"{output.name}_0.mcap"))

    monkeypatch.setattr(recorder, "Recorder", unwritable)
    output = tmp_path / "out"
    assert main(["demo", *mode, "--output", str(output)]) == 2
    progress, error = capsys.readouterr().err.splitlines()  # one line after the progress line, no traceback
    assert progress.startswith(progress_start)
    assert error == f"frictiondamper demo: cannot write {output}: Permission denied"
    assert len(node_processes) == nodes and all(process.poll() is not None for process in node_processes)
