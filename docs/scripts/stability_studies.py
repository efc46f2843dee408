"""The worked studies of docs/stability.md, computed (every number on that page comes from here).

    python docs/scripts/stability_studies.py            # prints the tables (about a minute)

1. The growth time scale of the paper's scenes (the steady state at t = 20, the scenes' own
   12 nodes): the slowest rate, the next eigenvalue, and how they move with the nodes; with K
   (exactly 1/K) and with kappa_g.
2. The critical feedback exponent of the paper's single-layer walls: continuation in the
   exponent n (8, 12 and 16 nodes), folds, the near-fold of the anisotropic media, the escape.
3. The stability map of the isotropic media under feedback n = 0.1 over kappa_g and the pressure
   step (the figure ``biogrowth figures --only stability-map``), and time runs either side of the fold.
4. Anisotropic growth: the stability of the grown state per set of growing directions, and the
   branch in the feedback exponent.
"""
from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

import biogrowth as bg
from biogrowth.figures import MAP_EXPONENT, MAP_KAPPA
from biogrowth.studies import apply_parameters, base_dict
from biogrowth.studies.continuation import continuation
from biogrowth.studies.stability_map import stability_map

PAPER = ["media-hgo-kg0.1", "media-hgo-kg0.001", "media-neohookean-kg0.1", "media-neohookean-kg0.001",
         "fig6-two-layers", "fig7-gradient"]


def stab(name, **values):
    return bg.stability(apply_parameters(base_dict(name), values))


def time_scales():
    print("## 1. Growth time scales (steady state at t = 20)\n")
    print("| scene | nodes | s_1 | tau = 1/|s_1| | s_2 | s_1 at 6 / 24 nodes |")
    print("|---|---|---|---|---|---|")
    for name in PAPER:
        st = stab(name)
        coarse, fine = (stab(name, **{"run.nodes_per_layer": n}) for n in (6, 24))
        n = bg.load_scene(name).run.nodes_per_layer
        print(f"| {name} | {n} | {st.slowest_rate:.6g} | {st.time_scale:.4g} | {st.eigenvalues[1].real:.4g} | "
              f"{coarse.slowest_rate:.6g} / {fine.slowest_rate:.6g} |")
    print("\n| scene | s_2 at 6 / 12 / 24 nodes (the band's edge, discretisation-dependent) |\n|---|---|")
    for name in ("media-hgo-kg0.001", "media-neohookean-kg0.001"):
        band = [stab(name, **{"run.nodes_per_layer": n}).eigenvalues[1].real for n in (6, 12, 24)]
        print(f"| {name} | {' / '.join(f'{b:.5g}' for b in band)} |")
    print("\n| K (kPa) | tau of media-hgo-kg0.001 |\n|---|---|")
    for K in (3.0, 30.0, 300.0):
        print(f"| {K:g} | {stab('media-hgo-kg0.001', K=K).time_scale:.6g} |")
    print("\n| kappa_g (kPa) | tau, anisotropic (HGO) media | tau, isotropic media |\n|---|---|---|")
    for kg in (0.01, 0.1, 1.0, 10.0, 100.0):
        print(f"| {kg:g} | {stab('media-hgo-kg0.001', kappa_g=kg).time_scale:.4g} | "
              f"{stab('media-neohookean-kg0.001', kappa_g=kg).time_scale:.4g} |")


def critical_exponent():
    print("\n## 2. The critical feedback exponent\n")
    print("| wall | nodes | fold n* | r_i at the fold (mm) | points | status |\n|---|---|---|---|---|---|")
    for name, span in (("media-neohookean-kg0.001", (0.0, 0.3)), ("media-neohookean-kg0.1", (0.0, 0.4))):
        for nodes in (8, 12, 16):
            b = continuation(name, "feedback_exponent", span, nodes_per_layer=nodes, max_folds=1, progress=False)
            f = b.folds[0] if b.folds else None
            print(f"| {name} | {nodes} | {f['parameter']:.8f} | {f['r_i']:.5g} | {len(b)} | {b.status} |"
                  if f else f"| {name} | {nodes} | none | | {len(b)} | {b.status} |")
    for nodes in (8, 12, 16):
        b = continuation("media-hgo-kg0.001", "feedback_exponent", (0.0, 1.5), nodes_per_layer=nodes,
                         max_points=400, progress=False)
        n, r_i, s1 = b.values, b.column("r_i"), b.column("slowest_rate")
        k = int(np.argmax(s1[n < 1.0]))
        slope = np.gradient(np.log(r_i), n)
        j = int(np.argmax(slope[n < 1.0]))
        at = {v: float(np.interp(v, n, r_i)) for v in (0.5, 0.8, 0.85, 0.9, 1.0)}
        print(f"\nanisotropic media, {nodes} nodes: {len(b)} points, folds {len(b.folds)}, {b.status}; all stable: "
              f"{bool(b.column('stable').all())}; slowest rate largest {s1[k]:.5g} (tau {1 / abs(s1[k]):.4g}) at n = "
              f"{n[k]:.5f}; d ln r_i / dn largest {slope[j]:.4g} at n = {n[j]:.5f}; r_i at n = "
              + ", ".join(f"{v:g}: {r:.4g} mm" for v, r in at.items()))


def the_map():
    print(f"\n## 3. The stability map (isotropic media, n = {MAP_EXPONENT:g})\n")
    m = stability_map("media-neohookean-kg0.001", "kappa_g", MAP_KAPPA, "dp0_fraction", (0.0, 1.0),
                      fixed={"feedback_exponent": MAP_EXPONENT, "run.nodes_per_layer": 8}, max_step=0.1)
    print("| kappa_g (kPa) | the stable states end at dp0_fraction | why | tau at dp0 = 0.25 |\n|---|---|---|---|")
    for (v, end, why), b in zip(m.limits(), m.branches):
        tau = np.interp(0.25, b.values, [p["time_scale"] or np.nan for p in b.points])
        print(f"| {v:g} | {end:.5f} | {why} | {tau:.4g} |")
    no_feedback = stability_map("media-neohookean-kg0.001", "kappa_g", MAP_KAPPA, "dp0_fraction", (0.0, 1.0),
                                fixed={"run.nodes_per_layer": 8}, max_step=0.1)
    print("\nwithout feedback: " + "; ".join(f"kappa_g {v:g}: {why} at {end:.4g}" for v, end, why in no_feedback.limits()))
    print("\ntime runs of the isotropic media (kappa_g = 1 kPa, 8 nodes) to t = 400 either side of its fold:")
    for n in (0.19, 0.2):
        d = apply_parameters(base_dict("media-neohookean-kg0.001"),
                             {"feedback_exponent": n, "run.end_time": 400.0, "run.output_times": [20.0, 100.0, 400.0],
                              "run.steady_state": False, "run.nodes_per_layer": 8})
        try:
            s = bg.run_scene(d)
            print(f"  n = {n}: r_i = " + ", ".join(f"{o['r_i']:.5g} mm (t = {o['t']:g})" for o in s["outputs"]))
        except bg.BiogrowthError as err:
            print(f"  n = {n}: {type(err).__name__} at t = {err.time:.4g} (r_i = {err.history['r_i'][-1]:.4g} mm): "
                  f"{str(err)[:90]}...")


def anisotropic():
    print("\n## 4. Anisotropic growth (MODEL.md §11), media-hgo-kg0.001\n")
    print("| directions | stable | s_1 | tau | g_r, g_t, g_z at R_i | r_i (mm) | feedback branch (n from 0) |")
    print("|---|---|---|---|---|---|---|")
    for dirs in (["t"], ["z"], ["t", "z"], ["r"], ["r", "t", "z"]):
        d = base_dict("media-hgo-kg0.001")
        d["growth"]["directions"] = dirs
        sim = bg.load_scene(d).simulation()
        try:
            st = bg.stability(sim, t=20.0)
            ss = sim.steady_state(20.0)
        except bg.BiogrowthError as err:
            print(f"| {dirs} | no steady state found | | | | | {str(err)[:60]}... |")
            continue
        try:
            b = continuation(d, "feedback_exponent", (0.0, 1.0), nodes_per_layer=8, max_points=300, progress=False)
            branch = b.status
        except bg.BiogrowthError as err:
            branch = f"{type(err).__name__}"
        ends = ", ".join(f"{float(ss[k][0]):.4g}" for k in ("g_r", "g_t", "g_z"))
        print(f"| {dirs} | {st.stable} | {st.slowest_rate:.4g} | {st.time_scale:.4g} | {ends} | {float(ss['r_i']):.4g} | "
              f"{branch} |")


if __name__ == "__main__":
    time_scales()
    critical_exponent()
    the_map()
    anisotropic()
