"""The FBL controller's nominal model of the 2-link arm (paper eqs. (2)-(3)).

Newton-Euler recursion (the paper's method, its ref. [9]) over the two links
of the *nominal* arm -- uniform rods with the nominal masses and lengths of
:class:`~quadmanip_control.models.vehicle.NominalVehicle`, no payload -- on a
base (the quadrotor body) whose motion is given. It returns

* the terms of the manipulator equations (2)-(3), ``M_i theta_i_ddot =
  T_mi + N_i``: ``M_i`` is the arm's own inertia about joint i (the diagonal
  of the joint-space mass matrix) and ``N_i`` everything else -- gravity,
  Coriolis and centrifugal terms, the coupling to the other joint's
  acceleration and the base's motion;
* the interaction force ``F_mq`` (world frame) and moment ``M_mq`` (body
  frame, about the body center) that the arm exerts on the quadrotor, the
  terms of eqs. (4)-(9), including the reaction of the joint-1 motor.

Geometry (docs/ARCHITECTURE.md): joint 1 at body point (0, 0, -L0) with axis
body x; link 1 along -z1 (R1 = R Rx(theta1)); joint 2 at (0, 0, -L1) in frame
1 with axis y1; link 2 along -z2 (R2 = R1 Ry(theta2)). The base link L0 is
taken as massless (its mass, if any, belongs to the quadrotor body).

The recursion (:func:`newton_euler`), :func:`rotation_rows` and
:func:`joint_inertias_at` are numba kernels on floats and tuples (the FBL
law calls them from its own kernel every step); :class:`NominalArm` wraps
them for sequences and numpy arrays.

This is the controller's belief, deliberately independent of the simulator
(it may not import quadmanip_sim): the plant's arm carries the payload, this
one never does.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Sequence

import numpy as np

from quadmanip_common.jit import kernel
from quadmanip_control.models.vehicle import NominalVehicle


def rot_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def body_to_world(euler: Sequence[float]) -> np.ndarray:
    """R = Rz(psi) Ry(theta) Rx(phi) for euler = (phi, theta, psi) (ZYX)."""
    phi, theta, psi = euler
    return rot_z(psi) @ rot_y(theta) @ rot_x(phi)


def body_to_world_rows(euler: Sequence[float]) -> tuple:
    """The same R as :func:`body_to_world`, as three row tuples of floats (no numpy: per-step use)."""
    phi, theta, psi = euler
    return rotation_rows(float(phi), float(theta), float(psi))


@kernel
def rotation_rows(phi, theta, psi):
    """R = Rz(psi) Ry(theta) Rx(phi) as three row tuples: :func:`body_to_world_rows` of floats, a kernel."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return ((cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf),
            (sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf),
            (-st, ct * sf, ct * cf))


@dataclasses.dataclass(frozen=True)
class BaseMotion:
    """Motion of the quadrotor body the arm hangs from."""

    rotation: Sequence  # (3, 3) body-to-world R (array or row tuples)
    angular_velocity: Sequence[float]  # (3,) body frame (p, q, r), rad/s
    angular_acceleration: Sequence[float]  # (3,) body frame, rad/s^2
    linear_acceleration: Sequence[float]  # (3,) world-frame acceleration of the body center, m/s^2


@dataclasses.dataclass(frozen=True)
class ArmTerms:
    """Eqs. (2)-(3) terms and the arm's wrench on the quadrotor."""

    M1: float  # kg m^2, eq. (2)
    N1: float  # N m, eq. (2)
    M2: float  # kg m^2, eq. (3)
    N2: float  # N m, eq. (3)
    joint_torques: tuple  # (T_m1, T_m2) = M_i theta_i_ddot - N_i, N m
    interaction_force: np.ndarray  # F_mq, world frame, N
    interaction_moment: np.ndarray  # M_mq, body frame about the body center, N m


class NominalArm:
    """Newton-Euler model of the nominal arm (no payload)."""

    def __init__(self, vehicle: NominalVehicle):
        self.gravity = vehicle.gravity  # m/s^2
        self.L0 = vehicle.base_link_length  # m
        self.L1, self.L2 = vehicle.link_lengths  # m
        self.m1, self.m2 = vehicle.link_masses  # kg
        # Principal inertias of the rods about their centers, in their own frames.
        self._I1d = tuple(vehicle.link_inertia(0))  # kg m^2, (Ixx, Iyy, Izz) in frame 1
        self._I2d = tuple(vehicle.link_inertia(1))  # kg m^2, in frame 2
        # The arm as newton_euler takes it: (L0, L1, L2, m1, m2, I1d, I2d), floats.
        self.parameters = (float(self.L0), float(self.L1), float(self.L2), float(self.m1), float(self.m2),
                           _vec(self._I1d, 3), _vec(self._I2d, 3))

    def _newton_euler(self, base: BaseMotion, theta, theta_dot, theta_ddot, gravity: float):
        """Joint torques and the wrench on the base for the given motion: :func:`newton_euler`."""
        return newton_euler(_mat(base.rotation), _vec(base.angular_velocity, 3),
                            _vec(base.angular_acceleration, 3), _vec(base.linear_acceleration, 3),
                            _vec(theta, 2), _vec(theta_dot, 2), _vec(theta_ddot, 2), float(gravity),
                            self.parameters)

    def terms(self, base: BaseMotion, theta: Sequence[float], theta_dot: Sequence[float],
              theta_ddot: Sequence[float]) -> ArmTerms:
        """Eqs. (2)-(3) terms and F_mq, M_mq for the base motion and joint motion given.

        theta_ddot is the joint acceleration the terms are evaluated at (the
        controller passes the one it commands); N_i includes the coupling to
        the other joint's acceleration.
        """
        theta = (float(theta[0]), float(theta[1]))
        theta_dot = (float(theta_dot[0]), float(theta_dot[1]))
        theta_ddot = (float(theta_ddot[0]), float(theta_ddot[1]))
        tau, force, moment = self._newton_euler(base, theta, theta_dot, theta_ddot, self.gravity)
        M1, M2 = self.joint_inertias(theta)
        return ArmTerms(
            M1=M1, N1=M1 * theta_ddot[0] - tau[0],
            M2=M2, N2=M2 * theta_ddot[1] - tau[1],
            joint_torques=tau, interaction_force=np.array(force), interaction_moment=np.array(moment),
        )

    def joint_inertias(self, theta: Sequence[float]) -> tuple:
        """(M1, M2): diagonal of the arm's joint-space mass matrix, kg m^2 (:func:`joint_inertias_at`)."""
        return joint_inertias_at(float(theta[1]), self.parameters)


@kernel
def joint_inertias_at(theta2, arm):
    """(M1, M2): diagonal of the arm's joint-space mass matrix at joint-2 angle theta2, kg m^2.

    M1 = I1xx + m1 (L1/2)^2 + m2 L1^2 + link 2 about the joint-1 axis
    (depends on theta2); M2 = I2yy + m2 (L2/2)^2 (constant). ``arm``:
    ``NominalArm.parameters``. Squares are written as products: numba
    compiles ``x ** 2`` to ``x * x``, CPython calls ``pow`` (which is off by
    an ulp now and then), and the two must compute the same.
    """
    _, L1, L2, m1, m2, I1, I2 = arm
    c2 = math.cos(theta2)
    s2 = math.sin(theta2)
    # Link 2 about joint-1 axis (x1): its inertia about its center projected on x1,
    # plus m2 times the squared distance of its center from that axis.
    # In frame 1 the link-2 center is (-L2/2 s2, 0, -L1 - L2/2 c2) (link along -z2).
    i2_axis = I2[0] * c2 * c2 + I2[2] * s2 * s2
    distance = L1 + 0.5 * L2 * c2  # to x1 (y = 0)
    M1 = I1[0] + m1 * ((0.5 * L1) * (0.5 * L1)) + i2_axis + m2 * (distance * distance)
    M2 = I2[1] + m2 * ((0.5 * L2) * (0.5 * L2))
    return M1, M2


@kernel
def newton_euler(R, angular_velocity, angular_acceleration, linear_acceleration, theta, theta_dot,
                 theta_ddot, gravity, arm):
    """Joint torques and the wrench on the base for the given motion (world-frame recursion).

    Floats and tuples of floats only (a numba kernel: the controller runs it
    twice a step). ``R``: body-to-world rotation as three row tuples;
    ``angular_velocity``, ``angular_acceleration``: the base's, body frame;
    ``linear_acceleration``: the body center's, world frame; ``theta*``: the
    two joints'; ``arm``: ``NominalArm.parameters``. Returns
    ``((tau1, tau2), F_mq, M_mq)``: F_mq in the world frame, M_mq in the body
    frame about the body center.
    """
    L0, L1, L2, m1, m2, I1d, I2d = arm
    w0 = _mv(R, angular_velocity)
    a0 = _mv(R, angular_acceleration)
    acc0 = linear_acceleration
    R1 = _mm(R, _rx(theta[0]))
    R2 = _mm(R1, _ry(theta[1]))
    e1 = (R1[0][0], R1[1][0], R1[2][0])  # joint-1 axis x1, world
    e2 = (R1[0][1], R1[1][1], R1[2][1])  # joint-2 axis y1, world

    # Outward: velocities and accelerations.
    r_j1 = _scale(-L0, (R[0][2], R[1][2], R[2][2]))  # body center -> joint 1
    acc_j1 = _add3(acc0, _cross(a0, r_j1), _cross(w0, _cross(w0, r_j1)))
    w1 = _add2(w0, _scale(theta_dot[0], e1))
    a1 = _add3(a0, _scale(theta_ddot[0], e1), _cross(w0, _scale(theta_dot[0], e1)))
    rho1 = _scale(-0.5 * L1, (R1[0][2], R1[1][2], R1[2][2]))  # joint 1 -> link-1 center
    r12 = _scale(2.0, rho1)  # joint 1 -> joint 2
    acc_c1 = _add3(acc_j1, _cross(a1, rho1), _cross(w1, _cross(w1, rho1)))
    acc_j2 = _add3(acc_j1, _cross(a1, r12), _cross(w1, _cross(w1, r12)))
    w2 = _add2(w1, _scale(theta_dot[1], e2))
    a2 = _add3(a1, _scale(theta_ddot[1], e2), _cross(w1, _scale(theta_dot[1], e2)))
    rho2 = _scale(-0.5 * L2, (R2[0][2], R2[1][2], R2[2][2]))  # joint 2 -> link-2 center
    acc_c2 = _add3(acc_j2, _cross(a2, rho2), _cross(w2, _cross(w2, rho2)))

    # Inward: force, and moment about the joint, that the inner body exerts on each link.
    # f = m (a - g_vec) with g_vec = (0, 0, -g).
    f2 = (m2 * acc_c2[0], m2 * acc_c2[1], m2 * (acc_c2[2] + gravity))
    n2 = _add2(_inertia_term(R2, I2d, w2, a2), _cross(rho2, f2))
    f1_own = (m1 * acc_c1[0], m1 * acc_c1[1], m1 * (acc_c1[2] + gravity))
    f1 = _add2(f1_own, f2)
    n1 = _add4(_inertia_term(R1, I1d, w1, a1), _cross(rho1, f1_own), n2, _cross(r12, f2))

    tau = (_dot(e1, n1), _dot(e2, n2))
    force_world = _scale(-1.0, f1)  # reaction on the body at joint 1
    moment_world = _add2(_scale(-1.0, n1), _cross(r_j1, force_world))  # about the body center
    return tau, force_world, _mtv(R, moment_world)  # moment in the body frame


# Float 3-vector and 3x3 helpers on tuples (kernels, called from newton_euler). The sums add
# left to right from 0.0, as the loop they replace did (the 0.0 only turns a -0.0 into 0.0).
def _mat(m):
    return tuple(tuple(float(v) for v in row) for row in m)


def _vec(v, size):
    return tuple(float(v[i]) for i in range(size))


@kernel
def _mv(m, v):
    """m v."""
    return (m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2])


@kernel
def _mtv(m, v):
    """m^T v."""
    return (m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
            m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
            m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2])


@kernel
def _mm(a, b):
    """a b, by rows: row i of a b is a[i] b = b^T a[i]."""
    return _mtv(b, a[0]), _mtv(b, a[1]), _mtv(b, a[2])


@kernel
def _rx(angle):
    c, s = math.cos(angle), math.sin(angle)
    return ((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c))


@kernel
def _ry(angle):
    c, s = math.cos(angle), math.sin(angle)
    return ((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))


@kernel
def _add2(a, b):
    return (0.0 + a[0] + b[0], 0.0 + a[1] + b[1], 0.0 + a[2] + b[2])


@kernel
def _add3(a, b, c):
    return (0.0 + a[0] + b[0] + c[0], 0.0 + a[1] + b[1] + c[1], 0.0 + a[2] + b[2] + c[2])


@kernel
def _add4(a, b, c, d):
    return (0.0 + a[0] + b[0] + c[0] + d[0], 0.0 + a[1] + b[1] + c[1] + d[1],
            0.0 + a[2] + b[2] + c[2] + d[2])


@kernel
def _scale(k, v):
    return (k * v[0], k * v[1], k * v[2])


@kernel
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@kernel
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@kernel
def _inertia_term(Rk, diag, w, a):
    """I_w a + w x (I_w w) with I_w = Rk diag(diag) Rk^T (world-frame inertia about the center)."""
    wl = _mtv(Rk, w)
    al = _mtv(Rk, a)
    hl = (diag[0] * wl[0], diag[1] * wl[1], diag[2] * wl[2])
    tl = _add2((diag[0] * al[0], diag[1] * al[1], diag[2] * al[2]), _cross(wl, hl))
    return _mv(Rk, tl)
