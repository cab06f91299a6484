"""Long walks (issue 14): runs 100-step scenarios, samples the process's memory over the run
and prints one markdown row per scenario (fall, QP failures, memory, record size).

    python diagrams/studies/long_walks.py diagrams/studies/zmp_walking_100.yaml \
        diagrams/studies/unified_qp_100.yaml [--output results/long_walks]

Memory is the resident set size (VmRSS of /proc/self/status) sampled every second of wall
time by a thread while the simulation runs: "first" is the first sample after 10 % of the
run, "last" the last one; a flat memory shows as last - first near 0 while the log grows.
"""

import sys
import threading
import time
from pathlib import Path

from drake_biped import cli
from drake_biped.run import save_record, simulate
from drake_biped.scenario import load_scenario


def rss_mib() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


class MemorySampler(threading.Thread):
    def __init__(self, period: float = 1.0):
        super().__init__(daemon=True)
        self.period, self.samples, self._stop = period, [], threading.Event()

    def run(self):
        start = time.perf_counter()
        while not self._stop.wait(self.period):
            self.samples.append((time.perf_counter() - start, rss_mib()))

    def stop(self):
        self._stop.set()
        self.join()


def main(argv=None) -> int:
    parser = cli.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="+", type=cli.existing_file)
    parser.add_argument("--output", type=Path, default=Path("results/long_walks"))
    args = parser.parse_args(argv)
    print(
        "| scenario | steps | fell | QP failures | simulated [s] | RSS first / last / max "
        "[MiB] | log.npz [MiB] |"
    )
    print("|---|---|---|---|---|---|---|")
    for path in args.scenarios:
        scenario = load_scenario(path)
        sampler = MemorySampler()
        sampler.start()
        simulation = simulate(scenario, progress=True)
        sampler.stop()
        out = args.output / scenario.name
        summary = save_record(scenario, simulation, out)
        samples = sampler.samples or [(0.0, rss_mib())]
        total = samples[-1][0]
        first = next(m for t, m in samples if t >= 0.1 * total)
        last, peak = samples[-1][1], max(m for _, m in samples)
        size = (out / "log.npz").stat().st_size / 2**20
        print(
            f"| {path} | {scenario.task.gait.num_steps} | {summary['fell']} | "
            f"{summary['qp_failures']} | {simulation.run['sim_time_s']:.1f} | "
            f"{first:.0f} / {last:.0f} / {peak:.0f} | {size:.1f} |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(cli.run(main))
