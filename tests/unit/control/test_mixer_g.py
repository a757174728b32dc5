"""Control mixer: G of eqs. (10)-(13), its inverse and the declared saturation strategy."""

import numpy as np
import pytest

from quadmanip_control.models.mixer import Mixer, MixerError
from quadmanip_control.models.vehicle import load_nominal_vehicle

B, D, KD = 54.2e-6, 0.24, 1.1e-6  # N s^2, m, N m s^2 (docs/MODEL.md baseline)
W_MAX = 400.0  # rad/s


@pytest.fixture
def mixer():
    return Mixer(B, D, KD, 0.0, W_MAX)


def g_matrix():
    return np.array([[B, B, B, B], [0, -D * B, 0, D * B], [-D * B, 0, D * B, 0], [-KD, KD, -KD, KD]])


def test_wrench_from_speeds_is_eqs_10_to_13(mixer):
    rng = np.random.default_rng(1)
    for _ in range(20):
        w = rng.uniform(0.0, W_MAX, 4)
        assert mixer.wrench_from_speeds(w) == pytest.approx(g_matrix() @ w ** 2, rel=1e-12, abs=1e-15)


def test_wrench_signs(mixer):
    base = np.full(4, 250.0)
    t0, *_ = mixer.wrench_from_speeds(base)
    assert t0 == pytest.approx(4 * B * 250.0 ** 2)
    _, ta1, ta2, ta3 = mixer.wrench_from_speeds(base + [0, 0, 0, 10])  # rotor 4 faster: +Ta1 (roll)
    assert ta1 > 0 and ta2 == 0 and ta3 > 0
    _, ta1, ta2, ta3 = mixer.wrench_from_speeds(base + [0, 0, 10, 0])  # rotor 3 faster: +Ta2 (pitch)
    assert ta1 == 0 and ta2 > 0 and ta3 < 0
    _, ta1, ta2, ta3 = mixer.wrench_from_speeds(base + [-5, 5, -5, 5])  # 2 and 4 faster: +Ta3 (yaw)
    assert ta1 == pytest.approx(0, abs=1e-12) and ta2 == pytest.approx(0, abs=1e-12) and ta3 > 0


def test_round_trip_for_feasible_speeds(mixer):
    rng = np.random.default_rng(2)
    for _ in range(200):
        w = rng.uniform(20.0, W_MAX - 20.0, 4)
        result = mixer.speeds_from_wrench(*mixer.wrench_from_speeds(w))
        assert not result.saturated and result.action == ""
        assert result.rotor_speeds == pytest.approx(w, rel=1e-9)


def test_inverse_matches_numpy_inverse_of_g(mixer):
    wrench = np.array([12.0, 0.3, -0.2, 0.01])
    u = np.linalg.solve(g_matrix(), wrench)
    result = mixer.speeds_from_wrench(*wrench)
    assert np.array(result.rotor_speeds) ** 2 == pytest.approx(u, rel=1e-9)
    assert result.achieved == pytest.approx(wrench, rel=1e-9)


def test_infeasible_yaw_is_scaled_first(mixer):
    t, ta1, ta2, ta3 = 11.772, 0.1, -0.2, 0.5  # Ta3 needs a negative Omega^2
    result = mixer.speeds_from_wrench(t, ta1, ta2, ta3)
    assert result.saturated and result.action == "yaw_scaled"
    T, A1, A2, A3 = result.achieved
    assert (T, A1, A2) == pytest.approx((t, ta1, ta2), rel=1e-9)
    assert 0.0 < A3 < ta3 and A3 == pytest.approx(result.yaw_scale * ta3)
    # the scale is the largest that fits: one rotor sits on a limit
    assert min(result.rotor_speeds) == pytest.approx(0.0, abs=1e-6)


def test_infeasible_roll_pitch_are_scaled_together_keeping_thrust(mixer):
    t, ta1, ta2, ta3 = 11.772, 3.0, -2.2, 0.05
    result = mixer.speeds_from_wrench(t, ta1, ta2, ta3)
    assert result.action == "roll_pitch_scaled" and result.yaw_scale == 0.0
    T, A1, A2, A3 = result.achieved
    assert T == pytest.approx(t, rel=1e-9) and A3 == pytest.approx(0.0, abs=1e-12)
    assert A1 / A2 == pytest.approx(ta1 / ta2, rel=1e-9)  # direction of the tilting moment kept
    assert 0.0 < result.roll_pitch_scale < 1.0 and A1 == pytest.approx(result.roll_pitch_scale * ta1)
    w = np.array(result.rotor_speeds)
    assert w.min() == pytest.approx(0.0, abs=1e-6) or w.max() == pytest.approx(W_MAX, rel=1e-9)


def test_excess_thrust_is_clipped_keeping_attitude_moments(mixer):
    t_max = 4 * B * W_MAX ** 2
    result = mixer.speeds_from_wrench(50.0, 0.5, -0.3, 0.05)
    assert result.action == "thrust_clipped" and result.saturated
    T, A1, A2, A3 = result.achieved
    assert (A1, A2) == pytest.approx((0.5, -0.3), rel=1e-9) and A3 == pytest.approx(0.0, abs=1e-12)
    assert T < t_max and max(result.rotor_speeds) == pytest.approx(W_MAX, rel=1e-9)
    result = mixer.speeds_from_wrench(-5.0, 0.0, 0.0, 0.0)
    assert result.action == "thrust_clipped" and result.rotor_speeds == (0.0, 0.0, 0.0, 0.0)


def test_speeds_always_within_limits():
    mixer = Mixer(B, D, KD, 50.0, W_MAX)
    rng = np.random.default_rng(3)
    for _ in range(500):
        request = rng.normal([12.0, 0.0, 0.0, 0.0], [15.0, 2.0, 2.0, 0.3])
        result = mixer.speeds_from_wrench(*request)
        w = np.array(result.rotor_speeds)
        assert np.all(w >= 50.0 - 1e-9) and np.all(w <= W_MAX + 1e-9)
        assert result.achieved == pytest.approx(mixer.wrench_from_speeds(w))
        assert result.saturated == (result.action != "")


def test_from_vehicle_uses_the_nominal_parameters():
    vehicle = load_nominal_vehicle()
    mixer = Mixer.from_vehicle(vehicle)
    assert (mixer.b, mixer.d, mixer.k_d) == (vehicle.thrust_coefficient, vehicle.arm_length,
                                             vehicle.drag_coefficient)
    assert (mixer.omega_min, mixer.omega_max) == vehicle.rotor_speed_limits
    hover = mixer.speeds_from_wrench(vehicle.hover_thrust, 0.0, 0.0, 0.0)
    assert len(set(hover.rotor_speeds)) == 1 and not hover.saturated


@pytest.mark.parametrize("args, key", [((0.0, D, KD, 0, 400), "thrust_coefficient"),
                                       ((B, -1.0, KD, 0, 400), "arm_length"),
                                       ((B, D, float("nan"), 0, 400), "drag_coefficient"),
                                       ((B, D, KD, -1.0, 400), "omega_min"),
                                       ((B, D, KD, 100.0, 50.0), "omega_max")])
def test_bad_parameters_are_rejected(args, key):
    with pytest.raises(MixerError, match=key):
        Mixer(*args)


def test_bad_request_is_rejected(mixer):
    with pytest.raises(MixerError, match="ta2"):
        mixer.speeds_from_wrench(10.0, 0.0, float("inf"), 0.0)
