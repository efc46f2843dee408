"""The built-in paper scenes make the choices their comments state (MODEL.md §8.7-8.9)."""
import numpy as np
import pytest

import biogrowth as bg
from biogrowth.mechanics import Model
from biogrowth.scene import load_scene


def normotensive_inner_radius(name, nodes=12):
    scene = load_scene(name)
    sim = bg.Simulation(scene.artery, scene.protocol, homeostatic_time=5.0, onset_time=10.0,
                        nodes_per_layer=nodes, pre_onset_samples=1)
    return sim.advance(5.0)["r_i"]


def test_isotropic_pressure_matches_the_anisotropic_inner_radius():
    """§8.9: the isotropic p0 is chosen so that r_i(t = 5) equals the anisotropic one."""
    r_aniso = normotensive_inner_radius("media-hgo-kg0.001")
    for name in ("media-neohookean-kg0.001", "media-neohookean-kg0.1"):
        assert normotensive_inner_radius(name) == pytest.approx(r_aniso, rel=1e-9)
        scene = load_scene(name)
        p = dict(scene.protocol.pressure.points)
        assert p[10] == pytest.approx(1.25 * p[5], rel=1e-12)       # the same relative step


def test_literal_isotropic_pressure_is_beyond_the_limit_point():
    """§8.9: p0 = 0.4 mu exceeds mu/lam ln(Ro/Ri) = 0.312 mu; the run says so before growing."""
    scene = load_scene("media-neohookean-literal")
    sim = scene.simulation()
    with pytest.raises(bg.NoEquilibriumError) as info:
        sim.run(scene.run.end_time)
    err = info.value
    limit = 3.0 * np.log(0.97 / 0.71)
    assert err.requested > limit and err.largest < limit
    assert err.largest == pytest.approx(limit, rel=2e-3)
    assert err.time is not None and err.time <= 5.0
    assert "1.2" in str(err) and f"{err.largest:.6g}" in str(err)


@pytest.mark.parametrize("name", ["media-hgo-kg0.001-literal", "media-hgo-kg0.1-literal"])
def test_literal_units_grow_within_a_thousandth_of_a_time_unit(name):
    """§8.8: read in kPa, kappa_g barely matters and growth completes almost at once."""
    scene = load_scene(name)
    sim = bg.Simulation(scene.artery, scene.protocol, homeostatic_time=5.0, onset_time=10.0,
                        nodes_per_layer=8, rtol=1e-6, output_times=[10.01])
    sim.advance(10.01)
    g_fast = sim.history["g"][-1]
    g_steady = sim.steady_state()["g"]
    np.testing.assert_allclose(g_fast, g_steady, rtol=1e-6)


def test_paper_scene_protocol_freezes_the_wall_force_at_t_h():
    """§8.7: lam = 1 until t_h = 5, then the wall force reached there is held."""
    scene = load_scene("media-hgo-kg0.001")
    sim = bg.Simulation(scene.artery, scene.protocol, homeostatic_time=5.0, onset_time=10.0,
                        nodes_per_layer=8, rtol=1e-6)
    h = sim.run(10.5)
    before, after = h.t <= 5.0, h.t > 5.0
    assert np.all(h["lam"][before] == 1.0)
    held = h["N"][np.flatnonzero(before)[-1]]
    # held to the equilibrium residual of the run, relative to the scale the solver measures it by
    scale = np.abs(held) + np.abs(h["N"][after]) + np.pi * h["r_i"][after] ** 2 * np.abs(h["p_i"][after])
    assert np.all(np.abs(h["N"][after] - held) <= Model.equilibrium_tol(1e-6) * scale)
    assert np.ptp(h["lam"][after]) > 1e-3        # lam is free once the force is held
