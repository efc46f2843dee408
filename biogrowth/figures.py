"""The paper's Figures 1-7 regenerated from the built-in scenes (``biogrowth figures``)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

SINGLE = {"anisotropic, $\\kappa_g$ = 100 kPa": "media-hgo-kg0.1",
          "anisotropic, $\\kappa_g$ = 1 kPa": "media-hgo-kg0.001",
          "isotropic, $\\kappa_g$ = 100 kPa": "media-neohookean-kg0.1",
          "isotropic, $\\kappa_g$ = 1 kPa": "media-neohookean-kg0.001"}
LITERAL = {"MPa reading, $\\kappa_g$ = 100 kPa": "media-hgo-kg0.1",
           "MPa reading, $\\kappa_g$ = 1 kPa": "media-hgo-kg0.001",
           "literal, $\\kappa_g$ = 0.1 kPa, K = 0.03": "media-hgo-kg0.1-literal",
           "literal, $\\kappa_g$ = 0.001 kPa, K = 0.03": "media-hgo-kg0.001-literal"}
FIG4 = {"fibre angle": {"0°": "fig4-angle0", "29°": "media-hgo-kg0.001", "60°": "fig4-angle60"},
        "$k_2$": {"0.0084": "fig4-k2-0.0084", "0.084": "fig4-k2-0.084", "0.84": "media-hgo-kg0.001"},
        "$\\Delta p_0$": {"0.1 $p_0$": "fig4-dp0-0.1", "0.25 $p_0$": "media-hgo-kg0.001",
                          "0.5 $p_0$": "fig4-dp0-0.5"}}
FIG7 = {"no eigenstrain": "media-hgo-kg0.001", "$\\omega_1$ = 0.1": "fig7-omega1",
        "$\\omega_2$ = 0.1": "fig7-omega2", "$\\omega_2 = -1.9 + 1.54 R$": "fig7-omega2-linear",
        "$\\hat\\kappa_g$ = 0.1 kPa mm²": "fig7-gradient"}

T_LABEL = "time $t$ (-)"
G_LABEL = "growth factor $g$ (-)"


def _index(h, t):
    return int(np.flatnonzero(np.isclose(h.t, t, rtol=0, atol=1e-12))[-1])


def _g_vs_t(ax, h, label, color):
    ax.plot(h.t, h["g"][:, 0], color=color, label=f"{label}, $R_i$")
    ax.plot(h.t, h["g"][:, -1], "--", color=color, label=f"{label}, $R_o$")


def fig1(run, plt):
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for (label, name), c in zip(SINGLE.items(), plt.cm.tab10.colors):
        _g_vs_t(ax, run(name), label, c)
    ax.set(xlabel=T_LABEL, ylabel=G_LABEL, title="Fig. 1: growth at the inner and outer radii")
    ax.legend(fontsize=7, ncol=2)
    return fig


def fig1_literal(run, plt):
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for (label, name), c in zip(LITERAL.items(), plt.cm.tab10.colors):
        _g_vs_t(ax, run(name), label, c)
    ax.set(xlabel=T_LABEL, ylabel=G_LABEL,
           title="Fig. 1, anisotropic: the MPa reading of $\\kappa_g$, K against the literal kPa one")
    ax.legend(fontsize=7, ncol=2)
    return fig


def fig2(run, plt):
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for (label, name), c in zip(SINGLE.items(), plt.cm.tab10.colors):
        h = run(name)
        ax.plot(h.t, h["thickness"], color=c, label=label)
    for t, text in ((5, "normotensive"), (10, "hypertensive")):
        ax.axvline(t, color="0.7", lw=0.8)
        ax.text(t, ax.get_ylim()[1], f" {text}", va="top", fontsize=7, color="0.4")
    ax.set(xlabel=T_LABEL, ylabel="wall thickness $\\Delta r$ (mm)",
           title="Fig. 2: wall thickness: normotensive, hypertensive, growth")
    ax.legend(fontsize=8)
    return fig


def fig3(run, plt):
    fig, axes = plt.subplots(2, 2, figsize=(9, 7), constrained_layout=True, sharex=True)
    for ax, (label, name) in zip(axes.flat, SINGLE.items()):
        h = run(name)
        for t, state in ((5, "normotensive"), (10, "hypertensive"), (20, "grown")):
            ax.plot(h.R, h["sigma_tt"][_index(h, t)], marker=".", label=f"t = {t} ({state})")
        ax.set(title=label, ylabel="hoop stress $\\sigma_{\\theta\\theta}$ (kPa)")
        ax.legend(fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("referential radius $R$ (mm)")
    fig.suptitle("Fig. 3: hoop stress through the wall")
    return fig


def fig4(run, plt):
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.5), constrained_layout=True, sharey=True)
    for ax, (study, cases) in zip(axes, FIG4.items()):
        for (label, name), c in zip(cases.items(), plt.cm.tab10.colors):
            _g_vs_t(ax, run(name), label, c)
        ax.set(xlabel=T_LABEL, title=f"Fig. 4: {study}")
        ax.legend(fontsize=7)
    axes[0].set_ylabel(G_LABEL)
    return fig


def fig5(run, plt):
    h = run("fig5-kappa-step")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    _g_vs_t(axes[0], h, "g", "C0")
    axes[0].set(xlabel=T_LABEL, ylabel=G_LABEL)
    axes[1].plot(h.t, h["thickness"], color="C1")
    axes[1].set(xlabel=T_LABEL, ylabel="wall thickness $\\Delta r$ (mm)")
    for ax in axes:
        ax.axvline(20, color="0.6", lw=0.8)
    axes[0].legend(fontsize=8)
    fig.suptitle("Fig. 5: growth driven by the step of $\\kappa_g$ from 100 to 1 kPa at t = 20 (load fixed)")
    return fig


def fig6(run, plt):
    h = run("fig6-two-layers")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    k = _index(h, 20)
    for name, s, c in zip(h.layers, h.slices, ("C0", "C3")):
        axes[0].plot(h.R[s], h["g"][k, s], marker=".", color=c, label=name)
        axes[1].plot(h.t, h["thickness:" + name], color=c, label=name)
    axes[0].set(xlabel="referential radius $R$ (mm)", ylabel=G_LABEL, title="growth at t = 20")
    axes[1].set(xlabel=T_LABEL, ylabel="layer thickness $\\Delta r$ (mm)", title="layer thickness")
    for ax in axes:
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 6: a two-layer artery")
    return fig


def fig7(run, plt):
    fig, axes = plt.subplots(2, 1, figsize=(8, 8), constrained_layout=True)
    for (label, name), c in zip(FIG7.items(), plt.cm.tab10.colors):
        h = run(name)
        _g_vs_t(axes[0], h, label, c)
        axes[1].plot(h.R, h["g"][_index(h, 20)], marker=".", color=c, label=label)
    axes[0].set(xlabel=T_LABEL, ylabel=G_LABEL, title="growth in time")
    axes[1].set(xlabel="referential radius $R$ (mm)", ylabel=G_LABEL, title="growth at t = 20")
    axes[0].legend(fontsize=7, ncol=2)
    axes[1].legend(fontsize=7)
    fig.suptitle("Fig. 7: eigenstrains and the gradient term")
    return fig


def scenes_of(figure: str) -> list[str]:
    """The built-in scenes behind one figure."""
    return {"fig1": list(SINGLE.values()), "fig1-literal": list(LITERAL.values()),
            "fig2": list(SINGLE.values()), "fig3": list(SINGLE.values()),
            "fig4": sorted({n for cases in FIG4.values() for n in cases.values()}),
            "fig5": ["fig5-kappa-step"], "fig6": ["fig6-two-layers"], "fig7": list(FIG7.values())}[figure]


def _history(name):
    from .scene import execute
    return execute(name)[1]


FIGURES = {"fig1": fig1, "fig1-literal": fig1_literal, "fig2": fig2, "fig3": fig3, "fig4": fig4,
           "fig5": fig5, "fig6": fig6, "fig7": fig7}


def make_figures(out, names=None, progress=print, workers=None) -> list[Path]:
    """Run the scenes behind the figures (each once, on ``workers`` processes; default: the
    CPUs this process may use) and write ``out/<figure>.png``."""
    from concurrent.futures import ProcessPoolExecutor

    from .sweeps import usable_cpus

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    needed = sorted({s for key in (names or FIGURES) for s in scenes_of(key)})
    workers = workers or usable_cpus()
    progress(f"  running {len(needed)} scenes on {workers} process(es)")
    if workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            cache = dict(zip(needed, pool.map(_history, needed)))
    else:
        cache = {name: _history(name) for name in needed}

    def run(name):
        return cache[name]

    written = []
    for key in names or FIGURES:
        fig = FIGURES[key](run, plt)
        path = out / f"{key}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        progress(f"wrote {path}")
        written.append(path)
    return written
