"""Angle wrapping, shared by the control laws (plain Python and their numba kernels)."""

from __future__ import annotations

import math

from quadmanip_common.jit import kernel


@kernel
def wrap_angle(angle):
    """``angle`` in [-pi, pi), so an angular error takes the short way round."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
