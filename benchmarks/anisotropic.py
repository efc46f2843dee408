"""What anisotropic growth costs (MODEL.md §11): the single-layer scene grown in [r, t, z] against the
same scene grown isotropically, timed interleaved in one process, and a sweep of 1,000
anisotropic variants.

    python benchmarks/anisotropic.py [--repeats 7] [--n 1000] [--workers 2]

* cost: ``media-hgo-kg0.1`` as its file writes it (nodes ``auto``, the steady state) at rtol 1e-6,
  isotropic and with ``growth.directions: [r, t, z]``, and the same at a fixed 12 nodes; each case's
  median wall time of ``--repeats`` runs, the two kinematics alternating run by run, the spread
  (min..max) and the ratio of the medians (the issue's bound: at most 3x);
* a sweep: ``--n`` Latin-hypercube variants of the [r, t, z] scene over ``kappa_g`` per direction
  (50..200 kPa, above the radial collapse of MODEL.md §11) and ``K``, batched, on ``--workers``
  processes: wall time and failures.

Writes ``benchmarks/results/anisotropic.csv``.
"""
from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

import biogrowth as bg
from biogrowth.scene import execute
from biogrowth.studies import latin_hypercube, sweep

RESULTS = Path(__file__).parent / "results"
SCENE = "media-hgo-kg0.1"
BOUNDS = {"layers.0.growth_energy.kappa_g.r": (50.0, 200.0), "layers.0.growth_energy.kappa_g.t": (50.0, 200.0),
          "layers.0.growth_energy.kappa_g.z": (50.0, 200.0), "K": (15.0, 60.0)}


def scene(directions, nodes="auto"):
    d = bg.load_scene(SCENE).to_dict()
    if directions:
        d["growth"]["directions"] = list(directions)
    d["run"].update(rtol=1e-6, nodes_per_layer=nodes)
    return d


def timed(d):
    start = time.perf_counter()
    _, _, sim, _ = execute(d)
    return time.perf_counter() - start, sim.model.nodes_per_layer


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=7, help="runs per case (median; default 7)")
    ap.add_argument("--n", type=int, default=1000, help="variants of the sweep (default 1000; 0: no sweep)")
    ap.add_argument("--workers", type=int, default=2, help="sweep worker processes (default 2)")
    args = ap.parse_args(argv)
    rows = []
    for nodes in ("auto", 12):
        cases = {"isotropic": scene(None, nodes), "[r, t, z]": scene("rtz", nodes)}
        for d in cases.values():                      # warm: imports, caches
            timed(d)
        times = {k: [] for k in cases}
        used = {}
        for _ in range(args.repeats):                 # interleaved: the machine's drift hits both alike
            for k, d in cases.items():
                t, used[k] = timed(d)
                times[k].append(t)
        iso = float(np.median(times["isotropic"]))
        for k, ts in times.items():
            rows.append({"case": k, "nodes": nodes, "nodes_used": used[k][0], "median_ms": 1e3 * float(np.median(ts)),
                         "min_ms": 1e3 * min(ts), "max_ms": 1e3 * max(ts), "ratio": float(np.median(ts)) / iso})
    print(f"{'case':>10} {'nodes':>5} {'used':>4} {'median ms':>10} {'min..max ms':>16} {'ratio':>6}")
    for r in rows:
        print(f"{r['case']:>10} {r['nodes']!s:>5} {r['nodes_used']:4d} {r['median_ms']:10.1f} "
              f"{r['min_ms']:7.1f}..{r['max_ms']:<7.1f} {r['ratio']:6.2f}")
    if args.n:
        samples = latin_hypercube(BOUNDS, args.n, seed=0)
        base = scene("rtz", 12)
        start = time.perf_counter()
        result = sweep(base, samples, workers=args.workers, progress=False)
        wall = time.perf_counter() - start
        rows.append({"case": f"sweep of {args.n} [r, t, z] variants", "nodes": 12, "nodes_used": 12,
                     "median_ms": 1e3 * wall, "min_ms": "", "max_ms": "", "ratio": ""})
        print(f"sweep: {args.n} anisotropic variants on {args.workers} workers in {wall:.2f} s "
              f"({1e3 * wall / args.n:.1f} ms a variant), {len(result.failed)} failed")
    RESULTS.mkdir(exist_ok=True)
    with open(RESULTS / "anisotropic.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {RESULTS / 'anisotropic.csv'}", file=sys.stderr)


if __name__ == "__main__":
    main()
