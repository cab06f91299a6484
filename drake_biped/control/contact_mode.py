"""Which soles the controller treats as supporting: the gait schedule, confirmed by the plant.

The schedule says when each foot should lift off and land; the plant's contact results say when
it did. The controller's contact model (eq. 34) holds every supporting sole still, so treating a
foot in the air as supporting (a late touchdown), or a foot on the ground as swinging (an early
one), makes the QP push on nothing or fight the ground. The rules:

- Scheduled single support, swing foot f: single support, unless f is measured on the ground
  (normal force above `contact_force`) in the last part of the swing (phase time past
  `early_fraction` of it): then double support, remembered for the rest of the phase (a bounce
  does not lift the foot again).
- Scheduled double support right after the swing of f: double support once f is measured on the
  ground; until then (a late touchdown) single support, the swing foot aiming slightly below the
  ground at its landing point, for at most `late_timeout`, after which the schedule wins.
- Lift-off and landing are made gentle by a cap on the normal force of the foot about to lift
  (falling to the minimum normal force over the last `unload_time` of double support) and of
  the foot that has just landed (rising from it over `load_time` after its confirmed
  touchdown, early, on time or late).
"""

import dataclasses
import math

import numba
import numpy as np

from drake_biped.control.compiled import _NJIT, array, kernel
from drake_biped.model_params import LEGS
from drake_biped.planning.gait import GaitSchedule, SupportPhase

BOTH = ("left", "right")
NO_CONFIRMED_STEP = -1
_LEFT, _RIGHT = LEGS  # the foot_wrench's order


@dataclasses.dataclass
class ContactSwitchConfig:
    contact_force: float = 20.0  # measured Fz above which a sole is on the ground [N]
    early_fraction: float = 0.7  # early touchdown counts after this fraction of the swing
    late_timeout: float = 0.3  # the longest the controller waits for a late touchdown [s]
    late_press_depth: float = 0.003  # a late swing foot aims this far below the ground [m]
    unload_time: float = 0.3  # the lifting foot's Fz cap falls over this end of DS [s]
    load_time: float = 0.1  # the landed foot's Fz cap rises over this time after touchdown [s]

    def __post_init__(self):
        for name in ("contact_force", "unload_time", "load_time"):
            if not getattr(self, name) > 0:
                raise ValueError(f"ContactSwitchConfig.{name} must be positive")
        if not 0 < self.early_fraction < 1:
            raise ValueError("ContactSwitchConfig.early_fraction must be in (0, 1)")
        if self.late_timeout < 0 or self.late_press_depth < 0:
            raise ValueError("ContactSwitchConfig.late_timeout and late_press_depth must be >= 0")


@dataclasses.dataclass(slots=True)  # not frozen: a frozen dataclass's __init__ costs per tick
class ContactDecision:
    stance: tuple[str, ...]  # the soles the QP holds still
    swing: str | None  # the foot whose sole is tracked, if any
    late: bool  # True while waiting for a late touchdown
    confirmed_step: int  # the index of the last single-support phase whose landing is confirmed
    touchdown_time: float  # when that landing was confirmed [s] (the load ramp starts there)
    fz_max: dict[str, float]  # per supporting sole, the normal force cap [N] (inf: none)


def on_ground(foot_wrench: np.ndarray | None, config: ContactSwitchConfig):
    """Per foot, whether its measured normal force says it is on the ground; None without a
    measurement (`foot_wrench`: [Fx, Fz, My] of each leg in LEGS order, FootWrenchSensor's)."""
    if foot_wrench is None:
        return None
    _, fz_left, _, _, fz_right, _ = foot_wrench.tolist()  # Python floats: cheaper
    threshold = config.contact_force
    return {_LEFT: fz_left > threshold, _RIGHT: fz_right > threshold}


def _ramp(fraction: float, low: float, high: float) -> float:
    return low + (high - low) * min(max(fraction, 0.0), 1.0)


def decide(
    schedule: GaitSchedule,
    t: float,
    on_ground: dict[str, bool] | None,
    confirmed_step: int,
    touchdown_time: float,
    config: ContactSwitchConfig,
    weight: float,
    min_normal_force: float,
) -> ContactDecision:
    """The contact decision at time t (see the module docstring).

    Args:
        schedule: the walk.
        t: the time [s].
        on_ground: per foot, whether the plant measures it on the ground; None trusts the
            schedule alone.
        confirmed_step, touchdown_time: the previous decision's (state kept by the caller).
        config: the switching thresholds.
        weight: the robot's weight [N] (the cap's upper end).
        min_normal_force: the QP's minimum normal force [N] (the cap's lower end).
    """
    phase = schedule.phase(t)
    if phase.kind == "single":
        f = phase.swing
        progress = (t - phase.t_start) / phase.duration
        if confirmed_step != phase.index:
            if not (on_ground is not None and on_ground[f] and progress > config.early_fraction):
                return ContactDecision(phase.stance, f, False, confirmed_step, touchdown_time, {})
            confirmed_step, touchdown_time = phase.index, t  # an early touchdown, seen now
        fz_max = dict.fromkeys(BOTH, math.inf)
        fz_max[f] = _ramp((t - touchdown_time) / config.load_time, min_normal_force, weight)
        return ContactDecision(BOTH, None, False, confirmed_step, touchdown_time, fz_max)

    fz_max = dict.fromkeys(BOTH, math.inf)

    previous = schedule.phases[phase.index - 1] if phase.index > 0 else None
    if previous is not None and previous.kind == "single":
        f = previous.swing
        if confirmed_step != previous.index:
            waiting = on_ground is not None and not on_ground[f]
            if waiting and t - phase.t_start < config.late_timeout:
                return ContactDecision(previous.stance, f, True, confirmed_step, touchdown_time, {})
            # Landed now (on time or late), or no measurement / the wait timed out.
            confirmed_step = previous.index
            touchdown_time = t if on_ground is not None else phase.t_start
        # The foot that has just landed takes load gradually from its touchdown.
        fz_max[f] = _ramp((t - touchdown_time) / config.load_time, min_normal_force, weight)
    following = schedule.phases[phase.index + 1] if phase.index + 1 < len(schedule.phases) else None
    if following is not None and following.kind == "single":
        cap = _ramp((phase.t_end - t) / config.unload_time, min_normal_force, weight)
        fz_max[following.swing] = min(fz_max[following.swing], cap)
    return ContactDecision(BOTH, None, False, confirmed_step, touchdown_time, fz_max)


def swing_target(
    schedule: GaitSchedule, t: float, decision: ContactDecision, config: ContactSwitchConfig
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p, v, a) of the swing sole [x, z, pitch]: the schedule's, or, while late, its landing
    pose pressed `late_press_depth` into the ground at rest."""
    if not decision.late:
        return schedule.swing_reference(t)
    phase: SupportPhase = schedule.phases[schedule.phase(t).index - 1]
    p = np.array([phase.landing_x, -config.late_press_depth, 0.0])
    return p, np.zeros(3), np.zeros(3)


# ---- compiled: `decide` and `swing_target` in one call a tick ------------------------------
# Columns of a schedule's phase table (`phase_table`) and entries of the kernel's parameters
# (`CompiledContact`) and of its output.
T_START, T_END, SINGLE, SWING, LIFTOFF_X, LANDING_X = range(6)
(CONTACT_FORCE, EARLY, LATE_TIMEOUT, PRESS, UNLOAD, LOAD, WEIGHT, F_MIN, HEIGHT) = range(9)
TWO, THREE, NUM_PARAMS = 9, 10, 11  # exponents, read at run time (`_swing_reference`)
OUT_STANCE, OUT_SWING, OUT_LATE, OUT_CONFIRMED, OUT_TOUCHDOWN, OUT_CAPPED = range(6)
OUT_CAPS, OUT_TARGET, OUT_SIZE = 6, 8, 17  # caps [left, right]; target p, v, a [x, z, pitch]
STANCES = (BOTH, (_LEFT,), (_RIGHT,))  # OUT_STANCE's codes: 1 + the supporting leg's index


def walk_parameters(
    config: ContactSwitchConfig, weight: float, min_normal_force: float, stride_height: float
) -> np.ndarray:
    """`walk_contact`'s parameters (the columns CONTACT_FORCE ... THREE)."""
    c = config
    return np.array([
        c.contact_force, c.early_fraction, c.late_timeout, c.late_press_depth, c.unload_time,
        c.load_time, weight, min_normal_force, stride_height, 2.0, 3.0,
    ])  # fmt: skip


def phase_table(schedule: GaitSchedule) -> np.ndarray:
    """The schedule's phases as rows [t_start, t_end, single, swing leg's index in LEGS (-1:
    none), lift-off x, landing x] for `walk_contact`."""
    rows = [
        [p.t_start, p.t_end, p.kind == "single", LEGS.index(p.swing) if p.swing else -1,
         p.liftoff_x if p.swing else 0.0, p.landing_x if p.swing else 0.0]
        for p in schedule.phases
    ]  # fmt: skip
    return np.array(rows, dtype=float)


_ramp_compiled = _NJIT(_ramp)
_F8, _B, _I8, _C1 = numba.float64, numba.boolean, numba.int64, array(1)


@kernel((_F8, _C1, _B, _I8, _F8, array(2), _C1, _C1))
def walk_contact(t, wrench, measured, confirmed_step, touchdown_time, phases, params, out):
    """`decide` and `swing_target` at time t into `out` (OUT_*: the stance's code in STANCES,
    the swing leg's index or -1, late, the confirmed step and its touchdown time, whether the
    caps apply (else none, `decide`'s empty fz_max), the caps [left, right], and with a swing
    leg its target p, v, a), the operations theirs and GaitSchedule.swing_reference's, in
    their order. `measured`: whether `wrench` ([Fx, Fz, My] per leg) is a measurement."""
    n = phases.shape[0]
    lo, hi = 0, n  # bisect.bisect_right of the phases' starts (GaitSchedule._index)
    while lo < hi:
        mid = (lo + hi) // 2
        if t < phases[mid, T_START]:
            hi = mid
        else:
            lo = mid + 1
    i = max(lo - 1, 0)
    out[OUT_CAPS], out[OUT_CAPS + 1] = np.inf, np.inf
    out[OUT_TARGET:] = 0.0
    f_min, weight = params[F_MIN], params[WEIGHT]
    t0, t1 = phases[i, T_START], phases[i, T_END]
    if phases[i, SINGLE] > 0.0:
        f = int(phases[i, SWING])
        progress = (t - t0) / (t1 - t0)
        if confirmed_step != i:
            down = measured and wrench[3 * f + 1] > params[CONTACT_FORCE]
            if not (down and progress > params[EARLY]):
                _swinging(out, 2 - f, f, False, confirmed_step, touchdown_time)
                _swing_reference(t, phases[i], params, out[OUT_TARGET:])
                return
            confirmed_step, touchdown_time = i, t  # an early touchdown, seen now
        out[OUT_CAPS + f] = _ramp_compiled((t - touchdown_time) / params[LOAD], f_min, weight)
        _supported(out, confirmed_step, touchdown_time)
        return
    if i > 0 and phases[i - 1, SINGLE] > 0.0:
        f = int(phases[i - 1, SWING])
        if confirmed_step != i - 1:
            waiting = measured and not wrench[3 * f + 1] > params[CONTACT_FORCE]
            if waiting and t - t0 < params[LATE_TIMEOUT]:
                _swinging(out, 2 - f, f, True, confirmed_step, touchdown_time)
                out[OUT_TARGET] = phases[i - 1, LANDING_X]  # pressed in, at rest
                out[OUT_TARGET + 1] = -params[PRESS]
                return
            confirmed_step = i - 1
            touchdown_time = t if measured else t0
        out[OUT_CAPS + f] = _ramp_compiled((t - touchdown_time) / params[LOAD], f_min, weight)
    if i + 1 < n and phases[i + 1, SINGLE] > 0.0:
        cap = _ramp_compiled((t1 - t) / params[UNLOAD], f_min, weight)
        f = int(phases[i + 1, SWING])
        out[OUT_CAPS + f] = min(out[OUT_CAPS + f], cap)
    _supported(out, confirmed_step, touchdown_time)


@_NJIT
def _swinging(out, stance, swing, late, confirmed_step, touchdown_time):
    out[OUT_STANCE], out[OUT_SWING], out[OUT_LATE] = stance, swing, 1.0 if late else 0.0
    out[OUT_CONFIRMED], out[OUT_TOUCHDOWN], out[OUT_CAPPED] = confirmed_step, touchdown_time, 0.0


@_NJIT
def _supported(out, confirmed_step, touchdown_time):
    out[OUT_STANCE], out[OUT_SWING], out[OUT_LATE] = 0.0, -1.0, 0.0
    out[OUT_CONFIRMED], out[OUT_TOUCHDOWN], out[OUT_CAPPED] = confirmed_step, touchdown_time, 1.0


@_NJIT
def _swing_reference(t, phase, params, target):
    """GaitSchedule.swing_reference (and gait._quintic) into target [p, v, a]. Its powers
    x ** 2 and x ** 3 are libm's pow, as Python's: the exponents come from `params`, since
    LLVM turns pow(x, 2.0) with a constant 2.0 into x * x, at times an ulp off pow's."""
    h, two, three = params[HEIGHT], params[TWO], params[THREE]
    duration = phase[T_END] - phase[T_START]
    s = min(max((t - phase[T_START]) / duration, 0.0), 1.0)
    dx = phase[LANDING_X] - phase[LIFTOFF_X]
    s = min(max(s, 0.0), 1.0)  # _quintic's
    s2 = s * s
    bx = s2 * s * (10.0 + s * (-15.0 + 6.0 * s))
    dbx = 30.0 * s2 * math.pow(1.0 - s, two)
    ddbx = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
    q = s * (1.0 - s)
    target[0] = phase[LIFTOFF_X] + dx * bx
    target[1] = 64.0 * h * math.pow(q, three)
    target[3] = dx * dbx / duration
    target[4] = 192.0 * h * q * q * (1.0 - 2.0 * s) / duration
    target[6] = dx * ddbx / math.pow(duration, two)
    target[7] = 384.0 * h * q * (math.pow(1.0 - 2.0 * s, two) - q) / math.pow(duration, two)
