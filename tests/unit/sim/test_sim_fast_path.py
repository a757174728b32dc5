"""The plant core's fast path computes the same physics as the plain equations.

The fast path prepares the input-independent terms of a state once, solves
M_u y = Q_u - h_u by eliminating the linear block (Schur complement) with a
hand-unrolled Cholesky, handles gravity by a shift of the linear part, and
reuses the prepared terms between the published State and the next RK4
stage. Each of these shortcuts is checked here against the direct equations.
"""

import dataclasses
import math

import numpy as np
import pytest

from quadmanip_sim.dynamics import QuadManipulatorDynamics
from quadmanip_sim.params import load_plant_params
from quadmanip_sim.payload import Payload, default_payload
from quadmanip_sim.plant import InitialState, Plant, PlantDivergedError

P = load_plant_params()


def off_axis_payload():
    return Payload(0.15, (0.02, -0.01, -0.14), [[2e-5, 1e-6, 0.0], [1e-6, 3e-5, 2e-6], [0.0, 2e-6, 4e-5]])


@pytest.mark.parametrize("payload", [None, "default", "off_axis"])
def test_accelerations_solve_the_full_8x8_system(payload):
    """qdd = M^-1 (Q - h) with numpy's general solver on the public M, h, Q (gravity included there)."""
    payload = {None: None, "default": default_payload(P), "off_axis": off_axis_payload()}[payload]
    dyn = QuadManipulatorDynamics(P, payload)
    rng = np.random.default_rng(11)
    for _ in range(20):
        q = rng.uniform(-1.0, 1.0, 8) * np.array([2, 2, 2, 1.2, 1.2, 3.0, 3.0, 3.0])
        qd = rng.uniform(-1.0, 1.0, 8) * np.array([2, 2, 2, 3, 3, 3, 5, 5])
        omega, tau = rng.uniform(0.0, 400.0, 4), rng.uniform(-1.0, 1.0, 2)
        direct = np.linalg.solve(dyn.mass_matrix(q), dyn.generalized_forces(q, qd, omega, tau) - dyn.bias(q, qd))
        fast = dyn.accelerations(q, qd, omega, tau)
        assert np.allclose(fast, direct, rtol=1e-10, atol=1e-10 * np.abs(direct).max())


def test_matches_the_pre_optimisation_implementation():
    """Golden values from the first implementation (commit a8f52cb: per-body loops, 8x8 LAPACK dposv)."""
    dyn = QuadManipulatorDynamics(P, off_axis_payload())
    q = [0.4, -1.2, 2.0, 0.7, -0.9, 2.1, 1.3, -2.2]
    qd = [0.5, -0.8, 0.3, 1.7, -1.1, 0.9, 2.5, -2.8]
    qdd = dyn.accelerations(q, qd, [310.0, 180.0, 355.0, 240.0], [0.35, -0.6])
    assert np.allclose(qdd, [8.12686808950869, -2.3580712228426024, -0.6717912986998895, -27.886835849611966,
                             48.35945829477343, 51.91363913784783, 57.73510403353441, -148.22766829994063],
                       rtol=1e-12, atol=1e-12)
    force, moment = dyn.interaction_wrench(q, qd, qdd)
    assert np.allclose(force, [-6.397522740395612, 0.8889516643526707, 1.0952165111480585], rtol=1e-12, atol=1e-13)
    assert np.allclose(moment, [-0.2348989027105866, 0.012374170540710522, 0.056614467016405545],
                       rtol=1e-12, atol=1e-13)


def moving_plant():
    plant = Plant(P, InitialState(velocity=(0.3, -0.2, 1.0), euler=(0.2, -0.1, 0.5), euler_rates=(1.0, -0.7, 0.5),
                                  joint_position=(0.5, -0.4), joint_velocity=(2.0, -1.5)))
    plant.pick(off_axis_payload())
    hover = plant.hover_rotor_speed()
    plant.apply_actuators([hover * 1.02, hover * 0.97, hover * 1.01, hover * 0.99], [0.2, -0.1])
    plant.advance(0.01)
    return plant


def test_observation_equals_a_fresh_evaluation():
    """arm_force/arm_moment/end effector with the shared terms = the public API on a fresh dynamics object."""
    plant = moving_plant()
    obs = plant.observation()
    fresh = QuadManipulatorDynamics(P, off_axis_payload())
    qdd = fresh.accelerations(plant.q, plant.qd, obs.rotor_speeds, obs.joint_torques)
    force, moment = fresh.interaction_wrench(plant.q, plant.qd, qdd)
    assert np.allclose(plant.accelerations(), qdd, rtol=1e-13, atol=1e-13)
    assert np.allclose(obs.arm_force, force, rtol=1e-12, atol=1e-13)
    assert np.allclose(obs.arm_moment, moment, rtol=1e-12, atol=1e-13)
    assert np.allclose(obs.end_effector_position, fresh.body_positions(plant.q)["gripper"], rtol=0, atol=1e-15)


def test_observing_does_not_change_the_trajectory():
    """Terms reused from observation() for the next RK4 stage (new inputs): bit-identical to not observing."""
    observed, blind = moving_plant(), moving_plant()
    for k in range(20):
        command = ([250.0 + k, 260.0, 255.0 - k, 245.0], [0.1 * math.sin(k), -0.05])
        observed.observation()
        observed.apply_actuators(*command)
        blind.apply_actuators(*command)
        observed.advance(0.002)
        blind.advance(0.002)
    assert np.array_equal(observed.q, blind.q) and np.array_equal(observed.qd, blind.qd)
    # A payload event after an observation must not reuse the old bodies' terms.
    observed.observation()
    observed.place()
    blind.place()
    observed.advance(0.002)
    blind.advance(0.002)
    assert np.array_equal(observed.q, blind.q) and np.array_equal(observed.qd, blind.qd)


def test_physics_step_stays_independent_of_the_period():
    """The same 20 ms at 0.5 ms and 1 ms steps: 4th-order close, and each step count as asked."""
    fine = Plant(dataclasses.replace(P, physics_step=0.0005))
    coarse = Plant(P)
    for plant in (fine, coarse):
        plant.reset(InitialState(euler_rates=(1.0, -0.7, 0.5), joint_velocity=(2.0, -1.5)))
        plant.apply_actuators([250.0, 260.0, 255.0, 245.0], [0.1, -0.05])
    assert fine.advance(0.02) == 40 and coarse.advance(0.02) == 20
    assert np.abs(fine.q - coarse.q).max() < 1e-10 and np.abs(fine.q - coarse.q).max() > 0.0


def test_non_finite_state_is_reported_as_divergence():
    """Overflowing rates make NaN inside the solve: PlantDivergedError, and the last finite state is kept."""
    plant = Plant(P, InitialState(euler_rates=(1e200, 1e200, 0.0)))
    q_before = plant.q
    with pytest.raises(PlantDivergedError, match="finite"):
        plant.advance(0.002)
    assert np.array_equal(plant.q, q_before)
