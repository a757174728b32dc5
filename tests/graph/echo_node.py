"""Test helper process: republish every message received on ``echo_in/<Type>``
on ``echo_out/<Type>``, for each quadmanip_msgs type named on the command line."""

import importlib
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("echo")
    qos = QoSProfile(depth=10, reliability=QoSReliabilityPolicy.RELIABLE,
                     durability=QoSDurabilityPolicy.VOLATILE)
    keep = []
    for type_name in sys.argv[1:]:
        msg_type = getattr(importlib.import_module("quadmanip_msgs.msg"), type_name)
        publisher = node.create_publisher(msg_type, f"echo_out/{type_name}", qos)
        keep.append(node.create_subscription(msg_type, f"echo_in/{type_name}", publisher.publish, qos))
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
