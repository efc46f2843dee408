"""Where methods fail: the default is stable where explicit methods are not, and a failure is an
error (with the history kept), never numbers (docs/performance.md, stability map)."""
import numpy as np
import pytest

import biogrowth as bg
from biogrowth.scene import load_scene


def simulation(name, method, rtol, nodes, max_steps=200_000):
    scene = load_scene(name)
    return bg.Simulation(scene.artery, scene.protocol, homeostatic_time=5.0, onset_time=10.0,
                         nodes_per_layer=nodes, rtol=rtol, method=method, max_steps=max_steps)


def test_default_method_is_stable_on_the_stiff_gradient_scene_where_explicit_ones_stall():
    """kappa_hat > 0 on a fine grid: stiffness grows like n^4; RK45 needs thousands of steps."""
    t_end = 10.5
    default = bg.Simulation.__init__.__kwdefaults__["method"]
    for method in (default, "BDF"):
        sim = simulation("fig7-gradient", method, 1e-6, 24, max_steps=400)
        h = sim.run(t_end)
        assert h.t[-1] == t_end and np.all(np.isfinite(h["g"])) and sim.steps < 100, (method, sim.steps)
    explicit = simulation("fig7-gradient", "RK45", 1e-6, 24, max_steps=400)
    with pytest.raises(bg.SolverError, match="max_steps") as info:
        explicit.run(t_end)
    kept = info.value.history
    assert kept is not None and len(kept) > 0 and kept.t[-1] < t_end
    assert np.all(np.isfinite(kept["g"]))


def test_an_unstable_integration_is_reported_not_returned():
    """DOP853 at a loose tolerance on the stiff growth ODE drives g out of its range: the run stops
    with a BiogrowthError that keeps the (finite) history, instead of returning numbers, and says
    that the explicit method is the likely cause. (At rtol 1e-3 the equilibrium of a trial state
    fails; at 1e-4, the edge, g itself leaves (0, inf).)"""
    sim = simulation("media-hgo-kg0.001", "DOP853", 1e-3, 12)
    with pytest.raises(bg.NoEquilibriumError, match="DOP853 is explicit and the growth equation is stiff") as info:
        sim.run(20.0)
    kept = getattr(info.value, "history", None) or sim.history
    assert 10.0 < kept.t[-1] < 20.0
    assert np.all(np.isfinite(kept["g"])) and np.all(kept["g"] > 0)


@pytest.mark.parametrize("bad", [0.0, -0.5, np.nan, np.inf])
def test_a_growth_factor_out_of_range_is_a_solver_error(bad):
    sim = simulation("media-hgo-kg0.001", "BDF", 1e-6, 8)
    sim.run(10.0)
    system = sim._growth_system(12.0)
    g = np.ones(sim.model.grid.size)
    g[3] = bad
    with pytest.raises(bg.SolverError, match=r"the growth factor left \(0, inf\) at t = 10.5") as info:
        system.check_growth(g, 10.5)
    assert info.value.time == 10.5
