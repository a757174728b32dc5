"""The control laws by name, for the nodes, the runner and the command line."""

from __future__ import annotations

import importlib
from typing import Optional

from quadmanip_control.interfaces import Controller

# name -> (module, class); imported on demand so one law's import cost is not paid by the others
CONTROLLERS = {
    "fbl": ("quadmanip_control.fbl", "FBLController"),
    "dflc": ("quadmanip_control.dflc", "DFLCController"),
    "fmrlc": ("quadmanip_control.fmrlc", "FMRLCController"),
}


def make_controller(name: str, config: Optional[str] = None, vehicle=None, period_s: float = 0.002) -> Controller:
    """Build the law ``name`` from its YAML (default: the installed config/<name>.yaml)."""
    if name not in CONTROLLERS:
        raise ValueError(f"unknown controller {name!r}; known: {sorted(CONTROLLERS)}")
    module, cls = CONTROLLERS[name]
    return getattr(importlib.import_module(module), cls).from_config(config, vehicle=vehicle, period_s=period_s)
