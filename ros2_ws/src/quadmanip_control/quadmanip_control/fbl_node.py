"""Executable `fbl_controller`: the FBL law in the controller node shell."""

from quadmanip_control.controller_node import run
from quadmanip_control.registry import make_controller


def main() -> None:
    run("fbl", lambda config, vehicle, period_s: make_controller("fbl", config, vehicle, period_s))


if __name__ == "__main__":
    main()
