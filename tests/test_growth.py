"""Growth in time: onset, the energy balance, steady state, convergence, history (MODEL.md §6-7).

Scenes are the paper's rabbit-carotid layers (MODEL.md §9) in the MPa reading (kappa_g ~ 1,
K ~ 30: growth relaxes over ~0.1-1 time units). To keep the suite fast the protocol is
compressed in time: normotensive ramp to ``p_h`` on [0, 1] (homeostatic time 1), hypertensive
ramp on [1, 2] (onset 2), and the growth runs are short (0.05-1 time unit after onset). Before
onset nothing is integrated, so compressing it costs nothing and changes nothing.

Energy balance (MODEL.md §7) over ``[t0, t1]`` with constant energy parameters::

    E(t1) - E(t0) = dW_ext + dW_config - dDissipation + dMassSupply

checked to ``1e-8`` of the dissipated energy at ``rtol = 1e-10``. The semi-discrete balance is
exact only up to the spatial discretisation: the growth force uses ``sigma_rr = Q f - P`` (the
cumulative GLL quadrature), which is not exactly the discrete variational derivative of the
stored energy (``diag(w) Q + Q^T diag(w) != w w^T``). The defect is spectrally small in smooth
scenes (~1e-12..1e-10 of the dissipation at 12 nodes per layer) but 2.5e-7 at 8 nodes for two
layers with eigenstrains, and ~5e-9 at 12 nodes with ``kappa_hat = 0.05`` boundary layers. So
the balance runs use 12 nodes per layer, 16 when ``kappa_hat > 0`` (resolution chosen from the
scene, MODEL.md §6).
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from biogrowth.artery import Artery, Layer
from biogrowth.constitutive import HGO, QuadraticDissipation, QuadraticGrowthEnergy
from biogrowth.history import History
from biogrowth.protocol import Protocol
from biogrowth.simulation import Simulation

RI, RM, RO = 0.71, 0.97, 1.10
T_H, T_ON = 1.0, 2.0
P_H, P_HYP = 5.36, 6.70
BALANCE_RTOL = 1e-10
BALANCE_TOL = 1e-8            # of the dissipated energy
BALANCE_NODES = 12
BALANCE_NODES_GRADIENT = 16    # with kappa_hat > 0 (boundary layers)


# ---------------------------------------------------------------------------------- builders
def media(kappa_g=1.0, K=30.0, kappa_hat=0.0, omega1=0.0, omega2=0.0):
    return Layer(RI, RM, HGO(3.0, 2.36, 0.84, (29.0, -29.0)), QuadraticGrowthEnergy(kappa_g, kappa_hat),
                 QuadraticDissipation(K), omega1=omega1, omega2=omega2, name="media")


def adventitia(kappa_g=1.0, K=30.0, kappa_hat=0.0, omega1=0.0, omega2=0.0):
    return Layer(RM, RO, HGO(0.3, 0.56, 0.71, (62.0, -62.0)), QuadraticGrowthEnergy(kappa_g, kappa_hat),
                 QuadraticDissipation(K), omega1=omega1, omega2=omega2, name="adventitia")


def paper_protocol(t_end=None, p_end=None):
    """Stretch 1 to ``T_H``, then the wall force frozen there; optionally a pressure ramp after onset."""
    pressure = [[0.0, 0.0], [T_H, P_H], [T_ON, P_HYP]]
    if t_end is not None:
        pressure.append([t_end, P_HYP if p_end is None else p_end])
    return Protocol(pressure, {"stretch": 1.0, "force_control_from": T_H})


def simulate(artery, protocol, t_end, *, nodes=BALANCE_NODES, rtol=BALANCE_RTOL, **kw):
    sim = Simulation(artery, protocol, homeostatic_time=kw.pop("homeostatic_time", T_H),
                     onset_time=kw.pop("onset_time", T_ON), nodes_per_layer=nodes, rtol=rtol, **kw)
    return sim, sim.run(t_end)


def balance(h, k0, k1=-1):
    """Energy-balance residual between records ``k0`` and ``k1``, and the terms of MODEL.md §7."""
    d = {name: float(h[name][k1] - h[name][k0]) for name in
         ("energy", "external_work", "configurational_work", "dissipation", "mass_supply_energy")}
    residual = d["energy"] - (d["external_work"] + d["configurational_work"] - d["dissipation"]
                              + d["mass_supply_energy"])
    return residual, d


def onset_index(h):
    """The record at onset (the last equilibrium before the growth integration starts)."""
    return int(np.flatnonzero(h.t == T_ON)[-1])


def assert_balance(h, k0=None, k1=-1):
    k0 = onset_index(h) if k0 is None else k0
    residual, d = balance(h, k0, k1)
    assert d["dissipation"] > 0
    assert abs(residual) <= BALANCE_TOL * d["dissipation"], (residual / d["dissipation"], d)
    return residual, d


# ---------------------------------------------------------------------------------- shared run
@pytest.fixture(scope="module")
def paper_run():
    """Single media layer, the paper-like protocol, 0.05 time units of growth at rtol 1e-10."""
    return simulate(Artery([media()]), paper_protocol(), T_ON + 0.05, output_times=[1.5, T_ON + 0.02])


# ---------------------------------------------------------------------------------- onset
def test_nothing_grows_before_onset(paper_run):
    sim, h = paper_run
    before = h.t <= T_ON
    assert before.sum() >= 8                        # several pre-onset equilibria were recorded
    assert np.all(h["g"][before] == 1.0)            # exactly
    assert np.all(h["gdot"][before] == 0.0)
    assert np.all(h["dissipation"][before] == 0.0)
    # the record at onset itself is exactly ungrown, and growth starts right after it
    k = onset_index(h)
    assert np.all(h["g"][k] == 1.0)
    assert np.all(h["gdot"][k + 1] > 0) and np.all(h["g"][k + 1] > 1.0)
    assert np.all(h["g"][-1] > h["g"][k + 1])


def test_homeostatic_set_point_is_frozen_at_t_h(paper_run):
    sim, h = paper_run
    k_h = int(np.flatnonzero(h.t == T_H)[-1])
    np.testing.assert_array_equal(sim.M_h[0, 0], h["M"][k_h])
    # the driving force moved on after t_h (pressure kept rising) but the set point did not
    k = onset_index(h)
    assert np.max(np.abs(h["M"][k] - sim.M_h[0, 0])) > 1e-2 * np.max(np.abs(sim.M_h))
    # the wall force is frozen at force_control_from = t_h
    after = h.t > T_H
    assert np.allclose(h["N"][after], h["N"][k_h], rtol=1e-11, atol=0)


def test_homeostatic_load_grows_nothing():
    """If the load stays at its homeostatic value, B_g = -M_h balances M: g stays 1 after onset."""
    prot = Protocol([[0.0, 0.0], [T_H, P_H]], {"stretch": 1.0, "force_control_from": T_H})
    sim, h = simulate(Artery([media(), adventitia()]), prot, T_ON + 0.5, nodes=8, rtol=1e-8)
    assert h.t[-1] == T_ON + 0.5
    assert np.max(np.abs(h["g"] - 1.0)) <= 1e-12
    assert abs(h["dissipation"][-1]) <= 1e-20


# ---------------------------------------------------------------------------------- energy balance
def test_energy_balance_paper_scene(paper_run):
    sim, h = paper_run
    assert_balance(h)
    # also over sub-intervals (across the restart at the output time T_ON + 0.02)
    k_mid = int(np.flatnonzero(h.t == T_ON + 0.02)[-1])
    assert_balance(h, onset_index(h), k_mid)
    assert_balance(h, k_mid, -1)


def test_dissipation_is_non_negative_and_nondecreasing(paper_run):
    sim, h = paper_run
    assert np.all(np.diff(h["dissipation"]) >= 0)
    assert h["dissipation"][-1] > 0


def test_energy_balance_fails_without_the_mass_supply(paper_run):
    """The check is sharp: leaving out the supplied mass's energy breaks it by O(dissipation)."""
    sim, h = paper_run
    residual, d = balance(h, onset_index(h))
    without = residual + d["mass_supply_energy"]
    assert abs(without) > 1e6 * BALANCE_TOL * d["dissipation"]
    assert abs(without) > 0.1 * d["dissipation"]
    # and the same for a wrong sign of the configurational work
    assert abs(residual + 2 * d["configurational_work"]) > 0.1 * d["dissipation"]


EXPLICIT = {
    "two-layers": (lambda: Artery([media(), adventitia(kappa_g=2.0, K=10.0)]), BALANCE_NODES),
    "eigenstrains": (lambda: Artery([media(omega1=0.05, omega2={"a": -0.2, "b": 0.2})]), BALANCE_NODES),
    "kappa-hat": (lambda: Artery([media(kappa_hat=0.1, omega2=0.04), adventitia(kappa_hat=0.2, omega1=-0.03)]),
                  BALANCE_NODES_GRADIENT),
}


@pytest.mark.parametrize("case", EXPLICIT.keys())
def test_energy_balance_explicit_cases(case):
    t_end = T_ON + 0.05
    # a pressure ramp after onset too: the balance holds for any protocol, not only held loads
    make, nodes = EXPLICIT[case]
    sim, h = simulate(make(), paper_protocol(T_ON + 0.025, 1.05 * P_HYP), t_end, nodes=nodes)
    assert h.t[-1] == t_end
    assert np.max(h["g"][-1]) > 1.01                  # the scene does grow
    assert_balance(h)


def test_energy_balance_under_a_stretch_ramp_during_growth():
    """Stretch control with ``lam`` changing while the wall grows (the external power has N dlam/dt).

    The rate of the inner radius must account for ``dlam/dt``: ``h = P(g, s, lam) - p_i(t)`` gives
    ``P_s sdot = -(P_g gdot + P_lam lamdot - dp_i)``.
    """
    prot = Protocol([[0.0, 0.0], [T_H, P_H], [T_ON, P_HYP]],
                    {"stretch": [[0.0, 1.0], [T_ON, 1.0], [T_ON + 0.05, 1.03]]})
    sim, h = simulate(Artery([media()]), prot, T_ON + 0.05)
    assert h["lam"][-1] == pytest.approx(1.03, rel=1e-14)
    assert_balance(h)


#: "stretch" ramps lam before onset and holds it during growth; a lam ramp *during* growth is
#: test_energy_balance_under_a_stretch_ramp_during_growth (add it here once that passes)
AXIAL_MODES = ["paper", "stretch", "force", "closed_end"]


@st.composite
def scenes(draw):
    two = draw(st.booleans())
    kappa_g = draw(st.floats(0.1, 10.0))
    K = draw(st.floats(10.0, 100.0))
    kappa_hat = draw(st.one_of(st.just(0.0), st.floats(0.05, 0.5)))
    eig = st.one_of(st.just(0.0), st.floats(-0.08, 0.08))
    om1, om2 = draw(eig), draw(eig)
    mode = draw(st.sampled_from(AXIAL_MODES))
    dp = draw(st.floats(0.1, 0.3))
    layers = [media(kappa_g, K, kappa_hat, om1, om2)]
    if two:
        layers.append(adventitia(kappa_g, K, kappa_hat, -om1, om2))
    T = 0.05 * K / 30.0                 # the same amount of growth in units of the relaxation time
    p_hyp = P_H * (1.0 + dp)
    pressure = [[0.0, 0.0], [T_H, P_H], [T_ON, p_hyp], [T_ON + T / 2, 1.05 * p_hyp]]
    axial = {
        "paper": {"stretch": 1.0, "force_control_from": T_H},
        "stretch": {"stretch": [[0.0, 1.0], [T_H, 1.05]]},
        "force": {"force": [[0.0, 0.0], [T_H, 5.0], [T_ON, 5.5], [T_ON + T / 2, 5.8]]},
        "closed_end": {"closed_end_force": [[0.0, 0.0], [T_H, 0.5], [T_ON + T / 2, 1.0]]},
    }[mode]
    nodes = BALANCE_NODES_GRADIENT if kappa_hat > 0 else BALANCE_NODES
    return Artery(layers), Protocol(pressure, axial), T_ON + T, nodes


@settings(max_examples=4, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate],
          suppress_health_check=[HealthCheck.too_slow])
@given(scene=scenes())
def test_energy_balance_random_scenes(scene):
    artery, protocol, t_end, nodes = scene
    sim, h = simulate(artery, protocol, t_end, nodes=nodes)
    assert h.t[-1] == t_end
    assert_balance(h)


# ---------------------------------------------------------------------------------- steady state
def _steady_artery(K):
    return Artery([media(K=K, kappa_hat=0.05, omega2=0.04), adventitia(K=K, kappa_hat=0.05)])


def test_steady_state_does_not_depend_on_K():
    states = {}
    for K in (3.0, 30.0, 300.0):
        sim = Simulation(_steady_artery(K), paper_protocol(), homeostatic_time=T_H, onset_time=T_ON,
                         nodes_per_layer=8, rtol=1e-8)
        states[K] = sim.steady_state(t=T_ON + 1.0)
    g = states[30.0]["g"]
    assert np.min(g) > 1.01                           # hypertension grows the wall
    for K in (3.0, 300.0):
        assert np.max(np.abs(states[K]["g"] - g)) <= 1e-10
        assert states[K]["thickness"] == pytest.approx(states[30.0]["thickness"], rel=1e-10)
    for s in states.values():
        assert np.max(np.abs(s["gdot"])) <= 1e-10    # it is a rest point of the growth law


def test_transient_tends_to_the_steady_state():
    # one layer: the soft adventitia relaxes ~100x slower than the media and would need long runs
    def artery():
        return Artery([media(K=3.0, kappa_hat=0.05, omega2=0.04)])   # K = 3: ~10x faster than K = 30
    times = [T_ON + 0.1, T_ON + 0.2, T_ON + 0.5, T_ON + 1.0]
    sim = Simulation(artery(), paper_protocol(), homeostatic_time=T_H, onset_time=T_ON,
                     nodes_per_layer=8, rtol=1e-7, output_times=times)
    fresh = Simulation(artery(), paper_protocol(), homeostatic_time=T_H, onset_time=T_ON,
                       nodes_per_layer=8, rtol=1e-7)
    g_ss = fresh.steady_state(t=times[-1])["g"]       # solved from g = 1, not from the transient
    h = sim.run(times[-1])
    dist = [np.max(np.abs(h.at(t, "g") - g_ss)) for t in times]
    assert all(b < a for a, b in zip(dist, dist[1:])), dist
    assert dist[0] > 1e-3                             # still growing at first
    assert dist[-1] <= 1e-6, dist


# ---------------------------------------------------------------------------------- convergence
def test_temporal_error_follows_the_requested_tolerance():
    artery = Artery([media()])
    t_end = T_ON + 0.5         # several steps: over 0.02 one step of 8 stages meets both 1e-4 and 1e-6

    def g_inner(rtol):
        return simulate(artery, paper_protocol(), t_end, nodes=5, rtol=rtol)[1]["g"][-1][0]

    ref = g_inner(1e-11)
    errors = {rtol: abs(g_inner(rtol) - ref) for rtol in (1e-4, 1e-6, 1e-8)}
    assert errors[1e-4] > errors[1e-6] > errors[1e-8], errors
    for rtol, err in errors.items():
        assert err <= rtol, errors           # delivered within the requested tolerance


def test_spatial_convergence_of_growth_is_exponential():
    artery = Artery([media(omega2={"a": -0.2, "b": 0.2}), adventitia()])
    t_end = T_ON + 0.03

    def g_inner(n):   # time error at rtol 1e-8 is ~1e-12, far below the spatial error at 8 nodes
        return simulate(artery, paper_protocol(), t_end, nodes=n, rtol=1e-8)[1]["g"][-1][0]

    ref = g_inner(14)
    e4, e6, e8 = (abs(g_inner(n) - ref) for n in (4, 6, 8))
    assert e4 > e6 > e8, (e4, e6, e8)
    assert e8 < 1e-2 * e4 and e8 < 1e-7, (e4, e6, e8)


# ---------------------------------------------------------------------------------- history
def test_history_round_trip_is_lossless_and_read_only(paper_run, tmp_path):
    sim, h = paper_run
    path = tmp_path / "run.npz"
    h.save(path)
    back = History.load(path)
    assert len(back) == len(h)
    names = h.names() + ["segment"]
    assert set(back.names()) == set(h.names())
    for name in names:
        a, b = h[name], back[name]
        assert a.dtype == b.dtype and a.shape == b.shape, name
        assert np.array_equal(a, b), name
        for arr in (a, b):
            assert not arr.flags.writeable, name
            with pytest.raises(ValueError):
                arr[...] = 0
    assert np.array_equal(back.R, h.R) and not back.R.flags.writeable
    assert back.layers == h.layers and back.slices == h.slices
    assert back.meta == h.meta
    # the interpolation reads the same data
    t = T_ON + 0.013
    assert np.array_equal(back.at(t, "g"), h.at(t, "g"))
    assert np.array_equal(back.at(t, "r_i"), h.at(t, "r_i"))
    # and so do the states
    k = len(h) // 2
    s0, s1 = h.state(k), back.state(k)
    for name in s0.values:
        assert np.array_equal(s0[name], s1[name]), name


# ---------------------------------------------------------------------------------- kappa_g step
def test_a_step_down_of_kappa_g_at_fixed_load_drives_further_growth():
    t_step, t_end = T_ON + 0.5, T_ON + 1.0
    artery = Artery([Layer(RI, RM, HGO(3.0, 2.36, 0.84, (29.0, -29.0)),
                           QuadraticGrowthEnergy([[0.0, 100.0], [t_step, 1.0]]), QuadraticDissipation(30.0),
                           name="media")])
    sim, h = simulate(artery, paper_protocol(), t_end, nodes=8, rtol=1e-7)
    assert t_step in h.t
    k_step = int(np.flatnonzero(h.t == t_step)[-1])
    g_step, g_end = h["g"][k_step], h["g"][-1]
    # with the stiff growth energy growth has nearly stopped by the step ...
    assert np.all(g_step > 1.0)
    assert np.max(np.abs(h["gdot"][k_step])) < 0.1 * np.max(np.abs(h["gdot"][onset_index(h) + 1]))
    # ... and the drop of kappa_g at fixed load starts it again: K gdot jumps by
    # (100 - 1)(g - 1) (the first accepted step after the restart is ~1e-3 later, hence 10 %)
    jump = h["gdot"][k_step + 1] - h["gdot"][k_step]
    np.testing.assert_allclose(jump, 99.0 * (g_step - 1.0) / 30.0, rtol=0.1)
    assert np.all(h["gdot"][k_step + 1] > 5 * np.abs(h["gdot"][k_step]))
    after = h.t > t_step
    assert np.all(np.diff(h["g"][after], axis=0) > 0)
    assert np.all(g_end > g_step + 1e-2)
    # the load really is fixed across the step
    assert np.all(h["p_i"][h.t >= T_ON] == P_HYP)
    # the held wall force: equilibrium is solved to 1e-3 rtol = 1e-10 of its natural scale
    # |N_target| + |N| + pi r_i^2 p_i (Model.residual), about 3 |N| here
    np.testing.assert_allclose(h["N"][h.t >= T_ON], h["N"][k_step], rtol=5e-10)
