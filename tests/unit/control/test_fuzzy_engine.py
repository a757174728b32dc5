"""Fuzzy engine: partitions, exact COG, Mamdani PD inference (paper sections IV, V)."""

import itertools
import math

import numpy as np
import pytest

from quadmanip_control.fuzzy import (FLCGains, FuzzyError, MamdaniPD, ScaledFLC, TriangularPartition,
                                     clipped_triangle_area, cog_of_sum, cog_of_union, pd_rule_table,
                                     section_iv_engine)


def brute_force_union_cog(centers, half_widths, levels, n=800_001):
    """COG of max_i min(level_i, tri_i) by trapezoidal integration on a fine grid."""
    lo = min(c - h for c, h in zip(centers, half_widths))
    hi = max(c + h for c, h in zip(centers, half_widths))
    y = np.linspace(lo, hi, n)
    f = np.zeros_like(y)
    for c, h, mu in zip(centers, half_widths, levels):
        f = np.maximum(f, np.minimum(mu, np.clip(1.0 - np.abs(y - c) / h, 0.0, None)))
    return np.trapezoid(y * f, y) / np.trapezoid(f, y)


# --- partitions ---------------------------------------------------------------

def test_uniform_partition_hand_cases():
    p = TriangularPartition.uniform(3)
    assert p.centers == (-1.0, 0.0, 1.0) and p.n == 3
    (i, mu_i), (j, mu_j) = p.active(0.25)
    assert (i, j) == (1, 2) and mu_i == pytest.approx(0.75) and mu_j == pytest.approx(0.25)
    assert p.active(-0.6)[0][0] == 0 and p.active(-0.6)[0][1] == pytest.approx(0.6)
    assert p.active(0.0) == ((1, 1.0),)
    assert p.active(1.0) == ((2, 1.0),)


def test_partition_saturates_beyond_the_outermost_centers():
    p = TriangularPartition.uniform(11)
    assert p.active(-7.0) == ((0, 1.0),)
    assert p.active(3.0) == ((10, 1.0),)
    assert p.membership(10, 100.0) == 1.0 and p.membership(9, 100.0) == 0.0


def test_nonuniform_partition_hand_case():
    p = TriangularPartition([-1.0, 0.0, 0.5, 2.0])
    (i, mu_i), (j, mu_j) = p.active(0.2)
    assert (i, j) == (1, 2) and mu_i == pytest.approx(0.6) and mu_j == pytest.approx(0.4)
    (i, mu_i), (j, mu_j) = p.active(1.25)
    assert (i, j) == (2, 3) and mu_i == pytest.approx(0.5) and mu_j == pytest.approx(0.5)


@pytest.mark.parametrize("centers", [[-1.0, 0.0, 1.0], [-3.0, 0.0, 3.0], [-1, -0.3, 0.1, 0.9, 2.5],
                                     list(np.linspace(-1, 1, 11))])
def test_memberships_sum_to_one_and_at_most_two_active(centers):
    p = TriangularPartition(centers)
    for x in np.linspace(centers[0] - 1, centers[-1] + 1, 997):
        active = p.active(float(x))
        assert 1 <= len(active) <= 2
        assert all(mu > 0.0 for _, mu in active)
        assert sum(mu for _, mu in active) == pytest.approx(1.0, abs=1e-12)
        for i, mu in active:  # agrees with the triangle formula
            c = p.centers[i]
            if centers[0] < x < centers[-1]:
                foot = p.centers[i + 1] if x > c else p.centers[i - 1]
                assert mu == pytest.approx(1.0 - abs(x - c) / abs(foot - c), abs=1e-12)


@pytest.mark.parametrize("centers", [[0.0, 0.0, 1.0], [1.0, 0.0], [0.0], [0.0, float("nan")]])
def test_bad_partition_is_rejected(centers):
    with pytest.raises(FuzzyError, match="centers"):
        TriangularPartition(centers)


def test_nan_input_is_rejected():
    with pytest.raises(FuzzyError, match="input"):
        TriangularPartition.uniform(3).active(float("nan"))


# --- areas and centers of gravity --------------------------------------------

def test_clipped_triangle_area_hand_cases():
    assert clipped_triangle_area(2.0, 1.0) == pytest.approx(1.0)
    assert clipped_triangle_area(2.0, 0.5) == pytest.approx(0.75)
    assert clipped_triangle_area(0.4, 0.0) == 0.0


def test_cog_of_union_hand_case():
    # Z (center 0) at level 1 and P (center 1) at 0.5, half-width 1: worked by hand,
    # area 3/2, moment 5/8, so COG = 5/12.
    assert cog_of_union([0.0, 1.0], [1.0, 1.0], [1.0, 0.5]) == pytest.approx(5.0 / 12.0, abs=1e-15)
    # Equal levels on two neighbours give a symmetric trapezoid: COG midway.
    assert cog_of_union([0.0, 1.0], [1.0, 1.0], [0.5, 0.5]) == pytest.approx(0.5, abs=1e-15)


def test_cog_of_sum_hand_case():
    # Areas 1 and 0.75, centers 0 and 1: 0.75 / 1.75 (overlap counted twice).
    assert cog_of_sum([0.0, 1.0], [1.0, 1.0], [1.0, 0.5]) == pytest.approx(3.0 / 7.0, abs=1e-15)


@pytest.mark.parametrize("seed", range(8))
def test_cog_of_union_matches_brute_force_equal_widths(seed):
    rng = np.random.default_rng(seed)
    k = int(rng.integers(2, 6))
    centers = list(rng.uniform(-1.0, 1.0, k))
    levels = list(rng.uniform(0.05, 1.0, k))
    h = float(rng.uniform(0.2, 1.0))
    exact = cog_of_union(centers, [h] * k, levels)
    assert exact == pytest.approx(brute_force_union_cog(centers, [h] * k, levels), abs=1e-6)


@pytest.mark.parametrize("seed", range(8))
def test_cog_of_union_matches_brute_force_mixed_widths(seed):
    rng = np.random.default_rng(100 + seed)
    k = int(rng.integers(2, 6))
    centers = list(rng.uniform(-1.0, 1.0, k))
    widths = list(rng.uniform(0.1, 1.2, k))
    levels = list(rng.uniform(0.05, 1.0, k))
    exact = cog_of_union(centers, widths, levels)
    assert exact == pytest.approx(brute_force_union_cog(centers, widths, levels), abs=1e-6)


def test_cog_of_union_disjoint_sets_and_duplicates():
    # Far apart (no overlap): plain area-weighted mean of the two trapezoids.
    a1, a2 = clipped_triangle_area(1.0, 0.3), clipped_triangle_area(1.0, 0.9)
    assert cog_of_union([-2.0, 2.0], [0.5, 0.5], [0.3, 0.9]) == pytest.approx((-2 * a1 + 2 * a2) / (a1 + a2))
    # The same set twice counts once, at its larger level (max aggregation).
    assert cog_of_union([0.0, 1.0, 1.0], [1.0] * 3, [1.0, 0.2, 0.5]) == pytest.approx(5.0 / 12.0)


def test_cog_rejects_empty_and_bad_sets():
    with pytest.raises(FuzzyError, match="all zero"):
        cog_of_union([0.0, 1.0], [1.0, 1.0], [0.0, 0.0])
    with pytest.raises(FuzzyError, match="half_widths\\[1\\]"):
        cog_of_union([0.0, 1.0], [1.0, -1.0], [0.5, 0.5])
    with pytest.raises(FuzzyError, match="levels\\[0\\]"):
        cog_of_sum([0.0], [1.0], [1.5])


# --- Mamdani PD inference -------------------------------------------------------

def test_pd_rule_table_is_sat_e_plus_c():
    assert pd_rule_table() == ((-1.0, -1.0, 0.0), (-1.0, 0.0, 1.0), (0.0, 1.0, 1.0))


def test_mamdani_hand_cases():
    cog = section_iv_engine("cog")
    assert cog.infer(0.0, 0.0) == 0.0
    assert cog.infer(0.5, 0.0) == pytest.approx(0.5)  # Z and P at 0.5: symmetric trapezoid
    assert cog.infer(0.0, 1.5) == pytest.approx(0.5)
    assert cog.infer(0.5, -1.5) == pytest.approx(0.0, abs=1e-15)  # N, Z, Z, P all at 0.5
    ca = section_iv_engine("center_average")
    assert ca.infer(0.25, 0.0) == pytest.approx(0.25)  # (0*0.75 + 1*0.25) / 1
    sc = section_iv_engine("sum_cog")
    # weights mu - mu^2/2: Z 0.46875, P 0.21875.
    assert sc.infer(0.25, 0.0) == pytest.approx(0.21875 / 0.6875)


def test_mamdani_cog_matches_brute_force_of_fired_rules():
    rng = np.random.default_rng(7)
    table = rng.uniform(-1.0, 1.0, (5, 5))
    engine = MamdaniPD(TriangularPartition.uniform(5), TriangularPartition.uniform(5, -3, 3), table, 0.4)
    for _ in range(10):
        e, c = rng.uniform(-1.2, 1.2), rng.uniform(-3.5, 3.5)
        fired = engine.fired_rules(e, c)
        assert len(fired) <= 4
        centers = [table[i][j] for (i, j), _ in fired]
        levels = [mu for _, mu in fired]
        assert engine.infer(e, c) == pytest.approx(brute_force_union_cog(centers, [0.4] * len(fired), levels),
                                                   abs=1e-6)


@pytest.mark.parametrize("mode", ["cog", "center_average", "sum_cog"])
def test_odd_rule_base_gives_odd_output(mode):
    engine = section_iv_engine(mode)
    for e, c in itertools.product(np.linspace(-1.3, 1.3, 27), np.linspace(-3.5, 3.5, 29)):
        assert engine.infer(-e, -c) == pytest.approx(-engine.infer(e, c), abs=1e-12)


@pytest.mark.parametrize("mode", ["cog", "center_average", "sum_cog"])
def test_output_saturates_beyond_the_universe(mode):
    engine = section_iv_engine(mode)
    assert engine.infer(5.0, 10.0) == engine.infer(1.0, 3.0) == 1.0
    assert engine.infer(-5.0, 0.0) == pytest.approx(engine.infer(-1.0, 0.0))
    assert engine.infer(-5.0, 0.0) == -1.0
    assert engine.infer(0.3, -50.0) == engine.infer(0.3, -3.0)


def test_pd_output_is_monotonic_along_the_axes_but_not_everywhere():
    engine = section_iv_engine("cog")
    xs = np.linspace(-1.0, 1.0, 101)
    u = [engine.infer(float(x), 0.0) for x in xs]
    assert all(b > a for a, b in zip(u, u[1:]))
    u = [engine.infer(0.0, 3.0 * float(x)) for x in xs]
    assert all(b > a for a, b in zip(u, u[1:]))
    # A known property of min-max inference with this table: at c = -2 the N
    # set's level is 1 - |e| for |e| in (1/3, 1/2), so a larger negative error
    # gives a smaller N and a less negative output.
    assert engine.infer(-0.45, -2.0) > engine.infer(-0.40, -2.0)


def test_mamdani_rejects_bad_configuration():
    p3 = TriangularPartition.uniform(3)
    with pytest.raises(FuzzyError, match="rule_output_centers"):
        MamdaniPD(p3, p3, [[0, 0, 0], [0, 0, 0]], 1.0)
    with pytest.raises(FuzzyError, match="rule_output_centers\\[1\\]"):
        MamdaniPD(p3, p3, [[0, 0, 0], [0, 0], [0, 0, 0]], 1.0)
    with pytest.raises(FuzzyError, match="output_half_width"):
        MamdaniPD(p3, p3, pd_rule_table(), 0.0)
    with pytest.raises(FuzzyError, match="defuzzification"):
        MamdaniPD(p3, p3, pd_rule_table(), 1.0, defuzzification="mom")


def test_scaled_flc_scales_and_clips():
    flc = ScaledFLC(FLCGains(0.5, 2.0, 10.0))
    assert flc(1.0, 0.75) == pytest.approx(10.0 * section_iv_engine().infer(0.5, 1.5))
    assert flc(100.0, 0.0) == pytest.approx(10.0)
    assert (flc.e_normalised, flc.c_normalised) == (1.0, 0.0)
    assert flc(0.0, -100.0) == pytest.approx(-10.0) and flc.c_normalised == -3.0


def test_flc_gains_validation_names_the_field():
    with pytest.raises(FuzzyError, match="k_c"):
        FLCGains.coerce([1.0, -2.0, 3.0], "gains.Z")
    with pytest.raises(FuzzyError, match="gains.Z"):
        FLCGains.coerce([1.0, 2.0], "gains.Z")
    with pytest.raises(FuzzyError, match="k_u"):
        FLCGains.coerce({"k_e": 1.0, "k_c": 2.0}, "gains.X")
    assert FLCGains.coerce({"k_e": 1, "k_c": 2, "k_u": 3}).k_u == 3.0


def test_section_iv_gain_at_zero_is_finite_and_positive():
    # Small-signal slope of the exact COG controller (used to read Table I as PD gains).
    engine = section_iv_engine()
    slope = engine.infer(1e-6, 0.0) / 1e-6
    assert 1.4 < slope < 1.6
    assert math.isclose(engine.infer(0.0, 3e-6) / 1e-6, slope, rel_tol=1e-6)
