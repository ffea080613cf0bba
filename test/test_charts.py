"""Design charts: each CSV's key values against the physics core and the paper's printed numbers, every PNG written at
its stated pixel size, the missing-matplotlib message, and the report of a small output bag.

Everything runs at the coarse resolution (``--coarse``) to stay fast; the values checked do not depend on it.
"""

from __future__ import annotations

import csv
import math
import os
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from frictiondamper_ros.charts import figures as charts
from frictiondamper_ros.charts.design_map import design_map
from frictiondamper_ros.cli.main import main
from frictiondamper_ros.physics import closed_forms as smd
from frictiondamper_ros.physics import optimal_friction, solve_steady_state
from frictiondamper_ros.physics.closed_forms import moving_base
from frictiondamper_ros.physics.dimensional import Damper, Excitation, optimal, predict
from frictiondamper_ros.physics.parameters import OperatingPoint

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "squeal_monitor.yaml"
MAP_FLAGS = ["--config", str(CONFIG), "--frequency", "2000", "--acceleration-amplitude", "2000"]
# The CSVs store repr(float): values read back are bit-identical to the computed ones, so equality with the physics
# core is checked to 1e-12 relative (only the re-evaluation in the test may differ by roundoff).
EXACT = 1e-12


def read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with path.open(newline="") as handle:
        reader = csv.DictReader(handle)
        return list(reader.fieldnames or []), list(reader)


def curve_points(rows: list[dict[str, str]], x: str, y: str, label: str, panel: str | None = None):
    chosen = [r for r in rows
              if r["kind"] == "curve" and r["curve"] == label and (panel is None or r["panel"] == panel)]
    assert chosen, f"no curve {label!r}"
    return (np.array([float(r[x]) if r[x] else math.nan for r in chosen]),
            np.array([float(r[y]) if r[y] else math.nan for r in chosen]), chosen)


def marker_row(rows: list[dict[str, str]], startswith: str, panel: str | None = None) -> dict[str, str]:
    chosen = [r for r in rows if r["kind"] != "curve" and r["curve"].startswith(startswith)
              and (panel is None or r["panel"] == panel)]
    assert len(chosen) == 1, f"expected one marker {startswith!r}, got {len(chosen)}"
    return chosen[0]


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", f"{path} is not a PNG"
    return struct.unpack(">II", data[16:24])


@pytest.fixture(scope="module")
def all_charts(tmp_path_factory) -> Path:
    """`frictiondamper curves --all --map --coarse`, once for the module."""
    out = tmp_path_factory.mktemp("charts")
    assert main(["curves", "--all", "--map", "--coarse", "--out", str(out), *MAP_FLAGS]) == 0
    return out


# ------------------------------------------------------------------------------------------------------------------
# Files


@pytest.mark.slow
def test_every_png_written_nonempty_at_its_stated_size(all_charts):
    expected = {f"fig{n}": charts.paper_figure(n, coarse=True).pixel_size for n in (4, 5, 7, 8, 9, 10)}
    assert expected["fig5"] == (1200, 750)  # the default size, 8 × 5 in at 150 dpi (docs/figures/README.md)
    damper_args = (Damper(2.0, 800.0, 0.01, 0.5, 0.35), Excitation.from_acceleration_amplitude(2000.0, 2000.0), 1500.0)
    for figure in design_map(*damper_args, coarse=True):
        expected[figure.key] = figure.pixel_size
    for key, size in expected.items():
        png, table = all_charts / f"{key}.png", all_charts / f"{key}.csv"
        assert png.stat().st_size > 10_000, key  # a drawn chart, not an empty canvas
        assert png_size(png) == size, key
        header, rows = read_csv(table)
        assert header[:3] == ["panel", "curve", "kind"] and rows, key


def test_csv_only_writes_no_png(tmp_path):
    assert main(["curves", "--figure", "7", "--coarse", "--csv-only", "--out", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig7.csv"]


def test_nothing_to_draw_and_map_without_excitation_exit_2(tmp_path, capsys):
    assert main(["curves", "--out", str(tmp_path)]) == 2
    assert main(["curves", "--map", "--frequency", "2000", "--out", str(tmp_path)]) == 2
    assert "--acceleration-amplitude" in capsys.readouterr().err
    assert main(["curves", "--map", "--frequency", "2000", "--displacement-amplitude", "-1",
                 "--out", str(tmp_path)]) == 2
    assert "displacement_amplitude must be in (0, inf) m" in capsys.readouterr().err


# ------------------------------------------------------------------------------------------------------------------
# Figure values


@pytest.mark.slow
def test_fig5_peak_threshold_and_curve_equal_the_physics_core_and_the_paper(all_charts):
    _, rows = read_csv(all_charts / "fig5.csv")
    peak = marker_row(rows, "optimum")
    f_opt, e_max = float(peak["f_r"]), float(peak["e_d"])
    assert round(f_opt, 4) == 0.4502 and round(e_max, 4) == round(4 / math.pi, 4)  # Eqs. (23), (24) as printed
    assert e_max == pytest.approx(4 / math.pi, rel=EXACT)
    best = optimal_friction(1.0, 0.0, 0.0)
    assert (f_opt, e_max) == (best.friction_opt, best.e_d_max)
    boundary = float(marker_row(rows, "stick-slip / sliding boundary")["f_r"])
    assert round(boundary, 4) == 0.5370  # Eq. (8) as printed
    assert boundary == solve_steady_state(OperatingPoint(0.3)).friction_threshold
    for label, regimes in (("continuous sliding, Eq. (22)", {"sliding"}),
                           ("stick-slip, Eqs. (2), (4), (20)", {"stick-slip", "stuck"})):
        f, e, chosen = curve_points(rows, "f_r", "e_d", label)
        assert {r["regime"] for r in chosen} <= regimes | {"boundary"}
        assert np.all(f <= boundary) if "sliding" in regimes else np.all(f >= boundary)
        reference = [solve_steady_state(OperatingPoint(x)).e_d for x in f]
        np.testing.assert_allclose(e, reference, rtol=EXACT, atol=1e-15)
    # The curve never exceeds the optimum, and its sampled maximum lies next to it.
    f_all, e_all, _ = curve_points(rows, "f_r", "e_d", "continuous sliding, Eq. (22)")
    assert e_all.max() <= e_max * (1 + 1e-15)
    assert abs(f_all[np.argmax(e_all)] - f_opt) < 0.03  # within one coarse grid step (1/40)
    # The exact simulator's periodic orbits lie on the closed-form curve (agreement of ~1e-12 between the two is
    # the physics core's own test; 1e-9 here only says the markers are the right orbits).
    f_sim, e_sim, _ = curve_points(rows, "f_r", "e_d", "exact simulator (periodic orbit)")
    np.testing.assert_allclose(e_sim, [solve_steady_state(OperatingPoint(x)).e_d for x in f_sim], rtol=1e-9)


@pytest.mark.slow
def test_fig9_band_limits_and_both_branches(all_charts):
    _, rows = read_csv(all_charts / "fig9.csv")
    for gamma in charts.FIGURE9_GAMMAS:
        panel = f"γ = μd/μs = {gamma:g}"
        f_s2 = float(marker_row(rows, "f_s2 =", panel)["f_s"])
        f_s1 = float(marker_row(rows, "f_s1 =", panel)["f_s"])
        # Eq. (A.8) as printed, and Eq. (A.5) satisfied by f_s1.
        assert f_s2 == pytest.approx(1.0 / math.sqrt(1.0 + math.pi**2 * gamma**2 / 4.0), rel=EXACT)
        g = gamma * f_s1
        assert g * (math.pi + math.asin(g) - math.asin(f_s1)) == pytest.approx(
            math.sqrt(1 - f_s1**2) + math.sqrt(1 - g**2), abs=1e-12)
        assert (f_s2, f_s1) == (solve_steady_state(OperatingPoint(0.5, gamma)).friction_threshold,
                                solve_steady_state(OperatingPoint(0.5, gamma)).stick_slip_threshold)
        a9 = marker_row(rows, "e_d(f_s2)", panel)
        assert float(a9["f_s"]) == f_s2
        assert float(a9["e_d"]) == pytest.approx(4 * gamma / (1 + math.pi**2 * gamma**2 / 4), rel=EXACT)  # (A.9)
        # Both branches over the model's whole uncertain band f_s2 ≤ f_s < min(f_r,th / γ, full stick), which
        # extends past the paper's f_s1: upper (sliding, dynamic arrest) above lower (stick-slip, static arrest).
        model = solve_steady_state(OperatingPoint(0.5, gamma))
        band_top = min(model.sliding_branch_threshold, model.full_stick_threshold)
        assert band_top == pytest.approx(min(moving_base.FRICTION_THRESHOLD / gamma, 1.0), rel=EXACT)
        assert f_s2 < f_s1 < band_top  # γ = 0.7: 0.6728 < 0.7557 < 0.7672; γ = 0.5: 0.7864 < 0.9680 < 1
        f_up, e_up, up_rows = curve_points(rows, "f_s", "e_d", "uncertain band, upper: continuous sliding "
                                           "(dynamic arrest)", panel)
        f_lo, e_lo, lo_rows = curve_points(rows, "f_s", "e_d", "uncertain band, lower: stick-slip (static arrest)",
                                           panel)
        np.testing.assert_array_equal(f_up, f_lo)
        assert f_up.min() == f_s2 and f_up.max() < band_top
        assert f_s1 in f_up  # both branches drawn on either side of f_s1, at least 5 points each
        assert np.sum(f_up < f_s1) >= 5 and np.sum(f_up > f_s1) >= 5
        assert np.all(e_up[1:] > e_lo[1:]) and e_up[0] == pytest.approx(e_lo[0], rel=1e-9)  # they meet at f_s2
        assert {r["regime"] for r in up_rows} == {"uncertain: sliding"}
        assert {r["regime"] for r in lo_rows} == {"uncertain: stick-slip"}
        for x, upper, lower in zip(f_up, e_up, e_lo, strict=True):
            result = solve_steady_state(OperatingPoint(x, gamma))
            assert result.regime == "uncertain"
            assert (upper, lower) == pytest.approx((result.sliding.e_d, result.stick_slip.e_d), rel=EXACT)
        # Below f_s2 only sliding, from the end of the band only stick-slip.
        f_sl, _, _ = curve_points(rows, "f_s", "e_d", "continuous sliding", panel)
        f_st, _, _ = curve_points(rows, "f_s", "e_d", "stick-slip", panel)
        assert f_sl.max() < f_s2 and f_st.min() >= band_top
        # The exact simulator from rest: static arrest on the lower branch in the band; dynamic arrest on the upper
        # one below f_s1, on the lower one above it (the stick-slip orbit re-sticks under either law there).
        for arrest in ("static", "dynamic"):
            f_sim, e_sim, _ = curve_points(rows, "f_s", "e_d", f"exact simulator from rest, {arrest} arrest", panel)
            for x, e in zip(f_sim, e_sim, strict=True):
                result = solve_steady_state(OperatingPoint(x, gamma))
                if result.regime != "uncertain":
                    expected = result.e_d
                else:
                    expected = (result.sliding if arrest == "dynamic" and x < f_s1 else result.stick_slip).e_d
                assert e == pytest.approx(expected, rel=1e-9), (gamma, arrest, x)
        # Past f_s1 the simulator started on the sliding orbit (dynamic arrest) stays on the upper branch.
        f_sim, e_sim, sim_rows = curve_points(rows, "f_s", "e_d",
                                              "exact simulator, dynamic arrest, started on the sliding orbit", panel)
        assert np.all((f_s1 < f_sim) & (f_sim < band_top)) and f_sim.size >= 1
        assert {r["regime"] for r in sim_rows} == {"sliding"}
        for x, e in zip(f_sim, e_sim, strict=True):
            assert e == pytest.approx(solve_steady_state(OperatingPoint(x, gamma)).sliding.e_d, rel=1e-9)
    # γ = 0.7: the maximum is in continuous sliding (below f_s2); γ = 0.5: the sliding optimum is in the band (A.10).
    opt_07 = float(marker_row(rows, "sliding optimum", "γ = μd/μs = 0.7")["f_s"])
    opt_05 = float(marker_row(rows, "sliding optimum", "γ = μd/μs = 0.5")["f_s"])
    assert opt_07 < moving_base.sliding_threshold(0.7) and moving_base.sliding_threshold(0.5) < opt_05


@pytest.mark.slow
def test_fig4_half_and_full_cycle_converge_to_one(all_charts):
    _, rows = read_csv(all_charts / "fig4.csv")
    labels = {r["curve"] for r in rows if r["kind"] == "curve"}
    assert len(labels) == 4  # half and full cycle for two initial instants
    for label in labels:
        _, y, _ = curve_points(rows, "j", "omega0_dt_normalized", label)
        first, last = abs(y[0] - 1.0), abs(y[-1] - 1.0)
        # Converging (Eq. 7): the last period is at least ten times closer to the periodic value than the first.
        assert last < 0.1 * first + 1e-6 and last < 0.02, label


@pytest.mark.slow
def test_fig7_ratio_equals_eq38_over_eq35_and_crosses_one_only_for_high_damping(all_charts):
    _, rows = read_csv(all_charts / "fig7.csv")
    for zeta in charts.FIGURE7_DAMPING:
        r, ratio, _ = curve_points(rows, "r", "f_th_over_f_opt", f"ζ = {zeta:g}")
        expected = [smd.friction_threshold(x, zeta) / smd.sliding_optimum(x, zeta).f_d for x in r]
        np.testing.assert_allclose(ratio, expected, rtol=EXACT)
        # Paper, Sec. 4: for ζ ≤ 0.5 the threshold is always above the optimum; above 0.5 not near r = 1.
        assert (ratio.min() > 1.0) == (zeta <= 0.5), zeta
    assert float(marker_row(rows, "identity")["f_th_over_f_opt"]) == 1.0


@pytest.mark.slow
def test_fig8_maximum_equals_optimum_and_marks_the_numerical_range(all_charts):
    _, rows = read_csv(all_charts / "fig8.csv")
    for zeta in charts.FIGURE8_DAMPING:
        r, _, chosen = curve_points(rows, "r", "e_d_max", f"ζ = {zeta:g}")
        numerical = [x for x in rows if x["kind"] == "curve" and x["curve"].startswith(f"ζ = {zeta:g}, optimum")]
        values = {float(x["r"]): (float(x["e_d_max"]), x["regime_method"]) for x in [*chosen, *numerical]
                  if x["e_d_max"]}
        assert len(values) == r.size, f"ζ = {zeta:g}: gaps in the curve"
        for x, (value, method) in values.items():
            if "optimum() raised" not in method:
                assert value == pytest.approx(optimal_friction(1.0, x, zeta).e_d_max, rel=EXACT)
                continue
            # The charts' stand-in where optimal_friction() raised: a maximum of solve_steady_state() over the
            # stick-slip range, so no sampled stick-slip point exceeds it (1e-9: Brent's bracket on a smooth maximum),
            # and a 40-point sample of that smooth maximum comes within 1 % of it.
            low, high = smd.friction_threshold(x, zeta), min(smd.full_stick_threshold(x, zeta), 1.0)
            grid = np.linspace(low, high, 42)[1:-1]
            sampled = max(solve_steady_state(OperatingPoint(f, 1.0, x, zeta)).e_d for f in grid)
            assert sampled <= value * (1 + 1e-9) and value < sampled * 1.01, (zeta, x)
        values = {x: v for x, (v, _) in values.items()}
        assert values[0.0] == pytest.approx(4 / math.pi, rel=EXACT)  # Eq. (24)
    squares = [r for r in rows if r["curve"].startswith("start of the numerical optimum")]
    # Paper, Fig. 8: squares on the curves of ζ = 0.7 and 0.9 only (of the damping ratios drawn).
    assert len(squares) == 2
    # Errata box: for ζ = 0.9 the maximum near r = 1 exceeds 4/π.
    r9 = {float(x["r"]): float(x["e_d_max"]) for x in rows
          if x["kind"] == "curve" and x["curve"].startswith("ζ = 0.9") and x["e_d_max"]}
    assert r9[max(r9)] > 4 / math.pi


@pytest.mark.slow
def test_fig10_multipliers_equal_the_closed_form_orbits_and_stop_at_the_threshold(all_charts):
    _, rows = read_csv(all_charts / "fig10.csv")
    for zeta in charts.FIGURE10_DAMPING:
        panel = f"ζ = {zeta:g}"
        for friction in charts.FIGURE10_FRICTIONS:
            r, m1, chosen = curve_points(rows, "r", "floquet_norm", f"f_r = {friction:g}: |λ1|", panel)
            _, m2, _ = curve_points(rows, "r", "floquet_norm", f"f_r = {friction:g}: |λ2|", panel)
            assert np.all(np.isfinite(m1)) and {c["multipliers"] for c in chosen} <= {"sliding", "complex pair"}
            # Simulator shooting + saltation matrices vs the closed-form orbit's monodromy of the model: two
            # independent computations; 1e-7 covers the shooting tolerance amplified near the end of sliding.
            for x, a, b in zip(r, m1, m2, strict=True):
                moduli = np.abs(solve_steady_state(OperatingPoint(friction, r=x, zeta=zeta)).floquet_multipliers)
                assert (a, b) == pytest.approx(tuple(moduli), abs=1e-7), (zeta, friction, x)
            # r = 0: multipliers 1 and α², α = 1 − 2 / (1 + sin τp / f_r), cos τp = π f_r / 2 (Eqs. 9, 17, B.11).
            alpha = 1 - 2 / (1 + math.sqrt(1 - (math.pi * friction / 2) ** 2) / friction)
            assert r[0] == 0.0 and (m1[0], m2[0]) == pytest.approx((1.0, alpha**2), abs=1e-9)
            assert np.all(m1[1:] < 1.0) and np.all(m2 < 1.0)  # stable (Sec. 2.2, Appendix B)
            # The curve stops where continuous sliding ends, f_r = f_r,th(r, ζ) (Eq. 38), or at the range's end.
            stop = r[-1]
            if stop < charts.R_MAX:
                assert smd.friction_threshold(stop, zeta) == pytest.approx(friction, rel=1e-7)
                if zeta == 0.0:  # Eq. (B.9): at the threshold the multipliers tend to cos²(π ωn/ω0) and 0
                    assert (m1[-1], m2[-1]) == pytest.approx((math.cos(math.pi * stop) ** 2, 0.0), abs=1e-4)
            else:
                assert smd.friction_threshold(stop, zeta) > friction


@pytest.mark.slow
def test_design_map_equals_the_dimensional_layer(all_charts):
    damper = Damper(2.0, 800.0, 0.01, 0.5, 0.35)  # config/squeal_monitor.yaml
    excitation = Excitation.from_acceleration_amplitude(2000.0, 2000.0)
    best = optimal(damper, excitation)
    _, rows = read_csv(all_charts / "design_map_normal_force.csv")
    star = marker_row(rows, "optimum")
    assert (float(star["normal_force [N]"]), float(star["power [W]"])) == pytest.approx(
        (best.optimal_normal_force, best.max_power), rel=EXACT)
    forces, power, _ = curve_points(rows, "normal_force [N]", "power [W]", "power P(N)")
    np.testing.assert_allclose(power, [predict(damper, excitation, n).power for n in forces], rtol=EXACT)
    assert power.max() <= best.max_power * (1 + 1e-12)
    _, rows = read_csv(all_charts / "design_map_natural_frequency.csv")
    fn, p_max, _ = curve_points(rows, "natural_frequency [Hz]", "power [W]",
                                "maximum power (at the optimal normal force)")
    assert fn.max() < excitation.frequency
    for f, value in zip(fn[::5], p_max[::5], strict=True):
        changed = Damper(2.0, f, 0.01, 0.5, 0.35)
        assert value == pytest.approx(optimal(changed, excitation).max_power, rel=EXACT)


@pytest.mark.slow
def test_suppression_map_equals_the_energy_balance(tmp_path):
    """`curves --figure suppression`: X_res, catch and saturated amplitudes are suppression_point's at every N of the
    CSV; the tracking end point and verdict are suppression_condition's; the simulated X_res lies 0 … 15 % above
    the prediction (the mass-loading bias of the README); a PNG at its stated size."""
    from frictiondamper_ros.charts.suppression import suppression_map
    from frictiondamper_ros.physics.coupled import (
        REFERENCE_EXCITATION,
        REFERENCE_RING,
        REFERENCE_WHEEL,
        CoupledSystem,
        free_squeal_amplitude,
        suppression_condition,
        suppression_point,
    )

    assert main(["curves", "--figure", "suppression", "--coarse", "--out", str(tmp_path)]) == 0
    assert png_size(tmp_path / "suppression.png") == suppression_map(simulated_forces=(), coarse=True).pixel_size
    header, rows = read_csv(tmp_path / "suppression.csv")
    assert header == ["panel", "curve", "kind", "normal_force [N]", "amplitude [m]", "regime_or_note"]
    system = CoupledSystem(REFERENCE_WHEEL, REFERENCE_EXCITATION, REFERENCE_RING, 100.0)
    x, y = "normal_force [N]", "amplitude [m]"
    forces, residual, chosen = curve_points(rows, x, y, "X_res(N): squeal from onset settles (balance)")
    _, catch, _ = curve_points(rows, x, y, "catch amplitude: largest squeal N still catches")
    _, saturated, _ = curve_points(rows, x, y, "saturated squeal (above the catch amplitude)")
    nan = math.nan
    for k, force in enumerate(forces):
        point = suppression_point(system, force)
        assert residual[k] == pytest.approx(point.residual_amplitude, rel=EXACT)
        assert chosen[k]["regime_or_note"] == point.cycles[0].regime
        expected = point.catch_amplitude if math.isfinite(point.catch_amplitude) else nan
        assert catch[k] == pytest.approx(expected, rel=EXACT, nan_ok=True)
        expected = nan if point.saturated_amplitude is None else point.saturated_amplitude
        assert saturated[k] == pytest.approx(expected, rel=EXACT, nan_ok=True)
    assert np.isfinite(catch).any() and not np.isfinite(catch).all()  # the fold lies inside the map
    fold = float(marker_row(rows, "N ≥")[x])
    assert math.isfinite(suppression_point(system, fold).catch_amplitude)
    assert not math.isfinite(suppression_point(system, fold * 1.001).catch_amplitude)
    condition = suppression_condition(system, 100.0)
    end = marker_row(rows, "tracking ends at X_res(N_min)")
    assert (float(end[x]), float(end[y])) == pytest.approx((100.0, condition.final_amplitude), rel=EXACT)
    assert condition.holds and "holds" in end["curve"]
    assert float(marker_row(rows, "bare-wheel squeal")[y]) == pytest.approx(free_squeal_amplitude(system), rel=EXACT)
    simulated_force, simulated, _ = curve_points(rows, x, y, "X_res simulated from onset")
    for force, amplitude in zip(simulated_force, simulated, strict=True):
        assert 0.0 < amplitude / suppression_point(system, force).residual_amplitude - 1.0 < 0.15


# ------------------------------------------------------------------------------------------------------------------
# Without matplotlib


NO_MATPLOTLIB = """
import sys
sys.modules["matplotlib"] = None  # makes `import matplotlib` raise ImportError, as if it were not installed
import frictiondamper_ros.charts  # the data side needs no matplotlib
from frictiondamper_ros.cli.main import main
sys.exit(main(sys.argv[1:]))
"""


def run_without_matplotlib(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", NO_MATPLOTLIB, *args], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})


@pytest.mark.slow
def test_missing_matplotlib_gives_a_clear_message_and_status_2(tmp_path):
    result = run_without_matplotlib("curves", "--figure", "5", "--coarse", "--out", str(tmp_path))
    assert result.returncode == 2
    assert "matplotlib is needed for drawing: pip install 'frictiondamper_ros[plot]'" in result.stderr
    assert "Traceback" not in result.stderr and not any(tmp_path.iterdir())
    result = run_without_matplotlib("curves", "--figure", "5", "--coarse", "--csv-only", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig5.csv"]


# ------------------------------------------------------------------------------------------------------------------
# Report of an output bag


DAMPER = Damper(2.0, 800.0, 0.01, 0.5, 0.35)
NORMAL_FORCE = 1500.0
T0 = 1_700_000_000 * 10**9
HOP = 40_000_000  # [ns] between windows


def window_values(k: int) -> tuple[list[tuple[str, str]], bool]:
    """Key/values of window k as the node's MonitorResult.key_values() formats them: quiet, 8 squeal, quiet."""
    squeal = 3 <= k < 11
    excitation = Excitation.from_acceleration_amplitude(2000.0 + 2.0 * k, 500.0 * (1 + 0.5 * k))
    values = [("kind", "window"), ("squeal", str(squeal).lower()),
              ("mode0.frequency [Hz]", f"{excitation.frequency:.9g}"),
              ("mode0.displacement_amplitude [m]", f"{excitation.displacement_amplitude:.9g}")]
    if squeal:
        p = predict(DAMPER, excitation, NORMAL_FORCE)
        values += [
            ("regime", p.regime), ("normalized_friction", f"{p.f_s:.9g}"), ("frequency_ratio", f"{p.r:.9g}"),
            ("damping_ratio", f"{p.zeta:.6g}"), ("friction_ratio", f"{p.gamma:.6g}"),
            ("normalized_energy", f"{p.e_d:.9g}"), ("energy_per_cycle [J]", f"{p.energy_per_cycle:.9g}"),
            ("power [W]", f"{p.power:.9g}"), ("optimal_normal_force [N]", f"{p.optimal_normal_force:.9g}"),
            ("max_power [W]", f"{p.max_power:.9g}"),
            ("sliding_onset_normal_force [N]", f"{p.sliding_onset_normal_force:.9g}"),
            ("full_stick_normal_force [N]", f"{p.full_stick_normal_force:.9g}"),
        ]
    values += [("chunks_received", str(k + 1)), ("dropped_chunks", "0"), ("gaps", "0")]
    return values, squeal


@pytest.fixture(scope="module")
def output_bag(tmp_path_factory) -> Path:
    """A small output bag: 14 window records (DiagnosticArray on /squeal_monitor/windows), as the node writes them
    (its CDR encoder, bag/cdr.py, which test_monitor_outputs.py checks against rclpy and rosbags)."""
    from frictiondamper_ros.bag.cdr import DiagnosticStatusFields, diagnostic_array
    from frictiondamper_ros.bag.writer import BagWriter
    from frictiondamper_ros.monitor.topics import NODE_NAME, WINDOWS_TOPIC, qualified

    path = tmp_path_factory.mktemp("bags") / "output"
    windows_topic = qualified(WINDOWS_TOPIC)
    with BagWriter(path) as writer:
        writer.add_topic(windows_topic, "diagnostic_msgs/msg/DiagnosticArray")
        for k in range(14):
            values, squeal = window_values(k)
            status = DiagnosticStatusFields(1 if squeal else 0, f"{NODE_NAME}: squeal",
                                            "squeal" if squeal else "quiet", "/vibration", values)
            stamp = T0 + k * HOP
            writer.write(windows_topic, diagnostic_array(stamp, [status]), stamp)
    return path


def test_report_of_a_small_output_bag(output_bag, tmp_path, capsys):
    assert main(["report", str(output_bag), "--out", str(tmp_path)]) == 0
    assert "8 squeal" in capsys.readouterr().out
    for key, size in (("report_timeseries", (1800, 1500)), ("report_operating_points", (1800, 825))):
        assert png_size(tmp_path / f"{key}.png") == size
    squeal = [window_values(k)[0] for k in range(14) if window_values(k)[1]]
    # Time series: the node's numbers of the squeal windows, at their times.
    _, rows = read_csv(tmp_path / "report_timeseries.csv")
    t, power, _ = curve_points(rows, "t [s]", "value [unit in the curve name]", "predicted power P [W]")
    finite = np.isfinite(power)
    np.testing.assert_allclose(t[finite], [HOP * k / 1e9 for k in range(3, 11)], rtol=1e-12)
    np.testing.assert_array_equal(power[finite], [float(dict(v)["power [W]"]) for v in squeal])
    _, force, _ = curve_points(rows, "t [s]", "value [unit in the curve name]", "optimal normal force [N]")
    np.testing.assert_array_equal(force[np.isfinite(force)], [float(dict(v)["optimal_normal_force [N]"])
                                                              for v in squeal])
    # Operating points on the e_d(f_s) curve of the physics core at the run's (median) r, ζ, γ.
    _, rows = read_csv(tmp_path / "report_operating_points.csv")
    labels = {r["curve"] for r in rows if r["kind"] == "curve"}
    (points_label,) = [label for label in labels if label.startswith("squeal windows")]
    (curve_label,) = [label for label in labels if label.startswith("e_d(f_s) at")]
    f_s, e_d, _ = curve_points(rows, "f_s", "e_d", points_label)
    np.testing.assert_array_equal(f_s, [float(dict(v)["normalized_friction"]) for v in squeal])
    np.testing.assert_array_equal(e_d, [float(dict(v)["normalized_energy"]) for v in squeal])
    r = float(np.median([float(dict(v)["frequency_ratio"]) for v in squeal]))
    f_curve, e_curve, _ = curve_points(rows, "f_s", "e_d", curve_label)
    for x, e in zip(f_curve[::10], e_curve[::10], strict=True):
        assert e == pytest.approx(solve_steady_state(OperatingPoint(x, 0.7, r, 0.01)).e_d, rel=EXACT)
    # The points lie on their own curves; the run's r differs from the median by < 0.4 %, so they lie close to it.
    assert np.interp(f_s, f_curve, e_curve) == pytest.approx(e_d, rel=0.02)
    _, windows = read_csv(tmp_path / "report_windows.csv")
    assert len(windows) == 14


def test_report_of_something_else_exits_2(tmp_path, capsys):
    assert main(["report", str(tmp_path / "missing"), "--out", str(tmp_path / "out")]) == 2
    assert "missing: no such bag" in capsys.readouterr().err


@pytest.mark.parametrize("bad", [0, -1, 1.5, True])
def test_operating_points_refuse_max_groups_below_one(output_bag, bad):
    from frictiondamper_ros.analysis import read_diagnostics
    from frictiondamper_ros.charts.report import report_operating_points

    records = read_diagnostics(output_bag)
    message = rf"^max_groups must be an integer in \[1, inf\), got {bad!r}$"
    with pytest.raises(ValueError, match=message):
        report_operating_points(records, max_groups=bad)
    with pytest.raises(ValueError, match=message):  # checked first: also without any prediction to draw
        report_operating_points([], max_groups=bad)
    assert len(report_operating_points(records, max_groups=1).markers) == 1
