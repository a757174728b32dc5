"""The trajectory executable, fed stepped states (as the simulator sends them), answers each
step with the setpoint of its exact sim time and publishes each payload event once."""

import textwrap

import pytest
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy

from quadmanip_control.scenario import load_scenario

pytestmark = pytest.mark.graph

STREAM = QoSProfile(depth=100, reliability=QoSReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=50, reliability=QoSReliabilityPolicy.RELIABLE,
                     durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
PERIOD_NS = 2_000_000

SCENARIO = textwrap.dedent("""\
    name: short
    duration_s: 1.0
    channels:
      X: {segments: [{t0: 0.0, t1: 0.8, to: 0.5}]}
      theta2: {segments: [{t0: 0.1, t1: 0.9, to: -0.3}]}
    events:
      - {time_s: 0.3, kind: pick, mass: 0.2}
      - {time_s: 0.6, kind: place}
    """)


def test_setpoints_follow_the_states_and_events_are_published_once(ros, tmp_path):
    from builtin_interfaces.msg import Time
    from quadmanip_msgs.msg import PayloadEvent, ScenarioStatus, Setpoint, State

    path = tmp_path / "short.yaml"
    path.write_text(SCENARIO)
    scenario = load_scenario(str(path))
    node = ros.node("fake_simulator")
    setpoints, events, statuses = {}, [], []
    node.create_subscription(Setpoint, "setpoint", lambda m: setpoints.setdefault(m.step, m), STREAM)
    node.create_subscription(PayloadEvent, "payload_event", events.append, LATCHED)
    node.create_subscription(ScenarioStatus, "scenario_status", statuses.append, LATCHED)
    state_pub = node.create_publisher(State, "state", STREAM)
    ros.start("quadmanip_control", "trajectory", parameters={"scenario": str(path)})
    ros.spin_until(lambda: state_pub.get_subscription_count() > 0 and node.count_publishers("setpoint") > 0,
                   timeout_s=20.0, what="the trajectory node's endpoints")

    last_step = 510  # past the 1-s duration
    for step in range(last_step + 1):
        t_ns = step * PERIOD_NS
        state = State(step=step)
        state.header.stamp = Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)
        state_pub.publish(state)
        ros.spin_until(lambda: step in setpoints, timeout_s=5.0, what=f"the setpoint of step {step}")
    state_pub.publish(state)  # a re-sent state: answered again, no new event
    ros.spin_for(0.3)

    for step in (0, 1, 149, 150, 151, 400, last_step):
        t = step * PERIOD_NS / 1e9
        expected = scenario.reference(t)
        got = setpoints[step]
        assert (got.header.stamp.sec * 1_000_000_000 + got.header.stamp.nanosec) == step * PERIOD_NS
        for field in ("position", "velocity", "acceleration", "jerk", "snap"):
            assert list(getattr(got, field)) == list(getattr(expected, field)), (step, field)
    assert sorted(setpoints) == list(range(last_step + 1))

    assert [(e.event, e.time) for e in events] == [(PayloadEvent.PICK, 0.3), (PayloadEvent.PLACE, 0.6)]
    pick = events[0]
    assert pick.mass == 0.2 and list(pick.center_of_mass) == [0.0, 0.0, -0.15]
    # published ahead of its time (event_lead_s = 0.1 s of sim time) so the simulator has it queued
    assert pick.step * PERIOD_NS / 1e9 == pytest.approx(0.2, abs=0.0021)
    assert statuses and statuses[-1].complete and statuses[-1].step == 500
