"""The bench's tick table as a figure (apps/bench.py --ticks): where each controller's tick
goes, against issue 12's targets, and the plant step's share of the loop.

Left: per controller and backend, the closed-loop medians of the tick's pieces stacked
(evaluate, assemble, update, solve, bookkeeping: bench/tick.TickProfiler; their sum is near,
not equal to, the tick's median), the tick's median and p99 marked (a p99 past the axis
written beside it), and the row's target (`tick_target_us`). Right: per row, the loop's time
per 1 ms plant step: the tick's median, the bare plant's step of the same run, and the rest of
the loop beyond it (sensors, planner, loggers, the plant's slower step in the loop), against
3x real time's budget (333 us a step).
"""

from __future__ import annotations

from pathlib import Path

from drake_biped.analysis.figures import plt, save_figure  # (Agg, the records' style)
from drake_biped.bench.tick import PIECES

PIECE_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:gray")
REAL_TIME_TARGET = 3.0  # issue 12: the ZMP walk at least 3x real time
TICK_AXIS_US = 700.0  # the tick panel's extent: every median fits, OSQP's p99s do not


def tick_target_us(controller: str, backend: str) -> float | None:
    """Issue 12's closed-loop tick target [us] for a bench row, or None (OSQP, and Clarabel
    outside the CLF-QP): the fastest backend's (DAQP) CLF-QP 150, unified QP 300,
    human-inspired and CLF-K-QP 200; Clarabel's CLF-QP 300."""
    clf_qp = controller.startswith("CLF-QP")
    if backend == "clarabel":
        return 300.0 if clf_qp else None
    if backend != "daqp":
        return None
    if clf_qp:
        return 150.0
    return 300.0 if controller.startswith("unified") else 200.0


def plot_ticks(rows: list[dict], path: Path, title: str = "") -> None:
    """The figure of `rows` (bench_ticks' rows) written to `path` (its folder made)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    labels = [f"{r['controller']} ({r['backend']})" for r in rows]
    y = list(range(len(rows)))[::-1]  # the table's order, top to bottom
    fig, (ticks, loop) = plt.subplots(
        1, 2, figsize=(13, 0.42 * len(rows) + 2.4), sharey=True, width_ratios=(3, 2)
    )
    left = [0.0] * len(rows)
    for piece, color in zip((*PIECES, "bookkeeping"), PIECE_COLORS, strict=True):
        widths = [r[f"closed_{piece}_us"] for r in rows]
        ticks.barh(y, widths, left=left, color=color, height=0.7, label=piece)
        left = [a + b for a, b in zip(left, widths, strict=True)]
    ticks.plot([r["closed_tick_median_us"] for r in rows], y, "k|", ms=14, label="tick median")
    p99 = [r["closed_tick_p99_us"] for r in rows]
    ticks.plot([min(p, TICK_AXIS_US) for p in p99], y, "k.", ms=5, label="tick p99")
    for k, p in zip(y, p99, strict=True):
        if p > TICK_AXIS_US:
            ticks.text(TICK_AXIS_US * 0.99, k + 0.2, f"p99 {p:.0f} ->", ha="right", fontsize=7)
    for k, r in zip(y, rows, strict=True):
        target = tick_target_us(r["controller"], r["backend"])
        if target is not None:
            ticks.plot([target, target], [k - 0.45, k + 0.45], color="crimson", lw=2)
    ticks.plot([], [], color="crimson", lw=2, label="issue 12's target")
    ticks.set_xlim(0, TICK_AXIS_US)
    ticks.set_xlabel("closed loop, medians [us]")
    ticks.set_yticks(y, labels)
    ticks.grid(True, axis="x", alpha=0.3)
    ticks.legend(loc="upper center", bbox_to_anchor=(0.5, -0.06), fontsize=7, ncol=5)
    ticks.set_title("the tick and its pieces")

    tick = [r["closed_tick_median_us"] for r in rows]
    plant = [r["closed_plant_step_us"] for r in rows]
    beyond = [r["closed_rest_of_loop_us"] - p for r, p in zip(rows, plant, strict=True)]
    loop.barh(y, tick, color="tab:purple", height=0.7, label="tick (median)")
    loop.barh(y, plant, left=tick, color="tab:cyan", height=0.7, label="the plant's step, bare")
    start = [a + b for a, b in zip(tick, plant, strict=True)]
    loop.barh(y, beyond, left=start, color="tab:olive", height=0.7, label="the rest of the loop")
    budget = 1000.0 / REAL_TIME_TARGET
    loop.axvline(budget, color="crimson", lw=2, label=f"{REAL_TIME_TARGET:g}x real time")
    for k, r, a, b in zip(y, rows, start, beyond, strict=True):
        loop.text(a + b + 8, k, f"{r['closed_real_time_factor']:.2f}x", va="center", fontsize=7)
    loop.set_xlabel("per 1 ms plant step [us] (the real-time factor beside)")
    loop.grid(True, axis="x", alpha=0.3)
    loop.legend(loc="upper center", bbox_to_anchor=(0.5, -0.06), fontsize=7, ncol=2)
    loop.set_title("the loop")
    if title:
        fig.suptitle(title, fontsize=9)
    save_figure(fig, path)
