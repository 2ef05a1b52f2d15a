"""ROS 2 message objects from CDR bytes, read in Python: what rclpy's take gives, cheaper.

rclpy's take of a message converts it twice: CDR into a C struct, then the C struct
into a Python object, through the class's constructor and a property setter per
field. For the 1 kHz topics that is most of a node's CPU in a process of its own
(~20 us a JointState here, against ~6 us read below; a controller answering over DDS
takes three messages a tick). ``reader(msg_type)`` compiles, once per type, a
function that reads the XCDR1 little-endian payload (after its 4-byte encapsulation
header, as a raw subscription takes it) straight into a new message of that class:
its slots are filled as rclpy fills them (numeric sequences as array.array, strings
as str, nested messages as their classes), without the constructor and the setters.
The result equals rclpy's (test/nodes/test_cdr.py: random messages of eight types
the suite subscribes to, against rclpy's own take). Trailing bytes are ignored;
bytes too short raise struct.error.

Not read here (``reader`` returns None: rclpy's own take is used): fixed-size arrays
(rclpy holds them as numpy arrays), octet, char and wstring fields. No rclpy import.
"""
from __future__ import annotations

import array
import struct
from typing import Callable

from .cdr import _SEQUENCE, _STRING, _message_type

#: type: (struct code, size); array.array uses the same codes (but for boolean)
_NUMBERS = {
    'boolean': ('?', 1), 'uint8': ('B', 1), 'int8': ('b', 1), 'int16': ('h', 2),
    'uint16': ('H', 2), 'int32': ('i', 4), 'uint32': ('I', 4), 'int64': ('q', 8),
    'uint64': ('Q', 8), 'float': ('f', 4), 'double': ('d', 8)}

_readers: dict[type, Callable | None] = {}


class _Unsupported(Exception):
    """A field this module does not read."""


def reader(msg_type: type) -> Callable[[bytes], object] | None:
    """``read(data) -> msg``: the message of ``msg_type`` (a rosidl Python class) in the
    CDR bytes ``data``, encapsulation header included; None if a field of the type is
    not read here."""
    if msg_type not in _readers:
        try:
            read = _compile(msg_type)
            _readers[msg_type] = lambda data: read(data, 4)[0]
        except _Unsupported:
            _readers[msg_type] = None
    return _readers[msg_type]


_compiled: dict[type, Callable] = {}


def _compile(msg_type: type) -> Callable:
    """``read(data, offset) -> (msg, offset after it)``."""
    found = _compiled.get(msg_type)
    if found is not None:
        return found
    slots = set(getattr(msg_type, '__slots__', ()))
    fields = msg_type.get_fields_and_field_types()
    if not {f'_{f}' for f in fields} | {'_check_fields'} <= slots:
        raise _Unsupported(f'{msg_type.__name__}: slots not as rosidl generates them')
    names = {'_new': object.__new__, '_T': msg_type, '_array': array.array,
             '_check': msg_type()._check_fields, '_count': struct.Struct('<I').unpack_from}
    lines = ['msg = _new(_T)', 'msg._check_fields = _check']
    for k, (field, kind) in enumerate(fields.items()):
        lines += _field(f'msg._{field}', kind, k, names)
    lines.append('return msg, o')
    source = 'def read(data, o):\n    ' + '\n    '.join(lines) + '\n'
    exec(compile(source, f'<cdr read {msg_type.__module__}.{msg_type.__name__}>', 'exec'),
         names)
    found = _compiled[msg_type] = names['read']
    return found


def _align(size: int) -> list[str]:
    return [] if size == 1 else [f'o += -(o - 4) % {size}']


def _string(target: str) -> list[str]:
    # a uint32 count (the NUL included), the UTF-8 bytes, the NUL
    return ['o += -(o - 4) % 4', '_n, = _count(data, o)',
            f"{target} = data[o + 4:o + 3 + _n].decode('utf-8')", 'o += 4 + _n']


def _field(target: str, kind: str, k: int, names: dict) -> list[str]:
    """Python lines reading a field of type ``kind`` (rosidl's spelling) into ``target``."""
    if kind in _NUMBERS:
        code, size = _NUMBERS[kind]
        unpack = f'_u{kind}'
        names[unpack] = struct.Struct(f'<{code}').unpack_from
        return _align(size) + [f'{target}, = {unpack}(data, o)', f'o += {size}']
    if _STRING.match(kind):
        return _string(target)
    sequence = _SEQUENCE.match(kind)
    if sequence:
        element = sequence.group(1)
        n = f'_c{k}'
        lines = ['o += -(o - 4) % 4', f'{n}, = _count(data, o)', 'o += 4']
        if element in _NUMBERS and element != 'boolean':
            code, size = _NUMBERS[element]
            return lines + [f'_v = _array({code!r})', f'if {n}:'] + [
                '    ' + x for x in _align(size)] + [
                f'    _v.frombytes(data[o:o + {size} * {n}])', f'    o += {size} * {n}',
                f'{target} = _v']
        e = f'_e{k}'
        inner = _field(e, element, k + 1000, names)
        return lines + [f'{target} = _l{k} = []', f'for _ in range({n}):'] + [
            '    ' + x for x in inner] + [f'    _l{k}.append({e})']
    if '/' in kind and '[' not in kind:  # a nested message
        name = f'_r{len(names)}'
        names[name] = _compile(_message_type(kind))
        return [f'{target}, o = {name}(data, o)']
    raise _Unsupported(kind)
