"""Two layers: media and adventitia composed in code; the thickness history of each layer.

    python examples/two_layer.py [OUT_DIR]

The built-in scene ``fig6-two-layers`` (paper Fig. 6) written as Python objects. Writes
OUT_DIR/two_layer.png, OUT_DIR/two_layer.csv and OUT_DIR/two_layer.npz (a temporary folder
when OUT_DIR is not given).
"""
import sys
import tempfile
from pathlib import Path

import biogrowth as bg
from biogrowth.plotting import plot_history

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="biogrowth-two-layer-"))
out.mkdir(parents=True, exist_ok=True)

# the same growth energy and dissipation in both layers (kPa; the MPa reading of the paper)
growth, dissipation = bg.QuadraticGrowthEnergy(kappa_g=1.0), bg.QuadraticDissipation(K=30.0)
media = bg.Layer(0.71, 0.97, bg.HGO(mu=3.0, k1=2.36, k2=0.84, fiber_angles=(29.0, -29.0)),
                 growth, dissipation, name="media")
adventitia = bg.Layer(0.97, 1.10, bg.HGO(mu=0.3, k1=0.56, k2=0.71, fiber_angles=(62.0, -62.0)),
                      growth, dissipation, name="adventitia")
artery = bg.Artery([media, adventitia])          # inside out; each layer starts where the last ends

protocol = bg.Protocol([[0, 0.0], [5, 5.36], [10, 6.70], [20, 6.70]],
                       {"stretch": 1.0, "force_control_from": 5.0})
sim = bg.Simulation(artery, protocol, homeostatic_time=5.0, onset_time=10.0,
                    output_times=[5.0, 10.0, 20.0], nodes_per_layer=10, rtol=1e-6)
history = sim.run(20.0)

# Per-layer quantities: "thickness:<layer name>" is a time series; history.slices[k] picks the
# nodes of layer k out of a field such as "g" (an interface node appears once in each layer).
print(f"{'t':>5} " + " ".join(f"{name + ' thickness':>22} {name + ' g':>18}" for name in history.layers))
for t in (5.0, 10.0, 20.0):
    cells = []
    for name, nodes in zip(history.layers, history.slices):
        g = history.at(t, "g")[nodes]                 # history.at(t, name): the value at time t
        cells.append(f"{float(history.at(t, 'thickness:' + name)):19.5f} mm {g.min():8.5f}..{g.max():.5f}")
    print(f"{t:5g} " + " ".join(cells))

for name in history.layers:
    series = history["thickness:" + name]           # the whole time series, one value per state
    change = series[-1] / history.at(5.0, "thickness:" + name) - 1
    print(f"{name}: thickness {change:+.1%} from t = 5 (normotensive) to t = 20")

history.meta["output_times"] = [5.0, 10.0, 20.0]
plot_history(history, title="media + adventitia").savefig(out / "two_layer.png", dpi=110)
history.to_csv(out / "two_layer.csv")            # a spreadsheet opens it
history.save(out / "two_layer.npz")              # bg.History.load(...) reads it back losslessly
print(f"wrote {out / 'two_layer.png'}, two_layer.csv, two_layer.npz")
