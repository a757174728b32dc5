"""Triangular fuzzy partitions and fuzzification, the input side of every FLC of the bench.

Sets are symmetric triangles with 50 % overlap: set i peaks at center c_i and
its feet sit on the neighbouring centers, so for any input at most two sets
are active and their memberships sum to one. A two-input inference therefore
fires at most four rules, whatever the size of the rule base (O(1)).
"""

from __future__ import annotations

import math
from typing import Sequence, Tuple

import numpy as np

from quadmanip_common.jit import kernel
from quadmanip_common.validation import finite_number


class FuzzyError(ValueError):
    """A fuzzy set, partition, rule base or input broke a rule; the message says which."""


@kernel
def fuzzify(centers, uniform, inv_step, x):
    """Active sets of ``x`` in the partition ``centers``: (i, n, mu_i, mu_i+1).

    n = 2: sets i and i+1 with memberships mu_i, mu_i+1 (they sum to one);
    n = 1: set i alone, membership 1 (saturated, or exactly on a center);
    n = 0: x is not finite (the caller raises). ``uniform`` (equal spacing,
    1/spacing = ``inv_step``) finds the cell by one division instead of a search.
    """
    n = centers.shape[0]
    if not -math.inf < x < math.inf:  # also rejects NaN
        return 0, 0, 0.0, 0.0
    if x <= centers[0]:
        return 0, 1, 1.0, 0.0
    if x >= centers[n - 1]:
        return n - 1, 1, 1.0, 0.0
    if uniform:
        position = (x - centers[0]) * inv_step
        i = int(position)
        if i > n - 2:  # rounding just below the last center
            i = n - 2
        frac = position - i
    else:
        i = 0
        while centers[i + 1] <= x:  # the last center <= x (bisect_right - 1)
            i += 1
        frac = (x - centers[i]) / (centers[i + 1] - centers[i])
    if frac <= 0.0:
        return i, 1, 1.0, 0.0
    if frac >= 1.0:
        return i + 1, 1, 1.0, 0.0
    return i, 2, 1.0 - frac, frac

class TriangularPartition:
    """Triangles peaking at ``centers`` with feet on the neighbouring centers.

    The first and last sets saturate: their membership is 1 beyond the
    outermost centers, so an input outside the universe counts as fully
    N (or fully P) rather than as nothing.
    """

    def __init__(self, centers: Sequence[float]):
        try:
            values = tuple(finite_number(c, f"centers[{i}]", FuzzyError) for i, c in enumerate(centers))
        except TypeError:
            raise FuzzyError(f"centers: expected a sequence of numbers, got {centers!r}") from None
        if len(values) < 2:
            raise FuzzyError(f"centers: need at least 2 centers, got {len(values)}")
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
        self.center_array = np.array(values)  # what the kernels read

    @classmethod
    def uniform(cls, n: int, low: float = -1.0, high: float = 1.0) -> "TriangularPartition":
        if isinstance(n, bool) or not isinstance(n, int) or n < 2:
            raise FuzzyError(f"n: expected an integer >= 2, got {n!r}")
        low, high = finite_number(low, "low", FuzzyError), finite_number(high, "high", FuzzyError)
        if not high > low:
            raise FuzzyError(f"high: must be > low ({low!r}), got {high!r}")
        step = (high - low) / (n - 1)
        return cls([low + i * step for i in range(n - 1)] + [high])

    def active(self, x: float) -> Tuple[Tuple[int, float], ...]:
        """The sets with membership > 0 at ``x``: ``((i, mu_i), (i+1, 1-mu_i))`` or ``((i, 1.0),)``."""
        if not -math.inf < x < math.inf:  # also rejects NaN
            raise FuzzyError(f"input: must be finite, got {x!r}")
        i, n, mu_i, mu_next = fuzzify(self.center_array, self._uniform, self._inv_step, float(x))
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
