"""Ground truth of the bundled recordings and the checks every replay path (offline, DDS) must pass."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from frictiondamper_ros.analysis import DiagnosticRecord, vibration_chunks
from frictiondamper_ros.analysis.diagnostics import record_of
from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.reader import BagReader
from frictiondamper_ros.monitor import MonitorConfig, MonitorPipeline
from frictiondamper_ros.physics.dimensional import Excitation, predict

ROOT = Path(__file__).resolve().parents[1]
#: The synthetic recordings with /truth topics (`simulate`'s). The wheel rig's runs have /rig topics instead:
#: bags/closed_loop is checked by test_closed_loop, bags/calibration by test_cli_calibrate.
RIG_RUNS = ("closed_loop", "calibration")
BAGS = sorted(p.name for p in (ROOT / "bags").iterdir() if p.is_dir() and p.name not in RIG_RUNS)
#: σ multiple for the per-window checks: every window of every bag must pass, so a few-σ excursion must not fail
#: (about 1,000 windows are checked in all; 5 σ is exceeded with probability ~6e-7 per Gaussian draw).
K_SIGMA = 5.0


@dataclass(frozen=True)
class Truth:
    """Per-chunk ground truth of a recording, at chunk centres (the scenario simulator's definition)."""

    centre_ns: np.ndarray
    squeal: np.ndarray
    frequency: np.ndarray  # strongest mode [Hz]
    displacement_amplitude: np.ndarray  # its X0 [m]
    mode_amplitudes: np.ndarray  # (chunks, modes) acceleration amplitudes [m/s²]
    start_ns: int
    chunk_end_ns: np.ndarray  # log (= publish) times of the /vibration chunks: their last samples

    def intervals(self) -> list[tuple[int, int]]:
        """(first, last) chunk centres of each run of squealing chunks."""
        runs, start = [], None
        for k, flag in enumerate([*self.squeal.tolist(), False]):
            if flag and start is None:
                start = k
            if not flag and start is not None:
                runs.append((int(self.centre_ns[start]), int(self.centre_ns[k - 1])))
                start = None
        return runs

    def over(self, start_ns: float, end_ns: float) -> slice:
        return slice(int(np.searchsorted(self.centre_ns, start_ns)), int(np.searchsorted(self.centre_ns, end_ns)))


def load_truth(bag: str | Path) -> Truth:
    columns: dict[str, dict[int, float]] = {}
    with BagReader(bag) as reader:
        start_ns = reader.start_time_ns
        chunk_end_ns = np.array([m.log_time_ns for m in reader.messages(topics=["/vibration"], deserialize=False)])
        truth_topics = [t for t in reader.topics if t.startswith("/truth/")]
        decoders = {t: cdr.decode_boolean if reader.topics[t].type_name == "std_msgs/msg/Bool" else cdr.decode_float64
                    for t in truth_topics}
        for item in reader.messages(topics=truth_topics, deserialize=False):  # bytes: no ROS needed
            columns.setdefault(item.topic, {})[item.publish_time_ns] = float(decoders[item.topic](item.data))
    centres = np.array(sorted(columns["/truth/frequency"]))
    mode_topics = sorted(t for t in columns if t.startswith("/truth/modes/") and t.endswith("/amplitude"))

    def column(topic):
        return np.array([columns[topic][c] for c in centres])

    return Truth(centre_ns=centres, squeal=column("/truth/squeal").astype(bool),
                 frequency=column("/truth/frequency"), displacement_amplitude=column("/truth/displacement_amplitude"),
                 mode_amplitudes=np.stack([column(t) for t in mode_topics], axis=1) if mode_topics
                 else np.zeros((centres.size, 0)), start_ns=start_ns, chunk_end_ns=chunk_end_ns)


def offline_records(bag: str | Path, config: MonitorConfig, skip_chunks: int = 0) -> list[DiagnosticRecord]:
    """The records an offline replay of ``bag`` gives when its first ``skip_chunks`` chunks are left out."""
    pipeline = MonitorPipeline(config)
    records = []
    for index, chunk in enumerate(vibration_chunks(bag)):
        if index >= skip_chunks:
            records += [record_of(r) for r in pipeline.process_chunk(*chunk)]
    return records


def chunks_missed_at_start(records: list[DiagnosticRecord]) -> int:
    """Chunks published before a live node received its first one (a subscription still matching when the player
    started): the first window's publication sequence number minus the chunks the node had received by then."""
    first = next(r for r in records if r.values.get("kind") == "window")
    return int(first.values["sequence_number"]) - int(first.values["chunks_received"])


def on_recording_clock(records: list[DiagnosticRecord], truth: Truth,
                       reference: list[DiagnosticRecord]) -> list[DiagnosticRecord]:
    """Records of a live replay restamped on the recording's clock, and matched with the offline replay's.

    The node stamps a window with the DDS source time of the chunk completing it, which on a loaded machine trails
    the recording's schedule by tens of ms. It also reports that chunk's publication sequence number: the player
    publishes the bag's chunks in order from 1, so sequence number k is the bag's k-th chunk, exactly. A record
    whose numbers are those of the offline window ending at the same chunk is marked ``"matches_offline"``.
    """
    offline = {r.stamp_ns: r for r in reference if r.values.get("kind") == "window"}
    restamped = []
    for record in records:
        values = dict(record.values)
        stamp = int(truth.chunk_end_ns[int(values["sequence_number"]) - 1])
        twin = offline.get(stamp)
        if twin is not None and values.get("kind") == "window" and all(
                values.get(key) == twin.values.get(key)
                for key in ("mode0.frequency [Hz]", "mode0.amplitude", "tonality [dB]")):
            values["matches_offline"] = "true"
        restamped.append(DiagnosticRecord(stamp, record.level, record.message, values))
    return restamped


def _between(windows: list[DiagnosticRecord], detected: list[tuple[int, int]], offset_ns: int) -> list:
    """For a failure message: the windows between the detected intervals (level, message, restarts, gaps)."""
    pairs = itertools.pairwise(detected)
    return [[(w.level, w.message, w.values.get("stream_restarts"), w.values.get("gaps")) for w in windows
             if end < w.stamp_ns - offset_ns < next_start] for (_, end), (next_start, _) in pairs]


def check_intervals(records: list[DiagnosticRecord], truth: Truth, config: MonitorConfig, offset_ns: int = 0) -> None:
    """Squeal found in the true intervals, within one window plus the detector's hysteresis, and nowhere else."""
    window_ns = config.window_size / config.sample_rate * 1e9
    hop_ns = config.hop / config.sample_rate * 1e9
    windows = [r for r in records if r.values.get("kind") == "window"]
    detected, run = [], []
    for record in [*windows, None]:
        if record is not None and record.squeal:
            run.append(record.stamp_ns - offset_ns)
        elif run:
            detected.append((run[0], run[-1]))
            run = []
    true = truth.intervals()
    assert len(detected) == len(true), (detected, true, _between(windows, detected, offset_ns))
    for (start, end), (true_start, true_end) in zip(detected, true, strict=True):
        # A window is stamped at its end: it sees a tone from its start, up to one window earlier; the decision
        # needs on_windows loud windows to start and off_windows quiet ones to end.
        assert -window_ns <= start - true_start <= window_ns + (config.on_windows - 1) * hop_ns, (start, true_start)
        assert -window_ns <= end - true_end <= window_ns + (config.off_windows - 1) * hop_ns, (end, true_end)


def check_estimates(records: list[DiagnosticRecord], truth: Truth, config: MonitorConfig, offset_ns: int = 0) -> int:
    """Frequency, X0, power and optimal normal force of each squeal window against the truth over that window.

    The truth is averaged over the window's chunks: a least-squares tone fit to a slowly drifting, modulated tone
    returns the window's mean frequency and amplitude. Windows where the two strongest modes are within 20 % of
    each other are skipped (which is "the" mode is then a matter of definition), as are windows that straddle the
    on/off edges of squeal (the amplitude changes by orders of magnitude inside them). Returns the windows checked.
    """
    window_ns = config.window_size / config.sample_rate * 1e9
    checked = 0
    for record in records:
        if not record.squeal:
            continue
        end = record.stamp_ns - offset_ns
        span = truth.over(end - window_ns, end)
        if not np.all(truth.squeal[span]) or span.stop - span.start < 3:
            continue
        amplitudes = np.sort(truth.mode_amplitudes[span].mean(axis=0))[::-1]
        if amplitudes.size > 1 and amplitudes[1] > 0.8 * amplitudes[0]:
            continue
        if np.ptp(truth.displacement_amplitude[span]) > 0.2 * truth.displacement_amplitude[span].mean():
            continue  # growth or decay segment: the window mean is not what a stationary fit measures
        frequency = float(truth.frequency[span].mean())
        x0 = float(truth.displacement_amplitude[span].mean())
        sigma_f = record.number("mode0.frequency_std [Hz]")
        sigma_x = record.number("mode0.displacement_amplitude_std [m]")
        assert abs(record.number("mode0.frequency [Hz]") - frequency) <= K_SIGMA * sigma_f + 0.05, (
            record.stamp_ns, record.number("mode0.frequency [Hz]"), frequency, sigma_f, record.values)
        # Amplitude: CRLB plus the residual of averaging a 10-15 % modulation over 4 chunks (second order, < 0.1 %).
        assert abs(record.number("mode0.displacement_amplitude [m]") - x0) <= K_SIGMA * sigma_x + 2e-3 * x0, (
            record.stamp_ns, record.number("mode0.displacement_amplitude [m]"), x0, sigma_x)
        expected = predict(config.damper, Excitation(frequency, x0), config.normal_force)
        for key, value, std_key in (("power [W]", expected.power, "power_std [W]"),
                                    ("optimal_normal_force [N]", expected.optimal_normal_force,
                                     "optimal_normal_force_std [N]")):
            sigma = record.number(std_key)
            assert math.isfinite(sigma)
            # Propagated uncertainty plus the same 0.2 % amplitude allowance carried through the model.
            assert abs(record.number(key) - value) <= K_SIGMA * sigma + 4e-3 * abs(value) + 1e-9, (
                record.stamp_ns, key, record.number(key), value, sigma)
        checked += 1
    return checked
