"""Lockstep time rule: step/time arithmetic, event due steps, application order, rejections."""

import numpy as np
import pytest

from quadmanip_sim.params import load_plant_params
from quadmanip_sim.payload import default_payload
from quadmanip_sim.plant import Plant, PlantInputError
from quadmanip_sim.simulation import PICK, PLACE, ScheduledPayloadEvent, Simulation, SimulationError, due_step

P = load_plant_params()


def make_sim(period_ns=2_000_000):
    return Simulation(Plant(P), period_ns)


def test_due_step_is_ceil_with_one_ns_tolerance():
    period = 2_000_000
    assert due_step(0.0, period) == 0
    assert due_step(20.0, period) == 10_000
    assert due_step(20.0 + 0.5e-9, period) == 10_000  # within 1 ns: the step at exactly 20 s
    assert due_step(20.0 + 2e-9, period) == 10_001
    assert due_step(20.0 - 1e-6, period) == 10_000
    assert due_step(0.0021, period) == 2
    assert due_step(40.0, period) == 20_000
    with pytest.raises(SimulationError, match="event time"):
        due_step(-1.0, period)
    with pytest.raises(SimulationError, match="period_ns"):
        due_step(1.0, 2e6)


def test_step_and_time_are_never_accumulated():
    sim = make_sim(3_000_000)
    hover = sim.plant.hover_rotor_speed()
    for _ in range(7):
        sim.advance([hover] * 4, [0, 0])
    step, time_ns, obs = sim.observe()
    assert (step, time_ns, sim.time_s) == (7, 21_000_000, 0.021)
    assert sim.substeps == 3 and np.abs(obs.position).max() < 1e-12


def test_period_must_be_whole_physics_steps():
    with pytest.raises(SimulationError, match="not a whole number of physics steps"):
        make_sim(2_500_000)
    with pytest.raises(SimulationError, match="period_ns: must be an integer"):
        make_sim(0)


def test_events_apply_at_their_step_in_order():
    sim = make_sim()
    payload = default_payload(P)
    hover = sim.plant.hover_rotor_speed()
    sim.queue_event(ScheduledPayloadEvent(3, PICK, payload))
    sim.queue_event(ScheduledPayloadEvent(3, PLACE))
    sim.queue_event(ScheduledPayloadEvent(6, PICK, payload))
    applied_at = {}
    masses = []
    for _ in range(8):
        step, _, obs = sim.observe()
        masses.append(obs.payload_mass)
        applied = sim.advance([hover] * 4, [0, 0])
        if applied:
            applied_at[step] = [e.kind for e in applied]
    assert applied_at == {3: [PICK, PLACE], 6: [PICK]}
    # State k_e still shows the state before the event; State k_e + 1 shows it.
    assert masses == [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1]
    assert sim.pending_events == ()


def test_event_rejections():
    sim = make_sim()
    payload = default_payload(P)
    with pytest.raises(SimulationError, match="place while no payload is held"):
        sim.queue_event(ScheduledPayloadEvent(2, PLACE))
    sim.queue_event(ScheduledPayloadEvent(2, PICK, payload))
    with pytest.raises(SimulationError, match="pick while already holding"):
        sim.queue_event(ScheduledPayloadEvent(4, PICK, payload))
    with pytest.raises(SimulationError, match="event kind"):
        ScheduledPayloadEvent(1, "drop")
    with pytest.raises(SimulationError, match="a pick needs a Payload"):
        ScheduledPayloadEvent(1, PICK)
    with pytest.raises(SimulationError, match="a place takes no payload"):
        ScheduledPayloadEvent(1, PLACE, payload)
    with pytest.raises(SimulationError, match="event step"):
        ScheduledPayloadEvent(-1, PLACE)
    for _ in range(3):
        sim.advance([0.0] * 4, [0, 0])
    with pytest.raises(SimulationError, match="in the past"):
        sim.queue_event(ScheduledPayloadEvent(1, PLACE))
    assert sim.plant.payload is not None


def test_bad_command_changes_nothing():
    sim = make_sim()
    sim.queue_event(ScheduledPayloadEvent(0, PICK, default_payload(P)))
    with pytest.raises(PlantInputError, match="rotor_speeds"):
        sim.advance([1.0, 2.0, 3.0], [0, 0])
    assert sim.step == 0 and sim.plant.payload is None and len(sim.pending_events) == 1


def test_reset_returns_to_step_zero():
    sim = make_sim()
    sim.queue_event(ScheduledPayloadEvent(5, PICK, default_payload(P)))
    sim.advance([300.0] * 4, [0, 0])
    sim.reset()
    assert sim.step == 0 and sim.time_ns == 0 and sim.pending_events == ()
    assert np.abs(sim.plant.q).max() == 0.0
