"""Entry point of the ``frictiondamper`` command.

Each subcommand lives in ``frictiondamper_ros.cli.<name>`` and exposes ``add_parser(subparsers)``, which registers
its sub-parser and sets ``func`` (Namespace -> exit status).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from frictiondamper_ros.ros.environment import RosNotInstalledError

#: Subcommand modules, in the order ``--help`` lists them.
SUBCOMMANDS: tuple[str, ...] = ("simulate", "record", "play", "analyse", "info", "demo", "evaluate", "optimum",
                                "curves", "report", "squeal")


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
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.func(args))
    except KeyboardInterrupt:
        return 130
    except RosNotInstalledError as error:  # demo, play, record on a machine without ROS: like a missing extra
        print(f"frictiondamper {args.command}: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `frictiondamper ... | head`
        return 0


if __name__ == "__main__":
    sys.exit(main())
