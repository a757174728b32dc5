"""DFLC control law (paper section IV): unit behaviour, no plant."""

import math

import pytest
import yaml

from quadmanip_common.config_files import config_file
from quadmanip_control.laws.dflc import FLC_CHANNELS, DFLCConfigError, DFLCController
from quadmanip_control.interfaces import Measurement, Reference
from quadmanip_control.laws.position_flc import HorizontalPositionFLC
from quadmanip_control.models.vehicle import load_nominal_vehicle

VEHICLE = load_nominal_vehicle()
ZERO6 = (0.0,) * 6


def measurement(position=(0, 0, 0), velocity=(0, 0, 0), euler=(0, 0, 0), euler_rates=(0, 0, 0),
                joints=(0, 0), joint_rates=(0, 0)):
    return Measurement(t=0.0, position=position, velocity=velocity, euler=euler, euler_rates=euler_rates,
                       body_rates=euler_rates, joint_position=joints, joint_velocity=joint_rates)


def reference(position=ZERO6, velocity=ZERO6):
    return Reference(position=position, velocity=velocity, acceleration=ZERO6, jerk=ZERO6, snap=ZERO6)


@pytest.fixture
def dflc():
    return DFLCController.from_config(vehicle=VEHICLE)


def test_zero_error_gives_the_nominal_hover(dflc):
    out = dflc.update(measurement(), reference())
    assert out.status.requested_wrench == pytest.approx((VEHICLE.hover_thrust, 0, 0, 0), abs=1e-12)
    assert out.status.achieved_wrench == pytest.approx((VEHICLE.hover_thrust, 0, 0, 0), abs=1e-9)
    hover_speed = math.sqrt(VEHICLE.hover_thrust / (4 * VEHICLE.thrust_coefficient))
    assert out.rotor_speeds == pytest.approx((hover_speed,) * 4)
    assert out.joint_torques == (0.0, 0.0)
    assert not out.status.mixer_saturated and out.status.mixer_action == ""
    assert set(out.status.channels) == set(FLC_CHANNELS)
    assert all(ch.error == 0.0 for ch in out.status.channels.values())


def wrench(dflc, **kwargs):
    ref = kwargs.pop("ref", reference())
    out = dflc.update(measurement(**kwargs), ref)
    return out.status.requested_wrench, out


def test_z_channel_signs(dflc):
    (t, *_), _ = wrench(dflc, position=(0, 0, -0.2))  # below the setpoint: more thrust
    assert t > VEHICLE.hover_thrust
    (t, *_), _ = wrench(dflc, velocity=(0, 0, 0.3))  # climbing past it: less thrust
    assert t < VEHICLE.hover_thrust


def test_attitude_channel_signs(dflc):
    (_, ta1, ta2, ta3), _ = wrench(dflc, euler=(0.05, 0, 0))
    assert ta1 < 0 and ta2 == 0 and ta3 == 0
    (_, ta1, ta2, _), _ = wrench(dflc, euler=(0, -0.05, 0))
    assert ta1 == 0 and ta2 > 0
    (_, ta1, _, _), _ = wrench(dflc, euler_rates=(0.5, 0, 0))  # rolling: damp it
    assert ta1 < 0
    (_, _, _, ta3), _ = wrench(dflc, euler=(0, 0, -0.1))
    assert ta3 > 0


def test_yaw_error_takes_the_short_way_round(dflc):
    ref = reference(position=(0, 0, 0, 3.1, 0, 0))
    (_, _, _, ta3), out = wrench(dflc, euler=(0, 0, -3.1), ref=ref)
    assert out.status.channels["psi"].error == pytest.approx(6.2 - 2 * math.pi)
    assert ta3 < 0


def test_horizontal_errors_tilt_toward_the_setpoint(dflc):
    # +X error at psi = 0 asks for +theta (thrust tilts toward +X), hence +Ta2.
    (_, ta1, ta2, _), out = wrench(dflc, ref=reference(position=(0.5, 0, 0, 0, 0, 0)))
    assert out.status.channels["X"].output > 0 and ta2 > 0 and ta1 == 0
    # +Y error at psi = 0 asks for -phi (eq. (5): Y'' = -T sin(phi)/m at psi = 0).
    (_, ta1, ta2, _), out = wrench(dflc, ref=reference(position=(0, 0.5, 0, 0, 0, 0)))
    assert out.status.channels["Y"].output < 0 and ta1 < 0 and ta2 == 0


def test_position_flc_rotates_errors_by_eqs_17_18():
    flc = HorizontalPositionFLC((0.5, 0.1, 0.3), (0.5, 0.1, 0.3), 0.002, 0.35)
    # psi = 90 deg: a +X world error lies along y_hat = X sin(psi) - Y cos(psi) = +X.
    theta_d, phi_d, e_xb, e_yb = flc.update(measurement(euler=(0, 0, math.pi / 2)),
                                            reference(position=(0.4, 0, 0, 0, 0, 0)))
    assert e_xb == pytest.approx(0.0, abs=1e-12) and e_yb == pytest.approx(0.4)
    assert theta_d == pytest.approx(0.0, abs=1e-12) and phi_d > 0
    # With psi = 90 deg, +phi tilts thrust toward +X world (T sin(phi) along y_hat).
    theta_d, phi_d, e_xb, e_yb = flc.update(measurement(euler=(0, 0, 0.3)),
                                            reference(position=(0.2, -0.1, 0, 0, 0, 0)))
    assert e_xb == pytest.approx(0.2 * math.cos(0.3) - 0.1 * math.sin(0.3))
    assert e_yb == pytest.approx(0.2 * math.sin(0.3) + 0.1 * math.cos(0.3))


def test_position_flc_tilt_limit_and_difference_rate():
    flc = HorizontalPositionFLC((1.0, 1.0, 10.0), (1.0, 1.0, 10.0), 0.01, 0.2, error_rate="difference")
    theta_d, phi_d, *_ = flc.update(measurement(), reference(position=(5, -5, 0, 0, 0, 0)))
    assert theta_d == 0.2 and phi_d == 0.2  # saturated at the tilt limit; y_hat = -Y error > 0
    assert flc.last_rates == (0.0, 0.0)  # first step after reset: no rate
    flc.update(measurement(position=(0.01, 0, 0)), reference(position=(5, -5, 0, 0, 0, 0)))
    assert flc.last_rates[0] == pytest.approx(-1.0)  # e_x went from 5 to 4.99 in 0.01 s
    flc.reset()
    flc.update(measurement(), reference())
    assert flc.last_rates == (0.0, 0.0)


def test_joint_channels_and_torque_limit(dflc):
    out = dflc.update(measurement(joints=(0.0, 0.2)), reference(position=(0, 0, 0, 0, 0.3, 0)))
    assert out.joint_torques[0] > 0 and out.joint_torques[1] < 0
    out = dflc.update(measurement(joint_rates=(-2.0, 0.0)), reference())
    assert out.joint_torques[0] > 0
    big = dict(yaml.safe_load(open(config_file("quadmanip_control", "dflc.yaml"))))
    big["gain_sets"] = {"x": {c: [1.0, 1.0, 100.0] for c in FLC_CHANNELS}}
    big["use"] = "x"
    strong = DFLCController.from_mapping(big, vehicle=VEHICLE)
    out = strong.update(measurement(joints=(-1.0, 1.0)), reference())
    assert out.joint_torques == VEHICLE.joint_torque_limit[:1] + (-VEHICLE.joint_torque_limit[1],)


def test_saturating_request_is_reported(dflc):
    out = dflc.update(measurement(euler=(0.6, 0, 0), euler_rates=(-4.0, 0, 2.0)),
                      reference(position=(0, 0, 3.0, 1.0, 0, 0)))
    status = out.status
    assert status.mixer_saturated and status.mixer_action
    assert status.requested_wrench != pytest.approx(status.achieved_wrench)
    assert all(0.0 <= w <= VEHICLE.rotor_speed_limits[1] for w in out.rotor_speeds)


def test_defuzzification_option(dflc):
    base = dict(yaml.safe_load(open(config_file("quadmanip_control", "dflc.yaml"))))
    base["defuzzification"] = "center_average"
    ca = DFLCController.from_mapping(base, vehicle=VEHICLE)
    m, r = measurement(position=(0, 0, -0.5)), reference()
    assert ca.update(m, r).status.requested_wrench[0] != pytest.approx(dflc.update(m, r).status.requested_wrench[0])


def test_default_config_keeps_both_gain_sets():
    data = yaml.safe_load(open(config_file("quadmanip_control", "dflc.yaml")))
    assert {"paper_table_1", "tuned"} <= set(data["gain_sets"])
    assert data["gain_sets"]["paper_table_1"]["X"] == [0.0035, 0.01, 35.0]  # Table I as printed
    assert data["gain_sets"]["paper_table_1"]["Z"] == [0.1, 0.5, 100.0]


@pytest.mark.parametrize("edit, key", [
    (lambda d: d.pop("use"), "use"),
    (lambda d: d.update(use="nope"), "use"),
    (lambda d: d.update(extra=1), "extra"),
    (lambda d: d.update(defuzzification="mom"), "defuzzification"),
    (lambda d: d.update(max_tilt_rad=2.0), "max_tilt_rad"),
    (lambda d: d.update(xy_error_rate="fd"), "xy_error_rate"),
    (lambda d: d["gain_sets"]["paper_table_1"].pop("psi"), "paper_table_1"),
    (lambda d: d["gain_sets"]["paper_table_1"].update(Z=[0.1, -0.5, 100.0]), "paper_table_1.Z"),
    (lambda d: d["gain_sets"]["paper_table_1"].update(phi=[0.1, 0.5]), "paper_table_1.phi"),
    (lambda d: d["gain_sets"]["paper_table_1"].update(theta1=[0.1, "a", 1.0]), r"theta1\[1\]"),
])
def test_bad_config_names_the_key(edit, key, tmp_path):
    data = yaml.safe_load(open(config_file("quadmanip_control", "dflc.yaml")))
    edit(data)
    path = tmp_path / "dflc.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(DFLCConfigError, match=key):
        DFLCController.from_config(str(path), vehicle=VEHICLE)


def test_unreadable_config_is_reported(tmp_path):
    with pytest.raises(DFLCConfigError, match="cannot read"):
        DFLCController.from_config(str(tmp_path / "missing.yaml"), vehicle=VEHICLE)
    bad = tmp_path / "bad.yaml"
    bad.write_text("use: [unclosed\n")
    with pytest.raises(DFLCConfigError, match="malformed"):
        DFLCController.from_config(str(bad), vehicle=VEHICLE)
