"""Squeal simulator: determinism, truth against the samples, dropouts, message encoding, bundled bags."""

from __future__ import annotations

import copy
import math
import re
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import pytest

from frictiondamper_ros.bag import cdr
from frictiondamper_ros.bag.reader import BagReader
from frictiondamper_ros.scenario import load_scenario, parse_scenario, synthesize, write_bag
from frictiondamper_ros.scenario.simulator import sample_time_ns
from frictiondamper_ros.scenario.spec import Mode, ModeSegment, Ramp, RollingNoise, Scenario, ScenarioSegment

from scenario_checks import SMALL, assert_same_recording

ROOT = Path(__file__).resolve().parents[1]
BAGS = ROOT / "bags"
BUNDLED = ("curve_squeal", "two_modes_drift", "rolling_no_squeal")

def fit_amplitude(samples: np.ndarray, frequency: float, sample_rate: float) -> float:
    """Least-squares amplitude of a sinusoid of known frequency (plus offset) in ``samples``."""
    t = np.arange(samples.size) / sample_rate
    basis = np.column_stack([np.sin(2 * np.pi * frequency * t), np.cos(2 * np.pi * frequency * t),
                             np.ones_like(t)])
    (s, c, _), *_ = np.linalg.lstsq(basis, samples.astype(float), rcond=None)
    return math.hypot(s, c)


# -- determinism ----------------------------------------------------------------------------------------------------

def test_same_seed_same_recording_across_processes(tmp_path):
    scenario_file = tmp_path / "small.yaml"
    import yaml

    scenario_file.write_text(yaml.safe_dump(SMALL))
    write_bag(synthesize(load_scenario(scenario_file)), tmp_path / "a")
    # Another interpreter through the command line: no hidden state (clock, uninitialised CDR padding) leaks in.
    subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", "simulate", str(scenario_file), "-o",
                    str(tmp_path / "b")], check=True, capture_output=True, timeout=120)
    assert_same_recording(tmp_path / "a", tmp_path / "b")
    write_bag(synthesize(load_scenario(scenario_file), seed=5), tmp_path / "c")
    other = [cdr.decode_float32_multi_array(m.data).data
             for m in BagReader(tmp_path / "c").messages(topics="/vibration", deserialize=False)]
    same = [cdr.decode_float32_multi_array(m.data).data
            for m in BagReader(tmp_path / "a").messages(topics="/vibration", deserialize=False)]
    # Another seed, other noise: the samples differ by the noise itself, not by rounding.
    assert np.std(np.concatenate(other) - np.concatenate(same)) > 0.05


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_bag_is_what_its_scenario_gives(tmp_path, name):
    # The committed bag is what the documented regeneration command (bags/README.md) gives, on any machine.
    out = tmp_path / name
    write_bag(synthesize(load_scenario(BAGS / name / "scenario.yaml")), out)
    assert_same_recording(out, BAGS / name)


# -- truth against the samples --------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def curve():
    return synthesize(load_scenario(BAGS / "curve_squeal" / "scenario.yaml"))


def test_fft_peak_of_steady_squeal_is_at_the_truth_frequency(curve):
    scenario = curve.scenario
    fs = scenario.sample_rate
    steady = [c for c in curve.chunks if 2.0 < (c.first_sample_time_ns - scenario.start_time_ns) / 1e9 < 4.2]
    for first in (steady[0], steady[len(steady) // 2], steady[-8]):
        samples = np.concatenate([curve.chunk(first.index + k) for k in range(8)])  # 8192 samples, 0.16 s
        window = np.hanning(samples.size)
        spectrum = np.abs(np.fft.rfft(samples * window, n=8 * samples.size))
        peak = np.argmax(spectrum) * fs / (8 * samples.size)
        truth = np.mean([curve.chunks[first.index + k].frequency for k in range(8)])
        # Bin spacing 0.78 Hz; the tone drifts 1.6 Hz over the window: the peak lies within 1.5 Hz of the mean.
        assert abs(peak - truth) < 1.5
        assert first.squeal and first.frequency == pytest.approx(3215.0, abs=26.0)


def test_truth_amplitude_matches_a_fit_of_each_chunk(curve):
    fs = curve.scenario.sample_rate
    strong = [c for c in curve.chunks if c.amplitude > 50]
    assert len(strong) > 100
    for chunk in strong:
        estimate = fit_amplitude(curve.chunk(chunk.index), chunk.frequency, fs)
        # Noise (3 m/s² RMS rolling, 0.3 sensor) over 1024 samples moves a fit by ~0.2 m/s²; the envelope's
        # curvature within 20 ms (exponential onset/decay, 1.3 Hz modulation) by < 1 %. The 2nd/3rd harmonics are
        # orthogonal over a chunk to first order.
        assert estimate == pytest.approx(chunk.amplitude, rel=0.015, abs=0.5)
        assert chunk.displacement_amplitude == pytest.approx(chunk.amplitude / (2 * np.pi * chunk.frequency) ** 2)


def test_phase_is_continuous_across_chunks(curve):
    fs = curve.scenario.sample_rate
    for chunk in [c for c in curve.chunks if c.amplitude > 500][::20]:
        joint = np.concatenate([curve.chunk(chunk.index), curve.chunk(chunk.index + 1)])
        middle = (chunk.frequency + curve.chunks[chunk.index + 1].frequency) / 2
        # A phase jump at the boundary would cancel part of the tone in a fit over both chunks.
        mean_amplitude = (chunk.amplitude + curve.chunks[chunk.index + 1].amplitude) / 2
        assert fit_amplitude(joint, middle, fs) == pytest.approx(mean_amplitude, rel=0.02)


def test_no_squeal_outside_the_squeal_segments(curve):
    start = curve.scenario.start_time_ns
    for chunk in curve.chunks:
        t = (chunk.centre_time_ns - start) / 1e9
        if t < 1.5 or t > 4.8:
            assert not chunk.squeal and math.isnan(chunk.frequency) and chunk.amplitude == 0
        if 1.9 < t < 4.4:
            assert chunk.squeal
    quiet = np.concatenate([curve.chunk(c.index) for c in curve.chunks[:70]])
    assert np.sqrt(np.mean(quiet.astype(float) ** 2)) == pytest.approx(math.hypot(3.0, 0.3), rel=0.1)


# -- the bag ----------------------------------------------------------------------------------------------------

def test_dropout_is_a_real_gap_in_chunk_times():
    reader = BagReader(BAGS / "two_modes_drift")
    scenario = load_scenario(BAGS / "two_modes_drift" / "scenario.yaml")
    period = scenario.chunk_samples / scenario.sample_rate * 1e9
    times = np.array([m.log_time_ns for m in reader.messages(topics="vibration", deserialize=False)], dtype=np.int64)
    gaps = np.diff(times)
    # Chunk times are exact to the nanosecond (20 ms = 1024 / 51.2 kHz): all steps one period but one, the dropout
    # of 0.2 s = 10 chunks.
    assert np.all(np.abs(gaps[gaps < 1.5 * period] - period) <= 1)
    (gap,) = gaps[gaps >= 1.5 * period]
    assert gap == pytest.approx(11 * period, abs=1)
    dropout_start = scenario.start_time_ns + 3.0e9
    assert times[np.argmax(gaps)] < dropout_start < times[np.argmax(gaps) + 1]
    truth_times = [m.log_time_ns for m in reader.messages(topics="truth/frequency", deserialize=False)]
    assert truth_times == list(times)


@pytest.mark.ros
def test_bag_timestamps_and_truth_messages(tmp_path):
    scenario = parse_scenario(SMALL)
    synthesis = synthesize(scenario)
    write_bag(synthesis, tmp_path / "bag")
    reader = BagReader(tmp_path / "bag")
    size = scenario.chunk_samples
    chunks = [m for m in reader.messages(topics="/vibration")]
    for k, item in enumerate(chunks):
        last = sample_time_ns(scenario, k * size + size - 1)
        assert item.log_time_ns == item.publish_time_ns == last  # the chunk's last sample (pipeline convention)
        assert [(d.label, d.size, d.stride) for d in item.message.layout.dim] == [("samples", size, size)]
        assert np.array_equal(np.asarray(item.message.data, dtype=np.float32), synthesis.chunk(k))
    frequencies = list(reader.messages(topics="/truth/frequency"))
    squeal = list(reader.messages(topics="/truth/squeal"))
    assert len(frequencies) == len(squeal) == len(chunks) == len(synthesis.chunks)
    for item, flag, truth in zip(frequencies, squeal, synthesis.chunks, strict=True):
        assert item.log_time_ns == truth.last_sample_time_ns
        assert item.publish_time_ns == truth.centre_time_ns == sample_time_ns(scenario, truth.index * size + 511.5)
        assert (math.isnan(item.message.data) and math.isnan(truth.frequency)) or item.message.data == truth.frequency
        assert flag.message.data == truth.squeal
    assert set(reader.topics) == {"/vibration", "/truth/frequency", "/truth/amplitude",
                                  "/truth/displacement_amplitude", "/truth/squeal", "/truth/modes/a/frequency",
                                  "/truth/modes/a/amplitude"}


def test_bundled_squeal_is_railway_plausible():
    for name in BUNDLED:
        reader = BagReader(BAGS / name)
        frequency = [cdr.decode_float64(m.data) for m in reader.messages(topics="truth/frequency", deserialize=False)]
        displacement = [cdr.decode_float64(m.data)
                        for m in reader.messages(topics="truth/displacement_amplitude", deserialize=False)]
        squeal = [cdr.decode_boolean(m.data) for m in reader.messages(topics="truth/squeal", deserialize=False)]
        steady = [x for x, s in zip(displacement, squeal, strict=True) if s and x > 0.5e-6]
        if name == "rolling_no_squeal":
            assert not any(squeal) and all(math.isnan(f) for f in frequency)
            continue
        assert all(1000 <= f <= 10000 for f, s in zip(frequency, squeal, strict=True) if s)
        assert steady and all(0.5e-6 < x < 10e-6 for x in steady)  # ~1-10 µm axial displacement


# -- encoding -------------------------------------------------------------------------------------------------------

@pytest.mark.ros
def test_cdr_encoders_match_rclpy():
    from rclpy.serialization import deserialize_message, serialize_message
    from std_msgs.msg import Bool, Float32MultiArray, Float64, MultiArrayDimension

    data = np.random.default_rng(0).standard_normal(1024).astype(np.float32)
    message = Float32MultiArray()
    message.layout.dim = [MultiArrayDimension(label="samples", size=1024, stride=1024)]
    message.data = data.tobytes()
    # Without alignment padding the bytes are serialize_message's exactly.
    assert cdr.float32_multi_array(data, "samples") == serialize_message(message)
    for value in (0.0, -1.5e-7, 3215.25, math.inf):
        assert cdr.float64(value) == serialize_message(Float64(data=value))
    # With padding (label of 5 bytes, a Bool), rclpy's padding bytes are uninitialised; ours are zero and the
    # message reads back the same.
    odd = cdr.float32_multi_array(data[:3], "chan1")
    back = deserialize_message(odd, Float32MultiArray)
    assert back.layout.dim[0].label == "chan1" and list(back.data) == list(data[:3])
    assert len(odd) == len(serialize_message(back))
    for flag in (True, False):
        assert deserialize_message(cdr.boolean(flag), Bool).data is flag
        assert cdr.boolean(flag)[:5] == serialize_message(Bool(data=flag))[:5]


# -- scenario validation --------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("change", "match"), [
    (lambda s: s["segments"][1]["modes"]["a"].update(frequency=30000.0),
     r"segments\[1\]\.modes\.a\.frequency must be a number in \(0\.0, 25600\.0\)"),
    (lambda s: s["segments"][1]["modes"]["a"].update(amplitude=[0.0, 1.0]),
     r"segments\[1\]\.modes\.a\.amplitude must be > 0 at both ends with growth: exponential"),
    (lambda s: s["segments"][0].update(modes={"b": {"frequency": 1.0, "amplitude": 1.0}}),
     r"segments\[0\]\.modes\.b is not a mode listed in modes"),
    (lambda s: s["segments"][0].update(colour="blue"), r"unknown field\(s\) segments\[0\]\.colour"),
    (lambda s: s.update(start_time="yesterday"), r"start_time must be an ISO 8601 time"),
    (lambda s: s.pop("squeal_threshold"), r"squeal_threshold is missing"),
    (lambda s: s["segments"][0].update(duration=-1), r"segments\[0\]\.duration must be a number in \(0\.0, 3600"),
])
def test_bad_scenarios_name_the_field(change, match):
    import copy

    node = copy.deepcopy(SMALL)
    change(node)
    with pytest.raises(ValueError, match=match):
        parse_scenario(node, "bad.yaml")


def test_start_time_forms():
    for value, expected in (("2026-01-01T00:00:00Z", 1_767_225_600_000_000_000),
                            ("2026-01-01T01:00:00.5+01:00", 1_767_225_600_500_000_000),
                            (1_767_225_600, 1_767_225_600_000_000_000), (1_767_225_600.25, 1_767_225_600_250_000_000)):
        assert parse_scenario({**SMALL, "start_time": value}).start_time_ns == expected


#: SMALL with every optional field of the scenario format set as well, so that a loop over its fields is one over
#: all fields of the format.
#: Every field of the format, each (where it has one) off its default, so that a field the parser ignores shows.
FULL = {
    **SMALL, "sample_rate": 48000.0, "chunk_samples": 512, "description": "every field", "topic": "accelerometer",
    "layout_label": "accel", "rolling_noise": {**SMALL["rolling_noise"], "order": 4},
    "segments": [
        {"duration": 0.1, "rolling_noise_rms": [1.0, 2.0], "dropout": True},
        {"duration": 0.4, "modes": {"a": {"frequency": [3000.0, 3010.0], "amplitude": [5.0, 300.0],
                                          "growth": "exponential", "modulation_depth": 0.1,
                                          "modulation_frequency": 1.0}}},
    ],
}


def field_paths(node, path=()):
    """The path (keys and list indices) of every field and list item in ``node``, parents first."""
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, value in items:
        yield (*path, key)
        yield from field_paths(value, (*path, key))


NULL_PATHS = list(field_paths(FULL))


def dotted(path) -> str:
    """A path as errors name it: ``segments[1].modes.a.frequency``."""
    return "".join(f"[{key}]" if isinstance(key, int) else f".{key}" for key in path).lstrip(".")


def with_null(node, path):
    """A copy of ``node`` with the field at ``path`` set to None (``null`` in YAML)."""
    node = copy.deepcopy(node)
    parent = node
    for key in path[:-1]:
        parent = parent[key]
    parent[path[-1]] = None
    return node


def null_error(path) -> str:
    """What the error for a null at ``path`` starts with: the field (an item of a [start, end] ramp: its field)."""
    field = re.escape(dotted(path[:-1] if isinstance(path[-1], int) else path))
    return rf"bad\.yaml: {field}(\[\d+\])? (must be|is) "


def test_every_field_of_full_is_read():
    # Each field of FULL lands where the format says (units: s, Hz, m/s²); the start time as ns since the epoch.
    start = round(datetime(2026, 1, 1, tzinfo=UTC).timestamp()) * 1_000_000_000
    expected = Scenario(
        name="small", start_time_ns=start, sample_rate=48000.0, chunk_samples=512, seed=4, squeal_threshold=20.0,
        rolling_noise=RollingNoise(rms=2.0, corner_frequency=1500.0, order=4), sensor_noise_rms=0.1,
        modes=(Mode("a", (0.1,)),),
        segments=(
            ScenarioSegment(0.1, {}, rolling_noise_rms=Ramp(1.0, 2.0), dropout=True),
            ScenarioSegment(0.4, {"a": ModeSegment(Ramp(3000.0, 3010.0), Ramp(5.0, 300.0, "exponential"),
                                                   modulation_depth=0.1, modulation_frequency=1.0)}),
        ),
        description="every field", topic="accelerometer", layout_label="accel",
    )
    assert parse_scenario(FULL) == expected


@pytest.mark.parametrize("path", NULL_PATHS, ids=dotted)
def test_null_in_any_field_names_the_field(path):
    # `frequency: null`, `modes:` with nothing after it...: never a bare AssertionError nor a silent default.
    with pytest.raises(ValueError, match=null_error(path)) as raised:
        parse_scenario(with_null(FULL, path), "bad.yaml")
    assert "\n" not in str(raised.value)


@pytest.mark.parametrize("path", NULL_PATHS, ids=dotted)
def test_simulate_with_a_null_field_exits_2_with_one_line(tmp_path, capsys, path, monkeypatch):
    import yaml

    from frictiondamper_ros.cli.main import main

    monkeypatch.chdir(tmp_path)
    Path("bad.yaml").write_text(yaml.safe_dump(with_null(FULL, path)))
    assert main(["simulate", "bad.yaml", "-o", "bag"]) == 2
    err = capsys.readouterr().err
    assert re.fullmatch(rf"frictiondamper simulate: {null_error(path)}.*\n", err), err
    assert not Path("bag").exists()


def test_simulate_with_a_null_frequency_exits_2_without_a_traceback(tmp_path):
    scenario_file = tmp_path / "bad.yaml"
    scenario_file.write_text("name: bad\nstart_time: 0\nsqueal_threshold: 20.0\n"
                             "rolling_noise: {rms: 2.0, corner_frequency: 1500.0}\nmodes: [{name: a}]\n"
                             "segments:\n  - duration: 0.5\n    modes:\n      a: {frequency: null, amplitude: 1.0}\n")
    done = subprocess.run([sys.executable, "-m", "frictiondamper_ros.cli.main", "simulate", str(scenario_file), "-o",
                           str(tmp_path / "bag")], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done.stderr
    assert done.stderr == (f"frictiondamper simulate: {scenario_file}: segments[0].modes.a.frequency must be a number "
                           "in (0.0, 25600.0), got None\n")


def test_simulate_into_an_output_it_cannot_use_exits_2_with_one_line(tmp_path, capsys):
    """An output that exists (without --overwrite) or cannot be made is bad input: exit 2, as in every command."""
    from frictiondamper_ros.cli.main import main

    scenario = ROOT / "bags" / "rolling_no_squeal" / "scenario.yaml"
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert main(["simulate", str(scenario), "-o", str(blocker / "bag")]) == 2
    assert main(["simulate", str(scenario), "-o", str(blocker)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 2 and all(line.startswith("frictiondamper simulate: ") for line in lines), lines
