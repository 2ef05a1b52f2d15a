"""Writing rosbag2-compatible MCAP bags from serialized (CDR) messages. No rclpy here.

A bag is a directory: ``metadata.yaml`` (rosbag2_bagfile_information, version 9,
storage ``mcap``) and ``<name>_0.mcap`` with profile ``ros2``: one schema per
type in ``ros2msg`` encoding (the .msg text with every dependency appended in
rosbag2's ``MSG:`` sections), one ``cdr`` channel per topic carrying its
``offered_qos_profiles``, zstd chunks, a ``rosbag2`` metadata record and, on
``close``, the summary with statistics. ``metadata.yaml`` is written when the
bag opens and again when it closes.

After a hard kill the file has no summary; ``recover`` rewrites it from the
chunks that reached the disk and writes metadata.yaml again.

A full disk: the bag keeps a reserve beside its file (``.reserve``, allocated when it
opens and grown with the file by what a chunk adds to the summary). A write the disk has
no room for is undone, the reserve is given up and the write made again into its room;
from then on no message is written, only counted (``unwritten``), and ``close`` finishes
the file (its summary, the rosbag2 record, metadata.yaml) in what is left of the room:
readable, true to what it holds, with the count of what it does not.
"""
from __future__ import annotations

import errno
import os
import pathlib
import re
import shutil
import struct
from typing import Callable, Iterable

import yaml
from mcap.exceptions import EndOfFile, McapError
from mcap.reader import NonSeekingReader
from mcap.records import MessageIndex
from mcap.writer import Writer

from .storage import Storage

ROS_DISTRO = 'jazzy'
#: rmw's infinite duration, as rosbag2 writes it
INFINITE = {'sec': 9223372036, 'nsec': 854775807}
_SEPARATOR = '=' * 80
_PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16',
               'uint16', 'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}


class BagError(RuntimeError):
    """The bag cannot be written or recovered; the message says why."""


#: The room a bag keeps on its disk to be finished when the disk fills: the chunk in
#: flight (twice the chunk size), the summary's schemas and channels, the rosbag2 record
#: and metadata.yaml; and, per chunk written, its chunk index in the summary.
RESERVE_BASE = 64 * 1024
RESERVE_PER_CHUNK = 512
RESERVE_NAME = '.reserve'


def _size(n: float) -> str:
    for unit in ('B', 'KB', 'MB', 'GB'):
        if n < 1024 or unit == 'GB':
            return f'{n:.0f} {unit}' if unit == 'B' else f'{n:.1f} {unit}'
        n /= 1024
    return f'{n:.1f} TB'


class DiskStream:
    """The bag's file, written with os.write, and its reserve (see the module's doc).

    ``on_full(error)`` is called once, when a write found no room (or the reserve could
    not grow); the write that found none has been made again into the reserve's room.
    An OSError of a write that fails again, or of any other kind, goes to the caller."""

    def __init__(self, path: pathlib.Path, chunk_size: int, on_full) -> None:
        self.path = pathlib.Path(path)
        self.reserve_path = self.path.with_name(RESERVE_NAME)
        self.chunk_size = chunk_size
        self.on_full = on_full
        self.full: OSError | None = None
        self.offset = 0
        self.reserved = 0
        self.fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        try:
            self._reserve(2 * chunk_size + RESERVE_BASE)
        except OSError as error:
            os.close(self.fd)
            os.unlink(self.path)
            raise BagError(f'{self.path.parent}: {_size(2 * chunk_size + RESERVE_BASE)} '
                           f'are needed to finish a bag there ({error.strerror}; '
                           f'{self.free()})') from None

    def free(self) -> str:
        usage = shutil.disk_usage(self.path.parent)
        return f'{_size(usage.free)} free of {_size(usage.total)}'

    def _reserve(self, size: int) -> None:
        fd = os.open(self.reserve_path, os.O_WRONLY | os.O_CREAT, 0o644)
        try:
            os.posix_fallocate(fd, 0, size)
        finally:
            os.close(fd)
        self.reserved = size

    def _give_up_reserve(self, error: OSError) -> None:
        self.full = error
        if self.reserved:
            os.unlink(self.reserve_path)
            self.reserved = 0
        self.on_full(error)

    def _write_all(self, view: memoryview) -> None:
        while view:
            view = view[os.write(self.fd, view):]

    def write(self, data) -> int:
        start = self.offset
        try:
            self._write_all(memoryview(data))
        except OSError as error:
            if error.errno != errno.ENOSPC or self.full is not None:
                raise
            os.ftruncate(self.fd, start)  # undone: the file ends where the write began
            os.lseek(self.fd, start, os.SEEK_SET)
            self._give_up_reserve(error)
            self._write_all(memoryview(data))
        self.offset = start + len(data)
        if self.full is None:
            wanted = (2 * self.chunk_size + RESERVE_BASE
                      + (self.offset // self.chunk_size + 1) * RESERVE_PER_CHUNK)
            if wanted > self.reserved:
                try:
                    self._reserve(wanted + 16 * RESERVE_PER_CHUNK)
                except OSError as error:
                    if error.errno != errno.ENOSPC:
                        raise
                    self._give_up_reserve(error)
        return len(data)

    def tell(self) -> int:
        return self.offset

    def fileno(self) -> int:
        return self.fd

    def truncate_to(self, offset: int) -> None:
        os.ftruncate(self.fd, offset)
        self.offset = offset

    def flush(self) -> None:
        pass

    def close(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None
        if self.reserved:
            os.unlink(self.reserve_path)
            self.reserved = 0


def _field_types(text: str, package: str) -> list[str]:
    """The message types (pkg/Type) a .msg text refers to, in order of appearance."""
    found = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) < 2 or '=' in parts[1]:
            continue  # a constant: always primitive
        base = re.sub(r'\[.*\]$', '', parts[0])
        base = re.sub(r'<=\d+$', '', base)
        if base in _PRIMITIVES:
            continue
        if base == 'Header':
            name = 'std_msgs/Header'
        elif '/' in base:
            name = base.replace('/msg/', '/')
        else:
            name = f'{package}/{base}'
        found.append(name)
    return found


def message_definition(type_name: str, read_msg: Callable[[str, str], str]) -> str:
    """The ros2msg text of ``type_name`` (pkg/msg/Type) with its dependencies appended as
    rosbag2 writes them; ``read_msg(package, type)`` returns one .msg file's text."""
    package, _, name = type_name.split('/')
    text = read_msg(package, name)
    parts = [text.rstrip('\n')]
    seen = {f'{package}/{name}'}
    pending = _field_types(text, package)
    while pending:
        dependency = pending.pop(0)
        if dependency in seen:
            continue
        seen.add(dependency)
        dep_package, dep_name = dependency.split('/')
        dep_text = read_msg(dep_package, dep_name)
        parts.append(f'{_SEPARATOR}\nMSG: {dependency}\n{dep_text.rstrip(chr(10))}')
        pending += _field_types(dep_text, dep_package)
    return '\n'.join(parts) + '\n'


#: The messages rosidl generates for an action X (pkg/action/X_<part>), and their fields
#: beyond the .action file's three sections (Goal, Result, Feedback).
_ACTION_MESSAGES = {
    'FeedbackMessage': ('unique_identifier_msgs/UUID goal_id\n'
                        '{package}/{action}_Feedback feedback\n'),
    'SendGoal_Request': 'unique_identifier_msgs/UUID goal_id\n{package}/{action}_Goal goal\n',
    'SendGoal_Response': 'bool accepted\nbuiltin_interfaces/Time stamp\n',
    'GetResult_Request': 'unique_identifier_msgs/UUID goal_id\n',
    'GetResult_Response': 'int8 status\n{package}/{action}_Result result\n',
}
_ACTION_SECTIONS = ('Goal', 'Result', 'Feedback')  # the .action file's, in its order


#: Every message rosidl generates for an action X is named X_<one of these>.
ACTION_PARTS = (*_ACTION_SECTIONS, *_ACTION_MESSAGES)


def split_action_type(name: str) -> tuple[str, str] | None:
    """(X, part) of a message name an action X generates (``X_FeedbackMessage`` ->
    (X, 'FeedbackMessage')); None for any other name."""
    for part in sorted(ACTION_PARTS, key=len, reverse=True):
        if name.endswith('_' + part) and len(name) > len(part) + 1:
            return name[:-len(part) - 1], part
    return None


def action_message(package: str, name: str, read_action: Callable[[str, str], str]) -> str:
    """The .msg text of a message rosidl generates for an action (``X_Goal``, ``X_Feedback``,
    ``X_FeedbackMessage``, ``X_SendGoal_Request`` ...), from the action's .action file
    (``read_action(package, X)``); its own types named pkg/X_Part, as its fields are."""
    split = split_action_type(name)
    if split is None:
        raise BagError(f'{package}/{name}: not a message of an action')
    action, part = split
    if part in _ACTION_MESSAGES:
        read_action(package, action)  # the action must exist
        return _ACTION_MESSAGES[part].format(package=package, action=action)
    sections = re.split(r'^---[ \t]*$', read_action(package, action), flags=re.M)
    if len(sections) != 3:
        raise BagError(f'{package}/action/{action}.action: expected three sections '
                       f'separated by ---, found {len(sections)}')
    return sections[_ACTION_SECTIONS.index(part)].strip('\n') + '\n'


def share_msg_reader(prefixes: Iterable[str]) -> Callable[[str, str], str]:
    """read_msg over ament prefixes (e.g. $AMENT_PREFIX_PATH): <prefix>/share/<pkg>/msg/<T>.msg,
    or for the messages of an action, its <prefix>/share/<pkg>/action/<X>.action
    (action_message)."""
    prefixes = [pathlib.Path(p) for p in prefixes if p]

    def find(package: str, kind: str, name: str) -> str | None:
        for prefix in prefixes:
            path = prefix / 'share' / package / kind / f'{name}.{kind}'
            if path.exists():
                return path.read_text()
        return None

    def read_action(package: str, action: str) -> str:
        text = find(package, 'action', action)
        if text is None:
            raise BagError(f'no definition of {package}/action/{action} under the ament '
                           'prefixes')
        return text

    def read_msg(package: str, name: str) -> str:
        text = find(package, 'msg', name)
        if text is not None:
            return text
        if split_action_type(name) is not None:
            return action_message(package, name, read_action)
        raise BagError(f'no definition of {package}/msg/{name} under the ament prefixes')
    return read_msg


def qos_yaml(profiles: list[dict]) -> str:
    return yaml.safe_dump(profiles, sort_keys=False)


class BagWriter:
    """One bag directory being written. ``add_topic`` once per topic, then ``write``.

    ``on_full(line)`` is told, once, that the disk filled (the module's doc): the line
    names the file and the space. ``unwritten`` counts the messages not written since.

    Split files, as rosbag2 splits: ``NAME_0.mcap``, ``NAME_1.mcap``, ... A new file is
    begun before a message once the file holds ``max_file_bytes`` on disk, or once the
    message is ``max_file_duration_ns`` of log time after the file's first (0: never),
    or on ``split()``; ``on_split(closed, opened)`` is told each time (full paths). Each
    file is complete on its own (schemas, channels, summary), and metadata.yaml lists
    them all."""

    def __init__(self, directory, chunk_size: int = 256 * 1024,
                 file_name: str | None = None, fast: bool = True, on_full=None,
                 max_file_bytes: int = 0, max_file_duration_ns: int = 0,
                 on_split=None, storage: Storage | None = None) -> None:
        """``fast`` False: messages go through the mcap library's add_message (the
        reference the fast path is tested against). ``storage``: the files' layout (a
        preset of bag.storage; by default zstd chunks of ``chunk_size``)."""
        self.storage = storage or Storage(chunk_size=chunk_size)
        chunk_size = self.storage.chunk_size
        self.directory = pathlib.Path(directory)
        if file_name is None and self.directory.exists():
            raise BagError(f'{self.directory}: exists (a bag is never written into an '
                           'existing directory, as rosbag2 refuses one: give a new name)')
        if max_file_bytes < 0 or max_file_duration_ns < 0:
            raise BagError(f'a split after {max_file_bytes} bytes or '
                           f'{max_file_duration_ns * 1e-9:g} s: expected 0 (never) or more')
        self.directory.mkdir(parents=True, exist_ok=True)
        self.chunk_size, self.fast = chunk_size, fast
        self.on_full, self.on_split = on_full, on_split
        self.max_file_bytes, self.max_file_duration_ns = max_file_bytes, max_file_duration_ns
        self.unwritten = 0
        self.full: str | None = None  # the line that said the disk filled
        self.broken: str | None = None  # a write that failed for good: the file ends before
        self.custom_data: dict[str, str] = {}  # metadata.yaml's custom_data (strings)
        self.topics: dict[str, dict] = {}
        self.files: list[dict] = []  # per file: path, first, last, count
        self.first = self.last = None
        self.closed = False
        self._open_file(file_name or f'{self.directory.name}_0.mcap')
        self.write_metadata()

    @property
    def file_name(self) -> str:
        return self.files[-1]['path']

    def _open_file(self, name: str) -> None:
        self._stream = DiskStream(self.directory / name, self.chunk_size, self._full)
        self._writer = self.storage.writer(self._stream)
        self._writer.start(profile='ros2', library='scara-suite bag_recorder')
        self._append = _message_appender(self._writer, self.fast)
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self.files.append({'path': name, 'first': None, 'last': None, 'count': 0})
        for topic in self.topics:
            self._register(topic)

    def _finish_file(self) -> None:
        self._writer.add_metadata('rosbag2', {
            'serialized_metadata': yaml.safe_dump(self.metadata(), sort_keys=False)})
        self._writer.finish()

    def _full(self, error: OSError) -> None:
        count = sum(t['count'] for t in self.topics.values())
        self.full = (f'{self._stream.path}: no space left on the device '
                     f'({self._stream.free()}): {count} messages written, no more; the bag is '
                     'finished at its last chunk when the recording stops')
        if self.on_full is not None:
            self.on_full(self.full)

    def _break(self, error: OSError) -> None:
        """A write failed for good: what the file does not hold leaves the counts, and the
        file ends where its last whole write did."""
        for channel, count in _in_flight(self._writer).items():
            for topic, entry in self.topics.items():
                if self._channels.get(topic) == channel:
                    entry['count'] -= count
                    self.files[-1]['count'] -= count
                    self.unwritten += count
        self._stream.truncate_to(self._stream.offset)
        self.broken = (f'{self._stream.path}: {error.strerror}: the file ends at its last '
                       'whole chunk, without a summary (bag_recorder --recover rewrites it '
                       'where there is room)')

    def _register(self, topic: str) -> None:
        entry = self.topics[topic]
        type_name = entry['type']
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding='ros2msg', data=entry['definition'].encode())
        self._channels[topic] = self._writer.register_channel(
            topic=topic, message_encoding='cdr', schema_id=self._schemas[type_name],
            metadata={'offered_qos_profiles': qos_yaml(entry['qos'])})

    def add_topic(self, topic: str, type_name: str, definition: str,
                  offered_qos: list[dict], type_hash: str = '') -> int:
        """Register a topic (its schema once per type); returns the channel id."""
        if topic not in self.topics:
            self.topics[topic] = {'type': type_name, 'definition': definition,
                                  'qos': offered_qos, 'hash': type_hash, 'count': 0,
                                  'sequence': 0}
            self._register(topic)
        return self._channels[topic]

    def split(self) -> tuple[str, str] | None:
        """Finish the file being written and begin the next; (closed, opened) paths, or
        None when nothing more is written (closed, full, broken)."""
        if self.closed or self.full is not None or self.broken is not None:
            return None
        closed = self._stream.path
        try:
            self._finish_file()
        except OSError as error:
            self._break(error)
            return None
        self._stream.close()
        self._open_file(f'{self.directory.name}_{len(self.files)}.mcap')
        self.write_metadata()
        if self.on_split is not None:
            self.on_split(str(closed), str(self._stream.path))
        return str(closed), str(self._stream.path)

    def write_window(self, messages: list) -> str | None:
        """A snapshot: ``messages`` ((topic, data, log time, publish time, sequence), in
        log-time order) as a file of their own, finished at once (readable while the
        recording goes on); its path, or None when nothing more is written. The next file
        is begun empty; one still empty when the bag is closed is removed."""
        if self.files[-1]['count']:
            self.split()
        for message in messages:
            self.write(*message)
        path = self._stream.path
        if self.split() is None:
            return None if self.full is not None or self.broken is not None else str(path)
        return str(path)

    def _split_due(self, log_time_ns: int) -> bool:
        current = self.files[-1]
        if not current['count']:
            return False
        return ((self.max_file_bytes and self._stream.offset >= self.max_file_bytes) or
                (self.max_file_duration_ns and
                 log_time_ns - current['first'] >= self.max_file_duration_ns))

    def write(self, topic: str, data: bytes, log_time_ns: int,
              publish_time_ns: int | None = None, sequence: int | None = None) -> None:
        if self.full is None and self.broken is None and self._split_due(log_time_ns):
            self.split()
        if self.full is not None or self.broken is not None:
            self.unwritten += 1
            return
        entry, current = self.topics[topic], self.files[-1]
        entry['count'] += 1
        current['count'] += 1
        entry['sequence'] = sequence if sequence is not None else entry['count']
        try:
            self._append(self._channels[topic], log_time_ns, data,
                         publish_time_ns or log_time_ns, entry['sequence'] & 0xFFFFFFFF)
        except OSError as error:
            self._break(error)
            return
        current['first'] = _earliest(current['first'], log_time_ns)
        current['last'] = _latest(current['last'], log_time_ns)
        self.first = _earliest(self.first, log_time_ns)
        self.last = _latest(self.last, log_time_ns)

    def metadata(self) -> dict:
        count = sum(t['count'] for t in self.topics.values())
        start = self.first or 0
        duration = (self.last - self.first) if self.first is not None else 0
        custom = dict(self.custom_data)
        if self.unwritten or self.full or self.broken:
            custom.update({'scara.messages_not_written': str(self.unwritten),
                           'scara.not_written_because': self.broken or self.full})
        return {'rosbag2_bagfile_information': {
            'version': 9,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': count,
            'topics_with_message_count': [
                {'topic_metadata': {'name': name, 'type': t['type'],
                                    'serialization_format': 'cdr',
                                    'offered_qos_profiles': t['qos'],
                                    'type_description_hash': t['hash']},
                 'message_count': t['count']}
                for name, t in self.topics.items()],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [f['path'] for f in self.files],
            'files': [{'path': f['path'],
                       'starting_time': {'nanoseconds_since_epoch': f['first'] or 0},
                       'duration': {'nanoseconds': (f['last'] - f['first'])
                                    if f['first'] is not None else 0},
                       'message_count': f['count']} for f in self.files],
            'custom_data': custom,
            'ros_distro': ROS_DISTRO,
        }}

    def write_metadata(self) -> None:
        path = self.directory / 'metadata.yaml'
        temporary = path.with_suffix('.yaml.tmp')
        temporary.write_text(yaml.safe_dump(self.metadata(), sort_keys=False))
        os.replace(temporary, path)

    def close(self) -> dict:
        """Finish the file (rosbag2 metadata record, summary, statistics) and metadata.yaml;
        after a full disk, in the reserve's room. Returns the metadata; ``broken`` says
        when the file could not be finished."""
        if self.closed:
            return self.metadata()
        self.closed = True
        if self.broken is None:
            try:
                self._finish_file()
            except OSError as error:
                self._break(error)
        self._stream.close()
        if len(self.files) > 1 and not self.files[-1]['count'] and self.broken is None:
            # begun after a snapshot (write_window) and never written: not a part of the bag
            self._stream.path.unlink(missing_ok=True)
            self.files.pop()
        try:
            self.write_metadata()
        except OSError as error:
            self.broken = (self.broken or '') + (f'; metadata.yaml not written: '
                                                 f'{error.strerror}')
        return self.metadata()


def _earliest(known: int | None, t: int) -> int:
    return t if known is None else min(known, t)


def _latest(known: int | None, t: int) -> int:
    return t if known is None else max(known, t)


def _in_flight(writer: Writer) -> dict[int, int]:
    """{channel: messages} of the chunk being built (not yet in the file)."""
    try:
        indices = writer._Writer__chunk_builder.message_indices
    except AttributeError:
        return {}
    return {channel: len(index.records) for channel, index in indices.items()}


#: A Message record's opcode, length, channel id, sequence, log and publish times.
_MESSAGE = struct.Struct('<BQHIQQ')
_MESSAGE_OPCODE = 0x05
_MESSAGE_FIXED = 22  # bytes of a Message record's fields before its data


def _widen(span, first: bool, log_time: int) -> None:
    """Extend the message time bounds of ``span`` (the file's statistics, or a chunk) to
    ``log_time``, as the library does; ``first``: ``span`` has no message yet."""
    if first or log_time < span.message_start_time:
        span.message_start_time = log_time
    if log_time > span.message_end_time:
        span.message_end_time = log_time


def _message_appender(writer: Writer, fast: bool = True
                      ) -> Callable[[int, int, bytes, int, int], None]:
    """``append(channel, log_time, data, publish_time, sequence)``: what
    ``writer.add_message`` does to a chunked file, in one struct pack instead of the
    library's dozens of small writes (a recorder at 5 kHz of messages: ~7 -> ~2 us a
    message). It keeps the same statistics, chunk time bounds and message index, so the
    file is byte for byte the library's (test/core/test_mcap_bag.py). For an mcap
    whose Writer is not laid out as 1.6's (or with ``fast`` False), the library's own
    add_message."""
    try:
        statistics = writer._Writer__statistics
        chunk = writer._Writer__chunk_builder
        chunk_size = writer._Writer__chunk_size
        finalize = writer._Writer__finalize_chunk
        buffer_of = chunk.record_writer
        buffer_of._buffer.tell()
    except AttributeError:
        chunk = None
    if chunk is None or not fast:
        def append(channel, log_time, data, publish_time, sequence):
            writer.add_message(channel, log_time=log_time, data=data,
                               publish_time=publish_time, sequence=sequence)
        return append
    pack = _MESSAGE.pack
    indices = chunk.message_indices
    counts = statistics.channel_message_counts

    def append(channel, log_time, data, publish_time, sequence):
        _widen(statistics, statistics.message_count == 0, log_time)
        counts[channel] += 1
        statistics.message_count += 1
        _widen(chunk, chunk.num_messages == 0, log_time)
        index = indices.get(channel)
        if index is None:
            index = indices[channel] = MessageIndex(channel_id=channel, records=[])
        buffer = buffer_of._buffer  # a new BytesIO after each chunk
        index.records.append((log_time, buffer.tell()))
        chunk.num_messages += 1
        buffer.write(pack(_MESSAGE_OPCODE, _MESSAGE_FIXED + len(data), channel, sequence,
                          log_time, publish_time))
        buffer.write(data)
        if buffer.tell() > chunk_size:  # the library's __maybe_finalize_chunk
            finalize()
    return append


def _split_index(path: pathlib.Path) -> tuple[int, str]:
    """A split file's place: NAME_<k>.mcap sorts by k (NAME_10 after NAME_9)."""
    tail = path.stem.rsplit('_', 1)[-1]
    return (int(tail) if tail.isdigit() else -1, path.name)


def _finished_file(path: pathlib.Path) -> dict:
    """What a finished file holds, from its summary: {'path', 'first', 'last', 'count',
    'topics': {topic: (type, definition, offered, count)}}."""
    from mcap.reader import SeekingReader

    with open(path, 'rb') as stream:
        summary = SeekingReader(stream).get_summary()
    statistics = summary.statistics
    topics = {}
    for channel_id, channel in summary.channels.items():
        schema = summary.schemas[channel.schema_id]
        topics[channel.topic] = (schema.name, schema.data.decode(), yaml.safe_load(
            channel.metadata.get('offered_qos_profiles', '[]')),
            statistics.channel_message_counts.get(channel_id, 0))
    count = statistics.message_count
    return {'path': path.name, 'count': count, 'topics': topics,
            'first': statistics.message_start_time if count else None,
            'last': statistics.message_end_time if count else None}


def recover(directory) -> dict:
    """Rewrite a bag whose recorder was killed: every message of the chunks that reached
    the disk is kept (the damaged file stays beside it as ``*.mcap.damaged``), and the
    summary and metadata.yaml are written again. Of a split bag only the last file can
    be cut (each one before it was finished when the next began): the others are kept
    as they are and counted from their summaries. Returns the metadata."""
    directory = pathlib.Path(directory)
    files = sorted(directory.glob('*.mcap'), key=_split_index)
    if not files:
        raise BagError(f'{directory}: no .mcap file to recover')
    try:
        finished = [_finished_file(f) for f in files[:-1]]
    except (McapError, EndOfFile, struct.error, OSError) as error:
        raise BagError(f'{directory}: a file before the last is not finished ({error}): '
                       'not a bag this recorder split') from None
    original = files[-1]
    damaged = original.with_name(original.name + '.damaged')
    os.replace(original, damaged)
    metadata_path = directory / 'metadata.yaml'
    known = {}
    if metadata_path.exists():
        info = yaml.safe_load(metadata_path.read_text())['rosbag2_bagfile_information']
        known = {t['topic_metadata']['name']: t['topic_metadata']
                 for t in info['topics_with_message_count']}
    bag = BagWriter(directory, file_name=original.name)
    for done in finished:  # the files kept: their topics and counts, before the last's
        for topic, (type_name, definition, offered, count) in done['topics'].items():
            meta = known.get(topic, {})
            bag.add_topic(topic, type_name, definition,
                          meta.get('offered_qos_profiles') or offered,
                          meta.get('type_description_hash', ''))
            bag.topics[topic]['count'] += count
        if done['count']:
            bag.first = _earliest(bag.first, done['first'])
            bag.last = _latest(bag.last, done['last'])
    bag.files[:0] = [{key: done[key] for key in ('path', 'first', 'last', 'count')}
                     for done in finished]
    with open(damaged, 'rb') as stream:
        try:
            for schema, channel, message in NonSeekingReader(stream).iter_messages(
                    log_time_order=False):
                meta = known.get(channel.topic, {})
                offered = meta.get('offered_qos_profiles') or yaml.safe_load(
                    channel.metadata.get('offered_qos_profiles', '[]'))
                bag.add_topic(channel.topic, schema.name, schema.data.decode(), offered,
                              meta.get('type_description_hash', ''))
                bag.write(channel.topic, message.data, message.log_time,
                          message.publish_time, message.sequence)
        except (EndOfFile, struct.error):  # the truncated tail: everything before it is kept
            pass  # (a short read in a record's body, or in its opcode and length)
    return bag.close()
