"""Conversions between the control side's scenario types and the plant's types.

Only bringup sees both packages; the graph does the same conversions through
messages (trajectory node: spec -> PayloadEvent; simulator node: PayloadEvent
-> ScheduledPayloadEvent), with the same rule for the application step.
"""

from __future__ import annotations

from quadmanip_control.reference.scenario import PayloadEventSpec
from quadmanip_sim.payload import Payload
from quadmanip_sim.simulation import ScheduledPayloadEvent, due_step


def scheduled_event_from_spec(spec: PayloadEventSpec, period_ns: int) -> ScheduledPayloadEvent:
    payload = None
    if spec.kind == "pick":
        payload = Payload(spec.mass, tuple(spec.center_of_mass), spec.inertia)
    return ScheduledPayloadEvent(step=due_step(spec.time_s, period_ns), kind=spec.kind, payload=payload)
