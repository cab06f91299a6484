"""Why the lean test task once ended 12 mrad off its target with DAQP (README, "Timing").

    python diagrams/studies/lean_task_solvers.py

The fourth task of tests/test_qp_controller.py leans the torso by 0.05 rad standing (torque
limit 30 N m). It used to track COM z and the torso only. That task is simulated here for 1 s
with DAQP and with Clarabel, with COM x untracked (the old task) and tracked (the test's task
now), printing the torso and the base x at 1 s; then one tick's QP of the old task (at 0.5 s,
Clarabel's run) is solved by both backends and by the KKT system of its active set, printing
the eigenvalues of the QP's u-Hessian and each solution's distance from that exact minimizer.
"""

import dataclasses

import numpy as np

from drake_biped import scenario as scenario_module
from drake_biped.control import qp as qp_module
from drake_biped.control.clf_qp import ClfProblem, ClfQp
from drake_biped.control.contact_mode import BOTH
from drake_biped.control.outputs import OutputBuilder
from drake_biped.run import simulate
from drake_biped.tasks import registry
from drake_biped.tasks.base import Plan, Task


class Lean(Task):
    """The test's lean task; `hold_com_x` False is the old one (COM x untracked)."""

    def __init__(self, pitch: float, hold_com_x: bool):
        self.pitch, self.hold_com_x = pitch, hold_com_x
        self.tracked = ("com_x", "com_z", "torso_pitch") if hold_com_x else ("com_z", "torso_pitch")
        self.memory = (("com0_x", np.nan), ("com0_z", np.nan))

    def build(self, robot, config, period):
        self.robot = robot
        k = 3 if self.hold_com_x else 2
        self.qp = ClfQp(config, robot.B, {BOTH: k}, torque_limits=robot.torque_limits(30.0))
        return self.qp.layout.size

    def plan(self, tick):
        if np.isnan(self.mem(tick, "com0_z")):
            self.set_mem(tick, "com0_x", tick.snap.com[0])
            self.set_mem(tick, "com0_z", tick.snap.com[1])
        builder = OutputBuilder(self.robot, tick.snap)
        if self.hold_com_x:
            builder.com_x((self.mem(tick, "com0_x"), 0, 0))
        builder.com_z((self.mem(tick, "com0_z"), 0, 0))
        return Plan(ClfProblem(BOTH, builder.torso_pitch((self.pitch, 0.0, 0.0)).build()))

    def solve(self, tick, plan, warm):
        return self.qp.solve(tick.snap, plan.problem, warm)


@dataclasses.dataclass
class LeanStudy:
    pitch: float = 0.05
    hold_com_x: bool = False


def scenario(solver: str, hold_com_x: bool):
    registry.TASKS[LeanStudy] = registry.TaskEntry(
        make=lambda task, ctx: Lean(task.pitch, task.hold_com_x)
    )
    fields = {f.name: f for f in dataclasses.fields(scenario_module.Scenario)}
    schema = dataclasses.make_dataclass(
        "Scenario",
        [
            (name, scenario_module.TaskConfig | LeanStudy if name == "task" else f.type, f)
            for name, f in fields.items()
        ],
    )
    scenario_module.Scenario = schema
    text = (
        f"name: lean\nduration: 1.0\ntask: !LeanStudy {{hold_com_x: {str(hold_com_x).lower()}}}\n"
        f"controller: {{qp: {{torque_limit: 30.0, solver: {solver}}}}}"
    )
    return scenario_module.load_scenario_string(text)


def one_qp(tick_time: float = 0.5):
    """The QP the old task's controller (Clarabel) hands its solver at `tick_time`."""
    recorded = []
    original = qp_module.ParametricQp.update

    def spy(self, H, f, A=None, lb=None, ub=None, *rest):
        recorded.append((H.copy(), f.copy(), A.copy(), lb.copy(), ub.copy()))
        return original(self, H, f, A, lb, ub, *rest)

    qp_module.ParametricQp.update = spy
    try:
        simulate(
            dataclasses.replace(scenario("clarabel", False), duration=tick_time), progress=False
        )
    finally:
        qp_module.ParametricQp.update = original
    return recorded[-1]


def main():
    print("| task | solver | torso at 1 s [rad] | base x at 0 s -> 1 s [m] |\n|---|---|---|---|")
    for hold in (False, True):
        for solver in ("clarabel", "daqp"):
            log = simulate(scenario(solver, hold), progress=False).log
            torso = log.tracking()["torso_pitch"][0][-1]
            task = "COM x held" if hold else "COM x untracked (old)"
            print(f"| {task} | {solver} | {torso:.4f} | {log.q[0, 0]:.3f} -> {log.q[-1, 0]:.3f} |")

    H, f, A, lb, ub = one_qp()
    nu = 6
    print("\nthe old task's QP at t = 0.5 s:")
    print("u-Hessian eigenvalues:", np.array2string(np.linalg.eigvalsh(H[:nu, :nu]), precision=3))
    solutions = {}
    for solver, options in (
        ("clarabel", {"iterative_refinement_enable": 0}),  # the project's settings
        ("daqp", {}),
    ):
        program = qp_module.ParametricQp(len(f), len(lb), 0, solver, solver_options=options)
        program.update(H, f, A, lb, ub)
        solutions[solver] = program.solve().x
    # The exact minimizer: the KKT system of the rows active at DAQP's solution.
    Ax = A @ solutions["daqp"]
    with np.errstate(invalid="ignore"):  # inf - inf of the one-sided rows
        at_ub = np.abs(Ax - ub) < 1e-7 * np.maximum(1.0, np.abs(ub))
        at_lb = np.abs(Ax - lb) < 1e-7 * np.maximum(1.0, np.abs(lb))
    active = np.flatnonzero(at_ub | at_lb)
    bound = np.where(at_ub, ub, lb)[active]
    n, k = len(f), len(active)
    kkt = np.block([[H, A[active].T], [A[active], np.zeros((k, k))]])
    exact = np.linalg.solve(kkt, np.concatenate([-f, bound]))[:n]
    for solver, x in solutions.items():
        J = 0.5 * x @ H @ x + f @ x - (0.5 * exact @ H @ exact + f @ exact)
        print(
            f"{solver}: |u - u*| = {np.linalg.norm(x[:nu] - exact[:nu]):.1e} N m, "
            f"objective above the minimum by {J:.1e}"
        )


if __name__ == "__main__":
    main()
