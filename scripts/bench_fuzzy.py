#!/usr/bin/env python3
"""Benchmark one two-input Mamdani inference (target <= 20 us in CPython; a benchmark, not a test).

Usage: PYTHONPATH=ros2_ws/src/quadmanip_control python scripts/bench_fuzzy.py [--n N]
Prints microseconds per infer() for the section IV engine (3 sets, each
defuzzification) and for an 11-set engine like FMRLC's, over inputs spread
across the universes (so one, two, three or four rules fire).
"""

import argparse
import os
import sys
import timeit

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "ros2_ws", "src",
                                "quadmanip_control"))

import numpy as np  # noqa: E402

from quadmanip_control.fuzzy import MamdaniPD, TriangularPartition, pd_rule_table, section_iv_engine  # noqa: E402


def per_call_us(engine, inputs, repeat: int) -> float:
    def run():
        for e, c in inputs:
            engine.infer(e, c)
    best = min(timeit.repeat(run, number=1, repeat=repeat))
    return best / len(inputs) * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20000, help="inputs per timing run")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    inputs = [(float(e), float(c)) for e, c in zip(rng.uniform(-1.2, 1.2, args.n), rng.uniform(-3.6, 3.6, args.n))]
    print(f"python {sys.version.split()[0]}, {args.n} inputs, best of {args.repeat}")
    for mode in ("cog", "center_average", "sum_cog"):
        print(f"  3 sets, {mode:15s} {per_call_us(section_iv_engine(mode), inputs, args.repeat):6.2f} us/inference")
    eleven = TriangularPartition.uniform(11)
    engine = MamdaniPD(eleven, TriangularPartition.uniform(11, -3, 3), pd_rule_table(11, 11), 0.2, "cog")
    print(f"  11 sets, cog            {per_call_us(engine, inputs, args.repeat):6.2f} us/inference")


if __name__ == "__main__":
    main()
