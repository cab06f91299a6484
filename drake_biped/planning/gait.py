"""The walking schedule: footsteps, support phases, ZMP bounds and reference, swing foot reference.

A walk is a fixed sequence of phases on the time axis (t = 0 at the start of the walk):

    initial double support | SS step 1 | DS | SS step 2 | DS | ... | SS closing step | final DS

Each of the `num_steps` forward steps lands one step length ahead of the stance foot (so the first
swing foot moves one step length from side by side, later ones two); the closing step brings the
trailing foot beside the leading one. After the final double support the robot stands: every query
past `end_time` answers as in the final double support.

All x values are world x of the sole point below an ankle [m]. Every query is a bisection on the
phase start times plus a few flops, cheap enough for a 1 ms control tick; `zmp_bounds`,
`zmp_bounds_over` and `desired_zmp` also accept numpy arrays of times (the MPC samples its horizon
in one call).
"""

import bisect
import dataclasses
import math

import numpy as np

FEET: tuple[str, str] = ("left", "right")
# A walk's longest schedule (issue 14's fuzzing: 10^6 steps took minutes to build).
MAX_STEPS = 10_000


def _other(foot: str) -> str:
    return "right" if foot == "left" else "left"


@dataclasses.dataclass  # not frozen: yaml_load_typed assigns its fields
class GaitConfig:
    """The walking parameters (defaults: the chapter's Table 1 and the MATLAB source)."""

    t_ss: float = 2.0  # single support duration [s] (Table 1)
    t_ds: float = 1.0  # double support duration [s] (Table 1)
    initial_ds: float = 1.0  # double support before the first step [s]
    step_length: float = 0.10  # landing x minus stance x of a forward step [m] (Table 1)
    stride_height: float = 0.05  # swing sole height at mid-swing [m] (Table 1)
    num_steps: int = 10  # forward steps, not counting the closing step [-]
    first_swing: str = "right"  # the foot that swings first: "left" or "right"
    # ZMP bounds about the ankle along x [m] (source: COM_replan.m, +0.15 / -0.05); the sole reaches
    # 0.1524 m in front of the ankle and 0.0508 m behind it (AMBER3.md): 2.4 mm and 0.8 mm inside.
    zmp_front: float = 0.15
    zmp_back: float = -0.05
    # Desired ZMP in single support relative to the stance ankle [m]: the middle of
    # [zmp_back, zmp_front], which leaves the largest margin (10 cm) to both edges of the sole.
    zmp_goal_offset: float = 0.05

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raises ValueError naming the first bad field (also for values set after __init__)."""
        for name in ("t_ss", "t_ds", "initial_ds"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"GaitConfig.{name} must be a positive duration [s], got {value}")
        if not math.isfinite(self.step_length):
            raise ValueError(f"GaitConfig.step_length must be finite [m], got {self.step_length}")
        if not (math.isfinite(self.stride_height) and self.stride_height >= 0.0):
            raise ValueError(f"GaitConfig.stride_height must be >= 0 [m], got {self.stride_height}")
        if isinstance(self.num_steps, bool) or not isinstance(self.num_steps, int):
            raise ValueError(f"GaitConfig.num_steps must be an int, got {self.num_steps!r}")
        if not 0 <= self.num_steps <= MAX_STEPS:
            raise ValueError(
                f"GaitConfig.num_steps must be in [0, {MAX_STEPS}], got {self.num_steps}"
            )
        if self.first_swing not in FEET:
            raise ValueError(
                f"GaitConfig.first_swing must be 'left' or 'right', got {self.first_swing!r}"
            )
        if not (self.zmp_back < self.zmp_front):
            raise ValueError(
                f"GaitConfig.zmp_back ({self.zmp_back}) must be below zmp_front ({self.zmp_front})"
            )
        if not (self.zmp_back <= self.zmp_goal_offset <= self.zmp_front):
            raise ValueError(
                f"GaitConfig.zmp_goal_offset ({self.zmp_goal_offset}) must lie in "
                f"[zmp_back, zmp_front] = [{self.zmp_back}, {self.zmp_front}]"
            )


@dataclasses.dataclass(frozen=True)
class SupportPhase:
    """One support phase of the walk.

    Attributes:
        kind: "double" or "single".
        stance: the feet in contact, ("left", "right") in double support.
        swing: the swinging foot, None in double support.
        index: the phase's position in `GaitSchedule.phases`.
        t_start: start time [s].
        t_end: end time [s] (the final double support also answers for all t past t_end).
        liftoff_x: the swing foot's ankle x at lift-off [m], None in double support.
        landing_x: the swing foot's landing ankle x [m], None in double support.
    """

    kind: str
    stance: tuple[str, ...]
    swing: str | None
    index: int
    t_start: float
    t_end: float
    liftoff_x: float | None = None
    landing_x: float | None = None

    @property
    def duration(self) -> float:
        return self.t_end - self.t_start


@dataclasses.dataclass(frozen=True)
class Footstep:
    """One step: `foot` lifts off at `liftoff_x` at `t_liftoff` and lands at `x` at `t_touchdown`.

    `index` counts steps from 0; the last one is the closing step.
    """

    foot: str
    x: float
    liftoff_x: float
    t_liftoff: float
    t_touchdown: float
    index: int


def _smoothstep(s):
    """3 s^2 - 2 s^3 on [0, 1], clipped outside: a C1 transfer with zero rate at both ends."""
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


class GaitSchedule:
    """Footsteps, support phases, ZMP bounds and references of one walk, as functions of time.

    Args:
        config: the walking parameters.
        left_ankle_x0: the left ankle's x at t = 0 [m].
        right_ankle_x0: the right ankle's x at t = 0 [m].
    """

    def __init__(
        self,
        config: GaitConfig | None = None,
        left_ankle_x0: float = 0.0,
        right_ankle_x0: float = 0.0,
    ):
        # A copy: the config is mutable (for yaml_load_typed) and the schedule must not change.
        self.config = cfg = dataclasses.replace(config) if config is not None else GaitConfig()
        cfg.validate()  # a config loaded from YAML had its fields assigned after __post_init__
        if not (math.isfinite(left_ankle_x0) and math.isfinite(right_ankle_x0)):
            raise ValueError(
                f"initial ankle x must be finite, got left={left_ankle_x0}, right={right_ankle_x0}"
            )
        feet = {"left": float(left_ankle_x0), "right": float(right_ankle_x0)}
        self.initial_midpoint = 0.5 * (feet["left"] + feet["right"])

        phases: list[SupportPhase] = []
        foot_x: list[tuple[float, float]] = []  # (left, right) ground x per phase (swing: lift-off)
        bounds: list[tuple[float, float]] = []
        zmp_ends: list[tuple[float, float]] = []  # desired ZMP at (t_start, t_end)
        footsteps: list[Footstep] = []

        def add_double(t0: float, duration: float, zmp_from: float, zmp_to: float) -> None:
            phases.append(SupportPhase("double", FEET, None, len(phases), t0, t0 + duration))
            foot_x.append((feet["left"], feet["right"]))
            rear, front = min(feet.values()), max(feet.values())
            bounds.append((rear + cfg.zmp_back, front + cfg.zmp_front))
            zmp_ends.append((zmp_from, zmp_to))

        t = 0.0
        swing = cfg.first_swing
        previous_goal = self.initial_midpoint
        pending_ds_start = (
            0.0  # the double support before each step is added once its goal is known
        )
        pending_ds_duration = cfg.initial_ds
        for i in range(cfg.num_steps + 1):
            stance = _other(swing)
            goal = feet[stance] + cfg.zmp_goal_offset
            add_double(pending_ds_start, pending_ds_duration, previous_goal, goal)
            t = pending_ds_start + pending_ds_duration
            closing = i == cfg.num_steps
            landing = feet[stance] if closing else feet[stance] + cfg.step_length
            phases.append(
                SupportPhase(
                    "single", (stance,), swing, len(phases), t, t + cfg.t_ss, feet[swing], landing
                )
            )
            foot_x.append((feet["left"], feet["right"]))
            bounds.append((feet[stance] + cfg.zmp_back, feet[stance] + cfg.zmp_front))
            zmp_ends.append((goal, goal))
            footsteps.append(Footstep(swing, landing, feet[swing], t, t + cfg.t_ss, i))
            feet[swing] = landing
            previous_goal = goal
            pending_ds_start, pending_ds_duration = t + cfg.t_ss, cfg.t_ds
            swing = stance
        self.final_feet = dict(feet)
        self.final_midpoint = 0.5 * (feet["left"] + feet["right"])
        add_double(pending_ds_start, pending_ds_duration, previous_goal, self.final_midpoint)

        self.phases: tuple[SupportPhase, ...] = tuple(phases)
        self.footsteps: list[Footstep] = footsteps
        self.end_time: float = phases[-1].t_end
        self._starts = [p.t_start for p in phases]
        self._starts_np = np.array(self._starts)
        self._durations_np = np.array([p.duration for p in phases])
        self._foot_x = foot_x
        self._lo_np = np.array([b[0] for b in bounds])
        self._hi_np = np.array([b[1] for b in bounds])
        self._bounds = bounds
        self._zmp_from_np = np.array([z[0] for z in zmp_ends])
        self._zmp_to_np = np.array([z[1] for z in zmp_ends])
        self._zmp_ends = zmp_ends
        self._last = len(phases) - 1

    # ---- phase lookup -------------------------------------------------------------------------
    def _index(self, t: float) -> int:
        i = bisect.bisect_right(self._starts, t) - 1
        return 0 if i < 0 else i

    def _indices(self, t: np.ndarray) -> np.ndarray:
        i = np.searchsorted(self._starts_np, t, side="right") - 1
        # np.clip's, without its Python wrapper (a controller tick calls this)
        return np.minimum(np.maximum(i, 0, out=i), self._last, out=i)

    def phase(self, t: float) -> SupportPhase:
        """The support phase at time t [s]; a phase owns its start time, not its end time."""
        return self.phases[self._index(t)]

    # ---- feet ---------------------------------------------------------------------------------
    def foot_x(self, foot: str, t: float) -> float:
        """The ankle x of `foot` at time t [m]; during its swing, its x reference (5th order)."""
        i = self._index(t)
        phase = self.phases[i]
        if phase.swing == foot:
            return float(self.swing_reference(t)[0][0])  # one home for the swing polynomial
        left, right = self._foot_x[i]
        return left if foot == "left" else right

    def landing_x(self, t: float) -> float | None:
        """The swing foot's landing ankle x at time t [m], None in double support."""
        return self.phases[self._index(t)].landing_x

    def swing_reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(p, v, a) of the swing sole point, each [x [m], z [m], pitch [rad]] and rates.

        x runs from lift-off x to landing x as a 5th-order polynomial in phase time, z (height of
        the sole above the ground) is the 6th-order polynomial 64 h s^3 (1 - s)^3, s = phase time /
        t_ss, which reaches the stride height h at mid-swing; both have zero velocity and
        acceleration at lift-off and touchdown; pitch is 0. None in double support.
        """
        phase = self.phases[self._index(t)]
        if phase.swing is None:
            return None
        duration = phase.duration
        s = min(max((t - phase.t_start) / duration, 0.0), 1.0)
        dx = phase.landing_x - phase.liftoff_x
        bx, dbx, ddbx = _quintic(s)
        h = self.config.stride_height
        q = s * (1.0 - s)
        z = 64.0 * h * q**3
        dz = 192.0 * h * q * q * (1.0 - 2.0 * s) / duration
        ddz = 384.0 * h * q * ((1.0 - 2.0 * s) ** 2 - q) / duration**2
        p = np.array([phase.liftoff_x + dx * bx, z, 0.0])
        v = np.array([dx * dbx / duration, dz, 0.0])
        a = np.array([dx * ddbx / duration**2, ddz, 0.0])
        return p, v, a

    # ---- ZMP ----------------------------------------------------------------------------------
    def zmp_bounds(self, t):
        """(lo, hi): the support interval in world x at time t [m] (t: float or array).

        Single support: stance ankle + [zmp_back, zmp_front]; double support: from the rear
        ankle + zmp_back to the front ankle + zmp_front.
        """
        if isinstance(t, np.ndarray):
            i = self._indices(t)
            return self._lo_np[i], self._hi_np[i]
        return self._bounds[self._index(t)]

    def zmp_bounds_over(self, t_a, t_b):
        """(lo, hi): the intersection of the support intervals over [t_a, t_b] [m].

        A ZMP that is linear between two samples stays inside the support at every instant between
        them if both samples lie in the intersection of the supports over the samples' neighbouring
        intervals; the MPC constrains each sample with this.
        """
        if isinstance(t_a, np.ndarray) or isinstance(t_b, np.ndarray):
            ia = self._indices(np.asarray(t_a, dtype=float))
            ib = self._indices(np.asarray(t_b, dtype=float))
            lo, hi = self._lo_np[ia].copy(), self._hi_np[ia].copy()
            for offset in range(1, int(np.max(ib - ia, initial=0)) + 1):
                j = np.minimum(ia + offset, ib)
                np.maximum(lo, self._lo_np[j], out=lo)
                np.minimum(hi, self._hi_np[j], out=hi)
            return lo, hi
        ia, ib = self._index(t_a), self._index(t_b)
        return float(np.max(self._lo_np[ia : ib + 1])), float(np.min(self._hi_np[ia : ib + 1]))

    def desired_zmp(self, t):
        """The desired ZMP x at time t [m] (t: float or array).

        Single support: stance ankle + zmp_goal_offset. Double support: a smoothstep (C1, zero rate
        at both ends) from the previous goal to the next: from the initial midpoint of the ankles
        to the first stance goal, between stance goals, and from the last stance goal to the final
        midpoint of the ankles, where it stays.
        """
        if isinstance(t, np.ndarray):
            i = self._indices(t)
            s = (t - self._starts_np[i]) / self._durations_np[i]
            z0, z1 = self._zmp_from_np[i], self._zmp_to_np[i]
            return z0 + (z1 - z0) * _smoothstep(s)
        i = self._index(t)
        z0, z1 = self._zmp_ends[i]
        if z0 == z1:
            return z0
        phase = self.phases[i]
        return z0 + (z1 - z0) * float(_smoothstep((t - phase.t_start) / phase.duration))

    def zmp_breakpoints(self) -> tuple[np.ndarray, np.ndarray]:
        """(times, desired ZMP) at every phase boundary; the reference is flat at each of them."""
        times = np.append(self._starts_np, self.end_time)
        values = np.append(self._zmp_from_np, self._zmp_to_np[-1])
        return times, values


def _quintic(s: float) -> tuple[float, float, float]:
    """10 s^3 - 15 s^4 + 6 s^5 and its first two derivatives in s: 0 -> 1, flat at both ends."""
    s = min(max(s, 0.0), 1.0)
    s2 = s * s
    return (
        s2 * s * (10.0 + s * (-15.0 + 6.0 * s)),
        30.0 * s2 * (1.0 - s) ** 2,
        60.0 * s * (1.0 - s) * (1.0 - 2.0 * s),
    )
