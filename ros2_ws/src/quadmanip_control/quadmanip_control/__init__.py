"""quadmanip_control: the paper's controllers and what they are built from.

The public API, the one import path a user's own law needs::

    from quadmanip_control import Controller, Measurement, Reference, ControlOutput

Subpackages, by what they are:

- ``laws``: the control laws (``fbl``, ``dflc``, ``fmrlc``, the shared FLCx/FLCy
  ``position_flc``, their configuration files and the ``registry`` by name);
- ``fuzzy``: the Mamdani fuzzy engine both fuzzy laws use;
- ``learning``: FMRLC's learning channel, one part per file;
- ``models``: what a controller believes about the vehicle (the nominal
  vehicle, the nominal arm dynamics, the control mixer);
- ``reference``: quintic trajectories and scenarios;
- ``nodes``: the controller and trajectory nodes (the only rclpy users).

No module outside ``nodes`` imports rclpy.
"""

from quadmanip_control.channels import SETPOINT_CHANNELS
from quadmanip_control.interfaces import (ChannelStatus, ControllerStatusData, ControlOutput, Controller, Measurement,
                                          Reference)

__all__ = ["ChannelStatus", "ControlOutput", "Controller", "ControllerStatusData", "Measurement", "Reference",
           "SETPOINT_CHANNELS"]
