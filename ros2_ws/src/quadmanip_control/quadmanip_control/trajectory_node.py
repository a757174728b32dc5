"""The trajectory node: a scenario's setpoints and payload events, on sim time.

It answers every ``state`` (quadmanip_msgs/State) with the ``setpoint`` sampled
at that state's exact sim time and step, so in lockstep the controller
answering state k uses the setpoint of t_k (deterministic, not "latest
received"). Each payload event is published once on ``payload_event``,
``event_lead_s`` of sim time before it is due, with reliable transient-local
QoS (depth 50) so a late-joining simulator still receives it; the simulator
applies it at the first step with t >= its time. ``scenario_status``
(reliable, transient-local, depth 1) announces ``complete: true`` once sim
time reaches the scenario's duration: runners stop then.
"""

from __future__ import annotations

from quadmanip_msgs.msg import PayloadEvent, ScenarioStatus, Setpoint, State
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy

from quadmanip_control.node_runtime import PublishCounts, run_node
from quadmanip_control.scenario import PICK, load_scenario

STREAM_QOS = QoSProfile(depth=100, reliability=QoSReliabilityPolicy.RELIABLE,
                        durability=QoSDurabilityPolicy.VOLATILE)
LATCHED_EVENTS_QOS = QoSProfile(depth=50, reliability=QoSReliabilityPolicy.RELIABLE,
                                durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
LATCHED_STATUS_QOS = QoSProfile(depth=1, reliability=QoSReliabilityPolicy.RELIABLE,
                                durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)


def payload_event_message(event, stamp, step: int) -> PayloadEvent:
    msg = PayloadEvent()
    msg.header.stamp = stamp
    msg.header.frame_id = "link2"
    msg.step = step
    msg.time = event.time_s
    msg.event = PayloadEvent.PICK if event.kind == PICK else PayloadEvent.PLACE
    msg.mass = event.mass
    msg.center_of_mass = tuple(event.center_of_mass)
    msg.inertia = [float(value) for row in event.inertia for value in row]
    return msg


class TrajectoryNode(Node):
    def __init__(self):
        super().__init__("trajectory")
        try:
            name = self.declare_parameter("scenario", "payload", ParameterDescriptor(
                description="scenario name (config/scenarios/<name>.yaml) or path of a scenario YAML")).value
            self.event_lead_s = self.declare_parameter("event_lead_s", 0.1, ParameterDescriptor(
                description="s of sim time before its due time at which a payload event is published")).value
            self.stats_file = self.declare_parameter("stats_file", "", ParameterDescriptor(
                description="optional JSON file for the per-topic publish counts written at shutdown")).value
        except (InvalidParameterTypeException, InvalidParameterValueException) as error:
            # a wrong type is a configuration error (exit 2, one line), not a crash
            raise ValueError(f"parameter of the wrong type or value: {error}") from None
        self.published = PublishCounts()
        if not self.event_lead_s > 0.0:
            raise ValueError(f"parameter event_lead_s: must be > 0 s, got {self.event_lead_s!r}")
        self.scenario = load_scenario(name)
        self.unpublished_events = list(self.scenario.events)
        self.complete = False
        self.setpoint_pub = self.create_publisher(Setpoint, "setpoint", STREAM_QOS)
        self.event_pub = self.create_publisher(PayloadEvent, "payload_event", LATCHED_EVENTS_QOS)
        self.status_pub = self.create_publisher(ScenarioStatus, "scenario_status", LATCHED_STATUS_QOS)
        self.create_subscription(State, "state", self.on_state, STREAM_QOS)
        self.publish_due_events(t=0.0, stamp=self.get_clock().now().to_msg(), step=0)
        self.get_logger().info(f"scenario '{self.scenario.name}' ({self.scenario.source}): "
                               f"{self.scenario.duration_s} s, {len(self.scenario.events)} payload event(s)")

    def publish_due_events(self, t: float, stamp, step: int) -> None:
        while self.unpublished_events and self.unpublished_events[0].time_s - self.event_lead_s <= t:
            event = self.unpublished_events.pop(0)
            self.published.publish(self.event_pub, payload_event_message(event, stamp, step))
            self.get_logger().info(f"published {event.kind} for t = {event.time_s} s")

    def on_state(self, state: State) -> None:
        t = (state.header.stamp.sec * 1_000_000_000 + state.header.stamp.nanosec) / 1e9
        self.publish_due_events(t, state.header.stamp, state.step)
        reference = self.scenario.reference(t)
        msg = Setpoint()
        msg.header = state.header
        msg.step = state.step
        msg.position, msg.velocity, msg.acceleration = reference.position, reference.velocity, reference.acceleration
        msg.jerk, msg.snap = reference.jerk, reference.snap
        self.published.publish(self.setpoint_pub, msg)
        complete = t >= self.scenario.duration_s
        if complete != self.complete or state.step == 0:
            self.complete = complete
            self.published.publish(self.status_pub, ScenarioStatus(header=state.header, step=state.step, scenario=self.scenario.name,
                                                   duration=self.scenario.duration_s, complete=complete))


def main() -> None:
    run_node("trajectory", TrajectoryNode, at_exit=lambda node: node.published.write(node.stats_file))


if __name__ == "__main__":
    main()
