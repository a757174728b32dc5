"""A run's time series: one row per simulator state, as numpy columns.

Built step by step by the in-process runner, or at once from a recorded bag;
metrics and plots read only this, so both paths are analysed the same way.
"""

from __future__ import annotations

from typing import Dict, Optional

import numpy as np

# column -> width; names follow quadmanip_msgs (State, Setpoint, ActuatorCommand, ControllerStatus)
COLUMNS = {
    "step": 1, "t": 1,
    "position": 3, "velocity": 3, "euler": 3, "euler_rates": 3, "body_rates": 3,
    "joint_position": 2, "joint_velocity": 2,
    "rotor_speeds": 4, "joint_torques": 2,  # applied by the plant
    "payload_mass": 1, "arm_force": 3, "arm_moment": 3, "end_effector_position": 3,
    "reference_position": 6, "reference_velocity": 6,  # Setpoint, X Y Z psi theta1 theta2
    "command_rotor_speeds": 4, "command_joint_torques": 2,  # ActuatorCommand (NaN where none)
    "mixer_saturated": 1,
}
STATE_FIELDS = ("position", "velocity", "euler", "euler_rates", "body_rates", "joint_position",
                "joint_velocity", "rotor_speeds", "joint_torques", "arm_force", "arm_moment",
                "end_effector_position")


class TimeSeries:
    def __init__(self, capacity: int = 0, columns: Optional[Dict[str, np.ndarray]] = None):
        if columns is not None:
            self.columns = {name: np.asarray(columns[name], dtype=float).reshape(len(columns["t"]), width)
                            for name, width in COLUMNS.items()}
            self._length = len(columns["t"])
        else:
            self.columns = {name: np.full((capacity, width), np.nan) for name, width in COLUMNS.items()}
            self._length = 0

    def __len__(self) -> int:
        return self._length

    def __getattr__(self, name: str) -> np.ndarray:
        columns = self.__dict__.get("columns")
        if columns is None or name not in columns:
            raise AttributeError(name)
        column = columns[name][: self._length]
        return column[:, 0] if column.shape[1] == 1 else column

    def append(self, step, t, observation, reference, output) -> None:
        """Add the row of one state: the plant's observation, the setpoint, the controller's answer."""
        i = self._length
        c = self.columns
        c["step"][i, 0] = step
        c["t"][i, 0] = t
        for name in STATE_FIELDS:
            c[name][i] = getattr(observation, name)
        c["payload_mass"][i, 0] = observation.payload_mass
        c["reference_position"][i] = reference.position
        c["reference_velocity"][i] = reference.velocity
        if output is not None:
            c["command_rotor_speeds"][i] = output.rotor_speeds
            c["command_joint_torques"][i] = output.joint_torques
            c["mixer_saturated"][i, 0] = float(output.status.mixer_saturated)
        self._length = i + 1

    def trimmed(self) -> "TimeSeries":
        return TimeSeries(columns={name: column[: self._length] for name, column in self.columns.items()})

    def tracked(self) -> np.ndarray:
        """Measured X Y Z psi theta1 theta2, in setpoint channel order, shape (N, 6)."""
        return np.column_stack([self.position, self.euler[:, 2], self.joint_position])

    def tracking_error(self) -> np.ndarray:
        """Reference minus measurement for X Y Z psi theta1 theta2, shape (N, 6)."""
        return self.reference_position - self.tracked()
