"""The control laws by name, for the nodes, the runner and the command line."""

from __future__ import annotations

import importlib
from typing import Optional

from quadmanip_common.protocol import DEFAULT_PERIOD_S
from quadmanip_control.interfaces import Controller, Measurement, Reference

# name -> (module, class); imported on demand so one law's import cost is not paid by the others
CONTROLLERS = {
    "fbl": ("quadmanip_control.laws.fbl", "FBLController"),
    "dflc": ("quadmanip_control.laws.dflc", "DFLCController"),
    "fmrlc": ("quadmanip_control.laws.fmrlc", "FMRLCController"),
}


def make_controller(name: str, config: Optional[str] = None, vehicle=None,
                    period_s: float = DEFAULT_PERIOD_S) -> Controller:
    """Build the law ``name`` from its YAML (default: the installed config/<name>.yaml)."""
    if name not in CONTROLLERS:
        raise ValueError(f"unknown controller {name!r}; known: {sorted(CONTROLLERS)}")
    module, cls = CONTROLLERS[name]
    return getattr(importlib.import_module(module), cls).from_config(config, vehicle=vehicle, period_s=period_s)


def warm_up(controller: Controller) -> None:
    """One update at rest, then ``reset()``: loads the law's compiled kernels now.

    numba loads each kernel from its disk cache on its first call (about 0.4 s
    for FMRLC in all); a node does this before it answers its first state, so
    that in realtime mode the delay cannot engage the simulator's failsafe.
    """
    zeros3, zeros6 = (0.0, 0.0, 0.0), (0.0,) * 6
    controller.update(Measurement(t=0.0, position=zeros3, velocity=zeros3, euler=zeros3, euler_rates=zeros3,
                                  body_rates=zeros3, joint_position=(0.0, 0.0), joint_velocity=(0.0, 0.0)),
                      Reference(zeros6, zeros6, zeros6, zeros6, zeros6))
    controller.reset()
