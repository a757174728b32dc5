"""The recorder node: writes the graph's topics to a rosbag2 bag (MCAP storage).

Subscriptions are ``raw=True``: the serialized CDR bytes go to the bag
without being deserialized. Reliable QoS with a deep queue, so a lockstep run
loses nothing. Each message's log time is its own sim-time stamp: every
recorded type begins with a ``builtin_interfaces/Time`` (``std_msgs/Header``,
or ``rosgraph_msgs/Clock``), read straight from the CDR bytes
(``stamp_from_cdr``), so the bag's times are exact and need no ``/clock``
subscription (nor ``use_sim_time``); a message too short to hold one gets the
node's clock. The bag is finalised on
SIGINT and SIGTERM after draining what is still queued (until nothing has
arrived for ``DRAIN_QUIET_S``), and per-topic counts are logged (and written
to ``stats_file`` when given).
"""

from __future__ import annotations

import importlib
import json
import struct
import time
from typing import Optional

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rosbags.rosbag2 import StoragePlugin, Writer

from quadmanip_common.node_runtime import run_node
from quadmanip_common.protocol import time_ns_from_stamp
from quadmanip_common.qos import LATCHED_EVENTS_QOS, RECORDER_QOS

from quadmanip_bringup.bag_types import GRAPH_TOPICS, quadmanip_typestore

LATCHED_TOPICS = ("payload_event", "scenario_status")  # published transient-local by the trajectory node
DRAIN_QUIET_S = 0.5  # s without a message that ends the drain after a stop signal


def stamp_from_cdr(data: bytes) -> Optional[int]:
    """The leading ``builtin_interfaces/Time`` of a CDR-serialized message, ns (None if too short).

    CDR layout: a 4-byte encapsulation header (byte 1 is 1 for little endian),
    then int32 sec and uint32 nanosec.
    """
    if len(data) < 12:
        return None
    sec, nanosec = struct.unpack_from("<iI" if data[1] & 1 else ">iI", data, 4)
    return time_ns_from_stamp(sec, nanosec)


def python_type(ros_type: str):
    package, _msg, name = ros_type.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


class RecorderNode(Node):
    def __init__(self):
        super().__init__("recorder")
        output = self.declare_parameter("output", "", ParameterDescriptor(
            description="directory of the bag to write (must not exist yet)")).value
        topics = self.declare_parameter("topics", list(GRAPH_TOPICS), ParameterDescriptor(
            description=f"topics to record; known types: {sorted(GRAPH_TOPICS)}")).value
        self.stats_file = self.declare_parameter("stats_file", "", ParameterDescriptor(
            description="optional JSON file for the per-topic counts written at the end")).value
        if not output:
            raise ValueError("parameter output: the bag directory must be given")
        unknown = [t for t in topics if t not in GRAPH_TOPICS]
        if unknown:
            raise ValueError(f"parameter topics: no known type for {unknown}; known: {sorted(GRAPH_TOPICS)}")
        typestore = quadmanip_typestore()
        self.writer = Writer(output, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.counts = {}
        self.last_write = time.monotonic()
        for topic in topics:
            ros_type = GRAPH_TOPICS[topic]
            resolved = self.resolve_topic_name(topic)
            connection = self.writer.add_connection(resolved, ros_type, typestore=typestore)
            self.counts[resolved] = 0
            qos = LATCHED_EVENTS_QOS if topic in LATCHED_TOPICS else RECORDER_QOS
            self.create_subscription(python_type(ros_type), topic,
                                     lambda data, c=connection, t=resolved: self.write(c, t, data), qos, raw=True)
        self.get_logger().info(f"recording {sorted(self.counts)} to {output}")

    def write(self, connection, topic: str, data: bytes) -> None:
        stamp = stamp_from_cdr(data)
        self.writer.write(connection, self.get_clock().now().nanoseconds if stamp is None else stamp, data)
        self.counts[topic] += 1
        self.last_write = time.monotonic()

    def drain(self, executor) -> None:
        """After a stop signal: keep writing until nothing has arrived for DRAIN_QUIET_S."""
        self.last_write = time.monotonic()
        while time.monotonic() - self.last_write < DRAIN_QUIET_S:
            executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.writer.close()
        summary = ", ".join(f"{topic}={count}" for topic, count in sorted(self.counts.items()))
        print(f"[recorder] bag closed; recorded {summary}", flush=True)
        if self.stats_file:
            with open(self.stats_file, "w", encoding="utf-8") as stream:
                json.dump({"recorded": self.counts}, stream, indent=1)


def main() -> None:
    run_node("recorder", RecorderNode, at_exit=RecorderNode.close)


if __name__ == "__main__":
    main()
