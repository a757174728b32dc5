"""Any node is a controller: the CascadedPD law in a plain rclpy node.

In: ``state`` (quadmanip_msgs/State), ``setpoint`` (quadmanip_msgs/Setpoint).
Out: ``command`` (quadmanip_msgs/ActuatorCommand). Ordinary message objects,
QoS reliable, volatile, keep-last 100, relative topic names.

The lockstep contract: the command for step k is published once both the
state and the setpoint of step k are in hand (in either order), with the
state's header and ``step = k``. A state re-sent for a step already
answered gets the same command again; a state of step 0 after a later step
means the simulator restarted, and the law is reset.

Parameters: ``config`` (the law's gain YAML, empty = the package's default),
``vehicle_config`` (nominal vehicle YAML, empty = the installed default),
``period_s`` (control period, s; must equal the simulator's).
"""

from __future__ import annotations

import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from quadmanip_control import Measurement, Reference, load_nominal_vehicle
from quadmanip_msgs.msg import ActuatorCommand, Setpoint, State

from quadmanip_examples.cascaded_pd import CascadedPD

QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE,
                 history=HistoryPolicy.KEEP_LAST, depth=100)
KEEP_ANSWERS = 100  # answered steps whose command is kept for a re-sent state


def floats(values) -> tuple:
    return tuple(float(v) for v in values)


def measurement_from(state: State) -> Measurement:
    stamp = state.header.stamp
    return Measurement(t=(stamp.sec * 1_000_000_000 + stamp.nanosec) / 1e9,  # as the simulator computes it
                       position=floats(state.position), velocity=floats(state.velocity), euler=floats(state.euler),
                       euler_rates=floats(state.euler_rates), body_rates=floats(state.body_rates),
                       joint_position=floats(state.joint_position), joint_velocity=floats(state.joint_velocity))


def reference_from(setpoint: Setpoint) -> Reference:
    return Reference(position=floats(setpoint.position), velocity=floats(setpoint.velocity),
                     acceleration=floats(setpoint.acceleration), jerk=floats(setpoint.jerk),
                     snap=floats(setpoint.snap))


class CascadedPDNode(Node):
    def __init__(self):
        super().__init__("cascaded_pd_node")
        config = self.declare_parameter("config", "").value
        vehicle_config = self.declare_parameter("vehicle_config", "").value
        period_s = self.declare_parameter("period_s", 0.002).value
        self.law = CascadedPD.from_config(config or None, load_nominal_vehicle(vehicle_config or None), period_s)
        self.states = {}  # step -> State waiting for its setpoint
        self.setpoints = {}  # step -> Setpoint waiting for its state
        self.answers = {}  # step -> ActuatorCommand sent (the last KEEP_ANSWERS)
        self.last_answered = None  # highest step answered since the last (re)start
        self.publisher = self.create_publisher(ActuatorCommand, "command", QOS)
        self.create_subscription(State, "state", self.on_state, QOS)
        self.create_subscription(Setpoint, "setpoint", self.on_setpoint, QOS)
        self.get_logger().info(f"{self.law.name} up: period {period_s} s, gains from {self.law.source}")

    def on_state(self, state: State) -> None:
        step = state.step
        if step == 0 and self.last_answered is not None and self.last_answered > 0:
            self.get_logger().info("state of step 0 after a later step: simulator restarted, law reset")
            self.law.reset()
            self.states, self.answers, self.last_answered = {}, {}, None
            self.setpoints = {0: self.setpoints[0]} if 0 in self.setpoints else {}  # the new run's, if early
        if step in self.answers:  # re-sent: the same answer again
            self.publisher.publish(self.answers[step])
            return
        if self.last_answered is not None and step < self.last_answered:
            return  # older than every answer kept: stale
        self.states[step] = state
        self.answer(step)

    def on_setpoint(self, setpoint: Setpoint) -> None:
        self.setpoints[setpoint.step] = setpoint
        self.answer(setpoint.step)

    def answer(self, step: int) -> None:
        state, setpoint = self.states.get(step), self.setpoints.get(step)
        if state is None or setpoint is None:
            return
        for buffer in (self.states, self.setpoints):  # this step and older ones are done with
            for old in [k for k in buffer if k <= step]:
                del buffer[old]
        try:
            output = self.law.update(measurement_from(state), reference_from(setpoint))
        except Exception as error:  # noqa: BLE001  (a bug of the law: log it, answer nothing for this step)
            self.get_logger().error(f"update raised at step {step}, no command sent: {type(error).__name__}: {error}")
            return
        command = ActuatorCommand(header=state.header, step=step, controller=self.law.name,
                                  rotor_speeds=floats(output.rotor_speeds), joint_torques=floats(output.joint_torques))
        self.publisher.publish(command)
        self.answers[step] = command
        self.last_answered = step if self.last_answered is None else max(self.last_answered, step)
        while len(self.answers) > KEEP_ANSWERS:  # the oldest first (dicts keep insertion order)
            del self.answers[next(iter(self.answers))]


def main(args=None) -> None:
    rclpy.init(args=args)
    node = None
    try:
        node = CascadedPDNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as error:  # a bad gain file or parameter: say which, exit with the configuration code
        print(f"cascaded_pd_node: {error}", file=sys.stderr)
        sys.exit(2)
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
