"""``frictiondamper calibrate``: the ring's friction and the squeal's self-excitation, learnt from recordings.

Examples
--------
frictiondamper calibrate bags/calibration
frictiondamper calibrate run1 run2 --config config/squeal_monitor.yaml -o calibrated.yaml --json

Exit status: 0 done (some parameters may be not identifiable: their status says so), 1 nothing identifiable,
2 bad input (a recording that cannot be read, a bad configuration, an output that exists).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from frictiondamper_ros.errors import InputError


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "calibrate", help="identify the ring's friction and the squeal's negative damping from recordings",
        description="Run recordings through the monitor pipeline, find the squeal events (onset, plateaus at each "
        "applied force) and invert the coupled model's energy balance: the van der Pol ζ_n of each event from "
        "its growth while the ring is stuck, the ring's μs across events from the saturated amplitudes (μd held at "
        "the configured ratio). Each number comes with its 1-σ, a status and the reason. The force is the "
        "/damper/applied_normal_force topic when the recording has it, else damper.normal_force. The wheel mode "
        "and the saturation velocity are the parameter file's wheel.* and excitation.saturation_velocity.")
    parser.add_argument("bags", nargs="+", metavar="BAG", help="recordings (bag directories or .mcap files)")
    parser.add_argument("--config", metavar="YAML", help="ROS 2 parameter file of the monitor (and wheel.*)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("-o", "--output", metavar="YAML", help="write the calibrated values as a /** parameter file")
    parser.add_argument("--plot", metavar="DIR", help="draw the fit into DIR (needs matplotlib)")
    parser.set_defaults(func=run)
    return parser


def _number(value: float) -> float | None:
    return value if isinstance(value, float) and math.isfinite(value) else None


def _estimate(estimate) -> dict:
    return {"value": _number(estimate.value), "sigma": _number(estimate.sigma), "status": estimate.status,
            "reason": estimate.reason}


def _event(event) -> dict:
    first = event.plateaus[0] if event.plateaus else None
    return {
        "start": event.start, "end": event.end, "onset_time": event.onset_time,
        "growth_rate": _number(event.growth_rate.value), "growth_rate_sigma": _number(event.growth_rate.sigma),
        "stuck_frequency": _number(event.stuck_frequency),
        "slipping_frequency": first.frequency if first else None,
        "saturated_amplitude": first.amplitude if first else None,
        "saturated_amplitude_sigma": first.amplitude_sigma if first else None,
        "applied_force": first.normal_force if first else None,
        "negative_damping_ratio": _estimate(event.negative_damping),
        "plateaus": [{"start": p.start, "end": p.end, "applied_force": p.normal_force, "amplitude": p.amplitude,
                      "amplitude_sigma": p.amplitude_sigma, "frequency": p.frequency,
                      "frequency_sigma": _number(p.frequency_sigma),
                      "static_friction_coefficient": _estimate(p.static_friction)} for p in event.plateaus],
        "problems": list(event.problems),
    }


def _friction_law(check) -> dict:
    return {"chi2": _number(check.chi2), "dof": check.dof, "limit": _number(check.limit), "status": check.status,
            "reason": check.reason}


def _result(calibrated, config, known, predictions, config_path: str | None = None) -> dict:
    c = calibrated.calibration
    configured = {"damper.static_friction_coefficient": config.damper.static_friction_coefficient,
                  "damper.dynamic_friction_coefficient": config.damper.dynamic_friction_coefficient,
                  "excitation.negative_damping_ratio": None}
    estimates = {"damper.static_friction_coefficient": c.static_friction,
                 "damper.dynamic_friction_coefficient": c.dynamic_friction,
                 "excitation.negative_damping_ratio": c.negative_damping}
    parameters = {name: {**_estimate(e), "configured": configured[name]} for name, e in estimates.items()}
    fit = c.fit
    return {
        "bags": [str(b) for b in calibrated.bags],
        "configuration": _configuration_note(config_path, known),
        "force_source": "/damper/applied_normal_force" if calibrated.force_from_topic else "damper.normal_force",
        "parameters": parameters,
        "events": [_event(e) for e in c.events],
        "fit": {"chi2_per_dof": _number(fit.chi2_per_dof), "onset_residual": _number(fit.onset_residual),
                "frequency_mismatch": _number(fit.frequency_mismatch), "status": fit.status, "reason": fit.reason,
                "friction_law": _friction_law(fit.friction_law)},
        "predictions": {
            "normal_force": predictions.normal_force,
            "residual_amplitude": predictions.residual_amplitude,
            "residual_closed_form_holds": predictions.closed_form_holds,
            "largest_squeal": _number(predictions.largest_squeal),
            "catching_force": predictions.catching_force,
            "reason": predictions.reason,
        },
        "problems": list(c.problems),
        "identifiable": c.identifiable,
    }


def _format_value(entry: dict) -> str:
    if entry["value"] is None:
        return "—"
    sigma = f" ± {entry['sigma']:.3g}" if entry["sigma"] is not None else ""
    return f"{entry['value']:.5g}{sigma}"


def _configuration_note(path: str | None, known) -> str:
    """Where the wheel and ring the numbers rest on come from: ζ_n is the growth plus the configured damping of
    the wheel and the stuck ring, μs the plateaus' energy balance with their masses, so defaults are assumptions."""
    wheel, ring = known.wheel, known.ring
    values = (f"wheel {wheel.modal_mass:g} kg, {wheel.natural_frequency:g} Hz, ζ {wheel.damping_ratio:g}; ring "
              f"{ring.mass:g} kg, {ring.natural_frequency:g} Hz, ζ {ring.damping_ratio:g}")
    if path:
        return f"configuration: {path} ({values})"
    return (f"configuration: the package defaults, no --config ({values}): assumed, not measured; ζ_n rests on the "
            "damping ratios, μs on the masses: pass the wheel's parameter file with --config")


def _print_text(result: dict) -> None:
    print(result["configuration"])
    print(f"force from {result['force_source']}; {len(result['events'])} event(s)")
    print(f"{'parameter':38s} {'value ± σ':24s} {'configured':>10s}  status: reason")
    for name, entry in result["parameters"].items():
        configured = "—" if entry["configured"] is None else f"{entry['configured']:.4g}"
        print(f"{name:38s} {_format_value(entry):24s} {configured:>10s}  {entry['status']}: {entry['reason']}")
    for k, event in enumerate(result["events"]):
        zeta = event["negative_damping_ratio"]
        print(f"event {k}: {event['start']:.2f}–{event['end']:.2f} s, ζ_n {_format_value(zeta)} ({zeta['status']}), "
              f"stuck {event['stuck_frequency'] or math.nan:.1f} Hz")
        for plateau in event["plateaus"]:
            mu = plateau["static_friction_coefficient"]
            print(f"  plateau {plateau['start']:.2f}–{plateau['end']:.2f} s at {plateau['applied_force']:.4g} N: "
                  f"X = {plateau['amplitude']:.4g} ± {plateau['amplitude_sigma']:.2g} m, "
                  f"{plateau['frequency']:.1f} Hz, μs {_format_value(mu)} ({mu['status']})")
        for problem in event["problems"]:
            print(f"  problem: {problem}")
    fit = result["fit"]
    print(f"fit: {fit['status']}: {fit['reason']}")
    print(fit["friction_law"]["reason"])  # it starts with the check's name and status
    p = result["predictions"]
    if p["residual_amplitude"] is not None:
        print(f"predicted residual amplitude at {p['normal_force']:.4g} N: {p['residual_amplitude']:.4g} m")
    if p["catching_force"] is not None:
        print(f"force catching the largest squeal seen ({p['largest_squeal']:.4g} m): {p['catching_force']:.4g} N")
    if p["residual_amplitude"] is None:
        print(p["reason"])


def _parameter_file(result: dict) -> str:
    """A /** parameter file of the calibrated values (identified, or held at the identified ratio)."""
    lines = ["# frictiondamper calibrate: " + " ".join(result["bags"]), "/**:", "  ros__parameters:"]
    for name, entry in result["parameters"].items():
        if entry["value"] is not None and entry["status"] in ("identified", "held"):
            lines.append(f"    {name}: {entry['value']!r}  # ± {entry['sigma']:.3g} ({entry['status']})")
        else:
            lines.append(f"    # {name}: not written ({entry['status']}: {entry['reason']})")
    return "\n".join(lines) + "\n"


def _configuration(path: str | None):
    from frictiondamper_ros.monitor import MonitorConfig, load_parameter_file
    from frictiondamper_ros.monitor.calibration import known_parameters, monitor_parameters

    config = MonitorConfig.from_parameters(monitor_parameters(load_parameter_file(path) if path else {}))
    return config, known_parameters(config)


def _write_outputs(args: argparse.Namespace, result: dict, calibrated, known) -> None:
    output = Path(args.output) if args.output else None
    if output is not None:
        try:
            output.write_text(_parameter_file(result))
        except OSError as error:
            raise InputError(f"{output}: cannot write: {error}") from None
    if args.plot:
        from frictiondamper_ros.charts.calibration import draw_calibration

        try:
            draw_calibration(calibrated, known, Path(args.plot))
        except OSError as error:
            raise InputError(f"--plot {args.plot}: {error}") from None


def run(args: argparse.Namespace) -> int:
    from frictiondamper_ros.analysis.calibration import calibrate_recordings
    from frictiondamper_ros.physics.coupled import calibrated_predictions

    if args.output and Path(args.output).exists():
        raise InputError(f"{args.output}: exists")
    try:
        config, known = _configuration(args.config)
    except InputError:
        raise
    except ValueError as error:  # a model combination the parameter table cannot state
        raise InputError(str(error)) from None
    calibrated = calibrate_recordings(args.bags, config, known)
    series = calibrated.series
    largest = float(series.amplitude.max()) if series.amplitude.size else math.nan
    predictions = calibrated_predictions(calibrated.calibration, known, config.normal_force, largest)
    result = _result(calibrated, config, known, predictions, args.config)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        _print_text(result)
    _write_outputs(args, result, calibrated, known)
    return 0 if calibrated.calibration.identifiable else 1
