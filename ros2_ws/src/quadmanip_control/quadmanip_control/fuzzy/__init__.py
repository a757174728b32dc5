"""The Mamdani fuzzy engine both fuzzy laws use (DFLC and FMRLC).

- ``partition``: triangular partitions with 50 % overlap and fuzzification;
- ``defuzzification``: exact centers of gravity of clipped triangles;
- ``mamdani``: two-input min-max inference, ``MamdaniPD``, the PD-like rule table;
- ``pd_flc``: the paper's section IV FLC with its scaling factors K_e, K_c, K_u.

All universes are normalised; the laws apply the scaling gains (K_e, K_c, K_u
or g_e, g_c, g_u) around this engine.
"""

from quadmanip_control.fuzzy.defuzzification import (DEFUZZIFICATIONS, clipped_triangle_area, cog_of_sum,
                                                      cog_of_union)
from quadmanip_control.fuzzy.mamdani import (MamdaniPD, pd_rule_table, scaled_weighted_average,
                                             weighted_rule_sums)
from quadmanip_control.fuzzy.partition import FuzzyError, TriangularPartition, fuzzify
from quadmanip_control.fuzzy.pd_flc import ERROR_UNIVERSE, RATE_UNIVERSE, FLCGains, ScaledFLC, section_iv_engine

__all__ = ["DEFUZZIFICATIONS", "ERROR_UNIVERSE", "RATE_UNIVERSE", "FLCGains", "FuzzyError", "MamdaniPD",
           "ScaledFLC", "TriangularPartition", "clipped_triangle_area", "cog_of_sum", "cog_of_union", "fuzzify",
           "pd_rule_table", "scaled_weighted_average", "section_iv_engine", "weighted_rule_sums"]
