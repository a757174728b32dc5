"""The CDR wire format of a rosidl message type, encoded and decoded without building message objects.

rclpy hands every message over as an instance of its generated Python class:
the constructor builds a numpy array per fixed-size array field, and
serializing or deserializing walks every field through a Python property. For
the lockstep graph's per-step streams that costs more than the DDS write
itself (docs/BENCHMARKS.md, "Third pass"). A :class:`MessageCodec` reads a
type's layout from its generated class once (``SLOT_TYPES``), then turns plain
named tuples into the bytes the middleware sends, and back, with one
``struct`` call each way:

    STATE = MessageCodec(State)
    publisher.publish(STATE.encode(value))        # rclpy publishes bytes as they are
    node.create_subscription(State, "state", lambda data: use(STATE.decode(data)), qos, raw=True)

The bytes are plain CDR (XCDR1) with its 4-byte encapsulation header, the
format rmw_fastrtps writes in Jazzy: any subscriber, ``ros2 bag`` or Foxglove
reads them as the ordinary message. ``tests/unit/msgs/test_cdr.py`` checks
every quadmanip message and the standard ones the graph uses against rclpy's
own serializer, both ways.

A decoded value is a named tuple per message type (``codec.value_type``; a
nested message is a nested named tuple): arrays and sequences become tuples,
strings ``str``. :meth:`MessageCodec.encode` accepts any object with the
fields as attributes, so a named tuple, a ``_replace``'d one or an rclpy
message object all work. Supported: the primitive types, strings, nested
messages, fixed arrays and (bounded or unbounded) sequences of primitives
and of strings; not wstring, long double or sequences of messages.
"""

from __future__ import annotations

import collections
import struct
from typing import Dict, List, Tuple

# rosidl primitive type name -> struct code
_PRIMITIVE_CODES = {
    "boolean": "?", "octet": "B", "char": "B", "uint8": "B", "int8": "b", "uint16": "H", "int16": "h",
    "uint32": "I", "int32": "i", "uint64": "Q", "int64": "q", "float": "f", "double": "d",
}
_ENCAPSULATION = {b"\x00\x01": "<", b"\x00\x00": ">"}  # CDR_LE, CDR_BE; options bytes follow
_HEADER_LE = b"\x00\x01\x00\x00"
_HEADER_SIZE = 4


class CdrError(ValueError):
    """Bytes that are not a valid CDR encoding of the type, or a value that does not fit it."""


# A leaf is one wire item in order: ("fixed", code, count, name) for a primitive (count 0) or a fixed array,
# ("string", name), ("sequence", code, bound, name), ("strings", bound, name). `name` is the field's path from
# the type ("quadmanip_msgs/State.header.stamp.sec"), for error messages.
Leaf = tuple


def _padding(position: int, size: int) -> int:
    return -position % size


class MessageCodec:
    """Encode and decode one rosidl message type (see the module docstring)."""

    def __init__(self, message_type):
        self.message_type = message_type
        self.type_name = _type_name(message_type)
        self.leaves: List[Leaf] = []
        self.value_type, self._getters = _build_shape(message_type, self.type_name, self.leaves)
        self._encoders: Dict[tuple, struct.Struct] = {}
        self._decoder = _Decoder(self.leaves)
        self.default = self.decode(self.encode(message_type()))

    # --- encoding -----------------------------------------------------------------------------------
    def encode(self, value) -> bytes:
        """CDR bytes (little-endian, with the encapsulation header) of ``value``."""
        arguments: list = [_HEADER_LE]
        dynamic: list = []  # the lengths of the variable-size leaves: they fix the layout
        try:
            for leaf, get in zip(self.leaves, self._getters):
                _flatten_leaf(leaf, get(value), arguments, dynamic)
            layout = tuple(dynamic)
            packer = self._encoders.get(layout)
            if packer is None:
                packer = self._encoders[layout] = struct.Struct(_encoding_format(self.leaves, layout))
            return packer.pack(*arguments)
        except (struct.error, TypeError, AttributeError, UnicodeError) as error:
            raise CdrError(f"{self.type_name}: cannot encode {self._offending_field(value) or 'value'}: "
                           f"{error}") from None

    def _offending_field(self, value) -> str:
        """The first field of ``value`` that does not encode on its own (for the error message)."""
        for leaf, get in zip(self.leaves, self._getters):
            try:
                item = get(value)
            except AttributeError:
                return f"field {leaf[-1]} (missing)"
            try:
                arguments: list = [_HEADER_LE]
                dynamic: list = []
                _flatten_leaf(leaf, item, arguments, dynamic)
                struct.pack(_encoding_format([leaf], tuple(dynamic)), *arguments)
            except (struct.error, TypeError, AttributeError, UnicodeError):
                return f"field {leaf[-1]} = {item!r}"
        return ""

    # --- decoding -----------------------------------------------------------------------------------
    def decode(self, data) -> tuple:
        """The value (a ``value_type`` named tuple) that CDR bytes ``data`` encode."""
        if len(data) < _HEADER_SIZE or bytes(data[:2]) not in _ENCAPSULATION:
            raise CdrError(f"{self.type_name}: not a CDR encapsulation (first bytes {bytes(data[:4]).hex()})")
        try:
            leaves = self._decoder.decode(data, _ENCAPSULATION[bytes(data[:2])])
        except (struct.error, UnicodeError, IndexError) as error:
            raise CdrError(f"{self.type_name}: {len(data)} bytes do not decode: {error}") from None
        return _assemble(self.value_type, iter(leaves))


def _flatten_leaf(leaf: Leaf, item, arguments: list, dynamic: list) -> None:
    """Append the struct arguments of one leaf's value; record its length if it is variable-size."""
    kind = leaf[0]
    if kind == "fixed":
        if leaf[2]:
            if len(item) != leaf[2]:
                raise CdrError(f"{leaf[3]}: needs exactly {leaf[2]} elements, got {len(item)}")
            arguments.extend(item)
        else:
            arguments.append(item)
    elif kind == "string":
        encoded = item.encode("utf-8")
        dynamic.append(len(encoded))
        arguments.extend((len(encoded) + 1, encoded))  # the length counts the terminating NUL
    elif kind == "sequence":
        if leaf[2] is not None and len(item) > leaf[2]:
            raise CdrError(f"{leaf[3]}: at most {leaf[2]} elements, got {len(item)}")
        dynamic.append(len(item))
        arguments.append(len(item))
        arguments.extend(item)
    else:  # strings
        if leaf[1] is not None and len(item) > leaf[1]:
            raise CdrError(f"{leaf[2]}: at most {leaf[1]} elements, got {len(item)}")
        encoded_items = [text.encode("utf-8") for text in item]
        dynamic.append(tuple(len(encoded) for encoded in encoded_items))
        arguments.append(len(encoded_items))
        for encoded in encoded_items:
            arguments.extend((len(encoded) + 1, encoded))


def _type_name(message_type) -> str:
    module = message_type.__module__.split(".")[0]
    return f"{module}/{message_type.__name__}"


def _build_shape(message_type, path: str, leaves: List[Leaf]):
    """The named-tuple class of ``message_type`` and one getter per leaf (appended to ``leaves``)."""
    from rosidl_parser import definition

    names = list(message_type.get_fields_and_field_types())
    getters = []
    field_types = []
    for name, slot in zip(names, message_type.SLOT_TYPES):
        dotted = f"{path}.{name}"
        if isinstance(slot, definition.NamespacedType):
            nested = _import_message(slot)
            nested_type, nested_getters = _build_shape(nested, dotted, leaves)
            getters.extend(_chained(name, getter) for getter in nested_getters)
            field_types.append(("message", nested_type))
            continue
        if isinstance(slot, definition.AbstractString):
            if isinstance(slot, definition.AbstractWString):
                raise TypeError(f"{dotted}: wstring is not supported")
            leaves.append(("string", dotted))
        elif isinstance(slot, definition.BasicType):
            leaves.append(("fixed", _code(slot, dotted), 0, dotted))
        elif isinstance(slot, definition.Array):
            leaves.append(("fixed", _code(slot.value_type, dotted), slot.size, dotted))
        elif isinstance(slot, definition.AbstractSequence):
            bound = slot.maximum_size if isinstance(slot, definition.BoundedSequence) else None
            if isinstance(slot.value_type, definition.AbstractString):
                leaves.append(("strings", bound, dotted))
            else:
                leaves.append(("sequence", _code(slot.value_type, dotted), bound, dotted))
        else:
            raise TypeError(f"{dotted}: unsupported field type {slot!r}")
        getters.append(_attribute(name))
        field_types.append(("leaf", None))
    value_type = collections.namedtuple(message_type.__name__, names)
    value_type._field_kinds = tuple(field_types)
    return value_type, getters


def _import_message(slot):
    import importlib

    module = importlib.import_module(".".join(slot.namespaces))
    return getattr(module, slot.name)


def _code(basic_type, dotted: str) -> str:
    from rosidl_parser import definition

    if not isinstance(basic_type, definition.BasicType) or basic_type.typename not in _PRIMITIVE_CODES:
        if isinstance(basic_type, definition.NamespacedType):
            described = "/".join((*basic_type.namespaces, basic_type.name))
        else:
            described = getattr(basic_type, "typename", repr(basic_type))
        raise TypeError(f"{dotted}: unsupported element type {described}")
    return _PRIMITIVE_CODES[basic_type.typename]


def _attribute(name: str):
    def get(value):
        return getattr(value, name)
    return get


def _chained(name: str, inner):
    def get(value):
        return inner(getattr(value, name))
    return get


def _assemble(value_type, leaves) -> tuple:
    return value_type._make([next(leaves) if kind == "leaf" else _assemble(nested, leaves)
                             for kind, nested in value_type._field_kinds])


def _size(code: str) -> int:
    return struct.calcsize("<" + code)


def _encoding_format(leaves: List[Leaf], dynamic: Tuple) -> str:
    """The struct format of one encoding: the header, then the leaves with CDR's alignment as pad bytes."""
    parts = ["<4s"]
    position = 0  # CDR aligns relative to the end of the encapsulation header
    lengths = iter(dynamic)

    def align(size: int) -> None:
        nonlocal position
        pad = _padding(position, size)
        if pad:
            parts.append(f"{pad}x")
        position += pad

    def string(length: int) -> None:
        nonlocal position
        align(4)
        parts.append(f"I{length + 1}s")  # struct pads the bytes with the NUL
        position += 4 + length + 1

    for leaf in leaves:
        kind = leaf[0]
        if kind == "fixed":
            size, count = _size(leaf[1]), max(leaf[2], 1)
            align(size)
            parts.append(f"{count}{leaf[1]}")
            position += size * count
        elif kind == "string":
            string(next(lengths))
        elif kind == "sequence":
            count = next(lengths)
            align(4)
            parts.append("I")
            position += 4
            if count:
                size = _size(leaf[1])
                align(size)
                parts.append(f"{count}{leaf[1]}")
                position += size * count
        else:  # strings
            item_lengths = next(lengths)
            align(4)
            parts.append("I")
            position += 4
            for length in item_lengths:
                string(length)
    return "".join(parts)


class _Decoder:
    """Reads the leaves of one type from CDR bytes: one struct call per run of fixed-size leaves."""

    def __init__(self, leaves: List[Leaf]):
        self.leaves = leaves
        self.runs: List[object] = []  # per wire item: a list of fixed leaves, or a variable-size leaf
        for leaf in leaves:
            if leaf[0] == "fixed":
                if self.runs and isinstance(self.runs[-1], list):
                    self.runs[-1].append(leaf)
                else:
                    self.runs.append([leaf])
            else:
                self.runs.append(leaf)
        self._structs: Dict[tuple, Tuple[struct.Struct, List[Tuple[int, int]]]] = {}

    def _run_struct(self, index: int, alignment: int, endian: str):
        key = (index, alignment, endian)
        compiled = self._structs.get(key)
        if compiled is None:
            parts, slices, position, flat = [endian], [], alignment, 0
            for leaf in self.runs[index]:
                size, count = _size(leaf[1]), leaf[2]
                pad = _padding(position, size)
                if pad:
                    parts.append(f"{pad}x")
                parts.append(f"{max(count, 1)}{leaf[1]}")
                position += pad + size * max(count, 1)
                slices.append((flat, count))
                flat += max(count, 1)
            compiled = self._structs[key] = (struct.Struct("".join(parts)), slices)
        return compiled

    def decode(self, data, endian: str) -> list:
        values: list = []
        position = 0  # CDR aligns relative to the end of the encapsulation header
        unpack_from = struct.unpack_from
        uint32 = endian + "I"
        for index, run in enumerate(self.runs):
            if isinstance(run, list):
                packer, slices = self._run_struct(index, position % 8, endian)
                flat = packer.unpack_from(data, _HEADER_SIZE + position)
                values.extend(flat[start] if count == 0 else flat[start:start + count] for start, count in slices)
                position += packer.size
                continue
            kind = run[0]
            position += _padding(position, 4)
            (count,) = unpack_from(uint32, data, _HEADER_SIZE + position)
            position += 4
            if kind == "string":
                values.append(_string(data, position, count))
                position += count
            elif kind == "sequence":
                if count:
                    size = _size(run[1])
                    position += _padding(position, size)
                    values.append(unpack_from(f"{endian}{count}{run[1]}", data, _HEADER_SIZE + position))
                    position += size * count
                else:
                    values.append(())
            else:  # strings
                items = []
                for _ in range(count):
                    position += _padding(position, 4)
                    (length,) = unpack_from(uint32, data, _HEADER_SIZE + position)
                    position += 4
                    items.append(_string(data, position, length))
                    position += length
                values.append(tuple(items))
        if _HEADER_SIZE + position > len(data):
            raise IndexError(f"needs {_HEADER_SIZE + position} bytes")
        return values


def _string(data, position: int, length: int) -> str:
    """A CDR string: ``length`` counts the terminating NUL (0 is tolerated as the empty string)."""
    start = _HEADER_SIZE + position
    if start + length > len(data):
        raise IndexError(f"string of {length} bytes past the end at {position}")
    return bytes(data[start:start + max(length - 1, 0)]).decode("utf-8")
