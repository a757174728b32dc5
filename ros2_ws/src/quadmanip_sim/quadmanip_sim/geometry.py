"""Where the vehicle's parts are: rotors, joints, links and gripper in the world frame, from a state.

The geometry of docs/MODEL.md section 2: body-to-world ``R = Rz(psi) Ry(theta)
Rx(phi)``; rotors 1 and 3 on the body x axis (1 at +d, 3 at -d), 2 and 4 on
the body y axis (2 at -d, 4 at +d); joint 1 at body point ``(0, 0, -L0)``,
link 1 along ``-z1`` with ``R1 = R Rx(theta1)``; joint 2 at its end, link 2
along ``-z2`` with ``R2 = R1 Ry(theta2)``; the gripper at ``(0, 0, -L2)`` of
frame 2. Vectorised over states (arrays of shape (N, 3) and (N, 2)), so a
whole run's geometry is one call; the visualisation node and the animation
use it, nothing in the dynamics does.
"""

from __future__ import annotations

import dataclasses

import numpy as np

# body-frame rotor positions in units of the arm length d: rotor j at ROTOR_DIRECTIONS[j - 1] * d
ROTOR_DIRECTIONS = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


@dataclasses.dataclass(frozen=True)
class VehicleGeometry:
    """World-frame points (m) and frames of N states; the leading axis is the state."""

    center: np.ndarray  # (N, 3) body center
    rotors: np.ndarray  # (N, 4, 3) rotor hubs 1..4
    joint1: np.ndarray  # (N, 3)
    joint2: np.ndarray  # (N, 3)
    gripper: np.ndarray  # (N, 3)
    body: np.ndarray  # (N, 3, 3) R, body to world
    link1: np.ndarray  # (N, 3, 3) R1 = R Rx(theta1)
    link2: np.ndarray  # (N, 3, 3) R2 = R1 Ry(theta2)


def rotation_zyx(euler: np.ndarray) -> np.ndarray:
    """R = Rz(psi) Ry(theta) Rx(phi) of each row (phi, theta, psi); shape (N, 3, 3)."""
    phi, theta, psi = np.asarray(euler, dtype=float).reshape(-1, 3).T
    sf, cf, st, ct, sp, cp = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta), np.sin(psi), np.cos(psi)
    return np.stack([
        np.stack([cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf], axis=-1),
        np.stack([sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf], axis=-1),
        np.stack([-st, ct * sf, ct * cf], axis=-1),
    ], axis=-2)


def _rot_x(angle: np.ndarray) -> np.ndarray:
    s, c, zero, one = np.sin(angle), np.cos(angle), np.zeros_like(angle), np.ones_like(angle)
    return np.stack([np.stack([one, zero, zero], -1), np.stack([zero, c, -s], -1), np.stack([zero, s, c], -1)], -2)


def _rot_y(angle: np.ndarray) -> np.ndarray:
    s, c, zero, one = np.sin(angle), np.cos(angle), np.zeros_like(angle), np.ones_like(angle)
    return np.stack([np.stack([c, zero, s], -1), np.stack([zero, one, zero], -1), np.stack([-s, zero, c], -1)], -2)


def vehicle_geometry(params, position, euler, joint_position) -> VehicleGeometry:
    """The parts of the vehicle of ``params`` (a PlantParams) at each state (rows of position, euler, joints)."""
    position = np.asarray(position, dtype=float).reshape(-1, 3)
    joints = np.asarray(joint_position, dtype=float).reshape(-1, 2)
    body = rotation_zyx(euler)
    link1 = body @ _rot_x(joints[:, 0])
    link2 = link1 @ _rot_y(joints[:, 1])
    length1, length2 = params.link_lengths
    rotors = position[:, None, :] + np.einsum("nij,rj->nri", body, ROTOR_DIRECTIONS * params.arm_length)
    joint1 = position - body[:, :, 2] * params.base_link_length
    joint2 = joint1 - link1[:, :, 2] * length1
    gripper = joint2 - link2[:, :, 2] * length2
    return VehicleGeometry(position, rotors, joint1, joint2, gripper, body, link1, link2)
