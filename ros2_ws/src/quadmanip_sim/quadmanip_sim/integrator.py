"""Fixed-step classical Runge-Kutta (RK4) for the plant's state x = (q, qd).

Why RK4 with a fixed step: the step is the same every time, so a run is
bit-reproducible and its cost per simulated second is known in advance
(lockstep and realtime modes both need that); fourth order gives energy
drift below 1e-6 relative over 10 s at the default step (measured in
tests/unit/sim); and the plant is not stiff (no contacts, springs or
dampers), so an implicit or adaptive method would buy nothing. Inputs are
held constant over a step (zero-order hold), so the derivative does not
depend on time.

The state is a list of floats: for 16 numbers, a list comprehension costs
what a numpy expression does, and it saves the conversions to and from the
plain-float dynamics.
"""

from __future__ import annotations

from typing import Callable, List, Optional, Sequence

Derivative = Callable[[List[float]], Sequence[float]]


def rk4_step(derivative: Derivative, x: Sequence[float], h: float,
             k1: Optional[Sequence[float]] = None) -> List[float]:
    """One RK4 step of size h (s) of dx/dt = derivative(x); returns the new state.

    ``k1``: derivative(x) if the caller already has it (saves one evaluation).
    """
    if k1 is None:
        k1 = derivative(list(x))
    half = 0.5 * h
    k2 = derivative([a + half * b for a, b in zip(x, k1)])
    k3 = derivative([a + half * b for a, b in zip(x, k2)])
    k4 = derivative([a + h * b for a, b in zip(x, k3)])
    sixth = h / 6.0
    return [a + sixth * (b1 + 2.0 * (b2 + b3) + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)]
