"""Direct fuzzy logic control (DFLC), paper section IV, Fig. 5, Table I.

Eight PD-like Mamdani FLCs, one per controlled variable:

    FLCx, FLCy  (X, Y errors rotated by eqs. (17)-(18)) -> theta_d, phi_d
    FLCz        -> T   = K_u,z * FLC + offset (offset = nominal weight)
    FLCphi      -> Ta1 (tracks phi_d)
    FLCtheta    -> Ta2 (tracks theta_d)
    FLCpsi      -> Ta3
    FLCtheta1/2 -> joint torques T_m1, T_m2
    then the control mixer (G^-1, eqs. (10)-(13)) gives the rotor speeds.

Every FLC: e = r - y scaled by K_e and clipped to [-1, 1], error rate c
scaled by K_c and clipped to [-3, 3], three symmetric triangles N Z P on each
input and on the output, the 3x3 PD-like rule base u = sat(e + c), min-max
inference, exact centre of gravity of the union (``fuzzy.section_iv_engine``),
output scaled by K_u.  The paper takes its rule base from its ref. [12],
which could not be found; the standard PD-like table is our assumption.

Error rate c, by channel (defined here; the paper does not say):
- X, Y, Z, psi, theta1, theta2: setpoint velocity minus measured velocity
  (the trajectory gives the first; the state gives a clean second, so no
  differencing of positions and no one-step lag);
- phi, theta: minus the measured Euler rate, i.e. the desired angles'
  rate is taken as zero (theta_d, phi_d come out of FLCx/FLCy and
  differentiating them would inject their steps into Ta1, Ta2).

The offset is the nominal weight, NominalVehicle.hover_thrust (body and arm,
no payload): as in the paper the controller knows nothing of the payload, so
holding it leaves a Z error (section VI).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Optional


from quadmanip_control.channels import PSI, THETA1, THETA2, Z
from quadmanip_control.config_files import config_file, read_yaml
from quadmanip_control.fuzzy import DEFUZZIFICATIONS, FLCGains, FuzzyError, ScaledFLC, section_iv_engine
from quadmanip_control.interfaces import (ChannelStatus, ControlOutput, Controller, ControllerStatusData,
                                          Measurement, Reference)
from quadmanip_control.mixer import Mixer
from quadmanip_control.position_flc import ERROR_RATES, HorizontalPositionFLC
from quadmanip_control.vehicle_model import NominalVehicle, load_nominal_vehicle

FLC_CHANNELS = ("X", "Y", "Z", "phi", "theta", "psi", "theta1", "theta2")


class DFLCConfigError(ValueError):
    """A DFLC configuration broke a rule; the message names the key."""


def _wrap_angle(angle: float) -> float:
    """Angle in [-pi, pi), so a yaw error takes the short way round."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _check_channels(gains: Mapping[str, Any], where: str) -> None:
    """Exactly the eight FLC channels, or a DFLCConfigError naming what is missing or unknown."""
    missing = [c for c in FLC_CHANNELS if c not in gains]
    unknown = sorted(set(gains) - set(FLC_CHANNELS))
    if missing or unknown:
        raise DFLCConfigError(f"{where}: need exactly the channels {list(FLC_CHANNELS)}; "
                              f"missing {missing}, unknown {unknown}")


class DFLCController(Controller):
    """The DFLC law of Fig. 5 behind the shared Controller interface.

    Thrust is FLCz's output plus the nominal weight, with no 1/(cos phi cos
    theta) tilt correction (the paper adds only the offset).  Status: X and Y
    report the body-frame errors of (17)-(18) and theta_d, phi_d as outputs;
    Z the total thrust (N); phi, theta, psi the moments Ta1..Ta3 (N m);
    theta1, theta2 the joint torques after the torque limit (N m).
    """

    name = "dflc"

    def __init__(self, gains: Mapping[str, Any], vehicle: NominalVehicle, period_s: float = 0.002,
                 max_tilt_rad: float = 0.35, defuzzification: str = "cog", xy_error_rate: str = "velocity"):
        super().__init__(period_s)
        if not isinstance(gains, Mapping):
            raise DFLCConfigError(f"gains: expected a mapping of {list(FLC_CHANNELS)}, got {type(gains).__name__}")
        _check_channels(gains, "gains")
        if defuzzification not in DEFUZZIFICATIONS:
            raise DFLCConfigError(f"defuzzification: must be one of {DEFUZZIFICATIONS}, got {defuzzification!r}")
        try:
            self.gains = {c: FLCGains.coerce(gains[c], f"gains.{c}") for c in FLC_CHANNELS}
            self.position_flc = HorizontalPositionFLC(self.gains["X"], self.gains["Y"], period_s, max_tilt_rad,
                                                      defuzzification, xy_error_rate)
        except FuzzyError as error:
            raise DFLCConfigError(str(error)) from None
        self._flc = {c: ScaledFLC(self.gains[c], section_iv_engine(defuzzification))
                     for c in FLC_CHANNELS[2:]}
        self._flcs = tuple(self._flc[c] for c in FLC_CHANNELS[2:])  # Z phi theta psi theta1 theta2, for update()
        self.vehicle = vehicle
        self.mixer = Mixer.from_vehicle(vehicle)
        self.weight_offset = vehicle.hover_thrust  # N, paper IV: "equal to the total weight"
        self.joint_torque_limit = tuple(vehicle.joint_torque_limit)  # N m
        self.defuzzification = defuzzification

    @classmethod
    def from_config(cls, path: Optional[str] = None, vehicle: Optional[NominalVehicle] = None,
                    period_s: float = 0.002) -> "DFLCController":
        """Build from config/dflc.yaml (or ``path``) and the nominal vehicle (default file)."""
        path = path or config_file("dflc.yaml")
        data = read_yaml(path, DFLCConfigError)
        return cls.from_mapping(data, vehicle=vehicle, period_s=period_s, source=path)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], vehicle: Optional[NominalVehicle] = None,
                     period_s: float = 0.002, source: str = "<mapping>") -> "DFLCController":
        options = parse_config(data, source)
        vehicle = vehicle if vehicle is not None else load_nominal_vehicle()
        return cls(options["gains"], vehicle, period_s, options["max_tilt_rad"], options["defuzzification"],
                   options["xy_error_rate"])

    def reset(self) -> None:
        self.position_flc.reset()

    def update(self, measurement: Measurement, reference: Reference) -> ControlOutput:
        m, r = measurement, reference
        phi, theta, psi = m.euler
        phi_rate, theta_rate, psi_rate = m.euler_rates
        position, velocity = r.position, r.velocity
        theta_d, phi_d, e_xb, e_yb = self.position_flc.update(m, r)
        flc_z, flc_phi, flc_theta, flc_psi, flc_theta1, flc_theta2 = self._flcs
        e_z = position[Z] - m.position[2]
        e_phi = phi_d - phi
        e_theta = theta_d - theta
        e_psi = _wrap_angle(position[PSI] - psi)
        e_theta1 = position[THETA1] - m.joint_position[0]
        e_theta2 = position[THETA2] - m.joint_position[1]
        thrust = flc_z(e_z, velocity[Z] - m.velocity[2]) + self.weight_offset
        ta1 = flc_phi(e_phi, -phi_rate)
        ta2 = flc_theta(e_theta, -theta_rate)
        ta3 = flc_psi(e_psi, velocity[PSI] - psi_rate)
        tau1 = flc_theta1(e_theta1, velocity[THETA1] - m.joint_velocity[0])
        tau2 = flc_theta2(e_theta2, velocity[THETA2] - m.joint_velocity[1])
        requested = (thrust, ta1, ta2, ta3)
        mixed = self.mixer.speeds_from_wrench(thrust, ta1, ta2, ta3)
        lim1, lim2 = self.joint_torque_limit
        torques = (max(-lim1, min(lim1, tau1)), max(-lim2, min(lim2, tau2)))

        channels = {"X": ChannelStatus(e_xb, theta_d), "Y": ChannelStatus(e_yb, phi_d),
                    "Z": ChannelStatus(e_z, thrust), "phi": ChannelStatus(e_phi, ta1),
                    "theta": ChannelStatus(e_theta, ta2), "psi": ChannelStatus(e_psi, ta3),
                    "theta1": ChannelStatus(e_theta1, torques[0]), "theta2": ChannelStatus(e_theta2, torques[1])}
        status = ControllerStatusData(channels, mixed.saturated, mixed.action, requested, mixed.achieved)
        return ControlOutput(mixed.rotor_speeds, torques, status)


def _number(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise DFLCConfigError(f"{key}: expected a finite number, got {value!r}")
    return float(value)


_TOP_KEYS = ("use", "defuzzification", "xy_error_rate", "max_tilt_rad", "gain_sets")


def parse_config(data: Any, source: str = "<mapping>") -> dict:
    """Validate a dflc.yaml mapping; return gains of the chosen set and the options."""
    if not isinstance(data, Mapping):
        raise DFLCConfigError(f"{source}: expected a mapping of keys, got {type(data).__name__}")
    unknown = sorted(set(data) - set(_TOP_KEYS))
    if unknown:
        raise DFLCConfigError(f"{source}: unknown key(s) {unknown}; known: {list(_TOP_KEYS)}")
    missing = [k for k in _TOP_KEYS if k not in data]
    if missing:
        raise DFLCConfigError(f"{source}: missing key(s) {missing}")
    sets = data["gain_sets"]
    if not isinstance(sets, Mapping) or not sets:
        raise DFLCConfigError(f"{source}: gain_sets: expected a non-empty mapping of named gain sets")
    use = data["use"]
    if use not in sets:
        raise DFLCConfigError(f"{source}: use: {use!r} is not one of gain_sets {sorted(sets)}")
    if data["defuzzification"] not in DEFUZZIFICATIONS:
        raise DFLCConfigError(f"{source}: defuzzification: must be one of {DEFUZZIFICATIONS}, "
                              f"got {data['defuzzification']!r}")
    if data["xy_error_rate"] not in ERROR_RATES:
        raise DFLCConfigError(f"{source}: xy_error_rate: must be one of {ERROR_RATES}, got {data['xy_error_rate']!r}")
    tilt = _number(data["max_tilt_rad"], f"{source}: max_tilt_rad")
    if not 0.0 < tilt < 0.5 * math.pi:
        raise DFLCConfigError(f"{source}: max_tilt_rad: must be in (0, pi/2), got {tilt!r}")
    gains = {}
    for name, gain_set in sets.items():  # validate every set, not only the one in use
        where = f"{source}: gain_sets.{name}"
        if not isinstance(gain_set, Mapping):
            raise DFLCConfigError(f"{where}: expected a mapping of channels to [k_e, k_c, k_u]")
        _check_channels(gain_set, where)
        parsed = {}
        for c in FLC_CHANNELS:
            triple = gain_set[c]
            if not isinstance(triple, (list, tuple)) or len(triple) != 3:
                raise DFLCConfigError(f"{where}.{c}: expected [k_e, k_c, k_u], got {triple!r}")
            values = [_number(v, f"{where}.{c}[{i}]") for i, v in enumerate(triple)]
            for label, v in zip(("k_e", "k_c", "k_u"), values):
                if v <= 0.0:
                    raise DFLCConfigError(f"{where}.{c}: {label} must be > 0, got {v!r}")
            parsed[c] = FLCGains(*values)
        gains[name] = parsed
    return {"gains": gains[use], "use": use, "max_tilt_rad": tilt, "defuzzification": data["defuzzification"],
            "xy_error_rate": data["xy_error_rate"]}
