"""A cascaded PD law with gravity feed-forward: an example controller of our own.

It uses only the public API of ``quadmanip_control`` and the nominal vehicle
(``vehicle``: masses, inertias, link lengths, limits); it never knows the
payload. Conventions are those of docs/MODEL.md: world Z up, gravity -g on Z,
ZYX Euler angles, ``R = Rz(psi) Ry(theta) Rx(phi)``, body z = thrust axis;
joint 1 about body x at ``(0, 0, -L0)``, link 1 along ``-z1``, joint 2 about
``y1``, link 2 along ``-z2``. Channel order X Y Z psi theta1 theta2.

Notation: ``e = r - y`` per channel, ``s``/``c`` sine/cosine,
``m_t = m + m1 + m2`` (no payload), ``J = (Ix, Iy, Iz)`` of the body,
``dt`` the period; every integrator is forward Euler, clamped so that its
share of the output stays within a stated authority (anti-windup).

1. Outer loop (position -> desired acceleration, world frame)::

       a_x = r_acc_X + Kp_xy e_X + Kd_xy (r_vel_X - v_X)         (same for Y)
       a_z = r_acc_Z + Kp_z e_Z + Kd_z (r_vel_Z - v_Z) + Ki_z int(e_Z)
       A_z = max(g + a_z, min_vertical_accel)

   The Z integral holds an unknown extra weight (the payload).

2. Thrust with gravity feed-forward, and the tilt commands::

       T       = m_t A_z / max(c(phi) c(theta), c(max_tilt)^2)
       a_f     =  a_x c(psi) + a_y s(psi)      (heading-aligned, forward)
       a_l     = -a_x s(psi) + a_y c(psi)      (heading-aligned, left)
       theta_d = atan2(a_f, A_z),   phi_d = atan2(-a_l, hypot(a_f, A_z))

   (the thrust axis ``R e_z`` in the heading frame is
   ``(s(theta) c(phi), -s(phi), c(theta) c(phi))``, so +theta pushes forward
   and +phi pushes right). Each is clipped to +-max_tilt. Their rates are
   fed forward from the reference jerk (small-angle):
   ``theta_d' = j_f / A_z``, ``phi_d' = -j_l / A_z`` (zero while clipped).

3. Joints: PD (+ small clamped integral) scaled by the nominal joint
   inertia at home, plus the gravity torque of the two nominal links::

       tau_i = M_i (r_acc_i + Kp_j e_i + Kd_j (r_vel_i - q_i') + Ki_j int(e_i)) + G_i
       G_1 = g c(theta) s(phi + q1) (m1 L1/2 + m2 (L1 + L2/2 c(q2)))
       G_2 = g m2 L2/2 (c(q2) s(theta) + s(q2) c(theta) c(phi + q1))

   (gravity in frame 1 is ``g (s(theta), -c(theta) s(phi+q1), -c(theta) c(phi+q1))``);
   ``M_1 = I_t1 + m1 (L1/2)^2 + I_t2 + m2 (L1 + L2/2)^2``,
   ``M_2 = I_t2 + m2 (L2/2)^2`` (``I_t`` a rod's transverse inertia).
   Each torque is clipped to the nominal joint torque limit.

4. Inner attitude loop (Euler angles, body moments)::

       Ta1 = Ix (Kp_t e_phi + Kd_t (phi_d' - phi') + Ki_t int(e_phi)) + F_1
       Ta2 = Iy (Kp_t e_theta + Kd_t (theta_d' - theta') + Ki_t int(e_theta)) + F_2
       Ta3 = Iz (r_acc_psi + Kp_y e_psi + Kd_y (r_vel_psi - psi')) + F_3

   ``e_psi`` wrapped to [-pi, pi]. ``F`` is the arm's feed-forward: joint 1's
   axis is body x, so the arm's roll moment on the body is the reaction of
   the commanded joint-1 torque plus that of the arm weight hanging at
   joint 1: ``F_1 = tau_1 - L0 (m1 + m2) g_b,y`` (this cancels the roll
   kick of every joint-1 command, including what its integral learns of
   the payload); ``F_2, F_3 = -(sum_i m_i r_i x g_b)_y,z``, the static
   moment of the nominal links' weight about the body centre (``r_i`` link
   centres in body axes, ``g_b = R^T (0, 0, -g)``). The pitch integral
   takes up what the nominal model lacks (the payload's pitch moment).

5. The shared ``Mixer`` (eqs. (10)-(13)) turns ``(T, Ta1, Ta2, Ta3)`` into
   rotor speeds.

Gains are in acceleration units (1/s^2, 1/s, 1/s^3) and scaled by the loop's
nominal inertia (m_t, J, M_i); integral limits in the output's unit (N, N m).
They live in ``config/cascaded_pd.yaml``. Pure Python floats per step (no
numpy, no rclpy).
"""

from __future__ import annotations

import math
import os
from typing import Any, Mapping, Optional

import yaml

try:
    from ament_index_python.packages import get_package_share_directory
except ImportError:  # no ament index (plain Python): the source tree's config is used
    get_package_share_directory = None

from quadmanip_control import (ChannelStatus, ControllerStatusData, ControlOutput, Controller, Measurement, Mixer,
                               NominalVehicle, Reference, load_nominal_vehicle)

PACKAGE = "quadmanip_examples"
CONFIG_NAME = "cascaded_pd.yaml"

# section -> key -> rule; "gain": finite and >= 0 ("gain+": > 0); "angle": in (0, pi/2); "limit": >= 0
SCHEMA = {
    "position": {"kp_xy": "gain+", "kd_xy": "gain+", "kp_z": "gain+", "kd_z": "gain+", "ki_z": "gain",
                 "z_integral_limit": "limit", "max_tilt": "angle", "min_vertical_accel": "gain+"},
    "attitude": {"kp_tilt": "gain+", "kd_tilt": "gain+", "ki_tilt": "gain", "tilt_integral_limit": "limit",
                 "kp_yaw": "gain+", "kd_yaw": "gain+"},
    "joints": {"kp": "gain+", "kd": "gain+", "ki": "gain", "integral_limit": "limit"},
}

CHANNELS = ("X", "Y", "Z", "phi", "theta", "psi", "theta1", "theta2")
_TWO_PI = 2.0 * math.pi


def _clamped(value: float, limit: float) -> float:
    """``value`` within [-limit, limit] (the integrators' anti-windup and the torque limits)."""
    return limit if value > limit else (-limit if value < -limit else value)


def default_config_path() -> str:
    """The installed share/quadmanip_examples/config/cascaded_pd.yaml, else the one beside the source tree
    (the package run from PYTHONPATH, not installed)."""
    if get_package_share_directory is not None:
        try:
            path = os.path.join(get_package_share_directory(PACKAGE), "config", CONFIG_NAME)
        except (LookupError, ValueError):  # PackageNotFoundError is a KeyError
            path = ""
        if os.path.isfile(path):
            return path
    return os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "config", CONFIG_NAME)


def _number(value: Any, where: str, rule: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{where}: must be finite, got {value!r}")
    if rule == "gain+" and value <= 0.0:
        raise ValueError(f"{where}: a gain must be > 0, got {value!r}")
    if rule in ("gain", "limit") and value < 0.0:
        raise ValueError(f"{where}: must be >= 0 (no negative gains or limits), got {value!r}")
    if rule == "angle" and not 0.0 < value < 0.5 * math.pi:
        raise ValueError(f"{where}: must be in (0, pi/2) rad, got {value!r}")
    return value


def parse_gains(data: Any, source: str) -> dict:
    """Check a gain mapping against SCHEMA; return {section: {key: float}}. Errors name source, key and rule."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: expected a mapping with sections {list(SCHEMA)}, got {type(data).__name__}")
    unknown = sorted(set(map(str, data)) - set(SCHEMA))
    if unknown:
        raise ValueError(f"{source}: unknown key(s) {unknown}; known sections: {list(SCHEMA)}")
    gains = {}
    for section, keys in SCHEMA.items():
        if section not in data:
            raise ValueError(f"{source}: missing key {section!r} (a section with keys {list(keys)})")
        entries = data[section]
        if not isinstance(entries, Mapping):
            raise ValueError(f"{source}: {section}: expected a mapping with keys {list(keys)}, got {entries!r}")
        unknown = sorted(set(map(str, entries)) - set(keys))
        if unknown:
            raise ValueError(f"{source}: {section}: unknown key(s) {[f'{section}.{k}' for k in unknown]}; "
                             f"known: {list(keys)}")
        missing = [k for k in keys if k not in entries]
        if missing:
            raise ValueError(f"{source}: {section}: missing key(s) {[f'{section}.{k}' for k in missing]}")
        gains[section] = {k: _number(entries[k], f"{source}: {section}.{k}", rule) for k, rule in keys.items()}
    return gains


def load_gains(path: str) -> dict:
    try:
        with open(path, encoding="utf-8") as stream:
            data = yaml.safe_load(stream)
    except OSError as error:
        raise ValueError(f"{path}: cannot read the gain file: {error.strerror or error}") from None
    except yaml.YAMLError as error:
        raise ValueError(f"{path}: not valid YAML: {error}") from None
    return parse_gains(data, path)


class CascadedPD(Controller):
    """Cascaded PD (position -> tilt -> moments) with gravity feed-forward on thrust, arm and joints.

    Status: channels X Y (world error, desired acceleration m/s^2), Z (error, thrust N), phi theta psi
    (error, Ta1..Ta3 N m), theta1 theta2 (error, joint torque N m); diagnostics ``thrust_feedforward``
    (N, m_t g / (c(phi) c(theta))), ``tilt_command`` (rad, hypot(phi_d, theta_d)), ``z_integral`` (N, the Z
    integral's share of the thrust: what it has learnt of an unknown weight) and ``arm_roll_feedforward``
    (N m, F_1).
    """

    name = "cascaded_pd"

    def __init__(self, gains: Mapping[str, Mapping[str, float]], vehicle: NominalVehicle, period_s: float,
                 source: str = "<mapping>"):
        super().__init__(period_s)
        gains = parse_gains(gains, source)
        self.gains, self.vehicle, self.source = gains, vehicle, source
        self.mixer = Mixer.from_vehicle(vehicle)
        pos, att, jnt = gains["position"], gains["attitude"], gains["joints"]
        g = float(vehicle.gravity)
        m1, m2 = map(float, vehicle.link_masses)
        l1, l2 = map(float, vehicle.link_lengths)
        self.g, self.m1, self.m2, self.l1, self.l2 = g, m1, m2, l1, l2
        self.l0 = float(vehicle.base_link_length)
        self.m_arm = m1 + m2
        self.m_t = float(vehicle.total_mass)
        self.ix, self.iy, self.iz = map(float, vehicle.inertia)
        it1, it2 = vehicle.link_inertia(0)[0], vehicle.link_inertia(1)[0]
        self.M1 = it1 + m1 * (0.5 * l1) ** 2 + it2 + m2 * (l1 + 0.5 * l2) ** 2  # joint 1 axis, arm at home
        self.M2 = it2 + m2 * (0.5 * l2) ** 2  # joint 2 axis
        self.tau_limit = tuple(map(float, vehicle.joint_torque_limit))
        self.kp_xy, self.kd_xy = pos["kp_xy"], pos["kd_xy"]
        self.kp_z, self.kd_z, self.ki_z = pos["kp_z"], pos["kd_z"], pos["ki_z"]
        self.max_tilt, self.min_az = pos["max_tilt"], pos["min_vertical_accel"]
        self.min_tilt_cos = math.cos(self.max_tilt) ** 2
        self.kp_t, self.kd_t, self.ki_t = att["kp_tilt"], att["kd_tilt"], att["ki_tilt"]
        self.kp_yaw, self.kd_yaw = att["kp_yaw"], att["kd_yaw"]
        self.kp_j, self.kd_j, self.ki_j = jnt["kp"], jnt["kd"], jnt["ki"]
        # Integral clamps, on the integral of e itself: |Ki * inertia * int| <= limit (N or N m).
        self.iz_max = self._clamp_of(pos["z_integral_limit"], self.ki_z, self.m_t)
        self.iphi_max = self._clamp_of(att["tilt_integral_limit"], self.ki_t, self.ix)
        self.itheta_max = self._clamp_of(att["tilt_integral_limit"], self.ki_t, self.iy)
        self.i1_max = self._clamp_of(jnt["integral_limit"], self.ki_j, self.M1)
        self.i2_max = self._clamp_of(jnt["integral_limit"], self.ki_j, self.M2)
        self.reset()

    @staticmethod
    def _clamp_of(limit: float, ki: float, inertia: float) -> float:
        return limit / (ki * inertia) if ki > 0.0 else 0.0

    @classmethod
    def config_files(cls, config: Optional[str]) -> list:
        return [config or default_config_path()]

    @classmethod
    def from_config(cls, config: Optional[str], vehicle: NominalVehicle, period_s: float) -> "CascadedPD":
        """Gains from ``config`` (None: the package's config/cascaded_pd.yaml) on the nominal ``vehicle``."""
        path = config or default_config_path()
        vehicle = vehicle if vehicle is not None else load_nominal_vehicle()
        return cls(load_gains(path), vehicle, period_s, source=path)

    def reset(self) -> None:
        self._i_z = self._i_phi = self._i_theta = self._i_1 = self._i_2 = 0.0

    def update(self, measurement: Measurement, reference: Reference) -> ControlOutput:
        px, py, pz = measurement.position
        vx, vy, vz = measurement.velocity
        phi, theta, psi = measurement.euler
        dphi, dtheta, dpsi = measurement.euler_rates
        q1, q2 = measurement.joint_position
        dq1, dq2 = measurement.joint_velocity
        rp, rv, ra, rj = reference.position, reference.velocity, reference.acceleration, reference.jerk
        dt, g = self.period_s, self.g

        # 1. Outer loop: desired world acceleration.
        ex, ey, ez = rp[0] - px, rp[1] - py, rp[2] - pz
        ax = ra[0] + self.kp_xy * ex + self.kd_xy * (rv[0] - vx)
        ay = ra[1] + self.kp_xy * ey + self.kd_xy * (rv[1] - vy)
        i_z = _clamped(self._i_z + ez * dt, self.iz_max)
        az = ra[2] + self.kp_z * ez + self.kd_z * (rv[2] - vz) + self.ki_z * i_z
        a_z = g + az
        if a_z < self.min_az:
            a_z = self.min_az

        # 2. Thrust with gravity feed-forward; tilt commands in the heading frame.
        sphi, cphi, sth, cth = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
        tilt_cos = cphi * cth
        if tilt_cos < self.min_tilt_cos:
            tilt_cos = self.min_tilt_cos
        thrust = self.m_t * a_z / tilt_cos
        cpsi, spsi = math.cos(psi), math.sin(psi)
        a_f, a_l = ax * cpsi + ay * spsi, -ax * spsi + ay * cpsi
        theta_d = math.atan2(a_f, a_z)
        phi_d = math.atan2(-a_l, math.hypot(a_f, a_z))
        dtheta_d = (rj[0] * cpsi + rj[1] * spsi) / a_z
        dphi_d = (rj[0] * spsi - rj[1] * cpsi) / a_z
        tmax = self.max_tilt
        if theta_d > tmax or theta_d < -tmax:
            theta_d, dtheta_d = math.copysign(tmax, theta_d), 0.0
        if phi_d > tmax or phi_d < -tmax:
            phi_d, dphi_d = math.copysign(tmax, phi_d), 0.0

        # 3. Joints: PD + integral on the nominal joint inertia, plus the nominal links' gravity torque.
        s1, c1, s2, c2 = math.sin(q1), math.cos(q1), math.sin(q2), math.cos(q2)
        s_a, c_a = sphi * c1 + cphi * s1, cphi * c1 - sphi * s1  # sin, cos of phi + q1
        m1, m2, l1, l2 = self.m1, self.m2, self.l1, self.l2
        reach2 = l1 + 0.5 * l2 * c2  # distance of link 2's center from joint 1's axis
        g1 = g * cth * s_a * (0.5 * m1 * l1 + m2 * reach2)
        g2 = g * m2 * 0.5 * l2 * (c2 * sth + s2 * cth * c_a)
        e1, e2 = rp[4] - q1, rp[5] - q2
        i_1 = _clamped(self._i_1 + e1 * dt, self.i1_max)
        i_2 = _clamped(self._i_2 + e2 * dt, self.i2_max)
        kp_j, kd_j, ki_j = self.kp_j, self.kd_j, self.ki_j
        tau1 = self.M1 * (ra[4] + kp_j * e1 + kd_j * (rv[4] - dq1) + ki_j * i_1) + g1
        tau2 = self.M2 * (ra[5] + kp_j * e2 + kd_j * (rv[5] - dq2) + ki_j * i_2) + g2
        lim1, lim2 = self.tau_limit
        tau1, tau2 = _clamped(tau1, lim1), _clamped(tau2, lim2)

        # 4. Attitude loop with the arm's feed-forward moment (body axes).
        gbx, gby, gbz = g * sth, -g * cth * sphi, -g * cth * cphi  # gravity in body axes
        # link centers in body axes: r1 = (0, L1/2 s1, -L0 - L1/2 c1), r2 = (-L2/2 s2, reach2 s1, -L0 - reach2 c1)
        r1y, r1z = 0.5 * l1 * s1, -self.l0 - 0.5 * l1 * c1
        r2x, r2y, r2z = -0.5 * l2 * s2, reach2 * s1, -self.l0 - reach2 * c1
        f1 = tau1 - self.l0 * self.m_arm * gby
        f2 = -(m1 * r1z * gbx + m2 * (r2z * gbx - r2x * gbz))
        f3 = -(-m1 * r1y * gbx + m2 * (r2x * gby - r2y * gbx))
        e_phi, e_theta = phi_d - phi, theta_d - theta
        e_psi = math.remainder(rp[3] - psi, _TWO_PI)
        i_phi = _clamped(self._i_phi + e_phi * dt, self.iphi_max)
        i_theta = _clamped(self._i_theta + e_theta * dt, self.itheta_max)
        kp_t, kd_t, ki_t = self.kp_t, self.kd_t, self.ki_t
        ta1 = self.ix * (kp_t * e_phi + kd_t * (dphi_d - dphi) + ki_t * i_phi) + f1
        ta2 = self.iy * (kp_t * e_theta + kd_t * (dtheta_d - dtheta) + ki_t * i_theta) + f2
        ta3 = self.iz * (ra[3] + self.kp_yaw * e_psi + self.kd_yaw * (rv[3] - dpsi)) + f3

        # 5. Mixer.
        mix = self.mixer.speeds_from_wrench(thrust, ta1, ta2, ta3)
        self._i_z, self._i_phi, self._i_theta, self._i_1, self._i_2 = i_z, i_phi, i_theta, i_1, i_2

        channels = {"X": ChannelStatus(ex, ax), "Y": ChannelStatus(ey, ay), "Z": ChannelStatus(ez, thrust),
                    "phi": ChannelStatus(e_phi, ta1), "theta": ChannelStatus(e_theta, ta2),
                    "psi": ChannelStatus(e_psi, ta3), "theta1": ChannelStatus(e1, tau1),
                    "theta2": ChannelStatus(e2, tau2)}
        diagnostics = {"thrust_feedforward": self.m_t * g / tilt_cos,  # N, nominal weight over the tilt
                       "tilt_command": math.hypot(phi_d, theta_d),  # rad
                       "z_integral": self.ki_z * self.m_t * i_z,  # N, what Z's integral adds to the thrust
                       "arm_roll_feedforward": f1}  # N m, F_1
        status = ControllerStatusData(channels, mix.saturated, mix.action, (thrust, ta1, ta2, ta3), mix.achieved,
                                      diagnostics)
        return ControlOutput(mix.rotor_speeds, (tau1, tau2), status)
