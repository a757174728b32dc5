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
from typing import Optional, Sequence, Tuple

import numpy as np

from quadmanip_control.fuzzy import FuzzyError, TriangularPartition, fuzzify, weighted_rule_sums
from quadmanip_control.jit import kernel

N_SETS = 11  # sets per input universe (paper V.A)

# Active sets of one input: ((index, membership), ...), at most two entries.
Active = Tuple[Tuple[int, float], ...]

# A channel's numeric state, one float array (so one kernel argument); each part holds a view of its slice.
# The first seven entries are the last step's diagnostics in the field order of
# interfaces.ChannelStatus (error, output, g_e, g_c, y_m, y_e, p), so a row is a ChannelStatus.
OUT_E, OUT_U = 0, 1  # e(k) = r - y, u(k)
GAINS = slice(2, 4)  # g_e, g_c of the fuzzy controller (the auto-tuner rewrites them)
OUT_Y_M, OUT_Y_E, OUT_P = 4, 5, 6  # y_m(k), y_e(k), p(k)
STATUS = slice(0, 7)
OUT_C, OUT_Y_C = 7, 8  # c(k), y_c(k)
OUTPUTS = (OUT_E, OUT_U, OUT_Y_M, OUT_Y_E, OUT_P, OUT_C, OUT_Y_C)
REFERENCE = slice(9, 12)  # reference model: started (0/1), y_m(k-1), r(k-1)
TUNER = slice(12, 15)  # auto-tuner: max|e|, max|c| of the current block, steps in it
HISTORY = slice(15, 17)  # modifier: entries remembered (<= d), next slot of the ring
PREVIOUS = slice(17, 20)  # channel: have a previous step (0/1), e(k-1), y_e(k-1)
STATE_SIZE = 20

# The channel's constant parameters, one float array read by the step kernel.
(P_A, P_B, P_INV_T, P_WRAP, P_UNIFORM, P_INV_STEP, P_G_U, P_G_YE, P_G_YC, P_G_P, P_THRESHOLD, P_LIMIT,
 P_WINDOW, P_E_FLOOR, P_C_FLOOR, P_D) = range(16)


class FmrlcError(ValueError):
    """An FMRLC parameter, rule base or rule-base file broke a rule; the message names it."""


@kernel
def _sum_cog(table, i, n_i, mu_i0, mu_i1, j, n_j, mu_j0, mu_j1, scale):
    """scale * Passino's COG of the fired rules: e-sets i (, i+1), c-sets j (, j+1), min premise.

    Each rule weighs by its clipped output triangle's area; every output set of
    one rule base has the same base, so it cancels (``fuzzy.weighted_rule_sums``).
    """
    num, den = weighted_rule_sums(table, i, n_i, mu_i0, mu_i1, j, n_j, mu_j0, mu_j1, True)
    return scale * num / den


def _sets(active: Active) -> tuple:
    """``active`` (consecutive sets, from TriangularPartition.active) as the kernels' (i, n, mu_i, mu_i+1)."""
    return active[0][0], len(active), active[0][1], active[-1][1]


class FuzzyController:
    """The direct fuzzy controller whose rule base the FMRLC learns (paper V.A).

    Inputs e and c are scaled by g_e and g_c into [-1, 1]; the crisp output is
    u = g_u * COG, where COG is the centre of gravity of the (summed) clipped
    output triangles of the fired rules, min premise and min implication.
    ``centers[i][j]`` is the normalised output-set centre of the rule whose
    premise is (e-set i, c-set j); all start at zero and learning moves them.
    ``centers`` is an (11, 11) array changed in place only, so the channel's
    kernel and this object always see the same rule base.
    """

    def __init__(self, g_e: float, g_c: float, g_u: float, partition: TriangularPartition,
                 gains: Optional[np.ndarray] = None):
        self._gains = np.zeros(2) if gains is None else gains  # g_e, g_c (a view of the channel's state)
        self.g_e = float(g_e)
        self.g_c = float(g_c)
        self.g_u = float(g_u)
        self._partition = partition
        self.centers = np.zeros((N_SETS, N_SETS))

    @property
    def g_e(self) -> float:
        return float(self._gains[0])

    @g_e.setter
    def g_e(self, value: float) -> None:
        self._gains[0] = value

    @property
    def g_c(self) -> float:
        return float(self._gains[1])

    @g_c.setter
    def g_c(self, value: float) -> None:
        self._gains[1] = value

    def output(self, e: float, c: float) -> Tuple[float, Active, Active]:
        """Return (u, active e-sets, active c-sets) for error e and change of error c."""
        active_e = self._partition.active(e * self.g_e)
        active_c = self._partition.active(c * self.g_c)
        return _sum_cog(self.centers, *_sets(active_e), *_sets(active_c), self.g_u), active_e, active_c

    def reset(self) -> None:
        self.centers[:] = 0.0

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
        self.centers[:] = array


@kernel
def _reference_step(a, b, state, r):
    """One step of the reference model on its state slice (REFERENCE); returns y_m(k)."""
    if state[0] == 0.0:  # start at rest on the first reference (steady state)
        state[0], state[1], state[2] = 1.0, r, r
        return r
    y_m = a * state[1] + b * (r + state[2])
    state[1], state[2] = y_m, r
    return y_m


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

    def __init__(self, tau_c: float, period_s: float, state: Optional[np.ndarray] = None):
        if not tau_c > 0.0:
            raise FmrlcError(f"tau_c: must be > 0 s, got {tau_c!r}")
        self.tau_c = float(tau_c)
        self.effective_tau_c = max(self.tau_c, 0.5 * period_s)
        denominator = 2.0 * self.effective_tau_c + period_s
        self.a = (2.0 * self.effective_tau_c - period_s) / denominator
        self.b = period_s / denominator
        self._state = np.zeros(3) if state is None else state  # started, y_m(k-1), r(k-1)

    def update(self, r: float) -> float:
        return float(_reference_step(self.a, self.b, self._state, float(r)))

    def reset(self) -> None:
        self._state[:] = 0.0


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
        self.centers = np.array([[min(1.0, max(-1.0, (i + j - 2 * (N_SETS // 2)) / 5.0)) for j in range(N_SETS)]
                                 for i in range(N_SETS)])

    def output(self, y_e: float, y_c: float) -> float:
        active_c = self._partition.active(y_c * self.g_yc)
        active_e = self._partition.active(y_e * self.g_ye)
        return float(_sum_cog(self.centers, *_sets(active_e), *_sets(active_c), self.g_p))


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
        i, n_i, _, _ = _sets(active_e)
        j, n_j, _, _ = _sets(active_c)
        _remember(self._fired, self._history, self.d, i, n_i, j, n_j)

    def modify(self, p: float) -> float:
        """Apply p(k) to the rules that fired at step k - d; return the p applied."""
        return float(_modify(self._controller.centers, self._fired, self._history, self.d, self.threshold,
                             self._controller.g_u, self._limit, float(p)))

    def reset(self) -> None:
        self._fired[:] = 0
        self._history[:] = 0.0


@kernel
def _remember(fired, history, d, i, n_i, j, n_j):
    """Put the rules fired now in the ring, over the oldest entry once d are kept."""
    slot = int(history[1])
    fired[slot, 0], fired[slot, 1], fired[slot, 2], fired[slot, 3] = i, n_i, j, n_j
    history[1] = (slot + 1) % d
    if history[0] < d:
        history[0] += 1.0


@kernel
def _modify(rules, fired, history, d, threshold, g_u, limit, p):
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
                 e_floor: float, c_floor: float, enabled: bool = True, state: Optional[np.ndarray] = None):
        if not window_s > 0.0:
            raise FmrlcError(f"T_a: must be > 0 s, got {window_s!r}")
        if not (e_floor > 0.0 and c_floor > 0.0):
            raise FmrlcError(f"e_floor, c_floor: must be > 0, got {e_floor!r}, {c_floor!r}")
        self._controller = controller
        self.window_steps = max(1, int(round(window_s / period_s)))
        self.e_floor = float(e_floor)
        self.c_floor = float(c_floor)
        self.enabled = enabled
        self._g_e0, self._g_c0 = controller.g_e, controller.g_c
        self._state = np.zeros(3) if state is None else state  # max|e|, max|c|, steps in this block

    @property
    def enabled(self) -> bool:
        return self._enabled

    @enabled.setter
    def enabled(self, on: bool) -> None:
        self._enabled = bool(on)  # a bool, as the step kernels take it

    def observe(self, e: float, c: float) -> None:
        if self._enabled:
            _observe(self._state, self._controller._gains, self.window_steps, self.e_floor, self.c_floor,
                     float(e), float(c))

    def reset(self) -> None:
        self._controller.g_e, self._controller.g_c = self._g_e0, self._g_c0
        self._state[:] = 0.0


@kernel
def _observe(state, gains, window_steps, e_floor, c_floor, e, c):
    """AutoTuner.observe on arrays: state = TUNER slice, gains = (g_e, g_c), rewritten at a block's end."""
    e, c = abs(e), abs(c)
    if e > state[0]:
        state[0] = e
    if c > state[1]:
        state[1] = c
    state[2] += 1.0
    if state[2] == window_steps:
        gains[0] = 1.0 / (state[0] if state[0] > e_floor else e_floor)
        gains[1] = 1.0 / (state[1] if state[1] > c_floor else c_floor)
        state[0] = state[1] = state[2] = 0.0


@kernel
def _wrap(angle):
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@kernel
def _channel_step(rules, inverse_rules, centres, params, state, fired, learning, tune, r, y):
    """LearningChannel.update on arrays: (0, u), or (1, x) if an input x is not finite.

    The same kernels as the parts' methods, in the order of the docstring of
    LearningChannel; the state is changed as those methods change it, and the
    step's u, e, c, y_m, y_e, y_c, p go to its OUT_* entries (left alone on failure).
    """
    y_m = _reference_step(params[P_A], params[P_B], state[REFERENCE], r)
    e = r - y
    y_e = y_m - y
    if params[P_WRAP] != 0.0:
        e, y_e = _wrap(e), _wrap(y_e)
    previous = state[PREVIOUS]
    c = 0.0 if previous[0] == 0.0 else (e - previous[1]) * params[P_INV_T]
    y_c = 0.0 if previous[0] == 0.0 else (y_e - previous[2]) * params[P_INV_T]
    previous[0], previous[1], previous[2] = 1.0, e, y_e
    gains = state[GAINS]
    if tune:
        _observe(state[TUNER], gains, params[P_WINDOW], params[P_E_FLOOR], params[P_C_FLOOR], e, c)
    uniform, inv_step = params[P_UNIFORM] != 0.0, params[P_INV_STEP]
    i, n_i, mu_i0, mu_i1 = fuzzify(centres, uniform, inv_step, e * gains[0])
    if n_i == 0:
        return 1, e * gains[0]
    j, n_j, mu_j0, mu_j1 = fuzzify(centres, uniform, inv_step, c * gains[1])
    if n_j == 0:
        return 1, c * gains[1]
    u = _sum_cog(rules, i, n_i, mu_i0, mu_i1, j, n_j, mu_j0, mu_j1, params[P_G_U])
    p = 0.0
    if learning:
        jy, n_jy, mu_jy0, mu_jy1 = fuzzify(centres, uniform, inv_step, y_c * params[P_G_YC])
        if n_jy == 0:
            return 1, y_c * params[P_G_YC]
        iy, n_iy, mu_iy0, mu_iy1 = fuzzify(centres, uniform, inv_step, y_e * params[P_G_YE])
        if n_iy == 0:
            return 1, y_e * params[P_G_YE]
        p = _sum_cog(inverse_rules, iy, n_iy, mu_iy0, mu_iy1, jy, n_jy, mu_jy0, mu_jy1, params[P_G_P])
        p = _modify(rules, fired, state[HISTORY], params[P_D], params[P_THRESHOLD], params[P_G_U],
                    params[P_LIMIT], p)
    _remember(fired, state[HISTORY], int(params[P_D]), i, n_i, j, n_j)
    state[OUT_U], state[OUT_E], state[OUT_C], state[OUT_Y_M] = u, e, c, y_m
    state[OUT_Y_E], state[OUT_Y_C], state[OUT_P] = y_e, y_c, p
    return 0, u


@kernel
def _bank_step(rules, inverse_rules, centres, params, state, fired, learning, tune, r, y):
    """_channel_step for channel k = 0, 1, ... on row k of each stacked array; stops at the first failure.

    Returns (-1, 0) if every channel stepped, else (k, x): channel k's input x
    is not finite, channels 0..k-1 have stepped, the later ones are untouched
    (as when the channels are stepped one by one).
    """
    for k in range(state.shape[0]):
        failed, x = _channel_step(rules[k], inverse_rules[k], centres[k], params[k], state[k], fired[k],
                                  learning[k], tune[k], r[k], y[k])
        if failed:
            return k, x
    return -1, 0.0


class LearningChannel:
    """Fig. 6 for one output: reference model, fuzzy controller, learning, auto-tuning.

    ``update(r, y)`` runs one step k in Passino's order: y_m(k); e(k), c(k);
    auto-tuner; u(k) from the rule base as it stands; y_e(k), y_c(k), p(k);
    shift the rules that fired at k - d; remember the rules that fired at k.
    With ``wrap_angle`` the errors e and y_e are taken modulo 2 pi (yaw).

    The step is one kernel call (``_channel_step``) on one state array whose
    slices the parts hold, so the parts' methods and the step see the same
    state. The parts' parameters are read once, at construction. The last
    step's u, e, c, y_m, y_e, y_c, p are read from that array too (zero after
    ``reset``).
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
        self._state = np.zeros(STATE_SIZE)
        self.controller = FuzzyController(g_e, g_c, g_u, partition, gains=self._state[GAINS])
        self.reference_model = ReferenceModel(tau_c, period_s, state=self._state[REFERENCE])
        self.inverse_model = InverseModel(g_ye, g_yc, g_p, partition)
        self.modifier = KnowledgeBaseModifier(self.controller, d, deadband, g_p, center_limit,
                                              history=self._state[HISTORY])
        self.auto_tuner = AutoTuner(self.controller, T_a, period_s, e_floor, c_floor, auto_tune,
                                    state=self._state[TUNER])
        self._centres = partition.centre_array
        params = np.zeros(16)
        params[P_A], params[P_B] = self.reference_model.a, self.reference_model.b
        params[P_INV_T], params[P_WRAP] = 1.0 / self.period_s, float(self.wrap_angle)
        params[P_UNIFORM], params[P_INV_STEP] = float(partition._uniform), partition._inv_step
        params[P_G_U] = self.controller.g_u
        params[P_G_YE], params[P_G_YC], params[P_G_P] = self.inverse_model.g_ye, self.inverse_model.g_yc, g_p
        params[P_THRESHOLD], params[P_LIMIT] = self.modifier.threshold, self.modifier._limit
        params[P_WINDOW] = self.auto_tuner.window_steps
        params[P_E_FLOOR], params[P_C_FLOOR] = self.auto_tuner.e_floor, self.auto_tuner.c_floor
        params[P_D] = d
        self._params = params
        self.learning = True
        self.reset()

    def reset(self) -> None:
        """Forget everything, the learned rules included."""
        self.controller.reset()
        self.reference_model.reset()
        self.modifier.reset()
        self.auto_tuner.reset()
        self._state[PREVIOUS] = 0.0
        self._state[list(OUTPUTS)] = 0.0

    def update(self, r: float, y: float) -> float:
        """Return u(k) for reference r(k) and measured output y(k)."""
        failed, u = _channel_step(
            self.controller.centers, self.inverse_model.centers, self._centres, self._params, self._state,
            self.modifier._fired, self._learning, self.auto_tuner._enabled, float(r), float(y))
        if failed:
            raise FuzzyError(f"input: must be finite, got {u!r}")
        return u

    @property
    def learning(self) -> bool:
        """False freezes the rule base (no inverse model, no modification)."""
        return self._learning

    @learning.setter
    def learning(self, on: bool) -> None:
        self._learning = bool(on)  # a bool, as the step kernels take it

    # The last step's values (read-only; ``update`` writes them in the state array).
    u = property(lambda self: float(self._state[OUT_U]), doc="u(k), the plant input")
    e = property(lambda self: float(self._state[OUT_E]), doc="e(k) = r - y (wrapped for yaw)")
    c = property(lambda self: float(self._state[OUT_C]), doc="c(k) = (e(k) - e(k-1))/T")
    y_m = property(lambda self: float(self._state[OUT_Y_M]), doc="y_m(k), the reference model's output")
    y_e = property(lambda self: float(self._state[OUT_Y_E]), doc="y_e(k) = y_m - y")
    y_c = property(lambda self: float(self._state[OUT_Y_C]), doc="y_c(k) = (y_e(k) - y_e(k-1))/T")
    p = property(lambda self: float(self._state[OUT_P]), doc="p(k), the rule-base change applied")

    def _move_storage(self, state: np.ndarray, centers: np.ndarray, fired: np.ndarray) -> None:
        """Keep the state, rule base and fired-rule ring in the given arrays (views of a ChannelBank's).

        Their contents are copied over and every part is pointed at its slice
        of the new arrays, so the channel and its parts behave as before.
        """
        state[:], centers[:], fired[:] = self._state, self.controller.centers, self.modifier._fired
        self._state = state
        self.controller._gains = state[GAINS]
        self.controller.centers = centers
        self.reference_model._state = state[REFERENCE]
        self.modifier._history = state[HISTORY]
        self.modifier._fired = fired
        self.auto_tuner._state = state[TUNER]


class ChannelBank:
    """Several learning channels stepped together by one kernel call (``_bank_step``).

    Each channel's arrays become row k of stacked arrays (the channel keeps
    views of its row, see ``LearningChannel._move_storage``), so one call
    steps them all, in order, exactly as ``update`` on each would; and one
    ``state.tolist()`` reads every channel's gains and last outputs. A channel
    belongs to one bank: building a second bank on it moves its storage again.
    """

    def __init__(self, channels: Sequence[LearningChannel]):
        self.channels = tuple(channels)
        if len({c._centres.shape for c in self.channels}) != 1:
            raise FmrlcError("channels: every channel's partition must have the same number of sets")
        n, d_max = len(self.channels), max(c.modifier.d for c in self.channels)
        self.state = np.zeros((n, STATE_SIZE))
        self.rules = np.zeros((n, N_SETS, N_SETS))
        fired = np.zeros((n, d_max, 4), dtype=np.int64)  # rows >= a channel's d stay unused
        for k, channel in enumerate(self.channels):
            channel._move_storage(self.state[k], self.rules[k], fired[k, :channel.modifier.d])
        self._fired = fired
        self._inverse_rules = np.stack([c.inverse_model.centers for c in self.channels])
        self._centres = np.stack([c._centres for c in self.channels])
        self._params = np.stack([c._params for c in self.channels])

    def update(self, r: Tuple[float, ...], y: Tuple[float, ...]) -> None:
        """Step channel k with reference r[k] and output y[k] (tuples of floats); the results are in ``state``."""
        channels = self.channels
        failed, x = _bank_step(self.rules, self._inverse_rules, self._centres, self._params, self.state,
                               self._fired, tuple([c._learning for c in channels]),
                               tuple([c.auto_tuner._enabled for c in channels]), r, y)
        if failed >= 0:
            raise FuzzyError(f"input: must be finite, got {x!r}")
