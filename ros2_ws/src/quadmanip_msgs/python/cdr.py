"""The CDR wire format of a rosidl message type, encoded and decoded without building message objects.

rclpy hands every message over as an instance of its generated Python class:
the constructor builds a numpy array per fixed-size array field, and
serializing or deserializing walks every field through a Python property. For
the lockstep graph's per-step streams that costs more than the DDS write
itself (docs/BENCHMARKS.md, "Third pass"). A :class:`MessageCodec` reads a
type's layout from its generated class once (``SLOT_TYPES``), then turns plain
named tuples into the bytes the middleware sends, and back:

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

Like ``collections.namedtuple``, the codec writes one straight-line encoder
and one decoder per type and compiles them (``codec.encoder_source`` and
``codec.decoder_source`` show them): a loop over the fields in Python would
cost more than the rest of the codec. Each is one ``struct`` call per run of
fixed-size fields; a string or a sequence moves the alignment of what
follows, so the encoder's ``struct.Struct`` is kept per set of lengths, the
decoder's per run and alignment.
"""

from __future__ import annotations

import collections
import dataclasses
import operator
import struct
from typing import Dict, List, Optional, Tuple

# rosidl primitive type name -> struct code ("octet", a .msg byte, is a bytes object of length 1 in Python)
_PRIMITIVE_CODES = {
    "boolean": "?", "octet": "c", "char": "B", "uint8": "B", "int8": "b", "uint16": "H", "int16": "h",
    "uint32": "I", "int32": "i", "uint64": "Q", "int64": "q", "float": "f", "double": "d",
}
_ENCAPSULATION = {b"\x00\x01": "<", b"\x00\x00": ">"}  # CDR_LE, CDR_BE; two options bytes follow
_HEADER_LE = b"\x00\x01\x00\x00"
_HEADER_SIZE = 4  # CDR aligns relative to the end of the encapsulation header
_ALIGNMENTS = 8  # the largest primitive: positions matter modulo 8
_MAX_CACHED_LAYOUTS = 256  # encoder structs kept per type (one per set of string/sequence lengths seen)


class CdrError(ValueError):
    """Bytes that are not a valid CDR encoding of the type, or a value that does not fit it."""


@dataclasses.dataclass(frozen=True)
class Leaf:
    """One wire item of a type, in order: a primitive or fixed array, a string, or a sequence."""

    kind: str  # "fixed", "string", "sequence" (of primitives) or "strings" (sequence of strings)
    path: str  # attribute path from the message: "header.stamp.sec"
    name: str  # in error messages: "quadmanip_msgs/State.header.stamp.sec"
    code: str = ""  # struct code of the element ("fixed", "sequence")
    count: int = 0  # "fixed": 0 for a primitive, n for an array of n
    bound: Optional[int] = None  # bounded sequences: the most elements allowed


class MessageCodec:
    """Encode and decode one rosidl message type (see the module docstring)."""

    def __init__(self, message_type):
        self.message_type = message_type
        self.type_name = f"{message_type.__module__.split('.')[0]}/{message_type.__name__}"
        self.leaves: List[Leaf] = []
        self.value_type, tree = _layout(message_type, "", self.type_name, self.leaves)
        self._packers: Dict[tuple, struct.Struct] = {}  # encoder structs by the lengths of the variable leaves
        self.encoder_source, self._encode = _generate_encoder(self.leaves, self._packers, self._compile_packer)
        self.decoder_source, self._decode = _generate_decoder(self.leaves, (self.value_type, tree))
        self._runs = {endian: _run_structs(self.leaves, endian) for endian in ("<", ">")}
        self._uint32 = {endian: struct.Struct(endian + "I") for endian in ("<", ">")}
        self.default = self.decode(self.encode(message_type()))

    def encode(self, value) -> bytes:
        """CDR bytes (little-endian, with the encapsulation header) of ``value``."""
        try:
            return self._encode(value)
        except (struct.error, TypeError, AttributeError, UnicodeError, OverflowError) as error:
            raise CdrError(f"{self.type_name}: cannot encode {self._offending_field(value) or 'value'}: "
                           f"{error}") from None

    def decode(self, data) -> tuple:
        """The value (a ``value_type`` named tuple) that CDR bytes ``data`` encode."""
        endian = _ENCAPSULATION.get(bytes(data[:2])) if len(data) >= _HEADER_SIZE else None
        if endian is None:
            raise CdrError(f"{self.type_name}: not a CDR encapsulation (first bytes {bytes(data[:4]).hex()})")
        try:
            return self._decode(data, self._runs[endian], self._uint32[endian], endian)
        except (struct.error, UnicodeError, IndexError) as error:
            raise CdrError(f"{self.type_name}: {len(data)} bytes do not decode: {error}") from None

    def _compile_packer(self, lengths: tuple) -> struct.Struct:
        packer = struct.Struct(_encoding_format(self.leaves, lengths))
        if len(self._packers) < _MAX_CACHED_LAYOUTS:  # lengths that vary without end must not grow it so
            self._packers[lengths] = packer
        return packer

    def _offending_field(self, value) -> str:
        """The first field of ``value`` that does not encode on its own (for the error message)."""
        for leaf in self.leaves:
            try:
                item = operator.attrgetter(leaf.path)(value)
            except AttributeError:
                return f"field {leaf.name} (missing)"
            try:
                arguments, lengths = _leaf_arguments(leaf, item)
                struct.pack(_encoding_format([leaf], lengths), _HEADER_LE, *arguments)
            except (struct.error, TypeError, AttributeError, UnicodeError, OverflowError, CdrError):
                return f"field {leaf.name} = {item!r}"
        return ""


# --- the layout ----------------------------------------------------------------------------------------
def _layout(message_type, prefix: str, type_name: str, leaves: List[Leaf]):
    """The value type of ``message_type`` and its tree: per field a leaf index, or (value type, subtree)."""
    from rosidl_parser import definition

    names = list(message_type.get_fields_and_field_types())
    tree: list = []
    for name, slot in zip(names, message_type.SLOT_TYPES):
        path = f"{prefix}{name}"
        described = f"{type_name}.{path}"
        if isinstance(slot, definition.NamespacedType):
            tree.append(_layout(_import_message(slot), f"{path}.", type_name, leaves))
            continue
        if isinstance(slot, definition.AbstractWString):
            raise TypeError(f"{described}: wstring is not supported")
        if isinstance(slot, definition.AbstractString):
            leaf = Leaf("string", path, described)
        elif isinstance(slot, definition.BasicType):
            leaf = Leaf("fixed", path, described, code=_code(slot, described))
        elif isinstance(slot, definition.Array):
            leaf = Leaf("fixed", path, described, code=_code(slot.value_type, described), count=slot.size)
        elif isinstance(slot, definition.AbstractSequence):
            bound = slot.maximum_size if isinstance(slot, definition.BoundedSequence) else None
            if isinstance(slot.value_type, definition.AbstractString):
                leaf = Leaf("strings", path, described, bound=bound)
            else:
                leaf = Leaf("sequence", path, described, code=_code(slot.value_type, described), bound=bound)
        else:
            raise TypeError(f"{described}: unsupported field type {slot!r}")
        tree.append(len(leaves))
        leaves.append(leaf)
    return collections.namedtuple(message_type.__name__, names), tree


def _import_message(slot):
    import importlib

    return getattr(importlib.import_module(".".join(slot.namespaces)), slot.name)


def _code(element_type, described: str) -> str:
    from rosidl_parser import definition

    if isinstance(element_type, definition.BasicType) and element_type.typename in _PRIMITIVE_CODES:
        return _PRIMITIVE_CODES[element_type.typename]
    if isinstance(element_type, definition.NamespacedType):
        what = "/".join((*element_type.namespaces, element_type.name))
    else:
        what = getattr(element_type, "typename", repr(element_type))
    raise TypeError(f"{described}: unsupported element type {what}")


def _size(code: str) -> int:
    return struct.calcsize("<" + code)


def _padding(position: int, size: int) -> int:
    return -position % size


def _fixed_runs(leaves: List[Leaf]) -> List[object]:
    """The leaves grouped for decoding: each run of consecutive fixed leaves as a list, other leaves alone."""
    runs: List[object] = []
    for leaf in leaves:
        if leaf.kind == "fixed" and runs and isinstance(runs[-1], list):
            runs[-1].append(leaf)
        else:
            runs.append([leaf] if leaf.kind == "fixed" else leaf)
    return runs


# --- encoding ------------------------------------------------------------------------------------------
def _wrong_count(leaf: Leaf, count: int) -> CdrError:
    return CdrError(f"{leaf.name}: needs exactly {leaf.count} elements, got {count}")


def _too_many(leaf: Leaf, count: int) -> CdrError:
    return CdrError(f"{leaf.name}: at most {leaf.bound} elements, got {count}")


def _leaf_arguments(leaf: Leaf, item) -> Tuple[list, tuple]:
    """The struct arguments of one leaf's value, and its lengths if it is variable-size (error messages)."""
    if leaf.kind == "fixed":
        if leaf.count and len(item) != leaf.count:
            raise _wrong_count(leaf, len(item))
        return (list(item) if leaf.count else [item]), ()
    if leaf.kind == "string":
        encoded = item.encode("utf-8")
        return [len(encoded) + 1, encoded], (len(encoded),)
    if leaf.bound is not None and len(item) > leaf.bound:
        raise _too_many(leaf, len(item))
    if leaf.kind == "sequence":
        return [len(item), *item], (len(item),)
    encoded_items = [text.encode("utf-8") for text in item]
    return [len(encoded_items), *_string_arguments(encoded_items)], (tuple(map(len, encoded_items)),)


def _string_arguments(encoded_items: List[bytes]) -> list:
    """struct arguments of encoded strings: (length with the NUL, bytes) each."""
    return [part for encoded in encoded_items for part in (len(encoded) + 1, encoded)]


def _encoding_format(leaves: List[Leaf], lengths: tuple) -> str:
    """The struct format of one encoding: the header, then the leaves with CDR's alignment as pad bytes.

    ``lengths``: per variable-size leaf in order, the byte length of a string, the element count of a
    sequence, or the tuple of byte lengths of a sequence of strings.
    """
    parts = ["<4s"]
    position = 0
    remaining = iter(lengths)

    def put(code: str, count: int) -> None:
        nonlocal position
        size = _size(code)
        pad = _padding(position, size)
        parts.append(f"{pad}x{count}{code}" if pad else f"{count}{code}")
        position += pad + size * count

    def string(length: int) -> None:
        put("I", 1)
        put("s", length + 1)  # struct pads the bytes with the terminating NUL

    for leaf in leaves:
        if leaf.kind == "fixed":
            put(leaf.code, max(leaf.count, 1))
        elif leaf.kind == "string":
            string(next(remaining))
        elif leaf.kind == "sequence":
            count = next(remaining)
            put("I", 1)
            if count:
                put(leaf.code, count)
        else:
            item_lengths = next(remaining)
            put("I", 1)
            for length in item_lengths:
                string(length)
    return "".join(parts)


def _generate_encoder(leaves: List[Leaf], packers: dict, compile_packer) -> Tuple[str, object]:
    lines = ["def encode(value):"]
    arguments, lengths = ["HEADER"], []
    for index, leaf in enumerate(leaves):
        item = f"v{index}"
        if leaf.kind == "fixed" and not leaf.count:
            lines.append(f"    {item} = value.{leaf.path}")
            arguments.append(item)
            continue
        if leaf.kind == "string":
            lines.append(f"    {item} = value.{leaf.path}.encode('utf-8')")
            lengths.append(f"len({item})")
            arguments += [f"len({item}) + 1", item]
            continue
        if leaf.kind == "strings":
            lines.append(f"    {item} = [text.encode('utf-8') for text in value.{leaf.path}]")
        else:
            lines.append(f"    {item} = value.{leaf.path}")
        if leaf.kind == "fixed":
            lines.append(f"    if len({item}) != {leaf.count}:")
            lines.append(f"        raise wrong_count(leaves[{index}], len({item}))")
            arguments.append(f"*{item}")
            continue
        if leaf.bound is not None:
            lines.append(f"    if len({item}) > {leaf.bound}:")
            lines.append(f"        raise too_many(leaves[{index}], len({item}))")
        if leaf.kind == "sequence":
            lengths.append(f"len({item})")
            arguments += [f"len({item})", f"*{item}"]
        else:
            lengths.append(f"tuple(map(len, {item}))")
            arguments += [f"len({item})", f"*string_arguments({item})"]
    lines += [f"    lengths = ({', '.join(lengths)}{',' if lengths else ''})",
              "    packer = packers.get(lengths)",
              "    if packer is None:",
              "        packer = compile_packer(lengths)",
              f"    return packer.pack({', '.join(arguments)})"]
    source = "\n".join(lines) + "\n"
    namespace = {"HEADER": _HEADER_LE, "leaves": leaves, "wrong_count": _wrong_count, "too_many": _too_many,
                 "packers": packers, "compile_packer": compile_packer, "string_arguments": _string_arguments}
    exec(compile(source, "<quadmanip_msgs.cdr encoder>", "exec"), namespace)  # noqa: S102 (our own source)
    return source, namespace["encode"]


# --- decoding ------------------------------------------------------------------------------------------
def _run_structs(leaves: List[Leaf], endian: str) -> List[List[struct.Struct]]:
    """Per run of fixed leaves, its Struct for each start position modulo 8 (the padding differs)."""
    structs = []
    for run in _fixed_runs(leaves):
        if not isinstance(run, list):
            continue
        by_alignment = []
        for start in range(_ALIGNMENTS):
            parts, position = [endian], start
            for leaf in run:
                size, count = _size(leaf.code), max(leaf.count, 1)
                pad = _padding(position, size)
                parts.append(f"{pad}x{count}{leaf.code}" if pad else f"{count}{leaf.code}")
                position += pad + size * count
            by_alignment.append(struct.Struct("".join(parts)))
        structs.append(by_alignment)
    return structs


def _generate_decoder(leaves: List[Leaf], tree: tuple) -> Tuple[str, object]:
    """``tree``: (value type, its fields: a leaf index each, or a nested (value type, fields))."""
    lines = ["def decode(data, runs, uint32, endian):", "    p = 0"]
    expressions: Dict[int, str] = {}  # leaf index -> the expression of its value
    run_index = 0
    leaf_index = 0

    def read_length(target: str) -> None:
        lines.append("    p += -p % 4")
        lines.append(f"    ({target},) = uint32.unpack_from(data, {_HEADER_SIZE} + p)")
        lines.append("    p += 4")

    for run in _fixed_runs(leaves):
        if isinstance(run, list):
            flat = f"f{run_index}"
            lines.append(f"    r = runs[{run_index}][p & 7]")
            lines.append(f"    {flat} = r.unpack_from(data, {_HEADER_SIZE} + p)")
            lines.append("    p += r.size")
            start = 0
            for leaf in run:
                expressions[leaf_index] = (f"{flat}[{start}]" if not leaf.count
                                           else f"{flat}[{start}:{start + leaf.count}]")
                start += max(leaf.count, 1)
                leaf_index += 1
            run_index += 1
            continue
        item = f"v{leaf_index}"
        read_length("n")
        if run.kind == "string":
            lines.append(f"    {item} = text(data, p, n)")
            lines.append("    p += n")
        elif run.kind == "sequence":
            size = _size(run.code)
            lines.append("    if n:")
            lines.append(f"        p += -p % {size}")
            lines.append(f"        {item} = struct.unpack_from(f'{{endian}}{{n}}{run.code}', data, {_HEADER_SIZE} + p)")
            lines.append(f"        p += {size} * n")
            lines.append("    else:")
            lines.append(f"        {item} = ()")
        else:
            lines.append("    items = []")
            lines.append("    for _ in range(n):")
            lines.append("        p += -p % 4")
            lines.append(f"        (m,) = uint32.unpack_from(data, {_HEADER_SIZE} + p)")
            lines.append("        items.append(text(data, p + 4, m))")
            lines.append("        p += 4 + m")
            lines.append(f"    {item} = tuple(items)")
        expressions[leaf_index] = item
        leaf_index += 1
    namespace = {"struct": struct, "text": _text}

    value_types: list = []

    def construct(value_type, subtree) -> str:
        name = f"T{len(value_types)}"
        value_types.append(value_type)
        namespace[name] = value_type
        fields = [expressions[node] if isinstance(node, int) else construct(*node) for node in subtree]
        return f"{name}({', '.join(fields)})"

    lines.append(f"    return {construct(*tree)}")
    source = "\n".join(lines) + "\n"
    exec(compile(source, "<quadmanip_msgs.cdr decoder>", "exec"), namespace)  # noqa: S102 (our own source)
    return source, namespace["decode"]


def _text(data, position: int, length: int) -> str:
    """A CDR string at ``position``: ``length`` counts the terminating NUL (0 is read as the empty string)."""
    start = _HEADER_SIZE + position
    if start + length > len(data):
        raise IndexError(f"a string of {length} bytes at {position} runs past the end")
    return bytes(data[start:start + max(length - 1, 0)]).decode("utf-8")
