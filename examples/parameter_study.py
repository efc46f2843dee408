"""A parameter study over kappa_g: the grown steady state, without time stepping through growth.

    python examples/parameter_study.py [OUT_DIR]

All kappa_g values are one Simulation: a list of arteries, one per value (the variants of the
study, evaluated together in every numpy call). It is advanced to the onset of growth
(equilibria only; nothing grows before onset, and the set point is frozen at t = 5), then
``Simulation.steady_state()`` solves the grown equilibrium of every variant directly by Newton.
The steady state does not depend on the dissipation modulus K, which the last lines check.
Writes OUT_DIR/parameter_study.csv (a temporary folder when OUT_DIR is not given).
"""
import csv
import sys
import tempfile
from pathlib import Path

import biogrowth as bg

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="biogrowth-study-"))
out.mkdir(parents=True, exist_ok=True)

PROTOCOL = bg.Protocol([[0, 0.0], [5, 5.36], [10, 6.70], [20, 6.70]],
                       {"stretch": 1.0, "force_control_from": 5.0})


def artery(kappa_g, K=30.0):
    media = bg.Layer(0.71, 0.97, bg.HGO(mu=3.0, k1=2.36, k2=0.84, fiber_angles=(29.0, -29.0)),
                     bg.QuadraticGrowthEnergy(kappa_g=kappa_g), bg.QuadraticDissipation(K=K), name="media")
    return bg.Artery([media])


def simulation(arteries):
    return bg.Simulation(arteries, PROTOCOL, homeostatic_time=5.0, onset_time=10.0, nodes_per_layer=10, rtol=1e-6)


KAPPAS = (100.0, 10.0, 1.0, 0.1, 0.01)                 # kPa (the paper's 0.1 and 0.001 MPa among them)
sim = simulation([artery(k) for k in KAPPAS])          # one variant per kappa_g, all advanced together
normotensive = sim.advance(5.0)                         # one State per variant: values by name, at t = 5
sim.advance(10.0)                                       # onset: the hypertensive load is on
grown = sim.steady_state()                              # the grown equilibria under the load of t = 10
rows = [{"kappa_g_kPa": k, "g_inner": gr["g"][0], "g_outer": gr["g"][-1], "thickness_mm": gr["thickness"],
         "thickness_vs_normotensive": gr["thickness"] / nt["thickness"], "hoop_inner_kPa": gr["sigma_tt"][0]}
        for k, gr, nt in zip(KAPPAS, grown, normotensive)]

print(f"{'kappa_g (kPa)':>13} {'g(R_i)':>8} {'g(R_o)':>8} {'thickness (mm)':>15} {'/ normotensive':>15} "
      f"{'hoop(R_i) (kPa)':>16}")
for r in rows:
    print(f"{r['kappa_g_kPa']:13g} {r['g_inner']:8.4f} {r['g_outer']:8.4f} {r['thickness_mm']:15.5f} "
          f"{r['thickness_vs_normotensive']:15.3f} {r['hoop_inner_kPa']:16.2f}")

with open(out / "parameter_study.csv", "w", newline="") as fh:
    writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)

# the steady state is independent of K (MODEL.md §7): a hundred times less dissipation, same state
g_fast = simulation(artery(1.0, K=0.3)).steady_state(t=20.0)["g"]   # t given: no need to advance first
g_slow = next(r for r in rows if r["kappa_g_kPa"] == 1.0)["g_inner"]
print(f"kappa_g = 1 kPa, K = 0.3 instead of 30 kPa: g(R_i) = {g_fast[0]:.10f} vs {g_slow:.10f}")
assert abs(g_fast[0] - g_slow) < 1e-8
print(f"wrote {out / 'parameter_study.csv'}")
