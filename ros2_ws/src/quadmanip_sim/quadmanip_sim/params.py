"""The plant's physical parameters: the simulator's truth model.

``PlantParams`` validates itself on construction (also through
``dataclasses.replace``), so no invalid parameter set can exist. Errors are
``PlantParameterError`` and name the field and the rule broken. Default
values live in ``config/plant.yaml`` with their units and sources.
"""

from __future__ import annotations

import dataclasses
import os
from typing import Any, Mapping, Tuple, Union

import numpy as np

from quadmanip_common.config_files import config_file, read_yaml
from quadmanip_common.validation import check_keys, finite_number, finite_numbers


class PlantParameterError(ValueError):
    """A plant parameter broke a rule; the message names the field and the rule."""


Matrix3 = Tuple[Tuple[float, float, float], Tuple[float, float, float], Tuple[float, float, float]]


@dataclasses.dataclass(frozen=True)
class PlantParams:
    gravity: float  # m/s^2, along -Z world
    mass: float  # kg, quadrotor body (incl. the massless base link L0)
    inertia: Matrix3  # kg m^2, body inertia about the body center, body axes
    rotor_inertia: float  # kg m^2, Ir of one rotor
    thrust_coefficient: float  # N s^2, b
    drag_coefficient: float  # N m s^2, Kd
    arm_length: float  # m, d
    base_link_length: float  # m, L0
    link_lengths: Tuple[float, float]  # m, (L1, L2)
    link_masses: Tuple[float, float]  # kg, (m1, m2)
    link_radius: float  # m, radius of the uniform solid rods
    rotor_speed_limits: Tuple[float, float]  # rad/s, (min, max)
    joint_torque_limits: Tuple[Tuple[float, float], Tuple[float, float]]  # N m, ((min1, max1), (min2, max2))
    physics_step: float  # s, RK4 step
    payload_mass: float  # kg, the default payload (at the gripper)
    payload_radius: float  # m, the default payload's sphere radius

    def __post_init__(self) -> None:
        for name, value in _validated(self).items():
            object.__setattr__(self, name, value)

    @property
    def total_mass(self) -> float:
        """Quadrotor plus both links, without payload, kg."""
        return self.mass + self.link_masses[0] + self.link_masses[1]

    def link_inertia(self, i: int) -> np.ndarray:
        """Inertia of link i (0 or 1) about its own center, link-frame axes, kg m^2.

        Uniform solid rod of length L_i along the link's z axis, radius link_radius.
        """
        m, length, r = self.link_masses[i], self.link_lengths[i], self.link_radius
        transverse = m * (3.0 * r * r + length * length) / 12.0
        return np.diag([transverse, transverse, 0.5 * m * r * r])


_NON_NEGATIVE = ("gravity", "rotor_inertia", "drag_coefficient")  # zero switches an effect off
_POSITIVE = ("mass", "thrust_coefficient", "arm_length", "base_link_length", "link_radius",
             "physics_step", "payload_mass", "payload_radius")


def _numbers(value: Any, name: str, count: int) -> tuple:
    return finite_numbers(value, name, count, PlantParameterError)


def validate_inertia(value: Any, name: str, allow_singular: bool = False) -> np.ndarray:
    """A 3x3 inertia (or its 3 principal moments): finite, symmetric, definite, physical.

    Returns it as a 3x3 array. ``allow_singular`` accepts positive semi-definite
    (a point mass). Raises PlantParameterError naming ``name``.
    """
    array = np.asarray(value, dtype=object)
    if array.shape == (3,):
        matrix = np.diag(_numbers(value, name, 3))
    elif array.shape == (3, 3):
        matrix = np.array([_numbers(row, f"{name}[{i}]", 3) for i, row in enumerate(value)])
    else:
        raise PlantParameterError(f"{name}: expected 3 principal moments or a 3x3 matrix, got {value!r}")
    scale = float(np.max(np.abs(matrix))) or 1.0
    if np.max(np.abs(matrix - matrix.T)) > 1e-12 * scale:
        raise PlantParameterError(f"{name}: must be symmetric, got {matrix.tolist()}")
    eig = np.linalg.eigvalsh(matrix)
    if allow_singular:
        if eig[0] < -1e-12 * scale:
            raise PlantParameterError(f"{name}: must be positive semi-definite, eigenvalues {eig.tolist()}")
    elif eig[0] <= 0.0:
        raise PlantParameterError(f"{name}: must be positive definite, eigenvalues {eig.tolist()}")
    # A rigid body's principal moments obey the triangle inequality I_a + I_b >= I_c.
    if eig[0] + eig[1] < eig[2] * (1.0 - 1e-9) - 1e-15:
        raise PlantParameterError(
            f"{name}: principal moments {eig.tolist()} break the triangle inequality "
            "I_a + I_b >= I_c (no rigid body has them)")
    return matrix


def _validated(p: PlantParams) -> dict:
    out = {}
    for name in _NON_NEGATIVE + _POSITIVE:
        out[name] = finite_number(getattr(p, name), name, PlantParameterError, positive=name in _POSITIVE,
                                  minimum=0.0)
    out["inertia"] = tuple(tuple(float(x) for x in row) for row in validate_inertia(p.inertia, "inertia"))
    for name in ("link_lengths", "link_masses"):
        values = _numbers(getattr(p, name), name, 2)
        for i, v in enumerate(values):
            if v <= 0.0:
                raise PlantParameterError(f"{name}[{i}]: must be > 0, got {v!r}")
        out[name] = values
    low, high = _numbers(p.rotor_speed_limits, "rotor_speed_limits", 2)
    if not 0.0 <= low < high:
        raise PlantParameterError(f"rotor_speed_limits: need 0 <= min < max, got {[low, high]}")
    out["rotor_speed_limits"] = (low, high)
    limits = p.joint_torque_limits
    if isinstance(limits, (str, bytes)) or not hasattr(limits, "__len__") or len(limits) != 2:
        raise PlantParameterError(f"joint_torque_limits: expected [[min1, max1], [min2, max2]], got {limits!r}")
    pairs = []
    for i, pair in enumerate(limits):
        low, high = _numbers(pair, f"joint_torque_limits[{i}]", 2)
        # Zero torque must be admissible: the hanging arm at rest needs none.
        if not low <= 0.0 <= high or not low < high:
            raise PlantParameterError(f"joint_torque_limits[{i}]: need min <= 0 <= max and min < max, got {[low, high]}")
        pairs.append((low, high))
    out["joint_torque_limits"] = tuple(pairs)
    return out


def plant_params_from_mapping(data: Mapping[str, Any], source: str = "<mapping>") -> PlantParams:
    fields = {f.name for f in dataclasses.fields(PlantParams)}
    check_keys(data, fields, source, PlantParameterError)
    try:
        return PlantParams(**{key: data[key] for key in fields})
    except PlantParameterError as error:
        raise PlantParameterError(f"{source}: {error}") from None


def load_plant_params(path_or_mapping: Union[str, os.PathLike, Mapping[str, Any], None] = None) -> PlantParams:
    """Load and validate plant parameters from a YAML file or a mapping.

    ``None`` loads the package's ``config/plant.yaml``.
    """
    if isinstance(path_or_mapping, Mapping):
        return plant_params_from_mapping(path_or_mapping)
    path = os.fspath(path_or_mapping) if path_or_mapping is not None else config_file("quadmanip_sim", "plant.yaml")
    data = read_yaml(path, PlantParameterError)
    return plant_params_from_mapping(data, source=path)
