"""Boundary checks for what reaches the simulator from the graph.

Pure functions (no rclpy): each returns None for good input, or a message
naming the field and the rule broken. The simulator node rejects bad input
with a throttled warning and keeps the last good command in force.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence


def _vector_problem(name: str, values: Sequence[float], length: int) -> Optional[str]:
    if len(values) != length:
        return f"{name}: expected {length} values, got {len(values)}"
    for i, value in enumerate(values):
        if not math.isfinite(value):
            return f"{name}[{i}]: must be finite, got {float(value)!r}"
    return None


def command_problem(step: int, rotor_speeds: Sequence[float], joint_torques: Sequence[float],
                    expected_step: Optional[int]) -> Optional[str]:
    """Why an ActuatorCommand must be rejected, or None.

    ``expected_step`` is the step the simulator is waiting for (lockstep);
    None accepts any step that is not in the future of ``expected_step``.
    Negative rotor speeds are rejected (the rotors cannot reverse); speeds
    above the limit are clipped by the plant, which reports what it applied.
    """
    problem = _vector_problem("rotor_speeds", rotor_speeds, 4) or _vector_problem("joint_torques", joint_torques, 2)
    if problem:
        return problem
    for i, speed in enumerate(rotor_speeds):
        if speed < 0.0:
            return f"rotor_speeds[{i}]: must be >= 0 rad/s (rotors do not reverse), got {float(speed)!r}"
    if expected_step is not None and step != expected_step:
        relation = "from the past" if step < expected_step else "from the future"
        return f"step: {step} is {relation}; waiting for the command answering step {expected_step}"
    return None


def payload_event_problem(kind: int, mass: float, center_of_mass: Sequence[float], inertia: Sequence[float],
                          time_s: float, pick_code: int, place_code: int) -> Optional[str]:
    """Why a PayloadEvent must be rejected, or None (the payload itself is checked by ``Payload``)."""
    if kind not in (pick_code, place_code):
        return f"event: unknown code {kind} (PICK={pick_code}, PLACE={place_code})"
    if not math.isfinite(time_s) or time_s < 0.0:
        return f"time: must be a finite sim time >= 0 s, got {float(time_s)!r}"
    if kind == pick_code:
        if not math.isfinite(mass) or mass <= 0.0:
            return f"mass: must be > 0 kg on PICK, got {float(mass)!r}"
        return _vector_problem("center_of_mass", center_of_mass, 3) or _vector_problem("inertia", inertia, 9)
    return None


class ProblemThrottle:
    """Report each kind of problem at most once per ``period_s`` (the kind: the text before ", got").

    rclpy's own throttling is per call site, which would hide a second, different
    problem arriving within the period.
    """

    def __init__(self, period_s: float = 1.0):
        self.period_s = period_s
        self._last_report = {}
        self.suppressed = 0

    def should_report(self, problem: str, now_s: float) -> bool:
        kind = problem.split(", got", 1)[0]
        last = self._last_report.get(kind)
        if last is not None and now_s - last < self.period_s:
            self.suppressed += 1
            return False
        self._last_report[kind] = now_s
        return True
