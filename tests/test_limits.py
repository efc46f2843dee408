"""Size within the limits (issue 19, class 8): the limits are what a run can do on one core.

The growth Jacobian and the stage systems are dense in the nodes: time grows about as N^3 and
memory as N^2 (docs/performance.md, benchmarks/size.py). 20 layers x 200 nodes, once accepted,
was still at t = 10.03 after 170 s with 4.8 GB; now at most ``MAX_NODES`` nodes in all are
accepted, by a scene and by ``Simulation`` alike, and the largest accepted run stays within the
memory the docs state.
"""
import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest

import biogrowth as bg
from biogrowth.scene import load_scene
from biogrowth.simulation import MAX_NODES

from test_fuzz import BASE


def layered(n_layers, nodes):
    """BASE's wall cut into ``n_layers`` contiguous layers of ``nodes`` nodes each."""
    scene = copy.deepcopy(BASE)
    lay = scene["layers"][0]
    a, b = lay["inner_radius"], lay["outer_radius"]
    scene["layers"] = [dict(copy.deepcopy(lay), name=f"l{k}", inner_radius=a + k * (b - a) / n_layers,
                            outer_radius=a + (k + 1) * (b - a) / n_layers) for k in range(n_layers)]
    scene["run"]["nodes_per_layer"] = nodes
    return scene


@pytest.mark.parametrize("n_layers, nodes", [(20, 200), (2, 201), (1, MAX_NODES + 1), (3, [200, 199, 3])])
def test_more_nodes_than_the_limit_are_refused_by_both_doors(n_layers, nodes):
    scene = layered(n_layers, nodes)
    with pytest.raises(bg.InvalidInputError, match="nodes_per_layer"):
        load_scene(scene)
    sc = load_scene(layered(n_layers, 5))
    with pytest.raises(bg.InvalidInputError, match=f"nodes_per_layer.*{MAX_NODES}"):
        bg.Simulation(sc.artery, sc.protocol, **dict(sc.settings(), nodes_per_layer=nodes))


def test_the_limit_itself_is_accepted():
    assert sum(load_scene(layered(20, MAX_NODES // 20)).simulation().model.nodes_per_layer) == MAX_NODES


RUN_AT_THE_LIMIT = """
import json, sys
import biogrowth as bg
summary = bg.run_scene(json.loads(sys.argv[1]))
# the peak of this process's own memory (ru_maxrss would carry the forking parent's over exec)
peak = next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmHWM:"))
print(json.dumps({"g": summary["outputs"][-1]["g_inner"], "rss_mb": peak / 1024}))
"""


def test_a_run_at_the_limit_stays_within_the_memory_the_docs_state():
    """docs/performance.md: 150 MB peak at 400 nodes, 90 of them Python and its libraries; 300 allowed here."""
    if not Path("/proc/self/status").exists():
        pytest.skip("needs /proc (VmHWM)")
    scene = layered(2, MAX_NODES // 2)
    proc = subprocess.run([sys.executable, "-c", RUN_AT_THE_LIMIT, json.dumps(scene)], capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["g"] > 1.0 and out["rss_mb"] < 300, out
