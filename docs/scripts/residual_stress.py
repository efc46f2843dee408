"""The opening angle through the paper's hypertension scenes (MODEL.md §12); prints a Markdown table.

Run from the repository root:  python docs/scripts/residual_stress.py
For each scene: the cut-state opening angle at the normotensive (t = 5), hypertensive (t = 10)
and grown (t = 20) states, its largest value during growth and when (on 2,001 times of
t in [10, 20], the growth field interpolated by the run's dense output), and at the grown
steady state. Nothing is tuned: the built-in scenes as shipped, plus the single-layer one with
an opening angle of 160 degrees given as input.
"""
from __future__ import annotations

import time

import numpy as np

import biogrowth as bg
from biogrowth.residual import CutState
from biogrowth.scene import execute, load_scene

SCENES = {
    "media-hgo-kg0.1": "HGO media, kappa_g = 100 kPa",
    "media-hgo-kg0.001": "HGO media, kappa_g = 1 kPa",
    "media-neohookean-kg0.1": "neo-Hookean media, kappa_g = 100 kPa",
    "media-neohookean-kg0.001": "neo-Hookean media, kappa_g = 1 kPa",
    "fig6-two-layers": "two layers (HGO), kappa_g = 1 kPa",
    "fig7-omega1": "HGO media, omega1 = 0.1",
    "fig7-omega2": "HGO media, omega2 = 0.1",
    "fig7-omega2-linear": "HGO media, omega2 = -1.9 + 1.54 R",
    "fig7-gradient": "HGO media, kappa_hat = 0.1 kPa mm^2",
}
OPENED = "media-hgo-kg0.001 + opening_angle 160"


def scene(name):
    if name != OPENED:
        return name
    d = load_scene("media-hgo-kg0.001").to_dict()
    d["name"] = "media-hgo-kg0.001-opening160"
    d["layers"][0]["opening_angle"] = 160.0
    del d["layers"][0]["eigenstrain"]["omega2"]
    return d


def row(name):
    d = load_scene(scene(name)).to_dict()
    d["run"].update(opening_angle=True, steady_state=True, output_times=[5.0, 10.0, 20.0])
    summary, history, sim, _ = execute(d)
    at = {r["t"]: r["opening_angle"] for r in summary["outputs"]}
    times = np.linspace(10.0, 20.0, 2001)
    g = np.array([history.at(t, "g") for t in times])
    model = sim.model
    angles = CutState(model).solve(g[:, None], model.growth_laws(20.0)).opening_angle
    k = int(np.argmax(np.abs(angles - at[10.0])))
    return at[5.0], at[10.0], angles[k], times[k], at[20.0], summary["steady_state"]["opening_angle"]


def main():
    start = time.perf_counter()
    print("| scene | t = 5 | t = 10 | extreme during growth (at t) | t = 20 | grown steady state |")
    print("|---|---|---|---|---|---|")
    for name in list(SCENES) + [OPENED]:
        a5, a10, peak, t_peak, a20, steady = row(name)
        label = f"`{name}`" if name in SCENES else "`media-hgo-kg0.001`, `opening_angle: 160`"
        print(f"| {label} | {a5:.2f} | {a10:.2f} | {peak:.2f} ({t_peak:.3f}) | {a20:.2f} | {steady:.2f} |")
    print(f"\n(degrees; computed in {time.perf_counter() - start:.1f} s)")


if __name__ == "__main__":
    main()
