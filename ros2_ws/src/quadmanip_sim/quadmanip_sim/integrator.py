"""Fixed-step classical Runge-Kutta (RK4) for the plant's state x = (q, qd).

Why RK4 with a fixed step: the step is the same every time, so a run is
bit-reproducible and its cost per simulated second is known in advance
(lockstep and realtime modes both need that); fourth order gives energy
drift below 1e-6 relative over 10 s at the default 1 ms step (measured in
tests/unit/sim); and the plant is not stiff (no contacts, springs or
dampers), so an implicit or adaptive method would buy nothing. Inputs are
held constant over a step (zero-order hold), so the derivative does not
depend on time.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

Derivative = Callable[[np.ndarray], np.ndarray]


def rk4_step(derivative: Derivative, x: np.ndarray, h: float) -> np.ndarray:
    """One RK4 step of size h (s) of dx/dt = derivative(x); returns the new state."""
    k1 = derivative(x)
    k2 = derivative(x + (0.5 * h) * k1)
    k3 = derivative(x + (0.5 * h) * k2)
    k4 = derivative(x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
