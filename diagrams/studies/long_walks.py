"""Long walks (issue 14): runs 100-step scenarios one after the other, samples the process's
memory over each run and prints one markdown row per scenario (steps, fall, QP failures, memory,
record size and how long the record takes to reload and to plot).

    nice -n 10 python diagrams/studies/long_walks.py diagrams/studies/zmp_walking_100.yaml \
        diagrams/studies/unified_qp_100.yaml diagrams/studies/human_walking_100.yaml \
        [--output results/long_walks]

Memory is the resident set size (VmRSS of /proc/self/status) sampled every second of wall
time by a thread while the simulation runs (all samples in <output>/<name>/rss.csv): "first"
is the first sample after 10 % of the run, "last" the last one. The loggers (VectorLogSink)
keep every tick in memory, so RSS must grow by about the log's own size and no more:
"growth - log" is last - first minus what the log grew by between those samples (estimated
from the final log's bytes per simulated second); near 0 means no leak. Steps are the
measured ones (landed footsteps for a ZMP walk, touchdowns for the human-inspired walk).
"""

import sys
import threading
import time
from pathlib import Path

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


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="+", type=cli.existing_file)
    parser.add_argument("--output", type=Path, default=Path("results/long_walks"))
    args = parser.parse_args(argv)
    print(
        "| scenario | steps | fell | QP failures | simulated [s] | RSS first / last / max "
        "[MiB] | growth - log [MiB] | log in memory [MiB] | log.npz [MiB] | reload [s] | "
        "figures [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for path in args.scenarios:
        scenario = load_scenario(path)
        sampler = MemorySampler()
        sampler.start()
        simulation = simulate(scenario, progress=True)
        sampler.stop()
        out = args.output / scenario.name
        summary = save_record(scenario, simulation, out, save_figures=False)
        start = time.perf_counter()
        reloaded = load_log(out / "log.npz")
        reload_s = time.perf_counter() - start
        start = time.perf_counter()
        figures.save_all(scenario, reloaded, out)
        figures_s = time.perf_counter() - start
        samples = sampler.samples or [(0.0, rss_mib())]
        (out / "rss.csv").write_text(
            "wall_s,rss_mib\n" + "".join(f"{w:.1f},{m:.1f}\n" for w, m in samples)
        )
        total = samples[-1][0]
        i_first = next(i for i, s in enumerate(samples) if s[0] >= 0.1 * total)
        first, last = samples[i_first][1], samples[-1][1]
        peak = max(m for _, m in samples)
        in_memory = log_bytes(simulation.log) / 2**20
        # The log grows linearly in simulated time; wall time is a proxy for it (the run's pace
        # is steady): the share of the log written between the two samples.
        share = (samples[-1][0] - samples[i_first][0]) / max(simulation.run["wall_time_s"], 1e-9)
        growth_minus_log = (last - first) - share * in_memory
        size = (out / "log.npz").stat().st_size / 2**20
        print(
            f"| {path} | {measured_steps(summary, reloaded)} | {summary['fell']} | "
            f"{summary['qp_failures']} | {simulation.run['sim_time_s']:.1f} | "
            f"{first:.0f} / {last:.0f} / {peak:.0f} | {growth_minus_log:+.0f} | "
            f"{in_memory:.0f} | {size:.1f} | {reload_s:.1f} | {figures_s:.1f} |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
