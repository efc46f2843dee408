"""Stability of the grown steady state (MODEL.md §13): the eigenvalues of ``A v = s K W v``.

Checked against what is computed independently here: the eigenvalues of a finite-difference
linearisation of the growth rates (the equilibrium solved afresh at every perturbed state);
the decay of the time integration's approach to the steady state, whose late rate must be the
slowest eigenvalue; the exact scaling ``s ~ 1 / K`` (the steady state, hence ``A``, does not
depend on ``K``). The protocol is the compressed one of ``test_growth.py``.
"""
from __future__ import annotations

import numpy as np
import pytest

import biogrowth as bg
from biogrowth.artery import Artery, Layer
from biogrowth.constitutive import HGO, QuadraticDissipation, QuadraticGrowthEnergy
from biogrowth.protocol import Protocol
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


def simulation(artery, feedback=None, nodes=8, **kw):
    prot = Protocol([[0.0, 0.0], [T_H, P_H], [T_ON, P_HYP]], {"stretch": 1.0, "force_control_from": T_H}, feedback)
    return Simulation(artery, prot, homeostatic_time=T_H, onset_time=T_ON, nodes_per_layer=nodes, **kw)


CASES = {
    "one layer": (lambda: Artery([media()]), None, None),
    "one layer, feedback": (lambda: Artery([media()]), {"exponent": 0.4}, None),
    "two layers, gradient": (lambda: Artery([media(kappa_hat=0.01), adventitia(kappa_hat=0.02)]), None, None),
    "anisotropic [t, z]": (lambda: Artery([media()]), None, ["t", "z"]),
}


@pytest.mark.parametrize("case", CASES)
def test_eigenvalues_match_a_finite_difference_linearisation(case):
    make, feedback, directions = CASES[case]
    sim = simulation(make(), feedback, directions=directions)
    st = bg.stability(sim, t=T_ON + 1.0)
    system, t, u, _, _ = sim.steady_solution(T_ON + 1.0)
    u = u[0]
    n, h = len(u), 1e-6
    J = np.empty((n, n))
    for k in range(n):
        du = np.zeros(n)
        du[k] = h
        J[:, k] = (system.rates(u + du, t).udot - system.rates(u - du, t).udot) / (2 * h)
    s_fd = np.linalg.eigvals(J)
    s_fd = s_fd[np.lexsort((-s_fd.imag, -s_fd.real))]
    scale = np.max(np.abs(s_fd))
    assert np.max(np.abs(st.eigenvalues - s_fd)) <= 1e-6 * scale, np.max(np.abs(st.eigenvalues - s_fd)) / scale
    assert st.stable and st.elastic and st.slowest_rate < 0
    assert st.time_scale == pytest.approx(-1.0 / s_fd[0].real, rel=1e-6)
    # the mode shapes are eigenvectors of the linearisation, in g(R)
    v = st.shapes[0][:, np.unique(sim.model.dof, return_index=True)[1]].ravel()      # its dofs, component-major
    np.testing.assert_allclose(J @ v, st.eigenvalues[0].real * v, atol=1e-5 * scale * np.max(np.abs(v)))


@pytest.mark.parametrize("case", ["one layer", "two layers, gradient"])
def test_the_approach_to_the_steady_state_decays_at_the_slowest_rate(case):
    """The time run from g = 1 is a perturbed steady state: late in it, ln |g(t) - g*| falls at the
    rate of the slowest eigenvalue. It is measured over two time scales from ``k`` time scales after
    onset, ``k`` large enough that the next mode's share is below 1e-5 and |g - g*| ~ 1e-5..1e-6
    (its nonlinear share of the rate as small)."""
    make, _, _ = CASES[case]
    st = bg.stability(simulation(make(), rtol=1e-10), t=T_ON + 1.0)
    tau = st.time_scale
    gap = st.eigenvalues[1].real / st.slowest_rate - 1.0
    assert gap > 0.9, gap
    k = max(9.0, 11.5 / gap)
    times = [T_ON + k * tau, T_ON + (k + 2) * tau]
    sim = simulation(make(), rtol=1e-11, output_times=times)
    g_star = sim.steady_state(T_ON + 1.0)["g"]
    h = sim.run(times[-1])
    dist = [np.max(np.abs(h.at(t, "g") - g_star)) for t in times]
    assert dist[1] > 1e-8                                 # far above the integration error
    rate = np.log(dist[1] / dist[0]) / (times[1] - times[0])
    assert rate == pytest.approx(st.slowest_rate, rel=1e-4), (rate, st.slowest_rate)


def test_the_rates_scale_exactly_with_one_over_K():
    """The steady state does not depend on K (MODEL.md §7), so neither does A: s_j(K) = s_j(1) / K."""
    results = {K: bg.stability(simulation(Artery([media(K=K)])), t=T_ON + 1.0) for K in (3.0, 30.0)}
    np.testing.assert_allclose(results[3.0].eigenvalues, 10.0 * results[30.0].eigenvalues, rtol=1e-9)


def test_stability_in_the_summary():
    scene = bg.load_scene("media-hgo-kg0.001").to_dict()
    scene["run"].update(stability=True, nodes_per_layer=8, output_times=[20.0])
    out = bg.run_scene(scene)["steady_state"]["stability"]
    assert out["stable"] is True and out["elastic"] is True
    assert out["slowest_rate"] < 0 and out["time_scale"] == pytest.approx(-1 / out["slowest_rate"])
    assert len(out["eigenvalues"]) == 6 and out["eigenvalues"][0][0] == out["slowest_rate"]
    assert all(a[0] >= b[0] for a, b in zip(out["eigenvalues"], out["eigenvalues"][1:]))
    scene["run"]["steady_state"] = False
    with pytest.raises(bg.InvalidInputError, match="run.stability needs run.steady_state"):
        bg.load_scene(scene)


def test_an_elastically_unstable_equilibrium_is_not_a_stable_grown_state():
    """``stable`` needs both: every growth eigenvalue decaying and the equilibrium elastically stable (a
    negative radial or axial stiffness, past a limit point, is unstable whatever the growth modes do)."""
    from biogrowth.linear_stability import Stability
    decaying = np.array([-0.5 + 0j, -2.0 + 0j])
    kw = dict(t=20.0, eigenvalues=decaying, shapes=np.ones((2, 1, 3)), R=np.linspace(0.71, 0.97, 3))
    assert Stability(radial_stiffness=1.0, axial_stiffness=2.0, **kw).stable
    for radial, axial in ((-1.0, 2.0), (1.0, -2.0)):
        st = Stability(radial_stiffness=radial, axial_stiffness=axial, **kw)
        assert not st.elastic and not st.stable and st.slowest_rate < 0
