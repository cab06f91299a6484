"""Faults of the measured state: what the controller reads instead of the plant's state."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

from drake_biped.fault_injection import NAN_STREAM, NOISE_STREAM, tick_index, tick_random
from drake_biped.plant import RobotIndices


class SensorFaults(LeafSystem):
    """
    .. pydrake_system::

        name: SensorFaults
        input_ports:
        - robot_state
        output_ports:
        - measured_state

    Between the plant's state and the controller (scenario `faults:`):

    - delay: `measured_state` is the `robot_state` sampled `delay_ticks` control ticks
      earlier (a ring of samples in the discrete state, updated every `period` on the
      controller's grid and at initialization; before that many samples exist, the oldest one,
      and before any, the input itself). With 0 ticks it passes the input through.
    - noise: Gaussian white noise of standard deviation `velocity_noise` [rad/s] on each joint
      velocity (not the floating base's), drawn anew each tick.
    - NaN: the first joint velocity reads NaN at the ticks of `nan_times` [s] and on a share
      `nan_rate` of the ticks.

    Each draw is a function of (seed, tick) alone (fault_injection.tick_random), the tick being
    the control tick of the context's time: evaluating the output twice, or at another time of
    the same tick, gives the same numbers.

    - robot_state: the plant's state (q, v).
    - measured_state: what the controller measures, the same layout.

    Args:
        indices: the plant's RobotIndices (where the joint velocities are).
        period: the control tick [s].
        seed: faults.seed.
        velocity_noise, delay_ticks, nan_times, nan_rate: the scenario's faults.
    """

    def __init__(
        self,
        indices: RobotIndices,
        period: float,
        seed: int = 0,
        velocity_noise: float = 0.0,
        delay_ticks: int = 0,
        nan_times: tuple[float, ...] = (),
        nan_rate: float = 0.0,
    ):
        super().__init__()
        nx = indices.nq + indices.nv
        self.period, self.seed, self.delay_ticks = period, seed, delay_ticks
        self.velocity_noise, self.nan_rate = velocity_noise, nan_rate
        self._nan_ticks = frozenset(tick_index(t, period) for t in nan_times)
        self._joint_v = indices.nq + np.asarray(indices.joint_v, dtype=int)
        self._nan_entry = int(self._joint_v[0])
        self._nx = nx
        self._input = self.DeclareVectorInputPort("robot_state", nx)
        if delay_ticks > 0:
            # [samples, oldest first (delay_ticks x nx) ..., how many were taken]
            self._ring = self.DeclareDiscreteState(delay_ticks * nx + 1)
            self.DeclareInitializationDiscreteUpdateEvent(self._sample)
            self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._sample)
        self.DeclareVectorOutputPort("measured_state", nx, self._measure)

    def _sample(self, context: Context, discrete_state: DiscreteValues):
        ring = discrete_state.get_mutable_vector(self._ring).get_mutable_value()
        n, nx = self.delay_ticks, self._nx
        ring[: (n - 1) * nx] = ring[nx : n * nx]  # drop the oldest
        ring[(n - 1) * nx : n * nx] = self._input.Eval(context)
        ring[-1] = min(ring[-1] + 1, n)

    def _delayed(self, context: Context) -> np.ndarray:
        if self.delay_ticks == 0:
            return self._input.Eval(context).copy()
        ring = context.get_discrete_state(self._ring).value()
        taken, n, nx = int(ring[-1]), self.delay_ticks, self._nx
        if taken == 0:
            return self._input.Eval(context).copy()
        start = (n - taken) * nx  # the oldest sample held
        return ring[start : start + nx].copy()

    def _measure(self, context: Context, output: BasicVector) -> None:
        x = self._delayed(context)
        k = tick_index(context.get_time(), self.period)
        if self.velocity_noise > 0.0:
            noise = tick_random(self.seed, NOISE_STREAM, k).normal(size=self._joint_v.size)
            x[self._joint_v] += self.velocity_noise * noise
        if k in self._nan_ticks or (
            self.nan_rate > 0.0 and tick_random(self.seed, NAN_STREAM, k).random() < self.nan_rate
        ):
            x[self._nan_entry] = np.nan
        output.SetFromVector(x)


def has_sensor_faults(faults) -> bool:
    """Whether the scenario's faults touch the measured state (else no SensorFaults system)."""
    return bool(
        faults.velocity_noise > 0.0
        or faults.delay_ticks > 0
        or faults.nan_times
        or faults.nan_rate > 0.0
    )


def make_sensor_faults(faults, indices: RobotIndices, period: float) -> SensorFaults:
    return SensorFaults(
        indices,
        period,
        faults.seed,
        faults.velocity_noise,
        faults.delay_ticks,
        tuple(faults.nan_times),
        faults.nan_rate,
    )
