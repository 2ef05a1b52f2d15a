"""rosbag2's MCAP storage presets (no ROS): each writes a bag that the mcap library and
rosbags read back whole; each lays its file out as the preset says (chunks or none, the
chunk size, CRCs); the zstd level asked for is the one used (a chunk's bytes are zstd's
own output at that level), and the chunk finishing that takes a level writes, at zstd's
default level, the mcap library's own file byte for byte."""
import struct

import numpy as np
import pytest
import zstandard
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader
from scara_runtime.bag.mcap_writer import BagWriter, message_definition
from scara_runtime.bag.storage import PRESETS, ZSTD_FASTEST, ZSTD_SLOWEST, Storage
from test_mcap_bag import JOINT_STATE, QOS, READ_MSG

T0 = 10 ** 18
COUNT = 6000


def messages():
    """Messages that compress some (a repeated text) and not all (random bytes)."""
    rng = np.random.default_rng(7)
    text = b'the quick brown fox jumps over the lazy dog ' * 8
    return [(('/a', '/b')[k % 2], rng.bytes(200) + text + rng.bytes(int(rng.integers(0, 600))),
             T0 + k * 1_000_000) for k in range(COUNT)]


def write(path, storage, fast=True):
    bag = BagWriter(path, file_name=f'{path.name}_0.mcap', storage=storage, fast=fast)
    for topic in ('/a', '/b'):
        bag.add_topic(topic, JOINT_STATE, message_definition(JOINT_STATE, READ_MSG), QOS)
    for topic, data, log in messages():
        bag.write(topic, data, log)
    bag.close()
    return path / f'{path.name}_0.mcap'


@pytest.fixture(scope='module')
def written(tmp_path_factory):
    """Each preset's bag of messages(), written once for the module (zstd_small's level 22
    takes seconds): the file's path."""
    root = tmp_path_factory.mktemp('presets')
    paths = {}

    def get(preset):
        if preset not in paths:
            paths[preset] = write(root / preset, PRESETS[preset])
        return paths[preset]
    return get


@pytest.mark.parametrize('preset', list(PRESETS))
def test_every_preset_reads_back_whole(written, preset):
    path = written(preset)
    sent = messages()
    with open(path, 'rb') as f:
        got = [(c.topic, m.data, m.log_time) for _, c, m in
               make_reader(f).iter_messages(log_time_order=True)]
    assert got == sent
    with Reader(path.parent) as reader:
        assert reader.message_count == COUNT
        assert [raw for _, _, raw in reader.messages()] == [data for _, data, _ in sent]


def summary(path):
    with open(path, 'rb') as f:
        return make_reader(f).get_summary()


def test_each_preset_lays_its_file_out_as_it_says(written):
    # fastwrite: no chunk at all (the messages are records of the data section)
    assert summary(written('fastwrite')).chunk_indexes == []
    # zstd_small: 4 MiB chunks (the first is full: ~4.6 MB were written), CRCs on
    path = written('zstd_small')
    indexes = summary(path).chunk_indexes
    assert indexes[0].uncompressed_size >= 4 * 1024 * 1024 > indexes[1].uncompressed_size
    chunks = list(_chunks(path))
    assert all(crc != 0 for _, _, crc, _ in chunks)
    # zstd_fast: 256 KiB chunks without CRCs
    fast = list(_chunks(written('zstd_fast')))
    assert len(fast) > 10 and all(crc == 0 for _, _, crc, _ in fast)
    assert all(compression == 'zstd' for compression, _, _, _ in chunks + fast)


def _chunks(path):
    """Each chunk of the file as (compression, uncompressed size, CRC, compressed bytes),
    cut from the file at its chunk index by the MCAP spec's layout: opcode 0x06, record
    length, start and end times, uncompressed size, CRC, compression, records."""
    data = path.read_bytes()
    for index in summary(path).chunk_indexes:
        at = index.chunk_start_offset
        assert data[at] == 0x06
        size, crc, name_length = struct.unpack_from('<QII', data, at + 25)
        compression = data[at + 41:at + 41 + name_length].decode()
        at += 41 + name_length
        (length,) = struct.unpack_from('<Q', data, at)
        yield compression, size, crc, data[at + 8:at + 8 + length]


@pytest.mark.parametrize('preset, level', [('zstd_small', ZSTD_SLOWEST),
                                           ('zstd_fast', ZSTD_FASTEST)])
def test_a_chunk_is_zstds_own_output_at_the_presets_level(written, preset, level):
    chunks = list(_chunks(written(preset)))
    assert chunks
    for _, size, _, packed in chunks:
        plain = zstandard.ZstdDecompressor().decompress(packed, max_output_size=size)
        assert len(plain) == size
        assert packed == zstandard.ZstdCompressor(level=level).compress(plain)


def test_the_smallest_preset_is_smaller_and_the_fastest_larger_than_the_default(written):
    size = {p: written(p).stat().st_size
            for p in ('none', 'zstd_small', 'zstd_fast', 'fastwrite')}
    assert size['zstd_small'] < size['none'] < size['zstd_fast']


def test_the_leveled_chunks_at_zstds_default_are_the_librarys_file(tmp_path):
    """Storage(level=3) finishes chunks with bag.storage's own code, level None with the
    mcap library's: zstd's default level is 3, so the files must be equal byte for byte
    (the chunks, their message indexes, the chunk indexes in the summary)."""
    ours = write(tmp_path / 'ours' / 'bag', Storage(chunk_size=4096, level=3)).read_bytes()
    library = write(tmp_path / 'library' / 'bag', Storage(chunk_size=4096)).read_bytes()
    assert len(ours) > 100 * 4096 and ours == library
