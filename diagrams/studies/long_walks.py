"""Long walks (issue 14): runs 100-step scenarios one after the other, samples the process's
memory over each run and prints one markdown row per scenario (steps, fall, QP failures, memory,
record size and how long the record takes to reload and to plot).

    nice -n 10 python diagrams/studies/long_walks.py diagrams/studies/zmp_walking_100.yaml \
        diagrams/studies/unified_qp_100.yaml diagrams/studies/human_walking_100.yaml \
        diagrams/studies/clf_k_qp_100.yaml [--output results/long_walks] [--table-only]

Memory is the resident set size (VmRSS of /proc/self/status) sampled every second of wall
time by a thread from just before the diagram is built (all samples in
<output>/<name>/rss.csv). The loggers (VectorLogSink) keep every tick in memory, so RSS must
grow by about the log's own size and no more. The window is the simulation's, from 10 % of its
wall time to its end (the sample at the simulation's wall time, before the log is copied out):
"RSS growth" is the change over that window, "log growth" the log's bytes written in it (the
final log's size x the window's share of the simulation's wall time: the log grows at a steady
rate), "excess" their difference (near 0 or below: no leak). Steps are the measured ones
(landed footsteps for a ZMP walk, touchdowns for the human-inspired walks). --table-only
prints the rows of the runs already in --output (with --time-record, re-timing their reload
and figures).
"""

import json
import sys
import threading
import time
from pathlib import Path

import numpy as np

from drake_biped import cli
from drake_biped.analysis import figures
from drake_biped.analysis.records import load_log
from drake_biped.run import save_record, simulate
from drake_biped.scenario import load_scenario
from drake_biped.tasks.human_walking import WALKING_STATE


def rss_mib() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


class MemorySampler(threading.Thread):
    """(wall time [s], RSS [MiB]) every `period` s of wall time."""

    def __init__(self, period: float = 1.0):
        super().__init__(daemon=True)
        self.period = period
        self.samples: list[tuple[float, float]] = []
        self._done = threading.Event()

    def run(self):
        start = time.perf_counter()
        while not self._done.wait(self.period):
            self.samples.append((time.perf_counter() - start, rss_mib()))

    def stop(self):
        self._done.set()
        self.join()


def measured_steps(summary: dict, log) -> int:
    """Landed footsteps (walks with a schedule), the human-inspired task's touchdowns, or 0."""
    if "steps_completed" in summary["metrics"]:
        return int(summary["metrics"]["steps_completed"])
    if "walking_state" in log.extra:
        return int(log.extra["walking_state"][-1, WALKING_STATE.index("steps")])
    return 0


def log_bytes(log) -> int:
    arrays = [log.t, log.q, log.v, log.u, log.foot_wrench, log.diagnostics, log.other_contacts]
    return sum(a.nbytes for a in arrays) + sum(a.nbytes for a in log.extra.values())


HEADER = (
    "| scenario | steps | fell | QP failures | simulated [s] | RSS at 10 % / end / peak [MiB] | "
    "RSS growth / log growth / excess [MiB] | log.npz [MiB] | reload [s] | figures [s] |\n"
    "|---|---|---|---|---|---|---|---|---|---|"
)


def table_row(out: Path) -> str:
    """The markdown row of the run saved in `out` (summary.json, log.npz, rss.csv, timing.json)."""
    summary = json.loads((out / "summary.json").read_text())
    log = load_log(out / "log.npz")
    samples = np.loadtxt(out / "rss.csv", delimiter=",", skiprows=1, ndmin=2)
    wall = summary["wall_time_s"]
    in_window = samples[(samples[:, 0] >= 0.1 * wall) & (samples[:, 0] <= wall)]
    if len(in_window) == 0:  # a run shorter than the sampling period
        in_window = samples[:1]
    (t0, first), (t1, last) = in_window[0], in_window[-1]
    log_growth = (t1 - t0) / wall * log_bytes(log) / 2**20
    timing_file = out / "timing.json"
    timing = json.loads(timing_file.read_text()) if timing_file.is_file() else {}
    times = [f"{timing[k]:.1f}" if k in timing else "n/a" for k in ("reload_s", "figures_s")]
    return (
        f"| {summary['scenario']} | {measured_steps(summary, log)} | {summary['fell']} | "
        f"{summary['qp_failures']} | {summary['sim_time_s']:.1f} | "
        f"{first:.0f} / {last:.0f} / {samples[:, 1].max():.0f} | "
        f"{last - first:.0f} / {log_growth:.0f} / {last - first - log_growth:+.0f} | "
        f"{(out / 'log.npz').stat().st_size / 2**20:.1f} | {times[0]} | {times[1]} |"
    )


def run(path: Path, output: Path) -> Path:
    scenario = load_scenario(path)
    sampler = MemorySampler()
    sampler.start()
    simulation = simulate(scenario, progress=True)
    sampler.stop()
    out = output / scenario.name
    save_record(scenario, simulation, out, save_figures=False)
    samples = sampler.samples or [(0.0, rss_mib())]
    (out / "rss.csv").write_text(
        "wall_s,rss_mib\n" + "".join(f"{w:.1f},{m:.1f}\n" for w, m in samples)
    )
    del simulation
    time_record(scenario, out)
    return out


def time_record(scenario, out: Path) -> None:
    """How long the saved record takes to reload and to plot (figures.save_all), into
    timing.json."""
    start = time.perf_counter()
    reloaded = load_log(out / "log.npz")
    reload_s = time.perf_counter() - start
    start = time.perf_counter()
    figures.save_all(scenario, reloaded, out)
    figures_s = time.perf_counter() - start
    (out / "timing.json").write_text(json.dumps({"reload_s": reload_s, "figures_s": figures_s}))


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="+", type=cli.existing_file)
    parser.add_argument("--output", type=Path, default=Path("results/long_walks"))
    parser.add_argument("--table-only", action="store_true", help="tabulate saved runs only")
    parser.add_argument(
        "--time-record", action="store_true", help="with --table-only: re-time reload and figures"
    )
    args = parser.parse_args(argv)
    print(HEADER)
    for path in args.scenarios:
        if args.table_only:
            scenario = load_scenario(path)
            out = args.output / scenario.name
            if args.time_record:
                time_record(scenario, out)
        else:
            out = run(path, args.output)
        print(table_row(out), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
