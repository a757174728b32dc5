#!/usr/bin/env python3
"""Benchmark of the simulator core alone (no ROS): dynamics, physics step, publish period.

Prints microseconds per dynamics evaluation, per RK4 physics step and per
publish period (events + clip + integrate + observation, i.e. one lockstep
cycle of quadmanip_sim.simulation.Simulation without a controller), the
simulated seconds per wall second, and the machine.

Usage: scripts/bench_plant.py [--seconds 2.0] [--period-ns 2000000]
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

_SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "ros2_ws", "src", "quadmanip_sim")
if _SRC not in sys.path:
    sys.path.insert(0, _SRC)

import numpy as np  # noqa: E402

from quadmanip_sim.params import load_plant_params  # noqa: E402
from quadmanip_sim.plant import InitialState, Plant  # noqa: E402
from quadmanip_sim.simulation import Simulation  # noqa: E402


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as stream:
            for line in stream:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def best_of(fn, repeats: int, number: int) -> float:
    """Smallest mean wall time per call over `repeats` batches of `number` calls, s."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0, help="simulated seconds for the throughput run")
    parser.add_argument("--period-ns", type=int, default=2_000_000, help="publish period, ns (default 500 Hz)")
    args = parser.parse_args()

    params = load_plant_params()
    initial = InitialState(velocity=(0.2, -0.1, 0.3), euler=(0.1, -0.05, 0.3), euler_rates=(0.5, -0.4, 0.2),
                           joint_position=(0.3, -0.2), joint_velocity=(1.0, -0.8))
    plant = Plant(params, initial)
    hover = plant.hover_rotor_speed()
    command = ([hover * 1.01, hover * 0.99, hover * 1.02, hover * 0.98], [0.05, -0.03])
    plant.apply_actuators(*command)
    q, qd = plant.q, plant.qd
    dyn = plant.dynamics

    t_dyn = best_of(lambda: dyn.accelerations(q, qd, *command), repeats=5, number=2000)
    t_step = best_of(lambda: plant.advance(params.physics_step), repeats=5, number=500)

    sim = Simulation(Plant(params, initial), args.period_ns)

    def cycle() -> None:
        sim.observe()
        sim.advance(*command)

    t_period = best_of(cycle, repeats=3, number=200)

    sim.reset(initial)
    periods = int(round(args.seconds / sim.period_s))
    start = time.perf_counter()
    for _ in range(periods):
        cycle()
    wall = time.perf_counter() - start

    print(f"machine: {cpu_model()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}")
    print(f"physics step {params.physics_step * 1e3:g} ms, publish period {args.period_ns / 1e6:g} ms "
          f"({sim.substeps} RK4 steps per period)")
    print(f"dynamics evaluation (qdd):  {t_dyn * 1e6:8.1f} us")
    print(f"physics step (RK4, 4 evals): {t_step * 1e6:8.1f} us")
    print(f"publish period (observe + advance): {t_period * 1e6:8.1f} us")
    print(f"throughput: {periods * sim.period_s:g} simulated s in {wall:.3f} wall s = "
          f"{periods * sim.period_s / wall:.2f} simulated s per wall s (core alone, best-of timings above)")


if __name__ == "__main__":
    main()
