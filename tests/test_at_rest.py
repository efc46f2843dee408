"""A wall at rest: nothing grows, and every solver says so (issue 19, class 1).

Under a load that never changes after the homeostatic time, ``M = M_h`` from onset on and the
growth equation's solution is ``g = 1`` (MODEL.md §6): the rates are zero up to rounding. Every
convergence test of the solvers must then accept the state in hand -- a relative test whose
scale is itself zero or rounding (zero pressure, zero axial force) must not demand the
impossible, and a Newton update already at rounding is convergence, not divergence. A solver
that cannot converge must never blame the physics (the load, a limit point).
"""
import numpy as np
import pytest

import biogrowth as bg
from biogrowth.mechanics import Model


def constant(name, pressure, **run):
    """The built-in scene ``name`` under a constant pressure (its axial control unchanged)."""
    scene = bg.load_scene(name).to_dict()
    scene["loading"]["pressure"] = pressure
    scene["run"].update(steady_state=True, **run)
    return scene


def assert_at_rest(summary):
    rows = summary["outputs"] + [summary["steady_state"]]
    for row in rows:
        assert abs(row["g_inner"] - 1) <= 1e-12 and abs(row["g_outer"] - 1) <= 1e-12, row


@pytest.mark.parametrize("pressure", [5.36, 0.0, 1e-9])
def test_a_constant_pressure_grows_nothing_on_the_default_method(pressure):
    """The issue's scene: media-hgo-kg0.001 held at one pressure (force control from t = 5)."""
    summary = bg.run_scene(constant("media-hgo-kg0.001", pressure))
    assert summary["solver"]["method"] == "collocation"
    assert_at_rest(summary)


@pytest.mark.parametrize("method", ["BDF", "Radau"])
def test_scipy_methods_find_the_steady_state_at_zero_pressure(method):
    """... and take no more steps there than under a load: the bookkeeping's error scale is the
    stored energy, zero here, so it has a floor (218 BDF steps against 28 before it had one)."""
    at_zero = bg.run_scene(constant("media-hgo-kg0.001", 0.0, method=method))
    assert_at_rest(at_zero)
    loaded = bg.run_scene(constant("media-hgo-kg0.001", 5.36, method=method))
    assert at_zero["solver"]["steps"] <= loaded["solver"]["steps"]


@pytest.mark.parametrize("name, pressure", [
    ("fig4-angle60", 13.4),                 # fibres at 60 degrees
    ("fig6-two-layers", 0.0),               # two layers, zero load
    ("fig7-gradient", 1e-9),                # the gradient term couples the nodes
    ("fig5-kappa-step", 6.7),               # a parameter step at t = 20 (a restart at rest)
    ("media-neohookean-kg0.1", 0.0),        # isotropic
    ("media-hgo-kg0.1-literal", 0.0),       # K = 0.03 kPa: fast growth, rates' rounding 1e3 x larger
])
def test_other_walls_at_rest(name, pressure):
    assert_at_rest(bg.run_scene(constant(name, pressure)))


@pytest.mark.parametrize("axial", [{"force": 0.0}, {"closed_end_force": 0.0}, {"stretch": 1.0}])
def test_zero_load_under_every_axial_control(axial):
    """Zero pressure and zero axial force: both rows of the equilibrium have a rounding-level scale."""
    scene = constant("media-hgo-kg0.001", 0.0)
    scene["loading"]["axial"] = axial
    assert_at_rest(bg.run_scene(scene))


def test_a_correction_at_rounding_is_an_equilibrium():
    """At zero load the residual's natural scale is rounding: only the correction can say it is solved."""
    h, scale = np.array([[1.9e-15]]), np.array([[2.3e-16]])        # measured at p_i = 0 (12 nodes)
    dx = np.array([2.2e-15])                                          # h / (s dP/ds): ten ulps of ln s
    assert Model.converged(h, scale, dx, 0 * dx, 1.0, Model.EQUILIBRIUM_TOL).all()
    assert not Model.converged(h, scale, 100 * dx, 0 * dx, 1.0, Model.EQUILIBRIUM_TOL).all()


def test_a_newton_failure_does_not_blame_the_load(monkeypatch):
    """A Newton that never converges, with the equilibrium there: the error says the solver failed."""
    from biogrowth import collocation

    monkeypatch.setattr(collocation.Collocation, "MAX_NEWTON", 0)      # no iteration can converge
    with pytest.raises(bg.SolverError) as info:
        bg.run_scene(constant("media-hgo-kg0.001", 5.36))
    text = str(info.value)
    assert "limit point" not in text and "check the loads" not in text
    assert "the equilibrium there exists" in text and "the solver failed" in text
