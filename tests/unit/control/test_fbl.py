"""FBL law (quadmanip_control/fbl.py): hover, signs, eqs. (15)-(16) and their derivatives, config errors."""

import copy
import math

import numpy as np
import pytest
import yaml

from quadmanip_common.config_files import config_file
from quadmanip_control.laws.fbl import (
    FBLConfigError, FBLController, FBLInputError, attitude_from_acceleration, fbl_gains_from_mapping,
    load_fbl_gains,
)
from quadmanip_control.interfaces import Measurement, Reference
from quadmanip_control.models.vehicle import load_nominal_vehicle

V = load_nominal_vehicle()
HOVER_SPEED = math.sqrt(V.hover_thrust / (4 * V.thrust_coefficient))  # rad/s


def measurement(position=(0, 0, 0), velocity=(0, 0, 0), euler=(0, 0, 0), rates=(0, 0, 0),
                joints=(0, 0), joint_rates=(0, 0)):
    return Measurement(t=0.0, position=position, velocity=velocity, euler=euler, euler_rates=rates,
                       body_rates=rates, joint_position=joints, joint_velocity=joint_rates)


def reference(position=(0,) * 6, velocity=(0,) * 6, acceleration=(0,) * 6):
    return Reference(position=position, velocity=velocity, acceleration=acceleration,
                     jerk=(0,) * 6, snap=(0,) * 6)


def with_channel(index, value):
    out = [0.0] * 6
    out[index] = value
    return tuple(out)


@pytest.fixture
def fbl():
    return FBLController.from_config()


def test_name_and_period(fbl):
    assert fbl.name == "fbl"
    assert fbl.period_s == 0.002


def test_zero_error_at_hover_gives_hover_thrust_and_no_moments(fbl):
    out = fbl.update(measurement(), reference())
    assert out.rotor_speeds == pytest.approx((HOVER_SPEED,) * 4, rel=1e-12)
    assert out.joint_torques == pytest.approx((0.0, 0.0), abs=1e-12)
    s = out.status
    assert s.requested_wrench == pytest.approx((V.hover_thrust, 0.0, 0.0, 0.0), abs=1e-12)
    assert s.achieved_wrench == pytest.approx(s.requested_wrench, abs=1e-9)
    assert not s.mixer_saturated and s.mixer_action == ""
    assert set(s.channels) == {"X", "Y", "Z", "phi", "theta", "psi", "theta1", "theta2"}
    assert all(c.error == 0.0 for c in s.channels.values())
    assert s.channels["Z"].output == pytest.approx(V.hover_thrust)


def test_below_the_setpoint_asks_more_thrust(fbl):
    out = fbl.update(measurement(position=(0, 0, -0.1)), reference())
    assert out.status.channels["Z"].error == pytest.approx(0.1)
    assert out.status.requested_wrench[0] > V.hover_thrust
    assert min(out.rotor_speeds) > HOVER_SPEED


def test_x_behind_reference_pitches_forward(fbl):
    # +X acceleration needs theta > 0 (R e_z has x component sin(theta) at psi = 0): Ta2 > 0, F3 > F1.
    out = fbl.update(measurement(), reference(position=with_channel(0, 0.1)))
    (phi_d, _, _), (theta_d, _, _) = fbl.attitude_reference
    assert theta_d > 0.0 and phi_d == pytest.approx(0.0, abs=1e-12)
    assert out.status.requested_wrench[2] > 0.0
    assert out.rotor_speeds[2] > out.rotor_speeds[0]


def test_y_behind_reference_rolls_negative(fbl):
    # +Y acceleration needs phi < 0 (eq. (15) at psi = 0): Ta1 < 0, F2 > F4.
    out = fbl.update(measurement(), reference(position=with_channel(1, 0.1)))
    (phi_d, _, _), (theta_d, _, _) = fbl.attitude_reference
    assert phi_d < 0.0 and theta_d == pytest.approx(0.0, abs=1e-12)
    assert out.status.requested_wrench[1] < 0.0
    assert out.rotor_speeds[1] > out.rotor_speeds[3]


def test_yaw_behind_reference_speeds_rotors_2_and_4(fbl):
    out = fbl.update(measurement(), reference(position=with_channel(3, 0.1)))
    assert out.status.requested_wrench[3] > 0.0
    assert out.rotor_speeds[1] > out.rotor_speeds[0] and out.rotor_speeds[3] > out.rotor_speeds[2]


def _nominal_response(out, joints=(0.0, 0.0), translation=None):
    """Accelerations of the nominal coupled model (level body at rest) under the law's output.

    Unknowns y = (a_world (3), omega_dot (3), theta_ddot (2)); the arm's wrench and joint
    torques are affine in y (Newton-Euler), so the body's Newton-Euler equations and the
    joint equations T_m = tau(y) are one linear system. With ``translation`` given, the
    body's acceleration is held at it (an external force does what the thrust cannot).
    """
    from quadmanip_control.models.nominal_arm import BaseMotion, NominalArm

    arm = NominalArm(V)

    def ne(y, gravity):
        tau, F, M = arm._newton_euler(BaseMotion(np.eye(3), np.zeros(3), y[3:6], y[0:3]),
                                      joints, (0.0, 0.0), y[6:8], gravity)
        return np.r_[F, M, tau]

    b = ne(np.zeros(8), V.gravity)
    A = np.column_stack([ne(np.eye(8)[i], 0.0) for i in range(8)])
    T, ta1, ta2, ta3 = out.status.achieved_wrench
    K = -A.copy()
    K[0:3, 0:3] += V.mass * np.eye(3)
    K[3:6, 3:6] += np.diag(V.inertia)
    K[6:8] = A[6:8]
    rhs = np.r_[b[0:3] + (0.0, 0.0, T - V.mass * V.gravity), b[3:6] + (ta1, ta2, ta3),
                np.asarray(out.joint_torques) - b[6:8]]
    if translation is not None:
        K[0:3] = np.eye(8)[0:3]
        rhs[0:3] = translation
    return np.linalg.solve(K, rhs)


@pytest.mark.parametrize("errors", [(0.01, 0.0), (0.0, 0.01), (0.1, -0.1)])
def test_law_inverts_the_nominal_model_joint_and_attitude_loops(fbl, errors):
    # The joint torques need not have the sign of the joint errors: the attitude loops are
    # told at the same time to roll/pitch against the arm's reaction, and the joint must
    # follow the body. What the law guarantees is the accelerations, on the nominal model,
    # given the translation it assumes (a_d; the thrust cannot give a horizontal a_d at once).
    out = fbl.update(measurement(), reference(position=(0, 0, 0, 0) + errors))
    ch = out.status.channels
    y = _nominal_response(out, translation=(ch["X"].output, ch["Y"].output, 0.0))
    gains = fbl.gains
    v = [g.kp * e + g.ki * e * fbl.period_s for g, e in zip((gains.theta1, gains.theta2), errors)]
    np.testing.assert_allclose(y[6:8], v, rtol=1e-9, atol=1e-12)
    (phi_d, _, _), (theta_d, _, _) = fbl.attitude_reference
    v_att = [g.kp * e + g.ki * e * fbl.period_s for g, e in ((gains.phi, phi_d), (gains.theta, theta_d))]
    np.testing.assert_allclose(y[3:5], v_att, rtol=1e-9, atol=1e-12)
    # Free (thrust only): the joints still accelerate towards their references.
    free = _nominal_response(out)
    for e, acc in zip(errors, free[6:8]):
        assert acc * e > 0.0 or (e == 0.0 and abs(acc) < 1e-9)


def test_law_linearizes_the_nominal_model_altitude(fbl):
    out = fbl.update(measurement(position=(0, 0, -0.1)), reference())
    z = fbl.gains.Z
    assert _nominal_response(out)[2] == pytest.approx(z.kp * 0.1 + z.ki * 0.1 * fbl.period_s, rel=1e-9)


def test_holding_the_arm_sideways_cancels_its_weight_and_moment(fbl):
    # theta1 = pi/2 held exactly: joint 1 carries both links' weight, and the roll
    # moment the arm puts on the body, -tau1 about x, is cancelled by Ta1 = +tau1.
    L1, L2 = V.link_lengths
    m1, m2 = V.link_masses
    tau1 = V.gravity * (m1 * L1 / 2 + m2 * (L1 + L2 / 2))
    out = fbl.update(measurement(joints=(math.pi / 2, 0.0)), reference(position=(0, 0, 0, 0, math.pi / 2, 0)))
    assert out.joint_torques == pytest.approx((tau1, 0.0), abs=1e-12)
    assert out.status.requested_wrench == pytest.approx((V.hover_thrust, tau1, 0.0, 0.0), abs=1e-12)


def test_feedforward_acceleration_tilts_without_error(fbl):
    # Desired X acceleration 1 m/s^2 with zero error: tan(theta_d) = A_x / A_z, A from (4)-(6)
    # with the arm's nominal reaction: both scale with (m + m1 + m2) / m, so the ratio is 1/g.
    fbl.update(measurement(), reference(acceleration=with_channel(0, 1.0)))
    (_, _, _), (theta_d, _, _) = fbl.attitude_reference
    assert theta_d == pytest.approx(math.atan(1.0 / V.gravity), rel=1e-9)


def test_reset_forgets_the_integrators(fbl):
    fresh = fbl.update(measurement(), reference())
    for _ in range(200):
        fbl.update(measurement(position=(0, 0, -0.1), joints=(0.1, -0.1)), reference())
    loaded = fbl.update(measurement(), reference())
    assert loaded.status.requested_wrench[0] > fresh.status.requested_wrench[0] + 0.1  # Z integral
    fbl.reset()
    again = fbl.update(measurement(), reference())
    assert again.rotor_speeds == pytest.approx(fresh.rotor_speeds, rel=1e-12)
    assert again.joint_torques == pytest.approx(fresh.joint_torques, abs=1e-12)


def test_integral_share_is_clamped_to_its_authority():
    gains = load_fbl_gains()
    fbl = FBLController(V, gains)
    for _ in range(500):  # 1 s of a 1 m error: unclamped, the integral's share would be ~77 N
        out = fbl.update(measurement(position=(0, 0, -1.0)), reference())
    z = gains.Z
    # (m + m1 + m2)(g + kp e) + the clamped integral share (output units: N), cos(phi) cos(theta) = 1
    expected = V.total_mass * (V.gravity + z.kp * 1.0) + z.integral_limit
    assert out.status.requested_wrench[0] == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("psi", [0.0, 0.7])
def test_nonholonomic_constraints_invert_the_thrust_direction(psi):
    # Build A = |A| R(phi, theta, psi) e_z and recover phi, theta with (15)-(16).
    phi, theta = 0.3, -0.2
    R = np.array([[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1]]) @ \
        np.array([[math.cos(theta), 0, math.sin(theta)], [0, 1, 0], [-math.sin(theta), 0, math.cos(theta)]]) @ \
        np.array([[1, 0, 0], [0, math.cos(phi), -math.sin(phi)], [0, math.sin(phi), math.cos(phi)]])
    A = 11.0 * R[:, 2]
    (p, _, _), (t, _, _) = attitude_from_acceleration(A, (0, 0, 0), (0, 0, 0), psi, 0.0, 0.0)
    assert (p, t) == pytest.approx((phi, theta), abs=1e-12)


def test_attitude_derivatives_match_numerical_differentiation():
    def A(t):
        return np.array([1.5 * math.sin(t), -2.0 * math.cos(0.7 * t), 9.81 + 0.5 * math.sin(1.3 * t)])

    def Ad(t):
        return np.array([1.5 * math.cos(t), 1.4 * math.sin(0.7 * t), 0.65 * math.cos(1.3 * t)])

    def Add(t):
        return np.array([-1.5 * math.sin(t), 0.98 * math.cos(0.7 * t), -0.845 * math.sin(1.3 * t)])

    def psi(t):
        return 0.4 * math.sin(0.9 * t), 0.36 * math.cos(0.9 * t), -0.324 * math.sin(0.9 * t)

    def angles(t):
        (p, _, _), (th, _, _) = attitude_from_acceleration(A(t), Ad(t), Add(t), *psi(t))
        return np.array([p, th])

    h = 1e-4
    for t in (0.3, 2.1):
        (p, pd, pdd), (th, thd, thdd) = attitude_from_acceleration(A(t), Ad(t), Add(t), *psi(t))
        first = (angles(t + h) - angles(t - h)) / (2 * h)
        second = (angles(t + h) - 2 * angles(t) + angles(t - h)) / h ** 2
        assert (pd, thd) == pytest.approx(tuple(first), abs=1e-7)
        assert (pdd, thdd) == pytest.approx(tuple(second), abs=1e-5)


def test_every_pid_loop_in_the_shipped_gains_is_hurwitz():
    gains = load_fbl_gains()
    for name in ("Z", "phi", "theta", "psi", "theta1", "theta2"):
        g = getattr(gains, name)
        assert np.all(np.roots([1.0, g.kd, g.kp, g.ki]).real < 0), name
    for name in ("X", "Y"):
        g = getattr(gains, name)
        assert np.all(np.roots([1.0, g.kd, g.kp]).real < 0), name


def _shipped():
    with open(config_file("quadmanip_control", "fbl.yaml"), encoding="utf-8") as stream:
        return yaml.safe_load(stream)


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["gains"].pop("theta2"), "missing loop(s) ['theta2']"),
    (lambda d: d["gains"].__setitem__("W", {"kp": 1.0, "kd": 1.0}), "unknown loop(s) ['W']"),
    (lambda d: d["gains"]["Z"].__setitem__("kp", -1.0), "gains.Z.kp: must be > 0"),
    (lambda d: d["gains"]["phi"].__setitem__("ki", -3.0), "gains.phi.ki: must be >= 0"),
    (lambda d: d["gains"]["X"].__setitem__("ki", 1.0), "gains.X: unknown key(s) ['ki']"),
    (lambda d: d["gains"]["psi"].pop("integral_limit"), "gains.psi: missing key(s) ['integral_limit']"),
    (lambda d: d["gains"]["theta1"].__setitem__("kd", "fast"), "gains.theta1.kd: expected a number"),
    (lambda d: d.__setitem__("max_tilt", 2.0), "max_tilt: must be < pi/2"),
    (lambda d: d.pop("min_vertical_accel"), "missing key 'min_vertical_accel'"),
    (lambda d: d.__setitem__("extra", 1), "unknown key(s) ['extra']"),
])
def test_bad_gain_files_name_the_key(edit, message):
    data = copy.deepcopy(_shipped())
    edit(data)
    with pytest.raises(FBLConfigError) as error:
        fbl_gains_from_mapping(data, source="fbl.yaml")
    assert message in str(error.value)
    assert isinstance(error.value, ValueError)


def test_missing_gain_file_is_reported(tmp_path):
    with pytest.raises(FBLConfigError, match="cannot read"):
        load_fbl_gains(str(tmp_path / "none.yaml"))


def test_non_finite_measurement_names_the_field(fbl):
    with pytest.raises(FBLInputError, match="measurement.euler: must be finite"):
        fbl.update(measurement(euler=(0.0, float("nan"), 0.0)), reference())
    with pytest.raises(FBLInputError, match="reference.position: expected 6 numbers"):
        fbl.update(measurement(), Reference((0,) * 5, (0,) * 6, (0,) * 6, (0,) * 6, (0,) * 6))
