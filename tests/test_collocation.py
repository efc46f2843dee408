"""The default time integrator, Radau IIA collocation of growth and equilibrium together
(biogrowth.collocation): its coefficients, its order on the real problem, its dense output."""
import numpy as np
import pytest

import biogrowth as bg
from biogrowth.collocation import Collocation, default_stages, radau_iia, stage_inverses, stage_solve
from biogrowth.history import lagrange
from biogrowth.scene import load_scene

T0, T1 = 10.5, 12.5          # past the fast initial layer of the transient (onset at 10): the smooth regime


@pytest.mark.parametrize("s", range(1, 15))
def test_radau_iia_coefficients_meet_the_order_conditions(s):
    """Stage order s (A integrates degree s-1 exactly), quadrature order 2s-1 (b = last row of A),
    c_s = 1, and the Legendre transform inverts the interpolation."""
    c, A, legendre = radau_iia(s)
    assert c[-1] == 1.0 and np.all(np.diff(c) > 0) and c[0] > 0
    for k in range(s):
        np.testing.assert_allclose(A @ c ** k, c ** (k + 1) / (k + 1), rtol=0, atol=1e-13)
    b = A[-1]
    for k in range(2 * s - 1):
        assert abs(b @ c ** k - 1 / (k + 1)) < 1e-13, k
    if s <= 10:     # and no more than 2s - 1 (5.9e-12 at s = 10; 2.3e-14 at 12, below what rounding resolves)
        assert abs(b @ c ** (2 * s - 1) - 1 / (2 * s)) > 1e-12
    nodes = np.concatenate([[0.0], c])
    x = np.linspace(0, 1, 7)
    values = np.cos(3 * nodes)
    from numpy.polynomial import legendre as L
    np.testing.assert_allclose(L.legval(2 * x - 1, legendre @ values), lagrange(nodes, x) @ values, atol=1e-12)


def start(scene="media-hgo-kg0.001", nodes=8):
    sc = load_scene(scene)
    sim = bg.Simulation(sc.artery, sc.protocol, homeostatic_time=5.0, onset_time=10.0, nodes_per_layer=nodes,
                        rtol=1e-11)
    sim.advance(T0)
    return sim


def integrate(sim, t_end, **kw):
    system = sim._growth_system(t_end)
    fl, load = system.equilibrium(sim.u[0], sim.t)
    col = Collocation(system, sim.t, sim.u, system.unknowns(fl.s, fl.lam, load.mode), sim.q, t_end, **kw)
    steps = []
    while col.status == "running":
        steps.append(col.step())
    return col, steps


@pytest.fixture(scope="module")
def onset():
    return start()


@pytest.fixture(scope="module")
def reference(onset):
    col, _ = integrate(onset, T1, rtol=1e-11, stages=7)
    return col.u[0]



@pytest.mark.parametrize("s", range(1, 17))
def test_stage_systems_through_half_the_eigenvalues_match_the_dense_solve(s):
    """``(I - h A (x) J)^-1 rhs`` from one inverse per conjugate pair of eigenvalues of A equals the
    dense solve of the ``s n`` system, to rounding amplified by the conditioning of the eigenvectors."""
    rng = np.random.default_rng(s)
    V, n, h = 3, 6, 0.4
    J = rng.normal(size=(V, n, n)) - 2.0 * np.eye(n)
    rhs = rng.normal(size=(V, s, n))
    inverses = stage_inverses(J, h, s)
    assert inverses.shape == (V, (s + 1) // 2, n, n)
    x = stage_solve(inverses, rhs)
    A = radau_iia(s)[1]
    cond = np.linalg.cond(np.linalg.eig(A)[1])
    for v in range(V):
        dense = np.linalg.solve(np.eye(s * n) - h * np.kron(A, J[v]), rhs[v].ravel())
        assert np.max(np.abs(x[v].ravel() - dense)) <= 10 * cond * np.finfo(float).eps * np.max(np.abs(dense))


def test_default_stages_grow_with_the_digits_asked_for():
    rtols = (1e-2, 1e-4, 1e-6, 1e-8, 1e-9, 1e-10, 1e-13)
    assert [default_stages(r) for r in rtols] == [12] * 7                          # a single run
    assert [default_stages(r, coupled=True) for r in rtols] == [8, 8, 8, 8, 9, 10, 10]   # ... with kappa_hat > 0
    assert [default_stages(r, 100 * 12) for r in rtols] == [4, 4, 6, 7, 8, 9, 9]  # a batch of variants
    assert [default_stages(r, 100 * 12, True) for r in rtols] == [4, 4, 6, 7, 8, 9, 9]

@pytest.mark.parametrize("s", [2, 3])
def test_fixed_steps_converge_at_order_2s_minus_1(onset, reference, s):
    """On the paper scene's transient: halving the step divides the end error by ~2^(2s-1)."""
    errors = []
    for h in (0.5, 0.25, 0.125):
        col, _ = integrate(onset, T1, rtol=1e-11, stages=s, fixed_step=h)
        errors.append(np.max(np.abs(col.u[0] - reference)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - (2 * s - 1)) < 0.6), (errors, orders)


def test_stage_order_governs_the_dense_output(onset):
    """Between the nodes the collocation polynomial (the dense output) is accurate to order s + 1."""
    errors = []
    s = 3
    for h in (0.25, 0.125):
        _, steps = integrate(onset, T0 + h, rtol=1e-11, stages=s, fixed_step=h)
        first = steps[0]
        nodes = np.concatenate([[0.0], radau_iia(s)[0]])
        values = np.vstack([onset.u, first.U[0]])
        mid = lagrange(nodes, [0.5])[0] @ values                       # u(T0 + h/2) from the polynomial
        ref, _ = integrate(onset, T0 + h / 2, rtol=1e-11, stages=7)
        errors.append(np.max(np.abs(mid - ref.u[0])))
    order = np.log2(errors[0] / errors[1])
    assert s + 0.5 < order < 2 * s - 1 + 0.5, (errors, order)


@pytest.fixture(scope="module")
def dense_reference(onset):
    """u(t) on [T0, T1] from a tight run's collocation polynomials (the dense output)."""
    _, steps = integrate(onset, T1, rtol=1e-12, stages=7)
    starts = [(onset.t, onset.u[0])] + [(st.times[-1], st.U[0, -1]) for st in steps[:-1]]

    def at(t):
        for (t0, u0), st in zip(starts, steps):
            if t <= st.times[-1]:
                return lagrange(np.concatenate([[t0], st.times]), [t])[0] @ np.vstack([u0, st.U[0]])
        raise ValueError(t)
    return at


@pytest.mark.parametrize("s", [8, 12])
def test_error_estimate_follows_the_step_error(onset, dense_reference, s):
    """The spectral-tail estimate of one step from the state at T0, against the step's true error at
    its stages (relative to the tolerance): a step twice over the tolerance is rejected, and where
    the error is not lost in the reference's own (~5e-4 units here) the estimate is within a small
    factor of it (measured 0.47-15 at 8 stages, 1.6-5.4 at 12; rtol 1e-10, h = 0.25 ... 2)."""
    rtol = 1e-10
    system = onset._growth_system(T1)
    fl, load = system.equilibrium(onset.u[0], onset.t)
    y0 = system.unknowns(fl.s, fl.lam, load.mode)
    checked = 0
    for h in (0.25, 0.5, 1.0, 2.0):
        col = Collocation(system, onset.t, onset.u, y0, onset.q, T1, rtol, stages=s)
        out, why = col._newton(h)
        assert out is not None, why
        Z = out[0]
        scale = col.atol + col.rtol * np.abs(onset.u[0])
        true = max(np.max(np.abs(onset.u[0] + Z[0, k] - dense_reference(onset.t + c * h)) / scale)
                   for k, c in enumerate(col.c))
        est = col.error(Z)
        if true > 2:
            assert est > 1, (h, est, true)
        if true > 0.1:
            assert 0.3 * true <= est <= 50 * true, (h, est, true)
            checked += 1
    assert checked >= 2
    # and the adaptive steps use it: every stage of the run within a few tolerances of the reference
    # (without the error control the steps grow 4x each and the error reaches ~100 tolerances)
    _, steps = integrate(onset, T1, rtol=rtol, stages=s)
    scale = rtol + rtol * np.abs(onset.u[0])
    worst = max(np.max(np.abs(U - dense_reference(t)) / scale) for st in steps for t, U in zip(st.times, st.U[0]))
    assert worst < 3, worst


def test_adaptive_steps_grow_as_the_transient_decays():
    sim = start()
    sim = bg.Simulation(sim.artery, sim.protocol, homeostatic_time=5.0, onset_time=10.0, nodes_per_layer=8,
                        rtol=1e-6)
    sim.advance(10.0)
    for stages in (8, None):                 # 8 stages, and the default for a single run (12)
        col, steps = integrate(sim, 20.0, rtol=1e-6, stages=stages)
        h = np.diff([10.0] + [st.times[-1] for st in steps])
        # from the fast initial layer to large steps once growth saturates (x25 at 8 stages, x13 at 12,
        # whose first step is longer)
        assert h[-2] > (20 if stages == 8 else 10) * h[0]
        assert len(steps) < 30 and col.rejected <= 3


def test_history_dense_output_is_the_collocation_polynomial(tmp_path):
    sc = load_scene("media-hgo-kg0.001")
    sim = bg.Simulation(sc.artery, sc.protocol, homeostatic_time=5.0, onset_time=10.0, nodes_per_layer=8,
                        rtol=1e-6)
    h = sim.run(12.0)
    steps = h["step"]
    k = int(np.flatnonzero(steps >= 0)[3])           # a stage of some step after onset
    idx = np.flatnonzero(steps == steps[k])
    idx = np.concatenate([[idx[0] - 1], idx])
    t = 0.5 * (h.t[idx[1]] + h.t[idx[2]])
    expected = lagrange(h.t[idx], [t])[0] @ h["g"][idx]
    np.testing.assert_allclose(h.at(t, "g"), expected, rtol=0, atol=1e-14)
    np.testing.assert_allclose(h.at(h.t[k], "g"), h["g"][k], rtol=0, atol=0)
    h.save(tmp_path / "h.npz")
    loaded = bg.History.load(tmp_path / "h.npz")
    assert np.array_equal(loaded["step"], steps)
    np.testing.assert_array_equal(loaded.at(t, "g"), h.at(t, "g"))


def paper_simulation(scene="media-hgo-kg0.001", **kw):
    sc = load_scene(scene)
    kw.setdefault("nodes_per_layer", 8)
    kw.setdefault("rtol", 1e-6)
    return bg.Simulation(sc.artery, sc.protocol, homeostatic_time=5.0, onset_time=10.0, **kw), sc


@pytest.mark.parametrize("extra", [[10.0 + 2e-15], [12.0, 12.0 + 2e-15]], ids=["after-onset", "two-outputs"])
def test_events_a_rounding_error_apart_are_carried_over_not_integrated(extra):
    sim, _ = paper_simulation(output_times=extra)
    h = sim.run(13.0)
    assert h.t[-1] == 13.0 and np.all(np.isfinite(h["g"]))
    ref, _ = paper_simulation(output_times=extra[:-1])   # the same events without the sliver
    np.testing.assert_allclose(h["g"][-1], ref.run(13.0)["g"][-1], rtol=1e-12)


def test_a_limit_point_after_onset_is_an_equilibrium_error_not_a_crawl():
    """The pressure ramps past the neo-Hookean tube's limit point (0.936 kPa) right after onset."""
    sc = load_scene("media-neohookean-kg0.001")
    protocol = bg.Protocol([[0, 0.0], [5, 0.7365], [10, 0.9206], [10.2, 30.0], [20, 30.0]], {"stretch": 1.0})
    sim = bg.Simulation(sc.artery, protocol, homeostatic_time=5.0, onset_time=10.0, nodes_per_layer=12, rtol=1e-6)
    with pytest.raises(bg.NoEquilibriumError, match="largest reachable pressure 0.936") as info:
        sim.run(20.0)
    assert 10.0 < info.value.time < 10.001 and sim.steps < 50
    assert info.value.history.t[-1] <= info.value.time


def test_rates_are_not_interpolated_across_a_restart():
    """gdot jumps at onset and at a kappa_g step; the first step's dense output must not use the
    previous segment's rate (g itself is continuous and uses it)."""
    sim, _ = paper_simulation()
    h = sim.run(10.05)
    seg, steps = h["segment"], h["step"]
    first = np.flatnonzero(steps >= 0)[:2]               # the first two stages after onset
    t = 0.5 * (h.t[first[0]] + h.t[first[1]])
    fine, _ = paper_simulation(rtol=1e-10)
    ref = fine.run(10.05)
    assert abs(h.at(t, "gdot")[0] / ref.at(t, "gdot")[0] - 1) < 1e-4
    assert abs(h.at(t, "g")[0] / ref.at(t, "g")[0] - 1) < 1e-7
    assert seg[first[0] - 1] != seg[first[0]]             # the step does start at a restart


def test_a_step_that_starts_at_rest_converges_at_once():
    """At the steady state the first Newton correction is exactly zero (no 0/0 in its rate)."""
    sim, _ = paper_simulation()
    sim.run(10.0)
    steady = sim.steady_state(10.0)
    system = sim._growth_system(12.0)
    assert sim.model.n_dof == sim.model.grid.size          # no shared nodes: the dofs are the nodal g
    u = steady["g"]
    fl, load = system.equilibrium(u, 10.0)
    col = Collocation(system, 10.0, u, system.unknowns(fl.s, fl.lam, load.mode), sim.q, 12.0, rtol=1e-6)
    while col.status == "running":
        col.step()
    np.testing.assert_allclose(col.u[0], u, rtol=1e-9)


# ---------------------------------------------------------------------------- output times from the dense output
def test_output_times_inside_growth_are_served_by_the_dense_output_not_by_restarts():
    """Output times past onset do not stop the integrator (issue 18): the steps are those of a run without
    them, and the state at each is recorded, solved at the step's collocation polynomial -- in equilibrium,
    and within the tolerance of a run that stops there exactly (advance)."""
    outputs = [10.3, 11.0, 12.0, 15.0]
    sim, _ = paper_simulation(output_times=outputs)
    h = sim.run(20.0)
    plain, _ = paper_simulation()
    h0 = plain.run(20.0)
    assert sim.steps == plain.steps and len(h) == len(h0) + len(outputs)
    assert np.array_equal(h["segment"][-1], h0["segment"][-1])            # no restart
    stopped, _ = paper_simulation()
    for t in outputs:
        k = np.flatnonzero(h.t == t)
        assert len(k) == 1 and h["step"][k[0]] >= 0                      # a state of the covering step
        exact = stopped.advance(t)
        for name in ("g", "r", "sigma_tt"):
            np.testing.assert_allclose(h[name][k[0]], exact[name], rtol=3e-6)
        np.testing.assert_allclose(h["lam"][k[0]], exact["lam"], rtol=3e-6)
    # the recorded output state is an equilibrium of its own g (solved, not interpolated)
    m = sim.model
    k = int(np.flatnonzero(h.t == 11.0)[0])
    state = h.state(k)
    load = sim.protocol.load(11.0, 11.0, float(sim.N_frozen[0]))
    fl = m.solve(state["g"][None], load, m.growth_laws(11.0), (state["r_i"] ** 2, state["lam"]))
    np.testing.assert_allclose(fl.r, state["r"], rtol=1e-9)
    # dense output between the stages passes through the recorded output state
    np.testing.assert_allclose(h.at(11.0, "g"), state["g"], rtol=0, atol=0)
    t = 0.5 * (h.t[k] + h.t[k + 1])
    np.testing.assert_allclose(h.at(t, "g"), h0.at(t, "g"), rtol=1e-9)


def test_advance_still_stops_exactly_at_its_time():
    """advance(t) leaves the simulation at t (its state, not a dense one), also at an output time."""
    sim, _ = paper_simulation(output_times=[11.0])
    sim.run(10.5)
    first = sim._segment
    state = sim.advance(11.0)
    assert sim.t == 11.0 and state.t == 11.0 and sim.history["step"][-1] >= 0 and sim._segment == first + 1
    sim.run(12.0)
    assert sim._segment == first + 2                                      # restarted at 11
    once, _ = paper_simulation(output_times=[11.0])
    once.run(10.5)
    once.run(12.0)
    assert once._segment == first + 1                                     # served densely, no stop
