"""Speed against accuracy: work-precision of biogrowth's methods and of the straightforward baseline.

    python benchmarks/run.py            # full grid (5 scenes x 7 methods x 3 rtol x 4 node counts)
    python benchmarks/run.py --quick    # one scene, rtol 1e-6, a few node counts (< ~3 min; its
                                        # baseline n = 20/40 never reaches 1e-6: no speed ratio)
    python benchmarks/run.py --jobs 2   # run the cases on 2 worker processes (one per core)

For each scene a converged reference (Radau, rtol 1e-11, 32 nodes per layer) is computed once
and cached in ``benchmarks/cache/`` (git-ignored). Every case is timed ``--repeats`` times
(median of time.perf_counter wall times of loading the scene, constructing the Simulation and
``sim.iterate(20)``, the pre-onset equilibria included) and its errors are measured against the reference:

* ``err_g_end``   relative error of g(R_i, 20)
* ``err_g_mid``   relative error of g(R_i, 10.5)  (mid-transient, ``h.at(10.5, "g")``)
* ``err_thick``   max relative error of the wall thickness over t in [10, 20] (201 times, ``h.at``)
* ``err_sigma``   max relative error of the hoop stress at t = 20 at the ends of every layer

A case that raises (SolverError, NoEquilibriumError, ...) or exceeds the time cap / step guard
is recorded as a failure with its message, never as a number. Output: a table on stdout,
``benchmarks/results/<scene>.csv`` (+ ``summary.csv``) and ``docs/img/work_precision_<scene>.png``.
"""
from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")          # one core per worker: honest, comparable timings
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse
import csv
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import biogrowth as bg                                   # noqa: E402
from biogrowth.scene import load_scene                   # noqa: E402

import baseline as bl                                    # noqa: E402

SCENES = ["media-hgo-kg0.001", "media-neohookean-kg0.001", "fig6-two-layers", "fig7-omega2", "fig7-gradient"]
METHODS = list(bg.METHODS)
RTOLS = [1e-4, 1e-6, 1e-8]
NODES = [8, 12, 16, 24]
BASE_N = [20, 40, 80, 160]
REF = dict(method="Radau", rtol=1e-11, nodes_per_layer=32)
T_MID, T_END = 10.5, 20.0
T_THICK = np.linspace(10.0, 20.0, 201)
CACHE = HERE / "cache"
RESULTS = HERE / "results"
IMG = ROOT / "docs" / "img"
ERRS = ["err_g_end", "err_g_mid", "err_thick", "err_sigma"]


class Guard(RuntimeError):
    """A run stopped by the wall-time cap or the step guard."""


def simulate(scene, method, rtol, nodes, cap_s=np.inf, max_steps=None):
    sc = load_scene(scene)
    sim = bg.Simulation(sc.artery, sc.protocol, homeostatic_time=sc.growth.homeostatic_time,
                        onset_time=sc.growth.onset_time, nodes_per_layer=nodes, rtol=rtol, method=method,
                        output_times=sc.run.output_times)
    start = time.perf_counter()
    for _ in sim.iterate(T_END):
        if time.perf_counter() - start > cap_s:
            raise Guard(f"time cap {cap_s:g} s reached at t = {sim.t:.4g} after {sim.steps} steps")
        if max_steps is not None and sim.steps > max_steps:
            raise Guard(f"step guard {max_steps} reached at t = {sim.t:.4g}")
    h = sim.history
    h.meta.update(steps=sim.steps, wall_s=sim.wall_time)
    return h


def layer_ends(h):
    return sorted({i for s in h.slices for i in (s.start, s.stop - 1)})


def measures(h):
    """The compared quantities of a biogrowth History."""
    return dict(g_end=float(h["g"][-1][0]), g_mid=float(h.at(T_MID, "g")[0]),
                thickness=np.array([float(h.at(t, "thickness")) for t in T_THICK]),
                sigma=np.array(h["sigma_tt"][-1][layer_ends(h)]))


def reference(scene):
    path = CACHE / f"{scene}.npz"
    key = f"{REF['method']}|{REF['rtol']:g}|{REF['nodes_per_layer']}|{T_MID}|{len(T_THICK)}"
    if path.exists():
        z = np.load(path)
        if str(z["key"]) == key:
            return {k: z[k] for k in ("g_end", "g_mid", "thickness", "sigma", "wall_s")}
    t0 = time.perf_counter()
    h = simulate(scene, REF["method"], REF["rtol"], REF["nodes_per_layer"])
    m = measures(h)
    m["wall_s"] = time.perf_counter() - t0
    CACHE.mkdir(exist_ok=True)
    np.savez(path, key=np.array(key), **m)
    return m


def errors(m, ref):
    rel = lambda a, b: float(np.max(np.abs(np.asarray(a) / np.asarray(b) - 1.0)))
    return dict(err_g_end=rel(m["g_end"], ref["g_end"]), err_g_mid=rel(m["g_mid"], ref["g_mid"]),
                err_thick=rel(m["thickness"], ref["thickness"]), err_sigma=rel(m["sigma"], ref["sigma"]))


def run_case(case):
    """One (scene, solver, rtol, n): repeats, median time, errors; failures recorded as such."""
    scene, solver, rtol, n, repeats, cap_s, max_steps = case
    ref = reference(scene)
    row = dict(scene=scene, solver=solver, rtol=rtol, nodes=n, status="ok", note="", repeats=0,
               time_median_s=np.nan, time_min_s=np.nan, steps=np.nan, **{e: np.nan for e in ERRS})
    times = []
    try:
        for k in range(repeats):
            t0 = time.perf_counter()
            if solver == "baseline":
                out = bl.Baseline(scene, n).run(rtol=rtol, t_eval=T_THICK, cap_s=cap_s)
                dt = time.perf_counter() - t0
                m = dict(g_end=out["g_end"][0], g_mid=out["g_mid"][0], thickness=out["thickness"],
                         sigma=out["sigma_tt_end"][bl.Baseline(scene, n).layer_end_nodes])
                steps = out["steps"]
            else:
                h = simulate(scene, solver, rtol, n, cap_s, max_steps)
                dt = time.perf_counter() - t0
                m = measures(h)
                steps = h.meta["steps"]
            times.append(dt)
            if k == 0:
                row.update(errors(m, ref), steps=steps)
                if dt > cap_s / 3:           # a slow case: fewer repeats, said so
                    row["note"] = "single run (slow)"
                    break
    except Exception as err:                 # SolverError, NoEquilibriumError, Guard, fsolve failure ...
        row.update(status="failed", note=f"{type(err).__name__}: {str(err).splitlines()[0][:160]}",
                   **{e: np.nan for e in ERRS})
        times = []
    if times:
        row.update(repeats=len(times), time_median_s=float(np.median(times)), time_min_s=float(np.min(times)))
    return row


# ---------------------------------------------------------------------------------------- report
def fmt(x, spec=".2e"):
    return "   -    " if x is None or not np.isfinite(x) else format(x, spec)


def print_table(rows, file=sys.stdout):
    head = (f"| solver | rtol | n | time s (median) | err g(R_i,20) | err g(R_i,10.5) | err thickness | "
            f"err sigma_tt(20) | steps | note |")
    print(head, file=file)
    print("|" + "---|" * 10, file=file)
    for r in rows:
        if r["status"] != "ok":
            print(f"| {r['solver']} | {r['rtol']:.0e} | {r['nodes']} | FAILED | | | | | | {r['note']} |", file=file)
            continue
        print(f"| {r['solver']} | {r['rtol']:.0e} | {r['nodes']} | {fmt(r['time_median_s'], '.3f')} | "
              f"{fmt(r['err_g_end'])} | {fmt(r['err_g_mid'])} | {fmt(r['err_thick'])} | {fmt(r['err_sigma'])} | "
              f"{int(r['steps'])} | {r['note']} |", file=file)


def fastest(rows, tol, solver_filter):
    ok = [r for r in rows if r["status"] == "ok" and solver_filter(r["solver"])
          and r["err_g_end"] <= tol and r["err_g_mid"] <= tol]
    return min(ok, key=lambda r: r["time_median_s"]) if ok else None


def summary(scene, rows, tol=1e-6):
    lib = fastest(rows, tol, lambda s: s != "baseline")
    base = fastest(rows, tol, lambda s: s == "baseline")
    out = dict(scene=scene, tol=tol)
    for tag, r in (("lib", lib), ("base", base)):
        out.update({f"{tag}_solver": r and r["solver"], f"{tag}_rtol": r and r["rtol"],
                    f"{tag}_nodes": r and r["nodes"], f"{tag}_time_s": r and r["time_median_s"],
                    f"{tag}_err_g_end": r and r["err_g_end"], f"{tag}_err_g_mid": r and r["err_g_mid"]})
    out["ratio"] = (base["time_median_s"] / lib["time_median_s"]) if (lib and base) else None
    return out


def plot(scene, rows, suffix=""):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    labels = {"err_g_end": "relative error of g(R_i, t = 20)", "err_g_mid": "relative error of g(R_i, t = 10.5)",
              "err_thick": "max relative error of thickness, t in [10, 20]",
              "err_sigma": "max relative error of hoop stress at t = 20 (layer ends)"}
    solvers = [s for s in METHODS + ["baseline"] if any(r["solver"] == s for r in rows)]
    colors = dict(zip(METHODS + ["baseline"], plt.rcParams["axes.prop_cycle"].by_key()["color"] + ["k"]))
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5), constrained_layout=True)
    for ax, err in zip(axes.flat, ERRS):
        for s in solvers:
            pts = sorted((r["time_median_s"], max(r[err], 1e-16)) for r in rows
                         if r["solver"] == s and r["status"] == "ok")
            if not pts:
                continue
            t, e = map(np.array, zip(*pts))
            front = [i for i in range(len(t)) if e[i] <= e[:i + 1].min()]   # Pareto front (time sorted)
            style = dict(color=colors[s], lw=2.2 if s == "baseline" else 1.4,
                         ls="--" if s == "baseline" else "-")
            ax.loglog(t, e, "o" if s != "baseline" else "s", color=colors[s], ms=3.5, alpha=0.35)
            ax.loglog(t[front], e[front], marker="o" if s != "baseline" else "s", ms=5,
                      label=("baseline (FD grid, BDF, fsolve)" if s == "baseline" else f"biogrowth {s}"), **style)
        ax.axhline(1e-6, color="0.6", lw=0.8, ls=":")
        ax.set_xlabel("wall time per run, median (s)")
        ax.set_ylabel(labels[err] + " (-)")
        ax.grid(True, which="both", alpha=0.25)
    axes.flat[0].legend(fontsize=8)
    n_fail = sum(r["status"] != "ok" for r in rows)
    fig.suptitle(f"Work-precision, scene {scene} (reference: Radau, rtol 1e-11, 32 nodes/layer)\n"
                 f"lines: Pareto front per method, dots: all cases; {n_fail} failed cases not shown")
    IMG.mkdir(parents=True, exist_ok=True)
    path = IMG / f"work_precision_{scene}{suffix}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"wrote {path.relative_to(ROOT)}")


def write_csv(path, rows):
    keys = list(rows[0])
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r[k] is None else r[k]) for k in keys})


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="one scene, rtol 1e-6, nodes 8/12/16, baseline n 20/40")
    ap.add_argument("--scenes", nargs="*", default=None)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cap", type=float, default=60.0, help="wall-time cap per run (s)")
    ap.add_argument("--max-steps", type=int, default=20000, help="step guard per run")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (cases run in parallel)")
    ap.add_argument("--rtols", type=float, nargs="*", default=None, help="override the rtol grid")
    ap.add_argument("--nodes", type=int, nargs="*", default=None, help="override the nodes-per-layer grid")
    ap.add_argument("--no-baseline", action="store_true", help="skip the baseline cases")
    ap.add_argument("--methods", nargs="*", default=None, help=f"biogrowth methods (default: all, {METHODS})")
    ap.add_argument("--base-n", type=int, nargs="*", default=None, help="override the baseline's grid sizes")
    ap.add_argument("--base-rtols", type=float, nargs="*", default=None, help="override the baseline's rtols")
    ap.add_argument("--tag", default=None, help="suffix of the result files (default: none, or _quick)")
    ap.add_argument("--plot-only", action="store_true", help="redraw the figures from benchmarks/results/*.csv")
    a = ap.parse_args(argv)
    if a.plot_only:
        for path in sorted(RESULTS.glob("*.csv")):
            if path.stem.startswith(("summary", "stability")) or path.stem.endswith(("_quick", "_headline")):
                continue
            with open(path) as f:
                rows = [{k: (v if k in ("scene", "solver", "status", "note") else float(v) if v else np.nan)
                         for k, v in r.items()} for r in csv.DictReader(f)]
            plot(rows[0]["scene"], rows)
        return
    if a.quick:
        scenes, rtols, nodes, base_n, base_rtols = ["media-hgo-kg0.001"], [1e-6], [8, 12, 16], [20, 40], [1e-6]
    else:
        scenes, rtols, nodes, base_n, base_rtols = SCENES, RTOLS, NODES, BASE_N, RTOLS
    scenes = a.scenes or scenes
    rtols = a.rtols or rtols
    nodes = a.nodes or nodes
    base_n, base_rtols = a.base_n or base_n, a.base_rtols or base_rtols
    methods = a.methods or METHODS
    t_start = time.perf_counter()
    cases = []
    for scene in scenes:
        for m in methods:
            for rtol in rtols:
                for n in nodes:
                    cases.append((scene, m, rtol, n, a.repeats, a.cap, a.max_steps))
        if scene in bl.SCENES and not a.no_baseline:
            for rtol in base_rtols:
                for n in base_n:
                    cases.append((scene, "baseline", rtol, n, a.repeats, a.cap, a.max_steps))
    RESULTS.mkdir(exist_ok=True)
    with ProcessPoolExecutor(max_workers=a.jobs) as pool:
        refs = dict(zip(scenes, pool.map(reference, scenes)))
        for s in scenes:
            print(f"reference {s}: g(R_i,20) = {float(refs[s]['g_end']):.12f}, g(R_i,10.5) = "
                  f"{float(refs[s]['g_mid']):.12f} ({float(refs[s]['wall_s']):.1f} s to compute, cached)", flush=True)
        rows = []
        for row in pool.map(run_case, cases):
            rows.append(row)
            print(f"  {row['scene']:26s} {row['solver']:8s} rtol {row['rtol']:.0e} n {row['nodes']:3d}: "
                  + (f"{row['time_median_s']:7.3f} s  err g20 {row['err_g_end']:.1e} g10.5 {row['err_g_mid']:.1e}"
                     if row["status"] == "ok" else f"FAILED {row['note']}"), flush=True)
    sums = []
    suffix = a.tag if a.tag is not None else ("_quick" if a.quick else "")
    for scene in scenes:
        sr = [r for r in rows if r["scene"] == scene]
        write_csv(RESULTS / f"{scene}{suffix}.csv", sr)
        print(f"\n### {scene}\n")
        print_table(sr)
        plot(scene, sr, "_quick" if a.quick else "")
        sums.append(summary(scene, sr))
    write_csv(RESULTS / f"summary{suffix}.csv", sums)
    print("\n### Fastest reaching 1e-6 relative error in g(R_i, 20) and g(R_i, 10.5)\n")
    print("| scene | biogrowth (method, rtol, n) | time s | baseline (rtol, n) | time s | ratio |")
    print("|---|---|---|---|---|---|")
    for s in sums:
        lib = f"{s['lib_solver']}, {s['lib_rtol']:.0e}, {s['lib_nodes']}" if s["lib_solver"] else "none"
        base = f"{s['base_rtol']:.0e}, {s['base_nodes']}" if s["base_solver"] else "none / not run"
        print(f"| {s['scene']} | {lib} | {fmt(s['lib_time_s'], '.3f')} | {base} | {fmt(s['base_time_s'], '.3f')} | "
              f"{fmt(s['ratio'], '.1f')} |")
    print(f"\ntotal {time.perf_counter() - t_start:.0f} s, jobs = {a.jobs}, repeats = {a.repeats}")


if __name__ == "__main__":
    main()
