"""A new elastic law: Mooney-Rivlin, written once as a class and once as a plain function.

    python examples/new_law.py [OUT_DIR]

1. ``MooneyRivlin`` subclasses ``biogrowth.ElasticEnergy``: it supplies the energy ``W`` and its
   derivatives ``W_i = dW/dI_i`` and ``W_ij`` in the invariants I1..I9. That is all the solver
   needs; stress, driving force and tangents follow from the chain rule in biogrowth.
2. ``biogrowth.register_law`` makes ``law: mooney-rivlin`` usable in scene files and dicts.
3. ``biogrowth.Monoclinic(lambda I: ...)`` builds the same law from the energy alone
   (derivatives by complex step and finite differences); both give the same grown state.

Writes OUT_DIR/new_law.json (the run_scene summary); a temporary folder when OUT_DIR is not given.
"""
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

import biogrowth as bg

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="biogrowth-new-law-"))
out.mkdir(parents=True, exist_ok=True)


class MooneyRivlin(bg.ElasticEnergy):
    """Incompressible Mooney-Rivlin solid, ``W = c1 (I1 - 3) + c2 (I2 - 3)``; ``c1 > 0``, ``c2 >= 0`` in kPa.

    Isotropic: no fibre angles, so I4..I9 are never computed for it.
    """

    law = "mooney-rivlin"            # the name it is written back under (Scene.to_dict)

    def __init__(self, c1: float, c2: float = 0.0):
        # the constructor enforces the physical rules, so a law built in Python and one read
        # from a scene obey the same ones; key= lets the scene reader name the path of the key
        if not np.isfinite(c1) or c1 <= 0:
            raise bg.InvalidInputError(f"c1 must be finite and positive; got {c1!r}", key="c1")
        if not np.isfinite(c2) or c2 < 0:
            raise bg.InvalidInputError(f"c2 must be finite and non-negative; got {c2!r}", key="c2")
        self.c1, self.c2 = float(c1), float(c2)

    # I has shape (9, *points): row k is invariant I_{k+1}
    def energy(self, I):
        return self.c1 * (I[0] - 3.0) + self.c2 * (I[1] - 3.0)

    def gradient(self, I):                      # W_i, shape (9, *points)
        W = np.zeros_like(I, dtype=float)
        W[0], W[1] = self.c1, self.c2
        return W

    def hessian(self, I):                       # W_ij, shape (9, 9, *points): zero, W is linear in I
        return np.zeros((9,) + np.shape(I))

    def parameters(self):                       # the constructor arguments, as a scene writes them
        return {"c1": self.c1, "c2": self.c2}


bg.register_law("elastic", "mooney-rivlin", MooneyRivlin)

C1, C2 = 1.2, 0.3
scene = {
    "name": "media-mooney-rivlin",
    "layers": [{
        "name": "media", "inner_radius": 0.71, "outer_radius": 0.97,
        "elastic": {"law": "mooney-rivlin", "c1": C1, "c2": C2},
        "growth_energy": {"law": "quadratic", "kappa_g": 1.0},
        "dissipation": {"law": "quadratic", "K": 30.0},
    }],
    # an isotropic tube has a limit point near 2 (c1 + c2) ln(Ro/Ri) = 0.94 kPa: stay below it
    "loading": {"pressure": [[0, 0.0], [5, 0.6], [10, 0.75], [20, 0.75]],
                "axial": {"stretch": 1.0, "force_control_from": 5.0}},
    "growth": {"homeostatic_time": 5.0, "onset_time": 10.0},
    "run": {"end_time": 20.0, "output_times": [5.0, 10.0, 20.0], "steady_state": True,
            "rtol": 1e-6, "nodes_per_layer": 8},
}

# a bad parameter is refused with the key path and the rule
bad = json.loads(json.dumps(scene))
bad["layers"][0]["elastic"]["c1"] = -1.0
try:
    bg.load_scene(bad)
except bg.InvalidInputError as err:
    print(f"refused: {err}")

summary = bg.run_scene(scene)
(out / "new_law.json").write_text(json.dumps(summary, indent=2))
print(f"{'t':>5} {'g_inner':>9} {'g_outer':>9} {'thickness':>10}")
for row in summary["outputs"]:
    print(f"{row['t']:5g} {row['g_inner']:9.5f} {row['g_outer']:9.5f} {row['thickness']:10.5f}")

# The same law from its energy alone, in code (a Monoclinic law takes a Python function, so it
# is built in Python rather than named in a scene file). I.I1 ... I.I9 are the invariants.
energy_only = bg.Monoclinic(lambda I: C1 * (I.I1 - 3.0) + C2 * (I.I2 - 3.0), name="mooney-rivlin")
objects = bg.load_scene(scene)                         # the scene's Artery, Protocol and settings
layer = objects.artery.layers[0]
artery = bg.Artery([bg.Layer(layer.inner_radius, layer.outer_radius, energy_only, layer.growth_energy,
                             layer.dissipation, name=layer.name)])
sim = bg.Simulation(artery, objects.protocol, homeostatic_time=objects.growth.homeostatic_time,
                    onset_time=objects.growth.onset_time, nodes_per_layer=objects.run.nodes_per_layer,
                    rtol=objects.run.rtol)
# Compare the grown steady states (sim.run(20.0) works too, but a Monoclinic law is slower: its
# Hessian costs 18 evaluations of the complex-step gradient, i.e. 162 of the energy).
steady = sim.steady_state(t=20.0)
ref = summary["steady_state"]
print(f"steady state, subclass:   g_inner {ref['g_inner']:.8f}, g_outer {ref['g_outer']:.8f}, "
      f"thickness {ref['thickness']:.8f}")
print(f"steady state, Monoclinic: g_inner {steady['g'][0]:.8f}, g_outer {steady['g'][-1]:.8f}, "
      f"thickness {steady['thickness']:.8f}")
diff = max(abs(steady["g"][0] - ref["g_inner"]), abs(steady["g"][-1] - ref["g_outer"]))
print(f"largest difference in g between the two routes: {diff:.1e}")
assert diff < 1e-8, "the subclass and the energy-only law should give the same grown state"
print(f"wrote {out / 'new_law.json'}")
