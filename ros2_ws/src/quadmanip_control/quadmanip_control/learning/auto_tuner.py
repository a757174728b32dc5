"""Auto-tuning of the FMRLC input gains, paper eq. (20)."""

from __future__ import annotations

from typing import Optional

import numpy as np

from quadmanip_common.jit import kernel
from quadmanip_control.learning.errors import FmrlcError
from quadmanip_control.learning.fuzzy_controller import FuzzyController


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
            auto_tuner_observe(self._state, self._controller._gains, self.window_steps, self.e_floor, self.c_floor,
                     float(e), float(c))

    def reset(self) -> None:
        self._controller.g_e, self._controller.g_c = self._g_e0, self._g_c0
        self._state[:] = 0.0


@kernel
def auto_tuner_observe(state, gains, window_steps, e_floor, c_floor, e, c):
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
