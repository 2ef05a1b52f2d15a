"""CDR bytes of a ROS 2 message object, written in Python, byte for byte what rmw writes.

The container serializes a hosted topic once for its hosted consumers of bytes (the
recorder, the Foxglove bridge: runtime.intra_process): ``encoder(msg_type)``
compiles, once per type, a function that writes the XCDR1 little-endian stream
straight from the message's fields (arrays of numbers are copied whole from their
array.array / numpy buffers). The bytes go to those consumers, and to DDS with
``Publisher.publish(bytes)`` when an outside subscriber is matched (rmw publishes
serialized messages as they are). In a 1 kHz loop this costs about what rclpy's
own conversion does, so it is used only where bytes are needed anyway: for
publishing alone rclpy's path is as fast.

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

_encoders: dict[type, object] = {}


def encoder(msg_type: type):
    """``encode(msg) -> bytes``: the CDR payload of a message of ``msg_type`` (a rosidl
    Python class), encapsulation header included, as a raw subscription receives it."""
    found = _encoders.get(msg_type)
    if found is None:
        write = _writer(msg_type)

        def encode(msg) -> bytes:
            out = bytearray(HEADER)
            write(out, msg)
            return bytes(out)
        found = _encoders[msg_type] = encode
    return found


def encode(msg) -> bytes:
    """The CDR payload of ``msg`` (see encoder)."""
    return encoder(type(msg))(msg)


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
