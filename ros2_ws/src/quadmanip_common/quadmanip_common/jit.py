"""The ``@kernel`` decorator: the numeric hot paths of the plant and the controllers, compiled by numba.

``@kernel`` marks a plain-Python function of floats, tuples and float arrays
as a numba ``njit`` kernel, cached on disk next to its module (the first
process compiles it, later ones load it; ``scripts/setup.sh`` warms the cache).
No ``fastmath``: the compiled code keeps IEEE semantics, so it computes what
the interpreter computes (checked by
tests/unit/sim/test_sim_compiled.py and tests/unit/control/test_fbl_compiled.py).

``QUADMANIP_JIT=0`` runs the same functions as plain Python: slower by
orders of magnitude, but steppable in a debugger and measurable by coverage.
"""

from __future__ import annotations

import os

ENABLED = os.environ.get("QUADMANIP_JIT", "1") != "0"

if ENABLED:
    import numba


def kernel(function):
    """The compiled function (or ``function`` itself with QUADMANIP_JIT=0)."""
    if not ENABLED:
        return function
    return numba.njit(cache=True, nogil=True)(function)
