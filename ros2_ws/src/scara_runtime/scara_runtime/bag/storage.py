"""How a bag's MCAP files are laid out: rosbag2's MCAP storage preset profiles
(``--storage-preset-profile``) as writer settings. No rclpy here.

rosbag2_storage_mcap's presets, with the compression levels of the MCAP C++ writer they
name (``Fastest`` is zstd's lowest level, ``Slowest`` its highest):

- ``none``: the suite's default: zstd chunks of 256 KiB at zstd's default level, CRCs;
- ``fastwrite``: no chunks (messages written straight into the file, no message index),
  no CRCs: the least CPU a message;
- ``zstd_fast``: zstd chunks at zstd's lowest level, no CRCs;
- ``zstd_small``: zstd chunks of 4 MiB at zstd's highest level, CRCs: the smallest files.

The mcap package compresses chunks at zstd's default level and takes no other:
``leveled_chunks`` gives one writer its own chunk finishing, the same records (a Chunk,
its MessageIndex records, a ChunkIndex kept for the summary) with a compressor of the
level asked for.
"""
from __future__ import annotations

import dataclasses
import zlib

import zstandard
from mcap.records import Chunk, ChunkIndex
from mcap.writer import CompressionType, IndexType, Writer

#: zstd's levels (the MCAP C++ writer's Fastest and Slowest)
ZSTD_FASTEST = -131072  # ZSTD_minCLevel()
ZSTD_SLOWEST = zstandard.MAX_COMPRESSION_LEVEL


@dataclasses.dataclass(frozen=True)
class Storage:
    """An MCAP writer's settings: chunked or not, the chunk size (uncompressed bytes),
    zstd or no compression, the zstd level (None: zstd's default) and CRCs."""

    chunked: bool = True
    chunk_size: int = 256 * 1024
    compression: str = 'zstd'
    level: int | None = None
    crc: bool = True

    def writer(self, stream) -> Writer:
        """A Writer of these settings on ``stream`` (not started)."""
        writer = Writer(stream, chunk_size=self.chunk_size, use_chunking=self.chunked,
                        compression=(CompressionType.ZSTD if self.compression == 'zstd'
                                     else CompressionType.NONE),
                        enable_crcs=self.crc)
        if self.chunked and self.compression == 'zstd' and self.level is not None:
            leveled_chunks(writer, self.level)
        return writer


PRESETS = {
    'none': Storage(),
    'fastwrite': Storage(chunked=False, crc=False),
    'zstd_fast': Storage(level=ZSTD_FASTEST, crc=False),
    'zstd_small': Storage(chunk_size=4 * 1024 * 1024, level=ZSTD_SLOWEST),
}


def leveled_chunks(writer: Writer, level: int) -> None:
    """``writer`` finishes its chunks compressed by zstd at ``level``: it calls its
    (name-mangled) chunk finishing wherever a chunk is full and at ``finish``, and an
    attribute of the instance answers before the class's method."""
    compress = zstandard.ZstdCompressor(level=level).compress
    chunk = writer._Writer__chunk_builder
    records = writer._Writer__record_builder
    statistics = writer._Writer__statistics
    chunk_indexes = writer._Writer__chunk_indices
    stream = writer._Writer__stream
    flush = writer._Writer__flush
    with_crc = writer._Writer__enable_crcs
    message_indexes = bool(writer._Writer__index_types & IndexType.MESSAGE)

    def finish_chunk() -> None:
        if chunk.num_messages == 0:
            return
        statistics.chunk_count += 1
        data = chunk.end()
        packed = compress(data)
        start, end = chunk.message_start_time, chunk.message_end_time
        flush()  # what came before the chunk (a schema, a channel) goes first
        offset = stream.tell()
        Chunk(compression='zstd', data=packed, message_start_time=start,
              message_end_time=end, uncompressed_crc=zlib.crc32(data) if with_crc else 0,
              uncompressed_size=len(data)).write(records)
        index = ChunkIndex(message_start_time=start, message_end_time=end,
                           chunk_start_offset=offset, chunk_length=records.count,
                           message_index_offsets={}, message_index_length=0,
                           compression='zstd', compressed_size=len(packed),
                           uncompressed_size=len(data))
        flush()
        after = stream.tell()
        if message_indexes:
            for channel, message_index in chunk.message_indices.items():
                index.message_index_offsets[channel] = after + records.count
                message_index.write(records)
        index.message_index_length = records.count
        flush()
        chunk_indexes.append(index)
        chunk.reset()

    writer._Writer__finalize_chunk = finish_chunk
