"""Feedback-linearization PID control, the paper's baseline (its ref. [7], Fig. 4).

The law inverts the paper's *simplified* model with nominal parameters and
no payload:

* arm, eqs. (2)-(3): ``M_i theta_i_ddot = T_mi + N_i`` (terms from
  :class:`~quadmanip_control.nominal_arm.NominalArm`);
* quadrotor, eqs. (4)-(9): translation with the thrust along the body z
  axis plus the arm's force ``F_mq``; rotation with Euler rates taken equal
  to body rates (the paper's small-angle assumption), the Euler-equation
  products, the rotor gyroscopic term ``Ir Omega_bar`` and the arm's moment
  ``M_mq``.

One step of :meth:`FBLController.update`:

1. Joints: ``v_i = theta_i_ddot_ref + PID(e_i)``; ``T_mi = M_i v_i - N_i``.
2. Position: ``a_d = [X Y Z]_ddot_ref + PD(e)`` for X and Y, ``+ PID(e)``
   for Z (the Z loop of Fig. 4).
3. The nominal arm, evaluated at the base acceleration ``a_d``, the
   measured rates, the joint accelerations ``v`` and *no* base angular
   acceleration, gives the ``F_mq`` used by (15)-(16) and (6). (Feeding a
   commanded angular acceleration into this ``F_mq`` closes an algebraic
   loop -- attitude command -> arm reaction -> ``phi_d`` -- whose gain is
   about 2 with these gains: it diverged on the first try.)
4. Nonholonomic constraints (15)-(16) with ``A = a_d + g e_z - F_mq / m``
   (the paper prints ``F_mq`` where its own eqs. (4)-(6) give ``F_mq / m``;
   we use the dimensionally consistent form) give ``phi_d`` and
   ``theta_d``; their first and second derivatives are computed
   analytically by the chain rule from the setpoint's jerk and snap (of X,
   Y, Z) and psi's rate and acceleration. The PD and ``F_mq`` parts of ``A``
   are not differentiated: the attitude feedback absorbs their (slow) rates.
5. Thrust from eq. (6): ``T = m A_z / (cos(phi) cos(theta))``.
6. Attitude, eqs. (7)-(9) inverted:
   ``Ta1 = Ix v_phi - (Iy - Iz) theta_dot psi_dot + Ir theta_dot Omega_bar - M_mq,x``,
   ``Ta2 = Iy v_theta - (Iz - Ix) phi_dot psi_dot - Ir phi_dot Omega_bar - M_mq,y``,
   ``Ta3 = Iz v_psi - (Ix - Iy) phi_dot theta_dot - M_mq,z``,
   ``v = angle_ddot_d + PID(e)``. The paper's printed products in (7)-(9)
   are garbled; these are the components of ``omega x I omega`` with Euler
   rates for body rates. ``Omega_bar`` (eq. (14)) is that of the rotor
   speeds this controller sent last. ``M_mq`` and the joint torques
   ``T_mi = M_i v_i - N_i`` come from a second evaluation of the nominal
   arm, now with the base angular acceleration ``(v_phi, v_theta, v_psi)``
   of this step, so body and arm are inverted together (computed torque on
   the coupled nominal model).
7. The shared mixer turns ``T, Ta1, Ta2, Ta3`` into rotor speeds.

Every PID loop integrates ``e`` with forward Euler at the controller period;
the integral's contribution is clamped to an authority given in the loop's
output unit (N or N m, converted by the loop's nominal inertia: body plus
arm mass for Z, Ix Iy Iz for the angles, M1 M2 at home for the joints), the
usual anti-windup clamp. Joint torques are clipped to the nominal limits.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping, Optional, Union


from quadmanip_control.channels import PSI, THETA1, THETA2, X, Y, Z
from quadmanip_control.config_files import config_file, read_yaml
from quadmanip_control.interfaces import (
    ChannelStatus, ControlOutput, Controller, ControllerStatusData, Measurement, Reference,
)
from quadmanip_control.mixer import Mixer
from quadmanip_control.nominal_arm import BaseMotion, NominalArm, body_to_world_rows
from quadmanip_control.vehicle_model import NominalVehicle, load_nominal_vehicle


class FBLConfigError(ValueError):
    """An FBL gain file or mapping broke a rule; the message names the key."""


class FBLInputError(ValueError):
    """A measurement or reference handed to the FBL law was malformed; the message names the field."""


@dataclasses.dataclass(frozen=True)
class PDGains:
    kp: float  # 1/s^2
    kd: float  # 1/s


@dataclasses.dataclass(frozen=True)
class PIDGains:
    kp: float  # 1/s^2
    ki: float  # 1/s^3
    kd: float  # 1/s
    integral_limit: float  # bound on the integral's share of the output, in the output's unit (N or N m)


@dataclasses.dataclass(frozen=True)
class FBLGains:
    X: PDGains
    Y: PDGains
    Z: PIDGains
    phi: PIDGains
    theta: PIDGains
    psi: PIDGains
    theta1: PIDGains
    theta2: PIDGains
    max_tilt: float  # rad, bound on phi_d and theta_d
    min_vertical_accel: float  # m/s^2, floor on A_z = Z_ddot_d + g - F_mq,z/m (keeps (16) defined)


_PD_LOOPS = ("X", "Y")
_PID_LOOPS = ("Z", "phi", "theta", "psi", "theta1", "theta2")


def _number(value: Any, key: str, positive: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise FBLConfigError(f"{key}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise FBLConfigError(f"{key}: must be finite, got {value!r}")
    if positive and value <= 0.0:
        raise FBLConfigError(f"{key}: must be > 0, got {value!r}")
    if value < 0.0:
        raise FBLConfigError(f"{key}: must be >= 0, got {value!r}")
    return value


def _loop(data: Mapping[str, Any], name: str, cls, source: str):
    fields = [f.name for f in dataclasses.fields(cls)]
    entry = data[name]
    if not isinstance(entry, Mapping):
        raise FBLConfigError(f"{source}: gains.{name}: expected a mapping with keys {fields}, got {entry!r}")
    unknown = sorted(set(entry) - set(fields))
    missing = sorted(set(fields) - set(entry))
    if unknown:
        raise FBLConfigError(f"{source}: gains.{name}: unknown key(s) {unknown}; known: {fields}")
    if missing:
        raise FBLConfigError(f"{source}: gains.{name}: missing key(s) {missing}")
    # kp and kd must be > 0 (a loop without them is not stabilising); ki may be 0.
    return cls(**{k: _number(entry[k], f"{source}: gains.{name}.{k}", positive=k in ("kp", "kd"))
                  for k in fields})


def fbl_gains_from_mapping(data: Mapping[str, Any], source: str = "<mapping>") -> FBLGains:
    if not isinstance(data, Mapping):
        raise FBLConfigError(f"{source}: expected a mapping, got {type(data).__name__}")
    unknown = sorted(set(data) - {"gains", "max_tilt", "min_vertical_accel"})
    if unknown:
        raise FBLConfigError(f"{source}: unknown key(s) {unknown}; known: gains, max_tilt, min_vertical_accel")
    for key in ("gains", "max_tilt", "min_vertical_accel"):
        if key not in data:
            raise FBLConfigError(f"{source}: missing key {key!r}")
    gains = data["gains"]
    if not isinstance(gains, Mapping):
        raise FBLConfigError(f"{source}: gains: expected a mapping of loops, got {gains!r}")
    loops = set(_PD_LOOPS + _PID_LOOPS)
    unknown = sorted(set(gains) - loops)
    missing = sorted(loops - set(gains))
    if unknown:
        raise FBLConfigError(f"{source}: gains: unknown loop(s) {unknown}; known: {sorted(loops)}")
    if missing:
        raise FBLConfigError(f"{source}: gains: missing loop(s) {missing}")
    values = {name: _loop(gains, name, PDGains, source) for name in _PD_LOOPS}
    values.update({name: _loop(gains, name, PIDGains, source) for name in _PID_LOOPS})
    max_tilt = _number(data["max_tilt"], f"{source}: max_tilt", positive=True)
    if max_tilt >= 0.5 * math.pi:
        raise FBLConfigError(f"{source}: max_tilt: must be < pi/2 rad, got {max_tilt!r}")
    values["max_tilt"] = max_tilt
    values["min_vertical_accel"] = _number(data["min_vertical_accel"], f"{source}: min_vertical_accel",
                                           positive=True)
    return FBLGains(**values)


def load_fbl_gains(path: Union[str, None] = None) -> FBLGains:
    """Load and validate the FBL gains (default: the installed config/fbl.yaml)."""
    path = path or config_file("fbl.yaml")
    data = read_yaml(path, FBLConfigError)
    return fbl_gains_from_mapping(data, source=path)


def attitude_from_acceleration(A, A_dot, A_ddot, psi, psi_dot, psi_ddot):
    """Nonholonomic constraints (15)-(16) and their first two time derivatives.

    ``A`` is the specific thrust vector ``T R e_z / m`` the translation needs
    (world frame, m/s^2, ``A_z > 0``); ``A_dot``, ``A_ddot`` its derivatives.
    Returns ``((phi, phi_dot, phi_ddot), (theta, theta_dot, theta_ddot))``:
    ``sin(phi) = (A_x sin psi - A_y cos psi) / |A|``,
    ``tan(theta) = (A_x cos psi + A_y sin psi) / A_z``.
    """
    ax, ay, az = A
    dax, day, daz = A_dot
    ddax, dday, ddaz = A_ddot
    sp, cp = math.sin(psi), math.cos(psi)
    s = ax * sp - ay * cp
    c = ax * cp + ay * sp
    ds = dax * sp - day * cp + psi_dot * c
    dc = dax * cp + day * sp - psi_dot * s
    dds = ddax * sp - dday * cp + 2.0 * psi_dot * (dax * cp + day * sp) + psi_ddot * c - psi_dot ** 2 * s
    ddc = ddax * cp + dday * sp - 2.0 * psi_dot * (dax * sp - day * cp) - psi_ddot * s - psi_dot ** 2 * c
    n = math.sqrt(ax * ax + ay * ay + az * az)
    dn = (ax * dax + ay * day + az * daz) / n
    ddn = (dax * dax + day * day + daz * daz + ax * ddax + ay * dday + az * ddaz) / n - dn * dn / n
    # phi = asin(w), w = s / n
    w = s / n
    dw = ds / n - s * dn / n ** 2
    ddw = dds / n - 2.0 * ds * dn / n ** 2 - s * ddn / n ** 2 + 2.0 * s * dn * dn / n ** 3
    k = 1.0 - w * w
    phi = math.asin(w)
    dphi = dw / math.sqrt(k)
    ddphi = ddw / math.sqrt(k) + w * dw * dw / k ** 1.5
    # theta = atan(r), r = c / A_z
    r = c / az
    dr = dc / az - c * daz / az ** 2
    ddr = ddc / az - 2.0 * dc * daz / az ** 2 - c * ddaz / az ** 2 + 2.0 * c * daz * daz / az ** 3
    q = 1.0 + r * r
    theta = math.atan(r)
    dtheta = dr / q
    ddtheta = ddr / q - 2.0 * r * dr * dr / q ** 2
    return (phi, dphi, ddphi), (theta, dtheta, ddtheta)


class _PID:
    """e -> kp e + kd e_dot + ki * integral(e), the integral's share clamped to +-limit."""

    __slots__ = ("kp", "ki", "kd", "limit", "integral")

    def __init__(self, gains: PIDGains, inertia: float):
        self.kp, self.ki, self.kd = gains.kp, gains.ki, gains.kd
        self.limit = gains.integral_limit / inertia  # output unit -> acceleration unit
        self.integral = 0.0

    def __call__(self, e: float, e_dot: float, dt: float) -> float:
        if self.ki > 0.0:
            bound = self.limit / self.ki
            self.integral = min(bound, max(-bound, self.integral + e * dt))
        return self.kp * e + self.kd * e_dot + self.ki * self.integral


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _finite_vector(name: str, value, size: int) -> tuple:
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise FBLInputError(f"{name}: expected {size} numbers, got {value!r}") from None
    if len(out) != size:
        raise FBLInputError(f"{name}: expected {size} numbers, got {len(out)}")
    if not all(math.isfinite(v) for v in out):
        raise FBLInputError(f"{name}: must be finite, got {out}")
    return out


class FBLController(Controller):
    """Feedback-linearizing PID law of the paper's Fig. 4 on the nominal model."""

    name = "fbl"

    def __init__(self, vehicle: NominalVehicle, gains: FBLGains, period_s: float = 0.002):
        super().__init__(period_s)
        self.vehicle = vehicle
        self.gains = gains
        self.arm = NominalArm(vehicle)
        self.mixer = Mixer.from_vehicle(vehicle)
        self.m = vehicle.mass  # kg, quadrotor body: the m of eqs. (4)-(6)
        self.g = vehicle.gravity  # m/s^2
        self.Ix, self.Iy, self.Iz = vehicle.inertia  # kg m^2
        self.Ir = vehicle.rotor_inertia  # kg m^2
        self.reset()

    @classmethod
    def from_config(cls, path: Optional[str] = None, vehicle: Optional[NominalVehicle] = None,
                    period_s: float = 0.002) -> "FBLController":
        """Gains from ``path`` (default config/fbl.yaml), vehicle from config/nominal_vehicle.yaml."""
        return cls(vehicle or load_nominal_vehicle(), load_fbl_gains(path), period_s)

    def reset(self) -> None:
        g = self.gains
        M1, M2 = self.arm.joint_inertias((0.0, 0.0))
        # Integral bounds converted with the nominal inertia of each loop (home arm for the joints).
        self._z = _PID(g.Z, self.vehicle.total_mass)  # the thrust accelerates body and arm together
        self._phi = _PID(g.phi, self.Ix)
        self._theta = _PID(g.theta, self.Iy)
        self._psi = _PID(g.psi, self.Iz)
        self._theta1 = _PID(g.theta1, M1)
        self._theta2 = _PID(g.theta2, M2)
        hover = math.sqrt(self.vehicle.hover_thrust / (4.0 * self.vehicle.thrust_coefficient))
        self._last_speeds = (hover,) * 4  # rad/s, for Omega_bar of eq. (14)
        self.attitude_reference = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))  # (phi_d, dot, ddot), (theta_d, ...)

    def update(self, measurement: Measurement, reference: Reference) -> ControlOutput:
        dt = self.period_s
        pos = _finite_vector("measurement.position", measurement.position, 3)
        vel = _finite_vector("measurement.velocity", measurement.velocity, 3)
        phi, theta, psi = _finite_vector("measurement.euler", measurement.euler, 3)
        dphi, dtheta, dpsi = _finite_vector("measurement.euler_rates", measurement.euler_rates, 3)
        body_rates = _finite_vector("measurement.body_rates", measurement.body_rates, 3)
        q = _finite_vector("measurement.joint_position", measurement.joint_position, 2)
        qd = _finite_vector("measurement.joint_velocity", measurement.joint_velocity, 2)
        r_p = _finite_vector("reference.position", reference.position, 6)
        r_v = _finite_vector("reference.velocity", reference.velocity, 6)
        r_a = _finite_vector("reference.acceleration", reference.acceleration, 6)
        r_j = _finite_vector("reference.jerk", reference.jerk, 6)
        r_s = _finite_vector("reference.snap", reference.snap, 6)
        g = self.gains

        # 1. Joints, eqs. (2)-(3): v_i = theta_i_ddot_ref + PID.
        e1, e2 = r_p[THETA1] - q[0], r_p[THETA2] - q[1]
        v1 = r_a[THETA1] + self._theta1(e1, r_v[THETA1] - qd[0], dt)
        v2 = r_a[THETA2] + self._theta2(e2, r_v[THETA2] - qd[1], dt)

        # 2. Position: desired accelerations (feedforward + PD on X, Y; + PID on Z).
        ex, ey, ez = r_p[X] - pos[0], r_p[Y] - pos[1], r_p[Z] - pos[2]
        ax = r_a[X] + g.X.kp * ex + g.X.kd * (r_v[X] - vel[0])
        ay = r_a[Y] + g.Y.kp * ey + g.Y.kd * (r_v[Y] - vel[1])
        az = r_a[Z] + self._z(ez, r_v[Z] - vel[2], dt)

        # 3. Nominal arm at the commanded translation and joint motion, no angular acceleration: F_mq.
        R = body_to_world_rows((phi, theta, psi))
        F = self.arm.terms(BaseMotion(R, body_rates, (0.0, 0.0, 0.0), (ax, ay, az)),
                           q, qd, (v1, v2)).interaction_force

        # 4. Nonholonomic constraints (15)-(16) for phi_d, theta_d and their derivatives.
        A = (ax - F[0] / self.m, ay - F[1] / self.m,
             max(g.min_vertical_accel, az + self.g - F[2] / self.m))
        (phi_d, dphi_d, ddphi_d), (theta_d, dtheta_d, ddtheta_d) = attitude_from_acceleration(
            A, (r_j[X], r_j[Y], r_j[Z]), (r_s[X], r_s[Y], r_s[Z]), r_p[PSI], r_v[PSI], r_a[PSI])
        if abs(phi_d) > g.max_tilt:
            phi_d, dphi_d, ddphi_d = math.copysign(g.max_tilt, phi_d), 0.0, 0.0
        if abs(theta_d) > g.max_tilt:
            theta_d, dtheta_d, ddtheta_d = math.copysign(g.max_tilt, theta_d), 0.0, 0.0
        self.attitude_reference = ((phi_d, dphi_d, ddphi_d), (theta_d, dtheta_d, ddtheta_d))

        # 5. Thrust, eq. (6).
        thrust = self.m * A[2] / (math.cos(phi) * math.cos(theta))

        # 6. Attitude, eqs. (7)-(9) inverted.
        e_phi, e_theta, e_psi = phi_d - phi, theta_d - theta, _wrap(r_p[PSI] - psi)
        v_phi = ddphi_d + self._phi(e_phi, dphi_d - dphi, dt)
        v_theta = ddtheta_d + self._theta(e_theta, dtheta_d - dtheta, dt)
        v_psi = r_a[PSI] + self._psi(e_psi, r_v[PSI] - dpsi, dt)
        arm = self.arm.terms(BaseMotion(R, body_rates, (v_phi, v_theta, v_psi), (ax, ay, az)),
                             q, qd, (v1, v2))
        torque_limit = self.vehicle.joint_torque_limit
        tm1 = min(torque_limit[0], max(-torque_limit[0], arm.M1 * v1 - arm.N1))
        tm2 = min(torque_limit[1], max(-torque_limit[1], arm.M2 * v2 - arm.N2))
        w = self._last_speeds
        omega_bar = w[0] - w[1] + w[2] - w[3]  # eq. (14)
        Mmq = arm.interaction_moment
        Ix, Iy, Iz, Ir = self.Ix, self.Iy, self.Iz, self.Ir
        ta1 = Ix * v_phi - (Iy - Iz) * dtheta * dpsi + Ir * dtheta * omega_bar - Mmq[0]
        ta2 = Iy * v_theta - (Iz - Ix) * dphi * dpsi - Ir * dphi * omega_bar - Mmq[1]
        ta3 = Iz * v_psi - (Ix - Iy) * dphi * dtheta - Mmq[2]

        # 7. Mixer, eqs. (10)-(13).
        mix = self.mixer.speeds_from_wrench(thrust, ta1, ta2, ta3)
        self._last_speeds = mix.rotor_speeds

        channels = {
            "X": ChannelStatus(error=ex, output=ax),  # output: desired X acceleration, m/s^2
            "Y": ChannelStatus(error=ey, output=ay),
            "Z": ChannelStatus(error=ez, output=thrust),  # N
            "phi": ChannelStatus(error=e_phi, output=ta1),  # N m
            "theta": ChannelStatus(error=e_theta, output=ta2),
            "psi": ChannelStatus(error=e_psi, output=ta3),
            "theta1": ChannelStatus(error=e1, output=tm1),
            "theta2": ChannelStatus(error=e2, output=tm2),
        }
        status = ControllerStatusData(
            channels=channels, mixer_saturated=mix.saturated, mixer_action=mix.action,
            requested_wrench=(thrust, ta1, ta2, ta3), achieved_wrench=tuple(mix.achieved))
        return ControlOutput(rotor_speeds=tuple(mix.rotor_speeds), joint_torques=(tm1, tm2), status=status)
