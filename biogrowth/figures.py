"""The paper's Figures 1-7 regenerated from the built-in scenes (``biogrowth figures``).

Each ``figN(run, fig=None)`` draws on ``fig`` (a new pyplot figure if None) and returns it;
``run(name)`` gives the History of a built-in scene. :func:`make_figures` draws on figures of its
own (no pyplot, so no backend is touched) and writes PNG files.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .plotting import new_figure, plot_time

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
#: the tab10 colours, one per case of a figure
COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f")
#: Fig. 3's three states
TIME_COLORS = {5: COLORS[0], 10: COLORS[1], 20: COLORS[2]}
G_LABEL = "growth factor $g$ (-)"


def _index(h, t):
    return int(np.flatnonzero(np.isclose(h.t, t, rtol=0, atol=1e-12))[-1])


def _g_vs_t(ax, h, label, color):  # g at the inner and outer wall against time
    ax.plot(h.t, h["g"][:, 0], color=color, label=f"{label}, $R_i$")
    ax.plot(h.t, h["g"][:, -1], "--", color=color, label=f"{label}, $R_o$")


def _growth(run, cases, title, fig):
    """``g`` at the inner and outer radii against time, one colour per case ``{label: scene}``."""
    fig = new_figure(fig, (7, 4.5))
    ax = fig.subplots()
    for (label, name), c in zip(cases.items(), COLORS):
        _g_vs_t(ax, run(name), label, c)
    ax.set(xlabel=T_LABEL, ylabel=G_LABEL, title=title)
    ax.legend(fontsize=7, ncol=2)
    return fig


def fig1(run, fig=None):
    return _growth(run, SINGLE, "Fig. 1: growth at the inner and outer radii", fig)


def fig1_literal(run, fig=None):
    return _growth(run, LITERAL, "Fig. 1, anisotropic: the MPa reading of $\\kappa_g$, K against the literal kPa one",
                   fig)


def fig2(run, fig=None):
    fig = new_figure(fig, (7, 4.5))
    ax = fig.subplots()
    for (label, name), c in zip(SINGLE.items(), COLORS):
        h = run(name)
        ax.plot(h.t, h["thickness"], color=c, label=label)
    for t, text in ((5, "normotensive"), (10, "hypertensive")):
        ax.axvline(t, color="0.7", lw=0.8)
        ax.text(t, ax.get_ylim()[1], f" {text}", va="top", fontsize=7, color="0.4")
    ax.set(xlabel=T_LABEL, ylabel="wall thickness $\\Delta r$ (mm)",
           title="Fig. 2: wall thickness: normotensive, hypertensive, growth")
    ax.legend(fontsize=8)
    return fig


def fig3(run, fig=None):
    fig = new_figure(fig, (9, 7))
    axes = fig.subplots(2, 2, sharex=True)
    for ax, (label, name) in zip(axes.flat, SINGLE.items()):
        h = run(name)
        for t, state in ((5, "normotensive"), (10, "hypertensive"), (20, "grown")):
            for s in h.slices:                           # one line per layer, none across an interface
                ax.plot(h.R[s], h["sigma_tt"][_index(h, t), s], marker=".", color=TIME_COLORS[t],
                        label=f"t = {t} ({state})" if s == h.slices[0] else None)
        ax.set(title=label, ylabel="hoop stress $\\sigma_{\\theta\\theta}$ (kPa)")
        ax.legend(fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("referential radius $R$ (mm)")
    fig.suptitle("Fig. 3: hoop stress through the wall")
    return fig


def fig4(run, fig=None):
    curves = {study: {label: _faces(run(name)) for label, name in cases.items()} for study, cases in FIG4.items()}
    return _fig4(curves, fig, "Fig. 4")


def _faces(h):
    return h.t, h["g"][:, 0], h["g"][:, -1]


def _fig4(curves, fig, title):
    """Fig. 4's three studies: ``curves[study][label]`` = ``(t, g at R_i, g at R_o)``, or None (failed)."""
    fig = new_figure(fig, (14, 4.5))
    axes = fig.subplots(1, 3, sharey=True)
    for ax, (study, cases) in zip(axes, curves.items()):
        for (label, curve), c in zip(cases.items(), COLORS):
            if curve is None:
                ax.plot([], [], color=c, label=f"{label}: failed")
                continue
            t, gi, go = curve
            ax.plot(t, gi, color=c, label=f"{label}, $R_i$")
            ax.plot(t, go, "--", color=c, label=f"{label}, $R_o$")
        ax.set(xlabel=T_LABEL, title=f"{title}: {study}")
        ax.legend(fontsize=7)
    axes[0].set_ylabel(G_LABEL)
    return fig


def fig5(run, fig=None):
    h = run("fig5-kappa-step")
    fig = new_figure(fig, (11, 4.2))
    axes = fig.subplots(1, 2)
    plot_time(h, ["g_inner", "g_outer"], ax=axes[0], phases=False)
    plot_time(h, ["thickness"], ax=axes[1], phases=False)
    axes[0].set(xlabel=T_LABEL, ylabel=G_LABEL)
    axes[1].set(xlabel=T_LABEL, ylabel="wall thickness $\\Delta r$ (mm)")
    for ax in axes:
        ax.axvline(20, color="0.6", lw=0.8)
    fig.suptitle("Fig. 5: growth driven by the step of $\\kappa_g$ from 100 to 1 kPa at t = 20 (load fixed)")
    return fig


def fig6(run, fig=None):
    h = run("fig6-two-layers")
    fig = new_figure(fig, (11, 4.2))
    axes = fig.subplots(1, 2)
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


def fig7(run, fig=None):
    fig = new_figure(fig, (8, 8))
    axes = fig.subplots(2, 1)
    for (label, name), c in zip(FIG7.items(), COLORS):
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
#: hypertension runs whose opening angle is followed: isotropic growth, and anisotropic (MODEL.md §11)
OPENING = {"HGO, $\\kappa_g$ = 100 kPa": "media-hgo-kg0.1", "HGO, $\\kappa_g$ = 1 kPa": "media-hgo-kg0.001",
           "neo-Hookean, $\\kappa_g$ = 100 kPa": "media-neohookean-kg0.1",
           "neo-Hookean, $\\kappa_g$ = 1 kPa": "media-neohookean-kg0.001", "two layers (HGO)": "fig6-two-layers"}
OPENING_ANISOTROPIC = {"HGO, $\\kappa_g$ = 100 kPa, growing in r, t, z": "media-hgo-kg0.1-rtz",
                       "HGO, $\\kappa_g$ = 1 kPa, growing in t, z": "media-hgo-kg0.001-tz"}
#: walls whose residual hoop stress is compared before and after growth
BEFORE_AFTER = {"isotropic growth": "media-hgo-kg0.001",
                "isotropic growth, $\\omega_2 = -1.9 + 1.54 R$": "fig7-omega2-linear",
                "growing in t, z": "media-hgo-kg0.001-tz"}


def residual_stress(run, fig=None):
    """The opening angle through the hypertension runs (isotropic growth solid, anisotropic dashed), the
    residual hoop stress of the unloaded ring before (t = 10) and after growth (t = 20), and two grown
    walls' rings and opened sectors to scale."""
    from .plotting import plot_opened_sector, plot_opening_angle
    from .residual import residual_stress as unload_and_cut

    fig = new_figure(fig, (13, 9))
    axes = fig.subplots(2, 2)
    plot_opening_angle({label: run(name) for label, name in OPENING.items()}, ax=axes[0, 0])
    plot_opening_angle({label: run(name) for label, name in OPENING_ANISOTROPIC.items()}, ax=axes[0, 0],
                       phases=False, ls="--")
    axes[0, 0].set_title("opening angle through hypertension (growth isotropic: solid; anisotropic: dashed)")
    ax = axes[0, 1]
    for (label, name), c in zip(BEFORE_AFTER.items(), COLORS):
        h = run(name)
        for t, style, when in ((10, "--", "before growth"), (20, "-", "grown")):
            ring = unload_and_cut(h.state(_index(h, t))).ring
            ax.plot(ring.R, ring.sigma_tt, style, marker=".", color=c, label=f"{label}, t = {t} ({when})")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set(xlabel="referential radius $R$ (mm)", ylabel="residual hoop stress $\\sigma_{\\theta\\theta}$ (kPa)",
           title="the unloaded ring, before and after growth")
    ax.legend(fontsize=7)
    for ax, label in zip(axes[1], ("isotropic growth", "growing in t, z")):
        name = BEFORE_AFTER[label]
        h = run(name)
        plot_opened_sector(h.state(_index(h, 20)), ax=ax)
        ax.set_title(f"grown, {label} ($\\kappa_g$ = 1 kPa, t = 20): ring and opened sector")
    fig.suptitle("Residual stress: the opening angle of the cut wall (MODEL.md §12)")
    return fig


# ---------------------------------------------------------------------------- anisotropic growth (MODEL.md §11)
#: the hypertension scenes grown isotropically and anisotropically (docs/anisotropic.md)
ANISOTROPIC_SCENES = {"media, $\\kappa_g$ = 100 kPa": "media-hgo-kg0.1",
                      "media + adventitia, $\\kappa_g$ = 1 kPa": "fig6-two-layers"}
#: growth kinematics compared: the key suffix of a case (``scene@r,t,z``; none: isotropic)
ANISOTROPIC_CASES = {"isotropic": "", "[r, t, z]": "@r,t,z", "[r]": "@r", "[t]": "@t"}


def anisotropic(run, fig=None):
    """The paper's hypertension scenes grown isotropically and anisotropically: the growth factors
    through the wall at t = 20 (or where growth ran away), the hoop stress at normotension,
    hypertension and t = 20, the inner radius and the thickness in time."""
    from .plotting import growth_factors

    fig = new_figure(fig, (16, 8.5))
    axes = fig.subplots(len(ANISOTROPIC_SCENES), 3)
    styles = {"g": "-", "g_r": ":", "g_t": "-", "g_z": "--"}
    for row, (title, name) in zip(axes, ANISOTROPIC_SCENES.items()):
        for (kind, suffix), c in zip(ANISOTROPIC_CASES.items(), COLORS):
            h = run(name + suffix)
            end = h.meta.get("ran_away")
            k = len(h) - 1 if end is not None else _index(h, 20)
            when = f" (ran away, t = {end:.2f})" if end is not None else ""
            for g in growth_factors(h):
                for s in h.slices:
                    row[0].plot(h.R[s], h[g][k, s], styles[g], marker=".", ms=3, color=c,
                                label=f"{kind}: {g}{when}" if s == h.slices[0] else None)
            for t, ls in ((5, ":"), (10, "--"), (20, "-")):
                if end is not None and t > end or kind != "isotropic" and t < 20:
                    continue                   # t = 5, 10 are the same for every kinematics (no growth yet)
                for s in h.slices:
                    row[1].plot(h.R[s], h["sigma_tt"][_index(h, t), s], ls, color=c,
                                label=f"{kind}, t = {t}" if s == h.slices[0] else None)
            row[2].plot(h.t, h["r_i"], color=c, label=f"{kind}: $r_i${when}")
            row[2].plot(h.t, h["thickness"], "--", color=c, label=f"{kind}: thickness")
        row[0].set(xlabel="referential radius $R$ (mm)", ylabel="growth factor (-)",
                   title=f"{title}: growth at t = 20")
        row[1].set(xlabel="referential radius $R$ (mm)", ylabel="hoop stress $\\sigma_{\\theta\\theta}$ (kPa)",
                   title="hoop stress: t = 5, 10 (before growth), 20")
        row[2].set(xlabel=T_LABEL, ylabel="$r_i$, thickness (mm)", title="inner radius and wall thickness")
        for ax in row:
            ax.legend(fontsize=6)
    fig.suptitle("Isotropic and anisotropic growth, $F_g$ = diag($g_r$, $g_t$, $g_z$), in the hypertension "
                 "scenes (MODEL.md §11)")
    return fig


#: the stability figure (MODEL.md §13): the paper's media under pressure feedback, at 8 nodes per layer
#: (the steady states converged to ~1e-4 there); the map's rows and the exponent it holds
FEEDBACK = {"isotropic, $\\kappa_g$ = 1 kPa": ("media-neohookean-kg0.001", (0.0, 0.3)),
            "anisotropic (HGO), $\\kappa_g$ = 1 kPa": ("media-hgo-kg0.001", (0.0, 1.0))}
MAP_KAPPA = (0.01, 0.1, 1.0, 10.0, 100.0)
MAP_EXPONENT = 0.1


def stability_map(run=None, fig=None):
    """Will the artery settle? The steady lumen against the pressure feedback exponent (a fold for the
    isotropic media, none for the anisotropic one), and the map of the isotropic media's stable grown
    states over kappa_g and the pressure step at exponent MAP_EXPONENT. Continuations, no runs
    (``run`` is not used)."""
    from .studies.continuation import continuation
    from .studies.stability_map import stability_map as study

    fig = new_figure(fig, (14, 4.8))
    left, right = fig.subplots(1, 2, width_ratios=(1, 1.25))
    for (label, (name, span)), c in zip(FEEDBACK.items(), COLORS):
        branch = continuation(name, "feedback_exponent", span, max_step=0.1, nodes_per_layer=8, progress=False)
        n, r_i, stable = branch.values, branch.column("r_i"), branch.column("stable").astype(bool)
        left.plot(np.where(stable, n, np.nan), np.where(stable, r_i, np.nan), "-", color=c, label=f"{label}, stable")
        if not stable.all():
            left.plot(np.where(~stable, n, np.nan), np.where(~stable, r_i, np.nan), "--", color=c,
                      label=f"{label}, unstable")
        for f in branch.folds:
            left.plot(f["parameter"], f["r_i"], "kx", ms=9, mew=2)
            left.annotate(f"fold $n^*$ = {f['parameter']:.4f}", (f["parameter"], f["r_i"]), textcoords="offset points",
                          xytext=(-8, 8), ha="right", fontsize=8)
    from matplotlib.ticker import LogLocator, ScalarFormatter

    left.set_yscale("log")
    left.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    left.yaxis.set_major_formatter(ScalarFormatter())
    left.yaxis.set_minor_formatter("")
    left.set(xlabel="pressure feedback exponent $n$ (-)", ylabel="steady inner radius $r_i$ (mm)",
             title="grown steady states under $p_i = p (r_i / r_i(t_h))^n$")
    left.legend(fontsize=7)
    study(FEEDBACK["isotropic, $\\kappa_g$ = 1 kPa"][0], "kappa_g", MAP_KAPPA, "dp0_fraction", (0.0, 1.0),
          fixed={"feedback_exponent": MAP_EXPONENT, "run.nodes_per_layer": 8}, max_step=0.1).plot(ax=right)
    right.set_title(f"isotropic media, $n$ = {MAP_EXPONENT:g}: growth time scale of the stable states", fontsize=10)
    fig.suptitle("Will the artery settle or run away? (MODEL.md §13, docs/stability.md)")
    return fig


def scenes_of(figure: str) -> list[str]:
    """The built-in scenes behind one figure."""
    return {"fig1": list(SINGLE.values()), "fig1-literal": list(LITERAL.values()),
            "fig2": list(SINGLE.values()), "fig3": list(SINGLE.values()),
            "fig4": sorted({n for cases in FIG4.values() for n in cases.values()}),
            "fig5": ["fig5-kappa-step"], "fig6": ["fig6-two-layers"], "fig7": list(FIG7.values()),
            "residual-stress": sorted(set(OPENING.values()) | set(OPENING_ANISOTROPIC.values())
                                      | set(BEFORE_AFTER.values())),
            "anisotropic": [n + c for n in ANISOTROPIC_SCENES.values() for c in ANISOTROPIC_CASES.values()],
            "stability-map": []}[figure]


def _history(name):
    """The History of a built-in scene; ``scene@r,t`` grows it in those directions (MODEL.md §11), and
    a run whose growth runs away gives the history up to there (``meta["ran_away"]``: the time)."""
    from .errors import GrowthRunawayError
    from .scene import execute, load_scene

    name, _, directions = name.partition("@")
    scene = load_scene(name).to_dict()
    if directions:
        scene["growth"]["directions"] = directions.split(",")
    try:
        return execute(scene)[1]
    except GrowthRunawayError as err:
        err.history.meta["ran_away"] = err.time
        return err.history


FIGURES = {"fig1": fig1, "fig1-literal": fig1_literal, "fig2": fig2, "fig3": fig3, "fig4": fig4,
           "fig5": fig5, "fig6": fig6, "fig7": fig7, "residual-stress": residual_stress, "anisotropic": anisotropic,
           "stability-map": stability_map}


def make_figures(out, names=None, report=print, workers=None, progress=None) -> list[Path]:
    """Run the scenes behind the figures (each once, on ``workers`` processes; default: the
    CPUs this process may use) and write ``out/<figure>.png``; ``report`` gets a line per file,
    ``progress`` as for :func:`biogrowth.sweep` (a bar over the scenes)."""
    from concurrent.futures import ProcessPoolExecutor

    from matplotlib.figure import Figure

    from .progress import progress_bar
    from .studies.executors import usable_cpus

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    needed = sorted({s for key in (names or FIGURES) for s in scenes_of(key)})
    workers = workers or usable_cpus()
    report(f"  running {len(needed)} scenes on {workers} process(es)")
    with progress_bar(len(needed), "figures", progress, unit="scene") as bar:
        if workers > 1:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                histories = [bar.update() or h for h in pool.map(_history, needed)]
        else:
            histories = [bar.update() or _history(name) for name in needed]
    cache = dict(zip(needed, histories))
    written = []
    for key in names or FIGURES:
        fig = FIGURES[key](cache.__getitem__, Figure())
        path = out / f"{key}.png"
        fig.savefig(path, dpi=110)
        report(f"wrote {path}")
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
    from matplotlib.figure import Figure

    from .studies import base_dict, sweep

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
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

    def curve(row):
        if row["status"] != "ok":
            return None
        return times, [row[f"{p}.g_inner"] for p in prefixes], [row[f"{p}.g_outer"] for p in prefixes]

    rows = iter(result.rows)
    curves = {title: {label: curve(next(rows)) for label in cases} for title, _, cases in FIG4_STUDIES}
    path = out / "fig4.png"
    _fig4(curves, Figure(), "Fig. 4 (via sweep)").savefig(path, dpi=110)
    return path, result
