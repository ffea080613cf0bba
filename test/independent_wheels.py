"""Wheels simulated by code independent of the project's coupled simulator (a plain fixed-step semi-implicit Euler,
the ring's contact a stiff Jenkins element), with friction laws the calibration's model does not have: a falling
creep curve exciting the wheel instead of van der Pol, and a ring whose friction falls with the slip velocity.
Output: the per-window series the identification takes (SI units).

Against the project's simulator with the model's own laws (van der Pol, Coulomb, γ = 1, ζ_n 0.003, 100 N) the
plateau amplitude is 0.9 % low at 400 steps per cycle (1.3 % at 200): first-order stick/slip transitions and the
contact's compliance; the calibration's 1 % criterion takes that."""

from __future__ import annotations

import math

import numpy as np

M, F_W, ZETA_W = 20.0, 3200.0, 0.001  # the wheel mode (as test/calibration_runs.WHEEL)
RING_MASS, F_RING = 2.0, 800.0  # the ring (as calibration_runs.known)
#: tanh smoothing velocity of the creep curve [m/s] (where the wheel's slip V0 + u̇ reverses)
SMOOTHING = 2e-4


def creep_friction(velocity: float, peak: float, floor: float, scale: float) -> float:
    """μ(v) = (floor + (peak − floor) e^{−|v|/scale}) tanh(v/ε): friction falling with the sliding speed."""
    return (floor + (peak - floor) * math.exp(-abs(velocity) / scale)) * math.tanh(velocity / SMOOTHING)


def simulate(schedule, duration: float, hop: float, creep, ring=(0.3, 0.3, 1.0),
             initial_amplitude: float = 1e-8, steps_per_cycle: int = 400):
    """(time, amplitude, frequency, force) per window of ``hop`` [s].

    ``creep``: a tuple (load Q [N], μ peak, μ floor, scale [m/s], creep velocity V0 [m/s]) drives the wheel with
    −Q (μ(V0 + u̇) − μ(V0)); a pair (ζ_n, v_s [m/s]) with the model's van der Pol c_n u̇ (1 − u̇²/v_s²) instead.
    ``ring``: (μs, μd, v0 [m/s]) of the ring's contact, μ(v) = μd + (μs − μd) e^{−|v|/v0} (v0 large: Coulomb).
    ``schedule``: [(t, N), ...] the normal force on the ring [N].
    """
    w = 2.0 * math.pi * F_W
    k_w, c_w = M * w * w, 2.0 * ZETA_W * M * w
    k_r = RING_MASS * (2.0 * math.pi * F_RING) ** 2
    if len(creep) == 2:
        c_n, v_s = 2.0 * creep[0] * M * w, creep[1]
        def excite(du):
            return c_n * du * (1.0 - du * du / (v_s * v_s))
    else:
        q, mu_p, mu_f, scale, v0 = creep
        offset = creep_friction(v0, mu_p, mu_f, scale)
        def excite(du):
            return -q * (creep_friction(v0 + du, mu_p, mu_f, scale) - offset)
    r_s, r_d, r_v = ring
    # the ring's contact: a stiff tangential spring k_c (contact frequency 120 kHz) with a slip offset z reset
    # whenever its force exceeds μ(v_rel) N (a Jenkins element: stick without a velocity threshold)
    k_c = RING_MASS * (2.0 * math.pi * 120000.0) ** 2
    dt = 1.0 / (F_W * steps_per_cycle)
    u, du, y, dy, z = 0.0, w * initial_amplitude, 0.0, 0.0, 0.0
    per_window = round(hop / dt)
    rows, t, pending, force = [], 0.0, list(schedule[1:]), schedule[0][1]
    while t < duration - 1e-9:
        if pending and t >= pending[0][0] - 1e-9:
            force = pending.pop(0)[1]
        trace = np.empty(per_window)
        for i in range(per_window):  # semi-implicit Euler: velocities first, then positions
            excitation = excite(du)
            contact = k_c * (u - y - z)
            du += dt * (excitation - contact - c_w * du - k_w * u) / M
            dy += dt * (contact - k_r * y) / RING_MASS
            u += dt * du
            y += dt * dy
            limit = force * (r_d + (r_s - r_d) * math.exp(-abs(du - dy) / r_v))
            trial = k_c * (u - y - z)
            if abs(trial) > limit:
                z = u - y - math.copysign(limit, trial) / k_c
            trace[i] = u
        t += per_window * dt
        centred = trace - trace.mean()
        crossings = np.flatnonzero((centred[:-1] < 0.0) & (centred[1:] >= 0.0))
        frequency = (crossings.size - 1) / ((crossings[-1] - crossings[0]) * dt) if crossings.size > 2 else math.nan
        # the first harmonic's amplitude over whole cycles (what the monitor's tone estimator reports)
        cycles = centred[crossings[0]:crossings[-1]] if crossings.size > 2 else centred
        phase = np.exp(-2j * math.pi * frequency * dt * np.arange(cycles.size)) if crossings.size > 2 else 0.0
        amplitude = 2.0 * abs(np.mean(cycles * phase)) if crossings.size > 2 else math.sqrt(2.0) * np.std(centred)
        rows.append((t - 0.5 * hop, float(amplitude), frequency, force))
    return np.array(rows).T
