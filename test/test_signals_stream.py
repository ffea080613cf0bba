"""StreamBuffer: windows of window_size every hop from chunks of any length, nothing lost or duplicated."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from frictiondamper_ros.signals import StreamBuffer


def push_all(buffer, stream, lengths):
    """Push ``stream`` in chunks of the given lengths (cycled); return every window produced."""
    windows, position, k = [], 0, 0
    while position < stream.size:
        size = lengths[k % len(lengths)]
        k += 1
        windows += buffer.push(stream[position : position + size])
        position += size
    return windows


def expected_starts(total, window_size, hop):
    return list(range(0, total - window_size + 1, hop))


@settings(max_examples=150, deadline=None)
@given(
    window_size=st.integers(1, 64),
    hop=st.integers(1, 96),
    total=st.integers(0, 600),
    lengths=st.lists(st.integers(0, 150), min_size=1, max_size=20).filter(any),
    capacity=st.integers(0, 40),
)
def test_windows_are_exact_stream_slices_whatever_the_chunking(window_size, hop, total, lengths, capacity):
    stream = np.arange(total, dtype=np.float64)  # each sample's value is its own index
    buffer = StreamBuffer(window_size, hop, max_buffer=window_size + capacity)
    windows = push_all(buffer, stream, lengths)
    assert [w.start_index for w in windows] == expected_starts(total, window_size, hop)
    for w in windows:
        assert w.end_index == w.start_index + window_size
        assert w.samples.dtype == np.float64 and w.samples.shape == (window_size,)
        np.testing.assert_array_equal(w.samples, stream[w.start_index : w.end_index])  # no loss, no duplicate
    assert buffer.samples_received == total


@pytest.mark.parametrize(("window_size", "hop"), [(8, 3), (8, 8), (8, 13)])
def test_overlapping_contiguous_and_gapped_windows(window_size, hop):
    stream = np.arange(100.0)
    windows = StreamBuffer(window_size, hop).push(stream)
    assert [w.start_index for w in windows] == expected_starts(100, window_size, hop)
    covered = np.concatenate([w.samples for w in windows])
    if hop == window_size:  # contiguous windows tile the stream exactly once
        np.testing.assert_array_equal(covered, stream[: covered.size])
    if hop > window_size:  # the samples between windows are skipped, none repeated
        assert np.unique(covered).size == covered.size


def test_one_sample_at_a_time_and_one_huge_chunk_agree():
    stream = np.random.default_rng(0).standard_normal(5000).astype(np.float32)
    a = push_all(StreamBuffer(512, 200), stream, [1])
    b = StreamBuffer(512, 200, max_buffer=600).push(stream)
    assert [w.start_index for w in a] == [w.start_index for w in b]
    for wa, wb in zip(a, b, strict=True):
        np.testing.assert_array_equal(wa.samples, wb.samples)
        np.testing.assert_array_equal(wa.samples, stream[wa.start_index : wa.end_index].astype(np.float64))


def test_windows_are_copies():
    buffer = StreamBuffer(4, 2)
    first = buffer.push(np.arange(6.0))
    first[0].samples[:] = -1.0
    later = buffer.push(np.arange(6.0, 10.0))
    assert later[0].start_index == 4 and later[0].samples.tolist() == [4.0, 5.0, 6.0, 7.0]


def test_reset_restarts_indices_and_drops_samples():
    buffer = StreamBuffer(4, 4)
    buffer.push(np.arange(6.0))
    assert buffer.samples_received == 6
    buffer.reset()
    assert buffer.samples_received == 0
    (window,) = buffer.push(np.arange(10.0, 14.0))
    assert window.start_index == 0 and window.samples.tolist() == [10.0, 11.0, 12.0, 13.0]


def test_integer_chunks_and_empty_chunks():
    buffer = StreamBuffer(3, 3)
    assert buffer.push(np.array([], dtype=np.float32)) == []
    (window,) = buffer.push(np.array([1, 2, 3], dtype=np.int16))
    assert window.samples.dtype == np.float64 and window.samples.tolist() == [1.0, 2.0, 3.0]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"window_size": 0, "hop": 1}, "window_size must be an integer >= 1"),
        ({"window_size": 4, "hop": 0}, "hop must be an integer >= 1"),
        ({"window_size": 4.0, "hop": 1}, "window_size"),
        ({"window_size": 4, "hop": 1, "max_buffer": 3}, "max_buffer must be an integer >= window_size"),
    ],
)
def test_bad_parameters_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        StreamBuffer(**kwargs)


@pytest.mark.parametrize(
    ("chunk", "match"),
    [(np.ones((2, 3)), "one-dimensional"), (np.ones(3, dtype=complex), "real numbers"), (np.array(["a"]), "real")],
)
def test_bad_chunks_raise(chunk, match):
    with pytest.raises(ValueError, match=match):
        StreamBuffer(4, 2).push(chunk)


# -- ChunkTimeline: chunk times against the sample rate -------------------------------------------------------
def test_timeline_tolerates_twice_the_jitter_whatever_the_anchor():
    from frictiondamper_ros.signals import ChunkTimeline

    timeline = ChunkTimeline(51200.0, jitter=0.004, rate_tolerance=0.05)
    rng = np.random.default_rng(3)
    extremes = rng.choice([-4_000_000, 4_000_000], 200)  # the worst jitter: every stamp at ±4 ms
    for k, jitter in enumerate(extremes):
        check = timeline.observe(1024, 10**18 + (k + 1) * 20_000_000 + int(jitter))
        assert timeline.time_mismatch(check) is None and timeline.rate_mismatch(check) is None, k


def test_timeline_catches_a_change_of_pace_on_its_first_chunk():
    from frictiondamper_ros.signals import ChunkTimeline

    timeline = ChunkTimeline(51200.0, jitter=0.004, rate_tolerance=0.05)
    times = [10**18 + (k + 1) * 20_000_000 for k in range(20)] + [10**18 + 400_000_000 + 10_000_000]
    checks = [timeline.observe(1024, t) for t in times]
    assert all(timeline.time_mismatch(c) is None for c in checks[:-1])
    assert "-10.0 ms off the timeline" in timeline.time_mismatch(checks[-1])
