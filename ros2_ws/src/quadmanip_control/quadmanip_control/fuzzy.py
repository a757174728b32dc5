"""Mamdani fuzzy engine: triangular partitions, min-max inference, defuzzification.

Used by DFLC (paper section IV: three sets N Z P per universe) and FMRLC
(section V: eleven sets, learned output centres).  All universes here are
normalised; the controllers apply the scaling gains (K_e, K_c, K_u or g_e,
g_c, g_u) around this engine.

Sets are symmetric triangles with 50 % overlap: set i peaks at centre c_i and
its feet sit on the neighbouring centres, so for any input at most two sets
are active and their memberships sum to one.  A two-input inference therefore
fires at most four rules, whatever the size of the rule base (O(1)).

Defuzzification (all exact, none sampled):

* ``"cog"``: centre of gravity of the max-union of the output triangles, each
  clipped at its rule's firing level (min implication, max aggregation): the
  textbook Mamdani COG the paper names.
* ``"sum_cog"``: Passino's "COG" (Passino & Yurkovich 1998, eq. 2.14):
  sum_i b_i * area_i / sum_i area_i, one term per fired rule, so overlapping
  areas count twice.  Cheaper; what FMRLC uses.
* ``"centre_average"``: sum_i b_i * mu_i / sum_i mu_i over fired rules.

The per-step arithmetic (fuzzification, inference, the union COG) lives in
``@kernel`` functions of floats and float arrays, so a controller step costs
one compiled call per FLC; the classes validate and hold the arrays.
"""

from __future__ import annotations

import itertools
import math
from typing import Sequence, Tuple

import numpy as np

from quadmanip_control.jit import kernel


class FuzzyError(ValueError):
    """A fuzzy set, partition, rule base or input broke a rule; the message says which."""


def _finite(value, name: str) -> float:
    if isinstance(value, bool):
        raise FuzzyError(f"{name}: expected a number, got {value!r}")
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise FuzzyError(f"{name}: expected a number, got {value!r}") from None
    if not math.isfinite(value):
        raise FuzzyError(f"{name}: must be finite, got {value!r}")
    return value


@kernel
def fuzzify(centres, uniform, inv_step, x):
    """Active sets of ``x`` in the partition ``centres``: (i, n, mu_i, mu_i+1).

    n = 2: sets i and i+1 with memberships mu_i, mu_i+1 (they sum to one);
    n = 1: set i alone, membership 1 (saturated, or exactly on a centre);
    n = 0: x is not finite (the caller raises). ``uniform`` (equal spacing,
    1/spacing = ``inv_step``) finds the cell by one division instead of a search.
    """
    n = centres.shape[0]
    if not -math.inf < x < math.inf:  # also rejects NaN
        return 0, 0, 0.0, 0.0
    if x <= centres[0]:
        return 0, 1, 1.0, 0.0
    if x >= centres[n - 1]:
        return n - 1, 1, 1.0, 0.0
    if uniform:
        position = (x - centres[0]) * inv_step
        i = int(position)
        if i > n - 2:  # rounding just below the last centre
            i = n - 2
        frac = position - i
    else:
        i = 0
        while centres[i + 1] <= x:  # the last centre <= x (bisect_right - 1)
            i += 1
        frac = (x - centres[i]) / (centres[i + 1] - centres[i])
    if frac <= 0.0:
        return i, 1, 1.0, 0.0
    if frac >= 1.0:
        return i + 1, 1, 1.0, 0.0
    return i, 2, 1.0 - frac, frac


class TriangularPartition:
    """Triangles peaking at ``centers`` with feet on the neighbouring centres.

    The first and last sets saturate: their membership is 1 beyond the
    outermost centres, so an input outside the universe counts as fully
    N (or fully P) rather than as nothing.
    """

    def __init__(self, centers: Sequence[float]):
        try:
            values = tuple(_finite(c, f"centers[{i}]") for i, c in enumerate(centers))
        except TypeError:
            raise FuzzyError(f"centers: expected a sequence of numbers, got {centers!r}") from None
        if len(values) < 2:
            raise FuzzyError(f"centers: need at least 2 centres, got {len(values)}")
        for i in range(1, len(values)):
            if not values[i] > values[i - 1]:
                raise FuzzyError(f"centers: must be strictly increasing, but centers[{i}]={values[i]!r} "
                                 f"<= centers[{i - 1}]={values[i - 1]!r}")
        self.centers = values
        self.n = len(values)
        self._low, self._high = values[0], values[-1]
        step = (self._high - self._low) / (self.n - 1)
        # Uniform spacing lets active() find the cell by one division instead of a bisection.
        self._uniform = all(abs((values[i + 1] - values[i]) - step) <= 1e-12 * max(1.0, abs(step))
                            for i in range(self.n - 1))
        self._inv_step = 1.0 / step
        self.centre_array = np.array(values)  # what the kernels read

    @classmethod
    def uniform(cls, n: int, low: float = -1.0, high: float = 1.0) -> "TriangularPartition":
        if isinstance(n, bool) or not isinstance(n, int) or n < 2:
            raise FuzzyError(f"n: expected an integer >= 2, got {n!r}")
        low, high = _finite(low, "low"), _finite(high, "high")
        if not high > low:
            raise FuzzyError(f"high: must be > low ({low!r}), got {high!r}")
        step = (high - low) / (n - 1)
        return cls([low + i * step for i in range(n - 1)] + [high])

    def active(self, x: float) -> Tuple[Tuple[int, float], ...]:
        """The sets with membership > 0 at ``x``: ``((i, mu_i), (i+1, 1-mu_i))`` or ``((i, 1.0),)``."""
        if not -math.inf < x < math.inf:  # also rejects NaN
            raise FuzzyError(f"input: must be finite, got {x!r}")
        i, n, mu_i, mu_next = fuzzify(self.centre_array, self._uniform, self._inv_step, float(x))
        return ((i, mu_i),) if n == 1 else ((i, mu_i), (i + 1, mu_next))

    def membership(self, i: int, x: float) -> float:
        """Membership of ``x`` in set ``i`` (0 where the set is not active)."""
        if not 0 <= i < self.n:
            raise FuzzyError(f"set index: must be in [0, {self.n - 1}], got {i!r}")
        for j, mu in self.active(x):
            if j == i:
                return mu
        return 0.0

    def __repr__(self) -> str:
        return f"TriangularPartition({list(self.centers)!r})"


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
        centers[i] = _finite(centers[i], f"centers[{i}]")
        half_widths[i] = _finite(half_widths[i], f"half_widths[{i}]")
        if half_widths[i] <= 0.0:
            raise FuzzyError(f"half_widths[{i}]: must be > 0, got {half_widths[i]!r}")
        levels[i] = _finite(levels[i], f"levels[{i}]")
        if not 0.0 <= levels[i] <= 1.0:
            raise FuzzyError(f"levels[{i}]: must be in [0, 1], got {levels[i]!r}")
    if max(levels) <= 0.0:
        raise FuzzyError("levels: all zero, the output set is empty and has no centre of gravity")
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
def _cog_union_equal_width(centers, levels, k, h):
    """Exact COG of the max-union of the first ``k`` clipped triangles, all of half-width ``h``.

    Inclusion-exclusion: integral(max f_i) = sum over non-empty subsets S of
    (-1)^(|S|+1) integral(min_{i in S} f_i).  With equal slopes the minimum of
    tents is 1 - max_i |y - c_i| / h, i.e. a tent centred midway between the
    extreme centres of S, of half-width h' = h - s/2 (s their spread) and peak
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
    """Exact centre of gravity of max_i min(level_i, triangle_i(y)).

    Triangles are symmetric, of height 1, centred at ``centers`` with
    ``half_widths``.  Sets with the same centre and width merge (max of their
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
        return float(_cog_union_equal_width(np.array([c for c, _ in keys]), np.array([merged[k] for k in keys]),
                                            len(keys), widths.pop()))
    return _cog_union_sweep([c for c, _ in keys], [h for _, h in keys], [merged[k] for k in keys])


DEFUZZIFICATIONS = ("cog", "centre_average", "sum_cog")


@kernel
def _infer(table, e_centres, e_uniform, e_inv_step, c_centres, c_uniform, c_inv_step, h, mode, e, c):
    """MamdaniPD.infer on arrays; ``mode`` indexes DEFUZZIFICATIONS; NaN if e or c is not finite."""
    i, n_e, mu_e0, mu_e1 = fuzzify(e_centres, e_uniform, e_inv_step, e)
    j, n_c, mu_c0, mu_c1 = fuzzify(c_centres, c_uniform, c_inv_step, c)
    if n_e == 0 or n_c == 0:
        return math.nan
    if mode == 0:  # cog: distinct output centres in firing order, each at its max level (max aggregation)
        centres = np.empty(4)
        levels = np.empty(4)
        k = 0
        for a in range(n_e):
            mu_e = mu_e0 if a == 0 else mu_e1
            for b in range(n_c):
                mu_c = mu_c0 if b == 0 else mu_c1
                level = mu_e if mu_e < mu_c else mu_c
                centre = table[i + a, j + b]
                found = False
                for s in range(k):
                    if centres[s] == centre:
                        found = True
                        if level > levels[s]:
                            levels[s] = level
                        break
                if not found and level > 0.0:
                    centres[k] = centre
                    levels[k] = level
                    k += 1
        if k == 1:
            return centres[0]
        return _cog_union_equal_width(centres, levels, k, h)
    num, den = weighted_rule_sums(table, i, n_e, mu_e0, mu_e1, j, n_c, mu_c0, mu_c1, mode == 2)
    return num / den


@kernel
def weighted_rule_sums(table, i, n_i, mu_i0, mu_i1, j, n_j, mu_j0, mu_j1, by_area):
    """(sum b w, sum w) over the fired rules: e-sets i (, i+1), c-sets j (, j+1), min premise.

    ``table[i, j]`` is the output centre b of rule (i, j). The weight w is the
    firing level mu (centre average) or, with ``by_area``, the clipped
    triangle's area over its base w (mu - mu^2/2, ``clipped_triangle_area``;
    the common base cancels): the sum-COG of Passino that FMRLC uses too.
    The caller divides, so it chooses the rounding (e.g. scale * num / den).
    """
    num = den = 0.0
    for a in range(n_i):
        mu_e = mu_i0 if a == 0 else mu_i1
        for b in range(n_j):
            mu_c = mu_j0 if b == 0 else mu_j1
            level = mu_e if mu_e < mu_c else mu_c
            weight = level - 0.5 * level * level if by_area else level
            num += table[i + a, j + b] * weight
            den += weight
    return num, den


class MamdaniPD:
    """Two-input (error e, error rate c) Mamdani controller on normalised universes.

    Rule (i, j): IF e is E_i AND c is C_j THEN u is U_ij, where U_ij is a
    symmetric triangle of half-width ``output_half_width`` centred at
    ``rule_output_centers[i][j]``.  Premise and implication use min,
    aggregation max.  Inputs beyond the outermost centres saturate.
    """

    def __init__(self, e_partition: TriangularPartition, c_partition: TriangularPartition,
                 rule_output_centers, output_half_width: float, defuzzification: str = "cog"):
        for name, part in (("e_partition", e_partition), ("c_partition", c_partition)):
            if not isinstance(part, TriangularPartition):
                raise FuzzyError(f"{name}: expected a TriangularPartition, got {type(part).__name__}")
        try:
            rows = [list(row) for row in rule_output_centers]
        except TypeError:
            raise FuzzyError("rule_output_centers: expected a table (sequence of rows)") from None
        if len(rows) != e_partition.n:
            raise FuzzyError(f"rule_output_centers: need {e_partition.n} rows (one per error set), got {len(rows)}")
        for i, row in enumerate(rows):
            if len(row) != c_partition.n:
                raise FuzzyError(f"rule_output_centers[{i}]: need {c_partition.n} entries "
                                 f"(one per error-rate set), got {len(row)}")
            rows[i] = [_finite(v, f"rule_output_centers[{i}][{j}]") for j, v in enumerate(row)]
        h = _finite(output_half_width, "output_half_width")
        if h <= 0.0:
            raise FuzzyError(f"output_half_width: must be > 0, got {output_half_width!r}")
        if defuzzification not in DEFUZZIFICATIONS:
            raise FuzzyError(f"defuzzification: must be one of {DEFUZZIFICATIONS}, got {defuzzification!r}")
        self.e_partition = e_partition
        self.c_partition = c_partition
        self.rule_output_centers = tuple(tuple(row) for row in rows)
        self.output_half_width = h
        self.defuzzification = defuzzification
        self._table = np.array(self.rule_output_centers)  # what the kernel reads
        self._mode = DEFUZZIFICATIONS.index(defuzzification)

    def fired_rules(self, e_normalised: float, c_normalised: float):
        """The fired rules as ``((i, j), level)``, level = min(mu_Ei(e), mu_Cj(c)) > 0."""
        return [((i, j), mu_e if mu_e < mu_c else mu_c)
                for i, mu_e in self.e_partition.active(e_normalised)
                for j, mu_c in self.c_partition.active(c_normalised)]

    def infer(self, e_normalised: float, c_normalised: float) -> float:
        """Crisp normalised output u for normalised inputs (e, c)."""
        e, c = self.e_partition, self.c_partition
        u = _infer(self._table, e.centre_array, e._uniform, e._inv_step, c.centre_array, c._uniform, c._inv_step,
                   self.output_half_width, self._mode, float(e_normalised), float(c_normalised))
        if u != u:
            for x in (e_normalised, c_normalised):
                if not -math.inf < x < math.inf:
                    raise FuzzyError(f"input: must be finite, got {x!r}")
        return u


def pd_rule_table(n_e: int = 3, n_c: int = 3):
    """The standard PD-like rule table on index grids: u index = sat(i + j).

    Indices run symmetric about zero (-1, 0, 1 for three sets); the output
    centre is sat[-1,1]((i + j) / half), half = (n_e - 1) / 2, so with three
    sets per universe it is N Z P as sat(e + c).
    """
    if n_e % 2 == 0 or n_c % 2 == 0:
        raise FuzzyError(f"pd_rule_table: need odd numbers of sets, got {n_e}, {n_c}")
    half_e, half_c = (n_e - 1) // 2, (n_c - 1) // 2
    half = max(half_e, 1)
    return tuple(tuple(max(-1.0, min(1.0, (i + j) / half)) for j in range(-half_c, half_c + 1))
                 for i in range(-half_e, half_e + 1))


class FLCGains:
    """Scaling factors of one PD-like FLC (paper section IV, Table I).

    ``k_e`` maps the error to the normalised error universe [-1, 1], ``k_c``
    the error rate to [-3, 3], ``k_u`` the normalised output to the channel's
    units (all in SI units of the channel: m, rad, N, N m).
    """

    __slots__ = ("k_e", "k_c", "k_u")

    def __init__(self, k_e: float, k_c: float, k_u: float):
        for name, value in (("k_e", k_e), ("k_c", k_c), ("k_u", k_u)):
            value = _finite(value, name)
            if value <= 0.0:
                raise FuzzyError(f"{name}: must be > 0, got {value!r}")
            setattr(self, name, value)

    @classmethod
    def coerce(cls, value, name: str = "gains") -> "FLCGains":
        """Accept FLCGains, a (k_e, k_c, k_u) sequence or a mapping with those keys."""
        if isinstance(value, cls):
            return value
        try:
            if isinstance(value, dict):
                unknown = sorted(set(value) - set(cls.__slots__))
                if unknown:
                    raise FuzzyError(f"{name}: unknown key(s) {unknown}; expected k_e, k_c, k_u")
                return cls(value["k_e"], value["k_c"], value["k_u"])
            k_e, k_c, k_u = value
            return cls(k_e, k_c, k_u)
        except KeyError as error:
            raise FuzzyError(f"{name}: missing key {error.args[0]!r}") from None
        except FuzzyError as error:
            raise FuzzyError(f"{name}: {error}") from None
        except (TypeError, ValueError):
            raise FuzzyError(f"{name}: expected [k_e, k_c, k_u] or a mapping of them, got {value!r}") from None

    def __repr__(self) -> str:
        return f"FLCGains(k_e={self.k_e!r}, k_c={self.k_c!r}, k_u={self.k_u!r})"


ERROR_UNIVERSE = 1.0  # normalised error universe [-1, 1], paper section IV
RATE_UNIVERSE = 3.0  # normalised error-rate universe [-3, 3], paper section IV


def section_iv_engine(defuzzification: str = "cog") -> MamdaniPD:
    """The paper's DFLC engine: N Z P on e in [-1, 1], on c in [-3, 3] and on u in [-1, 1].

    The 3x3 rule base is the standard PD-like table u = sat(e + c):
    the paper takes it from its ref. [12], which could not be found.
    """
    return MamdaniPD(TriangularPartition.uniform(3, -ERROR_UNIVERSE, ERROR_UNIVERSE),
                     TriangularPartition.uniform(3, -RATE_UNIVERSE, RATE_UNIVERSE),
                     pd_rule_table(3, 3), output_half_width=1.0, defuzzification=defuzzification)


class ScaledFLC:
    """One PD-like FLC with its scaling: u = K_u * FLC(sat(K_e e), sat(K_c c))."""

    def __init__(self, gains, engine: MamdaniPD = None):
        self.gains = FLCGains.coerce(gains)
        self.engine = engine if engine is not None else section_iv_engine()
        self.e_normalised = 0.0  # last normalised inputs, for diagnostics
        self.c_normalised = 0.0

    def __call__(self, e: float, c: float) -> float:
        g = self.gains
        en = g.k_e * e
        en = ERROR_UNIVERSE if en > ERROR_UNIVERSE else (-ERROR_UNIVERSE if en < -ERROR_UNIVERSE else en)
        cn = g.k_c * c
        cn = RATE_UNIVERSE if cn > RATE_UNIVERSE else (-RATE_UNIVERSE if cn < -RATE_UNIVERSE else cn)
        self.e_normalised, self.c_normalised = en, cn
        return g.k_u * self.engine.infer(en, cn)
