"""Observation -> ROS messages (State, Odometry, JointState, Clock), and the wire codecs of the per-step streams.

Node-side helpers: they build messages but import no rclpy. State, Clock and
ActuatorCommand go over the wire every step, so the simulator node encodes
and decodes them with :class:`quadmanip_msgs.cdr.MessageCodec` (bytes, no
rclpy message objects; docs/BENCHMARKS.md, "Third pass"); the rosidl
messages built here serve the other topics and callers outside the node.
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from quadmanip_msgs.cdr import CdrError, MessageCodec  # noqa: F401 (CdrError: what decode raises)
from quadmanip_msgs.msg import ActuatorCommand, State
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

WORLD_FRAME = "world"
BODY_FRAME = "base_link"
JOINT_NAMES = ("joint1", "joint2")

STATE = MessageCodec(State)
CLOCK = MessageCodec(Clock)
COMMAND = MessageCodec(ActuatorCommand)
_Header = type(STATE.default.header)
_Time = type(STATE.default.header.stamp)
_OBSERVED_FIELDS = STATE.value_type._fields[2:]  # after header and step: the Observation's fields, in order


def stamp_from_ns(time_ns: int) -> Time:
    return Time(sec=time_ns // 1_000_000_000, nanosec=time_ns % 1_000_000_000)


def ns_from_stamp(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def clock_message(time_ns: int) -> Clock:
    return Clock(clock=stamp_from_ns(time_ns))


def state_bytes(step: int, time_ns: int, observation) -> bytes:
    """State k on the wire (the same CDR as state_message's)."""
    stamp = _Time(time_ns // 1_000_000_000, time_ns % 1_000_000_000)
    return STATE.encode(STATE.value_type(_Header(stamp, WORLD_FRAME), step,
                                         *[getattr(observation, name) for name in _OBSERVED_FIELDS]))


def clock_bytes(time_ns: int) -> bytes:
    return CLOCK.encode(CLOCK.value_type(_Time(time_ns // 1_000_000_000, time_ns % 1_000_000_000)))


def state_message(step: int, time_ns: int, observation) -> State:
    msg = State()
    msg.header.stamp = stamp_from_ns(time_ns)
    msg.header.frame_id = WORLD_FRAME
    msg.step = step
    msg.position = observation.position
    msg.velocity = observation.velocity
    msg.euler = observation.euler
    msg.euler_rates = observation.euler_rates
    msg.body_rates = observation.body_rates
    msg.joint_position = observation.joint_position
    msg.joint_velocity = observation.joint_velocity
    msg.rotor_speeds = observation.rotor_speeds
    msg.joint_torques = observation.joint_torques
    msg.payload_attached = observation.payload_attached
    msg.payload_mass = observation.payload_mass
    msg.arm_force = observation.arm_force
    msg.arm_moment = observation.arm_moment
    msg.end_effector_position = observation.end_effector_position
    return msg


def _quaternion_zyx(phi: float, theta: float, psi: float):
    """(x, y, z, w) of R = Rz(psi) Ry(theta) Rx(phi)."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def odometry_message(time_ns: int, observation) -> Odometry:
    """Body pose in the world frame; twist in the body frame, as nav_msgs/Odometry specifies."""
    msg = Odometry()
    msg.header.stamp = stamp_from_ns(time_ns)
    msg.header.frame_id = WORLD_FRAME
    msg.child_frame_id = BODY_FRAME
    pose = msg.pose.pose
    pose.position.x, pose.position.y, pose.position.z = observation.position
    q = _quaternion_zyx(*observation.euler)
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = q
    # world-frame velocity rotated into the body frame: v_b = R^T v_w
    phi, theta, psi = observation.euler
    cf, sf, ct, st, cs, ss = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    rotation = ((cs * ct, cs * st * sf - ss * cf, cs * st * cf + ss * sf),
                (ss * ct, ss * st * sf + cs * cf, ss * st * cf - cs * sf),
                (-st, ct * sf, ct * cf))
    v = observation.velocity
    twist = msg.twist.twist
    twist.linear.x, twist.linear.y, twist.linear.z = (
        sum(rotation[r][c] * v[r] for r in range(3)) for c in range(3))
    twist.angular.x, twist.angular.y, twist.angular.z = observation.body_rates
    return msg


def joint_state_message(time_ns: int, observation) -> JointState:
    msg = JointState()
    msg.header.stamp = stamp_from_ns(time_ns)
    msg.name = list(JOINT_NAMES)
    msg.position = list(observation.joint_position)
    msg.velocity = list(observation.joint_velocity)
    msg.effort = list(observation.joint_torques)
    return msg
