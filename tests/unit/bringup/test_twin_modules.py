"""The helper modules kept twice (quadmanip_sim and quadmanip_control must not depend on each other,
DESIGN.md) stay identical but for the lines that name their own package or their twin."""

import os

import pytest

SRC = os.path.join(os.path.dirname(__file__), "..", "..", "..", "ros2_ws", "src")
PACKAGES = ("quadmanip_sim", "quadmanip_control")


def lines(package: str, module: str):
    with open(os.path.join(SRC, package, package, module), encoding="utf-8") as stream:
        return stream.read().splitlines()


@pytest.mark.parametrize("module", ("node_runtime.py", "config_files.py", "jit.py"))
def test_twins_differ_only_in_the_package_names(module):
    sim, control = lines("quadmanip_sim", module), lines("quadmanip_control", module)
    assert len(sim) == len(control)
    differing = [(a, b) for a, b in zip(sim, control) if a != b]
    for a, b in differing:  # swapping the two names must make the lines equal
        assert a.replace("quadmanip_sim", "@").replace("quadmanip_control", "quadmanip_sim").replace(
            "@", "quadmanip_control") == b, (module, a, b)
