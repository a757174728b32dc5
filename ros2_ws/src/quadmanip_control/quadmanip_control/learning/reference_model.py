"""The FMRLC reference model, paper eq. (19)."""

from __future__ import annotations

from typing import Optional

import numpy as np

from quadmanip_common.jit import kernel
from quadmanip_control.learning.errors import FmrlcError


@kernel
def reference_model_step(a, b, state, r):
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
        return float(reference_model_step(self.a, self.b, self._state, float(r)))

    def reset(self) -> None:
        self._state[:] = 0.0
