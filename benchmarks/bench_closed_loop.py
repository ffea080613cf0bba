"""Closed loop: the rig's real-time factor (reference wheel, 51.2 kHz, one process, CPU time) and the monitor's CPU
per second of data with control enabled against disabled: a ROS-free
:class:`~frictiondamper_ros.monitor.session.MonitorSession` (growth, control and outputs as the node runs them),
the same chunks for both."""

import time

from frictiondamper_ros.monitor import MonitorConfig
from frictiondamper_ros.monitor.session import MonitorSession
from frictiondamper_ros.scenario.rig import RigConfig, WheelRig

CHUNKS = 150
REPEATS = 3

rig = WheelRig(RigConfig.from_parameters({}))
t0 = time.process_time()
chunks = [rig.next_chunk() for _ in range(CHUNKS)]
sim = time.process_time() - t0
data_seconds = CHUNKS * chunks[0].end_time  # the first chunk ends one chunk duration in
print(f"rig (reference wheel, 51.2 kHz, in one process): RTF {data_seconds / sim:.2f} (CPU time)")
for control in (False, True, False, True):
    config = MonitorConfig.from_parameters({"damper.damping_ratio": 0.0, "control.enabled": control})
    t0 = time.process_time()
    for rep in range(REPEATS):
        offset_ns = round(rep * 10e9)  # each repeat on a timeline of its own, as a new recording
        session = MonitorSession(config, start_ns=offset_ns + round(chunks[0].end_time * 1e9))
        for chunk in chunks:
            time_ns = offset_ns + round(chunk.end_time * 1e9)
            session.advance(time_ns)
            session.process_chunk(chunk.acceleration, time_ns)
    cpu = time.process_time() - t0
    print(f"control {control}: monitor session CPU {cpu / (REPEATS * data_seconds) * 100:.1f} % of one core")
