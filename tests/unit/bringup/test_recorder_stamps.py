"""The recorder's log time is each message's own stamp, read from its CDR bytes."""

import struct

import pytest
from rclpy.serialization import serialize_message

from quadmanip_bringup.bag_types import GRAPH_TOPICS
from quadmanip_bringup.recorder_node import python_type, stamp_from_cdr


@pytest.mark.parametrize("topic", sorted(GRAPH_TOPICS))
def test_every_recorded_type_begins_with_its_stamp(topic):
    from builtin_interfaces.msg import Time

    msg = python_type(GRAPH_TOPICS[topic])()
    stamp = Time(sec=12, nanosec=345_678_901)
    if hasattr(msg, "header"):
        msg.header.stamp = stamp
    else:
        msg.clock = stamp  # rosgraph_msgs/Clock
    assert stamp_from_cdr(serialize_message(msg)) == 12_345_678_901


def test_big_endian_and_too_short():
    big = bytes([0, 0, 0, 0]) + struct.pack(">iI", 3, 4) + b"\0" * 8
    assert stamp_from_cdr(big) == 3_000_000_004
    assert stamp_from_cdr(b"\0\1\0\0\1") is None
