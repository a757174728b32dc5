"""ChannelSchedule: holds before, between and after segments; continuity rules."""

import pytest

from quadmanip_control.reference.trajectory import ChannelSchedule, QuinticSegment, TrajectoryError

REST = (0.0, 0.0, 0.0, 0.0)


def test_pure_hold():
    sched = ChannelSchedule(0.7)
    for t in (-1.0, 0.0, 3.0, 1e6):
        assert sched.evaluate(t) == (0.7,) + REST
    assert sched.final_value == 0.7


def test_hold_before_during_between_and_after():
    first = QuinticSegment(2.0, 4.0, 0.5, 1.5)
    second = QuinticSegment(6.0, 9.0, 1.5, -1.0)
    sched = ChannelSchedule(0.5, [first, second])
    assert sched.evaluate(0.0) == (0.5,) + REST
    assert sched.evaluate(1.999) == (0.5,) + REST
    assert sched.evaluate(3.0) == first.evaluate(3.0)
    assert sched.evaluate(3.0)[0] == pytest.approx(1.0)  # mid-time of rest-to-rest
    assert sched.evaluate(4.0)[0] == pytest.approx(1.5)
    assert sched.evaluate(5.0) == (1.5,) + REST  # gap: hold the previous end value
    assert sched.evaluate(7.5) == second.evaluate(7.5)
    assert sched.evaluate(9.0)[0] == pytest.approx(-1.0)
    assert sched.evaluate(9.5) == (-1.0,) + REST
    assert sched.evaluate(1e9) == (-1.0,) + REST
    assert sched.final_value == -1.0 and sched.end_time == 9.0


def test_adjacent_segments_with_a_via_point_velocity():
    # 0 -> 1 with 0.2 m/s at the via point t = 5, then 1 -> 2 to rest at t = 10.
    a = QuinticSegment(0.0, 5.0, 0.0, 1.0, v1=0.2)
    b = QuinticSegment(5.0, 10.0, 1.0, 2.0, v0=0.2)
    sched = ChannelSchedule(0.0, [a, b])
    p, v, acc, _, _ = sched.evaluate(5.0)
    assert (p, v, acc) == pytest.approx((1.0, 0.2, 0.0), abs=1e-12)
    left, right = sched.evaluate(5.0 - 1e-9), sched.evaluate(5.0 + 1e-9)
    for k in range(3):  # C2 across the junction
        assert left[k] == pytest.approx(right[k], abs=1e-7)
    assert sched.evaluate(12.0) == (2.0,) + REST


def test_overlapping_segments_are_rejected():
    with pytest.raises(TrajectoryError, match=r"segment 1: starts at t0 = 3.0, before segment 0 ends") as e:
        ChannelSchedule(0.0, [QuinticSegment(0.0, 4.0, 0.0, 1.0), QuinticSegment(3.0, 5.0, 1.0, 2.0)])
    assert e.value.segment_index == 1 and e.value.field == "t0"


def test_segments_out_of_time_order_are_rejected():
    with pytest.raises(TrajectoryError, match=r"segment 1: .*time order"):
        ChannelSchedule(0.0, [QuinticSegment(5.0, 6.0, 0.0, 1.0), QuinticSegment(0.0, 1.0, 1.0, 2.0)])


def test_first_segment_must_start_from_the_initial_value():
    with pytest.raises(TrajectoryError, match=r"segment 0: p0 = 0.5 must equal 0.0") as e:
        ChannelSchedule(0.0, [QuinticSegment(1.0, 2.0, 0.5, 1.0)])
    assert e.value.field == "p0"


def test_segment_after_a_gap_must_start_from_the_held_value_at_rest():
    with pytest.raises(TrajectoryError, match=r"segment 1: p0 = 0.0 must equal 1.0, from the held value"):
        ChannelSchedule(0.0, [QuinticSegment(0.0, 1.0, 0.0, 1.0), QuinticSegment(2.0, 3.0, 0.0, 1.0)])
    with pytest.raises(TrajectoryError, match=r"segment 1: v0 = 0.3 must equal 0.0"):
        ChannelSchedule(0.0, [QuinticSegment(0.0, 1.0, 0.0, 1.0), QuinticSegment(2.0, 3.0, 1.0, 2.0, v0=0.3)])


def test_adjacent_segments_must_match_velocity_and_acceleration():
    with pytest.raises(TrajectoryError, match=r"segment 1: v0 = 0.0 must equal 0.2, from segment 0's end"):
        ChannelSchedule(0.0, [QuinticSegment(0.0, 1.0, 0.0, 1.0, v1=0.2), QuinticSegment(1.0, 2.0, 1.0, 2.0)])
    with pytest.raises(TrajectoryError, match=r"segment 1: a0 = 0.0 must equal 0.5"):
        ChannelSchedule(0.0, [QuinticSegment(0.0, 1.0, 0.0, 1.0, a1=0.5), QuinticSegment(1.0, 2.0, 1.0, 2.0)])


def test_segment_into_a_hold_must_end_at_rest():
    with pytest.raises(TrajectoryError, match=r"segment 0: v1 = 0.2 must be 0 because the schedule holds"):
        ChannelSchedule(0.0, [QuinticSegment(0.0, 1.0, 0.0, 1.0, v1=0.2)])
    with pytest.raises(TrajectoryError, match=r"segment 0: a1 = -1.0 must be 0 because a gap follows"):
        ChannelSchedule(0.0, [QuinticSegment(0.0, 1.0, 0.0, 1.0, a1=-1.0), QuinticSegment(2.0, 3.0, 1.0, 0.0)])


def test_non_segment_is_rejected():
    with pytest.raises(TrajectoryError, match=r"segment 0: expected a QuinticSegment"):
        ChannelSchedule(0.0, [(0.0, 1.0, 0.0, 1.0)])
