"""Rigid multibody dynamics of the quadrotor, its 2-link arm and the payload.

The truth model of the bench (DESIGN.md, "The plant"): three rigid bodies

* body 0, the quadrotor with the fixed massless base link L0 (centre of mass
  at the body centre, inertia ``params.inertia``);
* link 1 on joint 1 at body point (0, 0, -L0), axis body x, hanging along -z1;
* link 2 on joint 2 at the end of link 1, axis y1, hanging along -z2, with the
  payload (if any) rigidly added to it.

Generalised coordinates ``q = (X, Y, Z, phi, theta, psi, theta1, theta2)``:
body-centre position (world, Z up), ZYX Euler angles (R = Rz(psi) Ry(theta)
Rx(phi)), joint angles. No small-angle approximation, no Euler-rate = body-
rate shortcut: the equations are exact in q up to the Euler-angle
singularity at theta = +-pi/2, which the model shares with its coordinates.

Method (Kane / Jacobian form). Every body's centre-of-mass velocity and angular
velocity, expressed in body-0 axes, is linear in the "body speeds"
``u = T(q) qd = (R^T Xdot, E(phi, theta) eul_dot, theta1_dot, theta2_dot)``
with body-frame partial velocities that depend on (theta1, theta2) only. So

    M(q) = T^T M_u T,   M_u = sum_i m_i Jv_i^T Jv_i + Jw_i^T I_i Jw_i,
    h(q, qd) = T^T h_u, h_u = sum_i Jv_i^T m_i (a0_i + g R^T e_z)
                              + Jw_i^T (I_i alpha0_i + w_i x I_i w_i),

where a0_i and alpha0_i are the body accelerations with qdd = 0 (velocity
products, including Edot eul_dot). The equations of motion M qdd = Q - h are
solved as M_u (T qdd) = Q_u - h_u, which is the same system premultiplied by
T^-T and keeps the solve well conditioned at every attitude.

Generalised forces Q_u: thrust (0, 0, T) at the body centre, eq. (10); body
moments Ta1, Ta2, Ta3, eqs. (11)-(13), plus the rotor gyroscopic moment
-w x (Ir Omega_bar e_z), eq. (14) (small-angle limit: -Ir theta_dot Omega_bar
about x and +Ir phi_dot Omega_bar about y, the terms of eqs. (7)-(8)); joint
torques T_m1, T_m2 on theta1, theta2. A joint torque acts between two bodies,
so its reaction on the quadrotor is contained in these equations: it appears
in ``interaction_wrench`` as part of M_mq.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np
from scipy.linalg.lapack import dposv

from quadmanip_sim.params import PlantParams
from quadmanip_sim.payload import Payload, composite_link2


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _matvec(m, v):
    return (m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2])


def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _add3(a, b, c):
    return (a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2])


def _scaled(s, v):
    return (s * v[0], s * v[1], s * v[2])


def _rotate_inertia(rot, inertia):
    """rot @ inertia @ rot^T for a symmetric 3x3 (nested tuples of floats, unrolled for speed)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rot
    (i00, i01, i02), (_, i11, i12), (_, _, i22) = inertia
    p00, p01, p02 = r00 * i00 + r01 * i01 + r02 * i02, r00 * i01 + r01 * i11 + r02 * i12, r00 * i02 + r01 * i12 + r02 * i22
    p10, p11, p12 = r10 * i00 + r11 * i01 + r12 * i02, r10 * i01 + r11 * i11 + r12 * i12, r10 * i02 + r11 * i12 + r12 * i22
    p20, p21, p22 = r20 * i00 + r21 * i01 + r22 * i02, r20 * i01 + r21 * i11 + r22 * i12, r20 * i02 + r21 * i12 + r22 * i22
    a00 = p00 * r00 + p01 * r01 + p02 * r02
    a01 = p00 * r10 + p01 * r11 + p02 * r12
    a02 = p00 * r20 + p01 * r21 + p02 * r22
    a11 = p10 * r10 + p11 * r11 + p12 * r12
    a12 = p10 * r20 + p11 * r21 + p12 * r22
    a22 = p20 * r20 + p21 * r21 + p22 * r22
    return ((a00, a01, a02), (a01, a11, a12), (a02, a12, a22))


def rotation_matrix(phi: float, theta: float, psi: float) -> Tuple[tuple, tuple, tuple]:
    """Body-to-world rotation R = Rz(psi) Ry(theta) Rx(phi) (ZYX Euler angles)."""
    cf, sf, ct, st, cp, sp = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), \
        math.cos(psi), math.sin(psi)
    return ((cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf),
            (sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf),
            (-st, ct * sf, ct * cf))


def body_rates(euler: Sequence[float], euler_rates: Sequence[float]) -> Tuple[float, float, float]:
    """Body angular velocity (p, q, r) from ZYX Euler angles and their rates (ARCHITECTURE.md)."""
    phi, theta = euler[0], euler[1]
    fd, td, pd = euler_rates
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    return (fd - pd * st, td * cf + pd * ct * sf, -td * sf + pd * ct * cf)


def rotor_wrench(params: PlantParams, rotor_speeds: Sequence[float]) -> Tuple[float, float, float, float, float]:
    """(T, Ta1, Ta2, Ta3, Omega_bar) from the four rotor speeds, eqs. (10)-(14)."""
    o1, o2, o3, o4 = rotor_speeds
    b, d, kd = params.thrust_coefficient, params.arm_length, params.drag_coefficient
    f1, f2, f3, f4 = b * o1 * o1, b * o2 * o2, b * o3 * o3, b * o4 * o4
    return (f1 + f2 + f3 + f4,  # (10)
            d * (f4 - f2),  # (11)
            d * (f3 - f1),  # (12)
            kd * (-o1 * o1 + o2 * o2 - o3 * o3 + o4 * o4),  # (13)
            o1 - o2 + o3 - o4)  # (14)


class _Bodies:
    """Kinematic terms of one (q, qd), in body-0 axes, shared by every quantity."""

    __slots__ = ("R", "E", "w", "c_theta", "bodies")
    # bodies: list of (m, r, I_B, f, tau, Omega, cols); cols = ((s_ij, a_j) or None for j = 0, 1)
    # f = m (a0 + g R^T e_z) and tau = I_B alpha0 + Omega x I_B Omega.


class QuadManipulatorDynamics:
    """M(q) qdd + h(q, qd) = Q(q, qd, rotor_speeds, joint_torques) of the full plant."""

    def __init__(self, params: PlantParams, payload: Optional[Payload] = None) -> None:
        self.params = params
        self._m0 = params.mass
        self._i0 = params.inertia
        self._m1 = params.link_masses[0]
        i1 = params.link_inertia(0)
        self._i1 = (float(i1[0, 0]), float(i1[2, 2]))  # transverse, axial
        self._l0 = params.base_link_length
        self._l1 = params.link_lengths[0]
        self._g = params.gravity
        self._ir = params.rotor_inertia
        self.set_payload(payload)

    # --- payload -----------------------------------------------------------------
    def set_payload(self, payload: Optional[Payload]) -> None:
        """Hold ``payload`` rigidly in the gripper (None: empty): link 2 becomes the composite body."""
        self.payload = payload
        mass, com, inertia = composite_link2(self.params, payload)
        self._m2 = mass
        self._c2 = tuple(float(c) for c in com)
        self._i2 = tuple(tuple(float(x) for x in row) for row in inertia)

    @property
    def total_mass(self) -> float:
        """Quadrotor, links and payload, kg."""
        return self._m0 + self._m1 + self._m2

    # --- kinematics --------------------------------------------------------------
    def _bodies(self, q: Sequence[float], qd: Sequence[float]) -> _Bodies:
        _, _, _, phi, theta, psi, t1, t2 = q
        _, _, _, fd, td, pd, t1d, t2d = qd
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
        cp, sp = math.cos(psi), math.sin(psi)
        c1, s1, c2, s2 = math.cos(t1), math.sin(t1), math.cos(t2), math.sin(t2)
        out = _Bodies()
        out.c_theta = ct
        out.R = ((cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf),
                 (sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf),
                 (-st, ct * sf, ct * cf))
        out.E = ((1.0, 0.0, -st), (0.0, cf, ct * sf), (0.0, -sf, ct * cf))
        w = (fd - pd * st, td * cf + pd * ct * sf, -td * sf + pd * ct * cf)
        out.w = w
        # Edot eul_dot: the part of the body angular acceleration with qdd = 0.
        e0 = (-ct * td * pd,
              -sf * fd * td + (-st * sf * td + ct * cf * fd) * pd,
              -cf * fd * td + (-st * cf * td - ct * sf * fd) * pd)
        g = self._g
        g_b = (-g * st, g * ct * sf, g * ct * cf)  # g R^T e_z: gravity moved to the left-hand side

        # Body 0: centre of mass at the body centre.
        i0 = self._i0
        m0 = self._m0
        tau0 = _add(_matvec(i0, e0), _cross(w, _matvec(i0, w)))
        body0 = (m0, (0.0, 0.0, 0.0), i0, _scaled(m0, g_b), tau0, w, (None, None))

        # Link 1: rod centre at o1 + Q1 (0, 0, -L1/2), Q1 = Rx(theta1).
        ex = (1.0, 0.0, 0.0)
        h1 = 0.5 * self._l1
        d1 = (0.0, h1 * s1, -h1 * c1)  # r1 - o1
        r1 = (0.0, d1[1], -self._l0 + d1[2])
        s11 = (0.0, -d1[2], d1[1])  # ex x d1
        r1dot = _scaled(t1d, s11)
        r1dd0 = (0.0, -t1d * r1dot[2], t1d * r1dot[1])  # t1d ex x r1dot
        # a0 = e0 x r + w x (w x r) + 2 w x rdot + rdd0, with the two w x terms merged.
        wr1 = _cross(w, r1)
        a10 = _add3(_cross(e0, r1), _cross(w, (wr1[0] + 2.0 * r1dot[0], wr1[1] + 2.0 * r1dot[1],
                                               wr1[2] + 2.0 * r1dot[2])), r1dd0)
        om1r = (t1d, 0.0, 0.0)
        om1 = (w[0] + t1d, w[1], w[2])
        alpha10 = _add(e0, _cross(w, om1r))
        ia, ic = self._i1
        i1b = ((ia, 0.0, 0.0),
               (0.0, ia * c1 * c1 + ic * s1 * s1, (ia - ic) * c1 * s1),
               (0.0, (ia - ic) * c1 * s1, ia * s1 * s1 + ic * c1 * c1))
        m1 = self._m1
        tau1 = _add(_matvec(i1b, alpha10), _cross(om1, _matvec(i1b, om1)))
        body1 = (m1, r1, i1b, _scaled(m1, _add(a10, g_b)), tau1, om1, ((s11, ex), None))

        # Link 2 (+ payload): centre at o2 + Q2 c2, Q2 = Rx(theta1) Ry(theta2).
        l1 = self._l1
        e1 = (0.0, l1 * s1, -l1 * c1)  # o2 - o1
        q2 = ((c2, 0.0, s2), (s1 * s2, c1, -s1 * c2), (-c1 * s2, s1, c1 * c2))
        d2 = _matvec(q2, self._c2)  # r2 - o2
        r2 = (d2[0], e1[1] + d2[1], -self._l0 + e1[2] + d2[2])
        a2 = (0.0, c1, s1)  # joint-2 axis y1 in body axes
        s21 = (0.0, -(e1[2] + d2[2]), e1[1] + d2[1])  # ex x (r2 - o1)
        s22 = _cross(a2, d2)
        r2dot = _add(_scaled(t1d, s21), _scaled(t2d, s22))
        om2r = (t1d, t2d * c1, t2d * s1)
        om2rdot0 = (0.0, -t1d * t2d * s1, t1d * t2d * c1)  # t1d t2d (ex x a2)
        t1d2 = t1d * t1d
        r2dd0 = _add3((0.0, -t1d2 * e1[1], -t1d2 * e1[2]),  # om1r x (om1r x e1), om1r = t1d ex
                      _cross(om2rdot0, d2), _cross(om2r, _cross(om2r, d2)))
        wr2 = _cross(w, r2)
        a20 = _add3(_cross(e0, r2), _cross(w, (wr2[0] + 2.0 * r2dot[0], wr2[1] + 2.0 * r2dot[1],
                                               wr2[2] + 2.0 * r2dot[2])), r2dd0)
        om2 = (w[0] + om2r[0], w[1] + om2r[1], w[2] + om2r[2])
        alpha20 = _add3(e0, _cross(w, om2r), om2rdot0)
        i2b = _rotate_inertia(q2, self._i2)
        m2 = self._m2
        tau2 = _add(_matvec(i2b, alpha20), _cross(om2, _matvec(i2b, om2)))
        body2 = (m2, r2, i2b, _scaled(m2, _add(a20, g_b)), tau2, om2, ((s21, ex), (s22, a2)))

        out.bodies = (body0, body1, body2)
        return out

    def _mass_matrix_u(self, k: _Bodies) -> np.ndarray:
        """M_u: the mass matrix for the body speeds u (depends on theta1, theta2 and the payload).

        Blocks: total mass; first moment m c (c the system centre of mass in body
        axes); composite inertia about the body centre; joint columns.
        Plain-float arithmetic: a few numpy calls on 3-vectors would cost more.
        """
        mt = 0.0
        mcx = mcy = mcz = 0.0
        ixx = ixy = ixz = iyy = iyz = izz = 0.0
        lin = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]  # sum m s_ij (joint j, linear rows)
        ang = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]  # sum m r x s_ij + I a_j (angular rows)
        jj = [[0.0, 0.0], [0.0, 0.0]]
        for m, r, i_b, _, _, _, joints in k.bodies:
            rx, ry, rz = r
            mt += m
            mcx += m * rx
            mcy += m * ry
            mcz += m * rz
            ixx += i_b[0][0] + m * (ry * ry + rz * rz)  # parallel-axis theorem to the body centre
            iyy += i_b[1][1] + m * (rx * rx + rz * rz)
            izz += i_b[2][2] + m * (rx * rx + ry * ry)
            ixy += i_b[0][1] - m * rx * ry
            ixz += i_b[0][2] - m * rx * rz
            iyz += i_b[1][2] - m * ry * rz
            for j in (0, 1):
                col = joints[j]
                if col is None:
                    continue
                s, axis = col
                ms = (m * s[0], m * s[1], m * s[2])
                rs = _cross(r, ms)
                ia = _matvec(i_b, axis)
                lj, aj = lin[j], ang[j]
                for c in (0, 1, 2):
                    lj[c] += ms[c]
                    aj[c] += rs[c] + ia[c]
                for kk in (0, 1):
                    other = joints[kk]
                    if other is not None:
                        jj[j][kk] += _dot(ms, other[0]) + _dot(ia, other[1])
        l0, l1 = lin
        a0, a1 = ang
        return np.array([
            [mt, 0.0, 0.0, 0.0, mcz, -mcy, l0[0], l1[0]],
            [0.0, mt, 0.0, -mcz, 0.0, mcx, l0[1], l1[1]],
            [0.0, 0.0, mt, mcy, -mcx, 0.0, l0[2], l1[2]],
            [0.0, -mcz, mcy, ixx, ixy, ixz, a0[0], a1[0]],
            [mcz, 0.0, -mcx, ixy, iyy, iyz, a0[1], a1[1]],
            [-mcy, mcx, 0.0, ixz, iyz, izz, a0[2], a1[2]],
            [l0[0], l0[1], l0[2], a0[0], a0[1], a0[2], jj[0][0], jj[0][1]],
            [l1[0], l1[1], l1[2], a1[0], a1[1], a1[2], jj[1][0], jj[1][1]]])

    @staticmethod
    def _bias_u(k: _Bodies) -> np.ndarray:
        h = [0.0] * 8
        for _, r, _, f, tau, _, joints in k.bodies:
            rf = _cross(r, f)
            for a in range(3):
                h[a] += f[a]
                h[3 + a] += rf[a] + tau[a]
            for j, col in enumerate(joints):
                if col is not None:
                    h[6 + j] += _dot(col[0], f) + _dot(col[1], tau)
        return np.array(h)

    @staticmethod
    def _speed_map(k: _Bodies) -> np.ndarray:
        """T(q): u = T qd, block-diag(R^T, E, 1, 1)."""
        t = np.eye(8)
        t[0:3, 0:3] = np.array(k.R).T
        t[3:6, 3:6] = k.E
        return t

    # --- public model --------------------------------------------------------------
    def mass_matrix(self, q: Sequence[float]) -> np.ndarray:
        """M(q) (8, 8) for qd = (Xdot, Ydot, Zdot, phi_dot, theta_dot, psi_dot, theta1_dot, theta2_dot)."""
        k = self._bodies(q, np.zeros(8))
        t = self._speed_map(k)
        return t.T @ self._mass_matrix_u(k) @ t

    def bias(self, q: Sequence[float], qd: Sequence[float]) -> np.ndarray:
        """h(q, qd) (8,): Coriolis, centrifugal, gyroscopic and gravity terms (M qdd + h = Q)."""
        k = self._bodies(q, qd)
        return self._speed_map(k).T @ self._bias_u(k)

    def generalized_forces(self, q: Sequence[float], qd: Sequence[float], rotor_speeds: Sequence[float],
                           joint_torques: Sequence[float]) -> np.ndarray:
        """Q (8,) of the rotor and joint inputs."""
        k = self._bodies(q, qd)
        return self._speed_map(k).T @ self._forces_u(k, rotor_speeds, joint_torques)

    def _forces_u(self, k: _Bodies, rotor_speeds, joint_torques) -> np.ndarray:
        thrust, ta1, ta2, ta3, omega_bar = rotor_wrench(self.params, rotor_speeds)
        h_r = self._ir * omega_bar  # rotors' angular momentum along +z_body, kg m^2/s
        w = k.w
        # -w x (0, 0, h_r) = (-w_y h_r, w_x h_r, 0): rotor gyroscopic moment on the body.
        return np.array([0.0, 0.0, thrust, ta1 - w[1] * h_r, ta2 + w[0] * h_r, ta3,
                         joint_torques[0], joint_torques[1]])

    def accelerations(self, q: Sequence[float], qd: Sequence[float], rotor_speeds: Sequence[float],
                      joint_torques: Sequence[float]) -> np.ndarray:
        """qdd (8,) from M qdd = Q - h."""
        q = q.tolist() if isinstance(q, np.ndarray) else [float(x) for x in q]
        qd = qd.tolist() if isinstance(qd, np.ndarray) else [float(x) for x in qd]
        k = self._bodies(q, qd)
        # M_u is symmetric positive definite (a sum of body inertias): Cholesky solve.
        _, y, info = dposv(self._mass_matrix_u(k), self._forces_u(k, rotor_speeds, joint_torques)
                           - self._bias_u(k))
        if info != 0:
            raise ArithmeticError(f"mass matrix not positive definite at q={q} (LAPACK dposv info={info})")
        return self._qdd_from_y(k, q[3], y)

    @staticmethod
    def _qdd_from_y(k: _Bodies, phi: float, y: np.ndarray) -> np.ndarray:
        """Invert y = T qdd: Xdd = R y_lin, eul_dd = E^-1 y_ang."""
        r = k.R
        yl0, yl1, yl2, ya0, ya1, ya2, yj0, yj1 = y.tolist()
        cf, sf = math.cos(phi), math.sin(phi)
        ct = k.c_theta
        st = -r[2][0]
        return np.array([
            r[0][0] * yl0 + r[0][1] * yl1 + r[0][2] * yl2,
            r[1][0] * yl0 + r[1][1] * yl1 + r[1][2] * yl2,
            r[2][0] * yl0 + r[2][1] * yl1 + r[2][2] * yl2,
            ya0 + (sf * ya1 + cf * ya2) * st / ct,
            cf * ya1 - sf * ya2,
            (sf * ya1 + cf * ya2) / ct,
            yj0, yj1])

    def interaction_wrench(self, q: Sequence[float], qd: Sequence[float],
                           qdd: Sequence[float]) -> Tuple[np.ndarray, np.ndarray]:
        """(F_mq world (3,) N, M_mq body axes (3,) N m about the body centre): the arm's action on the quadrotor.

        Newton-Euler on the arm bodies (links and payload): the quadrotor (through
        the rigid base link L0 and joint 1, motor torque included) supplies
        sum_i m_i (a_i + g e_z) and the matching moment; the arm returns the
        opposite. These are the paper's F_mq^I and M_mq^B of eqs. (4)-(9).
        """
        k = self._bodies([float(x) for x in q], [float(x) for x in qd])
        y = self._speed_map(k) @ np.asarray(qdd, dtype=float)
        y_lin, y_ang, jdd = tuple(y[0:3]), tuple(y[3:6]), (float(y[6]), float(y[7]))
        force = [0.0, 0.0, 0.0]
        moment = [0.0, 0.0, 0.0]
        for m, r, i_b, f, tau, _, joints in k.bodies[1:]:
            lin = _add(y_lin, _cross(y_ang, r))
            ang = y_ang
            for j, col in enumerate(joints):
                if col is not None:
                    lin = _add(lin, _scaled(jdd[j], col[0]))
                    ang = _add(ang, _scaled(jdd[j], col[1]))
            f_total = _add(_scaled(m, lin), f)  # m (a + g e_z), body axes
            tau_total = _add(_matvec(i_b, ang), tau)  # I alpha + Omega x I Omega
            rf = _cross(r, f_total)
            for a in range(3):
                force[a] -= f_total[a]
                moment[a] -= rf[a] + tau_total[a]
        return np.array(k.R) @ np.array(force), np.array(moment)

    # --- energies and momenta (for tests and diagnostics) ---------------------------------
    def _speeds(self, k: _Bodies, qd: Sequence[float]) -> np.ndarray:
        return self._speed_map(k) @ np.asarray(qd, dtype=float)

    def kinetic_energy(self, q: Sequence[float], qd: Sequence[float]) -> float:
        """0.5 qd^T M(q) qd, J (rigid bodies; the rotors' spin energy is not part of the model)."""
        k = self._bodies(q, qd)
        u = self._speeds(k, qd)
        return 0.5 * float(u @ self._mass_matrix_u(k) @ u)

    def potential_energy(self, q: Sequence[float]) -> float:
        """Gravity potential sum_i m_i g z_i (zero at Z = 0), J."""
        return self._g * self.total_mass * float(self.center_of_mass(q)[2])

    def center_of_mass(self, q: Sequence[float]) -> np.ndarray:
        """System centre of mass, world frame, m."""
        k = self._bodies(q, np.zeros(8))
        mc = np.zeros(3)
        for m, r, *_ in k.bodies:
            mc += m * np.array(r)
        return np.asarray(q[0:3], dtype=float) + np.array(k.R) @ mc / self.total_mass

    def linear_momentum(self, q: Sequence[float], qd: Sequence[float]) -> np.ndarray:
        """Total linear momentum, world frame, kg m/s."""
        k = self._bodies(q, qd)
        return np.array(k.R) @ (self._mass_matrix_u(k)[0:3] @ self._speeds(k, qd))

    def angular_momentum(self, q: Sequence[float], qd: Sequence[float]) -> np.ndarray:
        """Angular momentum of the rigid bodies about the system centre of mass, world frame, kg m^2/s.

        The rotors' spin momentum Ir Omega_bar z_body is not included (zero with rotors at rest).
        """
        k = self._bodies(q, qd)
        m_u = self._mass_matrix_u(k)
        u = self._speeds(k, qd)
        p_b = m_u[0:3] @ u
        h_o = m_u[3:6] @ u  # about the body centre, body axes
        c = np.zeros(3)
        for m, r, *_ in k.bodies:
            c += m * np.array(r)
        c /= self.total_mass
        return np.array(k.R) @ (h_o - np.cross(c, p_b))

    def body_positions(self, q: Sequence[float]) -> dict:
        """World positions (m) of the body centre, joint 1, joint 2 and the gripper."""
        _, _, _, phi, theta, psi, t1, t2 = q
        r = np.array(rotation_matrix(phi, theta, psi))
        c1, s1, c2, s2 = math.cos(t1), math.sin(t1), math.cos(t2), math.sin(t2)
        p = np.asarray(q[0:3], dtype=float)
        o1 = np.array([0.0, 0.0, -self._l0])
        o2 = o1 + np.array([0.0, self._l1 * s1, -self._l1 * c1])
        z2 = np.array([s2, -s1 * c2, c1 * c2])  # Q2 e_z
        grip = o2 - self.params.link_lengths[1] * z2
        return {"body": p, "joint1": p + r @ o1, "joint2": p + r @ o2, "gripper": p + r @ grip}
