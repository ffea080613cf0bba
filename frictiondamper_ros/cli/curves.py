"""``frictiondamper curves``: the paper's figures and the dimensional design map as PNG and CSV.

Examples
--------
frictiondamper curves --all --out charts/
frictiondamper curves --figure 5 --figure 8 --out docs/figures
frictiondamper curves --figure suppression --out docs/figures
frictiondamper curves --map --config config/squeal_monitor.yaml --frequency 2000 --acceleration-amplitude 50 \
    --out charts/
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from frictiondamper_ros.errors import FrictionDamperError, InputError

FIGURE_NUMBERS = (4, 5, 7, 8, 9, 10)
#: Charts of the coupled wheel + ring model, by name.
COUPLED_FIGURES = ("suppression",)


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "curves",
        help="draw the paper's figures and the dimensional design map (PNG + CSV)",
        description="Write each chart as DIR/<name>.png and DIR/<name>.csv (the plotted numbers, full precision), "
        "all computed by the physics core. Paper figures: 4 (transient of the half and full cycle), 5 (e_d vs f_r, "
        "r = 0), 7 (threshold-to-optimum friction ratio), 8 (maximum e_d vs ωn/ω0), 9 (static ≠ dynamic friction, "
        "both branches), 10 (Floquet multipliers). suppression: the coupled wheel + ring model's suppression map "
        "(residual squeal amplitude, catch limit, saturated squeal versus normal force, and the tracking control). "
        "--map: power of a given damper versus normal force and versus ring natural frequency at one squeal "
        "frequency and amplitude.",
    )
    which = parser.add_argument_group("what to draw")
    which.add_argument("--figure", action="append", choices=[*map(str, FIGURE_NUMBERS), *COUPLED_FIGURES],
                       metavar="N", help="paper figure number, one of 4, 5, 7, 8, 9, 10, or 'suppression' (the "
                       "coupled model's suppression map, reference wheel) (repeatable)")
    which.add_argument("--all", action="store_true", help="all the paper's figures")
    which.add_argument("--map", action="store_true", help="the dimensional design map (needs --frequency and an "
                       "amplitude)")
    parser.add_argument("--overwrite", action="store_true", help="replace existing files in DIR (refused without it)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory (created)")
    parser.add_argument("--csv-only", action="store_true", help="write the CSVs only (no matplotlib needed)")
    parser.add_argument("--coarse", action="store_true", help="low resolution, for a quick preview")
    design = parser.add_argument_group(
        "design map: damper (from --config, each flag overriding it) and excitation (the squeal)")
    design.add_argument("--config", type=Path, metavar="YAML",
                        help="ROS 2 parameter file of squeal_monitor (damper.* parameters), e.g. "
                        "config/squeal_monitor.yaml; default: the node's parameter defaults")
    design.add_argument("--mass", type=float, metavar="KG", help="ring modal mass [kg]")
    design.add_argument("--natural-frequency", type=float, metavar="HZ", help="ring natural frequency [Hz]")
    design.add_argument("--damping-ratio", type=float, metavar="Z", help="ring damping ratio [-]")
    design.add_argument("--friction-coefficient", type=float, metavar="MU", help="static friction coefficient [-]")
    design.add_argument("--dynamic-friction-coefficient", type=float, metavar="MU_D",
                        help="dynamic friction coefficient [-] (default: the static one when --friction-coefficient "
                        "is given, else the configuration's)")
    design.add_argument("--normal-force", type=float, metavar="N", help="normal force [N]")
    design.add_argument("--frequency", type=float, metavar="HZ", help="squeal (wheel mode) frequency [Hz]")
    amplitude = design.add_mutually_exclusive_group()
    amplitude.add_argument("--displacement-amplitude", type=float, metavar="M", help="wheel displacement "
                           "amplitude [m]")
    amplitude.add_argument("--velocity-amplitude", type=float, metavar="M_S", help="wheel velocity amplitude [m/s]")
    amplitude.add_argument("--acceleration-amplitude", type=float, metavar="M_S2",
                           help="wheel acceleration amplitude [m/s²]")
    parser.set_defaults(func=run)
    return parser


#: The charts of --map (their FigureData keys).
DESIGN_MAP_KEYS = ("design_map_normal_force", "design_map_natural_frequency")


def output_paths(figures, out: Path, *, csv_only: bool) -> list[Path]:
    """The files :func:`write_outputs` writes for ``figures`` in ``out``."""
    suffixes = ("csv",) if csv_only else ("csv", "png")
    return [out / f"{figure.key}.{suffix}" for figure in figures for suffix in suffixes]


def write_outputs(figures, out: Path, *, csv_only: bool) -> list[Path]:
    """Write each FigureData's CSV (and PNG unless ``csv_only``) into ``out``; returns the paths written."""
    from frictiondamper_ros.charts.drawing import render
    from frictiondamper_ros.charts.figure_data import write_figure_csv

    out.mkdir(parents=True, exist_ok=True)
    written = []
    for figure in figures:
        written.append(write_figure_csv(figure, out / f"{figure.key}.csv"))
        if not csv_only:
            written.append(render(figure, out / f"{figure.key}.png"))
        for note in figure.notes:
            print(f"note: {figure.key}: {note}", file=sys.stderr)
    return written


def run(args: argparse.Namespace) -> int:
    from frictiondamper_ros.charts.drawing import require_matplotlib
    from frictiondamper_ros.cli._messages import refuse_existing

    chosen = set(args.figure or ())
    numbers = sorted(set(FIGURE_NUMBERS) if args.all else {int(n) for n in chosen if n.isdigit()})
    coupled = [name for name in COUPLED_FIGURES if name in chosen]
    if not numbers and not coupled and not args.map:
        raise InputError("nothing to draw: give --figure N, --all or --map")
    if not args.csv_only:
        require_matplotlib("or use --csv-only for the CSVs")
    keys = [f"fig{n}" for n in numbers] + (["suppression"] if coupled else []) \
        + (list(DESIGN_MAP_KEYS) if args.map else [])
    suffixes = ("csv",) if args.csv_only else ("csv", "png")
    refuse_existing([args.out / f"{key}.{suffix}" for key in keys for suffix in suffixes],
                    overwrite=args.overwrite)  # before minutes of computing; each chart is checked again below
    from frictiondamper_ros.charts import figures as charts
    from frictiondamper_ros.charts.design_map import design_map

    builders = [(f"Fig. {n}", lambda n=n: (charts.paper_figure(n, coarse=args.coarse),)) for n in numbers]
    if coupled:
        from frictiondamper_ros.charts.suppression import suppression_map

        builders.append(("suppression map", lambda: (suppression_map(coarse=args.coarse),)))
    if args.map:
        try:
            design = design_from_arguments(args)
        except FrictionDamperError:
            raise
        except ValueError as error:
            raise InputError(str(error)) from None
        builders.append(("design map", lambda: design_map(*design, coarse=args.coarse)))
    for name, build in builders:
        start = time.perf_counter()
        try:
            figures = build()
            refuse_existing(output_paths(figures, args.out, csv_only=args.csv_only), overwrite=args.overwrite)
            paths = write_outputs(figures, args.out, csv_only=args.csv_only)
        except FrictionDamperError:
            raise
        except ValueError as error:
            raise InputError(f"{name}: {error}") from None
        except OSError as error:
            raise InputError(f"cannot write {args.out}: {error.strerror or error}") from None
        pixels = ", ".join(f"{f.pixel_size[0]}×{f.pixel_size[1]} px" for f in figures)
        sizes = "" if args.csv_only else f" ({pixels})"
        print(f"{name}: {', '.join(str(p) for p in paths)}{sizes} in {time.perf_counter() - start:.1f} s")
    return 0


def design_from_arguments(args: argparse.Namespace):
    """(damper, excitation, normal_force) from --config and the flags; ValueError naming a missing/bad one."""
    from frictiondamper_ros.monitor.config import MonitorConfig, load_parameter_file
    from frictiondamper_ros.physics.dimensional import Excitation

    values = load_parameter_file(args.config) if args.config is not None else {}
    overrides = {
        "damper.mass": args.mass,
        "damper.natural_frequency": args.natural_frequency,
        "damper.damping_ratio": args.damping_ratio,
        "damper.static_friction_coefficient": args.friction_coefficient,
        "damper.normal_force": args.normal_force,
    }
    if args.dynamic_friction_coefficient is not None:
        overrides["damper.dynamic_friction_coefficient"] = args.dynamic_friction_coefficient
    elif args.friction_coefficient is not None:
        overrides["damper.dynamic_friction_coefficient"] = args.friction_coefficient
    values.update({name: value for name, value in overrides.items() if value is not None})
    config = MonitorConfig.from_parameters(values)
    if args.frequency is None:
        raise ValueError("--frequency (the squeal frequency [Hz]) is required for --map")
    amplitudes = {
        "displacement": args.displacement_amplitude,
        "velocity": args.velocity_amplitude,
        "acceleration": args.acceleration_amplitude,
    }
    given = {kind: value for kind, value in amplitudes.items() if value is not None}
    if not given:
        raise ValueError("one of --displacement-amplitude, --velocity-amplitude, --acceleration-amplitude is "
                         "required for --map")
    (kind, value), = given.items()
    if kind == "displacement":
        excitation = Excitation(args.frequency, value)
    elif kind == "velocity":
        excitation = Excitation.from_velocity_amplitude(args.frequency, value)
    else:
        excitation = Excitation.from_acceleration_amplitude(args.frequency, value)
    return config.damper, excitation, config.normal_force
