"""The CDR codecs of the streams the nodes read and write every step.

Nodes subscribe to these topics with ``raw=True`` and publish bytes through
:class:`quadmanip_msgs.cdr.MessageCodec`: the same CDR any subscriber reads as
the ordinary message, at a fraction of rclpy's cost per message object
(docs/BENCHMARKS.md). Decoded values are named tuples with the message's
field names, so node code reads ``state.header.stamp.sec`` or
``state.position`` as it would on the message.
"""

from __future__ import annotations

from quadmanip_msgs.cdr import CdrError, MessageCodec  # noqa: F401 (CdrError: what decode raises, for the nodes)
from quadmanip_msgs.msg import ActuatorCommand, ControllerStatus, ScenarioStatus, Setpoint, State
from rosgraph_msgs.msg import Clock

from quadmanip_common.protocol import stamp_parts

STATE = MessageCodec(State)
SETPOINT = MessageCodec(Setpoint)
COMMAND = MessageCodec(ActuatorCommand)
CONTROLLER_STATUS = MessageCodec(ControllerStatus)
SCENARIO_STATUS = MessageCodec(ScenarioStatus)
CLOCK = MessageCodec(Clock)

Header = type(STATE.default.header)  # std_msgs/Header as a codec value: (stamp, frame_id)
Time = type(STATE.default.header.stamp)  # builtin_interfaces/Time as a codec value: (sec, nanosec)


def stamp_value(time_ns: int) -> Time:
    """builtin_interfaces/Time of ``time_ns`` as a codec value."""
    return Time(*stamp_parts(time_ns))
