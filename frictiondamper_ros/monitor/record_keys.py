"""The keys of the monitor's records, defined once (ROS-free).

Every window record (``~/windows``) and periodic status (``/diagnostics``) is a list of (key, value) strings; these
are the keys, with their SI unit in brackets. The node and offline analysis write them
(:meth:`MonitorResult.key_values <frictiondamper_ros.monitor.pipeline.MonitorResult.key_values>`, the growth and
control stages, :mod:`frictiondamper_ros.monitor.status`); the CSV summary, the Parquet results, the reports and the
closed-loop summary read them by these names.
"""

from __future__ import annotations

KIND = "kind"
SQUEAL = "squeal"
TONALITY = "tonality [dB]"
NOISE_STD = "noise_std"
UNRESOLVED = "unresolved"

# Per wheel mode, under the prefix of mode_key().
FREQUENCY = "frequency [Hz]"
FREQUENCY_STD = "frequency_std [Hz]"
AMPLITUDE = "amplitude"  # in the measured quantity's unit
AMPLITUDE_STD = "amplitude_std"
DISPLACEMENT_AMPLITUDE = "displacement_amplitude [m]"
DISPLACEMENT_AMPLITUDE_STD = "displacement_amplitude_std [m]"
SNR = "snr [dB]"

# The damper model.
REGIME = "regime"
NORMALIZED_FRICTION = "normalized_friction"  # f_s
FREQUENCY_RATIO = "frequency_ratio"  # r
DAMPING_RATIO = "damping_ratio"  # zeta
FRICTION_RATIO = "friction_ratio"  # gamma
NORMALIZED_ENERGY = "normalized_energy"  # e_d
ENERGY_PER_CYCLE = "energy_per_cycle [J]"
POWER = "power [W]"
OPTIMAL_NORMAL_FORCE = "optimal_normal_force [N]"
MAX_POWER = "max_power [W]"
FULL_STICK_NORMAL_FORCE = "full_stick_normal_force [N]"
SLIDING_ONSET_NORMAL_FORCE = "sliding_onset_normal_force [N]"
SLIDING_ENERGY_PER_CYCLE = "sliding_branch_energy_per_cycle [J]"
SLIDING_POWER = "sliding_branch_power [W]"
ENERGY_PER_CYCLE_STD = "energy_per_cycle_std [J]"
POWER_STD = "power_std [W]"
OPTIMAL_NORMAL_FORCE_STD = "optimal_normal_force_std [N]"
MAX_POWER_STD = "max_power_std [W]"

# The stream counters.
SEQUENCE_NUMBER = "sequence_number"
CHUNKS_RECEIVED = "chunks_received"
DROPPED_CHUNKS = "dropped_chunks"
REJECTED_CHUNKS = "rejected_chunks"
LOST_CHUNKS = "lost_chunks"
GAPS = "gaps"
STREAM_RESTARTS = "stream_restarts"
WINDOWS_ANALYSED = "windows_analysed"
WINDOWS_REJECTED = "windows_rejected"

# Growth and control.
GROWTH_RATE = "growth_rate [1/s]"
GROWTH_RATE_STD = "growth_rate_std [1/s]"
GROWTH_WINDOWS = "growth_windows"
GROWTH_SPAN = "growth_span [s]"
CONTROL_ACTION = "control.action"
NORMAL_FORCE_COMMAND = "normal_force_command [N]"
CONTROL_TARGET = "control.target [N]"

# The periodic status.
PERIOD = "period [s]"
REJECTED_CHUNKS_IN_PERIOD = "rejected_chunks_in_period"
LATEST_SQUEAL_STAMP = "latest_squeal_stamp [s]"


def mode_key(index: int, key: str) -> str:
    """The key of wheel mode ``index`` (0: the strongest): ``mode_key(0, FREQUENCY)`` is ``"mode0.frequency [Hz]"``."""
    return f"mode{index}.{key}"
