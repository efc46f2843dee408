"""How biogrowth's objects describe themselves: a one-line ``repr`` and, in a notebook, an HTML
table (``_repr_html_``) -- the numbers a reader looks for first, never the arrays."""
from __future__ import annotations

import html

import numpy as np

from .export import unit_of


def number(x) -> str:
    return f"{x:.6g}" if isinstance(x, (float, np.floating)) else str(x)


def key_numbers(state) -> dict:
    """The numbers that describe a state: time, pressure, radii, thickness, growth at the faces."""
    g, hoop = np.asarray(state["g"]), np.asarray(state["sigma_tt"])
    out = {"t": state["t"], "p_i": state["p_i"], "r_i": state["r_i"], "thickness": state["thickness"],
           "g_inner": g[0], "g_outer": g[-1], "hoop_inner": hoop[0], "hoop_outer": hoop[-1]}
    return {k: float(v) for k, v in out.items()}


def inline(values: dict) -> str:
    """``t=20 p_i=6.7 kPa ...``: values with their units, on one line."""
    def unit(k):
        u = unit_of(k)
        return f" {u}" if u and u != "-" else ""
    return " ".join(f"{k}={number(v)}{unit(k)}" for k, v in values.items())


def table(title: str, rows, header=None) -> str:
    """An HTML table: a caption, an optional header row, then ``rows`` of cells (escaped)."""
    def cells(row, tag):
        return "".join(f"<{tag} style='text-align:left'>{html.escape(number(c))}</{tag}>" for c in row)
    head = f"<tr>{cells(header, 'th')}</tr>" if header else ""
    body = "".join(f"<tr>{cells(r, 'td')}</tr>" for r in rows)
    return (f"<table><caption style='text-align:left'><b>{html.escape(title)}</b></caption>"
            f"{head}{body}</table>")


def quantity_rows(values: dict) -> list:
    """Rows ``name | value | unit`` of a table."""
    return [[k, number(v), unit_of(k) or ""] for k, v in values.items()]
