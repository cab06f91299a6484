"""Runs a sweep's pending runs, on Ray actors or in a plain loop, appending rows as they arrive.

Each Ray actor (`_Runners`) holds one `SweepRunner` per base scenario, built the first time
it runs that controller and reused for all its later runs (and its checkpoints: the unpushed
walk up to each pushed step, simulated once per actor, controller and step). pydrake diagrams
do not pickle: only the run's floats and its row cross processes. Every actor has at most one
run in flight, so a free worker always takes the next run; rows are written in the order they
finish (the key identifies each). Without an address, Ray starts locally with `workers` CPUs;
with one, it joins that cluster (`ray start --head`, README "Push-robustness maps").
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from drake_biped.analysis.sweep import (
    RowWriter,
    RunSpec,
    Sweep,
    SweepRunner,
    controller_of,
    own_settings,
    pending_runs,
)


class _Runners:
    """SweepRunners by controller name, built on first use (in whatever process holds this)."""

    def __init__(self, sweep: Sweep, root: str):
        self.sweep, self.root, self.runners = sweep, Path(root), {}

    def run(self, spec: RunSpec) -> dict:
        runner = self.runners.get(spec.controller)
        if runner is None:
            c = controller_of(self.sweep, spec.controller)
            scenario = Path(c.scenario)
            path = scenario if scenario.is_absolute() else self.root / scenario
            _, _, steps_after_push, settle_time = own_settings(self.sweep, c)
            torso = self.sweep.fall_torso_angle
            runner = SweepRunner(path, c.phase, steps_after_push, settle_time, torso)
            self.runners[spec.controller] = runner
        return runner.run(spec)


class Progress:
    """Runs done, falls so far and the time left, on one line of stderr per run."""

    def __init__(self, total: int, enabled: bool = True):
        self.total, self.done, self.falls, self.errors = total, 0, 0, 0
        self.enabled, self.start = enabled, time.perf_counter()

    def add(self, row: dict) -> None:
        self.done += 1
        self.errors += bool(row["error"])
        self.falls += (not row["error"]) and row["survived"] == 0
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.start
        left = elapsed / self.done * (self.total - self.done)
        print(
            f"\r  {self.done}/{self.total} runs, {self.falls} falls, {self.errors} errors, "
            f"{elapsed:6.0f} s elapsed, ~{left:6.0f} s left   ",
            end="\n" if self.done == self.total else "",
            file=sys.stderr,
            flush=True,
        )


def run_sweep(
    sweep: Sweep,
    results: Path,
    root: Path,
    workers: int | None = None,
    address: str | None = None,
    use_ray: bool = True,
    progress: bool = True,
    limit: int | None = None,
) -> dict:
    """Runs the runs of `sweep` that `results` lacks and appends their rows.

    Args:
        root: where the sweep's scenario paths are relative to (the repository).
        workers: actors (default: the cluster's CPUs; locally, one per core).
        address: a Ray cluster to join ("auto", "ray://host:10001", "host:6379"); None: local.
        use_ray: False runs in this process, in a plain loop (the baseline of Ray's overhead).
        limit: run at most this many (tests stop a sweep halfway this way).

    Returns: {"runs": done now, "pending": before, "wall_time_s", "workers"}.
    """
    todo = pending_runs(sweep, results)
    if limit is not None:
        todo = todo[:limit]
    writer = RowWriter(results)
    shown = Progress(len(todo), progress)
    start = time.perf_counter()
    try:
        if not use_ray:
            runners = _Runners(sweep, str(root))
            for spec in todo:
                row = runners.run(spec)
                writer.write(row)
                shown.add(row)
            used = 0
        else:
            used = _run_on_ray(sweep, todo, root, workers, address, writer, shown)
    finally:
        writer.close()
    return {
        "runs": len(todo),
        "wall_time_s": time.perf_counter() - start,
        "workers": used,
        "falls": shown.falls,
        "errors": shown.errors,
    }


def _run_on_ray(sweep, todo, root, workers, address, writer, shown) -> int:
    import os

    import ray

    if not ray.is_initialized():
        if address is None:
            cpus = workers or os.cpu_count() or 1
            ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    workers = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
    remote = ray.remote(num_cpus=1)(_Runners)
    actors = [remote.remote(sweep, str(root)) for _ in range(min(workers, len(todo)) or 1)]
    queue = list(reversed(todo))
    in_flight = {}

    def submit(actor):
        spec = queue.pop()
        in_flight[actor.run.remote(spec)] = (actor, spec)

    for actor in actors:
        if queue:
            submit(actor)
    while in_flight:
        (ready,), _ = ray.wait(list(in_flight), num_returns=1)
        actor, spec = in_flight.pop(ready)
        try:
            row = ray.get(ready)
        except Exception as e:  # the actor died (e.g. a crash in C++): record it, replace it
            row = _error_row(spec, e)
            actors[actors.index(actor)] = actor = remote.remote(sweep, str(root))
        writer.write(row)
        shown.add(row)
        if queue:
            submit(actor)
    return len(actors)


def _error_row(spec: RunSpec, error: Exception) -> dict:
    import dataclasses
    import math

    from drake_biped.analysis.sweep import ROW_FIELDS

    row = {f: math.nan for f in ROW_FIELDS}
    row.update(dataclasses.asdict(spec), key=spec.key, force=spec.force, fall_reason="")
    row["error"] = f"{type(error).__name__}: {error}".replace("\n", " ")[:500]
    return row
