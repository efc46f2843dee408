"""Pressure feedback ``p_i = p(t) (r_i / r_i(t_f))^n`` (MODEL.md §13).

Checked: ``n = 0`` gives today's numbers exactly; the equilibrium constraint's derivatives in
``(s, lam)`` and ``t`` and the growth Jacobian along it against central differences (feedback
enters ``h_y`` and ``h_t`` only); the recorded pressure is the applied one and follows the
lumen; the energy balance of MODEL.md §7 still closes with the applied pressure in the
external work; a pressure beyond the limit point under feedback is a clear error; scene keys.
The protocol is the compressed one of ``test_growth.py`` (homeostatic time 1, onset 2).
"""
from __future__ import annotations

import numpy as np
import pytest

import biogrowth as bg
from biogrowth.artery import Artery, Layer
from biogrowth.constitutive import HGO, QuadraticDissipation, QuadraticGrowthEnergy
from biogrowth.evolution import GrowthSystem
from biogrowth.mechanics import Loads, Model
from biogrowth.protocol import Load, Protocol
from biogrowth.simulation import Simulation

RI, RM, RO = 0.71, 0.97, 1.10
T_H, T_ON = 1.0, 2.0
P_H, P_HYP = 5.36, 6.70


def media(kappa_g=1.0, K=30.0, kappa_hat=0.0):
    return Layer(RI, RM, HGO(3.0, 2.36, 0.84, (29.0, -29.0)), QuadraticGrowthEnergy(kappa_g, kappa_hat),
                 QuadraticDissipation(K), name="media")


def adventitia(kappa_hat=0.0):
    return Layer(RM, RO, HGO(0.3, 0.56, 0.71, (62.0, -62.0)), QuadraticGrowthEnergy(2.0, kappa_hat),
                 QuadraticDissipation(10.0), omega2=0.04, name="adventitia")


def protocol(feedback=None, t_end=None, p_end=None):
    pressure = [[0.0, 0.0], [T_H, P_H], [T_ON, P_HYP]]
    if t_end is not None:
        pressure.append([t_end, p_end])
    return Protocol(pressure, {"stretch": 1.0, "force_control_from": T_H}, feedback)


def simulate(artery, prot, t_end, nodes=12, rtol=1e-10, **kw):
    sim = Simulation(artery, prot, homeostatic_time=T_H, onset_time=T_ON, nodes_per_layer=nodes, rtol=rtol, **kw)
    return sim, sim.run(t_end)


def test_exponent_zero_reproduces_no_feedback_exactly():
    runs = [simulate(Artery([media()]), protocol(fb), T_ON + 0.3, nodes=8, rtol=1e-6)
            for fb in (None, {"exponent": 0.0}, {"exponent": 0.0, "from": 1.5})]
    (sim0, h0), others = runs[0], runs[1:]
    steady0 = sim0.steady_state()
    for sim, h in others:
        assert len(h) == len(h0) and sim.steps == sim0.steps
        for name in h0.names():
            assert np.array_equal(h[name], h0[name]), name
        steady = sim.steady_state()
        for name in ("g", "r", "p_i", "lam", "N"):
            assert np.array_equal(steady[name], steady0[name]), name


@pytest.mark.parametrize("mode", ["stretch", "force", "closed_end"])
def test_constraint_derivatives_with_feedback_match_finite_differences(mode):
    artery = Artery([media(), adventitia()])
    m = Model(artery, 8)
    growth = m.growth_laws(0.0)
    g = 1.0 + 0.04 * np.sin(5.0 * m.grid.R)[None]          # the one growth unknown of isotropic growth
    s, lam = 1.3, 1.04
    value = {"stretch": lam, "force": 9.0, "closed_end": 2.0}[mode]
    n, s_ref = 1.7, 1.1

    def constraint(s, lam, t):
        loads = Loads(mode, [6.0 + 0.3 * t], [0.3], [value + (0.1 * t if mode != "force" else 0.0)],
                      [0.1 if mode != "force" else 0.0], [n], [s_ref])
        fl = m.fields(g[None], np.array([s]), np.array([loads.value[0] if mode == "stretch" else lam]),
                      growth, "g")
        return m.constraint(fl, loads)

    h, h_y, _, h_t, _ = constraint(s, lam, 0.0)
    d = 1e-6
    fd_s = (constraint(s * (1 + d), lam, 0.0)[0] - constraint(s * (1 - d), lam, 0.0)[0]) / (2 * d * s)
    np.testing.assert_allclose(h_y[0, :, 0], fd_s[0], rtol=1e-7, atol=1e-9 * np.abs(h_y).max())
    if mode != "stretch":
        fd_l = (constraint(s, lam + d, 0.0)[0] - constraint(s, lam - d, 0.0)[0]) / (2 * d)
        np.testing.assert_allclose(h_y[0, :, 1], fd_l[0], rtol=1e-7, atol=1e-9 * np.abs(h_y).max())
    fd_t = (constraint(s, lam, d)[0] - constraint(s, lam, -d)[0]) / (2 * d)
    np.testing.assert_allclose(h_t[0], fd_t[0], rtol=1e-7, atol=1e-9 * np.abs(h_t).max())
    # and the feedback is in them: without it the radial derivative in s differs by n p_i / (2 s)
    p = (6.0) * (s / s_ref) ** (n / 2)
    loads0 = Loads(mode, [6.0], [0.3], [value], [0.1 if mode != "force" else 0.0])
    fl = m.fields(g[None], np.array([s]), np.array([lam]), growth, "g")
    assert h_y[0, 0, 0] == pytest.approx(m.constraint(fl, loads0)[1][0, 0, 0] - n * p / (2 * s), rel=1e-12)


@pytest.mark.parametrize("mode", ["stretch", "force", "closed_end"])
def test_growth_jacobian_with_feedback_matches_finite_differences(mode):
    artery = Artery([media(kappa_hat=0.01), adventitia(kappa_hat=0.02)])
    m = Model(artery, 8)
    growth = m.growth_laws(0.0)
    home = m.solve(np.ones((1, m.grid.size)), Load(5.36, 0.0, "stretch", 1.0, 0.0), growth, (RI ** 2, 1.0))
    load = {"stretch": Load(6.7, 0.3, "stretch", 1.05, 0.0, 1.5, home.s),
            "force": Load(6.7, 0.3, "force", 1.1 * home.N, 0.2, 1.5, home.s),
            "closed_end": Load(6.7, 0.3, "closed_end", 2.0, 0.2, 1.5, home.s)}[mode]
    system = GrowthSystem(m, growth, lambda t: load, home.M, (home.s, home.lam))
    first = np.unique(m.dof, return_index=True)[1]
    u = 1.0 + 0.05 * np.sin(7.0 * m.grid.R[first])
    J = system.rates(u, 10.0, jac=True).jac
    h = 1e-6
    J_fd = np.empty_like(J)
    for k in range(m.n_dof):
        du = np.zeros(m.n_dof)
        du[k] = h
        J_fd[:, k] = (system.rates(u + du, 10.0).udot - system.rates(u - du, 10.0).udot) / (2 * h)
    assert np.abs(J - J_fd).max() <= 1e-6 * np.abs(J_fd).max()


def test_the_recorded_pressure_follows_the_lumen_from_the_feedback_time():
    n, t_f = 0.8, 1.5
    sim, h = simulate(Artery([media()]), protocol({"exponent": n, "from": t_f}), T_ON + 0.3, nodes=8, rtol=1e-8)
    assert t_f in h.t
    k_f = int(np.flatnonzero(h.t == t_f)[-1])
    r_f = h["r_i"][k_f]
    assert sim.r_frozen[0] == pytest.approx(r_f, rel=1e-15)
    nominal = np.array([sim.protocol.pressure(t) for t in h.t])
    after = h.t > t_f
    np.testing.assert_allclose(h["p_i"][after], nominal[after] * (h["r_i"][after] / r_f) ** n, rtol=1e-13)
    np.testing.assert_allclose(h["p_i"][~after], nominal[~after], rtol=1e-14)   # no feedback before t_f
    assert h["p_i"][-1] > 1.05 * P_HYP             # the lumen widened and the pressure rose with it
    # the equilibrium holds for the applied pressure: the wall balances it to the solver's tolerance
    steady = sim.steady_state()
    assert np.max(np.abs(steady["gdot"])) < 1e-10
    assert steady["p_i"] == pytest.approx(P_HYP * (steady["r_i"] / r_f) ** n, rel=1e-13)
    assert steady["sigma_rr"][0] == pytest.approx(-steady["p_i"], rel=1e-10)


@pytest.mark.parametrize("axial", [{"stretch": 1.0, "force_control_from": T_H},
                                   {"closed_end_force": [[0.0, 0.0], [T_H, 0.5], [T_ON + 0.1, 1.0]]}],
                         ids=["paper", "closed_end"])
def test_energy_balance_closes_with_feedback(axial):
    """MODEL.md §7 with the applied pressure in P_ext = 2 pi r_i lam p_i dr_i/dt (a pressure ramp during
    growth too); leaving the feedback out of the external work breaks it by O(dissipation)."""
    t_end = T_ON + 0.05
    prot = Protocol([[0.0, 0.0], [T_H, P_H], [T_ON, P_HYP], [t_end, 1.05 * P_HYP]], axial, {"exponent": 1.2})
    sim, h = simulate(Artery([media(), adventitia()]), prot, t_end)
    k0 = int(np.flatnonzero(h.t == T_ON)[-1])
    d = {name: float(h[name][-1] - h[name][k0]) for name in
         ("energy", "external_work", "configurational_work", "dissipation", "mass_supply_energy")}
    residual = d["energy"] - (d["external_work"] + d["configurational_work"] - d["dissipation"]
                              + d["mass_supply_energy"])
    assert d["dissipation"] > 0
    assert abs(residual) <= 1e-8 * d["dissipation"], residual / d["dissipation"]
    # the external work of the nominal pressure p(t) instead is off by far more than the tolerance
    k = np.arange(k0, len(h))
    nominal = np.array([prot.pressure(t) for t in h.t[k]])
    w_nominal = np.trapezoid(2 * np.pi * h["r_i"][k] * h["lam"][k] * nominal * np.gradient(h["r_i"][k], h.t[k]),
                             h.t[k])
    w_applied = np.trapezoid(2 * np.pi * h["r_i"][k] * h["lam"][k] * h["p_i"][k] * np.gradient(h["r_i"][k], h.t[k]),
                             h.t[k])
    assert abs(w_applied - w_nominal) > 1e3 * 1e-8 * d["dissipation"]


def isotropic_run(n):
    """The paper's isotropic media (neo-Hookean, MODEL.md §8.9 pressures) under feedback from t_h: its
    pressure-radius curve flattens near p_h, so p(t) (r_i / r_i(t_h))^n soon outruns it."""
    layer = Layer(RI, RM, bg.NeoHookean(3.0), QuadraticGrowthEnergy(1.0), QuadraticDissipation(30.0), name="media")
    p_h = 0.7364831203932644
    prot = Protocol([[0.0, 0.0], [T_H, p_h], [T_ON, 1.25 * p_h]], {"stretch": 1.0, "force_control_from": T_H},
                    {"exponent": n})
    sim = Simulation(Artery([layer]), prot, homeostatic_time=T_H, onset_time=T_ON, nodes_per_layer=8, rtol=1e-8)
    with pytest.raises(bg.NoEquilibriumError) as info:
        sim.run(T_ON)
    err = info.value
    assert len(err.history) > 0 and err.history.t[-1] < err.time + 1e-12
    assert np.all(np.isfinite(err.history["r_i"])) and np.all(err.history["g"] == 1.0)
    return p_h, err


def test_a_pressure_beyond_the_limit_point_under_feedback_is_a_clear_error():
    """n = 1: the largest p(t) the wall balances under feedback is ~0.1 % above p_h (the maximum of
    P(r_i) r_i(t_h) / r_i, found by the search along the curve); the ramp passes it at once."""
    p_h, err = isotropic_run(1.0)
    assert "exceeds the largest reachable pressure" in str(err) and "following the lumen" in str(err)
    assert T_H < err.time < T_ON and p_h < err.largest < err.requested < 1.25 * p_h
    # the maximum of P(r_i) r_i(t_h) / r_i under the held wall force, by a fine scan here
    m = Model(Artery([Layer(RI, RM, bg.NeoHookean(3.0), QuadraticGrowthEnergy(1.0), QuadraticDissipation(30.0))]), 8)
    growth, g = m.growth_laws(0.0), np.ones((1, m.grid.size))
    home = m.solve(g, Load(p_h, 0.0, "stretch", 1.0, 0.0), growth, (RI ** 2, 1.0))
    held, lam, peak = Load(p_h, 0.0, "force", home.N, 0.0), 1.0, 0.0
    for r in np.sqrt(home.s) * np.linspace(1.0, 1.5, 501):
        fl = m._axial(g, held, growth, r * r, lam)
        lam, peak = fl.lam, max(peak, fl.P * np.sqrt(home.s) / r)
    assert p_h < err.largest <= peak * (1 + 1e-12) and err.largest > peak * (1 - 1e-4), (err.largest, peak)


def test_an_equilibrium_made_unstable_by_the_feedback_is_not_followed():
    """n = 2: at t_h the wall's radial stiffness is below the feedback's dp_i/dr_i: the equilibrium is
    past the limit point under feedback (the lumen would snap open); the run stops there, instead of
    following the unstable branch on which the lumen shrinks as the pressure rises."""
    p_h, err = isotropic_run(2.0)
    assert "no stable equilibrium" in str(err) and err.time == T_H
    assert err.history.t[-1] == T_H


def test_scene_keys_for_pressure_feedback():
    base = bg.load_scene("media-hgo-kg0.001").to_dict()
    base["loading"]["pressure_feedback"] = {"exponent": 0.5, "from": 7.0}
    sc = bg.load_scene(base)
    assert (sc.protocol.feedback_exponent, sc.protocol.feedback_from) == (0.5, 7.0)
    assert bg.load_scene(sc.to_dict()).to_dict() == sc.to_dict()
    assert 7.0 in sc.simulation().events(20.0)
    bad = [({"exponent": "1"}, "pressure_feedback.exponent: must be a number"),
           ({"exponent": 1.0, "from": -1.0}, "pressure_feedback.from"),
           ({"exponent": 1.0, "form": 5.0}, "did you mean 'from'"),
           ({"from": 5.0}, "pressure_feedback.exponent"),
           ({"exponent": 1.0, "from": 12.0}, "feedback's inner radius frozen by onset")]
    for spec, message in bad:
        base["loading"]["pressure_feedback"] = spec
        with pytest.raises(bg.InvalidInputError, match=message):
            bg.load_scene(base)
    with pytest.raises(bg.InvalidInputError, match="loading.pressure_feedback takes"):
        Protocol(5.0, None, {"n": 1.0})


def test_growth_that_runs_away_under_feedback_stops_with_a_clear_error(tmp_path, capsys):
    """n = 2 on the paper's HGO media: no grown steady state to settle in; r_i grows ever faster. The
    run stops once r_i is ten times its value at onset, with the (finite) history kept; exit code 3."""
    prot = protocol({"exponent": 2.0})
    sim = Simulation(Artery([media()]), prot, homeostatic_time=T_H, onset_time=T_ON, nodes_per_layer=8, rtol=1e-6)
    with pytest.raises(bg.GrowthRunawayError, match="growth ran away .* more than 10 times") as info:
        sim.run(T_ON + 10.0)
    err = info.value
    assert isinstance(err, bg.SolverError) and err.quantity == "r_i"
    h = err.history
    grown = h.t > T_ON
    assert T_ON < err.time < T_ON + 10.0 and h.t[-1] <= err.time
    assert np.all(np.isfinite(h["g"])) and np.all(np.diff(h["r_i"][grown]) > 0)
    assert 3.0 * sim.r_onset[0] < h["r_i"][-1] <= 10.0 * sim.r_onset[0]
    # the rate of growth does not decay: d ln r_i / dt rises along the run
    rate = np.diff(np.log(h["r_i"][grown])) / np.diff(h.t[grown])
    assert rate[-1] > rate[len(rate) // 2] > rate[len(rate) // 4] > 0
    scene = bg.load_scene("media-hgo-kg0.001").to_dict()
    scene["loading"]["pressure_feedback"] = {"exponent": 2.0}
    scene["run"].update(nodes_per_layer=6, rtol=1e-4)
    path = tmp_path / "runaway.json"
    path.write_text(__import__("json").dumps(scene))
    from biogrowth.cli import main
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 3
    err_text = capsys.readouterr().err
    assert "growth ran away" in err_text and "history-partial" in err_text and err_text.count("\n") == 1


def test_load_steps_under_feedback_follow_the_equilibrium_path():
    """MODEL.md §13: near a limit point a load step may land on another branch. Under feedback the
    pre-onset equilibria are reached along the path (steps halved while r_i moves by more than 10 %):
    one sample per interval gives the state of forty, and a batched solution off the path (injected
    here: the wall at 1.5 r_i) is replaced by the state the path reaches."""
    from biogrowth.mechanics import Model

    prot = Protocol([[0.0, 0.0], [T_H, P_H], [T_ON, 40.0]], {"stretch": 1.0, "force_control_from": T_H},
                    {"exponent": 2.0})

    def at_onset(samples):
        sim = Simulation(Artery([media()]), prot, homeostatic_time=T_H, onset_time=T_ON, nodes_per_layer=8,
                         pre_onset_samples=samples)
        return sim.advance(T_ON)

    fine, coarse = at_onset(40), at_onset(1)
    assert abs(np.log(coarse["r_i"] / 1.146)) > 0.15             # one step of the coarse run moves r_i by > 15 %
    for name in ("r_i", "lam", "N", "p_i"):
        assert coarse[name] == pytest.approx(fine[name], rel=1e-12), name
    solve_many = Model.solve_many

    def off_the_path(self, g, loads, growth, guess, **kw):
        fl = solve_many(self, g, loads, growth, guess, **kw)
        if fl is not None and loads.feedback and len(loads) == 1 and float(loads.p_i[0]) == 40.0 \
                and not getattr(off_the_path, "done", False):
            off_the_path.done = True                               # the solve of the interval
            return self.fields(g, 2.25 * fl.s, fl.lam, growth, "equilibrium")
        return fl

    Model.solve_many = off_the_path
    try:
        injected = at_onset(1)
    finally:
        Model.solve_many = solve_many
    assert off_the_path.done
    assert injected["r_i"] == pytest.approx(fine["r_i"], rel=1e-12)


def test_variants_of_different_exponents_run_as_one_batch():
    """A sweep over the exponent batches its variants (they share the feedback time); each agrees with
    its own run to the integration tolerance, its steady state to the Newton tolerance."""
    exponents = (0.2, 0.6)
    prots = [protocol({"exponent": n}) for n in exponents]
    kw = dict(homeostatic_time=T_H, onset_time=T_ON, nodes_per_layer=8, rtol=1e-8)
    batch = Simulation([Artery([media()])] * 2, prots, **kw)
    histories, steady = batch.run(T_ON + 0.3), batch.steady_state()
    for prot, h, st in zip(prots, histories, steady):
        alone = Simulation(Artery([media()]), prot, **kw)
        h1 = alone.run(T_ON + 0.3)
        assert h.t[-1] == h1.t[-1]
        np.testing.assert_allclose(h["r_i"][-1], h1["r_i"][-1], rtol=1e-7)
        np.testing.assert_allclose(h["p_i"][-1], h1["p_i"][-1], rtol=1e-7)
        np.testing.assert_allclose(st["g"], alone.steady_state()["g"], rtol=1e-10)
    assert histories[1]["p_i"][-1] > histories[0]["p_i"][-1]     # the stronger feedback raised the pressure more
