"""What a scene's size costs: time and peak memory of one run against the total node count.

    python benchmarks/size.py                       # the default sizes, one process each, one core
    python benchmarks/size.py --sizes 1x12 20x20    # layers x nodes per layer

The wall of media-hgo-kg0.001 (0.71-0.97 mm) is cut into equal contiguous layers of the paper's
media, nodes_per_layer nodes each, and run over the scene's protocol to t = 20 on the default
method (rtol 1e-6, no steady state). Each size runs in its own process (peak memory is
per process: ``VmHWM``, which includes Python and its libraries, ~90 MB) with one BLAS
thread; CPU time is the process's own (``time.process_time``), so a busy machine slows the
wall time but not it. Sizes past ``MAX_NODES`` are refused; ``--beyond`` lifts the limit in the
measuring process to run them too (that is how the limit was chosen).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

CHILD = r"""
import os
os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = os.environ["MKL_NUM_THREADS"] = "1"
import copy, json, resource, sys, time
import biogrowth as bg
from biogrowth import scene as sc, simulation

def peak_kb():                                    # VmHWM: ru_maxrss would carry a forking parent's over exec
    try:
        return next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmHWM:"))
    except OSError:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


layers, nodes, beyond = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3] == "1"
if beyond:                                        # measure past the limit (how it was chosen)
    simulation.MAX_NODES = sc.MAX_NODES = 10 ** 6
    sc.NODES_RANGE = (3, 10 ** 6)
base = bg.load_scene("media-hgo-kg0.001").to_dict()
lay = base["layers"][0]
a, b = lay["inner_radius"], lay["outer_radius"]
base["layers"] = [dict(copy.deepcopy(lay), name=f"l{k}", inner_radius=a + k * (b - a) / layers,
                       outer_radius=a + (k + 1) * (b - a) / layers) for k in range(layers)]
base["run"].update(nodes_per_layer=nodes, steady_state=False)
scene = bg.load_scene(base)
wall, cpu = time.perf_counter(), time.process_time()
sim = scene.simulation()
sim.run(scene.run.end_time)
print(json.dumps({"layers": layers, "nodes_per_layer": nodes, "nodes": layers * nodes, "steps": sim.steps,
                  "cpu_s": round(time.process_time() - cpu, 2), "wall_s": round(time.perf_counter() - wall, 2),
                  "peak_mb": round(peak_kb() / 1024)}))
"""

SIZES = ["1x12", "1x50", "1x100", "1x200", "2x200", "20x20", "4x100"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", nargs="*", default=SIZES, help="LAYERSxNODES, e.g. 20x20")
    ap.add_argument("--beyond", action="store_true", help="lift MAX_NODES to measure larger sizes")
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds per size")
    args = ap.parse_args(argv)
    print("| layers x nodes | nodes | steps | CPU (s) | wall (s) | peak memory (MB) |")
    print("|---|---|---|---|---|---|")
    for size in args.sizes:
        layers, nodes = (int(x) for x in size.split("x"))
        try:
            proc = subprocess.run([sys.executable, "-c", CHILD, str(layers), str(nodes), "1" if args.beyond else "0"],
                                  capture_output=True, text=True, timeout=args.timeout, env=dict(os.environ))
        except subprocess.TimeoutExpired:
            print(f"| {size} | {layers * nodes} | - | > {args.timeout:g} | - | - |")
            continue
        if proc.returncode != 0:
            print(f"| {size} | {layers * nodes} | failed: {proc.stderr.strip().splitlines()[-1][:80]} | | | |")
            continue
        r = json.loads(proc.stdout)
        print(f"| {size} | {r['nodes']} | {r['steps']} | {r['cpu_s']} | {r['wall_s']} | {r['peak_mb']} |")


if __name__ == "__main__":
    main()
