"""A stability map over two parameters: branches of grown steady states, one per row (MODEL.md §13).

:func:`stability_map` follows the steady states of a scene in one parameter (the columns, by
:func:`~biogrowth.studies.continuation.continuation`) for each value of another (the rows), up to
the first fold: where the stable steady states end (past it the wall runs away), or where the
wall reaches an elastic limit point, or the end of the range. Along each branch it keeps the
growth time scale of the stable states; :meth:`StabilityMap.plot` draws it as a colour map with
the fold line and the elastic limits marked.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .continuation import UNITS, continuation
from .parameters import apply_parameters, base_dict


@dataclass
class StabilityMap:
    """``branches[k]``: the :class:`~biogrowth.studies.continuation.Branch` in ``column`` at ``row = values[k]``."""

    row: str
    values: list
    column: str
    span: tuple
    branches: list

    @property
    def folds(self) -> list:
        """``(row value, column value)`` of every row's fold (None where the row has none)."""
        return [(v, b.folds[0]["parameter"] if b.folds else None) for v, b in zip(self.values, self.branches)]

    def limits(self) -> list:
        """``(row value, last column value, why)`` where each row's stable branch ends."""
        out = []
        for v, b in zip(self.values, self.branches):
            why = "fold" if b.folds else "elastic limit" if "elastic limit" in b.status else \
                "end" if b.status.startswith("reached") else "stopped"
            stable = [p["parameter"] for p in b.points if p["stable"]]
            out.append((v, b.folds[0]["parameter"] if b.folds else (stable[-1] if stable else None), why))
        return out

    def plot(self, ax=None, log_rows=True):
        """The growth time scale ``tau`` of the stable steady states (colour, log scale) over the two
        parameters; folds (x) and elastic limits (triangles) where the stable states end; returns the Figure."""
        from matplotlib.colors import LogNorm

        from ..plotting import new_axes

        fig, ax = new_axes(ax, figsize=(7, 4.6))
        values = np.asarray(self.values, dtype=float)
        coords = np.log(values) if log_rows else values      # cell edges halfway between the rows
        mid = 0.5 * (coords[1:] + coords[:-1])
        half = 0.5 * (np.diff(coords)[[0, -1]] if len(coords) > 1 else np.ones(2))
        rows = np.concatenate([[coords[0] - half[0]], mid, [coords[-1] + half[1]]])
        rows = np.exp(rows) if log_rows else rows
        x = np.linspace(min(self.span), max(self.span), 201)
        tau = np.full((len(values), len(x)), np.nan)
        for k, b in enumerate(self.branches):
            stable = [(p["parameter"], p["time_scale"]) for p in b.points if p["stable"] and p["time_scale"]]
            if len(stable) < 2:
                continue
            px, pt = np.array(stable).T
            order = np.argsort(px)
            inside = (x >= px.min()) & (x <= px.max())
            tau[k, inside] = np.exp(np.interp(x[inside], px[order], np.log(pt[order])))
        mesh = ax.pcolormesh(np.concatenate([x - 0.5 * (x[1] - x[0]), [x[-1] + 0.5 * (x[1] - x[0])]]), rows,
                             np.ma.masked_invalid(tau), norm=LogNorm(), cmap="viridis", shading="flat")
        fig.colorbar(mesh, ax=ax, label=r"growth time scale $\tau$ (time units)")
        for v, end, why in self.limits():
            if end is None or why == "end":
                continue
            ax.plot(end, v, "x" if why == "fold" else "^", color="w" if why == "fold" else "C1", ms=9, mew=2.2)
        folds = [(v, f) for v, f in self.folds if f is not None]
        if len(folds) > 1:
            ax.plot([f for _, f in folds], [v for v, _ in folds], "w--", lw=1.2, label="fold: the stable states end")
        ax.plot([], [], "^", color="C1", label="elastic limit point")
        ax.set_facecolor("0.85")
        if log_rows:
            ax.set_yscale("log")
        ax.set(xlabel=f"{self.column} ({UNITS.get(self.column, 'scene units')})",
               ylabel=f"{self.row} ({UNITS.get(self.row, 'scene units')})",
               title="stable grown states (colour); grey: none (the wall runs away or snaps)")
        ax.legend(fontsize=8, loc="lower left")
        return fig


def stability_map(scene, row, values, column, column_range, *, fixed=None, max_step=0.05, nodes_per_layer=None,
                  progress=False) -> StabilityMap:
    """Follow the steady states of ``scene`` in ``column`` over ``column_range`` for each ``row`` value, up
    to the first fold (:func:`continuation`); ``fixed``: further parameter values set in every run."""
    base = apply_parameters(base_dict(scene), dict(fixed or {}))
    branches = [continuation(apply_parameters(base, {row: v}), column, column_range, max_step=max_step,
                             max_folds=1, nodes_per_layer=nodes_per_layer, progress=progress) for v in values]
    return StabilityMap(row, list(values), column, tuple(column_range), branches)
