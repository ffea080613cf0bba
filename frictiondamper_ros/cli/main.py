"""Entry point of the ``frictiondamper`` command.

Each subcommand lives in ``frictiondamper_ros.cli.<name>`` and exposes ``add_parser(subparsers)``, which registers
its sub-parser and sets ``func`` (Namespace -> exit status). A subcommand refuses by raising one of the package's
errors (:mod:`frictiondamper_ros.errors`); :func:`main` prints it as one line and :func:`exit_status` maps it to the
exit status, here and nowhere else: 2 for bad input (arguments, options, paths, outputs that exist, a missing extra),
1 for a recording that cannot be analysed or a computation that failed, 130 for Ctrl-C.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from collections.abc import Sequence

from frictiondamper_ros.errors import (
    ComputationError,
    FrictionDamperError,
    InputError,
    MissingDependencyError,
    RecordingError,
)

#: Subcommand modules, in the order ``--help`` lists them.
SUBCOMMANDS: tuple[str, ...] = ("simulate", "record", "play", "analyse", "info", "demo", "evaluate", "optimum",
                                "curves", "report", "squeal", "calibrate")


#: Exit status of each kind of error, the first that matches counting. A recording is bad input when the path names
#: none (:class:`~frictiondamper_ros.bag.reader.MissingBagError` is both), so the input row comes first.
EXIT_STATUSES: tuple[tuple[type[BaseException], int], ...] = (
    (InputError, 2),
    (MissingDependencyError, 2),
    (RecordingError, 1),
    (ComputationError, 1),
    (FrictionDamperError, 1),
)
#: Exit status of bad usage, as argparse gives it.
USAGE_STATUS = 2


def exit_status(error: FrictionDamperError) -> int:
    """The exit status for ``error`` (:data:`EXIT_STATUSES`)."""
    return next(status for kind, status in EXIT_STATUSES if isinstance(error, kind))


class _VersionAction(argparse.Action):
    """``--version``, which looks the version up only when asked (argparse's own action needs it up front)."""

    def __init__(self, option_strings: Sequence[str], dest: str = argparse.SUPPRESS, **kwargs) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        from frictiondamper_ros import __version__

        print(f"{parser.prog} {__version__}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="frictiondamper",
        description="Ring-damper friction dissipation for railway-wheel squeal: evaluate, optimise, draw, "
        "simulate, play and analyse recordings.",
    )
    parser.add_argument("--version", action=_VersionAction, help="show the version and exit")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(f"frictiondamper_ros.cli.{name}").add_parser(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    started = time.perf_counter()
    parser = build_parser()
    args = parser.parse_args(argv)
    args.started = started  # a command that says how long it took counts from here
    if getattr(args, "func", None) is None:
        parser.print_help(sys.stderr)
        return USAGE_STATUS
    try:
        return int(args.func(args))
    except FrictionDamperError as error:
        from frictiondamper_ros.cli._messages import error_text

        print(f"frictiondamper {args.command}: {error_text(error)}", file=sys.stderr)
        return exit_status(error)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # e.g. `frictiondamper ... | head`
        return 0


if __name__ == "__main__":
    sys.exit(main())
