"""An opening angle against an independent code: biogrowth against pyMechT (MODEL.md §12).

The paper's media layer (HGO, mu = 3, k1 = 2.36 kPa, k2 = 0.84, fibres at +-29 degrees; MODEL.md
§9) and the two-layer wall (the adventitia at +-62 degrees), every layer given the opening angle
160 degrees, not grown, inflated at the axial stretches 1.0 and 1.5: the inner radius for each
pressure (pressure control) and the axial force of the wall, ``N = 2 pi Int sigma_zz r dr``.

pyMechT (``TubeInflation``, ``LayeredTube``) takes the opening angle as the angle of the
stress-free sector whose radii are the given ones, as biogrowth does: its ``MatModel('nh', 'hgo')``
is biogrowth's HGO without a tension cut-off. It gives no axial force; it is integrated here from
its Cauchy stress profile (``cauchy_stress``, composite Simpson in r over 201 points per layer).
pyMechT solves with scipy's ``root`` and ``quad`` at their default tolerances (~1.5e-8), which
bounds the agreement; the pressure pyMechT computes at biogrowth's radii is reported too.

    pip install pymecht "pyDOE==0.3.8"       # not a dependency of biogrowth (pyMechT brings torch)
    python benchmarks/opening_angle_pymecht.py

Writes ``benchmarks/results/opening_angle_pymecht.csv`` and prints the agreement.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
from scipy.integrate import simpson

import biogrowth as bg
from biogrowth.mechanics import Model
from biogrowth.protocol import Load

ALPHA = 160.0                                     # degrees
STRETCHES = (1.0, 1.5)
PRESSURES = (0.0, 1.0, 2.0, 4.0, 5.36, 6.7, 8.0, 10.0, 12.0)      # kPa
LAYERS = {"media": (0.71, 0.97, 3.0, 2.36, 0.84, 29.0), "adventitia": (0.97, 1.10, 0.3, 0.56, 0.71, 62.0)}
NODES = 16
OUT = Path(__file__).resolve().parent / "results" / "opening_angle_pymecht.csv"


def biogrowth_curve(names, lam):
    """``(r_i, N)`` for each pressure: the equilibrium of the ungrown wall (MODEL.md §5)."""
    layers = [bg.Layer(a, b, bg.HGO(mu, k1, k2, (gam, -gam)), bg.QuadraticGrowthEnergy(1.0, 0.0),
                       bg.QuadraticDissipation(30.0), name=name, opening_angle=ALPHA)
              for name, (a, b, mu, k1, k2, gam) in ((n, LAYERS[n]) for n in names)]
    model = Model(bg.Artery(layers), NODES)
    laws = model.growth_laws(0.0)
    g = np.ones((1, model.grid.size))           # the growth unknowns (isotropic: one per node)
    guess, out = (layers[0].inner_radius ** 2, lam), []
    for p in PRESSURES:
        fl = model.solve(g, Load(p, 0.0, "stretch", lam, 0.0), laws, guess)
        guess = (fl.s, lam)
        out.append((float(fl.r_i), float(fl.N)))
    return out


def pymecht_sample(names, lam):
    import pymecht as pmt

    samples, params = [], {}
    for i, name in enumerate(names):
        a, b, mu, k1, k2, gam = LAYERS[name]
        mat = pmt.MatModel("nh", "hgo")
        c, s = math.cos(math.radians(gam)), math.sin(math.radians(gam))
        mat.models[1].fiber_dirs = [np.array([0.0, c, s]), np.array([0.0, c, -s])]    # (r, theta, z)
        sample = pmt.TubeInflation(mat, disp_measure="radius", force_measure="pressure")
        p = {"Ri": a, "thick": b - a, "omega": math.radians(ALPHA), "L0": 1.0, "lambdaZ": lam,
             "mu_0": mu, "k3_1": k1, "k4_1": k2}
        samples.append(sample)
        params[i] = p
    if len(samples) == 1:
        return samples[0], params[0]
    tube = pmt.LayeredTube(*samples)
    return tube, {f"{k}_layer{i}": v for i, p in params.items() for k, v in p.items()}


def pymecht_force(sample, params, r_i, names, lam):
    """``N = 2 pi Int sigma_zz r dr`` from pyMechT's stress profile (Simpson in r within each layer)."""
    n = 201
    _, stresses = sample.cauchy_stress(np.array([r_i]), params, n=n)
    zz = np.array([s[2, 2] for s in stresses])
    total, r_in = 0.0, r_i
    for k, name in enumerate(names):
        a, b = LAYERS[name][:2]
        k_sector = 2 * math.pi / (2 * math.pi - math.radians(ALPHA))
        R = a + np.linspace(0.0, 1.0, n) * (b - a)
        r = np.sqrt((R ** 2 - a ** 2) / (k_sector * lam) + r_in ** 2)
        total += 2 * math.pi * simpson(zz[k * n:(k + 1) * n] * r, x=r)
        r_in = r[-1]
    return total


def main():
    rows = []
    for names in (["media"], ["media", "adventitia"]):
        for lam in STRETCHES:
            ours = biogrowth_curve(names, lam)
            sample, params = pymecht_sample(names, lam)
            theirs = sample.force_controlled(np.array(PRESSURES), params, x0=ours[0][0])
            for p, (r_b, N_b), r_p in zip(PRESSURES, ours, np.atleast_1d(theirs)):
                r_p = float(r_p)
                N_p = pymecht_force(sample, params, r_p, names, lam)
                P_at_ours = float(np.atleast_1d(sample.disp_controlled(np.array([r_b]), params))[0])
                rows.append({"wall": "+".join(names), "lam": lam, "p_i": p, "r_i_biogrowth": r_b, "r_i_pymecht": r_p,
                             "rel_diff_r_i": abs(r_b - r_p) / r_p, "N_biogrowth": N_b, "N_pymecht": N_p,
                             "rel_diff_N": abs(N_b - N_p) / max(abs(N_p), 1e-300),
                             "pymecht_pressure_at_biogrowth_r_i": P_at_ours})
    OUT.parent.mkdir(exist_ok=True)
    with open(OUT, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"{'wall':18s} {'lam':>4s} {'p_i':>6s} {'r_i biogrowth':>15s} {'r_i pyMechT':>15s} {'rel':>8s} "
          f"{'N biogrowth':>13s} {'N pyMechT':>13s} {'rel':>8s} {'P_pymecht(r_i)-p':>17s}")
    for r in rows:
        print(f"{r['wall']:18s} {r['lam']:4.1f} {r['p_i']:6.2f} {r['r_i_biogrowth']:15.10f} {r['r_i_pymecht']:15.10f} "
              f"{r['rel_diff_r_i']:8.1e} {r['N_biogrowth']:13.8f} {r['N_pymecht']:13.8f} {r['rel_diff_N']:8.1e} "
              f"{r['pymecht_pressure_at_biogrowth_r_i'] - r['p_i']:17.2e}")
    for wall in sorted({r["wall"] for r in rows}):
        sel = [r for r in rows if r["wall"] == wall]
        print(f"{wall}: max relative difference in r_i {max(r['rel_diff_r_i'] for r in sel):.2e}, "
              f"in N {max(r['rel_diff_N'] for r in sel):.2e}; pyMechT's pressure at biogrowth's r_i within "
              f"{max(abs(r['pymecht_pressure_at_biogrowth_r_i'] - r['p_i']) for r in sel):.2e} kPa")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
