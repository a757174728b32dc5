"""A controller node that subscribes to state and setpoint and never publishes a command.

Started as ``python silent_controller.py``: the bench must name it when its
lockstep run stops for want of a command.
"""

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import QoSProfile, ReliabilityPolicy

from quadmanip_msgs.msg import ActuatorCommand, Setpoint, State


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("silent_controller")
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    node.create_publisher(ActuatorCommand, "command", qos)
    node.create_subscription(State, "state", lambda _msg: None, qos)
    node.create_subscription(Setpoint, "setpoint", lambda _msg: None, qos)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
