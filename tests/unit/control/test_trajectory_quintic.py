"""QuinticSegment: boundary conditions, derivatives, bad input."""

import math

import pytest

from quadmanip_control.reference.trajectory import QuinticSegment, TrajectoryError

# (t0, t1, p0, p1, v0, v1, a0, a1)
CASES = [
    (0.0, 10.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0),  # paper section VI, rest to rest
    (2.0, 7.0, 1.5, -3.0, 0.4, -0.7, 0.3, 1.1),  # general, moving down
    (0.0, 60.0, 0.0, 60.0, 0.0, 0.0, 0.0, 0.0),  # operating_region X
    (100.0, 100.5, -2.0, 5.0, 3.0, -1.0, -20.0, 10.0),  # late and short: tau = t - t0 keeps precision
]


@pytest.mark.parametrize("case", CASES)
def test_boundary_conditions_at_both_ends(case):
    t0, t1, p0, p1, v0, v1, a0, a1 = case
    seg = QuinticSegment(t0, t1, p0, p1, v0=v0, v1=v1, a0=a0, a1=a1)
    scale = max(1.0, abs(p0), abs(p1))
    for t, want in ((t0, (p0, v0, a0)), (t1, (p1, v1, a1))):
        got = seg.evaluate(t)[:3]
        for name, g, w in zip(("p", "v", "a"), got, want):
            assert g == pytest.approx(w, abs=1e-9 * scale), f"{name}({t}) of {case}"


def test_rest_to_rest_closed_form():
    # p = h (10 s^3 - 15 s^4 + 6 s^5): symmetric about mid-time, peak speed 15/8 h/T there,
    # peak acceleration 10/sqrt(3) h/T^2 at s = 1/2 -/+ sqrt(3)/6.
    seg = QuinticSegment(0.0, 10.0, 0.0, 1.0)
    p, v, a, j, _ = seg.evaluate(5.0)
    assert p == pytest.approx(0.5, abs=1e-15)
    assert v == pytest.approx(15.0 / 8.0 / 10.0, rel=1e-12)
    assert a == pytest.approx(0.0, abs=1e-15)
    s_peak = 0.5 - math.sqrt(3.0) / 6.0
    assert seg.evaluate(10.0 * s_peak)[2] == pytest.approx(10.0 / math.sqrt(3.0) / 100.0, rel=1e-12)
    for s in (0.1, 0.3, 0.45):
        lo, hi = seg.evaluate(10.0 * s), seg.evaluate(10.0 * (1.0 - s))
        assert lo[0] + hi[0] == pytest.approx(1.0, abs=1e-14)
        assert lo[1] == pytest.approx(hi[1], abs=1e-14)
    s = 0.3
    assert seg.evaluate(3.0)[0] == pytest.approx(10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5, abs=1e-15)
    # jerk and snap at the ends of a rest-to-rest quintic: 60 h/T^3 and -360 h/T^4
    assert seg.evaluate(0.0)[3] == pytest.approx(60.0 / 1000.0, rel=1e-12)
    assert seg.evaluate(0.0)[4] == pytest.approx(-360.0 / 1e4, rel=1e-12)
    assert j == pytest.approx(-30.0 / 1000.0, rel=1e-12)  # 60 h/T^3 (1 - 6 s + 6 s^2) at s = 1/2


@pytest.mark.parametrize("case", CASES)
def test_derivatives_match_central_differences_of_position(case):
    """v, a, j, s against central differences of p alone.

    Stencils: v = (p+ - p-)/2h and a = (p+ - 2p + p-)/h^2 with h = T/1000
    (truncation h^2/6 p''' and h^2/12 p'''', about 4e-6 of the scale);
    j = (p++ - 2p+ + 2p- - p--)/2h^3 with h = T/100 (truncation h^2/4 p^(5),
    3e-4 of the scale); s = (p++ - 4p+ + 6p - 4p- + p--)/h^4 with h = T/100
    (exact for a quintic, roundoff only). Tolerances, relative to the largest
    |derivative| over the segment: 1e-4 for v and a, 2e-3 for j, 1e-6 for s.
    A wrong coefficient is off by order 1.
    """
    t0, t1, p0, p1, v0, v1, a0, a1 = case
    seg = QuinticSegment(t0, t1, p0, p1, v0=v0, v1=v1, a0=a0, a1=a1)
    T = t1 - t0

    def P(t):
        return seg.evaluate(t)[0]

    scale = [max(abs(seg.evaluate(t0 + T * i / 400)[k]) for i in range(401)) for k in range(5)]
    for frac in (0.05, 0.2, 0.37, 0.5, 0.63, 0.8, 0.95):
        t = t0 + frac * T
        exact = seg.evaluate(t)
        h = T / 1000.0
        v = (P(t + h) - P(t - h)) / (2 * h)
        a = (P(t + h) - 2 * P(t) + P(t - h)) / h ** 2
        h = T / 100.0
        j = (P(t + 2 * h) - 2 * P(t + h) + 2 * P(t - h) - P(t - 2 * h)) / (2 * h ** 3)
        s = (P(t + 2 * h) - 4 * P(t + h) + 6 * P(t) - 4 * P(t - h) + P(t - 2 * h)) / h ** 4
        for k, (name, numeric, tol) in enumerate(
                (("v", v, 1e-4), ("a", a, 1e-4), ("j", j, 2e-3), ("s", s, 1e-6)), start=1):
            assert abs(numeric - exact[k]) <= tol * scale[k], (name, t, numeric, exact[k])


def test_evaluate_outside_the_segment_is_an_error():
    seg = QuinticSegment(1.0, 2.0, 0.0, 1.0)
    with pytest.raises(TrajectoryError, match="outside the segment"):
        seg.evaluate(0.999)
    with pytest.raises(TrajectoryError, match="outside the segment"):
        seg.evaluate(2.001)


@pytest.mark.parametrize("t1", [1.0, 0.5])
def test_t1_must_exceed_t0(t1):
    with pytest.raises(TrajectoryError, match=r"t1: must be > t0"):
        QuinticSegment(1.0, t1, 0.0, 1.0)


@pytest.mark.parametrize("field", ["t0", "t1", "p0", "p1", "v0", "v1", "a0", "a1"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, "1.0", True])
def test_non_finite_or_non_number_is_an_error(field, bad):
    kwargs = dict(t0=0.0, t1=1.0, p0=0.0, p1=1.0)
    kwargs[field] = bad
    with pytest.raises(TrajectoryError, match=rf"^{field}: "):
        QuinticSegment(**kwargs)


def test_error_is_a_value_error():
    assert issubclass(TrajectoryError, ValueError)
