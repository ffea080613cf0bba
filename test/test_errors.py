"""One exception root: every error the package raises on purpose is a FrictionDamperError of one kind (bad input,
bad recording, failed computation, missing extra), keeps the built-in base its callers catch, and the command line
maps the kinds to exit statuses in one place."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import pytest

import frictiondamper_ros
from frictiondamper_ros.errors import (
    ComputationError,
    FrictionDamperError,
    InputError,
    MissingDependencyError,
    MissingPathError,
    RecordingError,
)

ROOT = Path(__file__).resolve().parents[1]
KINDS = (InputError, RecordingError, ComputationError, MissingDependencyError)


def _package_exceptions() -> list[type[BaseException]]:
    found = []
    for module_info in pkgutil.walk_packages(frictiondamper_ros.__path__, "frictiondamper_ros."):
        module = importlib.import_module(module_info.name)
        found += [value for _, value in inspect.getmembers(module, inspect.isclass)
                  if issubclass(value, BaseException) and value.__module__ == module.__name__]
    return found


@pytest.mark.ros
def test_every_error_of_the_package_has_the_one_root_and_a_kind():
    classes = _package_exceptions()
    assert len(classes) >= 13  # the 13 of issue 22 and the kinds themselves
    assert [c.__qualname__ for c in classes if not issubclass(c, FrictionDamperError)] == []
    kindless = [c.__qualname__ for c in classes if c is not FrictionDamperError and not issubclass(c, KINDS)
                and c not in KINDS]
    # Three errors are none of the kinds: the ROS nodes not starting, a service not answering, a Dask cluster of
    # other versions. They are the root itself (exit status 1).
    assert sorted(kindless) == ["NodeStartError", "OtherMonitorError", "ServiceTimeoutError", "WorkerMismatchError"]


def test_the_built_in_bases_callers_catch_are_kept():
    from frictiondamper_ros.bag.reader import BagError, MissingBagError
    from frictiondamper_ros.bag.writer import BagExistsError
    from frictiondamper_ros.monitor.layout import LayoutError
    from frictiondamper_ros.physics.closed_forms import ClosedFormError
    from frictiondamper_ros.physics.simulation import PeriodicOrbitNotFoundError

    assert issubclass(BagError, RuntimeError) and issubclass(BagError, RecordingError)
    assert issubclass(LayoutError, ValueError) and issubclass(ClosedFormError, ArithmeticError)
    assert issubclass(PeriodicOrbitNotFoundError, RuntimeError) and issubclass(ClosedFormError, ComputationError)
    assert issubclass(InputError, ValueError) and issubclass(BagExistsError, InputError)
    assert issubclass(MissingBagError, MissingPathError) and issubclass(MissingPathError, FileNotFoundError)


def test_the_physics_range_checks_are_input_errors():
    from frictiondamper_ros.physics.dimensional import Damper

    with pytest.raises(InputError, match="mass must be in"):
        Damper(mass=-1.0, natural_frequency=2000.0, damping_ratio=0.01, static_friction_coefficient=0.3)


def test_the_command_line_maps_errors_to_statuses_in_one_place():
    from frictiondamper_ros.cli.main import exit_status

    assert exit_status(InputError("x")) == 2 and exit_status(MissingPathError("x")) == 2
    assert exit_status(RecordingError("x")) == 1 and exit_status(ComputationError("x")) == 1
    assert exit_status(MissingDependencyError("x")) == 2 and exit_status(FrictionDamperError("x")) == 1
    # No command returns a status of its own for an error: they raise, cli/main.py maps.
    sources = {path.name: path.read_text() for path in (ROOT / "frictiondamper_ros" / "cli").glob("*.py")}
    returns = {name: len(re.findall(r"return 2\b|status = 2\b", text)) for name, text in sources.items()}
    assert {name: count for name, count in returns.items() if count} == {}


def test_the_pipeline_catches_the_root(monkeypatch):
    # A model that finds no state for a squeal window raises one of the package's errors: the window is an ERROR
    # result saying so, and the monitor goes on.
    from frictiondamper_ros.analysis import analyse_recording
    from frictiondamper_ros.monitor import pipeline

    def no_state(*args, **kwargs):
        raise ComputationError("no periodic orbit")

    monkeypatch.setattr(pipeline, "predict_with_uncertainty", no_state)
    analysis = analyse_recording(ROOT / "bags" / "curve_squeal")
    failed = [r for r in analysis.records if "no valid model state: no periodic orbit" in r.message]
    assert failed and all(r.level == 2 for r in failed)


def test_a_numeric_failure_inside_the_model_is_a_computation_error_and_an_error_window(monkeypatch):
    # The model's numerics can fail (a degenerate grazing contact, a solver's ValueError): its public functions
    # report that as a ComputationError, so the monitor, which catches the root, marks the window and goes on.
    from frictiondamper_ros.analysis import analyse_recording
    from frictiondamper_ros.physics.dimensional import damper

    def grazing(*args, **kwargs):
        raise RuntimeError("degenerate grazing contact")

    monkeypatch.setattr(damper, "_energy_gradient", grazing)
    with pytest.raises(ComputationError, match="degenerate grazing contact"):
        damper.predict_with_uncertainty(damper.Damper(2.0, 800.0, 0.0, 0.5), damper.Excitation(3200.0, 1e-6), 500.0,
                                        1.0, 1e-8)
    analysis = analyse_recording(ROOT / "bags" / "curve_squeal")
    failed = [r for r in analysis.records if r.message.endswith("no valid model state: degenerate grazing contact")]
    assert failed and all(r.level == 2 for r in failed)
