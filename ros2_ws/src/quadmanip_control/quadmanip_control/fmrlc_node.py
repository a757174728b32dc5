"""Executable `fmrlc_controller`: the FMRLC law in the controller node shell."""

from quadmanip_control.controller_node import run
from quadmanip_control.registry import make_controller


def main() -> None:
    run("fmrlc", lambda config, vehicle, period_s: make_controller("fmrlc", config, vehicle, period_s))


if __name__ == "__main__":
    main()
