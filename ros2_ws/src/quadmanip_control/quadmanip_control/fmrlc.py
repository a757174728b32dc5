"""FMRLC: the fuzzy model reference learning controller (paper section V, Table II).

Fig. 5 with FLC_z, FLC_phi, FLC_theta, FLC_psi, FLC_theta1, FLC_theta2 each
replaced by the learning channel of Fig. 6 (:mod:`quadmanip_control.fmrlc_channel`):

    Z      -> total thrust T (no weight offset: the learning must find it)
    phi    -> Ta1, reference phi_d from FLCy
    theta  -> Ta2, reference theta_d from FLCx
    psi    -> Ta3
    theta1 -> joint torque T_m1,  theta2 -> joint torque T_m2

FLCx and FLCy are the DFLC's (:class:`~quadmanip_control.position_flc.HorizontalPositionFLC`),
unchanged, with the gains of ``config/dflc.yaml``. The mixer turns (T, Ta1,
Ta2, Ta3) into rotor speeds.
"""

from __future__ import annotations

import math
import os
from typing import Any, Mapping, Optional, Union

import numpy as np

from quadmanip_control.channels import PSI, THETA1, THETA2, Z
from quadmanip_control.config_files import config_file, read_yaml
from quadmanip_control.dflc import parse_config as parse_dflc_config
from quadmanip_control.fmrlc_channel import N_SETS, OUT_U, STATUS, ChannelBank, FmrlcError, LearningChannel
from quadmanip_control.interfaces import (ChannelStatus, ControlOutput, Controller,
                                          ControllerStatusData, Measurement, Reference)
from quadmanip_control.mixer import Mixer
from quadmanip_control.position_flc import HorizontalPositionFLC
from quadmanip_control.vehicle_model import NominalVehicle, load_nominal_vehicle

LEARNING_CHANNELS = ("Z", "phi", "theta", "psi", "theta1", "theta2")
CHANNEL_KEYS = ("g_e", "g_c", "g_u", "g_ye", "g_yc", "g_p", "tau_c", "T_a", "e_floor", "c_floor")
COMMON_KEYS = {"d": 1, "deadband": 0.01, "center_limit": None, "auto_tune": True}
RULE_FILE_FORMAT = "quadmanip-fmrlc-rule-bases/1"


def _number(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise FmrlcError(f"{key}: expected a finite number, got {value!r}")
    return float(value)


def _channel_parameters(data: Any, where: str) -> dict:
    if not isinstance(data, Mapping):
        raise FmrlcError(f"{where}: expected a mapping of {list(CHANNEL_KEYS)}, got {data!r}")
    unknown = sorted(set(data) - set(CHANNEL_KEYS))
    missing = [k for k in CHANNEL_KEYS if k not in data]
    if unknown or missing:
        raise FmrlcError(f"{where}: unknown key(s) {unknown}, missing key(s) {missing}")
    values = {key: _number(data[key], f"{where}.{key}") for key in CHANNEL_KEYS}
    for key, value in values.items():
        if value <= 0.0:
            raise FmrlcError(f"{where}.{key}: must be > 0, got {value!r}")
    return values


def load_fmrlc_config(path: Optional[str] = None, parameter_set: Optional[str] = None) -> dict:
    """Read and validate an FMRLC file; return {"set", "common", "channels", "position_flc"}.

    Every set is validated; ``channels`` maps each of Z phi theta psi theta1
    theta2 to its parameters from the set named by ``parameter_set`` (default:
    the file's ``use``); ``position_flc`` is the absolute path of the file FLCx
    and FLCy come from.
    """
    path = path or config_file("fmrlc.yaml")
    data = read_yaml(path, FmrlcError)
    if not isinstance(data, Mapping):
        raise FmrlcError(f"{path}: expected a mapping at the top level")
    unknown = sorted(set(data) - {"use", "common", "position_flc", "sets"})
    if unknown:
        raise FmrlcError(f"{path}: unknown top-level key(s) {unknown}")
    sets = data.get("sets")
    if not isinstance(sets, Mapping) or not sets:
        raise FmrlcError(f"{path}: sets: expected a mapping of named parameter sets")
    use = data.get("use")
    if use not in sets:
        raise FmrlcError(f"{path}: use: must name one of the sets {sorted(sets)}, got {use!r}")
    if parameter_set is not None:
        if parameter_set not in sets:
            raise FmrlcError(f"{path}: parameter set {parameter_set!r} is not one of {sorted(sets)}")
        use = parameter_set
    parsed = {}
    for name, chosen in sets.items():
        if not isinstance(chosen, Mapping):
            raise FmrlcError(f"{path}: sets.{name}: expected a mapping of channels")
        extra = sorted(set(chosen) - set(LEARNING_CHANNELS))
        absent = [c for c in LEARNING_CHANNELS if c not in chosen]
        if extra or absent:
            raise FmrlcError(f"{path}: sets.{name}: unknown channel(s) {extra}, missing channel(s) {absent}")
        parsed[name] = {c: _channel_parameters(chosen[c], f"{path}: sets.{name}.{c}") for c in LEARNING_CHANNELS}
    channels = parsed[use]
    common = dict(COMMON_KEYS)
    given = data.get("common") or {}
    if not isinstance(given, Mapping):
        raise FmrlcError(f"{path}: common: expected a mapping")
    unknown = sorted(set(given) - set(COMMON_KEYS))
    if unknown:
        raise FmrlcError(f"{path}: common: unknown key(s) {unknown}; known: {sorted(COMMON_KEYS)}")
    common.update(given)
    if isinstance(common["d"], bool) or not isinstance(common["d"], int) or common["d"] < 1:
        raise FmrlcError(f"{path}: common.d: must be an integer >= 1, got {common['d']!r}")
    common["deadband"] = _number(common["deadband"], f"{path}: common.deadband")
    if not 0.0 <= common["deadband"] < 1.0:
        raise FmrlcError(f"{path}: common.deadband: must be in [0, 1), got {common['deadband']!r}")
    if common["center_limit"] is not None:
        common["center_limit"] = _number(common["center_limit"], f"{path}: common.center_limit")
        if common["center_limit"] <= 0.0:
            raise FmrlcError(f"{path}: common.center_limit: must be > 0 or null, got {common['center_limit']!r}")
    if not isinstance(common["auto_tune"], bool):
        raise FmrlcError(f"{path}: common.auto_tune: must be true or false, got {common['auto_tune']!r}")
    position_flc = data.get("position_flc")
    if not isinstance(position_flc, str) or not position_flc:
        raise FmrlcError(f"{path}: position_flc: expected the name of the DFLC file, got {position_flc!r}")
    position_flc = os.path.join(os.path.dirname(os.path.abspath(path)), position_flc)
    return {"set": use, "common": common, "channels": channels, "position_flc": position_flc}


def _position_flc_from_dflc(path: str, period_s: float):
    """FLCx and FLCy exactly as the DFLC builds them from ``path`` (config/dflc.yaml, its ``use`` set)."""
    options = parse_dflc_config(read_yaml(path, FmrlcError), path)
    return HorizontalPositionFLC(options["gains"]["X"], options["gains"]["Y"], period_s,
                                 options["max_tilt_rad"], options["defuzzification"],
                                 options["xy_error_rate"])


class FMRLCController(Controller):
    """Six learning channels, FLCx/FLCy and the mixer (paper section V)."""

    name = "fmrlc"

    def __init__(self, channels: Mapping[str, LearningChannel], position_flc, mixer: Mixer,
                 vehicle: NominalVehicle, period_s: float = 0.002, parameter_set: str = ""):
        super().__init__(period_s)
        missing = [c for c in LEARNING_CHANNELS if c not in channels]
        if missing:
            raise FmrlcError(f"channels: missing {missing}")
        self.channels = {name: channels[name] for name in LEARNING_CHANNELS}
        for name, channel in self.channels.items():
            if abs(channel.period_s - self.period_s) > 1e-12:
                raise FmrlcError(f"channels.{name}: period {channel.period_s} s differs from {self.period_s} s")
        self.position_flc = position_flc
        self.mixer = mixer
        self.parameter_set = parameter_set
        self._torque_limits = tuple(vehicle.joint_torque_limit)  # N m
        self._ordered = tuple(self.channels[n] for n in LEARNING_CHANNELS)
        self._bank = ChannelBank(self._ordered)  # one kernel call steps all six, in this order
        self._warm_start = None  # {channel: (rules, g_e, g_c)} that reset() restores, or None

    @classmethod
    def from_config(cls, path: Optional[str] = None, vehicle: Optional[NominalVehicle] = None,
                    period_s: float = 0.002, parameter_set: Optional[str] = None) -> "FMRLCController":
        """Build from ``config/fmrlc.yaml`` (or ``path``) and the nominal vehicle.

        ``parameter_set`` overrides the file's ``use`` (e.g. "paper" for Table II).
        """
        config = load_fmrlc_config(path, parameter_set)
        vehicle = vehicle or load_nominal_vehicle()
        common = config["common"]
        channels = {name: LearningChannel(name, period_s, d=common["d"], deadband=common["deadband"],
                                          center_limit=common["center_limit"],
                                          auto_tune=common["auto_tune"], wrap_angle=(name == "psi"),
                                          **params)
                    for name, params in config["channels"].items()}
        return cls(channels, _position_flc_from_dflc(config["position_flc"], period_s),
                   Mixer.from_vehicle(vehicle), vehicle, period_s, config["set"])

    @property
    def learning(self) -> bool:
        """False freezes every rule base (the FMRLC then acts as a fixed fuzzy controller)."""
        return all(channel.learning for channel in self._ordered)

    @learning.setter
    def learning(self, on: bool) -> None:
        for channel in self._ordered:
            channel.learning = bool(on)

    def reset(self) -> None:
        """Forget everything, the learned rule bases included.

        After ``load_rule_bases(path, keep_on_reset=True)`` the rule bases and
        gains go back to that file's instead of zero (a warm start that
        survives the runner's and the node's reset).
        """
        self.position_flc.reset()
        for channel in self._ordered:
            channel.reset()
        if self._warm_start is not None:
            self._apply(self._warm_start)

    def _apply(self, rule_bases) -> None:
        for name, (rules, g_e, g_c) in rule_bases.items():
            controller = self.channels[name].controller
            controller.rule_base = rules
            controller.g_e, controller.g_c = g_e, g_c

    def update(self, measurement: Measurement, reference: Reference) -> ControlOutput:
        theta_d, phi_d, e_xb, e_yb = self.position_flc.update(measurement, reference)
        position, euler, joints = reference.position, measurement.euler, measurement.joint_position
        # r and y of Z, phi, theta, psi, theta1, theta2 (LEARNING_CHANNELS order)
        self._bank.update((float(position[Z]), float(phi_d), float(theta_d), float(position[PSI]),
                           float(position[THETA1]), float(position[THETA2])),
                          (float(measurement.position[2]), float(euler[0]), float(euler[1]), float(euler[2]),
                           float(joints[0]), float(joints[1])))
        rows = self._bank.state[:, STATUS].tolist()  # each channel's ChannelStatus fields, as floats
        thrust, ta1, ta2, ta3 = rows[0][OUT_U], rows[1][OUT_U], rows[2][OUT_U], rows[3][OUT_U]
        limit1, limit2 = self._torque_limits
        tau1 = max(-limit1, min(limit1, rows[4][OUT_U]))
        tau2 = max(-limit2, min(limit2, rows[5][OUT_U]))
        rows[4][OUT_U], rows[5][OUT_U] = tau1, tau2  # the joints report the torque sent
        mixed = self.mixer.speeds_from_wrench(thrust, ta1, ta2, ta3)
        status = {"X": ChannelStatus(e_xb, theta_d), "Y": ChannelStatus(e_yb, phi_d)}
        for name, row in zip(LEARNING_CHANNELS, rows):
            status[name] = ChannelStatus(*row)
        return ControlOutput(mixed.rotor_speeds, (tau1, tau2),
                             ControllerStatusData(status, mixed.saturated, mixed.action,
                                                  (thrust, ta1, ta2, ta3), mixed.achieved))

    # --- warm start: the learned rule bases, one .npz file per run ---------------------------

    def save_rule_bases(self, path: Union[str, os.PathLike]) -> None:
        """Write every channel's rule base, g_u and current g_e, g_c to ``path`` (.npz)."""
        arrays = {"format": np.array(RULE_FILE_FORMAT), "channels": np.array(LEARNING_CHANNELS)}
        for name, channel in self.channels.items():
            g = channel.controller
            arrays[f"{name}.rules"] = g.rule_base
            arrays[f"{name}.gains"] = np.array([g.g_e, g.g_c, g.g_u])
        with open(path, "wb") as stream:  # a file object keeps numpy from appending ".npz"
            np.savez(stream, **arrays)

    def load_rule_bases(self, path: Union[str, os.PathLike], keep_on_reset: bool = False) -> None:
        """Load a file written by ``save_rule_bases``; all-or-nothing, validated first.

        With ``keep_on_reset`` the loaded rule bases are also what ``reset()``
        returns to.

        The rule bases are normalised by g_u, so a file saved with another g_u
        is refused rather than silently rescaled.
        """
        try:
            with np.load(path, allow_pickle=False) as data:
                contents = {key: data[key] for key in data.files}
        except (OSError, ValueError) as error:
            raise FmrlcError(f"{path}: not a readable .npz rule-base file: {error}") from error
        if "format" not in contents or str(contents["format"]) != RULE_FILE_FORMAT:
            raise FmrlcError(f"{path}: format: expected {RULE_FILE_FORMAT!r}, "
                             f"got {str(contents.get('format', '<missing>'))!r}")
        names = tuple(str(n) for n in contents.get("channels", ()))
        if names != LEARNING_CHANNELS:
            raise FmrlcError(f"{path}: channels: expected {list(LEARNING_CHANNELS)}, got {list(names)}")
        loaded = {}
        for name in LEARNING_CHANNELS:
            rules, gains = contents.get(f"{name}.rules"), contents.get(f"{name}.gains")
            if rules is None or gains is None:
                raise FmrlcError(f"{path}: {name}: missing '{name}.rules' or '{name}.gains'")
            if rules.shape != (N_SETS, N_SETS) or not np.all(np.isfinite(rules)):
                raise FmrlcError(f"{path}: {name}.rules: expected {N_SETS}x{N_SETS} finite centres, "
                                 f"got shape {rules.shape}")
            if gains.shape != (3,) or not np.all(np.isfinite(gains)) or np.any(gains <= 0.0):
                raise FmrlcError(f"{path}: {name}.gains: expected 3 finite positive numbers (g_e, g_c, g_u)")
            g_u = self.channels[name].controller.g_u
            if not math.isclose(float(gains[2]), g_u, rel_tol=1e-9):
                raise FmrlcError(f"{path}: {name}.gains: saved g_u {float(gains[2])!r} differs from the "
                                 f"controller's {g_u!r}; the normalised rule base would mean another law")
            loaded[name] = (rules, float(gains[0]), float(gains[1]))
        self._apply(loaded)
        if keep_on_reset:
            self._warm_start = loaded
