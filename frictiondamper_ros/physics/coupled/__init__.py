"""Coupled wheel + ring damper: does a normal force stop the squeal? (SI units, no ROS.)

The paper (López, Busturia & Nijmeijer 2004) prescribes the wheel's motion; here the wheel is a mode of its own and
the ring's friction acts back on it.

Equations (u wheel modal displacement at the ring [m], y ring displacement [m], σ = sign(u̇ − ẏ)):

    wheel   M ü + c_w u̇ + K u = F_vdp(u̇) − F_c,      K = M ω_w²,  c_w = 2 ζ_w M ω_w
    ring    m ÿ + c ẏ + k y   = F_c,                 k = m ω_n²,  c = 2 ζ m ω_n (the paper's ring, Sec. 4)
    self-excitation (van der Pol)  F_vdp = c_n u̇ (1 − u̇² / v_s²),  c_n = 2 ζ_n M ω_w
    slip    F_c = σ μd N
    stick   ẏ = u̇, y = u + d (d fixed at lock-up): (M + m) ü + (c_w + c − c_n) u̇ + (K + k) u = −k d − c_n u̇³/v_s²,
            held while |F_c| = |m ü + c u̇ + k y| ≤ μs N; on exit the ring slips with σ = sign(F_c).
    lock-up at u̇ = ẏ: stick if the force the contact must carry is ≤ μs N, else slip on with σ = sign(F_c).

Choices: one wheel mode and one ring mode (the paper's mode-to-mode interaction); the ring's spring and dashpot go to
the fixed frame, as in the paper's Fig. 2(b); the contact carries only the friction force (no normal dynamics);
static arrest (stick whenever the contact can carry it), which is the paper's stick-slip branch where its γ < 1
regime is "uncertain". The van der Pol form is the required saturating self-excitation; its work per harmonic
cycle is π c_n ω X² (1 − ¾ (ωX)² / v_s²). A falling creep-force characteristic is not implemented.

Modules: :mod:`.model` (parameters, validation, the exact phase propagators, from the kernel's
:func:`~frictiondamper_ros.physics.kernel.oscillator_basis`), :mod:`.simulation`
(:class:`CoupledSimulator`, streaming: ``advance(duration, sample_rate)`` → samples + friction energy),
:mod:`.reaction` (the ring's first-harmonic reaction and the loaded wheel frequency), :mod:`.balance` (the
paper's closed forms in the harmonic energy balance, limit cycles and stability, the suppression condition),
:mod:`.runs` (simulated counterparts: settled cycles, moving-base comparison, force tracking).
"""

from frictiondamper_ros.physics.coupled.balance import (
    PredictedLimitCycle,
    SuppressionCondition,
    SuppressionPoint,
    checked_suppression_point,
    energy_surplus,
    free_squeal_amplitude,
    predicted_limit_cycles,
    simulated_suppression_point,
    suppression_condition,
    suppression_point,
    with_normal_force,
)
from frictiondamper_ros.physics.coupled.identification import (
    CONSISTENT,
    HELD,
    IDENTIFIED,
    MIN_EVENT_SNR,
    MISMATCH,
    NOT_CHECKED,
    NOT_IDENTIFIABLE,
    POOR_FIT,
    Calibration,
    Estimate,
    FitQuality,
    FrictionLawCheck,
    KnownParameters,
    Plateau,
    Predictions,
    SquealEvent,
    WindowSeries,
    calibrated_predictions,
    identify,
    onset_amplitude,
)
from frictiondamper_ros.physics.coupled.model import (
    CoupledSystem,
    SelfExcitation,
    Wheel,
    energy_input_per_cycle,
    require_below_nyquist,
)
from frictiondamper_ros.physics.coupled.runs import (
    MovingBaseComparison,
    SimulatedLimitCycle,
    TrackingRun,
    compare_moving_base,
    settle,
    simulate_limit_cycle,
    track_optimal_force,
)
from frictiondamper_ros.physics.coupled.simulation import CoupledSamples, CoupledSimulator, CoupledState, WheelCycle
from frictiondamper_ros.physics.dimensional import Damper

#: The reference wheel of the issue: 3.2 kHz, M/m = 10 with the configuration's 2 kg ring, ζ_w = 0.1 %, net
#: negative damping 0.3 %, saturating at 50 mm/s (a bare-wheel squeal of ≈ 2.5 µm).
REFERENCE_WHEEL = Wheel(modal_mass=20.0, natural_frequency=3200.0, damping_ratio=0.001)
REFERENCE_EXCITATION = SelfExcitation(negative_damping_ratio=0.004, saturation_velocity=0.05)
#: The ring of the README's coupled results: config/squeal_monitor.yaml's 2 kg, 800 Hz ring with ζ = 0.
REFERENCE_RING = Damper(2.0, 800.0, 0.0, 0.5, 0.35)

__all__ = [
    "CONSISTENT",
    "HELD",
    "IDENTIFIED",
    "MIN_EVENT_SNR",
    "MISMATCH",
    "NOT_CHECKED",
    "NOT_IDENTIFIABLE",
    "POOR_FIT",
    "REFERENCE_EXCITATION",
    "REFERENCE_RING",
    "REFERENCE_WHEEL",
    "Calibration",
    "CoupledSamples",
    "CoupledSimulator",
    "CoupledState",
    "CoupledSystem",
    "Estimate",
    "FitQuality",
    "FrictionLawCheck",
    "KnownParameters",
    "MovingBaseComparison",
    "Plateau",
    "PredictedLimitCycle",
    "Predictions",
    "SelfExcitation",
    "SimulatedLimitCycle",
    "SquealEvent",
    "SuppressionCondition",
    "SuppressionPoint",
    "TrackingRun",
    "Wheel",
    "WheelCycle",
    "WindowSeries",
    "calibrated_predictions",
    "checked_suppression_point",
    "compare_moving_base",
    "energy_input_per_cycle",
    "energy_surplus",
    "free_squeal_amplitude",
    "identify",
    "onset_amplitude",
    "predicted_limit_cycles",
    "require_below_nyquist",
    "settle",
    "simulate_limit_cycle",
    "simulated_suppression_point",
    "suppression_condition",
    "suppression_point",
    "track_optimal_force",
    "with_normal_force",
]
