"""The DFLC's configuration file (config/dflc.yaml): gain sets of the eight FLCs and the options.

Read by the DFLC and, for FLCx and FLCy, by the FMRLC (which keeps them).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Optional

from quadmanip_common.config_files import config_file, read_yaml
from quadmanip_common.validation import finite_number
from quadmanip_control.fuzzy import DEFUZZIFICATIONS, FLCGains
from quadmanip_control.laws.position_flc import ERROR_RATES

FLC_CHANNELS = ("X", "Y", "Z", "phi", "theta", "psi", "theta1", "theta2")


class DFLCConfigError(ValueError):
    """A DFLC configuration broke a rule; the message names the key."""


def check_channels(gains: Mapping[str, Any], where: str) -> None:
    """Exactly the eight FLC channels, or a DFLCConfigError naming what is missing or unknown."""
    missing = [c for c in FLC_CHANNELS if c not in gains]
    unknown = sorted(set(gains) - set(FLC_CHANNELS))
    if missing or unknown:
        raise DFLCConfigError(f"{where}: need exactly the channels {list(FLC_CHANNELS)}; "
                              f"missing {missing}, unknown {unknown}")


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
    tilt = finite_number(data["max_tilt_rad"], f"{source}: max_tilt_rad", DFLCConfigError)
    if not 0.0 < tilt < 0.5 * math.pi:
        raise DFLCConfigError(f"{source}: max_tilt_rad: must be in (0, pi/2), got {tilt!r}")
    gains = {}
    for name, gain_set in sets.items():  # validate every set, not only the one in use
        where = f"{source}: gain_sets.{name}"
        if not isinstance(gain_set, Mapping):
            raise DFLCConfigError(f"{where}: expected a mapping of channels to [k_e, k_c, k_u]")
        check_channels(gain_set, where)
        parsed = {}
        for c in FLC_CHANNELS:
            triple = gain_set[c]
            if not isinstance(triple, (list, tuple)) or len(triple) != 3:
                raise DFLCConfigError(f"{where}.{c}: expected [k_e, k_c, k_u], got {triple!r}")
            values = [finite_number(v, f"{where}.{c}[{i}]", DFLCConfigError) for i, v in enumerate(triple)]
            for label, v in zip(("k_e", "k_c", "k_u"), values):
                if v <= 0.0:
                    raise DFLCConfigError(f"{where}.{c}: {label} must be > 0, got {v!r}")
            parsed[c] = FLCGains(*values)
        gains[name] = parsed
    return {"gains": gains[use], "use": use, "max_tilt_rad": tilt, "defuzzification": data["defuzzification"],
            "xy_error_rate": data["xy_error_rate"]}


def load_dflc_config(path: Optional[str] = None) -> dict:
    """Read and validate ``path`` (default: the installed config/dflc.yaml); see ``parse_config``."""
    path = path or config_file("quadmanip_control", "dflc.yaml")
    return parse_config(read_yaml(path, DFLCConfigError), path)
