"""Named blocks of a QP's columns (or rows): where each part of the decision vector lives.

A QP of the project is assembled from blocks that several problems share: the torques `u`, one
slack per CLF term (`delta` for the output CLF of eq. 33, `delta_k` for the angular-momentum CLF
of eq. 59 next), the MPC's ZMP coordinates `y` in the unified QP (eq. 37). `QpLayout` names them,
so code says `layout["delta"]` instead of `-1`, and a larger QP embeds a smaller one's blocks by
name (`indices_in`).
"""

from __future__ import annotations

import numpy as np


class QpLayout:
    """An ordered list of named blocks of consecutive indices.

    Args:
        blocks: (name, size) pairs in order; names unique, sizes >= 0.
    """

    def __init__(self, blocks: list[tuple[str, int]] | tuple[tuple[str, int], ...]):
        self._slices: dict[str, slice] = {}
        start = 0
        for name, size in blocks:
            if name in self._slices:
                raise ValueError(f"QpLayout: block {name!r} appears twice")
            if size < 0:
                raise ValueError(f"QpLayout: block {name!r} has negative size {size}")
            self._slices[name] = slice(start, start + size)
            start += size
        self.size = start

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._slices)

    def __contains__(self, name: str) -> bool:
        return name in self._slices

    def __getitem__(self, name: str) -> slice:
        """The indices of block `name`; raises KeyError naming the blocks there are."""
        try:
            return self._slices[name]
        except KeyError:
            blocks = ", ".join(self._slices)
            raise KeyError(f"no block {name!r} in this QP (blocks: {blocks})") from None

    def index(self, name: str) -> int:
        """The single index of a block of size one (a slack)."""
        s = self[name]
        if s.stop - s.start != 1:
            raise ValueError(f"block {name!r} has size {s.stop - s.start}, not 1")
        return s.start

    def size_of(self, name: str) -> int:
        s = self[name]
        return s.stop - s.start

    def indices_in(self, other: QpLayout) -> np.ndarray:
        """Where each of this layout's indices sits in `other`, which holds the same blocks
        (same names and sizes) among others: embeds a sub-QP's coefficients by name."""
        parts = []
        for name, s in self._slices.items():
            t = other[name]
            if t.stop - t.start != s.stop - s.start:
                raise ValueError(
                    f"block {name!r} has size {s.stop - s.start} here, {t.stop - t.start} there"
                )
            parts.append(np.arange(t.start, t.stop))
        return np.concatenate(parts) if parts else np.zeros(0, dtype=int)
