"""The FMRLC knowledge-base modifier: moves the rules that fired d steps ago by p(k)."""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from quadmanip_common.jit import kernel
from quadmanip_control.learning.errors import FmrlcError
from quadmanip_control.learning.fuzzy_controller import FuzzyController
from quadmanip_control.learning.layout import Active, kernel_sets


class KnowledgeBaseModifier:
    """Shifts the centers of the rules that fired d steps ago by p(k).

    p is in plant-input units (as the inverse model gives it); the rule base is
    normalised, so each center moves by p/g_u, i.e. that rule's own output
    moves by exactly p (Passino's code keeps the rules in plant units and adds
    p; this is the same). Every rule with a non-zero premise moves by the full
    amount, unweighted, as Passino does. Dead-band: |p| < deadband * g_p
    (Passino: 0.01) -> no change, which stops drift once y follows y_m.

    ``center_limit`` (normalised; None = unbounded, as in Passino's code) keeps
    every center inside [-center_limit, center_limit]. With 1.0 the centers
    stay in the output universe [-1, 1] the paper gives (V.A), so |u| <= g_u:
    without it a rule that keeps firing while the actuator saturates is pushed
    further at every step (windup) and never comes back.
    """

    def __init__(self, controller: FuzzyController, delay_steps: int, deadband: float, g_p: float,
                 center_limit: Optional[float] = None, history: Optional[np.ndarray] = None):
        if not (isinstance(delay_steps, int) and delay_steps >= 1):
            raise FmrlcError(f"d: must be an integer >= 1 (steps), got {delay_steps!r}")
        if center_limit is not None and not center_limit > 0.0:
            raise FmrlcError(f"center_limit: must be > 0 or None, got {center_limit!r}")
        self._controller = controller
        self.d = delay_steps
        self.threshold = float(deadband) * float(g_p)
        self.center_limit = None if center_limit is None else float(center_limit)
        # The rules fired at the last d steps, a ring of (i, n_i, j, n_j): e-sets i (, i+1), c-sets j (, j+1).
        self._fired = np.zeros((delay_steps, 4), dtype=np.int64)
        self._history = np.zeros(2) if history is None else history  # entries remembered, next slot

    @property
    def _limit(self) -> float:
        return math.inf if self.center_limit is None else self.center_limit  # inf clips nothing

    def remember(self, active_e: Active, active_c: Active) -> None:
        """Record the rules that fired at this step (call after ``modify``)."""
        i, n_i, _, _ = kernel_sets(active_e)
        j, n_j, _, _ = kernel_sets(active_c)
        remember_fired_rules(self._fired, self._history, self.d, i, n_i, j, n_j)

    def modify(self, p: float) -> float:
        """Apply p(k) to the rules that fired at step k - d; return the p applied."""
        return float(modify_fired_rules(self._controller.centers, self._fired, self._history, self.d, self.threshold,
                             self._controller.g_u, self._limit, float(p)))

    def reset(self) -> None:
        self._fired[:] = 0
        self._history[:] = 0.0


@kernel
def remember_fired_rules(fired, history, d, i, n_i, j, n_j):
    """Put the rules fired now in the ring, over the oldest entry once d are kept."""
    slot = int(history[1])
    fired[slot, 0], fired[slot, 1], fired[slot, 2], fired[slot, 3] = i, n_i, j, n_j
    history[1] = (slot + 1) % d
    if history[0] < d:
        history[0] += 1.0


@kernel
def modify_fired_rules(rules, fired, history, d, threshold, g_u, limit, p):
    """KnowledgeBaseModifier.modify on arrays: shift the rules fired at k - d (the oldest entry) by p/g_u."""
    if abs(p) < threshold:
        return 0.0
    if history[0] < d:  # fewer than d steps so far: no rule to blame
        return p
    slot = int(history[1])
    i, n_i, j, n_j = fired[slot, 0], fired[slot, 1], fired[slot, 2], fired[slot, 3]
    shift = p / g_u
    for a in range(n_i):
        for b in range(n_j):
            value = rules[i + a, j + b] + shift
            rules[i + a, j + b] = limit if value > limit else (-limit if value < -limit else value)
    return p
