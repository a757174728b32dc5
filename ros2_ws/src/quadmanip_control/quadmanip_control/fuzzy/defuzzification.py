"""Defuzzification of clipped symmetric triangles, all exact (none sampled).

* ``"cog"``: center of gravity of the max-union of the output triangles, each
  clipped at its rule's firing level (min implication, max aggregation): the
  textbook Mamdani COG the paper names.
* ``"sum_cog"``: Passino's "COG" (Passino & Yurkovich 1998, eq. 2.14):
  sum_i b_i * area_i / sum_i area_i, one term per fired rule, so overlapping
  areas count twice. Cheaper; what FMRLC uses.
* ``"center_average"``: sum_i b_i * mu_i / sum_i mu_i over fired rules.

A symmetric triangle of base w and height 1 clipped at level mu has area
w (mu - mu^2/2).
"""

from __future__ import annotations

import itertools
import math
from typing import Tuple

import numpy as np

from quadmanip_common.jit import kernel
from quadmanip_common.validation import finite_number
from quadmanip_control.fuzzy.partition import FuzzyError


DEFUZZIFICATIONS = ("cog", "center_average", "sum_cog")

def clipped_triangle_area(base_width: float, level: float) -> float:
    """Area of a symmetric triangle of base ``w`` (height 1) clipped at ``level``: w*(mu - mu^2/2)."""
    return base_width * (level - 0.5 * level * level)

def _check_sets(centers, half_widths, levels) -> Tuple[list, list, list]:
    centers, half_widths, levels = list(centers), list(half_widths), list(levels)
    if not (len(centers) == len(half_widths) == len(levels)):
        raise FuzzyError(f"centers, half_widths, levels: need equal lengths, got "
                         f"{len(centers)}, {len(half_widths)}, {len(levels)}")
    if not centers:
        raise FuzzyError("centers: need at least one output set")
    for i in range(len(centers)):
        centers[i] = finite_number(centers[i], f"centers[{i}]", FuzzyError)
        half_widths[i] = finite_number(half_widths[i], f"half_widths[{i}]", FuzzyError)
        if half_widths[i] <= 0.0:
            raise FuzzyError(f"half_widths[{i}]: must be > 0, got {half_widths[i]!r}")
        levels[i] = finite_number(levels[i], f"levels[{i}]", FuzzyError)
        if not 0.0 <= levels[i] <= 1.0:
            raise FuzzyError(f"levels[{i}]: must be in [0, 1], got {levels[i]!r}")
    if max(levels) <= 0.0:
        raise FuzzyError("levels: all zero, the output set is empty and has no center of gravity")
    return centers, half_widths, levels

def cog_of_sum(centers, half_widths, levels) -> float:
    """Passino's COG: sum c_i*area_i / sum area_i, area_i of triangle i clipped at level i."""
    centers, half_widths, levels = _check_sets(centers, half_widths, levels)
    num = den = 0.0
    for c, h, mu in zip(centers, half_widths, levels):
        area = clipped_triangle_area(2.0 * h, mu)
        num += c * area
        den += area
    return num / den

@kernel
def cog_of_union_equal_width(centers, levels, k, h):
    """Exact COG of the max-union of the first ``k`` clipped triangles, all of half-width ``h``.

    Inclusion-exclusion: integral(max f_i) = sum over non-empty subsets S of
    (-1)^(|S|+1) integral(min_{i in S} f_i).  With equal slopes the minimum of
    tents is 1 - max_i |y - c_i| / h, i.e. a tent centered midway between the
    extreme centers of S, of half-width h' = h - s/2 (s their spread) and peak
    p = h'/h; clipped at m = min level of S its area is h*m*(2p - m) if m < p,
    else h*p^2, and it is symmetric, so its moment is area * midpoint.
    """
    num = den = 0.0
    for mask in range(1, 1 << k):
        lo = math.inf
        hi = -math.inf
        m = 1.0
        size = 0
        for i in range(k):
            if mask >> i & 1:
                size += 1
                c = centers[i]
                if c < lo:
                    lo = c
                if c > hi:
                    hi = c
                if levels[i] < m:
                    m = levels[i]
        p = 1.0 - (hi - lo) / (2.0 * h)
        if p <= 0.0 or m <= 0.0:
            continue
        area = h * m * (2.0 * p - m) if m < p else h * p * p
        if size % 2 == 0:
            area = -area
        den += area
        num += area * 0.5 * (lo + hi)
    return num / den

def _trapezoid(y: float, c: float, h: float, level: float) -> float:
    value = 1.0 - abs(y - c) / h
    return 0.0 if value <= 0.0 else (level if value > level else value)

def _cog_union_sweep(centers, half_widths, levels) -> float:
    """Exact COG of the max-union of clipped triangles of any widths (piecewise-linear integration).

    Between consecutive breakpoints of the trapezoids and all pairwise
    crossings, every trapezoid is linear and their order does not change, so
    the envelope is linear there and the trapezoid rule integrates it (and
    y times it) exactly.
    """
    sets = [(c, h, mu) for c, h, mu in zip(centers, half_widths, levels) if mu > 0.0]
    points = set()
    for c, h, mu in sets:
        points.update((c - h, c - h * (1.0 - mu), c + h * (1.0 - mu), c + h))
    knots = sorted(points)
    fine = []
    for a, b in zip(knots, knots[1:]):
        fine.append(a)
        fa = [_trapezoid(a, *s) for s in sets]
        fb = [_trapezoid(b, *s) for s in sets]
        for i, j in itertools.combinations(range(len(sets)), 2):
            da, db = fa[i] - fa[j], fb[i] - fb[j]
            if da * db < 0.0:
                fine.append(a + (b - a) * da / (da - db))
    fine.append(knots[-1])
    fine.sort()
    num = den = 0.0
    for a, b in zip(fine, fine[1:]):
        if b <= a:
            continue
        fa = max(_trapezoid(a, *s) for s in sets)
        fb = max(_trapezoid(b, *s) for s in sets)
        den += 0.5 * (b - a) * (fa + fb)
        num += (b - a) * (a * (2.0 * fa + fb) + b * (fa + 2.0 * fb)) / 6.0
    return num / den

def cog_of_union(centers, half_widths, levels) -> float:
    """Exact center of gravity of max_i min(level_i, triangle_i(y)).

    Triangles are symmetric, of height 1, centered at ``centers`` with
    ``half_widths``.  Sets with the same center and width merge (max of their
    levels) first, as max aggregation does.
    """
    centers, half_widths, levels = _check_sets(centers, half_widths, levels)
    merged = {}
    for c, h, mu in zip(centers, half_widths, levels):
        if mu > merged.get((c, h), 0.0):
            merged[(c, h)] = mu
    keys = list(merged)
    if len(keys) == 1:
        return keys[0][0]
    widths = {h for _, h in keys}
    if len(widths) == 1 and len(keys) <= 8:
        return float(cog_of_union_equal_width(np.array([c for c, _ in keys]), np.array([merged[k] for k in keys]),
                                            len(keys), widths.pop()))
    return _cog_union_sweep([c for c, _ in keys], [h for _, h in keys], [merged[k] for k in keys])
