"""``scripts/quadmanip``: run a scenario, re-plot a bag, reproduce the paper, benchmark.

  quadmanip run --scenario NAME|PATH --controller fbl|dflc|fmrlc [--mode lockstep|realtime]
                [--out DIR] [--duration S] [--real-time-factor F] [--in-process]
                [--drop-commands P] [--command-delay S] [--kill NODE@T]   (test-only fault injection)
  quadmanip plot BAG [--out DIR] [--scenario NAME|PATH] [--controller NAME]
  quadmanip reproduce [--out DIR] [--in-process]
  quadmanip bench [--json FILE] [--out DIR] [--quick]
  quadmanip sweep [--scenarios ...] [--controllers ...] [--payload-masses KG ...] [--graph]
                  [--scheduler ADDRESS] [--workers N] [--duration S] [--out DIR]
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import os
import signal
import sys
import time
from typing import Dict, Optional, Tuple

from quadmanip_control.laws.registry import CONTROLLERS as REGISTERED_CONTROLLERS

from quadmanip_bringup.graph import GraphRunError  # no rclpy at import time
from quadmanip_bringup.metrics import failure_entry, run_metrics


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


class RunFailed(GraphRunError):
    """A graph run failed or engaged a failsafe; metrics.json (with its ``failure`` entry) was written.

    A GraphRunError (``node``, ``kind``, ``sim_time_s``), so callers catching that keep working.
    """

    def __init__(self, message: str, failure: dict, metrics: Optional[dict] = None):
        super().__init__(message, node=failure.get("node"), kind=failure.get("kind", "startup"),
                         sim_time_s=failure.get("sim_time_s"))
        self.failure, self.metrics = failure, metrics


@dataclasses.dataclass
class FaultInjection:
    """Test-only faults for a graph run (``quadmanip run --drop-commands/--command-delay/--kill``)."""

    drop_commands: float = 0.0  # fraction of the controller's commands not published (fixed seed)
    command_delay_s: float = 0.0  # wall s each command is held back by the controller
    kill_at: Dict[str, float] = dataclasses.field(default_factory=dict)  # executable -> sim s (SIGKILL)
    seed: int = 0

    def controller_parameters(self) -> Dict[str, object]:
        if not self.drop_commands and not self.command_delay_s:
            return {}
        return {"fault_drop_probability": float(self.drop_commands), "fault_seed": int(self.seed),
                "fault_command_delay_s": float(self.command_delay_s)}


def parse_kill(text: str) -> Tuple[str, float]:
    """``NODE@T`` -> (executable, sim s); NODE is an executable name (simulator, trajectory, dflc_controller...)."""
    node, sep, when = text.rpartition("@")
    try:
        time_s = float(when)
    except ValueError:
        time_s = float("nan")
    if not sep or not node or not (time_s >= 0.0):
        raise argparse.ArgumentTypeError(f"--kill: expected NODE@T with T a sim time >= 0 s, got {text!r}")
    return node, time_s


def _fraction(text: str) -> float:
    value = float(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"--drop-commands: must be a fraction in [0, 1], got {text}")
    return value


def _non_negative(text: str) -> float:
    value = float(text)
    if not value >= 0.0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"--command-delay: must be a finite number of seconds >= 0, got {text}")
    return value


def run_one(scenario_name: str, controller: str, out_dir: str, mode: str = "lockstep",
            in_process: bool = False, duration_s: Optional[float] = None, quiet: bool = False,
            real_time_factor: float = 1.0, faults: Optional[FaultInjection] = None):
    """Run one scenario with one controller; write metrics.json and plots (and the bag) into out_dir.

    Returns (metrics dict, TimeSeries). A failed graph run (or one whose
    simulator engaged the realtime failsafe) still writes metrics.json, with
    a ``failure`` entry, from whatever the bag holds, then raises RunFailed.
    """
    from quadmanip_control.reference.scenario import load_scenario

    from quadmanip_bringup.plots import write_run_plots

    scenario = load_scenario(scenario_name)
    total = scenario.duration_s if duration_s is None else min(duration_s, scenario.duration_s)
    progress = None if quiet else ProgressBar(total, f"{scenario.name}/{controller}")
    os.makedirs(out_dir, exist_ok=True)
    failsafe = None
    if in_process:
        from quadmanip_control.laws.registry import make_controller

        from quadmanip_bringup.runner import run_in_process

        start = time.perf_counter()
        report = None if progress is None else (lambda _step, t: progress(t, time.perf_counter() - start))
        result = run_in_process(scenario, make_controller(controller), duration_s=total, on_step=report)
        series, wall, messages, mode = result.series, result.wall_time_s, {}, "in-process"
    else:
        from quadmanip_bringup.bag_reader import read_bag
        from quadmanip_bringup.graph import GraphRunConfig, run_graph

        from quadmanip_bringup.graph import CONTROLLER_EXECUTABLES

        faults = faults or FaultInjection()
        executable = CONTROLLER_EXECUTABLES.get(controller, controller)
        extra = {executable: faults.controller_parameters()} if faults.controller_parameters() else {}
        start = time.perf_counter()
        try:
            outcome = run_graph(GraphRunConfig(scenario=scenario_name, controller=controller, out_dir=out_dir,
                                               mode=mode, duration_s=duration_s, real_time_factor=real_time_factor,
                                               extra_parameters=extra, kill_at=dict(faults.kill_at)),
                                progress=progress)
        except GraphRunError as error:
            if progress is not None:
                progress.done()
            failure = failure_entry(error.kind, error.node, error.sim_time_s, str(error))
            metrics = _failed_run_metrics(os.path.join(out_dir, "bag"), scenario, controller, mode,
                                          time.perf_counter() - start, failure)
            raise RunFailed(str(error), failure, metrics) from error
        series, _counts, _types = read_bag(outcome.bag_dir)
        wall = outcome.wall_time_s
        topics = sorted(set(outcome.published) | set(outcome.recorded))
        messages = {topic: {"published": outcome.published.get(topic, 0), "recorded": outcome.recorded.get(topic, 0)}
                    for topic in topics}
        if outcome.failsafe and outcome.failsafe.get("engagements"):
            failsafe = outcome.failsafe
    if progress is not None:
        progress(total, wall)
        progress.done()
    metrics = run_metrics(series, scenario, controller, mode, wall, messages, duration_s=total)
    if failsafe is not None:
        metrics["failure"] = failure_entry(
            "failsafe", f"quadmanip_control/{executable}", failsafe.get("first_time_s"),
            f"realtime failsafe engaged {failsafe['engagements']} time(s): commands older than the simulator's "
            f"command_timeout_periods (see logs/simulator.log)")
    with open(os.path.join(out_dir, "metrics.json"), "w", encoding="utf-8") as stream:
        json.dump(metrics, stream, indent=2)
    write_run_plots(series, out_dir, controller.upper(), f"{scenario.name} — {controller.upper()}",
                    _events(scenario))
    if failsafe is not None:
        raise RunFailed(metrics["failure"]["message"], metrics["failure"], metrics)
    return metrics, series


def _failed_run_metrics(bag_dir: str, scenario, controller: str, mode: str, wall_s: float, failure: dict) -> dict:
    """metrics.json of a failed run: the usual metrics over what the bag recorded, plus ``failure``."""
    from quadmanip_bringup.bag_reader import read_bag

    import numpy

    metrics: dict = {}
    try:
        series, counts, _types = read_bag(bag_dir)
        if len(series):
            metrics = run_metrics(series, scenario, controller, mode, wall_s,
                                  {topic: {"recorded": n} for topic, n in counts.items()},
                                  duration_s=float(numpy.ravel(series.t)[-1]))
    except Exception as error:  # noqa: BLE001  (no bag, or an empty one: the failure entry still says why)
        metrics = {"scenario": scenario.name, "controller": controller, "mode": mode,
                   "bag_error": f"{type(error).__name__}: {error}"}
    metrics["failure"] = failure
    out_dir = os.path.dirname(bag_dir)
    with open(os.path.join(out_dir, "metrics.json"), "w", encoding="utf-8") as stream:
        json.dump(metrics, stream, indent=2)
    return metrics


def command_run(args) -> int:
    out_dir = args.out or _default_out(os.path.splitext(os.path.basename(args.scenario))[0], args.controller)
    faults = FaultInjection(drop_commands=args.drop_commands, command_delay_s=args.command_delay,
                            kill_at=dict(args.kill or []))
    if args.in_process and (faults.controller_parameters() or faults.kill_at):
        raise ValueError("--drop-commands/--command-delay/--kill: fault injection needs the graph, not --in-process")
    try:
        metrics, _series = run_one(args.scenario, args.controller, out_dir, args.mode, args.in_process,
                                   args.duration, real_time_factor=args.real_time_factor, faults=faults)
    except RunFailed as failed:
        failure = failed.failure
        print(f"quadmanip run: FAILED ({failure['kind']}, node {failure['node']}, sim time "
              f"{failure['sim_time_s']} s): {failure['message']}", file=sys.stderr)
        print(f"outputs in {out_dir} (metrics.json has the failure entry)", file=sys.stderr)
        return 1
    print(json.dumps({k: metrics[k] for k in ("scenario", "controller", "mode", "sim_time_s", "wall_time_s",
                                              "real_time_factor", "stable", "diverged_at_s")}, indent=1))
    print(f"outputs in {out_dir}")
    return 0


def command_plot(args) -> int:
    from quadmanip_control.reference.scenario import load_scenario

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
    run.add_argument("--controller", required=True, choices=tuple(REGISTERED_CONTROLLERS))
    run.add_argument("--mode", default="lockstep", choices=("lockstep", "realtime"))
    run.add_argument("--out", help="output directory (default runs/<scenario>-<controller>-<time>)")
    run.add_argument("--duration", type=float, help="stop after this many seconds of sim time")
    run.add_argument("--real-time-factor", type=float, default=1.0,
                     help="realtime mode: sim seconds per wall second (default 1.0)")
    run.add_argument("--in-process", action="store_true", help="run the cores in this process, without DDS")
    run.add_argument("--drop-commands", type=_fraction, default=0.0, metavar="P",
                     help="TEST-ONLY fault injection: the controller drops a fraction P of its commands (fixed seed)")
    run.add_argument("--command-delay", type=_non_negative, default=0.0, metavar="S",
                     help="TEST-ONLY fault injection: the controller delays each command by S wall seconds")
    run.add_argument("--kill", type=parse_kill, action="append", metavar="NODE@T",
                     help="TEST-ONLY fault injection: SIGKILL executable NODE (e.g. dflc_controller) at sim time T")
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
    from quadmanip_bringup.sweep import add_sweep_arguments  # dask itself is imported only when a sweep runs

    add_sweep_arguments(sub.add_parser("sweep", help="a grid of independent runs on Dask (payload mass x "
                                                     "controllers, ...), tabulated and plotted"))
    args = parser.parse_args(argv)
    # SIGTERM ends a run like Ctrl-C: the launcher's cleanup stops every node it started
    signal.signal(signal.SIGTERM, _raise_keyboard_interrupt)
    try:
        return args.handler(args)
    except KeyboardInterrupt:
        print(f"quadmanip {args.command}: interrupted; every node started was stopped", file=sys.stderr)
        return 130
    except Exception as error:  # noqa: BLE001  (the command line reports every failure in one line, then exits)
        where = f" (node {error.node})" if isinstance(error, GraphRunError) and error.node else ""
        print(f"quadmanip {args.command}: error{where}: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
