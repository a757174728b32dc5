"""The controllers' nominal vehicle: what every control law believes.

Deliberately separate from the simulator's truth model (``quadmanip_sim``):
a controller never sees the plant's parameters, and never the payload.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Mapping, Union


from quadmanip_common.config_files import config_file, read_yaml
from quadmanip_common.validation import check_keys, finite_number


class VehicleModelError(ValueError):
    """A nominal-vehicle file or mapping broke a rule; the message names the key."""


@dataclasses.dataclass(frozen=True)
class NominalVehicle:
    gravity: float  # m/s^2
    mass: float  # kg, quadrotor body m
    inertia: tuple  # kg m^2, (Ix, Iy, Iz)
    rotor_inertia: float  # kg m^2, Ir
    thrust_coefficient: float  # N s^2, b
    drag_coefficient: float  # N m s^2, Kd
    arm_length: float  # m, d
    base_link_length: float  # m, L0
    link_lengths: tuple  # m, (L1, L2)
    link_masses: tuple  # kg, (m1, m2)
    link_radius: float  # m
    rotor_speed_limits: tuple  # rad/s, (min, max)
    joint_torque_limit: tuple  # N m, (|T_m1|max, |T_m2|max)

    @property
    def total_mass(self) -> float:
        """Quadrotor plus arm (no payload), kg."""
        return self.mass + sum(self.link_masses)

    @property
    def hover_thrust(self) -> float:
        """Total thrust that holds the nominal vehicle's weight, N."""
        return self.total_mass * self.gravity

    def link_inertia(self, i: int) -> tuple:
        """Principal inertia (Ixx, Iyy, Izz) of link i (0 or 1) about its center, kg m^2.

        Uniform solid rod of length L along its z axis and radius link_radius.
        """
        m, length, r = self.link_masses[i], self.link_lengths[i], self.link_radius
        transverse = m * (3.0 * r * r + length * length) / 12.0
        return (transverse, transverse, 0.5 * m * r * r)


_POSITIVE = ("gravity", "mass", "rotor_inertia", "thrust_coefficient", "drag_coefficient",
             "arm_length", "base_link_length", "link_radius")
_VECTORS = {"inertia": 3, "link_lengths": 2, "link_masses": 2, "rotor_speed_limits": 2,
            "joint_torque_limit": 2}


def nominal_vehicle_from_mapping(data: Mapping[str, Any], source: str = "<mapping>") -> NominalVehicle:
    fields = {f.name for f in dataclasses.fields(NominalVehicle)}
    check_keys(data, fields, source, VehicleModelError)
    values = {}
    for key in fields:
        if key in _VECTORS:
            seq = data[key]
            if not isinstance(seq, (list, tuple)) or len(seq) != _VECTORS[key]:
                raise VehicleModelError(f"{source}: {key}: expected a list of {_VECTORS[key]} numbers, got {seq!r}")
            values[key] = tuple(finite_number(v, f"{source}: {key}[{i}]", VehicleModelError)
                                for i, v in enumerate(seq))
            if key != "rotor_speed_limits" and min(values[key]) <= 0.0:
                raise VehicleModelError(f"{source}: {key}: every entry must be > 0, got {seq!r}")
        else:
            values[key] = finite_number(data[key], f"{source}: {key}", VehicleModelError)
            if key in _POSITIVE and values[key] <= 0.0:
                raise VehicleModelError(f"{source}: {key}: must be > 0, got {data[key]!r}")
    low, high = values["rotor_speed_limits"]
    if not 0.0 <= low < high:
        raise VehicleModelError(f"{source}: rotor_speed_limits: need 0 <= min < max, got {[low, high]}")
    return NominalVehicle(**values)


def load_nominal_vehicle(path: Union[str, None] = None) -> NominalVehicle:
    """Load and validate the nominal vehicle (default: the installed config/nominal_vehicle.yaml)."""
    path = path or config_file("quadmanip_control", "nominal_vehicle.yaml")
    data = read_yaml(path, VehicleModelError)
    return nominal_vehicle_from_mapping(data, source=path)
