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


# ---------------------------------------------------------------------------- residual stress (MODEL.md §12)
#: hypertension runs whose opening angle is followed (isotropic growth)
OPENING = {"HGO, $\\kappa_g$ = 100 kPa": "media-hgo-kg0.1", "HGO, $\\kappa_g$ = 1 kPa": "media-hgo-kg0.001",
           "neo-Hookean, $\\kappa_g$ = 100 kPa": "media-neohookean-kg0.1",
           "neo-Hookean, $\\kappa_g$ = 1 kPa": "media-neohookean-kg0.001", "two layers (HGO)": "fig6-two-layers"}
#: walls whose residual hoop stress is compared before and after growth
BEFORE_AFTER = {"no eigenstrain": "media-hgo-kg0.001", "$\\omega_2 = -1.9 + 1.54 R$": "fig7-omega2-linear"}


def residual_stress(run, plt):
    """The opening angle through the hypertension runs, the residual hoop stress of the unloaded ring
    before (t = 10) and after growth (t = 20), and the grown wall's ring and opened sector to scale."""
    from .plotting import plot_opened_sector, plot_opening_angle
    from .residual import residual_stress as unload_and_cut

    fig, axes = plt.subplots(1, 3, figsize=(16, 4.6), constrained_layout=True)
    plot_opening_angle({label: run(name) for label, name in OPENING.items()}, ax=axes[0])
    axes[0].set_title("opening angle through hypertension (isotropic growth)")
    for (label, name), c in zip(BEFORE_AFTER.items(), plt.cm.tab10.colors):
        h = run(name)
        for t, style, when in ((10, "--", "before growth"), (20, "-", "grown")):
            ring = unload_and_cut(h.state(_index(h, t))).ring
            axes[1].plot(ring.R, ring.sigma_tt, style, marker=".", color=c, label=f"{label}, t = {t} ({when})")
    axes[1].axhline(0.0, color="0.7", lw=0.8)
    axes[1].set(xlabel="referential radius $R$ (mm)", ylabel="residual hoop stress $\\sigma_{\\theta\\theta}$ (kPa)",
                title="the unloaded ring, before and after growth")
    axes[1].legend(fontsize=7)
    h = run(BEFORE_AFTER["no eigenstrain"])
    plot_opened_sector(h.state(_index(h, 20)), ax=axes[2])
    axes[2].set_title("grown ($\\kappa_g$ = 1 kPa, t = 20): ring and opened sector")
    fig.suptitle("Residual stress: the opening angle of the cut wall (MODEL.md §12)")
    return fig


def scenes_of(figure: str) -> list[str]:
    """The built-in scenes behind one figure."""
    return {"fig1": list(SINGLE.values()), "fig1-literal": list(LITERAL.values()),
            "fig2": list(SINGLE.values()), "fig3": list(SINGLE.values()),
            "fig4": sorted({n for cases in FIG4.values() for n in cases.values()}),
            "fig5": ["fig5-kappa-step"], "fig6": ["fig6-two-layers"], "fig7": list(FIG7.values()),
            "residual-stress": sorted(set(OPENING.values()) | set(BEFORE_AFTER.values()))}[figure]


def _history(name):
    from .scene import execute
    return execute(name)[1]


FIGURES = {"fig1": fig1, "fig1-literal": fig1_literal, "fig2": fig2, "fig3": fig3, "fig4": fig4,
           "fig5": fig5, "fig6": fig6, "fig7": fig7, "residual-stress": residual_stress}


def make_figures(out, names=None, progress=print, workers=None) -> list[Path]:
    """Run the scenes behind the figures (each once, on ``workers`` processes; default: the
    CPUs this process may use) and write ``out/<figure>.png``."""
    from concurrent.futures import ProcessPoolExecutor

    from .studies.executors import usable_cpus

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


#: the three one-at-a-time studies of the paper's Fig. 4: (title, parameter, {label: value})
FIG4_STUDIES = (("fibre angle", "fiber_angle", {"0°": 0.0, "29°": 29.0, "60°": 60.0}),
                ("$k_2$", "k2", {"0.0084": 0.0084, "0.084": 0.084, "0.84": 0.84}),
                ("$\\Delta p_0$", "dp0_fraction", {"0.1 $p_0$": 0.1, "0.25 $p_0$": 0.25, "0.5 $p_0$": 0.5}))


def figure4_via_sweep(out, *, base="media-hgo-kg0.001", times=None, end_time=None, nodes_per_layer=None,
                      rtol=None, executor=None, workers=None, resume=True, progress=None):
    """The paper's Fig. 4 (g at R_i and R_o against time, three studies) computed by :func:`biogrowth.sweep`.

    Sweeps ``fiber_angle``, ``k2`` and ``dp0_fraction`` one at a time on ``base``, with the output
    times ``times`` as the curves' points (default: every 0.5 before onset, every 0.1 for three
    time units after it, every 0.25 after that, up to the end time); writes
    ``out/fig4.png`` and the sweep's files in ``out/fig4-sweep``. Returns ``(png path, SweepResult)``.
    Smaller ``end_time``, ``nodes_per_layer`` or a larger ``rtol`` make a quick version.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    from .studies import base_dict, sweep

    scene = base_dict(base)
    t_end = float(end_time if end_time is not None else scene["run"]["end_time"])
    if times is None:                       # fine just after onset, where g rises fast
        t_on = float(scene["growth"]["onset_time"])
        times = np.round(np.concatenate([np.arange(0.0, t_on, 0.5), np.arange(t_on, t_on + 3, 0.1),
                                         np.arange(t_on + 3, t_end + 1e-9, 0.25)]), 12)
    times = sorted({float(t) for t in times if 0 <= t <= t_end} | {t_end})
    fixed = {"run.end_time": t_end, "run.output_times": times, "run.steady_state": False}
    if nodes_per_layer is not None:
        fixed["run.nodes_per_layer"] = nodes_per_layer
    if rtol is not None:
        fixed["run.rtol"] = rtol
    samples = [{param: value} for _, param, cases in FIG4_STUDIES for value in cases.values()]
    result = sweep(scene, samples, executor=executor, out=out / "fig4-sweep", resume=resume, workers=workers,
                   overrides=fixed, progress=progress)
    prefixes = [f"t{t:.12g}" for t in times]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.5), constrained_layout=True, sharey=True)
    k = 0
    for ax, (title, param, cases) in zip(axes, FIG4_STUDIES):
        for (label, _), color in zip(cases.items(), plt.cm.tab10.colors):
            row = result.rows[k]
            k += 1
            if row["status"] != "ok":
                ax.plot([], [], color=color, label=f"{label}: failed")
                continue
            ax.plot(times, [row[f"{p}.g_inner"] for p in prefixes], color=color, label=f"{label}, $R_i$")
            ax.plot(times, [row[f"{p}.g_outer"] for p in prefixes], "--", color=color, label=f"{label}, $R_o$")
        ax.set(xlabel="time $t$ (-)", title=f"Fig. 4: {title} (via sweep)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("growth factor $g$ (-)")
    path = out / "fig4.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path, result
