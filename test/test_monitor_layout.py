"""Channel selection from std_msgs/MultiArrayLayout-style layouts."""

import numpy as np
import pytest

from frictiondamper_ros.monitor.layout import LayoutError, select_channel


def test_no_layout_is_one_channel():
    data = np.arange(10.0)
    assert np.array_equal(select_channel(data, [], 0, 0), data)
    assert np.array_equal(select_channel(data, [], 3, 0), data[3:])


def test_one_dimension_limits_the_samples():
    data = np.arange(10.0)
    assert np.array_equal(select_channel(data, [("samples", 8, 8)], 0, 0), data[:8])
    with pytest.raises(LayoutError, match="declares 12 samples"):
        select_channel(data, [("samples", 12, 12)], 0, 0)
    with pytest.raises(LayoutError, match="channel 1"):
        select_channel(data, [("samples", 10, 10)], 0, 1)


@pytest.mark.parametrize("channel", [0, 1, 2])
def test_channels_by_samples_row_major(channel):
    grid = np.arange(3 * 5, dtype=np.float32).reshape(3, 5)  # 3 channels x 5 samples
    dims = [("channels", 3, 15), ("samples", 5, 5)]
    assert np.array_equal(select_channel(grid.ravel(), dims, 0, channel), grid[channel])


@pytest.mark.parametrize("channel", [0, 1])
def test_interleaved_samples_by_channels_with_padding(channel):
    # 4 samples x 2 channels, rows padded to a stride of 3, after an offset of 2.
    rows = np.arange(4 * 3, dtype=np.float32).reshape(4, 3)
    data = np.concatenate([[-1.0, -1.0], rows.ravel()]).astype(np.float32)
    dims = [("samples", 4, 12), ("channels", 2, 3)]
    assert np.array_equal(select_channel(data, dims, 2, channel), rows[:, channel])


@pytest.mark.parametrize(
    ("dims", "offset", "channel", "match"),
    [
        ([("a", 2, 10), ("b", 5, 5)], 0, 0, "exactly one dimension labelled 'channels'"),
        ([("channels", 2, 10), ("samples", 6, 6)], 0, 0, "does not fit"),
        ([("channels", 2, 10), ("samples", 5, 5)], 0, 2, "has 2 channel"),
        ([("x", 1, 1), ("y", 1, 1), ("z", 1, 1)], 0, 0, "3 dimensions"),
        ([], 11, 0, "data_offset 11"),
        ([("channels", 10, 1)], 0, 0, "10 channels of one sample"),
    ],
)
def test_bad_layouts_are_named(dims, offset, channel, match):
    with pytest.raises(LayoutError, match=match):
        select_channel(np.zeros(10), dims, offset, channel)
