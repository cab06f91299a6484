"""The LIPM-MPC walking pattern generator as a LeafSystem that re-plans in discrete updates."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import (
    BasicVector,
    Context,
    DiagramBuilder,
    DiscreteValues,
    EventStatus,
    LeafSystem,
    OutputPort,
    ValueProducer,
)
from pydrake.systems.primitives import Demultiplexer, Multiplexer

from drake_biped.planning.lipm import lipm_state_at
from drake_biped.planning.lipm_mpc import InfeasiblePlanError, LipmMpc, interpolate_plan


@dataclasses.dataclass(frozen=True)
class ComVelocityFilter:
    """The COM velocity the planner re-plans from, estimated every `period` (the control tick)
    instead of read once per re-plan (a velocity-noise fault samples its noise once and holds
    the plan): a first-order observer on the COM velocity with the LIPM as its model,

        prediction  v- = v_{k-1} + dt omega^2 (x_k - x_z)   (eq. 25, x_z the plan's ZMP now)
        correction  v_k = v- + alpha (xdot_k - v-),   alpha = dt / (time_constant + dt),

    x_k, xdot_k the COM input at tick k. The prediction carries the LIPM's acceleration, so
    the filter adds no lag to the motion the plan itself predicts; only the difference from
    it (the noise, the full robot's departure from the LIPM) is low-passed with the time
    constant. predict=False gives the plain low-pass (it lags the walk's COM velocity by about
    the time constant). A non-finite x skips the prediction, a non-finite xdot the correction.
    """

    period: float  # the update period [s]: the control tick, or a multiple (cheaper, noisier)
    time_constant: float  # [s]
    predict: bool = True  # the LIPM's prediction between ticks (False: a plain low-pass)

    def __post_init__(self):
        for name in ("period", "time_constant"):
            value = getattr(self, name)
            if not (value > 0.0 and math.isfinite(value)):
                raise ValueError(f"ComVelocityFilter.{name} must be positive [s], got {value}")


class LipmMpcPlanner(LeafSystem):
    """
    .. pydrake_system::

        name: LipmMpcPlanner
        input_ports:
        - com_state
        output_ports:
        - com_reference
        - zmp_reference
        - num_failures
        - references
        - t_plan
        - plan_samples
        - plan_inputs

    Plans the COM of a walk with the LIPM-MPC (chapter eqs. 25-28, 36) in closed loop.

    - com_state: the full robot's COM [x [m], xdot [m/s]] (partial state feedback: the ZMP state
      of the LIPM is the planner's own, the value its last plan predicts for now).
    - com_reference: the plan at the current time, [x_c [m], xdot_c [m/s], xddot_c [m/s^2]],
      xddot_c = omega^2 (x_c - x_z) (eq. 25).
    - zmp_reference: [x_z, lo, hi] [m], the planned ZMP and the schedule's support interval now.
    - num_failures: how many re-plans failed (InfeasiblePlanError, or a non-finite COM input:
      the robot has blown up); the last good plan was kept.
    - references: com_reference then zmp_reference, the one Python output a diagram evaluates
      (`reference_outputs` splits it in C++: one Python call a step instead of three); the
      ZMP walk's diagram reads it only with a velocity_filter, which evaluates it every step.
    - t_plan, plan_samples, plan_inputs: the plan held (its start time [s], its samples
      x_0 .. x_N row-major, its inputs u_0 .. u_{N-1}), the state itself (C++ state output
      ports, no Python call): `plan_output` multiplexes them for a consumer that computes the
      references at its own time (the tick: `plan_com_reference`, the same bits as
      com_reference; the record after the run from the plan's log: systems/plan_log.py).

    Every `replan_period` (and at initialization) it solves the MPC from the COM input (with a
    `velocity_filter`, the COM velocity filtered at every control tick) and its own
    predicted ZMP, and stores the plan (start time, samples, inputs) and counters in discrete
    state. Outputs depend on time and state only, never on the input (no algebraic loop); between
    samples they follow the exact continuous LIPM from the plan's sample. On an infeasible plan the
    previous plan stays (read at the later time, which is the shifted plan) and the failure is
    counted; no output is ever NaN. Past the end of a plan's horizon the outputs hold its terminal
    state.

    Args:
        mpc: the planner; its pre-built QP is the only thing kept outside the Context (a solver
            cache: the warm start is the Context's previous plan).
        replan_period: the re-plan period [s]; default the MPC's dT (e.g. 0.001 to re-plan every
            control tick).
        initial_zmp: the planner's ZMP at the initialization [m]; default the COM x read then
            (the LIPM at rest).
        velocity_filter: re-plan from the COM velocity filtered at every control tick
            (ComVelocityFilter; its state is one more discrete group, its update one more
            periodic event); None: from the velocity read at the re-plan.
    """

    def __init__(
        self,
        mpc: LipmMpc,
        replan_period: float | None = None,
        initial_zmp: float | None = None,
        velocity_filter: ComVelocityFilter | None = None,
    ):
        super().__init__()
        cfg = mpc.config
        period = cfg.dt if replan_period is None else float(replan_period)
        if not (period > 0.0 and math.isfinite(period)):
            raise ValueError(f"replan_period must be a positive period [s], got {replan_period}")
        if initial_zmp is not None and not math.isfinite(initial_zmp):
            raise ValueError(f"initial_zmp must be finite [m], got {initial_zmp}")
        self.mpc = mpc
        self.replan_period = period
        self._initial_zmp = initial_zmp
        self._n = n = cfg.horizon_steps
        self._dt = cfg.dt
        self._omega = cfg.omega

        self._com_port = self.DeclareVectorInputPort("com_state", 2)
        self._t_plan = self.DeclareDiscreteState(1)  # the plan's start time [s]
        self._samples = self.DeclareDiscreteState(3 * (n + 1))  # x_0 .. x_N, row-major
        self._inputs = self.DeclareDiscreteState(n)  # u_0 .. u_{N-1} [m/s]
        self._counts = self.DeclareDiscreteState(2)  # [plans made, failures]

        state_deps = {self.time_ticket(), self.xd_ticket()}
        # The plan held, in Python floats, read from the state once per plan (not every tick).
        self._plan_entry = self.DeclareCacheEntry(
            "the plan held (t_plan, samples, inputs)",
            ValueProducer(allocate=lambda: AbstractValue.Make(()), calc=self._calc_plan),
            prerequisites_of_calc={self.xd_ticket()},
        )
        # The plan now and the support interval, computed once per context state and time for
        # both references: the one Python output of a diagram (reference_outputs).
        self._references = self.DeclareVectorOutputPort(
            "references", 6, self._calc_references, prerequisites_of_calc=state_deps
        )
        # Each reference alone (a planner on its own, tests): a slice of `references`.
        self.DeclareVectorOutputPort(
            "com_reference", 3, self._calc_com, prerequisites_of_calc=state_deps
        )
        self.DeclareVectorOutputPort(
            "zmp_reference", 3, self._calc_zmp, prerequisites_of_calc=state_deps
        )
        self.DeclareVectorOutputPort(
            "num_failures",
            1,
            self._calc_failures,
            prerequisites_of_calc={self.discrete_state_ticket(self._counts)},
        )
        self.DeclareStateOutputPort("t_plan", self._t_plan)
        self.DeclareStateOutputPort("plan_samples", self._samples)
        self.DeclareStateOutputPort("plan_inputs", self._inputs)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        # On the plant's grid (offset 0): an offset of one period lands a rounding error off it
        # (0.30000000000000004 s), and the controller's tick at 0.3 s then reads the old plan.
        # The re-plan at t = 0 repeats the initialization's from the same state.
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._replan)
        self.velocity_filter = velocity_filter
        if velocity_filter is not None:
            f = velocity_filter
            self._alpha = f.period / (f.time_constant + f.period)
            self._gain = f.period * self._omega**2 if f.predict else 0.0
            # The filtered COM velocity [m/s] and the time of its last step [s].
            self._v_hat = self.DeclareDiscreteState(2)
            self.DeclarePeriodicDiscreteUpdateEvent(f.period, 0.0, self._filter)

    # ---- state access -------------------------------------------------------------------------
    def _plan_of(self, context: Context) -> tuple[float, np.ndarray, np.ndarray]:
        t_plan = context.get_discrete_state(self._t_plan).GetAtIndex(0)
        X = context.get_discrete_state(self._samples).get_value().reshape(-1, 3)
        U = context.get_discrete_state(self._inputs).get_value()
        return t_plan, X, U

    def _calc_plan(self, context: Context, value: AbstractValue) -> None:
        t_plan, X, U = self._plan_of(context)
        value.set_value((t_plan, X.tolist(), U.tolist()))

    def plan_samples(self, context: Context) -> np.ndarray:
        """The plan held in `context`: its N+1 samples [x_c, xdot_c, x_z], one per row."""
        return self._plan_of(context)[1].copy()

    def plan_start_time(self, context: Context) -> float:
        """The start time of the plan held in `context` [s]."""
        return context.get_discrete_state(self._t_plan).GetAtIndex(0)

    def com_velocity(self, context: Context) -> float:
        """The filtered COM velocity held in `context` [m/s] (a velocity_filter only)."""
        return context.get_discrete_state(self._v_hat).GetAtIndex(0)

    def num_plans(self, context: Context) -> int:
        """How many plans succeeded in `context`, the initialization's included."""
        return int(context.get_discrete_state(self._counts).GetAtIndex(0))

    # ---- events -------------------------------------------------------------------------------
    def _initialize(self, context: Context, state: DiscreteValues) -> EventStatus:
        x, xdot = self._com_port.Eval(context)
        if not math.isfinite(x):
            raise ValueError(f"LipmMpcPlanner: the COM at t = {context.get_time()} s is not finite")
        if not math.isfinite(xdot):  # a faulty first reading (scenario faults): the walks start
            xdot = 0.0  # at rest, and the held plan must be finite
        zmp = x if self._initial_zmp is None else self._initial_zmp
        x0 = np.array([x, xdot, zmp])
        if self.velocity_filter is not None:  # the observer starts at the first reading
            state.get_mutable_vector(self._v_hat).SetFromVector([xdot, context.get_time()])
        # A held plan (x0 at every sample) in case the first plan fails: finite, never NaN.
        state.get_mutable_vector(self._t_plan).SetAtIndex(0, context.get_time())
        state.get_mutable_vector(self._samples).SetFromVector(np.tile(x0, self._n + 1))
        state.get_mutable_vector(self._inputs).SetFromVector(np.zeros(self._n))
        # A zero warm start, not the solver cache's last solution: the result is the Context's own.
        self._solve(context.get_time(), x0, np.zeros(self._n), state)
        return EventStatus.Succeeded()

    def _filtered_velocity(self, context: Context) -> float:
        """The observer's step at this tick (ComVelocityFilter), from the context's estimate
        and COM input: what `_filter` stores and `_replan` re-plans from at the same tick."""
        x, xdot = self._com_port.Eval(context)
        v, t_step = context.get_discrete_state(self._v_hat).value()
        t = context.get_time()
        if t_step < t < t_step + 0.5 * self.velocity_filter.period:
            # A re-plan a rounding error after this tick's step (3 x 0.1 s lands past 300 x
            # 0.001 s on Drake's grids): the step is taken, not taken twice.
            return v
        if self._gain and math.isfinite(x):
            v += self._gain * (x - self._references.Eval(context)[3])  # the plan's ZMP now
        if math.isfinite(xdot):
            v += self._alpha * (xdot - v)
        return v

    def _filter(self, context: Context, state: DiscreteValues) -> EventStatus:
        state.get_mutable_vector(self._v_hat).SetFromVector(
            [self._filtered_velocity(context), context.get_time()]
        )
        return EventStatus.Succeeded()

    def _replan(self, context: Context, state: DiscreteValues) -> EventStatus:
        t = context.get_time()
        com = self._com_port.Eval(context)
        t_plan, X, U = self._plan_of(context)
        zmp = interpolate_plan(X, U, t - t_plan, self._dt, self._omega)[2]
        # Warm start: the previous inputs shifted to start now, the last one repeated.
        shift = min(int(round((t - t_plan) / self._dt)), self._n)
        guess = np.concatenate([U[shift:], np.full(shift, U[-1])])
        xdot = com[1] if self.velocity_filter is None else self._filtered_velocity(context)
        self._solve(t, np.array([com[0], xdot, zmp]), guess, state)
        return EventStatus.Succeeded()

    def _solve(
        self, t: float, x0: np.ndarray, guess: np.ndarray | None, state: DiscreteValues
    ) -> None:
        counts = state.get_mutable_vector(self._counts)
        if not np.isfinite(x0).all():  # the robot has blown up: keep the last plan
            counts.SetAtIndex(1, counts.GetAtIndex(1) + 1)
            return
        try:
            plan = self.mpc.plan(t, x0, guess)
        except InfeasiblePlanError:
            counts.SetAtIndex(1, counts.GetAtIndex(1) + 1)
            return
        state.get_mutable_vector(self._t_plan).SetAtIndex(0, t)
        state.get_mutable_vector(self._samples).SetFromVector(plan.X.reshape(-1))
        state.get_mutable_vector(self._inputs).SetFromVector(plan.U)
        counts.SetAtIndex(0, counts.GetAtIndex(0) + 1)

    # ---- outputs ------------------------------------------------------------------------------
    def references_at(self, t: float, plan: tuple) -> list[float]:
        """The `references` output at time t [s] of a plan (t_plan, samples, inputs) in Python
        floats (`plan_floats`): [x_c, xdot_c, xddot_c = omega^2 (x_c - x_z) (eq. 25), x_z,
        lo, hi]. The output's one computation, also the record's after the run (plan_log)."""
        t_plan, X, U = plan
        xc, vc, xz = interpolate_plan(X, U, t - t_plan, self._dt, self._omega)
        lo, hi = self.mpc.schedule.zmp_bounds(t)
        return [xc, vc, self._omega**2 * (xc - xz), xz, lo, hi]

    def plan_floats(self, plan: np.ndarray) -> tuple[float, list, list]:
        """(t_plan, samples, inputs) in Python floats of a plan vector (plan_output's, or a
        log of it): the values of the state's, as `references_at` reads them."""
        n = self._n
        return (
            float(plan[0]),
            plan[1 : 4 + 3 * n].reshape(n + 1, 3).tolist(),
            plan[4 + 3 * n :].tolist(),
        )

    def _calc_references(self, context: Context, output: BasicVector) -> None:
        # (Python floats: the same operations as on the state's arrays, a third of the time.)
        output.SetFromVector(self.references_at(context.get_time(), self._plan_entry.Eval(context)))

    def _calc_com(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._references.Eval(context)[:3])

    def _calc_zmp(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._references.Eval(context)[3:])

    def _calc_failures(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, context.get_discrete_state(self._counts).GetAtIndex(1))


def reference_outputs(builder: DiagramBuilder, planner: LeafSystem) -> dict[str, OutputPort]:
    """{"com_reference": port, "zmp_reference": port} of `planner` in `builder`: its
    `references` output split by a C++ Demultiplexer (added to `builder`), so a step evaluates
    one Python output however many readers the references have (a planner without it, an older
    version's: its own two ports)."""
    if not planner.HasOutputPort("references"):
        return {name: planner.GetOutputPort(name) for name in ("com_reference", "zmp_reference")}
    split = builder.AddNamedSystem(f"{planner.get_name()}_references", Demultiplexer([3, 3]))
    builder.Connect(planner.GetOutputPort("references"), split.get_input_port())
    return {"com_reference": split.get_output_port(0), "zmp_reference": split.get_output_port(1)}


def plan_size(horizon_steps: int) -> int:
    """The size of `plan_output`'s vector for a horizon of N samples: [t_plan, x_0 .. x_N, u_0
    .. u_{N-1}] (1 + 3 (N + 1) + N)."""
    return 1 + 3 * (horizon_steps + 1) + horizon_steps


def plan_output(builder: DiagramBuilder, planner: LeafSystem) -> OutputPort | None:
    """The plan `planner` holds, [t_plan, samples, inputs] (plan_size), its three state outputs
    joined by a C++ Multiplexer (added to `builder`): a consumer reads it with no Python call a
    step. None for a planner without them (an older version's)."""
    if not planner.HasOutputPort("t_plan"):
        return None
    ports = [planner.GetOutputPort(n) for n in ("t_plan", "plan_samples", "plan_inputs")]
    join = builder.AddNamedSystem(
        f"{planner.get_name()}_plan", Multiplexer([port.size() for port in ports])
    )
    for i, port in enumerate(ports):
        builder.Connect(port, join.get_input_port(i))
    return join.get_output_port()


def plan_com_reference(
    plan: np.ndarray, t: float, horizon_steps: int, dt: float, omega: float
) -> list[float]:
    """The planner's com_reference at time t [s] from its plan (plan_output's vector), to the
    bit: interpolate_plan's branches on the vector's entries as Python floats (samples X_k at
    1 + 3 k, inputs U_k at 4 + 3 n + k; lipm_state_at between samples: the same operations as
    `_calc_references` on the state's arrays), then xddot_c = omega^2 (x_c - x_z). Floats, not
    reshaped arrays and numpy scalars: the tick calls it every step (6-11 us -> ~3)."""
    n = horizon_steps
    t_rel = t - plan.item(0)
    k = 0 if t_rel <= 0.0 else min(int(t_rel / dt), n)  # interpolate_plan's sample
    i = 1 + 3 * k
    x = [plan.item(i), plan.item(i + 1), plan.item(i + 2)]
    if 0.0 < t_rel and k < n:  # between samples k and k + 1
        x = lipm_state_at(x, plan.item(4 + 3 * n + k), t_rel - k * dt, omega).tolist()
    xc, vc, xz = x
    return [xc, vc, omega**2 * (xc - xz)]
