"""quadmanip_msgs.cdr against rclpy's own serializer, both ways, for every message the graph sends.

rclpy's serialize_message pads with uninitialised bytes and may leave spare
bytes at the end, so the bytes themselves are not compared: what one side
encodes, the other must decode to the same message.
"""

import math
import random
import struct

import pytest
from rosidl_parser import definition

from quadmanip_msgs.cdr import CdrError, MessageCodec


def message_types():
    from quadmanip_msgs.msg import (ActuatorCommand, ControllerStatus, PayloadEvent, ScenarioStatus, Setpoint,
                                    State)
    from rosgraph_msgs.msg import Clock
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from sensor_msgs.msg import CompressedImage, JointState
    from std_msgs.msg import Byte, Char, Header

    return [State, ActuatorCommand, Setpoint, ControllerStatus, PayloadEvent, ScenarioStatus, Clock, Header,
            JointState, Byte, Char, CompressedImage, PoseWithCovarianceStamped]


TYPES = {cls.__name__: cls for cls in message_types()}
_INTEGER_RANGES = {"uint8": (0, 255), "char": (0, 255), "int8": (-128, 127),
                   "uint16": (0, 65535), "int16": (-32768, 32767), "uint32": (0, 2**32 - 1),
                   "int32": (-2**31, 2**31 - 1), "uint64": (0, 2**64 - 1), "int64": (-2**63, 2**63 - 1)}
_TEXTS = ["", "X", "theta1", "world", "scaled yaw, then roll/pitch", "Ω θ₁ ψ"]


def random_primitive(rng, typename):
    if typename == "octet":  # a .msg byte: bytes of length 1 in Python
        return bytes([rng.randint(0, 255)])
    if typename == "boolean":
        return rng.random() < 0.5
    if typename in ("double", "float"):
        value = rng.choice([0.0, -0.0, 1.5, -2.25e-7, 3.0e12, rng.uniform(-1e3, 1e3)])
        return value if typename == "double" else struct.unpack("<f", struct.pack("<f", value))[0]
    low, high = _INTEGER_RANGES[typename]
    return rng.choice([low, high, rng.randint(low, high)])


def random_value(rng, slot):
    if isinstance(slot, definition.NamespacedType):
        import importlib

        return fill(rng, getattr(importlib.import_module(".".join(slot.namespaces)), slot.name)())
    if isinstance(slot, definition.AbstractString):
        return rng.choice(_TEXTS)
    if isinstance(slot, definition.BasicType):
        return random_primitive(rng, slot.typename)
    count = slot.size if isinstance(slot, definition.Array) else rng.choice([0, 1, 3, 8])
    if isinstance(slot.value_type, definition.AbstractString):
        return [rng.choice(_TEXTS) for _ in range(count)]
    return [random_primitive(rng, slot.value_type.typename) for _ in range(count)]


def fill(rng, msg):
    """``msg`` with every field random (sequences of random length, empty ones included)."""
    for name, slot in zip(msg.get_fields_and_field_types(), msg.SLOT_TYPES):
        setattr(msg, name, random_value(rng, slot))
    return msg


@pytest.mark.parametrize("name", list(TYPES))
def test_encode_then_rclpy_deserialize_and_back_give_the_same_message(name):
    from rclpy.serialization import deserialize_message, serialize_message

    cls, codec, rng = TYPES[name], MessageCodec(TYPES[name]), random.Random(name)
    for _ in range(40):
        msg = fill(rng, cls())
        decoded = codec.decode(serialize_message(msg))  # rclpy -> codec
        assert deserialize_message(codec.encode(decoded), cls) == msg  # codec -> rclpy
        assert deserialize_message(codec.encode(msg), cls) == msg  # a message object encodes as well
        assert codec.decode(codec.encode(decoded)) == decoded


def test_decoded_state_reads_like_the_message():
    from quadmanip_msgs.msg import State
    from rclpy.serialization import serialize_message

    msg = fill(random.Random(1), State())
    value = MessageCodec(State).decode(serialize_message(msg))
    assert value.header.stamp.sec == msg.header.stamp.sec and value.header.frame_id == msg.header.frame_id
    assert value.step == msg.step and value.payload_attached is msg.payload_attached
    assert value.position == tuple(msg.position.tolist()) and all(type(v) is float for v in value.position)
    assert value._fields == tuple(State.get_fields_and_field_types())


def test_default_is_the_default_message():
    from quadmanip_msgs.msg import ControllerStatus

    default = MessageCodec(ControllerStatus).default
    assert default.step == 0 and default.channels == () and default.requested_wrench == (0.0,) * 4
    assert default.header.frame_id == "" and default.mixer_saturated is False


def test_big_endian_bytes_decode():
    from rosgraph_msgs.msg import Clock

    assert MessageCodec(Clock).decode(b"\x00\x00\x00\x00" + struct.pack(">iI", 5, 7)).clock == (5, 7)


@pytest.mark.parametrize("field, value, fragment", [
    ("rotor_speeds", (1.0, 2.0, 3.0), "ActuatorCommand.rotor_speeds: needs exactly 4 elements, got 3"),
    ("rotor_speeds", (1.0, 2.0, "fast", 4.0), "field quadmanip_msgs/ActuatorCommand.rotor_speeds"),
    ("step", -1, "field quadmanip_msgs/ActuatorCommand.step = -1"),
    ("controller", 7, "field quadmanip_msgs/ActuatorCommand.controller = 7"),
])
def test_a_value_that_does_not_fit_is_refused_naming_the_field(field, value, fragment):
    from quadmanip_msgs.msg import ActuatorCommand

    codec = MessageCodec(ActuatorCommand)
    with pytest.raises(CdrError) as raised:
        codec.encode(codec.default._replace(**{field: value}))
    assert fragment in str(raised.value)


def test_a_missing_field_is_named():
    from quadmanip_msgs.msg import ActuatorCommand

    codec = MessageCodec(ActuatorCommand)
    with pytest.raises(CdrError, match=r"field quadmanip_msgs/ActuatorCommand\.header\.stamp\.sec \(missing\)"):
        codec.encode(object())


@pytest.mark.parametrize("data, fragment", [
    (b"", "not a CDR encapsulation"),
    (b"\x00\x07\x00\x00" + bytes(80), "not a CDR encapsulation (first bytes 00070000)"),
    (b"\x00\x01\x00\x00" + bytes(20), "24 bytes do not decode"),
])
def test_bytes_that_are_not_the_type_are_refused(data, fragment):
    from quadmanip_msgs.msg import State

    with pytest.raises(CdrError) as raised:
        MessageCodec(State).decode(data)
    assert fragment in str(raised.value)


def test_a_truncated_encoding_is_refused_at_every_length():
    from quadmanip_msgs.msg import ControllerStatus

    codec = MessageCodec(ControllerStatus)
    msg = fill(random.Random(3), ControllerStatus())
    msg.channels, msg.error, msg.mixer_action = ["X", "Y"], [1.0, math.pi], "clipped thrust"
    data = codec.encode(msg)
    for length in range(len(data)):
        with pytest.raises(CdrError):
            codec.decode(data[:length])


def test_sequences_of_messages_are_refused_when_the_codec_is_built():
    from visualization_msgs.msg import MarkerArray

    with pytest.raises(TypeError, match="MarkerArray.markers: unsupported element type visualization_msgs/msg/Marker"):
        MessageCodec(MarkerArray)


def test_layouts_of_ever_new_lengths_do_not_grow_the_cache_without_bound():
    from sensor_msgs.msg import JointState

    codec = MessageCodec(JointState)
    for count in range(600):
        value = codec.default._replace(position=(1.0,) * count)
        assert codec.decode(codec.encode(value)).position == (1.0,) * count
    assert len(codec._packers) <= 256
