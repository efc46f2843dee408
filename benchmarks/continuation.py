"""Continuation and stability benchmarks (MODEL.md §13; docs/stability.md).

    python benchmarks/continuation.py [--repeats 5]

1. A 200-point continuation of the paper's scene (``media-hgo-kg0.001``, its own 12 nodes):
   the steady states in the pressure feedback exponent from 0, steps at most 0.005 of the unit
   range, stopped after 200 points (the branch climbs the near-fold at n ~ 0.89). Target: under
   5 s. Reported: the median wall time of ``--repeats`` runs, points, problem builds.
2. The cost of one stability analysis relative to one steady-state solve, in one process,
   interleaved: ``Simulation.steady_solution`` from ``g = 1`` (what ``run.steady_state`` does)
   against ``biogrowth.linear_stability.analyse`` at the solved state (one evaluation with the
   Jacobian and the eigenvalues) and against ``bg.stability(sim)`` (the same plus the Newton
   check of the steady state it starts from). Medians of ``--repeats`` x 10, and the median of the
   ratios of each pair measured one after the other (robust to a machine whose load drifts).

Writes ``benchmarks/results/continuation.csv``. One thread per BLAS (set before numpy loads).
"""
from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import csv
import statistics
import time
from pathlib import Path

import biogrowth as bg
from biogrowth.linear_stability import analyse
from biogrowth.studies import apply_parameters, base_dict
from biogrowth.studies.continuation import continuation

RESULTS = Path(__file__).parent / "results"
SCENE = "media-hgo-kg0.001"


def bench_continuation(repeats):
    base = base_dict(SCENE)
    times, branch = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        branch = continuation(base, "feedback_exponent", (0.0, 1.0), max_step=0.005, max_points=200)
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times), branch


def bench_stability(repeats):
    sc = bg.load_scene(apply_parameters(base_dict(SCENE), {}))
    steady, analysis, whole = [], [], []
    for _ in range(10 * repeats):
        sim = sc.simulation()
        sim.advance(sc.growth.onset_time)                 # the set point frozen; nothing grown
        start = time.perf_counter()
        system, t, u, y, _ = sim.steady_solution(sc.run.end_time)
        steady.append(time.perf_counter() - start)
        start = time.perf_counter()
        rates = system.evaluate(u, y, [t], jac=True, complete=False)
        analyse(system, rates, t)
        analysis.append(time.perf_counter() - start)
        start = time.perf_counter()
        bg.stability(sim, t=sc.run.end_time)
        whole.append(time.perf_counter() - start)
    ratios = [a / s for a, s in zip(analysis, steady)], [w / s for w, s in zip(whole, steady)]
    return (statistics.median(steady), statistics.median(analysis), statistics.median(whole),
            statistics.median(ratios[0]), statistics.median(ratios[1]))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    median, best, branch = bench_continuation(args.repeats)
    print(f"continuation of {SCENE} in feedback_exponent: {len(branch)} points to n = {branch.values[-1]:.4f}, "
          f"{branch.builds} builds; median {median:.2f} s (best {best:.2f} s) over {args.repeats} runs "
          f"({1e3 * median / len(branch):.1f} ms a point); target < 5 s: {'met' if median < 5 else 'NOT met'}")
    steady, analysis, whole, r_analysis, r_whole = bench_stability(args.repeats)
    print(f"steady-state solve from g = 1: {1e3 * steady:.2f} ms; stability analysis at it: {1e3 * analysis:.2f} ms "
          f"(median ratio {r_analysis:.3f} of the solve measured beside it); bg.stability(sim) with its check of the "
          f"steady state: {1e3 * whole:.2f} ms ({r_whole:.3f})")
    RESULTS.mkdir(exist_ok=True)
    with open(RESULTS / "continuation.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["case", "value", "unit"])
        w.writerows([["continuation_points", len(branch), ""], ["continuation_builds", branch.builds, ""],
                     ["continuation_median", f"{median:.4f}", "s"], ["continuation_best", f"{best:.4f}", "s"],
                     ["steady_solve_median", f"{steady:.6f}", "s"], ["stability_analysis_median", f"{analysis:.6f}", "s"],
                     ["stability_call_median", f"{whole:.6f}", "s"],
                     ["analysis_over_solve", f"{r_analysis:.4f}", ""], ["call_over_solve", f"{r_whole:.4f}", ""]])
    print(f"wrote {RESULTS / 'continuation.csv'}")


if __name__ == "__main__":
    main()
