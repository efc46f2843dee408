"""Quickstart: the paper's single-layer HGO artery, built in code, grown, printed and plotted.

    python examples/quickstart.py [OUT_DIR]

Writes OUT_DIR/quickstart.png (a temporary folder when OUT_DIR is not given). This is the
built-in scene ``media-hgo-kg0.001`` written as Python objects (``biogrowth run
media-hgo-kg0.001`` is the same problem from the command line), with fewer nodes for speed.
"""
import sys
import tempfile
from pathlib import Path

import biogrowth as bg
from biogrowth.plotting import plot_history

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="biogrowth-quickstart-"))
out.mkdir(parents=True, exist_ok=True)

# The media of a rabbit carotid (Holzapfel 2004): radii in mm, moduli in kPa, fibres at +-29 deg.
# Growth energy and dissipation in the MPa reading of the paper (docs/reproducing.md):
# kappa_g = 0.001 MPa = 1 kPa, K = 0.03 MPa = 30 kPa.
media = bg.Layer(
    inner_radius=0.71, outer_radius=0.97,
    elastic=bg.HGO(mu=3.0, k1=2.36, k2=0.84, fiber_angles=(29.0, -29.0)),
    growth_energy=bg.QuadraticGrowthEnergy(kappa_g=1.0),
    dissipation=bg.QuadraticDissipation(K=30.0),
    name="media",
)
artery = bg.Artery([media])

# Pressure (kPa) ramps to p0 = mu + k1 = 5.36 (normotensive, t = 5), then to 1.25 p0
# (hypertensive, t = 10) and is held. The axial stretch is 1 until t = 5; from then on the
# axial force reached at t = 5 is held.
protocol = bg.Protocol(pressure=[[0, 0.0], [5, 5.36], [10, 6.70], [20, 6.70]],
                       axial={"stretch": 1.0, "force_control_from": 5.0})

# The set point of growth is frozen at t = 5; growth starts at t = 10.
sim = bg.Simulation(artery, protocol, homeostatic_time=5.0, onset_time=10.0,
                    output_times=[5.0, 10.0, 20.0], nodes_per_layer=10, rtol=1e-6)
history = sim.run(20.0)

print(f"{len(history)} recorded states, {sim.steps} steps in {sim.wall_time:.2f} s")
print(f"{'t':>5} {'g(R_i)':>9} {'g(R_o)':>9} {'thickness (mm)':>15}")
for t in (5.0, 10.0, 20.0):
    g = history.at(t, "g")                     # the growth factor at every node, R_i to R_o
    print(f"{t:5g} {g[0]:9.5f} {g[-1]:9.5f} {float(history.at(t, 'thickness')):15.5f}")

# The grown state, solved directly (no time stepping; independent of K).
steady = sim.steady_state()
print(f"steady  {steady['g'][0]:9.5f} {steady['g'][-1]:9.5f} {steady['thickness']:15.5f}")

history.meta["output_times"] = [5.0, 10.0, 20.0]   # the times the hoop-stress panel shows
plot_history(history, title="single-layer HGO artery").savefig(out / "quickstart.png", dpi=110)
print(f"wrote {out / 'quickstart.png'}")
