"""quadmanip_control: the paper's controllers and what they are built from.

The public API, the one import path a user's own law needs::

    from quadmanip_control import Controller, Measurement, Reference, ControlOutput

with what a law is given or may reuse: ``NominalVehicle`` (what
``from_config`` receives), ``load_nominal_vehicle`` and the control ``Mixer``
(eqs. (10)-(13), with its declared saturation strategy).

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
from quadmanip_control.models.mixer import Mixer, MixerResult
from quadmanip_control.models.vehicle import NominalVehicle, load_nominal_vehicle

__all__ = ["ChannelStatus", "ControlOutput", "Controller", "ControllerStatusData", "Measurement", "Mixer",
           "MixerResult", "NominalVehicle", "Reference", "SETPOINT_CHANNELS", "load_nominal_vehicle"]
