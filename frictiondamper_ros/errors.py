"""The package's own errors: one root, :class:`FrictionDamperError`, and a child per kind of failure.

Every layer may import this module (it imports nothing of the package), so each raises the kind that says what
went wrong, and a caller that only wants "anything this package refused" catches the root:

- :class:`InputError` (also a :class:`ValueError`): an argument, parameter, option or output the caller chose is
  not acceptable (a parameter out of its range, an output that exists, a topic the recording lacks).
  :class:`MissingPathError` (also a :class:`FileNotFoundError`) is the input path that names nothing.
- :class:`RecordingError`: a recording (bag, MCAP file, message) cannot be read or analysed as asked.
- :class:`ComputationError`: a computation on acceptable input failed (no closed-form solution, no periodic orbit,
  no convergence).
- :class:`MissingDependencyError` (also an :class:`ImportError`): an optional dependency is not installed.

The existing classes subclass one of these and keep the built-in base their callers catch (``ValueError``,
``LookupError``, ``ArithmeticError``, ...). The command line maps the kinds to exit statuses in one place
(:func:`frictiondamper_ros.cli.main.exit_status`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TypeVar

__all__ = ["ComputationError", "FrictionDamperError", "InputError", "MissingDependencyError", "MissingPathError",
           "RecordingError", "computation"]

_F = TypeVar("_F", bound=Callable)


class FrictionDamperError(Exception):
    """Root of every error this package raises on purpose; the message is one line for a person."""


class InputError(FrictionDamperError, ValueError):
    """Bad input: what the caller passed (argument, parameter, option, output path) is refused."""


class MissingPathError(InputError, FileNotFoundError):
    """An input path (recording, folder, parameter file) that names nothing: the same status in every command."""


class RecordingError(FrictionDamperError):
    """A recording cannot be read, or holds nothing that can be analysed as asked."""


class ComputationError(FrictionDamperError):
    """A computation on acceptable input failed: no solution, no convergence."""


class MissingDependencyError(FrictionDamperError, ImportError):
    """An optional dependency (an extra) is missing; the message says what to install."""


#: What the numerics inside a computation raise when they fail (a solver's ValueError, a grazing contact's
#: RuntimeError, an overflow), which a public computation reports as a ComputationError.
NUMERIC_FAILURES = (ValueError, ArithmeticError, RuntimeError)


def computation(function: _F) -> _F:
    """Decorate a public computation: the package's own errors pass as they are (its input checks raise
    :class:`InputError`); any other failure of the numerics inside (:data:`NUMERIC_FAILURES`) is a
    :class:`ComputationError` with the same message, chained to it. So a caller, the monitor's pipeline, catches the
    root and nothing else."""
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        try:
            return function(*args, **kwargs)
        except FrictionDamperError:
            raise
        except NUMERIC_FAILURES as error:
            raise ComputationError(str(error) or type(error).__name__) from error
    return wrapper  # type: ignore[return-value]
