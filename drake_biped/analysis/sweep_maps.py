"""The maps of a sweep's rows: survival over impulse x phase per controller and direction, the
largest survivable impulse per phase, all controllers' boundaries overlaid, a summary table.

Rows are binned on the sweep's own values (a grid's impulses and phases; random samples into
`bins` equal bins), so the same code draws a grid and random samples. The boundary at a phase
is the largest impulse below that phase's smallest impulse that fell (every smaller sampled
impulse survived); NaN where even the smallest one fell. Where none fell it is only a lower
bound (the largest impulse run there: the whole column, or, in a sweep stopped early, its small
impulses alone): drawn as hollow triangles, not joined into the boundary line, and left out of
the table's smallest boundary. Rows with an error are left out and counted.
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_biped.analysis.sweep import (  # noqa: E402
    Grid,
    Rho,
    Sweep,
    controller_of,
    own_settings,
    sweep_runs,
)

PHASE_LABELS = {
    False: "phase (fraction of the pushed step's single support)",
    True: "phase rho at the push [s] (time into the pushed step, eq. 50)",
}


def _axis(samples, values: np.ndarray, grid_values, bins: int) -> np.ndarray:
    """Bin centres: the grid's values that have rows (a sweep stopped early, coarse to fine,
    draws its coarse grid with cells of the coarse grid's size), or equal bins over the
    sampled range."""
    if isinstance(samples, Grid):
        return np.array(sorted(set(float(v) for v in grid_values) & set(values.tolist())))
    lo, hi = float(values.min()), float(values.max())
    edges = np.linspace(lo, hi, bins + 1)
    return 0.5 * (edges[:-1] + edges[1:])


def survival_grid(samples, rows: list[dict], bins: int = 8):
    """(impulses, phases, survival fraction [impulse, phase] (NaN: no run), runs [i, p]) of one
    controller's rows on its samples (a Grid or RandomSamples)."""
    imp = np.array([float(r["impulse"]) for r in rows])
    ph = np.array([float(r["phase"]) for r in rows])
    ok = np.array([float(r["survived"]) for r in rows])
    s = samples
    impulses = _axis(s, imp, getattr(s, "impulses", ()), bins)
    phases = _axis(s, ph, getattr(s, "phases", ()), bins)
    i = np.abs(imp[:, None] - impulses[None, :]).argmin(axis=1)
    p = np.abs(ph[:, None] - phases[None, :]).argmin(axis=1)
    total = np.zeros((len(impulses), len(phases)))
    alive = np.zeros_like(total)
    np.add.at(total, (i, p), 1)
    np.add.at(alive, (i, p), ok)
    with np.errstate(invalid="ignore"):
        return impulses, phases, alive / np.where(total > 0, total, np.nan), total


def boundary(impulses: np.ndarray, survival: np.ndarray) -> np.ndarray:
    """Per phase: the largest impulse with every impulse up to it surviving (all runs)."""
    out = np.full(survival.shape[1], np.nan)
    for j in range(survival.shape[1]):
        for k, frac in enumerate(survival[:, j]):
            if np.isnan(frac):
                continue
            if frac < 1.0:
                break
            out[j] = impulses[k]
    return out


def bounded(survival: np.ndarray) -> np.ndarray:
    """Per phase: whether a run fell there (the boundary is bounded above by a fall; else the
    boundary is only a lower bound)."""
    return np.array([(column[~np.isnan(column)] < 1.0).any() for column in survival.T])


def _groups(rows: list[dict], torso_limit: float) -> dict:
    """Rows by (controller, direction); a run whose torso pitched beyond the sweep's limit is a
    fall (as SweepRunner judges it now: rows written before that rule are judged alike)."""
    groups = {}
    for r in rows:
        if r["error"]:
            continue
        if float(r.get("peak_torso_angle") or "nan") > torso_limit:
            r = r | {"survived": 0}
        groups.setdefault((r["controller"], r["direction"]), []).append(r)
    return groups


def save_maps(sweep: Sweep, rows: list[dict], out_dir: Path) -> str:
    """Writes map_<controller>_<direction>.png, boundaries.png and summary.md; returns the
    table. The area survived is the integral of the survived fraction over the sampled
    impulse x phase cells [N s x phase]."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    keys = {spec.key for spec in sweep_runs(sweep)}
    rows = [r for r in rows if r["key"] in keys]  # a rows file of an older grid keeps its rows
    groups = _groups(rows, sweep.fall_torso_angle)
    errors = sum(1 for r in rows if r["error"])
    chapter = sweep.chapter_push
    lines = [
        "| controller | direction | runs | survived | area survived [N s] | smallest boundary "
        "impulse | at phase |",
        "|---|---|---|---|---|---|---|",
    ]
    kinds = sorted({isinstance(c.phase, Rho) for c in sweep.controllers})
    fig_all, axes = plt.subplots(1, len(kinds), figsize=(6 * len(kinds), 4), squeeze=False)
    panels = dict(zip(kinds, axes[0], strict=True))  # one panel per phase kind
    for (controller, direction), group in sorted(groups.items()):
        c = controller_of(sweep, controller)
        by_rho = isinstance(c.phase, Rho)
        samples = own_settings(sweep, c)[0]
        impulses, phases, survival, total = survival_grid(samples, group)
        edge = boundary(impulses, survival)
        fell = bounded(survival)
        fig, ax = plt.subplots(figsize=(6, 4))
        i_edges, p_edges = _edges(impulses), _edges(phases)
        extent = [p_edges[0], p_edges[-1], i_edges[0], i_edges[-1]]
        image = ax.pcolormesh(p_edges, i_edges, survival, vmin=0, vmax=1, cmap="RdYlGn")
        fig.colorbar(image, ax=ax, label="survived (fraction of runs)")
        ax.plot(phases[fell], edge[fell], "k-o", label="largest survivable impulse")
        if not fell.all():
            ax.plot(phases[~fell], edge[~fell], "k^", mfc="none", label="no fall: at least")
        if c.mark_chapter_push:
            _mark_chapter(ax, chapter, extent)
        ax.set_xlabel(PHASE_LABELS[by_rho])
        ax.set_ylabel("push impulse [N s]")
        ax.set_title(f"{controller}, {direction} pushes ({int(total.sum())} runs)")
        ax.legend(loc="upper right", fontsize=8)
        fig.tight_layout()
        fig.savefig(out_dir / f"map_{controller}_{direction}.png", dpi=110)
        plt.close(fig)
        ax_all = panels[by_rho]
        n = len(ax_all.lines)  # offset styles: equal boundaries stay visible
        style = "-" if direction == "forward" else "--"
        ax_all.plot(  # the phases where a run fell (elsewhere only a lower bound is known)
            phases[fell],
            edge[fell],
            style,
            marker="os^v"[n % 4],
            ms=9 - 2 * (n % 4),
            lw=3 - 0.5 * (n % 4),
        )
        ax_all.lines[-1].set_label(f"{controller}, {direction}")
        ok = np.array([float(r["survived"]) for r in group])
        # area survived: each cell's survived fraction times its area (impulse x phase)
        cells = np.outer(np.diff(i_edges), np.diff(p_edges))
        area = float(np.nansum(survival * cells))
        if np.isnan(edge).all():
            smallest, where = f"< {impulses[0]:g} N s", "all"
        elif np.isnan(edge).any():
            j = int(np.argmax(np.isnan(edge)))
            smallest, where = f"< {impulses[0]:g} N s", f"{phases[j]:g}"
        elif fell.any():
            j = int(np.argmin(np.where(fell, edge, np.inf)))
            smallest, where = f"{edge[j]:g} N s", f"{phases[j]:g}"
        else:
            smallest, where = f"> {np.min(edge):g} N s (none fell)", "all"
        lines.append(
            f"| {controller} | {direction} | {len(group)} | {int(ok.sum())} | "
            f"{area:.2f} | {smallest} | {where} |"
        )
    for by_rho, ax_all in panels.items():
        if by_rho and any(c.mark_chapter_push for c in sweep.controllers):
            ax_all.plot(chapter.phase, chapter.impulse, "b*", ms=14, label="the chapter's push")
        ax_all.set_xlabel(PHASE_LABELS[by_rho])
        ax_all.set_ylabel("largest survivable impulse [N s]")
        kind = "human-inspired controllers" if by_rho else "ZMP walkers"
        ax_all.set_title(f"boundaries: {kind}")
        if ax_all.lines:
            ax_all.legend(fontsize=8)
    fig_all.tight_layout()
    fig_all.savefig(out_dir / "boundaries.png", dpi=110)
    plt.close(fig_all)
    if errors:
        lines.append(f"\n{errors} run(s) raised and are left out (their rows name the error).")
    table = "\n".join(lines) + "\n"
    (out_dir / "summary.md").write_text(table)
    return table


def _edges(centres: np.ndarray) -> np.ndarray:
    """Cell edges halfway between the centres (a grid need not be uniform), clipped at 0."""
    if len(centres) == 1:
        return np.array([centres[0] - 0.5, centres[0] + 0.5]).clip(min=0.0)
    mid = 0.5 * (centres[1:] + centres[:-1])
    first, last = 2 * centres[0] - mid[0], 2 * centres[-1] - mid[-1]
    return np.concatenate([[max(first, 0.0)], mid, [last]])


def _mark_chapter(ax, chapter, extent) -> None:
    """The chapter's push: a star inside the map, or an arrow at the top when above it."""
    if chapter.impulse <= extent[3]:
        ax.plot(chapter.phase, chapter.impulse, "b*", ms=14, label="the chapter's push")
    else:
        ax.annotate(
            f"chapter's push: {chapter.impulse:g} N s (above)",
            xy=(chapter.phase, extent[3]),
            xytext=(chapter.phase, extent[3] - 0.2 * (extent[3] - extent[2])),
            arrowprops={"arrowstyle": "->", "color": "b"},
            color="b",
            fontsize=8,
            ha="center",
        )
