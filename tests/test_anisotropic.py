"""Anisotropic growth ``F_g = diag(g_r, g_t, g_z)`` (MODEL.md §11): driving forces, energy balance,
the incompatible-growth identity, K-independence, convergence, equivalences and the radial collapse.

Each check compares the solver with something computed independently: a finite difference of the
elastic energy at fixed deformation, the bookkeeping of §7 with the mass supply ``sum_a gdot_a/g_a``,
an ungrown tube with an eigenstrain (the kinematics of §2 and §11 are the same metric), the closed
form of the radial growth at the inner wall. Tolerances are those of ``test_growth.py`` and
``test_mechanics.py`` (see their docstrings) unless stated.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

import biogrowth as bg
from biogrowth.artery import Artery, Layer
from biogrowth.constitutive import HGO, ConstantEigenstrain, EigenstrainField, QuadraticDissipation, \
    QuadraticGrowthEnergy
from biogrowth.growth_kinematics import Anisotropic
from biogrowth.mechanics import Model
from biogrowth.protocol import Load
from biogrowth.simulation import Simulation

from constitutive.contract import assert_matches_fd, assert_rounding_close, central_difference, tile_like
from test_growth import (AXIAL_MODES, BALANCE_NODES, BALANCE_NODES_GRADIENT, P_H, P_HYP, RI, RM, RO, T_H, T_ON,
                         adventitia, assert_balance, media, paper_protocol, simulate)
from test_mechanics import laws, two_layer_eigen, wavy_g

DIRECTION_SETS = ["rtz", "r", "t", "z", "rt", "tz"]


# ---------------------------------------------------------------------------------- driving forces
@pytest.mark.parametrize("directions", DIRECTION_SETS)
@pytest.mark.parametrize("mode", ["stretch", "force"])
def test_driving_forces_are_energy_derivatives_at_fixed_deformation(directions, mode):
    """``M_a = -dW/dg_a|_F - p/g_a`` by a finite difference of ``W_e`` in ``g_a`` at fixed ``F`` (only
    ``l_a`` moves: ``e_a -> e_a - ln(g_a'/g_a)``), for every direction, growing or not; and
    ``sum_a g_a M_a = tr(sigma)`` in any state (MODEL.md §11)."""
    artery = two_layer_eigen()
    m = Model(artery, 10, directions)
    load = Load(6.7, 0.0, "stretch", 1.05, 0.0) if mode == "stretch" else Load(6.7, 0.0, "force", 7.5, 0.0)
    fl = m.solve(wavy_g(m), load, laws(artery, directions), (RI ** 2, 1.0))
    g3 = m.growth_kinematics.diagonal(fl.g[None])[0] * np.ones((3, 1))
    _, g_t, g_z = m.growth_kinematics.tensor(fl.g)
    from biogrowth.kinematics import log_stretches
    e = log_stretches(m.grid.R, fl.r, fl.lam, g_t, g_z, m.omega2)
    for layer, inv, s in zip(artery, m.kinematics, m.grid.slices):
        es, gs = e[:, s], g3[:, s]
        for a in range(3):
            def energy(x, a=a):          # W_e after g_a -> x at fixed F
                ee = tile_like(es, x).copy()
                ee[a] -= np.log(x[0] / tile_like(gs[a], x))
                return layer.elastic.energy(inv.invariants(ee))
            fd, allowed = central_difference(energy, gs[a][None], 0)
            assert_matches_fd(fl.M_a[a, s], -fd - fl.p[s] / gs[a], allowed + 1e-14 * np.abs(fl.p[s] / gs[a]),
                              f"M_{'rtz'[a]} in {layer.name}")
    sigma = np.stack([fl.sigma_rr, fl.sigma_rr + fl.local.tau[0], fl.sigma_rr + fl.local.tau[1]])
    assert_rounding_close((g3 * fl.M_a).sum(axis=0), sigma.sum(axis=0), np.abs(sigma).sum(axis=0) + np.abs(fl.p),
                          "sum_a g_a M_a = tr sigma")
    # the unknowns' forces are the growing directions' M_a (minus dpsi/dg_a)
    np.testing.assert_array_equal(fl.M, fl.M_a[[("rtz").index(d) for d in Anisotropic(directions).components]])


# ---------------------------------------------------------------------------------- energy balance
@st.composite
def anisotropic_scenes(draw):
    """One or two layers, with or without kappa_hat, every axial mode, moduli per direction."""
    directions = draw(st.sampled_from(DIRECTION_SETS))
    comps = Anisotropic(directions).components
    two = draw(st.booleans())
    K = {d: draw(st.floats(10.0, 100.0)) for d in comps}
    kappa_g = {d: draw(st.floats(20.0, 100.0)) for d in comps}    # above the radial collapse (MODEL.md §11)
    kappa_hat = draw(st.one_of(st.just(0.0), st.floats(0.05, 0.5)))
    mode = draw(st.sampled_from(AXIAL_MODES))
    dp = draw(st.floats(0.1, 0.3))
    layers = [media(kappa_g, K, kappa_hat, 0.03, -0.04)]
    if two:
        layers.append(adventitia(kappa_g, K, kappa_hat, -0.03, 0.02))
    T = 0.05 * min(K.values()) / 30.0
    p_hyp = P_H * (1.0 + dp)
    pressure = [[0.0, 0.0], [T_H, P_H], [T_ON, p_hyp], [T_ON + T / 2, 1.05 * p_hyp]]
    axial = {
        "paper": {"stretch": 1.0, "force_control_from": T_H},
        "stretch": {"stretch": [[0.0, 1.0], [T_H, 1.05]]},
        "force": {"force": [[0.0, 0.0], [T_H, 5.0], [T_ON, 5.5], [T_ON + T / 2, 5.8]]},
        "closed_end": {"closed_end_force": [[0.0, 0.0], [T_H, 0.5], [T_ON + T / 2, 1.0]]},
    }[mode]
    nodes = BALANCE_NODES_GRADIENT if kappa_hat > 0 else BALANCE_NODES
    return Artery(layers), bg.Protocol(pressure, axial), T_ON + T, nodes, directions


@settings(max_examples=6, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate],
          suppress_health_check=[HealthCheck.too_slow])
@given(scene=anisotropic_scenes())
def test_energy_balance_random_anisotropic_scenes(scene):
    """MODEL.md §11: ``E(t1) - E(t0) = Int P_ext dt + 2 pi Int Int (-sum_a M_a,h gdot_a - gdot.K gdot + S_m W) dv dt``
    with ``S_m = sum_a gdot_a / g_a``, to 1e-8 of the dissipation."""
    artery, protocol, t_end, nodes, directions = scene
    sim, h = simulate(artery, protocol, t_end, nodes=nodes, directions=directions)
    assert h.t[-1] == t_end
    assert_balance(h)


def test_energy_balance_needs_the_anisotropic_mass_supply():
    """The balance closes with ``S_m = sum_a gdot_a/g_a``, and without the supply it is open by far more than
    its tolerance. The recorded rates are the time derivatives of the recorded growth factors (of
    ``g = J_g^(1/3)`` too): central differences of the dense output, inside collocation steps."""
    sim, h = simulate(Artery([media({"r": 50.0, "t": 30.0}, {"r": 30.0, "t": 20.0})]), paper_protocol(),
                      T_ON + 0.05, directions="rt")
    residual, d = assert_balance(h)
    assert abs(d["mass_supply_energy"]) > 1e3 * abs(residual)
    steps = h["step"]
    inside = [k for k in range(1, len(h) - 1) if steps[k] >= 0 and steps[k - 1] == steps[k] == steps[k + 1]]
    assert len(inside) > 5
    for name in ("g", "g_r", "g_t"):
        for k in inside[::3]:
            t, dt = h.t[k], 1e-3 * (h.t[k + 1] - h.t[k - 1])
            fd = (h.at(t + dt, name) - h.at(t - dt, name)) / (2 * dt)
            rate = h["gdot" + name[1:]][k]
            np.testing.assert_allclose(fd, rate, rtol=1e-6, atol=1e-6 * np.abs(rate).max(), err_msg=name)
    assert np.all(h["gdot_z"] == 0) and np.all(h["g_z"] == 1.0)


# ---------------------------------------------------------------------------------- incompatible growth
class _Values(EigenstrainField):
    """A field given by a function of R (for the tests' equivalences)."""

    def __init__(self, f):
        self.f = f

    def __call__(self, R):
        return self.f(np.asarray(R, dtype=float))

    def to_scene(self):
        return None


@pytest.mark.parametrize("a, b, c", [(1.1, 1.25, 1.0), (1.2, 0.9, 1.0), (0.95, 1.1, 1.07)])
@pytest.mark.parametrize("two_layers", [False, True])
def test_uniform_incompatible_growth_is_an_opening_angle(a, b, c, two_layers):
    """Uniform ``g_r = a``, ``g_t = b``, ``g_z = c`` of an unloaded tube (``p_i = 0``, no axial force):
    ``a^2 dR^2 + b^2 R^2 dTheta^2 + c^2 dZ^2 = dR'^2 + (b/a)^2 R'^2 dTheta^2 + dZ'^2`` for ``R' = a R``,
    ``Z' = c Z``, so the grown tube carries exactly the residual stress of the ungrown tube with radii
    ``a R`` given the opening angle ``360 (1 - b/a)`` degrees, i.e. the eigenstrain ``omega2 = ln(b/a)``
    (MODEL.md §11-12): no growth law involved."""
    def wall(scale, omega2):
        out = [Layer(RI * scale, RM * scale, HGO(3.0, 2.36, 0.84, (29.0, -29.0)), QuadraticGrowthEnergy(1.0),
                     QuadraticDissipation(30.0), omega2=omega2, name="media")]
        if two_layers:
            out.append(Layer(RM * scale, RO * scale, HGO(0.3, 0.56, 0.71, (62.0, -62.0)),
                             QuadraticGrowthEnergy(1.0), QuadraticDissipation(30.0), omega2=omega2,
                             name="adventitia"))
        return Artery(out)
    unloaded = Load(0.0, 0.0, "force", 0.0, 0.0)
    grown = Model(wall(1.0, 0.0), 12, "rtz")
    q = np.array([[a], [b], [c]]) * np.ones((3, grown.grid.size))
    fg = grown.solve(q, unloaded, laws(grown.artery, "rtz"), (RI ** 2, 1.0))
    ring = Model(wall(a, np.log(b / a)), 12)
    fr = ring.solve(np.ones((1, ring.grid.size)), unloaded, laws(ring.artery), (fg.s, fg.lam * c))
    np.testing.assert_allclose(ring.grid.R, a * grown.grid.R, rtol=1e-15)      # the same material points
    assert fg.lam == pytest.approx(c * fr.lam, rel=1e-12)
    scale = np.abs(fr.local.tau).max()
    assert scale > 1e-2, "the ring carries residual stress"
    for x, y in ((fg.r, fr.r), (fg.sigma_rr, fr.sigma_rr), (fg.local.tau, fr.local.tau)):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-10 * max(scale, np.abs(fr.r).max()))


def test_radial_growth_is_a_radial_eigenstrain_and_circumferential_growth_a_circumferential_one():
    """A hand-made one-field model: growth in ``[r]`` only is the metric of an ungrown tube with
    ``omega1 + ln g_r`` (§2 with §11), growth in ``[t]`` only one with ``omega2 + ln g_t``: the same
    radii and stresses for a non-uniform field; the driving force is then ``sigma_aa / g_a``."""
    artery = two_layer_eigen()
    f = lambda R: 1.0 + 0.1 * np.sin(8.0 * R)                     # noqa: E731
    load = Load(6.7, 0.0, "force", 7.5, 0.0)
    for direction, row in (("r", 0), ("t", 1)):
        m = Model(artery, 12, direction)
        fl = m.solve(f(m.grid.R)[None], load, laws(artery, direction), (RI ** 2, 1.0))
        key = "omega1" if direction == "r" else "omega2"
        layers = [Layer(L.inner_radius, L.outer_radius, L.elastic, L.growth_energy, L.dissipation,
                        **{"omega1": L.omega1, "omega2": L.omega2,
                           key: _Values(lambda R, w=getattr(L, key): w(R) + np.log(f(R)))}, name=L.name)
                  for L in artery]
        ref = Model(Artery(layers), 12)
        fr = ref.solve(np.ones((1, ref.grid.size)), load, laws(ref.artery), (fl.s, fl.lam))
        for x, y in ((fl.r, fr.r), (fl.sigma_rr, fr.sigma_rr), (fl.local.tau, fr.local.tau), (fl.p, fr.p)):
            np.testing.assert_allclose(x, y, rtol=1e-11, atol=1e-11 * np.abs(y).max())
        sigma_aa = fr.sigma_rr + (fr.local.tau[0] if direction == "t" else 0.0)
        np.testing.assert_allclose(fl.M[0], sigma_aa / f(m.grid.R), rtol=1e-11, atol=1e-11 * np.abs(sigma_aa).max())


# ---------------------------------------------------------------------------------- steady state, convergence
def test_steady_state_does_not_depend_on_K():
    """``gdot . K gdot >= 0``; the grown state does not depend on K, diagonal or not uniform across directions."""
    states = []
    for K in (30.0, {"r": 3.0, "t": 300.0, "z": 30.0}, {"r": 100.0, "t": 10.0, "z": 1.0}):
        artery = Artery([media({"r": 40.0, "t": 20.0, "z": 60.0}, K, kappa_hat=0.05, omega2=0.04),
                         adventitia(50.0, K, kappa_hat=0.05)])
        sim = Simulation(artery, paper_protocol(), homeostatic_time=T_H, onset_time=T_ON, nodes_per_layer=8,
                         rtol=1e-8, directions="rtz")
        states.append(sim.steady_state(t=T_ON + 1.0))
    assert np.min(states[0]["g_t"]) > 1.01                      # hypertension grows the wall round
    for s in states[1:]:
        for name in ("g_r", "g_t", "g_z", "r"):
            assert np.max(np.abs(s[name] - states[0][name])) <= 1e-10, name
    for s in states:
        assert max(np.max(np.abs(s[f"gdot_{a}"])) for a in "rtz") <= 1e-10


def test_spatial_convergence_is_exponential():
    """Steady ``g_a`` at the walls and ``r_i`` converge exponentially in the nodes per layer."""
    artery = Artery([media({"r": 40.0, "t": 20.0, "z": 60.0}, omega2={"a": -0.2, "b": 0.2}), adventitia(50.0)])

    def probe(n):
        sim = Simulation(artery, paper_protocol(), homeostatic_time=T_H, onset_time=T_ON, nodes_per_layer=n,
                         rtol=1e-10, directions="rtz")
        s = sim.steady_state(t=T_ON + 1.0)
        return np.array([s["g_r"][0], s["g_t"][0], s["g_z"][-1], s["r_i"]])

    ref = probe(24)
    e4, e6, e8, e12 = (np.max(np.abs(probe(n) - ref)) for n in (4, 6, 8, 12))
    assert e4 > e6 > e8 > e12, (e4, e6, e8, e12)
    assert e8 < 1e-2 * e4 and e12 < 1e-8, (e4, e6, e8, e12)


# ---------------------------------------------------------------------------------- the radial collapse
def _collapse_time(g, K, kappa, p_i, p_h):
    """``t - t_onset`` at which ``K dg/dt = -p_i/g + p_h - kappa (g - 1)``, ``g(t_onset) = 1``, reaches ``g``."""
    return quad(lambda x: K * x / (p_i - (p_h + kappa) * x + kappa * x * x), g, 1.0, epsabs=0, epsrel=1e-13)[0]


def test_radial_growth_at_the_inner_wall_collapses_in_the_closed_form_time():
    """MODEL.md §11: at R_i ``sigma_rr = -p_i``, so with ``kappa_hat = 0`` and diagonal K the radial growth
    there obeys ``K_r dg/dt = -p_i/g + p_h - kappa_r (g - 1)`` whatever the rest of the wall does; below the
    critical ``kappa_r`` (14.03 kPa for 5.36 -> 6.70 kPa) ``g_r(R_i)`` falls to 0 in finite time. The run
    follows the closed form and stops with a GrowthRunawayError, the history kept."""
    K, kappa = 30.0, 1.0
    disc = (2 * P_HYP - P_H) ** 2 - P_H ** 2
    assert 2 * P_HYP - P_H + np.sqrt(disc) == pytest.approx(14.03, abs=0.005)       # the critical kappa_r
    artery = Artery([media({"r": kappa, "t": 100.0}, K)])
    sim = Simulation(artery, paper_protocol(), homeostatic_time=T_H, onset_time=T_ON, nodes_per_layer=8,
                     rtol=1e-8, directions="rt")
    t_c = T_ON + _collapse_time(0.0, K, kappa, P_HYP, P_H)
    with pytest.raises(bg.GrowthRunawayError, match="g_r at R = 0.71 mm.*collapsing towards 0") as info:
        sim.run(t_c + 1.0)
    h = info.value.history
    assert info.value.quantity == "g_r" and h is not None and len(h) > 10
    grow = h.t > T_ON
    g = h["g_r"][grow, 0]
    expected = T_ON + np.array([_collapse_time(x, K, kappa, P_HYP, P_H) for x in g])
    np.testing.assert_allclose(h.t[grow], expected, rtol=0, atol=1e-6 * (t_c - T_ON))
    assert g[-1] < Simulation.RUNAWAY[0] and info.value.time == pytest.approx(h.t[-1])
    assert t_c - info.value.time < 1e-3 * (t_c - T_ON)
    # above the critical modulus it settles below 1, at the larger root of kappa g^2 - (kappa + p_h) g + p_i
    # (the first rest point on the way down from g = 1; the smaller one is unstable)
    kappa = 20.0
    sim = Simulation(Artery([media({"r": kappa, "t": 100.0}, K)]), paper_protocol(), homeostatic_time=T_H,
                     onset_time=T_ON, nodes_per_layer=8, rtol=1e-8, directions="rt")
    steady = sim.steady_state(t=T_ON + 1.0)
    root = ((kappa + P_H) + np.sqrt((kappa + P_H) ** 2 - 4 * kappa * P_HYP)) / (2 * kappa)
    assert root < 1.0
    assert steady["g_r"][0] == pytest.approx(root, rel=1e-10)


# ---------------------------------------------------------------------------------- scenes
def test_scene_with_directions_runs_writes_and_reads_back(tmp_path):
    """``growth.directions`` and per-direction moduli in a scene file; the summary's per-direction keys
    (INTERFACE.md Part II); the scene written back reads the same; the history saves losslessly."""
    scene = bg.load_scene("media-hgo-kg0.1").to_dict()
    scene["name"] = "aniso"
    scene["growth"]["directions"] = ["t", "r"]
    scene["layers"][0]["dissipation"]["K"] = {"r": 30.0, "t": 15.0}
    scene["run"].update(output_times=[5.0, 10.0, 12.0], end_time=12.0, rtol=1e-6, nodes_per_layer=8)
    sc = bg.load_scene(scene)
    assert sc.to_dict()["growth"]["directions"] == ["r", "t"]
    assert bg.load_scene(sc.to_dict()).to_dict() == sc.to_dict()
    summary, history, sim, _ = bg.scene.execute(sc)
    out = summary["outputs"][-1]
    for key in ("g_r_inner", "g_r_outer", "g_t_inner", "g_t_outer", "g_z_inner", "g_z_outer"):
        assert key in out and key in out["layers"]["media"]
    assert out["g_z_inner"] == 1.0 and out["g_t_inner"] > 1.0
    J = out["g_r_inner"] * out["g_t_inner"] * out["g_z_inner"]
    assert out["g_inner"] == pytest.approx(J ** (1 / 3), rel=1e-14)
    path = tmp_path / "h.npz"
    history.save(path)
    back = bg.History.load(path)
    for name in ("g_r", "g_t", "gdot_t", "M_t"):
        np.testing.assert_array_equal(back[name], history[name])
    assert "M" not in back.quantities and "g_r" in back.names()
    history.to_csv(tmp_path / "h.csv")
    header = {h.split(" [")[0] for h in (tmp_path / "h.csv").read_text().splitlines()[0].split(",")}
    assert {"g_r_inner", "g_t_outer", "g_z_inner"} <= header
    # isotropic scenes keep Part I's summary: no per-direction keys
    iso = bg.run_scene({**scene, "growth": {k: v for k, v in scene["growth"].items() if k != "directions"},
                        "layers": [{**scene["layers"][0], "dissipation": {"law": "quadratic", "K": 30.0}}]})
    assert "g_r_inner" not in iso["outputs"][-1] and "g_r_inner" not in iso["outputs"][-1]["layers"]["media"]


@pytest.mark.parametrize("change, match", [
    (lambda s: s["layers"][0]["dissipation"].update(K={"r": 30.0}), r"layers\.0\.dissipation\.K .*isotropic"),
    (lambda s: (s["growth"].update(directions=["r", "t"]), s["layers"][0]["growth_energy"].update(
        kappa_g={"r": 1.0})), r"layers\.0\.growth_energy\.kappa_g gives no value for the growing direction\(s\) t"),
    (lambda s: s["growth"].update(directions=["r", "r"]), r"growth\.directions.*distinct"),
    (lambda s: s["growth"].update(directions=["x"]), r"growth\.directions"),
    (lambda s: s["growth"].update(directions=[]), r"growth\.directions"),
    (lambda s: (s["growth"].update(directions=["r", "t"]), s["layers"][0]["growth_energy"].update(
        kappa_hat={"r": 0.1, "t": 0.0})), r"kappa_hat must be positive in every growing direction or zero in all"),
])
def test_scene_errors_name_the_key(change, match):
    scene = bg.load_scene("media-hgo-kg0.1").to_dict()
    change(scene)
    with pytest.raises(bg.InvalidInputError, match=match):
        bg.load_scene(scene)


# ---------------------------------------------------------------------------------- laws that couple the directions
class CoupledGrowthEnergy(bg.GrowthEnergy):
    """``sum_k kappa/2 (g_k - 1)^2 + kappa_v/2 (J_g - 1)^2``: a volumetric term couples the unknowns (MODEL.md §11)."""

    law = "coupled-growth-test"

    def __init__(self, kappa: float, kappa_v: float):
        self.kappa, self.kappa_v = float(kappa), float(kappa_v)

    def _volume(self, g):
        kin = self.kinematics
        return kin.volume_ratio(g), kin.log_derivatives(g)[0], kin.log_hessians(g)[0]

    def energy(self, g, I):
        J = self._volume(g)[0]
        return 0.5 * self.kappa * ((g - 1.0) ** 2).sum(axis=0) + 0.5 * self.kappa_v * (J - 1.0) ** 2

    def dg(self, g, I):
        J, b, _ = self._volume(g)
        return self.kappa * (g - 1.0) + self.kappa_v * (J - 1.0) * J * b

    def dgdg(self, g, I):
        J, b, db = self._volume(g)
        bb = b[:, None] * b[None]
        return self.kappa * np.eye(len(g))[:, :, None] + self.kappa_v * (J * J * bb + (J - 1.0) * J * (bb + db))

    def parameters(self):
        return {"kappa": self.kappa, "kappa_v": self.kappa_v}


class CoupledDissipation(bg.DissipationPotential):
    """``phi = K/2 |gdot|^2 + c/2 (sum_k gdot_k)^2 + d/4 |gdot|^4``: coupled and not quadratic, so the
    solver inverts ``phi'`` by Newton with an ``m x m`` tangent per degree of freedom."""

    law = "coupled-dissipation-test"

    def __init__(self, K: float, c: float, d: float):
        self.K, self.c, self.d = float(K), float(c), float(d)

    def potential(self, rate):
        q = (rate ** 2).sum(axis=0)
        return 0.5 * self.K * q + 0.5 * self.c * rate.sum(axis=0) ** 2 + 0.25 * self.d * q ** 2

    def force(self, rate):
        return (self.K + self.d * (rate ** 2).sum(axis=0)) * rate + self.c * rate.sum(axis=0)

    def stiffness(self, rate):
        m = len(rate)
        eye = np.eye(m)[:, :, None]
        return ((self.K + self.d * (rate ** 2).sum(axis=0)) * eye + 2 * self.d * rate[:, None] * rate[None]
                + self.c * np.ones((m, m, 1)))

    def parameters(self):
        return {"K": self.K, "c": self.c, "d": self.d}


from constitutive.contract import DissipationContract, GrowthEnergyContract   # noqa: E402


class TestCoupledGrowthEnergy(GrowthEnergyContract):
    law_class = CoupledGrowthEnergy

    def make_law(self, data):
        return CoupledGrowthEnergy(data.draw(st.floats(0.0, 100.0), label="kappa"),
                                   data.draw(st.floats(0.0, 100.0), label="kappa_v"))


class TestCoupledDissipation(DissipationContract):
    law_class = CoupledDissipation

    def make_law(self, data):
        return CoupledDissipation(data.draw(st.floats(1.0, 100.0), label="K"),
                                  data.draw(st.floats(0.0, 50.0), label="c"), data.draw(st.floats(0.0, 10.0), label="d"))


def _coupled_media(K=30.0, c=10.0, d=5.0):
    return Layer(RI, RM, HGO(3.0, 2.36, 0.84, (29.0, -29.0)), CoupledGrowthEnergy(40.0, 30.0),
                 CoupledDissipation(K, c, d), name="media")


@pytest.mark.parametrize("directions", [None, "rtz", "rt"])
def test_coupled_laws_through_the_solver(directions):
    """A user's laws coupling the directions (a volumetric growth energy, a non-quadratic coupled
    dissipation) work through the same solver: the exact Jacobian against differences of the rates, the
    energy balance to 1e-8 of the dissipation, and a steady state that does not depend on the dissipation."""
    from biogrowth.evolution import GrowthSystem
    m = Model(Artery([_coupled_media()]), 8, directions)
    gr = m.growth_laws(0.0)
    home = m.solve(np.ones((m.m, m.grid.size)), Load(5.36, 0.0, "stretch", 1.0, 0.0), gr, (RI ** 2, 1.0))
    system = GrowthSystem(m, gr, lambda t: Load(6.7, 0.3, "force", 1.1 * home.N, 0.2), home.M, (home.s, home.lam))
    u = (1.0 + 0.05 * np.sin(7.0 * m.grid.R + np.arange(m.m)[:, None])).ravel()
    J = system.rates(u, 10.0, jac=True).jac
    h, J_fd = 1e-4, np.empty_like(J)
    for k in range(m.n_dof):
        du = np.zeros(m.n_dof)
        du[k] = h
        rate = lambda x: system.rates(u + x * du, 10.0).udot           # noqa: E731
        J_fd[:, k] = (8 * (rate(1) - rate(-1)) - (rate(2) - rate(-2))) / (12 * h)
    assert np.abs(J - J_fd).max() <= 1e-7 * np.abs(J_fd).max(), np.abs(J - J_fd).max() / np.abs(J_fd).max()
    sim, hist = simulate(Artery([_coupled_media()]), paper_protocol(T_ON + 0.025, 1.05 * P_HYP), T_ON + 0.05,
                         directions=directions)
    assert_balance(hist)
    steady = [Simulation(Artery([_coupled_media(*p)]), paper_protocol(), homeostatic_time=T_H, onset_time=T_ON,
                         nodes_per_layer=8, rtol=1e-8, directions=directions).steady_state(t=T_ON + 1.0)
              for p in ((30.0, 10.0, 5.0), (3.0, 0.0, 50.0))]
    names = ["g"] if directions is None else [f"g_{a}" for a in "rtz"]
    for name in names:
        np.testing.assert_allclose(steady[0][name], steady[1][name], rtol=0, atol=1e-10)


# ---------------------------------------------------------------------------------- studies
def test_a_sweep_names_a_per_direction_modulus_and_batches_the_variants():
    """``layers.0.growth_energy.kappa_g.t`` in a scene that gives one kappa_g: that value becomes a mapping
    over growth.directions; the variants of an anisotropic scene run as one batch and give each one's own
    run alone (1e-7: the batch shares its steps)."""
    from biogrowth.studies import apply_parameters
    base = bg.load_scene("media-hgo-kg0.1").to_dict()
    base["growth"]["directions"] = ["r", "t", "z"]
    base["run"].update(nodes_per_layer=8, rtol=1e-6, steady_state=False, output_times=[10.0, 12.0, 20.0])
    scene = apply_parameters(base, {"layers.0.growth_energy.kappa_g.t": 50.0, "layers.0.dissipation.K.r": 10.0})
    assert scene["layers"][0]["growth_energy"]["kappa_g"] == {"r": 100.0, "t": 50.0, "z": 100.0}
    assert scene["layers"][0]["dissipation"]["K"] == {"r": 10.0, "t": 30.0, "z": 30.0}
    values = [50.0, 100.0, 200.0]
    result = bg.sweep(base, [{"layers.0.growth_energy.kappa_g.t": v} for v in values], progress=False, workers=1)
    assert result.column("status") == ["ok"] * 3
    g_t = result.column("t20.g_t_inner")
    assert g_t[0] > g_t[1] > g_t[2] > 1.0                   # a softer growth energy grows more
    alone = bg.run_scene(apply_parameters(base, {"layers.0.growth_energy.kappa_g.t": 50.0}))
    assert g_t[0] == pytest.approx(alone["outputs"][-1]["g_t_inner"], rel=1e-7)
    iso = bg.load_scene("media-hgo-kg0.1").to_dict()
    with pytest.raises(bg.InvalidInputError, match="isotropic.*growth.directions"):
        apply_parameters(iso, {"layers.0.growth_energy.kappa_g.t": 50.0})
    with pytest.raises(bg.InvalidInputError, match="'z' is not a growing direction"):
        apply_parameters({**base, "growth": {**base["growth"], "directions": ["r", "t"]}},
                         {"layers.0.growth_energy.kappa_g.z": 50.0})


def test_a_steady_state_outside_the_growth_bounds_is_refused(monkeypatch):
    """A root of the steady equations with a growth factor outside [1e-2, 1e2] (the bounds at which a time run
    stops, MODEL.md §11) is no grown state: steady_state says so instead of returning it."""
    sim = Simulation(Artery([media({"r": 40.0, "t": 40.0})]), paper_protocol(), homeostatic_time=T_H,
                     onset_time=T_ON, nodes_per_layer=6, rtol=1e-6, directions="rt")
    sim.advance(T_ON)
    real = sim._steady_newton

    def collapsed(system, t, u, y, **kw):               # the solver's answer, with g_r at R_i collapsed
        u, y, r = real(system, t, u, y, **kw)
        u = u.copy()
        u[:, 0] = 1e-13
        return u, y, r
    monkeypatch.setattr(sim, "_steady_newton", collapsed)
    with pytest.raises(bg.SolverError, match=r"not a grown state: g_r at R = 0.71 mm .* fell to 1e-13"):
        sim.steady_state(t=T_ON + 1.0)
