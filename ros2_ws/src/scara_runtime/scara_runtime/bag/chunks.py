"""An MCAP file's messages read chunk by chunk, for playback: the fast path of bag.reader.

The mcap package's reader, asked for log-time order, pushes every message of every
chunk through a heap of Python objects: about 13 us a message here, most of a player's
reading. When the file's chunks do not overlap in time (a recorder writes them one
after another, as this suite's, rosbag2's and rosbags' do), log-time order is chunk
order, and within a chunk the messages only need sorting when a chunk is found out of
order. So each chunk is read from its index (summary), decompressed (none, zstd or lz4,
as MCAP allows) and its Message records (opcode 0x05) are cut out with ``struct``,
nothing else decoded. ``in_time_order`` says when this path applies; otherwise
bag.reader uses the mcap package's own order. No rclpy here.
"""
from __future__ import annotations

import struct
from typing import BinaryIO, Iterator

_MESSAGE = 0x05
_CHUNK = 0x06
_RECORD = struct.Struct('<BQ')  # opcode, length
_MESSAGE_HEAD = struct.Struct('<HIQQ')  # channel id, sequence, log time, publish time
_CHUNK_HEAD = struct.Struct('<QQQI')  # start, end, uncompressed size, uncompressed crc


def in_time_order(chunk_indexes) -> bool:
    """True when each chunk (in file order) starts no earlier than the previous ended."""
    ordered = sorted(chunk_indexes, key=lambda c: c.chunk_start_offset)
    return all(later.message_start_time >= earlier.message_end_time
               for earlier, later in zip(ordered, ordered[1:]))


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    if compression == '':
        return data
    if compression == 'zstd':
        import zstandard

        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == 'lz4':
        import lz4.frame

        return lz4.frame.decompress(data)
    raise ValueError(f'chunk compression {compression!r}: not one MCAP defines')


def chunk_messages(stream: BinaryIO, index, channels: dict[int, str],
                   start_ns: int | None, end_ns: int | None
                   ) -> list[tuple[int, str, bytes]]:
    """(log time, topic, bytes) of one chunk's messages on ``channels`` (id: topic) within
    [start_ns, end_ns], in log-time order."""
    stream.seek(index.chunk_start_offset)
    opcode, length = _RECORD.unpack(stream.read(_RECORD.size))
    if opcode != _CHUNK:
        raise ValueError(f'no chunk at offset {index.chunk_start_offset}')
    body = stream.read(length)
    _, _, size, _ = _CHUNK_HEAD.unpack_from(body, 0)
    at = _CHUNK_HEAD.size
    (name_length,) = struct.unpack_from('<I', body, at)
    compression = body[at + 4:at + 4 + name_length].decode()
    at += 4 + name_length
    (records_length,) = struct.unpack_from('<Q', body, at)
    records = _decompress(compression, body[at + 8:at + 8 + records_length], size)
    low = -1 if start_ns is None else start_ns
    high = 1 << 64 if end_ns is None else end_ns
    found = []
    position, end = 0, len(records)
    head, unpack_record, unpack_head = _MESSAGE_HEAD.size, _RECORD.unpack_from, \
        _MESSAGE_HEAD.unpack_from
    while position < end:
        opcode, length = unpack_record(records, position)
        position += 9
        if opcode == _MESSAGE:
            channel, _, log_time, _ = unpack_head(records, position)
            topic = channels.get(channel)
            if topic is not None and low <= log_time <= high:
                found.append((log_time, topic, records[position + head:position + length]))
        position += length
    if any(b[0] < a[0] for a, b in zip(found, found[1:])):
        found.sort(key=lambda m: m[0])  # stable: ties keep the file's order
    return found


def file_messages(stream: BinaryIO, chunk_indexes, channels: dict[int, str],
                  start_ns: int | None, end_ns: int | None
                  ) -> Iterator[tuple[int, str, bytes]]:
    """Every chunk's messages in turn (the chunks in time order, ``in_time_order``), the
    chunks wholly outside [start_ns, end_ns] or without a wanted channel skipped."""
    for index in sorted(chunk_indexes, key=lambda c: c.message_start_time):
        if start_ns is not None and index.message_end_time < start_ns:
            continue
        if end_ns is not None and index.message_start_time > end_ns:
            break
        if index.message_index_offsets and not any(
                c in channels for c in index.message_index_offsets):
            continue
        yield from chunk_messages(stream, index, channels, start_ns, end_ns)
