"""One learning channel of the FMRLC (paper section V, Fig. 6).

The parts appear in the order Passino's method defines them (Layne & Passino
1993; Passino & Yurkovich, "Fuzzy Control", 1998, ch. 6): the fuzzy
controller, the reference model, the fuzzy inverse model, the knowledge-base
modifier, plus the auto-tuning of the input gains (paper eq. (20), ref. [14]).
:class:`LearningChannel` wires them together for one plant output y
(Z, phi, theta, psi, theta1 or theta2) and one plant input u.

All universes of discourse are normalised to [-1, 1] (paper V.A): 11 uniform
triangular sets per input, centres -1, -0.8, ..., 1, half-width 0.2, the
outer two saturating beyond +-1. With 50 % overlap at most two sets per input
are active, so at most four rules fire and every step is O(1).
"""

from __future__ import annotations

import math
from collections import deque
from typing import Optional, Sequence, Tuple

import numpy as np

from quadmanip_control.fuzzy import TriangularPartition

N_SETS = 11  # sets per input universe (paper V.A)

# Active sets of one input: ((index, membership), ...), at most two entries.
Active = Tuple[Tuple[int, float], ...]


class FmrlcError(ValueError):
    """An FMRLC parameter, rule base or rule-base file broke a rule; the message names it."""


def _clipped_weight(mu: float) -> float:
    """Area of a symmetric output triangle clipped at level mu, over its base width.

    The area is w (mu - mu^2/2) (``fuzzy.clipped_triangle_area``); every output
    set of one rule base has the same base w, so w cancels in the centre of
    gravity and only this factor matters.
    """
    return mu - 0.5 * mu * mu


class FuzzyController:
    """The direct fuzzy controller whose rule base the FMRLC learns (paper V.A).

    Inputs e and c are scaled by g_e and g_c into [-1, 1]; the crisp output is
    u = g_u * COG, where COG is the centre of gravity of the (summed) clipped
    output triangles of the fired rules, min premise and min implication.
    ``centers[i][j]`` is the normalised output-set centre of the rule whose
    premise is (e-set i, c-set j); all start at zero and learning moves them.
    """

    def __init__(self, g_e: float, g_c: float, g_u: float, partition: TriangularPartition):
        self.g_e = float(g_e)
        self.g_c = float(g_c)
        self.g_u = float(g_u)
        self._partition = partition
        # list of lists: scalar indexing is several times cheaper than numpy's
        self.centers = [[0.0] * N_SETS for _ in range(N_SETS)]

    def output(self, e: float, c: float) -> Tuple[float, Active, Active]:
        """Return (u, active e-sets, active c-sets) for error e and change of error c."""
        active_e = self._partition.active(e * self.g_e)
        active_c = self._partition.active(c * self.g_c)
        num = den = 0.0
        centers = self.centers
        for i, mu_e in active_e:
            row = centers[i]
            for j, mu_c in active_c:
                w = _clipped_weight(mu_e if mu_e < mu_c else mu_c)
                num += row[j] * w
                den += w
        return self.g_u * num / den, active_e, active_c

    def reset(self) -> None:
        for row in self.centers:
            row[:] = [0.0] * N_SETS

    @property
    def rule_base(self) -> np.ndarray:
        """Copy of the normalised output centres, shape (11, 11), [e-set, c-set]."""
        return np.array(self.centers, dtype=float)

    @rule_base.setter
    def rule_base(self, value) -> None:
        array = np.asarray(value, dtype=float)
        if array.shape != (N_SETS, N_SETS):
            raise FmrlcError(f"rule base: expected shape ({N_SETS}, {N_SETS}), got {array.shape}")
        if not np.all(np.isfinite(array)):
            raise FmrlcError("rule base: every centre must be finite")
        self.centers = [list(map(float, row)) for row in array]


class ReferenceModel:
    """First-order reference model y_m/r = 1/(tau_c s + 1), paper eq. (19).

    Discretised with the bilinear (Tustin) transform s -> (2/T)(z-1)/(z+1),
    as in Passino's code:
        y_m(k) = a y_m(k-1) + b (r(k) + r(k-1)),
        a = (2 tau_c - T)/(2 tau_c + T),  b = T/(2 tau_c + T).
    For tau_c < T/2 the bilinear pole a turns negative and y_m rings at the
    Nyquist frequency, which no first-order lag does; so tau_c is raised to
    ``effective_tau_c = max(tau_c, T/2)``. At tau_c = T/2 (Table II's 1 ms for
    phi and theta at our 2 ms period) a = 0 and y_m(k) = (r(k) + r(k-1))/2:
    the model asks for the reference itself, half a sample late, i.e. the
    learning acts on the raw tracking error of that loop.
    """

    def __init__(self, tau_c: float, period_s: float):
        if not tau_c > 0.0:
            raise FmrlcError(f"tau_c: must be > 0 s, got {tau_c!r}")
        self.tau_c = float(tau_c)
        self.effective_tau_c = max(self.tau_c, 0.5 * period_s)
        denominator = 2.0 * self.effective_tau_c + period_s
        self.a = (2.0 * self.effective_tau_c - period_s) / denominator
        self.b = period_s / denominator
        self._y_m: Optional[float] = None
        self._r_prev = 0.0

    def update(self, r: float) -> float:
        if self._y_m is None:  # start at rest on the first reference (steady state)
            self._y_m, self._r_prev = r, r
            return r
        self._y_m = self.a * self._y_m + self.b * (r + self._r_prev)
        self._r_prev = r
        return self._y_m

    def reset(self) -> None:
        self._y_m = None
        self._r_prev = 0.0


class InverseModel:
    """Fuzzy inverse model: y_e, y_c -> p, the input change that would cancel y_e.

    Inputs y_e = y_m - y and y_c = (y_e(k) - y_e(k-1))/T scaled by g_ye, g_yc;
    11 sets each; rule (i, j), i, j in -5..5, has output centre
    sat[-1,1]((i + j)/5). The sign is positive: every channel's u raises its
    y (thrust raises Z, Ta1 raises phi, ...), so y below y_m (y_e > 0) asks
    for more u. Min premise and implication, centre of gravity; p = g_p * COG.
    """

    def __init__(self, g_ye: float, g_yc: float, g_p: float, partition: TriangularPartition):
        self.g_ye = float(g_ye)
        self.g_yc = float(g_yc)
        self.g_p = float(g_p)
        self._partition = partition
        self.centers = [[min(1.0, max(-1.0, (i + j - 2 * (N_SETS // 2)) / 5.0)) for j in range(N_SETS)]
                        for i in range(N_SETS)]

    def output(self, y_e: float, y_c: float) -> float:
        num = den = 0.0
        centers = self.centers
        active_c = self._partition.active(y_c * self.g_yc)
        for i, mu_e in self._partition.active(y_e * self.g_ye):
            row = centers[i]
            for j, mu_c in active_c:
                w = _clipped_weight(mu_e if mu_e < mu_c else mu_c)
                num += row[j] * w
                den += w
        return self.g_p * num / den


class KnowledgeBaseModifier:
    """Shifts the centres of the rules that fired d steps ago by p(k).

    p is in plant-input units (as the inverse model gives it); the rule base is
    normalised, so each centre moves by p/g_u, i.e. that rule's own output
    moves by exactly p (Passino's code keeps the rules in plant units and adds
    p; this is the same). Every rule with a non-zero premise moves by the full
    amount, unweighted, as Passino does. Dead-band: |p| < deadband * g_p
    (Passino: 0.01) -> no change, which stops drift once y follows y_m.

    ``center_limit`` (normalised; None = unbounded, as in Passino's code) keeps
    every centre inside [-center_limit, center_limit]. With 1.0 the centres
    stay in the output universe [-1, 1] the paper gives (V.A), so |u| <= g_u:
    without it a rule that keeps firing while the actuator saturates is pushed
    further at every step (windup) and never comes back.
    """

    def __init__(self, controller: FuzzyController, delay_steps: int, deadband: float, g_p: float,
                 center_limit: Optional[float] = None):
        if not (isinstance(delay_steps, int) and delay_steps >= 1):
            raise FmrlcError(f"d: must be an integer >= 1 (steps), got {delay_steps!r}")
        if center_limit is not None and not center_limit > 0.0:
            raise FmrlcError(f"center_limit: must be > 0 or None, got {center_limit!r}")
        self._controller = controller
        self.d = delay_steps
        self.threshold = float(deadband) * float(g_p)
        self.center_limit = None if center_limit is None else float(center_limit)
        self._history: deque = deque(maxlen=delay_steps)

    def remember(self, active_e: Active, active_c: Active) -> None:
        """Record the rules that fired at this step (call after ``modify``)."""
        self._history.append((active_e, active_c))

    def modify(self, p: float) -> float:
        """Apply p(k) to the rules that fired at step k - d; return the p applied."""
        if abs(p) < self.threshold:
            return 0.0
        if len(self._history) < self.d:  # fewer than d steps so far: no rule to blame
            return p
        active_e, active_c = self._history[0]
        shift = p / self._controller.g_u
        centers = self._controller.centers
        limit = self.center_limit
        for i, _ in active_e:
            row = centers[i]
            for j, _ in active_c:
                value = row[j] + shift
                if limit is not None:
                    value = limit if value > limit else (-limit if value < -limit else value)
                row[j] = value
        return p

    def reset(self) -> None:
        self._history.clear()


class AutoTuner:
    """Input-gain auto-tuning, paper eq. (20): g_e = 1/max|e|, g_c = 1/max|c| over the last T_a.

    Runs at the slower rate the paper requires: the maxima are taken over
    consecutive blocks of n = round(T_a/T) controller steps and the gains are
    replaced once per block, at its end, so each new gain is exactly 1 over the
    maximum of the last T_a seconds (learning, by contrast, runs every step).
    ``e_floor`` and ``c_floor`` bound max|e| and max|c| from below so that a
    vanishing error cannot blow a gain up: g_e <= 1/e_floor, g_c <= 1/c_floor.
    """

    def __init__(self, controller: FuzzyController, window_s: float, period_s: float,
                 e_floor: float, c_floor: float, enabled: bool = True):
        if not window_s > 0.0:
            raise FmrlcError(f"T_a: must be > 0 s, got {window_s!r}")
        if not (e_floor > 0.0 and c_floor > 0.0):
            raise FmrlcError(f"e_floor, c_floor: must be > 0, got {e_floor!r}, {c_floor!r}")
        self._controller = controller
        self.window_steps = max(1, int(round(window_s / period_s)))
        self.e_floor = float(e_floor)
        self.c_floor = float(c_floor)
        self.enabled = bool(enabled)
        self._g_e0, self._g_c0 = controller.g_e, controller.g_c
        self._max_e = self._max_c = 0.0
        self._count = 0

    def observe(self, e: float, c: float) -> None:
        if not self.enabled:
            return
        e, c = abs(e), abs(c)
        if e > self._max_e:
            self._max_e = e
        if c > self._max_c:
            self._max_c = c
        self._count += 1
        if self._count == self.window_steps:
            self._controller.g_e = 1.0 / (self._max_e if self._max_e > self.e_floor else self.e_floor)
            self._controller.g_c = 1.0 / (self._max_c if self._max_c > self.c_floor else self.c_floor)
            self._max_e = self._max_c = 0.0
            self._count = 0

    def reset(self) -> None:
        self._controller.g_e, self._controller.g_c = self._g_e0, self._g_c0
        self._max_e = self._max_c = 0.0
        self._count = 0


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class LearningChannel:
    """Fig. 6 for one output: reference model, fuzzy controller, learning, auto-tuning.

    ``update(r, y)`` runs one step k in Passino's order: y_m(k); e(k), c(k);
    auto-tuner; u(k) from the rule base as it stands; y_e(k), y_c(k), p(k);
    shift the rules that fired at k - d; remember the rules that fired at k.
    With ``wrap_angle`` the errors e and y_e are taken modulo 2 pi (yaw).
    """

    def __init__(self, name: str, period_s: float, *, g_e: float, g_c: float, g_u: float,
                 g_ye: float, g_yc: float, g_p: float, tau_c: float, T_a: float,
                 e_floor: float, c_floor: float, d: int = 1, deadband: float = 0.01,
                 center_limit: Optional[float] = None, auto_tune: bool = True, wrap_angle: bool = False,
                 partition: Optional[TriangularPartition] = None):
        for key, value in (("g_e", g_e), ("g_c", g_c), ("g_u", g_u), ("g_ye", g_ye),
                           ("g_yc", g_yc), ("g_p", g_p)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value <= 0.0:
                raise FmrlcError(f"{name}.{key}: must be a finite number > 0, got {value!r}")
        if not deadband >= 0.0:
            raise FmrlcError(f"{name}.deadband: must be >= 0, got {deadband!r}")
        self.name = name
        self.period_s = float(period_s)
        self.wrap_angle = bool(wrap_angle)
        partition = partition or TriangularPartition.uniform(N_SETS, -1.0, 1.0)
        self.controller = FuzzyController(g_e, g_c, g_u, partition)
        self.reference_model = ReferenceModel(tau_c, period_s)
        self.inverse_model = InverseModel(g_ye, g_yc, g_p, partition)
        self.modifier = KnowledgeBaseModifier(self.controller, d, deadband, g_p, center_limit)
        self.auto_tuner = AutoTuner(self.controller, T_a, period_s, e_floor, c_floor, auto_tune)
        self.learning = True
        self.reset()

    def reset(self) -> None:
        """Forget everything, the learned rules included."""
        self.controller.reset()
        self.reference_model.reset()
        self.modifier.reset()
        self.auto_tuner.reset()
        self._e_prev: Optional[float] = None
        self._y_e_prev: Optional[float] = None
        self.e = self.c = self.u = self.y_m = self.y_e = self.y_c = self.p = 0.0

    def update(self, r: float, y: float) -> float:
        """Return u(k) for reference r(k) and measured output y(k)."""
        inv_t = 1.0 / self.period_s
        self.y_m = y_m = self.reference_model.update(r)
        e = r - y
        y_e = y_m - y
        if self.wrap_angle:
            e, y_e = _wrap(e), _wrap(y_e)
        c = 0.0 if self._e_prev is None else (e - self._e_prev) * inv_t
        y_c = 0.0 if self._y_e_prev is None else (y_e - self._y_e_prev) * inv_t
        self._e_prev, self._y_e_prev = e, y_e
        self.auto_tuner.observe(e, c)
        u, active_e, active_c = self.controller.output(e, c)
        if self.learning:
            self.p = self.modifier.modify(self.inverse_model.output(y_e, y_c))
        else:
            self.p = 0.0
        self.modifier.remember(active_e, active_c)
        self.e, self.c, self.u, self.y_e, self.y_c = e, c, u, y_e, y_c
        return u
