"""FBL input handling (fbl._inputs): every malformed field is named, nothing is stored from a
rejected step, and the accepted forms (float tuples, ints, numpy arrays, huge finite values whose
sum overflows) give the same command."""

import math

import numpy as np
import pytest

from quadmanip_control.laws.fbl import FBLController, FBLInputError
from quadmanip_control.interfaces import Measurement, Reference

MEASUREMENT = dict(t=0.0, position=(0.1, -0.2, 0.05), velocity=(0.01, 0.0, -0.02), euler=(0.02, -0.01, 0.3),
                   euler_rates=(0.1, 0.0, -0.1), body_rates=(0.1, 0.01, -0.1), joint_position=(0.2, -0.1),
                   joint_velocity=(0.0, 0.3))
REFERENCE = dict(position=(0.0, 0.0, 0.1, 0.25, 0.3, 0.0), velocity=(0.1,) * 6, acceleration=(0.0,) * 6,
                 jerk=(0.0,) * 6, snap=(0.0,) * 6)
VECTORS = ([("measurement", name) for name in MEASUREMENT if name != "t"]
           + [("reference", name) for name in REFERENCE])


def inputs(kind=None, name=None, value=None):
    m, r = dict(MEASUREMENT), dict(REFERENCE)
    if kind is not None:
        (m if kind == "measurement" else r)[name] = value
    return Measurement(**m), Reference(**r)


def command(out):
    return out.rotor_speeds + out.joint_torques + tuple(out.status.requested_wrench)


@pytest.mark.parametrize("kind, name", VECTORS)
def test_each_bad_field_is_named_and_leaves_the_state_alone(kind, name):
    size = len((MEASUREMENT if kind == "measurement" else REFERENCE)[name])
    fresh = command(FBLController.from_config().update(*inputs()))
    fbl = FBLController.from_config()
    for bad, message in ((tuple([0.0] * (size - 1) + [math.inf]), "must be finite"),
                         ((math.nan,) + (0.0,) * (size - 1), "must be finite"),
                         ((0.0,) * (size + 1), f"expected {size} numbers, got {size + 1}"),
                         (("x",) * size, f"expected {size} numbers"),
                         (None, f"expected {size} numbers")):
        with pytest.raises(FBLInputError, match=f"^{kind}.{name}: {message}"):
            fbl.update(*inputs(kind, name, bad))
    assert command(fbl.update(*inputs())) == fresh  # no integral, speed or attitude stored from a rejected step


def test_the_first_bad_field_is_the_one_named():
    m, r = inputs("measurement", "joint_velocity", (math.nan, 0.0))
    r = Reference(**dict(REFERENCE, jerk=(1.0,) * 5))
    with pytest.raises(FBLInputError, match="^measurement.joint_velocity:"):
        FBLController.from_config().update(m, r)


def test_ints_and_arrays_give_the_same_command_as_float_tuples():
    expected = command(FBLController.from_config().update(*inputs()))
    arrays = Measurement(**{k: (np.array(v) if k != "t" else v) for k, v in MEASUREMENT.items()})
    assert command(FBLController.from_config().update(arrays, Reference(**REFERENCE))) == expected
    m, r = inputs("reference", "acceleration", (0,) * 6)
    assert command(FBLController.from_config().update(m, r)) == expected


def test_huge_finite_values_are_accepted_even_when_their_sum_overflows():
    # The law does not use the psi/theta1/theta2 entries of jerk and snap: huge values there change nothing.
    expected = command(FBLController.from_config().update(*inputs()))
    m, r = inputs("reference", "snap", (0.0, 0.0, 0.0, 1e308, 1e308, 1e308))
    assert command(FBLController.from_config().update(m, r)) == expected
