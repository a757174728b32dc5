"""Executable `dflc_controller`: the DFLC law in the controller node shell."""

from quadmanip_control.controller_node import run
from quadmanip_control.registry import make_controller


def main() -> None:
    run("dflc", lambda config, vehicle, period_s: make_controller("dflc", config, vehicle, period_s))


if __name__ == "__main__":
    main()
