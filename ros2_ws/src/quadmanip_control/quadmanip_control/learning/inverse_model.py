"""The FMRLC fuzzy inverse model: what input change would cancel the reference-model error."""

from __future__ import annotations

from quadmanip_control.fuzzy import MamdaniPD, TriangularPartition, pd_rule_table
from quadmanip_control.learning.layout import N_SETS


class InverseModel:
    """Fuzzy inverse model: y_e, y_c -> p, the input change that would cancel y_e.

    Inputs y_e = y_m - y and y_c = (y_e(k) - y_e(k-1))/T scaled by g_ye, g_yc;
    11 sets each; rule (i, j), i, j in -5..5, has output center
    sat[-1,1]((i + j)/5). The sign is positive: every channel's u raises its
    y (thrust raises Z, Ta1 raises phi, ...), so y below y_m (y_e > 0) asks
    for more u. That table is the PD-like table on 11 sets
    (``fuzzy.pd_rule_table(11, 11)``). Min premise and implication, Passino's
    sum-COG (the engine's ``MamdaniPD``); p = g_p * COG.
    """

    def __init__(self, g_ye: float, g_yc: float, g_p: float, partition: TriangularPartition):
        self.g_ye = float(g_ye)
        self.g_yc = float(g_yc)
        self.g_p = float(g_p)
        self.engine = MamdaniPD(partition, partition, pd_rule_table(N_SETS, N_SETS),
                                output_half_width=partition.centers[1] - partition.centers[0],
                                defuzzification="sum_cog")

    @property
    def centers(self):
        """The fixed rule base, (11, 11), [y_e-set, y_c-set], normalised."""
        return self.engine.rules

    def output(self, y_e: float, y_c: float) -> float:
        return float(self.engine.infer(y_e * self.g_ye, y_c * self.g_yc, self.g_p))
