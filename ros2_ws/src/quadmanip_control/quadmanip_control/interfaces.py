"""The one controller interface FBL, DFLC and FMRLC implement.

The controller node and the in-process runner call only what is defined
here, so a law behaves the same under DDS and in a batch run.
"""

from __future__ import annotations

import abc
import dataclasses
from typing import Mapping, Sequence

Vector = Sequence[float]


@dataclasses.dataclass(frozen=True)
class Measurement:
    """What a controller may observe of the vehicle (no payload knowledge).

    Field names and units follow ``quadmanip_msgs/State``.
    """

    t: float  # sim time of the state, s
    position: Vector  # X Y Z of the body center, world frame, m
    velocity: Vector  # world frame, m/s
    euler: Vector  # phi theta psi (ZYX), rad
    euler_rates: Vector  # phi_dot theta_dot psi_dot, rad/s
    body_rates: Vector  # p q r, body frame, rad/s
    joint_position: Vector  # theta1 theta2, rad
    joint_velocity: Vector  # theta1_dot theta2_dot, rad/s


@dataclasses.dataclass(frozen=True)
class Reference:
    """Desired X Y Z psi theta1 theta2 and their first four derivatives.

    Each field holds 6 floats in :mod:`quadmanip_control.channels` order.
    """

    position: Vector
    velocity: Vector
    acceleration: Vector
    jerk: Vector
    snap: Vector


@dataclasses.dataclass(slots=True)  # slots: built every step, cheaper to create
class ChannelStatus:
    """Diagnostics of one control channel (a field is NaN where a law has none)."""

    error: float = float("nan")  # reference minus measurement, channel units
    output: float = float("nan")  # the channel's control output u
    g_e: float = float("nan")  # FMRLC error gain
    g_c: float = float("nan")  # FMRLC change-of-error gain
    reference_model_output: float = float("nan")  # FMRLC y_m
    y_e: float = float("nan")  # FMRLC y_m - y
    p: float = float("nan")  # FMRLC knowledge-base modification


@dataclasses.dataclass(slots=True)  # slots: built every step, cheaper to create
class ControllerStatusData:
    """Per-channel diagnostics plus what the mixer had to do."""

    channels: Mapping[str, ChannelStatus]  # keyed X Y Z phi theta psi theta1 theta2
    mixer_saturated: bool = False
    mixer_action: str = ""  # what the mixer's declared strategy did, "" if feasible
    requested_wrench: Vector = (float("nan"),) * 4  # T Ta1 Ta2 Ta3 asked of the mixer
    achieved_wrench: Vector = (float("nan"),) * 4  # T Ta1 Ta2 Ta3 of the rotor speeds sent


@dataclasses.dataclass(slots=True)  # slots: built every step, cheaper to create
class ControlOutput:
    rotor_speeds: Vector  # Omega_1..4, rad/s
    joint_torques: Vector  # T_m1, T_m2, N m
    status: ControllerStatusData


class Controller(abc.ABC):
    """A control law run at a fixed period.

    ``update`` is called once per simulator step, with the state of that step
    and the setpoint sampled at the same sim time.
    """

    name: str = "controller"

    def __init__(self, period_s: float):
        if not period_s > 0.0:
            raise ValueError(f"period_s must be > 0, got {period_s!r}")
        self.period_s = float(period_s)

    @abc.abstractmethod
    def reset(self) -> None:
        """Forget all internal state (integrators, learned rules, memories)."""

    @abc.abstractmethod
    def update(self, measurement: Measurement, reference: Reference) -> ControlOutput:
        """Compute the command answering ``measurement``."""
