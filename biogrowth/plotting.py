"""Plots of a run. Every function draws on the ``ax`` (or ``fig``) it is given, or on a new
figure, and returns the :class:`~matplotlib.figure.Figure`; saving is the caller's
``fig.savefig(...)``. Nothing here changes the matplotlib backend (only the command line picks a
non-interactive one), so plots show inline in a notebook and in a window from a script.

Axes are labelled with each quantity's description and unit from
:data:`biogrowth.history.QUANTITIES`, so any recorded quantity plots the same way.
"""
from __future__ import annotations

import numpy as np

from .history import QUANTITIES

#: how the loading phases before growth are shaded (MODEL.md §5, §7: M_h is frozen at t_h, g = 1 before onset)
PHASE_COLORS = ("#dbe9f6", "#fde2cf")


def label(name: str) -> str:
    """``description (unit)`` of a recorded quantity, for an axis."""
    if name.startswith("thickness:"):
        return f"thickness of {name[10:]} (mm)"
    unit, description = QUANTITIES.get(name, ("", name))
    description = description.removesuffix(" at the nodes")
    return f"{description} ({unit})" if unit else description


def new_figure(fig=None, size=(6.4, 4.2)):
    """``fig`` sized ``size`` (inches) with a constrained layout, or a new pyplot figure so (shown
    by the user's backend: inline in a notebook, a window from a script)."""
    if fig is None:
        import matplotlib.pyplot as plt

        return plt.figure(figsize=size, layout="constrained")
    fig.set_size_inches(size)
    fig.set_layout_engine("constrained")
    return fig


def new_axes(ax=None, **figure):
    """``(fig, ax)``: the given Axes and its Figure, or a new pyplot figure with one Axes."""
    if ax is not None:
        return ax.figure, ax
    import matplotlib.pyplot as plt

    fig = plt.figure(**{"layout": "constrained", **figure})
    return fig, fig.add_subplot()


def mark_phases(ax, history):
    """Shade the loading before growth and mark the onset (times from the history's meta):
    ``[0, t_h]`` the ramp to the set point (normotensive), ``[t_h, t_onset]`` to the hypertensive
    pressure, a line at the onset of growth."""
    t_h, t_on = history.meta.get("homeostatic_time"), history.meta.get("onset_time")
    if t_h is None or t_on is None:
        return
    t, p = history.t, history["p_i"]

    def rises(a, b):
        inside = (t >= a) & (t <= b)
        return inside.sum() > 1 and p[inside][-1] > p[inside][0]

    spans = ((0.0, t_h, "normotensive ramp" if rises(0.0, t_h) else "to the set point"),
             (t_h, t_on, "hypertensive ramp" if rises(t_h, t_on) else "set point to onset"))
    for (a, b, text), color in zip(spans, PHASE_COLORS):
        if b > a:
            ax.axvspan(a, b, color=color, lw=0, zorder=0)
            ax.text(a, 0.97, f" {text}", transform=ax.get_xaxis_transform(), ha="left", va="top",
                    rotation=90, fontsize=7, color="0.35")
    ax.axvline(t_on, color="0.45", lw=0.8, ls="--", zorder=1)
    ax.text(t_on, 0.02, " onset", transform=ax.get_xaxis_transform(), fontsize=7, color="0.35")


def _legend(ax, **kw):
    """A legend only where it tells lines apart (never one entry)."""
    if len(ax.get_legend_handles_labels()[1]) > 1:
        ax.legend(**{"fontsize": 8, **kw})


def plot_time(history, names=("g_inner", "g_outer"), ax=None, phases=True):
    """Quantities against time: scalars (``thickness``, ``r_i``, ``p_i``, ``thickness:<layer>``...)
    and fields at the wall's faces (``<field>_inner``, ``<field>_outer``, e.g. ``g_inner``).
    The y label is the first quantity's; with ``phases`` the loading before growth is marked."""
    fig, ax = new_axes(ax)
    names = [names] if isinstance(names, str) else list(names)
    colors = {}                                   # one colour per quantity: its faces solid (R_i) and dashed (R_o)
    for name in names:
        values, base = _series(history, name)
        key = base if base != name else name
        color = colors.setdefault(key, f"C{len(colors)}")
        ax.plot(history.t, values, "--" if name.endswith("_outer") else "-", color=color, label=_line_label(name))
    ax.set(xlabel="time $t$ (-)", ylabel=label(_series(history, names[0])[1]))
    if phases:
        mark_phases(ax, history)
    _legend(ax)
    return fig


def _series(history, name):
    """The values of ``name`` over time and the recorded quantity they come from."""
    for face, k in (("_inner", 0), ("_outer", -1)):
        field = name.removesuffix(face)
        if name.endswith(face) and field in QUANTITIES and np.ndim(history[field]) == 2:
            return history[field][:, k], field
    return history[name], name


#: the growth factors of anisotropic growth, as a legend writes them (MODEL.md §11)
DIRECTION_SYMBOLS = {f"g_{a}": f"$g_{a}$" for a in "rtz"}


def _line_label(name):
    for face, where in (("_inner", "at $R_i$"), ("_outer", "at $R_o$")):
        if name.endswith(face):
            field = name.removesuffix(face)
            return f"{DIRECTION_SYMBOLS[field]} {where}" if field in DIRECTION_SYMBOLS else where
    if name.startswith("thickness:"):
        return name[10:]
    return "wall" if name == "thickness" else QUANTITIES.get(name, ("", name))[1]


def plot_profiles(history, name="sigma_tt", times=None, ax=None, colorbar=True):
    """A field against the referential radius ``R`` at ``times`` (default: the output times).

    Each layer is drawn as its own line (no line across an interface) over a band of its own;
    several times are told apart by a colour scale (with a colour bar), one time by a plain line.
    """
    import matplotlib as mpl

    fig, ax = new_axes(ax)
    times = _times(history, times)
    norm = mpl.colors.Normalize(min(times), max(times) if max(times) > min(times) else min(times) + 1)
    cmap = mpl.colormaps["viridis"]
    shade_layers(ax, history)
    for t in times:
        values = history.at(t, name)
        color = cmap(norm(t)) if len(times) > 1 else "C0"
        for s in history.slices:
            ax.plot(history.R[s], values[s], marker=".", ms=3, color=color)
    ax.set(xlabel="referential radius $R$ (mm)", ylabel=label(name))
    if len(times) > 1 and colorbar:
        fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="time $t$ (-)")
    elif len(times) == 1:
        ax.set_title(f"t = {times[0]:g}", fontsize=9)
    return fig


def shade_layers(ax, history):
    """Alternate light bands over the layers, each named at the top (nothing for a single layer)."""
    if len(history.layers) < 2:
        return
    for k, (layer, s) in enumerate(zip(history.layers, history.slices)):
        lo, hi = history.R[s.start], history.R[s.stop - 1]
        if k % 2:
            ax.axvspan(lo, hi, color="0.93", lw=0, zorder=0)
        ax.text((lo + hi) / 2, 0.98, layer, transform=ax.get_xaxis_transform(), ha="center", va="top",
                fontsize=7, color="0.35")


def _times(history, times):
    if times is None:
        times = history.meta.get("output_times") or [float(history.t[-1])]
    t = history.t
    return [float(x) for x in np.atleast_1d(times) if t[0] <= x <= t[-1]] or [float(t[-1])]


def growth_factors(history) -> list[str]:
    """The growth fields of a run: ``["g"]`` (isotropic), or the growing directions' ``g_a`` (MODEL.md §11)."""
    directions = history.meta.get("directions")
    return [f"g_{a}" for a in directions] if directions else ["g"]


def plot_history(history, fig=None, title=""):
    """The overview of a run on ``fig`` (a new figure if None): growth at the faces of the wall
    against time (each growing direction's ``g_a`` with anisotropic growth), the wall thickness (and
    each layer's), and the hoop stress through the wall at the output times. Loading phases are
    shaded, the onset is marked."""
    fig = new_figure(fig, (13, 3.8))
    ax = fig.subplots(1, 3)
    growth = growth_factors(history)
    plot_time(history, [f"{g}_{face}" for g in growth for face in ("inner", "outer")], ax=ax[0])
    ax[0].set_title("growth at the faces of the wall")
    if growth != ["g"]:
        ax[0].set_ylabel("growth factors $g_a$ (-)")
    names = ["thickness"] + (["thickness:" + n for n in history.layers] if len(history.layers) > 1 else [])
    plot_time(history, names, ax=ax[1])
    ax[1].set(title="wall thickness", ylabel="thickness (mm)")
    plot_profiles(history, "sigma_tt", ax=ax[2])
    ax[2].set_title("hoop stress through the wall")
    if title:
        fig.suptitle(title)
    return fig


# ---------------------------------------------------------------------------- residual stress (MODEL.md §12)
def _residual(source):
    from .residual import ResidualStress, residual_stress
    return source if isinstance(source, ResidualStress) else residual_stress(source)


def plot_residual_stress(source, ax=None, name=None):
    """The residual stresses of the unloaded, closed ring through the wall: hoop, radial and axial
    Cauchy stress (kPa) against the referential radius (mm). ``source`` is a :class:`State`, an ungrown
    :class:`Artery` (its opening angles) or a :class:`ResidualStress`; ``name`` prefixes the legend;
    returns the Figure."""
    fig, ax = new_axes(ax, figsize=(6, 4))
    ring = _residual(source).ring
    prefix = f"{name}: " if name else ""
    for name, style, symbol in (("sigma_tt", "-", r"\theta\theta"), ("sigma_rr", "--", "rr"), ("sigma_zz", ":", "zz")):
        ax.plot(ring.R, getattr(ring, name), style, label=f"{prefix}$\\sigma_{{{symbol}}}$")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set(xlabel="referential radius $R$ (mm)", ylabel="residual stress, unloaded ring (kPa)",
           title="residual stress through the wall")
    ax.legend(fontsize=8)
    return fig


def _annulus(r_in, r_out, angle, n=241):
    """Outline ``(x, y)`` of a wall between radii ``r_in``, ``r_out`` that subtends ``angle`` degrees,
    its gap (the cut) centred on the top; more than 360 degrees overlaps itself."""
    gap = 360.0 - angle
    phi = np.radians(np.linspace(90.0 + 0.5 * gap, 450.0 - 0.5 * gap, n))
    x = np.concatenate([r_out * np.cos(phi), r_in * np.cos(phi[::-1]), [r_out * np.cos(phi[0])]])
    y = np.concatenate([r_out * np.sin(phi), r_in * np.sin(phi[::-1]), [r_out * np.sin(phi[0])]])
    return x, y


def plot_opened_sector(source, ax=None):
    """The unloaded ring and, beside it, the sector it springs open into when cut once radially
    (MODEL.md §12), both drawn to scale (mm), layer interfaces as thin arcs. ``source`` as for
    :func:`plot_residual_stress`; returns the Figure."""
    fig, ax = new_axes(ax, figsize=(7, 4))
    res = _residual(source)
    ring, opened = res.ring, res.opened
    # the faces and the interfaces: where R repeats (the layers' shared nodes) or ends
    R = ring.R
    ends = [0] + [k for k in range(1, len(R)) if R[k] == R[k - 1]] + [len(R) - 1]
    shift_x = None
    overlap = " (its ends overlap)" if res.opening_angle < 0 else ""
    for wall, color, text in ((ring, "0.55", "closed ring,\nunloaded"),
                              (opened, "C3", f"cut: opening\nangle {res.opening_angle:.1f}°{overlap}")):
        x, y = _annulus(wall.r[0], wall.r[-1], float(wall.angle))
        if shift_x is None:
            dx, dy = 0.0, 0.0
            shift_x = 1.25 * wall.r[-1]
            bottom = y.min()
        else:                                  # beside the ring, bottoms aligned
            dx, dy = shift_x - x.min(), bottom - y.min()
        ax.fill(x + dx, y + dy, color=color, alpha=0.35, lw=0)
        ax.plot(x + dx, y + dy, color=color, lw=1.2)
        for k in ends[1:-1]:
            xi, yi = _annulus(wall.r[k], wall.r[k], float(wall.angle))
            ax.plot(xi[:241] + dx, yi[:241] + dy, color=color, lw=0.6)
        ax.text(0.5 * (x.min() + x.max()) + dx, 0.5 * (y.min() + y.max()) + dy, text, ha="center", va="center",
                fontsize=8)
    ax.set_aspect("equal")
    ax.margins(0.08)
    ax.set(xlabel="$x$ (mm)", ylabel="$y$ (mm)", title="the unloaded ring and its opened sector, to scale")
    return fig


def plot_opening_angle(histories, ax=None, phases=True, **line):
    """The opening angle of the cut state (degrees, MODEL.md §12) against time, for a :class:`History`
    or ``{label: History}``, the loading phases shaded (``phases``); ``line`` goes to ``ax.plot``;
    returns the Figure."""
    fig, ax = new_axes(ax, figsize=(6, 4))
    items = list(histories.items()) if isinstance(histories, dict) else [("", histories)]
    for text, h in items:
        ax.plot(h.t, h["opening_angle"], label=text or None, **line)
    if phases:
        mark_phases(ax, items[0][1])
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set(xlabel="time $t$ (-)", ylabel="opening angle $\\alpha$ (degrees)", title="opening angle of the cut wall")
    _legend(ax)
    return fig
