"""The opening angle through the paper's hypertension scenes (MODEL.md §12); prints a Markdown table.

Run from the repository root:  python docs/scripts/residual_stress.py
For each scene: the cut-state opening angle at the normotensive (t = 5), hypertensive (t = 10)
and grown (t = 20) states, its value farthest from the hypertensive one during growth and when
(on 2,001 times of t in [10, 20], the growth field interpolated by the run's dense output), and at
the grown steady state. Nothing is tuned: the built-in scenes as shipped, the single-layer one
with an opening angle of 160 degrees given as input, and paper scenes growing in chosen
directions (MODEL.md §11).
"""
from __future__ import annotations

import time

import numpy as np

import biogrowth as bg
from biogrowth.residual import CutState
from biogrowth.scene import execute, load_scene

#: (label, built-in scene, growth.directions to set or None, opening angle to give or None)
ISOTROPIC = [(f"`{name}`", name, None, None) for name in (
    "media-hgo-kg0.1", "media-hgo-kg0.001", "media-neohookean-kg0.1", "media-neohookean-kg0.001", "fig6-two-layers",
    "fig7-omega1", "fig7-omega2", "fig7-omega2-linear", "fig7-gradient")] + [
    ("`media-hgo-kg0.001`, `opening_angle: 160`", "media-hgo-kg0.001", None, 160.0)]
ANISOTROPIC = [
    ("`media-hgo-kg0.1-rtz`", "media-hgo-kg0.1-rtz", None, None),
    ("`media-hgo-kg0.1`, `directions: [t, z]`", "media-hgo-kg0.1", ["t", "z"], None),
    ("`media-hgo-kg0.1`, `directions: [t]`", "media-hgo-kg0.1", ["t"], None),
    ("`media-hgo-kg0.1`, `directions: [r]`", "media-hgo-kg0.1", ["r"], None),
    ("`media-hgo-kg0.001-tz`", "media-hgo-kg0.001-tz", None, None),
    ("`media-hgo-kg0.001`, `directions: [t]`", "media-hgo-kg0.001", ["t"], None),
    ("`media-hgo-kg0.001`, `directions: [r, t, z]`", "media-hgo-kg0.001", ["r", "t", "z"], None),
    ("`media-neohookean-kg0.1`, `directions: [r, t, z]`", "media-neohookean-kg0.1", ["r", "t", "z"], None),
    ("`fig6-two-layers`, `directions: [t, z]`", "fig6-two-layers", ["t", "z"], None),
]


def scene(name, directions, alpha):
    d = load_scene(name).to_dict()
    if directions is not None:
        d["growth"]["directions"] = directions
    if alpha is not None:
        d["layers"][0]["opening_angle"] = alpha
        del d["layers"][0]["eigenstrain"]["omega2"]
    d["run"].update(opening_angle=True, steady_state=True, output_times=[5.0, 10.0, 20.0])
    return d


def row(name, directions, alpha):
    """The table's cells: the angles at t = 5, 10, the extreme during growth (at t), t = 20, steady."""
    try:
        summary, history, sim, _ = execute(scene(name, directions, alpha))
    except bg.GrowthRunawayError as err:
        return [f"growth runs away: {err.quantity} collapses at t = {err.time:.2f} (MODEL.md §11)"]
    at = {r["t"]: r["opening_angle"] for r in summary["outputs"]}
    model = sim.model
    components = ["g"] if model.growth_kinematics.isotropic else [f"g_{a}" for a in model.growth_kinematics.components]
    times = np.linspace(10.0, 20.0, 2001)
    g = np.array([[history.at(t, c) for c in components] for t in times])
    angles = CutState(model).solve(g, model.growth_laws(20.0)).opening_angle
    k = int(np.argmax(np.abs(angles - at[10.0])))
    return [at[5.0], at[10.0], f"{fmt(angles[k])} ({times[k]:.3f})", at[20.0], summary["steady_state"]["opening_angle"]]


def fmt(a):
    """Degrees to 0.01 (a rounding error is not a sign: -0.00 is 0.00)."""
    return f"{a:.2f}".replace("-0.00", "0.00")


def table(cases):
    lines = ["| scene | t = 5 | t = 10 | extreme during growth (at t) | t = 20 | grown steady state |",
             "|---|---|---|---|---|---|"]
    for label, name, directions, alpha in cases:
        cells = row(name, directions, alpha)
        if len(cells) == 1:
            lines.append(f"| {label} | {cells[0]} | | | | |")
        else:
            lines.append("| " + " | ".join([label] + [c if isinstance(c, str) else fmt(c) for c in cells]) + " |")
    return "\n".join(lines)


def main():
    start = time.perf_counter()
    print("Isotropic growth (degrees):\n")
    print(table(ISOTROPIC))
    print("\nAnisotropic growth (degrees):\n")
    print(table(ANISOTROPIC))
    print(f"\n(computed in {time.perf_counter() - start:.1f} s)")


if __name__ == "__main__":
    main()
