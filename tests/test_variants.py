"""A batch of scene variants advanced together (Simulation with lists of arteries and protocols).

The batch takes common steps (set by its worst variant), so each variant's answer agrees with
its own run to the time-integration tolerance; steady states (Newton, no steps) agree to rounding.
A batch of identical variants is the single run to rounding: the batching itself adds nothing.
Rounding differs with the shapes of the batched products, and the step-size control amplifies it
in the step times -- its error estimate, a Legendre tail far below the tolerance, carries the
rounding of the stages --: over 2-8 identical variants the step times of this test's run (rtol
1e-6, 12 stages) differ by up to 1.1e-8 relative (6e-8 at rtol 1e-8), and so the recorded states
between events (5e-9 in g). At the events and outputs, where both runs stop exactly, they agree to
8e-15: the steps are so far below the tolerance that their choice does not show; within the batch
the variants take the same steps and agree to rounding. The bounds: 1e-12 at the outputs, 1e-6
for the step times, 1e-7 for the states at them, 1e-13 within the batch.
"""
from __future__ import annotations

import numpy as np
import pytest

import biogrowth as bg
from biogrowth.errors import InvalidInputError, SolverError
from biogrowth.scene import load_scene
from biogrowth.studies import apply_parameters, base_dict

FAST = {"run.end_time": 14.0, "run.output_times": [5.0, 10.0, 12.0, 14.0], "run.nodes_per_layer": 8}


def scenes(base, variants, **fixed):
    d = apply_parameters(base_dict(base), {**FAST, **fixed})
    return [load_scene(apply_parameters(d, v)) for v in variants]


def settings(sc, **kw):
    return {**sc.settings(), **kw}


def run_batch(scs, **kw):
    sim = bg.Simulation([s.artery for s in scs], [s.protocol for s in scs], **settings(scs[0], **kw))
    histories = sim.run(scs[0].run.end_time)
    return sim, histories, sim.steady_state()


def run_alone(sc, **kw):
    sim = sc.simulation() if not kw else bg.Simulation(sc.artery, sc.protocol, **settings(sc, **kw))
    history = sim.run(sc.run.end_time)
    return history, sim.steady_state()


def test_identical_variants_reproduce_the_single_run():
    sc = scenes("media-hgo-kg0.001", [{}])[0]
    sim, histories, steady = run_batch([sc] * 3)
    alone, alone_steady = run_alone(sc)
    for h, st in zip(histories, steady):
        assert len(h) == len(alone)
        np.testing.assert_allclose(h.t, alone.t, rtol=1e-6)   # the same steps, up to the controller's rounding
        for name in ("g", "r_i"):                             # and the states at them, up to that shift
            np.testing.assert_allclose(h[name], alone[name], rtol=1e-7, atol=0, err_msg=name)
        for name in ("t", "g", "r_i", "sigma_tt"):            # within the batch: the same steps and states
            np.testing.assert_allclose(h[name], histories[0][name], rtol=1e-13, atol=0, err_msg=name)
        for t in sc.run.output_times:
            for name in ("g", "r", "sigma_tt", "lam", "N"):
                np.testing.assert_allclose(h.at(t, name), alone.at(t, name), rtol=1e-12, atol=0, err_msg=f"{name}({t})")
        np.testing.assert_allclose(st["g"], alone_steady["g"], rtol=1e-12, atol=0)


CASES = {
    "one layer": ("media-hgo-kg0.001", [{"kappa_g": 0.001, "mu": 3.0}, {"kappa_g": 0.05, "mu": 2.6, "k2": 0.5},
                                        {"kappa_g": 0.01, "K": 10.0, "dp0_fraction": 0.4}]),
    "two layers": ("fig6-two-layers", [{}, {"layers.1.elastic.mu": 0.5, "kappa_g": 0.1},
                                       {"layers.0.elastic.k1": 3.0, "K": 50.0}]),
    "gradient": ("fig7-gradient", [{}, {"kappa_hat": 0.3}, {"kappa_hat": 0.05, "kappa_g": 0.1}]),
    "kappa_g step": ("fig5-kappa-step", [{}, {"mu": 2.5}, {"K": 20.0}]),
    "eigenstrain": ("fig7-omega2-linear", [{}, {"mu": 3.5}, {"k2": 1.0}]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_each_variant_matches_its_own_run(case):
    base, variants = CASES[case]
    rtol = 1e-8
    scs = scenes(base, variants, **({"run.end_time": 24.0, "run.output_times": [10.0, 22.0, 24.0]}
                                   if case == "kappa_g step" else {}))
    sim, histories, steady = run_batch(scs, rtol=rtol)
    outputs = scs[0].run.output_times
    steps_alone = []
    for sc, h, st in zip(scs, histories, steady):
        alone, alone_steady = run_alone(sc, rtol=rtol)
        steps_alone.append(alone.meta["steps"])
        for t in outputs:
            for name in ("g", "r", "sigma_tt"):
                a, b = h.at(t, name), alone.at(t, name)
                assert np.max(np.abs(a - b) / np.maximum(np.abs(b), 1.0)) < 5 * rtol, (sc.name, t, name)
        np.testing.assert_allclose(st["g"], alone_steady["g"], rtol=1e-11)
        np.testing.assert_allclose(st["r"], alone_steady["r"], rtol=1e-11)
    # the common steps are about those of the most demanding variant (measured: at most 1-2 more)
    assert min(steps_alone) <= sim.steps <= 1.25 * max(steps_alone), (sim.steps, steps_alone)


def test_variants_of_different_shape_are_refused():
    a, b = scenes("media-hgo-kg0.001", [{}, {"k1": 0.0}])
    with pytest.raises(InvalidInputError, match="different structure"):
        bg.Simulation([a.artery, b.artery], [a.protocol, b.protocol], **a.settings())
    c = scenes("media-hgo-kg0.001", [{"layers.0.outer_radius": 1.3}])[0]
    with pytest.raises(InvalidInputError, match="geometry"):
        bg.Simulation([a.artery, c.artery], a.protocol, **a.settings())
    with pytest.raises(InvalidInputError, match="collocation"):
        bg.Simulation([a.artery, a.artery], a.protocol, **settings(a, method="BDF"))
    with pytest.raises(InvalidInputError, match="one protocol per artery"):
        bg.Simulation([a.artery, a.artery], [a.protocol] * 3, **a.settings())


def test_a_failing_variant_is_named():
    """A variant beyond the limit point fails the batch's pre-onset equilibria, and is named."""
    ok, bad = scenes("media-neohookean-kg0.001", [{}, {"mu": 0.5}])
    with pytest.raises(SolverError) as info:
        run_batch([ok, bad, ok])
    assert info.value.variants == [1]
    with pytest.raises(bg.NoEquilibriumError):              # alone, it says why
        run_alone(bad)


def test_advance_and_step_return_one_state_per_variant():
    scs = scenes("media-hgo-kg0.001", [{"kappa_g": 0.5}, {"kappa_g": 2.0}])
    sim = bg.Simulation([s.artery for s in scs], [s.protocol for s in scs], **scs[0].settings())
    at5 = sim.advance(5.0)
    assert len(at5) == 2 and all(st.t == 5.0 for st in at5)
    assert at5[0]["r_i"] == at5[1]["r_i"]                  # no growth before onset: kappa_g does not matter yet
    sim.advance(10.0)
    after = sim.step(12.0)
    assert len(after) == 2 and after[0].t == after[1].t > 10.0
    assert after[0]["g"][0] > after[1]["g"][0] > 1.0       # the softer growth energy grows faster
    assert all(h.meta["output_times"] == sim.output_times for h in sim.histories)


def test_a_broken_state_does_not_stop_the_others():
    """The batched equilibrium Newton holds a state whose iteration breaks down and names only it."""
    scs = scenes("media-hgo-kg0.001", [{}, {"kappa_g": 0.1}, {"kappa_g": 3.0}])
    sim = bg.Simulation([s.artery for s in scs], [s.protocol for s in scs], **scs[0].settings())
    sim.run(12.0)
    m = sim.model
    g = m.growth_of(sim.u) * 1.01                              # every variant needs a few iterations
    loads, laws = sim._loads([12.0], 12.0 + 1e-12), m.growth_laws(12.0)
    assert m.solve_many(g, loads, laws, sim.guess, fallback=False) is not None
    g[1] = 0.2                                               # variant 1 alone is unphysical
    with pytest.raises(SolverError) as info:
        m.solve_many(g, loads, laws, sim.guess, time=np.full(3, 12.0))
    assert info.value.variants == [1]


PAST_LIMIT = [[0.0, 0.0], [5.0, 0.7364831203932644], [10.0, 0.9206039004915805], [13.0, 2.3], [20.0, 2.3]]


def test_a_variant_losing_its_equilibrium_during_growth_is_named():
    """After onset the pressure rises past the limit point of the softest wall (mu = 3 kPa) only."""
    scs = scenes("media-neohookean-kg0.001", [{"mu": m, "loading.pressure": PAST_LIMIT} for m in (4.2, 3.0, 4.4)],
                 **{"run.nodes_per_layer": 6, "run.rtol": 1e-4})
    with pytest.raises(SolverError) as info:
        run_batch(scs)
    assert info.value.variants == [1] and 10.0 < info.value.time < 13.0
    # alone it says why: the limit point, reached while the pressure rises (largest ~ requested)
    with pytest.raises(bg.NoEquilibriumError) as alone:
        run_alone(scs[1])
    err = alone.value
    assert 10.0 < err.time < 13.0 and 0.999 * err.requested < err.largest <= err.requested


def test_steady_state_guess_for_a_batch():
    scs = scenes("media-hgo-kg0.001", [{"kappa_g": 0.5}, {"kappa_g": 2.0}])
    sim = bg.Simulation([s.artery for s in scs], [s.protocol for s in scs], **scs[0].settings())
    sim.advance(10.0)
    n = sim.model.n_dof
    one = sim.steady_state(guess=np.full(n, 1.1))            # one guess for every variant
    two = sim.steady_state(guess=np.full((2, n), 1.1))
    for a, b in zip(one, two):
        np.testing.assert_allclose(a["g"], b["g"], rtol=1e-12)
    with pytest.raises(InvalidInputError, match="guess"):
        sim.steady_state(guess=np.ones(n + 1))


def test_a_list_of_one_artery_is_a_batch_of_one():
    sc = scenes("media-hgo-kg0.001", [{}])[0]
    sim = bg.Simulation([sc.artery], [sc.protocol], **sc.settings())
    histories = sim.run(sc.run.end_time)
    steady = sim.steady_state()
    assert isinstance(histories, list) and len(histories) == 1 and isinstance(steady, list)
    alone, alone_steady = run_alone(sc)
    np.testing.assert_allclose(histories[0]["g"][-1], alone["g"][-1], rtol=1e-12)
    np.testing.assert_allclose(steady[0]["g"], alone_steady["g"], rtol=1e-12)
