"""Parameter-study benchmark: a Latin-hypercube sweep of the single-layer scene, batched and alone.

    python benchmarks/sweep.py [--n 1000] [--workers 2] [--batch-sizes 100 1] [--repeats 1]

Runs ``bg.sweep("media-hgo-kg0.001", latin_hypercube({kappa_g: (0.5, 2), K: (15, 60), mu: (2, 4)}, n))``
with the scene's own settings (rtol 1e-6, 12 nodes, steady state) on a process pool, once per
batch size (``1`` = every variant alone, as before batching), and prints the wall times (median of
``--repeats``) with the largest relative difference of the batched outputs from the variants
run alone (the batches take common steps: the rows agree to the integration tolerance).
Writes ``benchmarks/results/sweep.csv``.
"""
from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

from biogrowth.studies import latin_hypercube, sweep

RESULTS = Path(__file__).parent / "results"
BOUNDS = {"kappa_g": (0.5, 2.0), "K": (15.0, 60.0), "mu": (2.0, 4.0)}
OUTPUTS = ("t20.thickness", "t20.g_inner", "t20.r_i", "steady.g_inner", "steady.thickness")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=1000, help="variants (default 1000)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--batch-sizes", type=int, nargs="*", default=[100, 1], help="batch sizes (default 100 1)")
    ap.add_argument("--repeats", type=int, default=1, help="runs per batch size (median; default 1)")
    args = ap.parse_args(argv)
    samples = latin_hypercube(BOUNDS, args.n, seed=0)
    rows, results = [], {}
    for size in args.batch_sizes:
        times = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            results[size] = sweep("media-hgo-kg0.001", samples, workers=args.workers, batch_size=size,
                                  progress=False)
            times.append(time.perf_counter() - start)
        rows.append({"variants": args.n, "workers": args.workers, "batch_size": size,
                     "wall_s": float(np.median(times)), "failed": len(results[size].failed)})
    alone = results.get(1)
    for row in rows:
        res = results[row["batch_size"]]
        row["max_rel_diff_vs_alone"] = "" if alone is None else max(
            float(np.nanmax(np.abs(res.array(c) / alone.array(c) - 1))) for c in OUTPUTS)
    print(f"{'variants':>8} {'workers':>7} {'batch':>5} {'wall s':>8} {'per variant ms':>14} {'failed':>6} "
          f"{'max rel diff':>12}")
    for r in rows:
        diff = r["max_rel_diff_vs_alone"]
        print(f"{r['variants']:8d} {r['workers']:7d} {r['batch_size']:5d} {r['wall_s']:8.2f} "
              f"{1e3 * r['wall_s'] / r['variants']:14.2f} {r['failed']:6d} "
              f"{'' if diff == '' else f'{diff:.1e}':>12}")
    RESULTS.mkdir(exist_ok=True)
    with open(RESULTS / "sweep.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {RESULTS / 'sweep.csv'}", file=sys.stderr)


if __name__ == "__main__":
    main()
