"""The wire codecs of the streams the controller and trajectory nodes read and write every step.

Nodes subscribe to these topics with ``raw=True`` and publish bytes, through
:class:`quadmanip_msgs.cdr.MessageCodec`: the same CDR any subscriber reads as
the ordinary message, at a fraction of rclpy's cost per message object
(docs/BENCHMARKS.md, "Third pass"). Decoded values are named tuples with the
message's field names, so node code reads ``state.header.stamp.sec`` or
``state.position`` as it would on the message.
"""

from __future__ import annotations

from quadmanip_msgs.cdr import CdrError, MessageCodec  # noqa: F401 (CdrError: what decode raises)
from quadmanip_msgs.msg import ActuatorCommand, ControllerStatus, ScenarioStatus, Setpoint, State

STATE = MessageCodec(State)
SETPOINT = MessageCodec(Setpoint)
COMMAND = MessageCodec(ActuatorCommand)
CONTROLLER_STATUS = MessageCodec(ControllerStatus)
SCENARIO_STATUS = MessageCodec(ScenarioStatus)

Header = type(STATE.default.header)  # std_msgs/Header as a value: (stamp, frame_id)
Time = type(STATE.default.header.stamp)  # builtin_interfaces/Time: (sec, nanosec)


def stamp_from_ns(time_ns: int) -> Time:
    return Time(time_ns // 1_000_000_000, time_ns % 1_000_000_000)
