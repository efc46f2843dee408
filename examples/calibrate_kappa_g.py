"""Fit kappa_g to a 20 % thickening: thickness at t = 20 over thickness at t = 5 = 1.20.

    python examples/calibrate_kappa_g.py [OUT_DIR]

The single-layer HGO artery (the built-in scene media-hgo-kg0.001, with kappa_g = 1 kPa
thickening by 21 %) is fitted in two stages, both with ``biogrowth.calibrate``:

1. cheap: the grown steady state under the load of t = 20, solved directly by Newton (no time
   stepping), over the normotensive thickness at t = 5 -- a fraction of a second per model run;
2. exact: the time-stepped run to t = 20, started from the stage-1 value. At t = 20 the artery
   has all but reached its steady state, so this converges in a couple of runs.

Writes OUT_DIR/calibration.json (a temporary folder when OUT_DIR is not given). About 10 s.
"""
import json
import sys
import tempfile
import time
from pathlib import Path

from biogrowth.studies import calibrate, thickening

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="biogrowth-calibrate-"))
out.mkdir(parents=True, exist_ok=True)

SCENE = "media-hgo-kg0.001"
SETTINGS = {"run.nodes_per_layer": 8, "run.rtol": 1e-6}      # coarser than the scene's 12 nodes: quick
RATIO = 1.20

start = time.perf_counter()
steady = calibrate(SCENE, {"kappa_g": {"initial": 1.0, "bounds": (1e-3, 1e3)}},
                   [thickening(RATIO, t="steady", t_ref=5.0)], overrides=SETTINGS)
print(f"stage 1, steady state ({time.perf_counter() - start:.1f} s):")
print(steady.summary())

start = time.perf_counter()
transient = calibrate(SCENE, {"kappa_g": steady.parameters["kappa_g"]},
                      [thickening(RATIO, t=20.0, t_ref=5.0)], overrides=SETTINGS, xtol=1e-10, ftol=1e-10)
print(f"stage 2, time-stepped to t = 20 ({time.perf_counter() - start:.1f} s):")
print(transient.summary())

kappa_g = transient.parameters["kappa_g"]
print(f"kappa_g = {kappa_g:.6g} kPa gives thickness(20) / thickness(5) = {transient.model[0]:.6f} "
      f"(steady-state estimate {steady.parameters['kappa_g']:.6g} kPa)")
print("one target, one parameter: dof = 0, so no standard error; the sensitivity d log(ratio) / d log(kappa_g) "
      f"= {transient.sensitivities[transient.targets[0].label]['kappa_g']:.4f} says how weakly the thickening "
      "pins kappa_g down")
assert abs(transient.model[0] - RATIO) < 1e-6
assert abs(kappa_g / steady.parameters["kappa_g"] - 1) < 1e-3

(out / "calibration.json").write_text(json.dumps({"steady": steady.to_dict(), "transient": transient.to_dict()},
                                                 indent=2))
print(f"wrote {out / 'calibration.json'}")
