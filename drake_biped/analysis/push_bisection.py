"""The largest push a controller survives: bisection over the force of a fixed-length push.

A pushed scenario (a phase trigger on a chosen step, scenario.AtPhase with `step`) is built
once; each trial resets the context, sets the push's force in it (PushInjector.set_push) and
simulates from the start until `steps_after` steps after the pushed one have ended, or a fall.
A step is a rise of the task's walking_state step count at least `min_step_time` after the
previous one (push_compare.MIN_STEP_TIME: why). A trial survives when it gets there
without a fall: the simulation's rule (hip below metrics.fall_hip_height, a contact on anything
but the soles) or, after the push, a torso pitched beyond `fall_torso_angle`, and within
`time_limit` s of the push (a robot that stalls standing has not walked on). The rules are
run.RunMonitor's with PushRules, the sweeps' (analysis/sweep.py) too.

`bisect_force` first brackets: from `start` it multiplies the force by `growth` while the
trial survives (and divides while it falls), then bisects the bracket until
(fall - survived) <= tolerance * survived. Every trial is kept (`trials`), so whether survival
was monotone over the forces tried can be read off them.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_biped.analysis.push_compare import MIN_STEP_TIME


@dataclasses.dataclass
class Trial:
    force: float  # [N]
    impulse: float  # [N s]
    survived: bool
    reason: str  # why not ('' when survived)
    steps_after: int  # steps completed after the pushed one
    end_time: float  # [s] simulated
    push_start: float  # [s] (NaN: never triggered)
    qp_failures: int
    wall_time: float  # [s] (not deterministic)


class PushTrials:
    """One pushed scenario's diagram and simulator, for trials of several forces.

    Args:
        scenario: a pushed scenario whose trigger is !AtPhase with a step.
        steps_after: a trial ends when this many steps after the pushed one have ended.
        fall_torso_angle: a torso pitch beyond this [rad] counts as a fall.
        time_limit: a trial not done within this [s] after the push counts as a fall.
        min_step_time: a touchdown this soon [s] after the previous counted one is no step.
    """

    def __init__(
        self,
        scenario,
        steps_after: int = 4,
        fall_torso_angle: float = np.pi / 4,
        time_limit: float = 6.0,
        min_step_time: float = MIN_STEP_TIME,
    ):
        from drake_biped.diagram import build_diagram

        trigger = scenario.push.trigger
        if getattr(trigger, "step", None) is None:
            raise ValueError(f"{scenario.name}: push.trigger must be !AtPhase with a step")
        self.scenario, self.step, self.tau = scenario, int(trigger.step), float(trigger.tau)
        self.duration = scenario.push.duration
        self.steps_after, self.fall_torso_angle = steps_after, fall_torso_angle
        self.time_limit, self.min_step_time = time_limit, min_step_time
        # A trial reads the failure count alone: one logger (the trajectory is the same).
        logging = dataclasses.replace(scenario.logging, signals=["diagnostics"])
        self.built = build_diagram(dataclasses.replace(scenario, logging=logging))
        self.injector = self.built.diagram.GetSubsystemByName("push_injector")
        self.simulator = Simulator(self.built.diagram)
        ApplySimulatorConfig(scenario.simulator_config, self.simulator)

    def run(self, force: float) -> Trial:
        """One trial of `force` [N] for the scenario's push duration."""
        from drake_biped.control.controller_io import DIAG
        from drake_biped.run import PushRules, RunMonitor

        wall = time.perf_counter()
        context = self.simulator.get_mutable_context()
        self.built.diagram.SetDefaultContext(context)
        context.SetTime(0.0)
        self.built.set_initial_state(context)
        for logger in self.built.loggers.values():
            logger.FindMutableLog(context).Clear()
        self.injector.set_push(context, force, self.duration, tau=self.tau, step=self.step)
        end = self.scenario.simulator_config.start_time + self.scenario.duration
        rules = PushRules(
            step=self.step,
            touchdowns=1 + self.steps_after,  # the first ends the pushed step
            min_step_time=self.min_step_time,
            stall_time=self.time_limit,
            fall_torso_angle=self.fall_torso_angle,
        )
        monitor = RunMonitor(self.built, end, progress=False, push=rules)
        self.simulator.set_monitor(monitor)
        self.simulator.Initialize()
        self.simulator.AdvanceTo(end)
        own = self.injector.GetMyContextFromRoot(context)
        diagnostics = self.built.loggers["diagnostics"].FindLog(context).data()
        failures = int(diagnostics[DIAG["num_failures"], -1]) if diagnostics.shape[1] else 0
        fell = monitor.fall["reason"] if monitor.fall else ""
        return Trial(
            force=float(force),
            impulse=float(force * self.duration),
            survived=monitor.done,
            reason=fell or ("" if monitor.done else "the run ended before the steps"),
            steps_after=max(monitor.touchdowns - 1, 0),
            end_time=context.get_time(),
            push_start=float(self.injector.start_time(own)),
            qp_failures=failures,
            wall_time=time.perf_counter() - wall,
        )


def bisect_force(
    trial,
    start: float,
    tolerance: float = 0.05,
    growth: float = 2.0,
    max_trials: int = 30,
    below: tuple[float, ...] = (0.5, 0.75),
) -> dict:
    """The largest surviving force of `trial` (force -> Trial) to `tolerance` (relative).

    Bisection assumes survival is monotone in the force, which a contact simulation need not
    be (HUMAN_GAIT_NOTES: a controller that ignores the sole's limits fell at 250-550 N and
    survived 600-700 N); so the result is checked at the fractions `below` of it (forces
    already tried within the tolerance count).

    Returns {"survived": the largest force that survived, "fell": the smallest above it that
    did not (inf: none found), "trials": every Trial in order, "monotone": whether every
    force tried below `survived` survived}."""
    trials = []

    def run(force):
        result = trial(force)
        trials.append(result)
        return result.survived

    lo, hi = 0.0, np.inf
    force = start
    while not (lo > 0 and hi < np.inf) and len(trials) < max_trials:  # bracket
        if run(force):
            lo, force = force, force * growth
        else:
            hi, force = force, force / growth
    while lo > 0 and hi < np.inf and hi - lo > tolerance * lo and len(trials) < max_trials:
        mid = 0.5 * (lo + hi)
        if run(mid):
            lo = mid
        else:
            hi = mid
    for fraction in below if lo > 0 else ():
        force = fraction * lo
        if not any(abs(t.force - force) <= tolerance * force for t in trials):
            run(force)
    monotone = all(t.survived for t in trials if t.force <= lo)
    return {"survived": lo, "fell": hi, "trials": trials, "monotone": monotone}
