"""bag.chunks, the reader's fast path, against the mcap package's own reader in log-time
order (the second route): the same (log time, topic, bytes) for every compression MCAP
has, with topic and time windows, a chunk whose messages came out of order, and chunks
that overlap in time (where the fast path must step aside). No ROS."""
import pathlib

import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from scara_runtime.bag.reader import BagReader


def write_mcap(path: pathlib.Path, times: list[int], compression=CompressionType.ZSTD,
               chunk_size: int = 2000) -> pathlib.Path:
    """Two channels, a message on each per entry of ``times`` (bytes naming both)."""
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=chunk_size, compression=compression)
        writer.start('ros2', 'test')
        schema = writer.register_schema('std_msgs/msg/String', 'ros2msg', b'string data')
        channels = [writer.register_channel(f'/t{k}', 'cdr', schema) for k in range(2)]
        for n, t in enumerate(times):
            for k, channel in enumerate(channels):
                writer.add_message(channel, log_time=t, publish_time=t,
                                   data=f'{k}:{n}:{t}'.encode() * 3, sequence=n)
        writer.finish()
    return path


def by_mcap(path: pathlib.Path, topics=None, start=None, end=None) -> list:
    with open(path, 'rb') as stream:
        return [(m.log_time, c.topic, m.data) for _, c, m in make_reader(stream).iter_messages(
            topics=topics, start_time=start, end_time=None if end is None else end + 1,
            log_time_order=True)]


@pytest.mark.parametrize('compression', [CompressionType.ZSTD, CompressionType.LZ4,
                                         CompressionType.NONE], ids=['zstd', 'lz4', 'none'])
def test_in_order_chunks_read_as_the_mcap_reader_reads_them(tmp_path, compression):
    path = write_mcap(tmp_path / 'a.mcap', [1000 + 10 * n for n in range(500)], compression)
    bag = BagReader(path)
    assert bag._chunks[0] is not None and len(bag._chunks[0]) > 5  # the fast path, chunked
    assert list(bag.messages()) == by_mcap(path)
    # a topic, and a window whose ends fall inside chunks (both ends included)
    assert list(bag.messages(['/t1'], 1505, 3995)) == by_mcap(path, ['/t1'], 1505, 3995)
    assert list(bag.messages(None, 1500, 1500)) == by_mcap(path, None, 1500, 1500)
    assert list(bag.messages(['/t0'], 99_999, None)) == []


def test_a_chunk_out_of_order_is_sorted_and_overlapping_chunks_step_aside(tmp_path):
    # 5 ms back inside one chunk (a recorder's threads may interleave so): still in order
    times = [1000 + 10 * n for n in range(300)]
    times[100], times[101] = times[101], times[100]
    path = write_mcap(tmp_path / 'swapped.mcap', times, chunk_size=100_000)
    bag = BagReader(path)
    assert bag._chunks[0] is not None
    assert list(bag.messages()) == by_mcap(path)
    assert [t for t, _, _ in bag.messages()] == sorted(t for t, _, _ in bag.messages())
    # a second pass over the same time: chunks overlap, the mcap reader's order is used
    path = write_mcap(tmp_path / 'overlap.mcap', times[:150] + times[:150])
    bag = BagReader(path)
    assert bag._chunks[0] is None
    assert list(bag.messages()) == by_mcap(path)
