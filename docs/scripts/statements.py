"""Evaluate the statements of MODEL.md §10 with biogrowth's public API: the table of
docs/formulation.md §8 (with the energy balance after it) and its copy in docs/reproducing.md.

Run from the repository root:

    python docs/scripts/statements.py            # rewrite both blocks in the docs
    python docs/scripts/statements.py --check    # compare them with the docs instead, exit 1 with a
                                                 # diff where they differ (tests/test_docs.py runs it)

Reading of units: MPa (MODEL.md §8.8), i.e. kappa_g in kPa = 1000 x the paper's number, K = 30 kPa.
Nothing here is tuned: every case is the paper's data with one parameter changed.
"""
from __future__ import annotations

import copy
import difflib
import sys
import time
from pathlib import Path
from importlib import resources

import numpy as np
import yaml
from scipy.optimize import brentq

import biogrowth as bg
from biogrowth.mechanics import Model
from biogrowth.protocol import Load

T0 = time.perf_counter()
BASE = yaml.safe_load(resources.files("biogrowth.scenes").joinpath("media-hgo-kg0.001.yaml").read_text())
MEDIA = dict(mu=3.0, k1=2.36, k2=0.84, angles=(29.0, -29.0))
ROWS = []


def scene(kappa_g=1.0, p0=None, dp0=None, elastic=None, layers=None, omega1=0.0, omega2=0.0,
          kappa_hat=0.0, nodes=12, end=20.0, outputs=(5.0, 10.0, 20.0)):
    d = copy.deepcopy(BASE)
    d["name"] = "statement"
    if layers is None:
        lay = d["layers"][0]
        if elastic is not None:
            lay["elastic"] = elastic
        lay["growth_energy"] = {"law": "quadratic", "kappa_g": kappa_g, "kappa_hat": kappa_hat}
        lay["eigenstrain"] = {"omega1": omega1, "omega2": omega2}
    else:
        d["layers"] = layers
    p0 = 5.36 if p0 is None else p0
    dp0 = 0.25 * p0 if dp0 is None else dp0
    d["loading"]["pressure"] = [[0, 0.0], [5, p0], [10, p0 + dp0], [max(20.0, end), p0 + dp0]]
    d["run"].update(end_time=end, output_times=list(outputs), nodes_per_layer=nodes)
    return d


def hgo(mu=3.0, k1=2.36, k2=0.84, angles=(29.0, -29.0)):
    return {"law": "hgo", "mu": mu, "k1": k1, "k2": k2, "fiber_angles": list(angles)}


def steady(d, t=20.0):
    """Grown steady state at the load of time t (independent of K)."""
    return bg.load_scene(d).simulation().steady_state(t)


def run(d):
    sim = bg.load_scene(d).simulation()
    h = sim.run(d["run"]["end_time"])
    return sim, h


def at(h, t):
    return int(np.flatnonzero(h.t == t)[-1])


def gio(state):
    return f"{state['g'][0]:.4f}/{state['g'][-1]:.4f}"


def row(statement, computed, verdict):
    ROWS.append((statement, computed, verdict))


# ---------------------------------------------------------------- 1. saturation
sim, h = run(scene(1.0))
k20 = at(h, 20.0)
ss = sim.steady_state(20.0)
k15 = int(np.argmin(abs(h.t - 15.0)))
row("Growth saturates without any cap",
    f"kappa_g = 1 kPa: g(R_i) = {h['g'][k15][0]:.5f} at t = {h.t[k15]:.2f}, {h['g'][k20][0]:.5f} at t = 20, "
    f"steady state {ss['g'][0]:.5f}; max gdot(20) = {np.abs(h['gdot'][k20]).max():.1e}",
    "held")
H_LOW = h

# ---------------------------------------------------------------- 2. kappa_g sweep (steady states)
kgs = [100.0, 10.0, 1.0, 0.1, 0.01]
gs = {kg: steady(scene(kg)) for kg in kgs}
txt = ", ".join(f"{kg:g}: {gs[kg]['g'][0]:.4f}" for kg in kgs)
mono = all(gs[a]["g"][0] < gs[b]["g"][0] for a, b in zip(kgs, kgs[1:]))
d1, d01 = gs[1.0]["g"][0] - gs[0.1]["g"][0], gs[0.1]["g"][0] - gs[0.01]["g"][0]
row("Lower kappa_g grows more, saturating below about 0.001 (MPa reading: 1 kPa)",
    f"steady g(R_i) for kappa_g (kPa) {txt}; change 1 -> 0.1: {abs(d1):.2e}, 0.1 -> 0.01: {abs(d01):.2e}",
    "held" if mono and abs(d01) < 0.1 * (gs[10.0]["g"][0] - gs[100.0]["g"][0]) else "partly")

# ---------------------------------------------------------------- 3. anisotropic g near 1.10
g_low = gs[1.0]
row("Anisotropic, low kappa_g: g saturates near 1.10",
    f"kappa_g = 1 kPa: g(R_i)/g(R_o) = {gio(g_low)} (t = 20 run: {H_LOW['g'][k20][0]:.4f}/{H_LOW['g'][k20][-1]:.4f})",
    "held" if abs(g_low["g"].mean() - 1.10) < 0.02 else "not held (larger)" if g_low["g"].mean() > 1.12
    else "not held (smaller)")

# ---------------------------------------------------------------- 4. isotropic
ri5_aniso = H_LOW["r_i"][at(H_LOW, 5.0)]
nh = {"law": "neo-hookean", "mu": 3.0}
art = bg.load_scene(scene(1.0, elastic=nh)).artery
model = Model(art, 12)
Ri = art.inner_radius


def ri_at(p):
    fl = model.solve(np.ones((1, model.grid.size)), Load(p, 0.0, "stretch", 1.0, 0.0),
                     [layer.growth_energy for layer in art], (Ri ** 2, 1.0))
    return fl.r_i


p_lim = 3.0 * np.log(0.97 / 0.71)
p_iso = brentq(lambda p: ri_at(p) - ri5_aniso, 1e-6, 0.999 * p_lim, xtol=1e-12)
try:
    bg.run_scene(scene(1.0, elastic=nh, p0=0.4 * 3.0, dp0=0.1 * 3.0))
    literal = "ran (unexpected)"
except bg.NoEquilibriumError as err:
    literal = str(err)
sim_i, h_i = run(scene(1.0, elastic=nh, p0=p_iso))
ss_i = sim_i.steady_state(20.0)
th = lambda hh, t: hh["thickness"][at(hh, t)]
thick_i = th(h_i, 20.0) / th(h_i, 5.0) - 1
thick_a = th(H_LOW, 20.0) / th(H_LOW, 5.0) - 1
row("Isotropic elasticity grows far more (thickening above 20 % of normotensive)",
    f"neo-Hookean mu = 3, p0 = {p_iso:.4f} kPa = {p_iso / 3:.4f} mu (r_i(5) = {ri5_aniso:.4f} mm as anisotropic), "
    f"dp0 = 0.25 p0, kappa_g = 1: g = {gio(h_i.state(at(h_i, 20.0)))} (steady {gio(ss_i)}) vs anisotropic "
    f"{gio(H_LOW.state(k20))}; thickness(20)/thickness(5) - 1 = {100 * thick_i:.1f} % vs {100 * thick_a:.1f} % anisotropic",
    (f"held for g (g - 1 about {(ss_i['g'].mean() - 1) / (g_low['g'].mean() - 1):.1f} x); thickening > 20 %: "
     + ("yes" if thick_i > 0.2 else "no") + f", but only {100 * (thick_i - thick_a):.1f} points above the anisotropic wall")
    if ss_i["g"].mean() > g_low["g"].mean() else
    ("partly (grows more, thickening < 20 %)" if ss_i["g"].mean() > g_low["g"].mean() else "not held"))
row("Literal isotropic input p0 = 0.4 mu (MODEL §8.9)",
    f"NoEquilibriumError: \"{literal}\"", "limit point reported (as MODEL §8.9 predicts)")

# ---------------------------------------------------------------- 5. thickness vs normotensive
sim_h, H_HIGH = run(scene(100.0))


def thick_summary(hh):
    k5, k10 = at(hh, 5.0), at(hh, 10.0)
    after = hh.t > 10.0
    return hh["thickness"][k5], hh["thickness"][k10], hh["thickness"][after].min(), hh["thickness"][after].max()


a5, a10, amin, amax = thick_summary(H_HIGH)
b5, b10, bmin, bmax = thick_summary(H_LOW)
row("High kappa_g: thickness rises during growth but stays below normotensive; low kappa_g: exceeds it",
    f"thickness (mm) at t = 5 / 10 / max over 10-20: kappa_g = 100: {a5:.4f} / {a10:.4f} / {amax:.4f}; "
    f"kappa_g = 1: {b5:.4f} / {b10:.4f} / {bmax:.4f}",
    ("held" if (amax > a10 and amax < a5 and bmax > b5) else
     "not held: " + ("high-kappa_g wall already thicker at t = 10 than at t = 5 (force control), "
                     if a10 > a5 else "") + ("exceeds normotensive for both" if amax > a5 and bmax > b5 else "")))

# ---------------------------------------------------------------- 6. hoop stress
def hoop(hh, t):
    s = hh["sigma_tt"][at(hh, t)]
    return s.mean(), (s.max() - s.min()) / s.mean()


h5, h10, h20 = hoop(H_LOW, 5.0), hoop(H_LOW, 10.0), hoop(H_LOW, 20.0)
row("Growth makes hoop stress more uniform but leaves it well above normotensive",
    f"kappa_g = 1: nodal mean sigma_tt (kPa) / (max-min)/mean at t = 5: {h5[0]:.2f} / {h5[1]:.3f}; "
    f"t = 10: {h10[0]:.2f} / {h10[1]:.3f}; t = 20: {h20[0]:.2f} / {h20[1]:.3f}",
    ("more uniform: " + ("yes" if h20[1] < h10[1] else "no") + "; above normotensive: "
     + ("yes" if h20[0] > h5[0] else "no") + f" ({100 * (h20[0] / h5[0] - 1):.0f} %)"))

# ---------------------------------------------------------------- 7. fibre angle, k2, dp0
ang = {a: steady(scene(1.0, elastic=hgo(angles=(a, -a)))) for a in (0.0, 29.0, 60.0)}
least = min(ang, key=lambda a: ang[a]["g"].mean())
row("Fibre angle: 29 deg grows less than 0 and 60 deg",
    "steady g(R_i)/g(R_o): " + "; ".join(f"{a:g} deg: {gio(ang[a])}" for a in ang),
    "held" if least == 29.0 else f"not held (least growth at {least:g} deg)")
k2s = {k: steady(scene(1.0, elastic=hgo(k2=k))) for k in (0.0084, 0.084, 0.84)}
kk = sorted(k2s)
dec = all(k2s[a]["g"].mean() > k2s[b]["g"].mean() for a, b in zip(kk, kk[1:]))
row("Larger k2 grows less",
    "steady g(R_i)/g(R_o): " + "; ".join(f"k2 = {k:g}: {gio(k2s[k])}" for k in kk),
    "held" if dec else "not held")
dps = {f: steady(scene(1.0, dp0=f * 5.36)) for f in (0.1, 0.25, 0.5)}
g25, g50 = dps[0.25]["g"].mean(), dps[0.5]["g"].mean()
row("dp0 = 0.5 p0 gives about 15 % more g",
    "steady g(R_i)/g(R_o): " + "; ".join(f"{f:g} p0: {gio(dps[f])}" for f in dps)
    + f"; nodal-mean g ratio 0.5/0.25 = {g50 / g25:.4f} (+{100 * (g50 / g25 - 1):.1f} %), "
      f"(g-1) ratio = {(g50 - 1) / (g25 - 1):.3f}",
    (f"held if read as g itself (+{100 * (g50 / g25 - 1):.1f} %); "
     if abs(g50 / g25 - 1.15) < 0.03 else f"not held in g (+{100 * (g50 / g25 - 1):.1f} %); ")
    + f"g - 1 grows {(g50 - 1) / (g25 - 1):.2f} x")

# ---------------------------------------------------------------- 8. kappa_g step at fixed load
d = scene([[0.0, 100.0], [20.0, 1.0]], end=30.0, outputs=(5.0, 10.0, 20.0, 30.0))
sim_s, h_s = run(d)
gb, ga = h_s.state(at(h_s, 20.0)), h_s.state(at(h_s, 30.0))
row("A step of kappa_g 0.1 -> 0.001 (100 -> 1 kPa) at fixed load (t = 20) drives further growth",
    f"g(R_i)/g(R_o) at t = 20: {gio(gb)}, at t = 30: {gio(ga)} (steady states 100 kPa: {gio(gs[100.0])}, "
    f"1 kPa: {gio(gs[1.0])})",
    "held" if ga["g"].mean() > gb["g"].mean() + 1e-3 else "not held")

# ---------------------------------------------------------------- 9. two layers
def two_layers(kappa_g):
    gl = {"law": "quadratic", "kappa_g": kappa_g, "kappa_hat": 0.0}
    diss = {"law": "quadratic", "K": 30.0}
    return [
        {"name": "media", "inner_radius": 0.71, "outer_radius": 0.97, "elastic": hgo(),
         "growth_energy": gl, "dissipation": diss},
        {"name": "adventitia", "inner_radius": 0.97, "outer_radius": 1.10,
         "elastic": hgo(mu=0.3, k1=0.56, k2=0.71, angles=(62.0, -62.0)), "growth_energy": gl,
         "dissipation": diss},
    ]


sim2, h2 = run(scene(layers=two_layers(1.0)))
s5, s20 = h2.state(at(h2, 5.0)), h2.state(at(h2, 20.0))
sl = sim2.model.grid.slices
gm, ga_ = s20["g"][sl[0]], s20["g"][sl[1]]
tm = (s20.layer_thickness["media"] / s5.layer_thickness["media"] - 1) * 100
ta = (s20.layer_thickness["adventitia"] / s5.layer_thickness["adventitia"] - 1) * 100
row("Two layers: the adventitia grows less",
    f"kappa_g = 1, t = 20: media g {gm[0]:.4f}..{gm[-1]:.4f}, adventitia g {ga_[0]:.4f}..{ga_[-1]:.4f}",
    "held" if ga_.max() < gm.min() else "not held")
row("Two layers: media thickens, adventitia thins slightly (vs normotensive)",
    f"layer thickness t = 20 vs t = 5: media {s5.layer_thickness['media']:.4f} -> "
    f"{s20.layer_thickness['media']:.4f} mm ({tm:+.1f} %), adventitia {s5.layer_thickness['adventitia']:.4f} -> "
    f"{s20.layer_thickness['adventitia']:.4f} mm ({ta:+.1f} %)",
    ("media thickens: " + ("yes" if tm > 0 else "no") + "; adventitia thins: " + ("yes" if ta < 0 else "no")))

# ---------------------------------------------------------------- 10. eigenstrains and kappa_hat
def nonuni(s):
    """g(R_i) - g(R_o) and the nodal mean of g."""
    return s["g"][0] - s["g"][-1], s["g"].mean()


ref = nonuni(gs[1.0])
cases = {"omega2 = 0.1": dict(omega2=0.1), "omega1 = 0.1": dict(omega1=0.1),
         "omega2 = -1.9 + 1.54 R": dict(omega2={"a": -1.9, "b": 1.54})}
res = {}
for name, kw in cases.items():
    try:
        res[name] = nonuni(steady(scene(1.0, **kw)))
    except bg.BiogrowthError as err:
        res[name] = str(err)


def fmt(v):
    return v if isinstance(v, str) else f"g(R_i) - g(R_o) = {v[0]:.4f}, nodal-mean g = {v[1]:.4f}"


row("Circumferential eigenstrain makes growth less uniform and slightly smaller",
    f"no eigenstrain: {fmt(ref)}; omega2 = 0.1: {fmt(res['omega2 = 0.1'])}",
    "n/a" if isinstance(res["omega2 = 0.1"], str) else
    ("less uniform: " + ("yes" if abs(res["omega2 = 0.1"][0]) > abs(ref[0]) else "no") + "; smaller: "
     + ("yes" if res["omega2 = 0.1"][1] < ref[1] else "no")))
row("Radial eigenstrain changes little",
    f"omega1 = 0.1: {fmt(res['omega1 = 0.1'])}",
    "n/a" if isinstance(res["omega1 = 0.1"], str) else
    f"change in mean g {res['omega1 = 0.1'][1] - ref[1]:+.4f}, in non-uniformity {res['omega1 = 0.1'][0] - ref[0]:+.4f}")
row("omega2 = -a + bR (a = 1.9, b = 1.54, R in mm) changes the non-uniformity",
    fmt(res["omega2 = -1.9 + 1.54 R"]),
    "n/a" if isinstance(res["omega2 = -1.9 + 1.54 R"], str) else
    f"non-uniformity {res['omega2 = -1.9 + 1.54 R'][0]:.4f} vs {ref[0]:.4f}")
kh = {}
for khat, n in ((0.01, 24), (0.01, 32), (0.1, 24)):
    kh[khat, n] = nonuni(steady(scene(1.0, kappa_hat=khat, nodes=n)))
row("kappa_hat > 0 changes the non-uniformity",
    f"kappa_hat = 0.01 kPa mm^2: 24 nodes {fmt(kh[0.01, 24])}; 32 nodes {fmt(kh[0.01, 32])}; "
    f"kappa_hat = 0.1, 24 nodes: {fmt(kh[0.1, 24])}",
    f"reduced: {kh[0.01, 32][0]:.4f} (0.01), {kh[0.1, 24][0]:.4f} (0.1) vs {ref[0]:.4f} at kappa_hat = 0")

# ---------------------------------------------------------------- energy balance (MODEL.md §7), growth interval
def balance(hh):
    """The energy balance over t = 10..20: dE, the dissipation, the residual and the residual without mass supply."""
    k10, k20_ = at(hh, 10.0), at(hh, 20.0)
    book = {k: hh[k][k20_] - hh[k][k10] for k in ("energy", "external_work", "dissipation",
                                                  "configurational_work", "mass_supply_energy")}
    res_e = book["energy"] - (book["external_work"] - book["dissipation"] + book["configurational_work"]
                              + book["mass_supply_energy"])
    return book["energy"], book["dissipation"], res_e, res_e + book["mass_supply_energy"]


dE, diss, res_e, res_nomass = balance(H_LOW)
bdf = scene(1.0)
bdf["run"]["method"] = "BDF"
res_bdf = balance(run(bdf)[1])
TABLE = ["| MODEL.md §10 statement | biogrowth computes | verdict |", "|---|---|---|"] + [
    f"| {s} | {c} | {v} |" for s, c, v in ROWS]
ENERGY = (f"Energy balance over t = 10..20 (kappa_g = 1 kPa, 12 nodes, rtol = 1e-6): dE = {dE:.6g}, dissipation = "
          f"{diss:.6g}, residual / dissipation = {res_e / diss:.2e} on the default method, "
          f"{res_bdf[2] / res_bdf[1]:.1e} on method BDF (without the mass-supply term: {res_nomass / diss:.3g})")
#: the generated blocks: where, and what
BLOCKS = {"formulation.md": "\n".join(TABLE + ["", ENERGY]), "reproducing.md": "\n".join(TABLE)}
BEGIN = "<!-- BEGIN statements (generated by docs/scripts/statements.py; tests/test_docs.py checks it) -->"
END = "<!-- END statements -->"


def replaced(text, block):
    """``text`` with the block between BEGIN and END replaced by ``block``."""
    head, rest = text.split(BEGIN)
    return f"{head}{BEGIN}\n{block}\n{END}{rest.split(END, 1)[1]}"


if __name__ == "__main__":
    docs = Path(__file__).resolve().parents[1]
    check = "--check" in sys.argv[1:]
    stale = []
    for page, block in BLOCKS.items():
        path = docs / page
        text = path.read_text()
        if check:
            documented = text.split(BEGIN)[1].split(END)[0].strip()
            if documented != block:
                stale.append(page)
                sys.stdout.writelines(difflib.unified_diff((documented + "\n").splitlines(True), (block + "\n").splitlines(True),
                                                           f"docs/{page}", "computed now"))
        elif replaced(text, block) != text:
            path.write_text(replaced(text, block))
            print(f"wrote the statements into {path}")
    print(f"(computed in {time.perf_counter() - T0:.0f} s)", file=sys.stderr)
    if stale:
        sys.exit(f"the statements in {', '.join('docs/' + p for p in stale)} are not what the code computes now; "
                 "regenerate them with: python docs/scripts/statements.py")
