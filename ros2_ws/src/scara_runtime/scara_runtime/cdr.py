"""CDR bytes of a ROS 2 message object, written in Python, byte for byte what rmw writes.

The suite's volatile publishers write these bytes (runtime.intra_process): the
container serializes a hosted topic once for its hosted consumers of bytes (the
recorder, the Foxglove bridge) and for DDS, a node in a process of its own for DDS;
rmw publishes serialized messages as they are. ``encoder(msg_type)`` compiles,
once per type, a function that writes the XCDR1 little-endian stream straight from
the message's fields, and, per shape of the stream (its strings and sequence
lengths), one struct.Struct that packs the whole payload in one call: ~1.6 us a
JointState here, against ~6 us for rclpy's serialize_message; in the 1 kHz loop
a DDS write of these bytes costs ~10 us less than rclpy's conversion of the
message object.

``serialize_message`` is no substitute: here it returns the buffer it allocated,
with stray trailing bytes and uninitialised padding (strict readers refuse
them); rmw's own publish writes exactly the payload with zero padding, and so
does this (test/nodes/test_cdr.py compares them byte for byte over random
messages). wstring and char fields are not supported (none of the suite's types
has one): ``encoder`` raises ValueError, and such a topic keeps its DDS path.
No rclpy import here.
"""
from __future__ import annotations

import importlib
import re
import struct
import sys

#: The encapsulation header: CDR, little endian, no options.
HEADER = b'\x00\x01\x00\x00'
_PRIMITIVES = {  # type: (struct code, size)
    'boolean': ('?', 1), 'octet': ('c', 1), 'uint8': ('B', 1),
    'int8': ('b', 1), 'int16': ('h', 2), 'uint16': ('H', 2), 'int32': ('i', 4),
    'uint32': ('I', 4), 'int64': ('q', 8), 'uint64': ('Q', 8), 'float': ('f', 4),
    'double': ('d', 8)}
_SEQUENCE = re.compile(r'sequence<([^,>]+(?:<[^>]*>)?)(?:, *\d+)?>$')
_ARRAY = re.compile(r'(.+)\[(\d+)\]$')
_STRING = re.compile(r'string(<\d+>)?$')
_LITTLE = sys.byteorder == 'little'

#: A type whose shapes keep changing (more misses than hits past this many) stops being
#: specialized: each miss compiles a packer (~0.1 ms).
MISS_LIMIT = 32
#: The most values a specialized packer takes (a bigger message is written field by field).
PACK_LIMIT = 1024

_encoders: dict[type, object] = {}


class _Unspecializable(Exception):
    """A message this module writes field by field only (octet or char data, too big)."""


def encoder(msg_type: type):
    """``encode(msg) -> bytes``: the CDR payload of a message of ``msg_type`` (a rosidl
    Python class), encapsulation header included, as a raw subscription receives it.

    A stream's messages keep one shape (the same strings, the same sequence lengths):
    the encoder compiles, for the shape of the message it last saw, one struct.Struct
    that packs the whole payload at once (strings, counts and padding are constants
    of it), guarded by a check of that shape. A message of another shape compiles
    a new one; a stream whose shapes keep changing is written field by field. One
    encoder per stream (each call makes a new one: two publishers of a type keep a
    shape each)."""
    generic = _encoders.get(msg_type)
    if generic is None:
        write = _writer(msg_type)

        def generic(msg) -> bytes:
            out = bytearray(HEADER)
            write(out, msg)
            return bytes(out)
        _encoders[msg_type] = generic
    return _ShapeCache(msg_type, generic).encode


class _ShapeCache:
    """The packer of the last shape seen, recompiled on a change of shape (see encoder)."""

    def __init__(self, msg_type: type, generic) -> None:
        self.msg_type = msg_type
        self.generic = generic
        self.packer = None
        self.hits = self.misses = 0

    def encode(self, msg) -> bytes:
        packer = self.packer
        if packer is not None:
            try:
                data = packer(msg)
            except Exception:  # a field of an unexpected type: the generic writer says why
                data = None
            if data is not None:
                self.hits += 1
                return data
        if self.misses > MISS_LIMIT and self.misses > self.hits:
            self.packer = None
            return self.generic(msg)
        self.misses += 1
        try:
            self.packer = _packer(self.msg_type, msg)
            data = self.packer(msg)
        except Exception:
            self.packer, data = None, None
        return data if data is not None else self.generic(msg)


_by_type: dict[type, object] = {}


def encode(msg) -> bytes:
    """The CDR payload of ``msg`` (see encoder; one encoder per type)."""
    found = _by_type.get(type(msg))
    if found is None:
        found = _by_type[type(msg)] = encoder(type(msg))
    return found(msg)


# -- compiling ---------------------------------------------------------------------------

_writers: dict[type, object] = {}


def _writer(msg_type: type):
    """``write(out, msg)``: appends ``msg`` to the bytearray ``out`` (whose payload starts
    after the 4-byte encapsulation header, the origin of CDR's alignment)."""
    found = _writers.get(msg_type)
    if found is not None:
        return found
    lines, names = [], {'_pack': struct.pack, '_bytes_of': _bytes_of, '_text': _text}
    for k, (field, kind) in enumerate(msg_type.get_fields_and_field_types().items()):
        lines += _field(f'msg.{field}', kind, k, names)
    body = '\n    '.join(lines) or 'pass'
    source = f'def write(out, msg):\n    {body}\n'
    exec(compile(source, f'<cdr {msg_type.__module__}.{msg_type.__name__}>', 'exec'), names)
    found = _writers[msg_type] = names['write']
    return found


def _align(size: int) -> list[str]:
    if size == 1:
        return []
    return [f'out += bytes(-(len(out) - 4) % {size})']


def _field(value: str, kind: str, k: int, names: dict) -> list[str]:
    """Python lines appending the field ``value`` of type ``kind`` (rosidl's spelling)."""
    if kind in _PRIMITIVES:
        code, size = _PRIMITIVES[kind]
        return _align(size) + [f"out += _pack('<{code}', {value})"]
    if _STRING.match(kind):
        return ['out += bytes(-(len(out) - 4) % 4)', f'_t = _text({value})',
                "out += _pack('<I', len(_t) + 1)", 'out += _t', "out += b'\\x00'"]
    sequence, array = _SEQUENCE.match(kind), _ARRAY.match(kind)
    if sequence or array:
        element = (sequence or array).group(1)
        v = f'_v{k}'
        lines = [f'{v} = {value}']
        if sequence:
            lines += ['out += bytes(-(len(out) - 4) % 4)', f"out += _pack('<I', len({v}))"]
        if element in _PRIMITIVES:
            code, size = _PRIMITIVES[element]
            lines += [f'if len({v}):'] + ['    ' + x for x in _align(size)] + [
                f"    out += _bytes_of({v}, '{code}')"]
            return lines
        inner = _field(f'_e{k}', element, k + 1000, names)
        return lines + [f'for _e{k} in {v}:'] + ['    ' + x for x in inner]
    if '/' in kind:  # a nested message
        name = f'_w{len(names)}'
        names[name] = _writer(_message_type(kind))
        return [f'{name}(out, {value})']
    raise ValueError(f'CDR encoding of {kind!r} fields is not supported')


class _Shape:
    """The struct format of one message shape, built field by field at static offsets.
    Constant bytes in a row (strings, counts, padding) become one ``Ns`` item."""

    def __init__(self) -> None:
        self.fmt = ['<']
        self.args: list[str] = []  # Python expressions, in the order of the format
        self.checks: list[str] = []  # Python conditions: the message has this shape
        self.names: dict = {}
        self.offset = 0  # from the start of the payload (after the encapsulation header)
        self.values = 0
        self.pending = bytearray(HEADER)  # constant bytes not yet in the format

    def pad(self, size: int) -> None:
        gap = -self.offset % size
        if gap:
            self.pending += bytes(gap)
            self.offset += gap

    def constant(self, data: bytes) -> None:
        self.pending += data
        self.offset += len(data)

    def flush(self) -> None:
        """Put the pending constant bytes in the format, as one argument."""
        if self.pending:
            name = f'_c{len(self.names)}'
            self.names[name] = bytes(self.pending)
            self.fmt.append(f'{len(self.pending)}s')
            self.args.append(name)
            self.pending = bytearray()

    def check(self, expression: str, value) -> None:
        name = f'_k{len(self.names)}'
        self.names[name] = value
        self.checks.append(f'{expression} == {name}')

    def numbers(self, code: str, size: int, expression: str, count: int | None) -> None:
        if count == 0:  # an empty sequence is its count alone: no alignment after it
            return
        self.pad(size)
        self.flush()
        self.values += 1 if count is None else count
        if self.values > PACK_LIMIT:
            raise _Unspecializable('too many values')
        if count is None:
            self.fmt.append(code)
            self.args.append(expression)
        else:
            self.fmt.append(f'{count}{code}')
            self.args.append(f'*{expression}')
        self.offset += size * (1 if count is None else count)

    def string(self, expression: str, value: str) -> None:
        self.check(expression, value)
        self.text(value)

    def text(self, value: str) -> None:
        """A string's bytes as a constant: aligned count (NUL included), UTF-8, NUL."""
        encoded = _text(value)
        self.pad(4)
        self.constant(struct.pack('<I', len(encoded) + 1) + encoded + b'\x00')

    def message(self, msg_type: type, expression: str, msg) -> None:
        for field, kind in msg_type.get_fields_and_field_types().items():
            self.field(kind, f'{expression}.{field}', getattr(msg, field))

    def field(self, kind: str, expression: str, value) -> None:
        if kind in _PRIMITIVES:
            code, size = _PRIMITIVES[kind]
            if code == 'c':
                raise _Unspecializable(kind)
            self.numbers(code, size, expression, None)
            return
        if _STRING.match(kind):
            self.string(expression, value)
            return
        sequence, array = _SEQUENCE.match(kind), _ARRAY.match(kind)
        if sequence or array:
            element = (sequence or array).group(1)
            count = len(value)
            if sequence and _STRING.match(element) and isinstance(value, (list, tuple)):
                # names: one comparison of the whole list (of its own type: a list never
                # equals a tuple) checks the count and every string
                self.check(expression, type(value)(value))
                self.pad(4)
                self.constant(struct.pack('<I', count))
                for text in value:
                    self.text(text)
                return
            if sequence:
                self.check(f'len({expression})', count)
                self.pad(4)
                self.constant(struct.pack('<I', count))
            if element in _PRIMITIVES:
                code, size = _PRIMITIVES[element]
                if code == 'c' or (count and isinstance(value, (bytes, bytearray))):
                    raise _Unspecializable(kind)
                if count and getattr(value, 'typecode', None) == code and _LITTLE:
                    # rosidl keeps numeric sequences as array.array: its buffer is the CDR
                    self.check(f'{expression}.typecode', code)
                    self.pad(size)
                    self.flush()
                    self.values += 1
                    self.fmt.append(f'{size * count}s')
                    self.args.append(f'{expression}.tobytes()')
                    self.offset += size * count
                    return
                self.numbers(code, size, expression, count)
                return
            for k in range(count):
                self.field(element, f'{expression}[{k}]', value[k])
            return
        if '/' in kind:
            self.message(_message_type(kind), expression, value)
            return
        raise _Unspecializable(kind)


def _packer(msg_type: type, msg):
    """``pack(msg) -> bytes | None``: the payload of any message of ``msg``'s shape, None
    for a message of another shape."""
    shape = _Shape()
    shape.message(msg_type, 'msg', msg)
    shape.flush()
    names = dict(shape.names)
    condition = ' and '.join(shape.checks) or 'True'
    arguments = ', '.join(shape.args)
    source = (f'def pack(msg):\n    if {condition}:\n        return _pack({arguments})\n'
              '    return None\n')
    names['_pack'] = struct.Struct(''.join(shape.fmt)).pack
    exec(compile(source, f'<cdr shape {msg_type.__name__}>', 'exec'), names)
    return names['pack']


def _message_type(kind: str) -> type:
    package, name = kind.split('/')[0], kind.split('/')[-1]
    return getattr(importlib.import_module(f'{package}.msg'), name)


def _text(value: str) -> bytes:
    return value.encode('utf-8')


def _bytes_of(values, code: str) -> bytes:
    """The little-endian bytes of a sequence of numbers as rosidl holds them: array.array,
    numpy array, bytes, or a list."""
    if isinstance(values, (bytes, bytearray)):
        return bytes(values)
    if getattr(values, 'typecode', None) == code and _LITTLE:  # array.array
        return values.tobytes()
    if getattr(values, 'dtype', None) is not None:  # numpy
        return values.astype(f'<{code}', copy=False).tobytes()
    return struct.pack(f'<{len(values)}{code}', *values)
