"""A payload rigidly held by the gripper, and link 2's composite inertia.

Frames (docs/ARCHITECTURE.md): the link-2 frame has its origin at joint 2 and
link 2 hangs along its -z axis; the gripper is at (0, 0, -L2).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Tuple

import numpy as np

from quadmanip_sim.params import PlantParameterError, PlantParams, validate_inertia


class PayloadError(PlantParameterError):
    """A payload's mass, center of mass or inertia broke a rule (message names the field)."""


@dataclasses.dataclass(frozen=True)
class Payload:
    mass: float  # kg, > 0
    center_of_mass: Tuple[float, float, float]  # m, in the link-2 frame (origin at joint 2)
    inertia: Tuple[Tuple[float, ...], ...]  # kg m^2, about its own center of mass, link-2 frame axes

    def __post_init__(self) -> None:
        mass = self.mass
        if isinstance(mass, bool) or not isinstance(mass, (int, float, np.integer, np.floating)) \
                or not math.isfinite(float(mass)) or float(mass) <= 0.0:
            raise PayloadError(f"payload mass: must be a finite number > 0 kg, got {mass!r}")
        com = self.center_of_mass
        if isinstance(com, (str, bytes)) or not hasattr(com, "__len__") or len(com) != 3:
            raise PayloadError(f"payload center_of_mass: expected 3 numbers (m, link-2 frame), got {com!r}")
        try:
            com = tuple(float(c) for c in com)
        except (TypeError, ValueError):
            raise PayloadError(f"payload center_of_mass: expected 3 numbers, got {self.center_of_mass!r}") from None
        if not all(math.isfinite(c) for c in com):
            raise PayloadError(f"payload center_of_mass: must be finite, got {com!r}")
        try:
            inertia = validate_inertia(self.inertia, "payload inertia", allow_singular=True)
        except PlantParameterError as error:
            raise PayloadError(str(error)) from None
        object.__setattr__(self, "mass", float(mass))
        object.__setattr__(self, "center_of_mass", com)
        object.__setattr__(self, "inertia", tuple(tuple(float(x) for x in row) for row in inertia))

    @classmethod
    def sphere_at_gripper(cls, mass: float, link2_length: float, radius: float) -> "Payload":
        """A small uniform solid sphere centered on the gripper point (0, 0, -L2)."""
        moment = 0.4 * mass * radius * radius  # solid sphere, 2/5 m r^2
        return cls(mass, (0.0, 0.0, -link2_length), np.diag([moment] * 3).tolist())


def default_payload(params: PlantParams) -> Payload:
    """The scenario payload (paper, section VI): payload_mass at the gripper, tiny sphere inertia."""
    return Payload.sphere_at_gripper(params.payload_mass, params.link_lengths[1], params.payload_radius)


def composite_link2(params: PlantParams, payload: Optional[Payload]) -> Tuple[float, np.ndarray, np.ndarray]:
    """Link 2 with the payload rigidly added: (mass kg, COM (3,) m, inertia (3, 3) kg m^2 about that COM).

    COM and inertia are in the link-2 frame; inertias are moved to the common
    center of mass with the parallel-axis theorem I + m(|d|^2 1 - d d^T).
    """
    m_rod = params.link_masses[1]
    c_rod = np.array([0.0, 0.0, -0.5 * params.link_lengths[1]])
    parts = [(m_rod, c_rod, params.link_inertia(1))]
    if payload is not None:
        parts.append((payload.mass, np.array(payload.center_of_mass), np.array(payload.inertia)))
    mass = sum(m for m, _, _ in parts)
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, inertia_own in parts:
        d = c - com
        inertia += inertia_own + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return mass, com, inertia
