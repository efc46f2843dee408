"""Stability map: where explicit and implicit methods fail with a fixed step size.

biogrowth's Simulation has no fixed-step option, so the map is taken on biogrowth's own
semi-discrete growth system (``biogrowth.evolution.GrowthSystem``, the ``du/dt = f(u, t)`` with
equilibrium eliminated that the Simulation integrates; obtained from ``sim._system`` after the
first step past onset). Each scipy method (RK45, DOP853 explicit; Radau, BDF implicit, exact
Jacobian) is run with its error control switched off (rtol = atol = 1e10, so every step is
accepted) and ``first_step = max_step = h``: a fixed-step integrator with that method's
stability function. A run of at most ``--steps`` steps from the onset t = 10 (not beyond t = 20)
fails if it raises (no equilibrium, g left (0, inf), Newton failure) or produces non-finite
values or g outside (0.5, 2).

The stiffness is the spectral radius rho of the exact Jacobian at onset; an explicit method's
real-axis stability limit is ``h < c / rho`` (c = 3.31 for Dormand-Prince 5(4), 6.07 for DOP853),
drawn as lines.

    python benchmarks/stability.py [--quick]
"""
from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import csv
import time
from pathlib import Path

import numpy as np
from scipy.integrate import BDF, DOP853, RK45, Radau

import biogrowth as bg
from biogrowth.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent
METHODS = {"RK45": RK45, "DOP853": DOP853, "Radau": Radau, "BDF": BDF}
EXPLICIT = {"RK45": 3.31, "DOP853": 6.07}         # real-axis stability interval |h lambda| < c


def growth_system(scene, nodes):
    sc = load_scene(scene)
    sim = bg.Simulation(sc.artery, sc.protocol, homeostatic_time=sc.growth.homeostatic_time,
                        onset_time=sc.growth.onset_time, nodes_per_layer=nodes, rtol=1e-8, method="Radau")
    sim.advance(sc.growth.onset_time)
    u0 = sim.u[0].copy()
    sim.step(20.0)                                  # builds sim._system for the interval after onset
    system = sim._system
    return system, u0, sc.growth.onset_time, system.model.n_dof


def spectral_radius(system, u0, t0):
    J = system.rates(u0, t0, jac=True).jac
    return float(np.max(np.abs(np.linalg.eigvals(J))))


def fixed_step(system, u0, t0, n, method, h, max_steps, t_end=20.0):
    fun = lambda t, u: system.rates(u, t).udot
    kw = dict(rtol=1e10, atol=1e10, first_step=h, max_step=h)
    if method in ("Radau", "BDF"):
        kw["jac"] = lambda t, u: system.rates(u, t, jac=True).jac
    try:
        solver = METHODS[method](fun, t0, u0.copy(), t_end, **kw)
        for k in range(max_steps):
            msg = solver.step()
            if solver.status == "failed":
                return False, f"step failed: {msg}"
            y = solver.y
            if not np.all(np.isfinite(y)):
                return False, "non-finite g"
            if y.min() <= 0.5 or y.max() >= 2.0:
                return False, f"g left (0.5, 2): [{y.min():.3g}, {y.max():.3g}]"
            if solver.status == "finished":
                break
        return True, f"{k + 1} steps to t = {solver.t:.4g}"
    except Exception as err:
        return False, f"{type(err).__name__}: {str(err).splitlines()[0][:120]}"


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--steps", type=int, default=30, help="steps per run (an instability grows geometrically)")
    a = ap.parse_args(argv)
    scenes = ["media-hgo-kg0.001", "fig7-gradient"]
    nodes = [8, 32] if a.quick else [8, 16, 24, 32, 48]
    hs = np.logspace(-5, -1, 5) if a.quick else np.logspace(-6, 0, 7)
    rows = []
    t_start = time.perf_counter()
    for scene in scenes:
        for n in nodes:
            system, u0, t0, ndof = growth_system(scene, n)
            rho = spectral_radius(system, u0, t0)
            print(f"{scene} n = {n}: spectral radius of the Jacobian at onset {rho:.3g} (1/time)", flush=True)
            for method in METHODS:
                # explicit: ascending h, stop after two failures (larger h fail too);
                # implicit: descending h, stop after two successes (smaller h are stable too)
                explicit = method in EXPLICIT
                streak = 0
                for h in (hs if explicit else hs[::-1]):
                    if streak >= 2:
                        rows.append(dict(scene=scene, nodes=n, method=method, h=h, rho=rho, stable=not explicit,
                                         inferred=True, note="not run: inferred from the two neighbouring steps"))
                        continue
                    ok, note = fixed_step(system, u0, t0, n, method, h, a.steps)
                    streak = streak + 1 if ok != explicit else 0
                    rows.append(dict(scene=scene, nodes=n, method=method, h=h, rho=rho, stable=ok,
                                     inferred=False, note=note))
                stable_h = [r["h"] for r in rows if r["scene"] == scene and r["nodes"] == n
                            and r["method"] == method and r["stable"]]
                print(f"  {method:7s} largest stable h = {max(stable_h) if stable_h else 0:.1e}"
                      + (f"  (theory c/rho = {EXPLICIT[method] / rho:.1e})" if method in EXPLICIT else ""),
                      flush=True)
    out = ROOT / "benchmarks" / "results"
    out.mkdir(exist_ok=True)
    name = "stability_quick" if a.quick else "stability"
    with open(out / f"{name}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    plot(rows, scenes, nodes, hs, ROOT / "docs" / "img" / f"{name}.png")
    print(f"total {time.perf_counter() - t_start:.0f} s")


def plot(rows, scenes, nodes, hs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(scenes), figsize=(13, 5.5), constrained_layout=True, sharey=True)
    offs = {"RK45": -0.09, "DOP853": -0.03, "Radau": 0.03, "BDF": 0.09}     # log10 offsets in h
    marks = {"RK45": "o", "DOP853": "s", "Radau": "^", "BDF": "D"}
    colors = {"RK45": "C0", "DOP853": "C1", "Radau": "C2", "BDF": "C3"}
    for ax, scene in zip(np.atleast_1d(axes), scenes):
        for m in METHODS:
            for stable in (True, False):
                pts = [(r["h"] * 10 ** offs[m], r["nodes"]) for r in rows
                       if r["scene"] == scene and r["method"] == m and r["stable"] == stable and not r["inferred"]]
                if pts:
                    x, y = zip(*pts)
                    ax.scatter(x, y, marker=marks[m], s=40, label=f"{m} {'stable' if stable else 'failed'}",
                               facecolors=colors[m] if stable else "none", edgecolors=colors[m],
                               linewidths=1.0)
            if m in EXPLICIT:
                rho = [next(r["rho"] for r in rows if r["scene"] == scene and r["nodes"] == n) for n in nodes]
                ax.plot(EXPLICIT[m] / np.array(rho), nodes, color=colors[m], lw=1, ls="--",
                        label=f"{m} limit {EXPLICIT[m]}/rho(J)")
        ax.set_xscale("log")
        ax.set_xlabel("fixed step size h (nondimensional time)")
        ax.set_title(scene + (" (kappa_hat = 0.1 kPa mm^2)" if "gradient" in scene else " (kappa_hat = 0)"))
        ax.grid(True, which="both", alpha=0.25)
    np.atleast_1d(axes)[0].set_ylabel("nodes per layer")
    np.atleast_1d(axes)[-1].legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5))
    fig.suptitle("Fixed-step stability on biogrowth's growth system from onset (t = 10): filled = stable, "
                 "open = failed (non-finite, g outside (0.5, 2), or solver error);\n"
                 "cases inferred from neighbours (beyond two failures / two successes) are not drawn")
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
