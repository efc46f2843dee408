"""Plots of a run (matplotlib is imported only here, lazily)."""
from __future__ import annotations


def plot_history(history, path, title=""):
    """Three panels: g at the inner/outer wall vs t, thickness vs t, hoop stress vs R at the outputs."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    t = history.t
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8), constrained_layout=True)
    ax[0].plot(t, history["g"][:, 0], label="$R = R_i$")
    ax[0].plot(t, history["g"][:, -1], "--", label="$R = R_o$")
    ax[0].set(xlabel="time $t$ (-)", ylabel="growth factor $g$ (-)", title="growth")
    ax[0].legend()
    ax[1].plot(t, history["thickness"], label="wall")
    if len(history.layers) > 1:
        for name in history.layers:
            ax[1].plot(t, history["thickness:" + name], ":", label=name)
    ax[1].set(xlabel="time $t$ (-)", ylabel=r"thickness $\Delta r$ (mm)", title="wall thickness")
    ax[1].legend()
    times = history.meta.get("output_times") or [t[-1]]
    for tk in times:
        k = int(np.flatnonzero(t == tk)[-1]) if np.any(t == tk) else len(t) - 1
        ax[2].plot(history.R, history["sigma_tt"][k], marker=".", label=f"t = {tk:g}")
    ax[2].set(xlabel="referential radius $R$ (mm)", ylabel=r"hoop stress $\sigma_{\theta\theta}$ (kPa)",
              title="hoop stress")
    ax[2].legend()
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------------------- residual stress (MODEL.md §12)
def _figure_and_axes(ax, **kwargs):
    """``ax`` and its figure, or a new figure with one axes (the backend is left as it is)."""
    if ax is not None:
        return ax.figure, ax
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(constrained_layout=True, **kwargs)
    return fig, ax


def _residual(source):
    from .residual import ResidualStress, residual_stress
    return source if isinstance(source, ResidualStress) else residual_stress(source)


def plot_residual_stress(source, ax=None, label=None):
    """The residual stresses of the unloaded, closed ring through the wall: hoop, radial and axial
    Cauchy stress (kPa) against the referential radius (mm). ``source`` is a :class:`State`, an ungrown
    :class:`Artery` (its opening angles) or a :class:`ResidualStress`; returns the Figure."""
    fig, ax = _figure_and_axes(ax, figsize=(6, 4))
    ring = _residual(source).ring
    prefix = f"{label}: " if label else ""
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
    import numpy as np
    gap = 360.0 - angle
    phi = np.radians(np.linspace(90.0 + 0.5 * gap, 450.0 - 0.5 * gap, n))
    x = np.concatenate([r_out * np.cos(phi), r_in * np.cos(phi[::-1]), [r_out * np.cos(phi[0])]])
    y = np.concatenate([r_out * np.sin(phi), r_in * np.sin(phi[::-1]), [r_out * np.sin(phi[0])]])
    return x, y


def plot_opened_sector(source, ax=None):
    """The unloaded ring and, beside it, the sector it springs open into when cut once radially
    (MODEL.md §12), both drawn to scale (mm), layer interfaces as thin arcs. ``source`` as for
    :func:`plot_residual_stress`; returns the Figure."""
    fig, ax = _figure_and_axes(ax, figsize=(7, 4))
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


def plot_opening_angle(histories, ax=None):
    """The opening angle of the cut state (degrees, MODEL.md §12) against time, for a :class:`History`
    or ``{label: History}``; returns the Figure."""
    fig, ax = _figure_and_axes(ax, figsize=(6, 4))
    items = histories.items() if isinstance(histories, dict) else [("", histories)]
    for label, h in items:
        ax.plot(h.t, h["opening_angle"], label=label or None)
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set(xlabel="time $t$ (-)", ylabel="opening angle $\\alpha$ (degrees)", title="opening angle of the cut wall")
    if any(label for label, _ in items):
        ax.legend(fontsize=8)
    return fig
