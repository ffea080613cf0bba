"""Event-driven simulation of the coupled wheel + ring model (SI units), streaming-friendly.

Integration scheme (see the package docstring for the equations): within a phase (ring slipping with friction sign
σ = ±1, or stuck to the wheel) the linear part — masses, springs, dashpots, the linear term c_n u̇ of the van der
Pol force and the constant friction or stick-offset force — is propagated exactly by the closed-form 2 × 2
propagators of :class:`~.model.Oscillator`, computed once per step length. The cubic van der Pol term
−c_n u̇³ / v_s² is a Strang splitting around it: half a step of u̇' = −κ u̇³ (solved exactly,
u̇ ← u̇ / √(1 + 2κ u̇² t)), a full linear step, another half kick. The scheme is second order in the step and exact
when v_s = ∞ (and for the driven, moving-base case). Switching: after each step the event function — σ (u̇ − ẏ)
while slipping, μs N − |F_c| while stuck — is checked for a sign change; an event is located on the sub-step map
by a bracketed Newton iteration to :data:`EVENT_TIME_TOLERANCE` of a wheel period, the phase switched, and the
step finished in the new phase, so samples stay on the grid.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from frictiondamper_ros.physics.coupled.model import CoupledSystem, Oscillator, require_below_nyquist
from frictiondamper_ros.physics.dimensional import Damper, Excitation
from frictiondamper_ros.physics.parameters import require_in_range

__all__ = ["EVENT_TIME_TOLERANCE", "CoupledSamples", "CoupledSimulator", "CoupledState", "WheelCycle"]

#: Switching instants are located to this fraction of a wheel period (Newton step or bracket width).
EVENT_TIME_TOLERANCE = 1e-13
#: Phase codes of :class:`CoupledState`: the ring sticks to the wheel, or slips with friction sign σ.
STICK = 0


@dataclass(frozen=True)
class CoupledState:
    """Instantaneous state: time [s], wheel u [m], u̇ [m/s], ring y [m], ẏ [m/s], phase (0 stick, ±1 slip σ)."""

    time: float
    wheel_displacement: float
    wheel_velocity: float
    ring_displacement: float
    ring_velocity: float
    phase: int


@dataclass(frozen=True, eq=False)
class CoupledSamples:
    """Samples of one :meth:`CoupledSimulator.advance` call, at its sample rate (the first one period after start).

    Attributes
    ----------
    time : numpy.ndarray
        [s]
    wheel_displacement, wheel_velocity, wheel_acceleration : numpy.ndarray
        u [m], u̇ [m/s], ü [m/s²] (the accelerometer signal).
    ring_displacement, ring_velocity : numpy.ndarray
        y [m], ẏ [m/s].
    phase : numpy.ndarray
        int8: 0 while stuck, ±1 slip sign σ = sign(u̇ − ẏ).
    friction_energy : float
        Energy dissipated by ring friction during the call [J].
    """

    time: np.ndarray
    wheel_displacement: np.ndarray
    wheel_velocity: np.ndarray
    wheel_acceleration: np.ndarray
    ring_displacement: np.ndarray
    ring_velocity: np.ndarray
    phase: np.ndarray
    friction_energy: float


@dataclass(frozen=True)
class WheelCycle:
    """One wheel cycle, from a displacement peak to the next (peaks located by cubic Hermite interpolation).

    Attributes
    ----------
    end_time : float
        Time of the closing peak [s].
    period : float
        [s]
    amplitude : float
        Half the peak-to-trough displacement [m].
    friction_energy : float
        Ring friction dissipation over the cycle [J].
    """

    end_time: float
    period: float
    amplitude: float
    friction_energy: float


def _hermite(x0: float, d0: float, x1: float, d1: float, tau: float, theta: float) -> float:
    """Cubic Hermite interpolant through (0, x0, d0), (tau, x1, d1), at fraction ``theta`` of tau."""
    t2, t3 = theta * theta, theta * theta * theta
    return ((2 * t3 - 3 * t2 + 1) * x0 + (t3 - 2 * t2 + theta) * tau * d0 + (-2 * t3 + 3 * t2) * x1
            + (t3 - t2) * tau * d1)


def _hermite_stationary(x0: float, d0: float, x1: float, d1: float, tau: float) -> float:
    """Fraction θ ∈ [0, 1] where the Hermite interpolant's derivative vanishes (d0, d1 of opposite signs)."""
    # derivative / tau: a θ² + b θ + c with the Hermite basis derivatives
    a = 6 * x0 + 3 * tau * d0 - 6 * x1 + 3 * tau * d1
    b = -6 * x0 - 4 * tau * d0 + 6 * x1 - 2 * tau * d1
    c = tau * d0
    if abs(a) < 1e-300:
        return min(1.0, max(0.0, -c / b))
    root = math.sqrt(max(b * b - 4 * a * c, 0.0))
    for theta in ((-b - root) / (2 * a), (-b + root) / (2 * a)):
        if -1e-9 <= theta <= 1 + 1e-9:
            return min(1.0, max(0.0, theta))
    return d0 / (d0 - d1)


def _hermite_root(g0: float, s0: float, g1: float, s1: float, tau: float) -> float:
    """Time in (0, tau) where the cubic Hermite interpolant of g (values g0 > 0 ≥ g1, slopes s0, s1) vanishes:
    three Newton iterations from regula falsi on the cubic; regula falsi itself if they leave the interval."""
    d0, d1, theta = tau * s0, tau * s1, g0 / (g0 - g1)
    for _ in range(3):
        t2 = theta * theta
        value = ((2 * theta - 3) * t2 + 1) * g0 + (t2 - 2 * theta + 1) * theta * d0 + (3 - 2 * theta) * t2 * g1 \
            + (t2 - theta) * theta * d1
        slope = 6 * (theta - 1) * theta * (g0 - g1) + (3 * t2 - 4 * theta + 1) * d0 + (3 * t2 - 2 * theta) * d1
        if slope == 0.0:
            break
        theta -= value / slope
        if not 0.0 < theta < 1.0:
            return tau * g0 / (g0 - g1)
    return tau * theta


class CoupledSimulator:
    """Wheel + ring, advanced in time by :meth:`advance` (state in, samples and dissipated energy out).

    Parameters
    ----------
    system : CoupledSystem
    steps_per_cycle : int
        Integration steps per wheel period 1/f_w (an upper bound: the step divides the sample period), ≥ 4.
    wheel_displacement, wheel_velocity : float
        Initial u [m], u̇ [m/s].
    ring_displacement, ring_velocity : float
        Initial y [m], ẏ [m/s].
    history : int
        Wheel cycles kept in :attr:`cycles`.
    """

    def __init__(self, system: CoupledSystem, *, steps_per_cycle: int = 32, wheel_displacement: float = 0.0,
                 wheel_velocity: float = 0.0, ring_displacement: float = 0.0, ring_velocity: float = 0.0,
                 history: int = 4096, _driven: bool = False) -> None:
        if not isinstance(system, CoupledSystem):
            raise ValueError(f"system must be a CoupledSystem, got {type(system).__name__}")
        self.system = system
        self.steps_per_cycle = int(require_in_range("steps_per_cycle", steps_per_cycle, 4, 1e6))
        self._driven = _driven
        self._t = 0.0
        self._u, self._v = float(wheel_displacement), float(wheel_velocity)
        self._y, self._yd = float(ring_displacement), float(ring_velocity)
        self._energy = 0.0
        self._offset = 0.0
        self._propagators: dict[float, tuple] = {}
        self._cycles: deque[WheelCycle] = deque(maxlen=int(history))
        self._last_peak: tuple[float, float, float] | None = None  # (time, displacement, energy)
        self._last_trough: float | None = None
        self._set_constants(system.normal_force)
        self._phase = 1 if self._v > self._yd else -1
        if self._v == self._yd:
            self._enter_contact()

    @classmethod
    def driven(cls, damper: Damper, excitation: Excitation, normal_force: float, *, steps_per_cycle: int = 32,
               history: int = 4096) -> CoupledSimulator:
        """The paper's moving base: the wheel held to u = X0 sin ωt (no reaction, no self-excitation)."""
        from frictiondamper_ros.physics.coupled.model import SelfExcitation, Wheel

        if not isinstance(excitation, Excitation):
            raise ValueError(f"excitation must be an Excitation, got {type(excitation).__name__}")
        wheel = Wheel(1.0, excitation.frequency, 0.0)
        system = CoupledSystem(wheel, SelfExcitation(0.0), damper, normal_force)
        return cls(system, steps_per_cycle=steps_per_cycle, wheel_velocity=excitation.velocity_amplitude,
                   history=history, _driven=True)

    # ---------------------------------------------------------------------------------------------------------
    # Public state

    @property
    def state(self) -> CoupledState:
        return CoupledState(self._t, self._u, self._v, self._y, self._yd, self._phase)

    @property
    def time(self) -> float:
        """[s]"""
        return self._t

    @property
    def friction_energy(self) -> float:
        """Ring friction dissipation since the start [J]."""
        return self._energy

    @property
    def cycles(self) -> tuple[WheelCycle, ...]:
        """The most recent completed wheel cycles, oldest first."""
        return tuple(self._cycles)

    @property
    def normal_force(self) -> float:
        """N [N]; settable between :meth:`advance` calls (an actuator)."""
        return self._normal_force

    @normal_force.setter
    def normal_force(self, value: float) -> None:
        self._set_constants(require_in_range("normal_force", value, 0.0, math.inf, low_inclusive=False,
                                             high_inclusive=False, unit="N"))
        if self._phase == STICK and abs(self._contact_force(self._u, self._v)) > self._static_limit:
            self._leave_contact()

    # ---------------------------------------------------------------------------------------------------------
    # Constants

    def _set_constants(self, normal_force: float) -> None:
        s = self.system
        m, M = s.damper.mass, s.wheel.modal_mass
        self._normal_force = normal_force
        self._kinetic = s.damper.dynamic_friction_coefficient * normal_force  # μd N [N]
        self._static_limit = s.damper.static_friction_coefficient * normal_force  # μs N [N]
        self._wheel_osc = s.wheel_oscillator if not self._driven else Oscillator(0.0, s.wheel.angular_frequency**2)
        self._ring_osc = s.ring_oscillator
        self._stick_osc = self._wheel_osc if self._driven else s.stick_oscillator
        self._reaction = 0.0 if self._driven else 1.0 / M  # wheel acceleration per newton of contact force
        self._stick_share = 0.0 if self._driven else 1.0 / (M + m)
        self._ring_mass, self._k, self._c = m, s.ring_stiffness, s.ring_damping_coefficient
        v_s, c_n = s.excitation.saturation_velocity, s.self_excitation_coefficient
        cubic = 0.0 if (self._driven or math.isinf(v_s)) else c_n / v_s**2
        self._kappa_slip, self._kappa_stick = cubic / M, cubic / (M + m)
        self._period = 1.0 / s.wheel.natural_frequency

    def _propagator_set(self, h: float) -> tuple:
        cached = self._propagators.get(h)
        if cached is None:
            cached = (self._wheel_osc.propagator(h), self._ring_osc.propagator(h), self._stick_osc.propagator(h))
            self._propagators[h] = cached
        return cached

    # ---------------------------------------------------------------------------------------------------------
    # Phase dynamics

    def _wheel_forcing(self) -> float:
        """Constant wheel acceleration of the current phase [m/s²]: −σ μd N / M, or −k d / (M + m) in stick."""
        if self._phase == STICK:
            return -self._k * self._offset * self._stick_share
        return -self._phase * self._kinetic * self._reaction

    def _acceleration(self, u: float, v: float, y: float, yd: float) -> tuple[float, float]:
        """(ü, ÿ) [m/s²] in the current phase."""
        if self._phase == STICK:
            osc = self._stick_osc
            acc = -osc.p * v - osc.q * u + self._wheel_forcing() - self._kappa_stick * v**3
            return acc, acc
        osc, ring = self._wheel_osc, self._ring_osc
        acc = -osc.p * v - osc.q * u + self._wheel_forcing() - self._kappa_slip * v**3
        return acc, -ring.p * yd - ring.q * y + self._phase * self._kinetic / self._ring_mass

    def _contact_force(self, u: float, v: float) -> float:
        """Force the contact must carry to keep the ring stuck at wheel state (u, u̇), y = u + d: m ü + c u̇ + k y."""
        previous, self._phase = self._phase, STICK
        acc, _ = self._acceleration(u, v, u + self._offset, v)
        self._phase = previous
        return self._ring_mass * acc + self._c * v + self._k * (u + self._offset)

    def _enter_contact(self) -> None:
        """Relative velocity is zero: stick if the contact can carry the force (|F_c| ≤ μs N), else slip on."""
        self._yd = self._v
        previous, self._offset = self._offset, self._y - self._u
        force = self._contact_force(self._u, self._v)
        if abs(force) <= self._static_limit:
            self._phase = STICK
        else:
            self._offset = previous
            self._phase = 1 if force > 0.0 else -1

    def _leave_contact(self) -> None:
        """|F_c| reached μs N: the ring slips, friction along the force it could no longer carry."""
        force = self._contact_force(self._u, self._v)
        self._y, self._yd = self._u + self._offset, self._v
        self._phase = 1 if force > 0.0 else -1

    def _event_value(self, u: float, v: float, y: float, yd: float) -> float:
        """Positive inside the current phase: σ (u̇ − ẏ) slipping, μs N − |F_c| stuck."""
        if self._phase == STICK:
            return self._static_limit - abs(self._contact_force(u, v))
        return self._phase * (v - yd)

    # ---------------------------------------------------------------------------------------------------------
    # Propagation

    def _substep(self, state: tuple[float, float, float, float], tau: float,
                 propagators: tuple | None = None) -> tuple[float, float, float, float]:
        """Strang step of length tau [s] in the current phase: half kick, exact linear step, half kick."""
        u, v, y, yd = state
        stuck = self._phase == STICK
        if propagators is None:
            wheel = ring = stick = None
            if stuck:
                stick = self._stick_osc.propagator(tau)
            else:
                wheel, ring = self._wheel_osc.propagator(tau), self._ring_osc.propagator(tau)
        else:
            wheel, ring, stick = propagators
        kappa = (self._kappa_stick if stuck else self._kappa_slip) * tau
        a = self._wheel_forcing()
        f11, f12, f21, f22, b1, b2 = stick if stuck else wheel
        if kappa:
            v = v / math.sqrt(1.0 + kappa * v * v)
        u, v = f11 * u + f12 * v + b1 * a, f21 * u + f22 * v + b2 * a
        if kappa:
            v = v / math.sqrt(1.0 + kappa * v * v)
        if stuck:
            return u, v, u + self._offset, v
        f11, f12, f21, f22, b1, b2 = ring
        ar = self._phase * self._kinetic / self._ring_mass
        return u, v, f11 * y + f12 * yd + b1 * ar, f21 * y + f22 * yd + b2 * ar

    def _event_slope(self, u: float, v: float, y: float, yd: float) -> float:
        """Time derivative of :meth:`_event_value` along the current phase's vector field [1/s × its unit]."""
        acc, ring_acc = self._acceleration(u, v, y, yd)
        if self._phase != STICK:
            return self._phase * (acc - ring_acc)
        osc = self._stick_osc
        jerk = -osc.p * acc - osc.q * v - 3.0 * self._kappa_stick * v * v * acc
        force = self._ring_mass * acc + self._c * v + self._k * (u + self._offset)
        return -math.copysign(1.0, force) * (self._ring_mass * jerk + self._c * acc + self._k * v)

    def _locate_event(self, start: tuple, end: tuple, tau: float, g_start: float,
                      g_end: float) -> tuple[float, tuple | None]:
        """Time in (0, tau] [s], and the state there if already computed, where the event function vanishes on
        the sub-step map. From the root of its cubic Hermite interpolant over the step (values and vector-field
        slopes at both ends), Newton on the vector field's slope (the sub-step map differs from the flow by
        O(κ h³): two or three iterations), kept inside the bracket [lo, hi], regula falsi when it leaves it.
        Converged (a Newton step ≤ the tolerance), the last iterate and its state are returned."""
        lo, hi, g_lo, g_hi = 0.0, tau, g_start, g_end
        tolerance = EVENT_TIME_TOLERANCE * self._period
        t = _hermite_root(g_start, self._event_slope(*start), g_end, self._event_slope(*end), tau)
        for _ in range(60):
            state = self._substep(start, t)
            g = self._event_value(*state)
            if g > 0.0:
                lo, g_lo = t, g
            else:
                hi, g_hi = t, g
            slope = self._event_slope(*state)
            step = -g / slope if slope != 0.0 else math.inf
            if hi - lo <= tolerance:
                return hi, None
            if abs(step) <= tolerance:
                return t, state
            t = t + step
            if not lo < t < hi:
                t = lo * g_hi / (g_hi - g_lo) - hi * g_lo / (g_hi - g_lo)
                if not lo < t < hi:
                    t = 0.5 * (lo + hi)
        return hi, None

    def _commit(self, start: tuple, end: tuple, tau: float) -> None:
        """Take the state ``end`` reached from ``start`` over tau [s]: energy, wheel extrema, time."""
        energy = self._energy
        if self._phase != STICK:
            self._energy += self._phase * self._kinetic * ((end[0] - end[2]) - (start[0] - start[2]))
        if (start[1] > 0.0) != (end[1] > 0.0):
            self._note_extremum(start, end, tau, energy)
        self._u, self._v, self._y, self._yd = end
        self._t += tau

    def _note_extremum(self, start: tuple, end: tuple, tau: float, energy: float) -> None:
        """Record a displacement peak or trough inside a step; a peak closes a :class:`WheelCycle`."""
        (u0, v0, y0, yd0), (u1, v1, y1, yd1) = start, end
        theta = _hermite_stationary(u0, v0, u1, v1, tau)
        extreme = _hermite(u0, v0, u1, v1, tau, theta)
        if v0 <= 0.0:  # − → +: a trough
            self._last_trough = extreme
            return
        if self._phase != STICK:
            slip = _hermite(u0 - y0, v0 - yd0, u1 - y1, v1 - yd1, tau, theta) - (u0 - y0)
            energy += self._phase * self._kinetic * slip
        time = self._t + theta * tau
        if self._last_peak is not None and self._last_trough is not None:
            t_prev, _, e_prev = self._last_peak
            self._cycles.append(WheelCycle(time, time - t_prev, 0.5 * (extreme - self._last_trough), energy - e_prev))
        self._last_peak = (time, extreme, energy)

    def _run_slipping(self, steps: int, h: float, propagators: tuple, record: list) -> int:
        """Full steps while the ring slips, until one would switch; returns the number taken (the hot loop).
        Every :attr:`_stride` steps the state is appended to ``record`` as (u, u̇, y, ẏ, phase)."""
        (w11, w12, w21, w22, wb1, wb2), (r11, r12, r21, r22, rb1, rb2), _ = propagators
        sigma = self._phase
        a, ar = wb1 * self._wheel_forcing(), rb1 * sigma * self._kinetic / self._ring_mass
        a2, ar2 = wb2 * self._wheel_forcing(), rb2 * sigma * self._kinetic / self._ring_mass
        kappa, work = self._kappa_slip * h, sigma * self._kinetic
        u, v, y, yd = self._u, self._v, self._y, self._yd
        energy, t0, done, countdown, stride, append = self._energy, self._t, 0, self._countdown, self._stride, \
            record.append
        while done < steps:
            u0, v0, y0, yd0 = u, v, y, yd
            if kappa:
                v = v / math.sqrt(1.0 + kappa * v * v)
            u, v = w11 * u + w12 * v + a, w21 * u + w22 * v + a2
            if kappa:
                v = v / math.sqrt(1.0 + kappa * v * v)
            y, yd = r11 * y + r12 * yd + ar, r21 * y + r22 * yd + ar2
            if sigma * (v - yd) <= 0.0:
                u, v, y, yd = u0, v0, y0, yd0
                break
            if (v0 > 0.0) != (v > 0.0):
                self._t, self._energy = t0 + done * h, energy
                self._note_extremum((u0, v0, y0, yd0), (u, v, y, yd), h, energy)
            energy += work * ((u - y) - (u0 - y0))
            done += 1
            countdown -= 1
            if not countdown:
                append((u, v, y, yd, sigma))
                countdown = stride
        self._u, self._v, self._y, self._yd = u, v, y, yd
        self._t, self._energy, self._countdown = t0 + done * h, energy, countdown
        return done

    def _run_stuck(self, steps: int, h: float, propagators: tuple, record: list) -> int:
        """Full steps while the ring sticks, until |F_c| would exceed μs N; returns the number taken (samples as
        in :meth:`_run_slipping`)."""
        f11, f12, f21, f22, b1, b2 = propagators[2]
        force = self._wheel_forcing()
        a, a2 = b1 * force, b2 * force
        osc, kappa, cubic = self._stick_osc, self._kappa_stick * h, self._kappa_stick
        m, c, k, d, limit = self._ring_mass, self._c, self._k, self._offset, self._static_limit
        u, v, t0, done, countdown, stride, append = self._u, self._v, self._t, 0, self._countdown, self._stride, \
            record.append
        while done < steps:
            u0, v0 = u, v
            if kappa:
                v = v / math.sqrt(1.0 + kappa * v * v)
            u, v = f11 * u + f12 * v + a, f21 * u + f22 * v + a2
            if kappa:
                v = v / math.sqrt(1.0 + kappa * v * v)
            acc = -osc.p * v - osc.q * u + force - cubic * v * v * v
            if abs(m * acc + c * v + k * (u + d)) > limit:
                u, v = u0, v0
                break
            if (v0 > 0.0) != (v > 0.0):
                self._t = t0 + done * h
                self._note_extremum((u0, v0, u0 + d, v0), (u, v, u + d, v), h, self._energy)
            done += 1
            countdown -= 1
            if not countdown:
                append((u, v, u + d, v, STICK))
                countdown = stride
        self._u, self._v, self._y, self._yd = u, v, u + d, v
        self._t, self._countdown = t0 + done * h, countdown
        return done

    def _step_with_events(self, h: float, propagators: tuple) -> None:
        """One step of length h [s] through however many switches it contains (at most 16)."""
        remaining, full = h, True
        for _ in range(16):
            start = (self._u, self._v, self._y, self._yd)
            end = self._substep(start, remaining, propagators if full else None)
            g_end = self._event_value(*end)
            if g_end > 0.0 or remaining <= 1e-12 * h:
                self._commit(start, end, remaining)
                return
            t_event, state = self._locate_event(start, end, remaining, self._event_value(*start), g_end)
            self._commit(start, self._substep(start, t_event) if state is None else state, t_event)
            remaining, full = remaining - t_event, False
            if self._phase == STICK:
                self._leave_contact()
            else:
                self._enter_contact()
        raise RuntimeError(f"more than 16 stick/slip switches in one step of {h:.3g} s at t = {self._t:.9g} s: "
                           "increase steps_per_cycle")

    def _advance_steps(self, steps: int, h: float, propagators: tuple, record: list) -> None:
        while steps > 0:
            run = self._run_stuck if self._phase == STICK else self._run_slipping
            steps -= run(steps, h, propagators, record)
            if steps > 0:
                self._step_with_events(h, propagators)
                steps -= 1
                self._countdown -= 1
                if not self._countdown:
                    record.append((self._u, self._v, self._y, self._yd, self._phase))
                    self._countdown = self._stride

    def _wheel_accelerations(self, u: np.ndarray, v: np.ndarray, y: np.ndarray, phase: np.ndarray) -> np.ndarray:
        """ü [m/s²] of sampled states, vectorised (:meth:`_acceleration` of each sample's phase)."""
        slip, stick = self._wheel_osc, self._stick_osc
        sliding = -slip.p * v - slip.q * u - phase * self._kinetic * self._reaction - self._kappa_slip * v**3
        stuck = -stick.p * v - stick.q * u - self._k * (y - u) * self._stick_share - self._kappa_stick * v**3
        return np.where(phase == STICK, stuck, sliding)

    def advance(self, duration: float, sample_rate: float) -> CoupledSamples:
        """Advance by ``duration`` [s] and return the state sampled at ``sample_rate`` [Hz].

        The integration step is the largest divisor of the sample period not above 1 / (f_w · steps_per_cycle);
        round(duration × sample_rate) samples are returned, the first one sample period after the current time.
        """
        rate = require_below_nyquist(self.system.wheel, sample_rate)
        samples = round(require_in_range("duration", duration, 0.0, math.inf, high_inclusive=False, unit="s")
                        * rate)
        dt = 1.0 / rate
        substeps = max(1, math.ceil(dt * self.system.wheel.natural_frequency * self.steps_per_cycle - 1e-9))
        h = dt / substeps
        self._stride = self._countdown = substeps
        energy0, t0, record = self._energy, self._t, []
        self._advance_steps(samples * substeps, h, self._propagator_set(h), record)
        u, v, y, yd, phase = np.array(record, dtype=float).reshape(samples, 5).T
        acc = self._wheel_accelerations(u, v, y, phase)
        return CoupledSamples(t0 + dt * np.arange(1, samples + 1), u, v, acc, y, yd, phase.astype(np.int8),
                              self._energy - energy0)
