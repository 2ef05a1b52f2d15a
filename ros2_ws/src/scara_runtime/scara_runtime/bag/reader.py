"""Reading rosbag2 bags (MCAP) for playback: topics with their offered QoS, and messages in
log-time order across split files, as bytes. No rclpy here.

A bag is a directory with ``metadata.yaml`` (its ``relative_file_paths``: one file, or
several for a split bag) or a bare ``.mcap`` file (the topics' QoS then come from each
channel's ``offered_qos_profiles`` metadata, and types from its ``ros2msg`` schema).
Written by the suite's recorder, by ``ros2 bag record -s mcap`` or by rosbags alike.
What cannot be played gets a BagReadError saying what to do: a SQLite3 bag (``.db3``)
names the conversion, a file cut by SIGKILL (no summary) names ``record.sh
--recover``. A file whose chunks follow one another in time is read by bag.chunks
(about 5 times faster); any other by the mcap package's reader in log-time order.
"""
from __future__ import annotations

import dataclasses
import heapq
import pathlib
from typing import Iterator

import yaml
from mcap.exceptions import McapError
from mcap.reader import make_reader

from .chunks import file_messages, in_time_order

_MAGIC = b'\x89MCAP0\r\n'
#: rmw's QoS enums as rosbag2 writes them (names since Jazzy, numbers before).
_HISTORY = {0: 'system_default', 1: 'keep_last', 2: 'keep_all', 3: 'unknown'}
_RELIABILITY = {0: 'system_default', 1: 'reliable', 2: 'best_effort', 3: 'unknown'}
_DURABILITY = {0: 'system_default', 1: 'transient_local', 2: 'volatile', 3: 'unknown'}


class BagReadError(RuntimeError):
    """The bag cannot be played; the message says why and what to do."""


@dataclasses.dataclass
class BagTopic:
    name: str
    type_name: str
    offered: list  # offered_qos_profiles: dicts with history, depth, reliability, durability
    count: int = 0


def _enum(value, names: dict) -> str:
    if isinstance(value, int):
        return names.get(value, 'unknown')
    return str(value).lower()


def offered_profiles(value) -> list[dict]:
    """offered_qos_profiles as rosbag2 writes them (a YAML string, or a list already), with
    the enums as lowercase names."""
    profiles = yaml.safe_load(value) if isinstance(value, str) else value
    out = []
    for profile in profiles or []:
        out.append({'history': _enum(profile.get('history', 'keep_last'), _HISTORY),
                    'depth': int(profile.get('depth', 0) or 0),
                    'reliability': _enum(profile.get('reliability', 'reliable'), _RELIABILITY),
                    'durability': _enum(profile.get('durability', 'volatile'), _DURABILITY)})
    return out


class BagReader:
    """One bag (a directory or a bare .mcap): ``topics`` by name, ``messages()`` in
    log-time order as (log time ns, topic, bytes), ``start_ns`` and ``end_ns``."""

    def __init__(self, path) -> None:
        path = pathlib.Path(path)
        self._metadata: dict[str, dict] = {}  # metadata.yaml's topics, when there is one
        if not path.exists():
            raise BagReadError(f'{path}: no such bag (a bag directory or a .mcap file)')
        if path.is_dir():
            self.files = self._files_of(path)
        elif path.suffix == '.db3':
            raise BagReadError(_DB3.format(path=path))
        elif path.suffix == '.mcap':
            self.files = [path]
        else:
            raise BagReadError(f'{path}: not a bag (expected a bag directory or a .mcap file)')
        self.topics: dict[str, BagTopic] = {}
        self.start_ns = self.end_ns = None
        self._channels: list[dict[int, str]] = []
        self._chunks: list[list | None] = []  # a file's chunk indexes, when in time order
        for file in self.files:
            self._summarize(file)
        if self.start_ns is None:
            self.start_ns = self.end_ns = 0

    def _files_of(self, directory: pathlib.Path) -> list[pathlib.Path]:
        metadata = directory / 'metadata.yaml'
        if metadata.exists():
            try:
                info = yaml.safe_load(metadata.read_text())['rosbag2_bagfile_information']
            except (yaml.YAMLError, KeyError, TypeError) as error:
                raise BagReadError(f'{metadata}: not rosbag2 metadata ({error})') from None
            if info.get('storage_identifier') == 'sqlite3':
                raise BagReadError(_DB3.format(path=directory))
            files = [directory / name for name in info.get('relative_file_paths', [])]
            self._metadata = {t['topic_metadata']['name']: t['topic_metadata']
                              for t in info.get('topics_with_message_count', [])}
        else:
            if list(directory.glob('*.db3')):
                raise BagReadError(_DB3.format(path=directory))
            files = sorted(directory.glob('*.mcap'))
        missing = [str(f) for f in files if not f.exists()]
        if missing or not files:
            raise BagReadError(f'{directory}: not a bag: '
                               + (f'{", ".join(missing)} missing' if missing
                                  else 'no metadata.yaml and no .mcap file'))
        return files

    def _summarize(self, file: pathlib.Path) -> None:
        cut = BagReadError(f'{file}: no summary: the recorder was killed before it finished '
                           f'the bag; run scripts/record.sh --recover {file.parent}')
        try:
            with open(file, 'rb') as stream:
                magic = stream.read(len(_MAGIC))
                stream.seek(0)
                summary = make_reader(stream).get_summary()
        except (McapError, ValueError, OSError, EOFError) as error:
            if magic == _MAGIC:  # an MCAP file without its end: the footer reads as garbage
                raise cut from None
            raise BagReadError(f'{file}: not an MCAP file ({error})') from None
        if summary is None or summary.statistics is None:
            raise cut
        metadata = self._metadata
        channels = {}
        for channel_id, channel in summary.channels.items():
            schema = summary.schemas.get(channel.schema_id)
            known = metadata.get(channel.topic, {})
            topic = self.topics.get(channel.topic)
            if topic is None:
                offered = known.get('offered_qos_profiles',
                                    channel.metadata.get('offered_qos_profiles', ''))
                topic = self.topics[channel.topic] = BagTopic(
                    channel.topic, known.get('type', schema.name if schema else ''),
                    offered_profiles(offered))
            topic.count += summary.statistics.channel_message_counts.get(channel_id, 0)
            channels[channel_id] = channel.topic
        self._channels.append(channels)
        indexes = list(summary.chunk_indexes)
        self._chunks.append(indexes if indexes and in_time_order(indexes) else None)
        stats = summary.statistics
        if stats.message_count:
            self.start_ns = min(self.start_ns or stats.message_start_time,
                                stats.message_start_time)
            self.end_ns = max(self.end_ns or stats.message_end_time, stats.message_end_time)

    def messages(self, topics=None, start_ns: int | None = None,
                 end_ns: int | None = None) -> Iterator[tuple[int, str, bytes]]:
        """(log time, topic, bytes) in log-time order over every file, of ``topics`` (all
        without), from ``start_ns`` to ``end_ns`` (log times, both included)."""
        wanted = None if topics is None else set(topics)

        def one(index: int, file: pathlib.Path):
            with open(file, 'rb') as stream:
                names = None if wanted is None else [t for t in self._channels[index].values()
                                                     if t in wanted]
                if names == []:
                    return
                if self._chunks[index] is not None:
                    channels = {k: t for k, t in self._channels[index].items()
                                if wanted is None or t in wanted}
                    yield from file_messages(stream, self._chunks[index], channels, start_ns,
                                             end_ns)
                    return
                reader = make_reader(stream)
                for _, channel, message in reader.iter_messages(
                        topics=names, start_time=start_ns,
                        end_time=None if end_ns is None else end_ns + 1,
                        log_time_order=True):
                    yield message.log_time, channel.topic, message.data
        streams = [one(k, f) for k, f in enumerate(self.files)]
        if len(streams) == 1:
            yield from streams[0]
        else:
            yield from heapq.merge(*streams, key=lambda m: m[0])


_DB3 = ('{path}: a SQLite3 bag (.db3): this player reads MCAP; convert it first: '
        'rosbags-convert --src {path} --dst {path}-mcap --dst-storage mcap')
