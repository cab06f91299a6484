"""A picture of a diagram's top level without Graphviz: subsystems on a circle, wires as arrows.

Each run saves Drake's Graphviz source (diagram.dot, and diagram.svg where the `dot` program is
installed); this PNG needs only matplotlib, so every run has a picture. Loggers are left out.
"""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch  # noqa: E402
from pydrake.systems.framework import Diagram  # noqa: E402


def _wires(diagram: Diagram) -> dict[tuple[str, str], list[str]]:
    """(source system, destination system) -> the port names wired between them."""
    wires = defaultdict(list)
    for (dest, dest_port), (src, src_port) in diagram.connection_map().items():
        src_name = src.GetOutputPort(src.get_output_port(src_port).get_name()).get_name()
        dest_name = dest.get_input_port(dest_port).get_name()
        label = src_name if src_name == dest_name else f"{src_name} -> {dest_name}"
        wires[(src.get_name(), dest.get_name())].append(label)
    return wires


def save_diagram_png(diagram: Diagram, path: Path) -> None:
    wires = {
        key: labels
        for key, labels in _wires(diagram).items()
        if not any(name.endswith("_logger") for name in key)
    }
    names = sorted({name for key in wires for name in key}, key=lambda n: (n != "plant", n))
    angle = {name: math.pi / 2 - 2 * math.pi * i / len(names) for i, name in enumerate(names)}
    xy = {name: (math.cos(a), math.sin(a)) for name, a in angle.items()}
    fig, ax = plt.subplots(figsize=(11, 9))
    for (src, dest), labels in wires.items():
        (x0, y0), (x1, y1) = xy[src], xy[dest]
        ax.add_patch(
            FancyArrowPatch(
                (x0, y0),
                (x1, y1),
                arrowstyle="-|>",
                mutation_scale=14,
                connectionstyle="arc3,rad=0.15",
                shrinkA=38,
                shrinkB=38,
                color="0.35",
            )
        )
        # Labels sit a little off the chord, on the arc's side.
        mx, my = 0.5 * (x0 + x1) + 0.08 * (y1 - y0), 0.5 * (y0 + y1) - 0.08 * (x1 - x0)
        ax.text(mx, my, "\n".join(labels), fontsize=6.5, ha="center", va="center", color="0.2")
    for name, (x, y) in xy.items():
        ax.text(
            x,
            y,
            name,
            ha="center",
            va="center",
            fontsize=10,
            bbox={"boxstyle": "round,pad=0.5", "fc": "#dde8f5", "ec": "#3a5f8a"},
        )
    ax.set_xlim(-1.4, 1.4)
    ax.set_ylim(-1.3, 1.3)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(f"{diagram.get_name()} (loggers not shown; full graph in diagram.dot)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
