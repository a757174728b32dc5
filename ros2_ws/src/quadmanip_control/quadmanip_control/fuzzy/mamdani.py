"""Two-input Mamdani inference (min premise and implication, max aggregation) on normalised universes.

One engine for both fuzzy laws: DFLC's PD-like FLCs (three sets N Z P per
universe, exact union COG) and FMRLC's learned controllers and fuzzy inverse
models (eleven sets, Passino's sum-COG), see ``quadmanip_control.learning``.
The per-step arithmetic (fuzzification, inference, defuzzification) lives in
``@kernel`` functions of floats and float arrays, so one inference costs one
compiled call; the class validates and holds the arrays.
"""

from __future__ import annotations

import math

import numpy as np

from quadmanip_common.jit import kernel
from quadmanip_common.validation import finite_number
from quadmanip_control.fuzzy.defuzzification import DEFUZZIFICATIONS, cog_of_union_equal_width
from quadmanip_control.fuzzy.partition import FuzzyError, TriangularPartition, fuzzify


@kernel
def weighted_rule_sums(table, i, n_i, mu_i0, mu_i1, j, n_j, mu_j0, mu_j1, by_area):
    """(sum b w, sum w) over the fired rules: e-sets i (, i+1), c-sets j (, j+1), min premise.

    ``table[i, j]`` is the output center b of rule (i, j). The weight w is the
    firing level mu (center average) or, with ``by_area``, the clipped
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

@kernel
def scaled_weighted_average(table, i, n_i, mu_i0, mu_i1, j, n_j, mu_j0, mu_j1, by_area, scale):
    """scale * (sum b w) / (sum w) over the fired rules (``weighted_rule_sums``), in that rounding order.

    With ``by_area`` it is scale times Passino's sum-COG, as FMRLC's learned
    controller (scale g_u) and inverse model (scale g_p) compute it.
    """
    num, den = weighted_rule_sums(table, i, n_i, mu_i0, mu_i1, j, n_j, mu_j0, mu_j1, by_area)
    return scale * num / den


@kernel
def _infer(table, e_centers, e_uniform, e_inv_step, c_centers, c_uniform, c_inv_step, h, mode, scale, e, c):
    """MamdaniPD.infer on arrays: scale * u; ``mode`` indexes DEFUZZIFICATIONS; NaN if e or c is not finite."""
    i, n_e, mu_e0, mu_e1 = fuzzify(e_centers, e_uniform, e_inv_step, e)
    j, n_c, mu_c0, mu_c1 = fuzzify(c_centers, c_uniform, c_inv_step, c)
    if n_e == 0 or n_c == 0:
        return math.nan
    if mode == 0:  # cog: distinct output centers in firing order, each at its max level (max aggregation)
        centers = np.empty(4)
        levels = np.empty(4)
        k = 0
        for a in range(n_e):
            mu_e = mu_e0 if a == 0 else mu_e1
            for b in range(n_c):
                mu_c = mu_c0 if b == 0 else mu_c1
                level = mu_e if mu_e < mu_c else mu_c
                center = table[i + a, j + b]
                found = False
                for s in range(k):
                    if centers[s] == center:
                        found = True
                        if level > levels[s]:
                            levels[s] = level
                        break
                if not found and level > 0.0:
                    centers[k] = center
                    levels[k] = level
                    k += 1
        if k == 1:
            return scale * centers[0]
        return scale * cog_of_union_equal_width(centers, levels, k, h)
    return scaled_weighted_average(table, i, n_e, mu_e0, mu_e1, j, n_c, mu_c0, mu_c1, mode == 2, scale)

class MamdaniPD:
    """Two-input (error e, error rate c) Mamdani controller on normalised universes.

    Rule (i, j): IF e is E_i AND c is C_j THEN u is U_ij, where U_ij is a
    symmetric triangle of half-width ``output_half_width`` centered at
    ``rules[i, j]``.  Premise and implication use min, aggregation max.
    Inputs beyond the outermost centers saturate.

    ``rules`` is a float array that may be changed in place (FMRLC's
    knowledge-base modifier learns it); every inference reads it as it stands.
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
            rows[i] = [finite_number(v, f"rule_output_centers[{i}][{j}]", FuzzyError) for j, v in enumerate(row)]
        h = finite_number(output_half_width, "output_half_width", FuzzyError)
        if h <= 0.0:
            raise FuzzyError(f"output_half_width: must be > 0, got {output_half_width!r}")
        if defuzzification not in DEFUZZIFICATIONS:
            raise FuzzyError(f"defuzzification: must be one of {DEFUZZIFICATIONS}, got {defuzzification!r}")
        self.e_partition = e_partition
        self.c_partition = c_partition
        self.rules = np.array(rows, dtype=float)  # [e-set, c-set] -> output center; what the kernel reads
        self.output_half_width = h
        self.defuzzification = defuzzification
        self._mode = DEFUZZIFICATIONS.index(defuzzification)

    @property
    def rule_output_centers(self):
        """The rule base as it stands, a tuple of rows."""
        return tuple(tuple(float(v) for v in row) for row in self.rules)

    def fired_rules(self, e_normalised: float, c_normalised: float):
        """The fired rules as ``((i, j), level)``, level = min(mu_Ei(e), mu_Cj(c)) > 0."""
        return [((i, j), mu_e if mu_e < mu_c else mu_c)
                for i, mu_e in self.e_partition.active(e_normalised)
                for j, mu_c in self.c_partition.active(c_normalised)]

    def infer(self, e_normalised: float, c_normalised: float, scale: float = 1.0) -> float:
        """Crisp output ``scale * u`` for normalised inputs (e, c); u is normalised."""
        e, c = self.e_partition, self.c_partition
        u = _infer(self.rules, e.center_array, e._uniform, e._inv_step, c.center_array, c._uniform, c._inv_step,
                   self.output_half_width, self._mode, float(scale), float(e_normalised), float(c_normalised))
        if u != u:
            for x in (e_normalised, c_normalised):
                if not -math.inf < x < math.inf:
                    raise FuzzyError(f"input: must be finite, got {x!r}")
        return u


def pd_rule_table(n_e: int = 3, n_c: int = 3):
    """The standard PD-like rule table on index grids: u index = sat(i + j).

    Indices run symmetric about zero (-1, 0, 1 for three sets); the output
    center is sat[-1,1]((i + j) / half), half = (n_e - 1) / 2, so with three
    sets per universe it is N Z P as sat(e + c).
    """
    if n_e % 2 == 0 or n_c % 2 == 0:
        raise FuzzyError(f"pd_rule_table: need odd numbers of sets, got {n_e}, {n_c}")
    half_e, half_c = (n_e - 1) // 2, (n_c - 1) // 2
    half = max(half_e, 1)
    return tuple(tuple(max(-1.0, min(1.0, (i + j) / half)) for j in range(-half_c, half_c + 1))
                 for i in range(-half_e, half_e + 1))
