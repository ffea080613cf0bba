"""Closed loop: the rig's real-time factor (reference wheel, 51.2 kHz, one process, CPU time) and the monitor's CPU
per second of data with control + growth rate enabled against disabled (ROS-free pipeline, the same chunks)."""

import time

from frictiondamper_ros.monitor import MonitorConfig, MonitorPipeline
from frictiondamper_ros.monitor.control import ForceController
from frictiondamper_ros.monitor.growth import GrowthTracker
from frictiondamper_ros.monitor.outputs import output_payloads, status_identity
from frictiondamper_ros.scenario.rig import RigConfig, WheelRig

rig = WheelRig(RigConfig.from_parameters({}))
t0 = time.process_time()
chunks = [rig.next_chunk() for _ in range(150)]
sim = time.process_time() - t0
print(f"rig (reference wheel, 51.2 kHz, in one process): RTF {150*0.02/sim:.2f} (CPU time)")
cfg = MonitorConfig.from_parameters({"damper.damping_ratio": 0.0, "control.enabled": True})
ident = status_identity()
for control in (False, True, False, True):
    g, c = GrowthTracker(), ForceController(cfg.control)
    t0 = time.process_time()
    for rep in range(3):
        p = MonitorPipeline(cfg)
        for ch in chunks:
            for r in p.process_chunk(ch.acceleration, round((rep * 10 + ch.end_time) * 1e9)):
                gr = g.observe(r)
                optimum = r.prediction.optimal_normal_force if r.publishable else None
                regime = r.prediction.regime if r.publishable else None
                d = c.update(r.stamp_ns, optimum, regime, 20.0) if control else None
                output_payloads(r, ident, growth=gr, control=d)
    cpu = time.process_time() - t0
    print(f"control {control}: monitor CPU {cpu / (3*150*0.02) * 100:.1f} % of one core")
