"""``scripts/quadmanip``: run a scenario, re-plot a bag, reproduce the paper, benchmark.

  quadmanip run --scenario NAME|PATH --controller fbl|dflc|fmrlc [--mode lockstep|realtime]
                [--out DIR] [--duration S] [--real-time-factor F] [--in-process]
  quadmanip plot BAG [--out DIR] [--scenario NAME|PATH] [--controller NAME]
  quadmanip reproduce [--out DIR] [--in-process]
  quadmanip bench [--json FILE] [--out DIR] [--quick]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import signal
import sys
import time
from typing import Optional

from quadmanip_bringup.metrics import run_metrics


def _default_out(*parts: str) -> str:
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    return os.path.join("runs", "-".join((*parts, stamp)))


class ProgressBar:
    """One updating stderr line: sim time, fraction done, real-time factor."""

    def __init__(self, total_s: float, label: str):
        self.total_s, self.label, self.last = total_s, label, -1.0
        self.tty = sys.stderr.isatty()

    def __call__(self, sim_s: float, wall_s: float) -> None:
        if sim_s - self.last < (0.2 if self.tty else 10.0):
            return
        self.last = sim_s
        fraction = min(1.0, sim_s / self.total_s) if self.total_s > 0 else 1.0
        bar = "#" * int(30 * fraction)
        rtf = sim_s / wall_s if wall_s > 0 else 0.0
        line = f"{self.label} [{bar:<30}] {sim_s:6.1f}/{self.total_s:.1f} s sim, RTF {rtf:4.2f}"
        sys.stderr.write(("\r" + line) if self.tty else line + "\n")
        sys.stderr.flush()

    def done(self) -> None:
        if self.tty:
            sys.stderr.write("\n")


def _events(scenario):
    return [event.time_s for event in scenario.events]


def run_one(scenario_name: str, controller: str, out_dir: str, mode: str = "lockstep",
            in_process: bool = False, duration_s: Optional[float] = None, quiet: bool = False,
            real_time_factor: float = 1.0):
    """Run one scenario with one controller; write metrics.json and plots (and the bag) into out_dir.

    Returns (metrics dict, TimeSeries).
    """
    from quadmanip_control.scenario import load_scenario

    from quadmanip_bringup.plots import write_run_plots

    scenario = load_scenario(scenario_name)
    total = scenario.duration_s if duration_s is None else min(duration_s, scenario.duration_s)
    progress = None if quiet else ProgressBar(total, f"{scenario.name}/{controller}")
    os.makedirs(out_dir, exist_ok=True)
    if in_process:
        from quadmanip_control.registry import make_controller

        from quadmanip_bringup.runner import run_in_process

        start = time.perf_counter()
        report = None if progress is None else (lambda _step, t: progress(t, time.perf_counter() - start))
        result = run_in_process(scenario, make_controller(controller), duration_s=total, on_step=report)
        series, wall, messages, mode = result.series, result.wall_time_s, {}, "in-process"
    else:
        from quadmanip_bringup.bag_reader import read_bag
        from quadmanip_bringup.graph import GraphRunConfig, run_graph

        outcome = run_graph(GraphRunConfig(scenario=scenario_name, controller=controller, out_dir=out_dir,
                                           mode=mode, duration_s=duration_s, real_time_factor=real_time_factor),
                            progress=progress)
        series, _counts, _types = read_bag(outcome.bag_dir)
        wall = outcome.wall_time_s
        topics = sorted(set(outcome.published) | set(outcome.recorded))
        messages = {topic: {"published": outcome.published.get(topic, 0), "recorded": outcome.recorded.get(topic, 0)}
                    for topic in topics}
    if progress is not None:
        progress(total, wall)
        progress.done()
    metrics = run_metrics(series, scenario, controller, mode, wall, messages, duration_s=total)
    with open(os.path.join(out_dir, "metrics.json"), "w", encoding="utf-8") as stream:
        json.dump(metrics, stream, indent=2)
    write_run_plots(series, out_dir, controller.upper(), f"{scenario.name} — {controller.upper()}",
                    _events(scenario))
    return metrics, series


def command_run(args) -> int:
    out_dir = args.out or _default_out(os.path.splitext(os.path.basename(args.scenario))[0], args.controller)
    metrics, _series = run_one(args.scenario, args.controller, out_dir, args.mode, args.in_process, args.duration,
                               real_time_factor=args.real_time_factor)
    print(json.dumps({k: metrics[k] for k in ("scenario", "controller", "mode", "sim_time_s", "wall_time_s",
                                              "real_time_factor", "stable", "diverged_at_s")}, indent=1))
    print(f"outputs in {out_dir}")
    return 0


def command_plot(args) -> int:
    from quadmanip_control.scenario import load_scenario

    from quadmanip_bringup.bag_reader import read_bag
    from quadmanip_bringup.plots import write_run_plots

    series, counts, _types = read_bag(args.bag)
    out_dir = args.out or os.path.join(os.path.dirname(os.path.abspath(args.bag)), "replot")
    scenario = load_scenario(args.scenario)
    metrics = run_metrics(series, scenario, args.controller, "bag", wall_time_s=0.0,
                          messages={topic: {"recorded": n} for topic, n in counts.items()})
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "metrics.json"), "w", encoding="utf-8") as stream:
        json.dump(metrics, stream, indent=2)
    files = write_run_plots(series, out_dir, args.controller.upper(), f"{scenario.name} — {args.controller.upper()}",
                            _events(scenario))
    print(f"{len(series)} states read from {args.bag}; wrote {', '.join(files)} and metrics.json")
    return 0


def command_reproduce(args) -> int:
    from quadmanip_bringup.reproduce import reproduce

    out_dir = args.out or _default_out("reproduce")
    report = reproduce(out_dir, in_process=args.in_process)
    print(f"report: {report}")
    return 0


def command_bench(args) -> int:
    from quadmanip_bringup.bench import QUICK, BenchSettings, format_report, run_bench, write_report

    out_dir = args.out or _default_out("bench")
    report = run_bench(out_dir, QUICK if args.quick else BenchSettings())
    print(format_report(report))
    if args.json:
        write_report(report, args.json)
        print(f"report: {args.json}")
    return 0


def _raise_keyboard_interrupt(_signum, _frame):
    raise KeyboardInterrupt


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="quadmanip", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run one scenario with one controller")
    run.add_argument("--scenario", required=True, help="scenario name (payload, operating_region, hover) or YAML path")
    run.add_argument("--controller", required=True, choices=("fbl", "dflc", "fmrlc"))
    run.add_argument("--mode", default="lockstep", choices=("lockstep", "realtime"))
    run.add_argument("--out", help="output directory (default runs/<scenario>-<controller>-<time>)")
    run.add_argument("--duration", type=float, help="stop after this many seconds of sim time")
    run.add_argument("--real-time-factor", type=float, default=1.0,
                     help="realtime mode: sim seconds per wall second (default 1.0)")
    run.add_argument("--in-process", action="store_true", help="run the cores in this process, without DDS")
    run.set_defaults(handler=command_run)
    plot = sub.add_parser("plot", help="recreate plots and metrics from a recorded bag")
    plot.add_argument("bag", help="bag directory (the one holding metadata.yaml)")
    plot.add_argument("--out", help="output directory (default: <bag>/../replot)")
    plot.add_argument("--scenario", default="payload", help="scenario the bag ran (for the reference events)")
    plot.add_argument("--controller", default="controller", help="label for the plots")
    plot.set_defaults(handler=command_plot)
    reproduce = sub.add_parser("reproduce", help="the paper's battery (Figs. 7 and 8) and REPRODUCTION.md")
    reproduce.add_argument("--out", help="output directory (default runs/reproduce-<time>)")
    reproduce.add_argument("--in-process", action="store_true", help="run in-process instead of through the graph")
    reproduce.set_defaults(handler=command_reproduce)
    bench = sub.add_parser("bench", help="speed against the bounds: DDS round trip, lockstep and in-process RTF, "
                                         "per-step costs, recorder loss, memory (about 5 min)")
    bench.add_argument("--json", help="also write the report to this JSON file")
    bench.add_argument("--out", help="directory for the graph runs' bags and logs (default runs/bench-<time>)")
    bench.add_argument("--quick", action="store_true", help="a few seconds of everything: checks the bench, "
                                                            "its numbers mean little")
    bench.set_defaults(handler=command_bench)
    args = parser.parse_args(argv)
    # SIGTERM ends a run like Ctrl-C: the launcher's cleanup stops every node it started
    signal.signal(signal.SIGTERM, _raise_keyboard_interrupt)
    try:
        return args.handler(args)
    except KeyboardInterrupt:
        print(f"quadmanip {args.command}: interrupted; every node started was stopped", file=sys.stderr)
        return 130
    except Exception as error:  # noqa: BLE001  (the command line reports every failure in one line, then exits)
        from quadmanip_bringup.graph import GraphRunError

        where = f" (node {error.node})" if isinstance(error, GraphRunError) and error.node else ""
        print(f"quadmanip {args.command}: error{where}: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
