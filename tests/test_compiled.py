"""The compiled evaluation (biogrowth.compiled) against the numpy path, which stays the reference (issue 18).

Every array of Model.fields at every derivative level, for the built-in laws (neo-Hookean, HGO with and
without fibres, tension_only with its switch inside the wall, sheared fibres), one and two layers,
isotropic and anisotropic growth, batches of variants with their own parameters: equal to 1e-13 of each
array's scale. A law the kernel does not know keeps the numpy path.
"""
import numpy as np
import pytest

import biogrowth as bg
from biogrowth import compiled
from biogrowth.mechanics import Model
from biogrowth.scene import load_scene

pytestmark = pytest.mark.skipif(not compiled.enabled(), reason="numba not installed or BIOGROWTH_COMPILED=0")

FIELDS = ("r", "dvdR", "P", "P_scale", "N", "sigma_rr", "p", "M_a", "M", "force", "P_y", "N_y", "F_y", "P_g",
          "N_g", "F_g")
LOCAL = ("W", "sig", "psi_g", "Wi", "tau", "dtau", "tau_g", "psi_ge", "psi_gg")


def layer(elastic, kappa_g=1.0, R=(0.71, 0.97), name="media"):
    return bg.Layer(R[0], R[1], elastic, bg.QuadraticGrowthEnergy(kappa_g=kappa_g), bg.QuadraticDissipation(K=30.0),
                    name=name)


HGO = dict(mu=3.0, k1=2.36, k2=0.84, fiber_angles=(29.0, -29.0))
ARTERIES = {
    "hgo": lambda kg=1.0: bg.Artery([layer(bg.HGO(**HGO), kg)]),
    "neo-hookean": lambda kg=1.0: bg.Artery([layer(bg.NeoHookean(mu=3.0), kg)]),
    "hgo-k1-0": lambda kg=1.0: bg.Artery([layer(bg.HGO(mu=3.0, k1=0.0, k2=0.84), kg)]),
    # fibres at 60 degrees: I4 = 1 inside the wall of the loaded tube, so some nodes are switched off
    "tension-only": lambda kg=1.0: bg.Artery([layer(bg.HGO(mu=3.0, k1=2.36, k2=0.84, fiber_angles=(60.0, -60.0),
                                                           tension_only=True), kg)]),
    "sheared": lambda kg=1.0: bg.Artery([layer(bg.HGO(mu=3.0, k1=2.36, k2=0.0, fiber_angles=(40.0, 10.0)), kg)]),
    "two-layers": lambda kg=1.0: bg.Artery([layer(bg.HGO(**HGO), kg, (0.71, 0.84), "media"),
                                            layer(bg.HGO(mu=0.3, k1=5.0, k2=4.0, fiber_angles=(60.0, -60.0)), kg,
                                                  (0.84, 0.97), "adventitia")]),
}


def compare(model, q, s, lam, laws):
    assert model.compiled is not None
    for level in ("none", "equilibrium", "y", "g"):
        fast = model.fields(q, s, lam, laws, level)
        kernel, model.compiled = model.compiled, None
        try:
            ref = model.fields(q, s, lam, laws, level)
        finally:
            model.compiled = kernel
        for obj_fast, obj_ref, names in ((fast, ref, FIELDS), (fast.local, ref.local, LOCAL)):
            for name in names:
                x, y = getattr(obj_fast, name), getattr(obj_ref, name)
                if y is None:
                    assert x is None, (level, name)
                    continue
                assert x.shape == y.shape, (level, name)
                scale = max(np.max(np.abs(y)), 1e-300)
                assert np.max(np.abs(x - y)) <= 1e-13 * scale, (level, name, np.max(np.abs(x - y)) / scale)


def states(model, B, seed=0, spread=0.05):
    rng = np.random.default_rng(seed)
    q = 1.0 + spread * (rng.random((B, model.m, model.grid.size)) - 0.3)
    s = model.artery.inner_radius ** 2 * (1.0 + 0.4 * rng.random(B))
    lam = 0.95 + 0.2 * rng.random(B)
    return q, s, lam


@pytest.mark.parametrize("directions", [None, ["r", "t", "z"], ["t", "z"], ["t"]], ids=str)
@pytest.mark.parametrize("name", sorted(ARTERIES))
def test_compiled_fields_equal_the_numpy_path(name, directions):
    model = Model(ARTERIES[name](), [9] * len(ARTERIES[name]()), directions)
    q, s, lam = states(model, 5)
    compare(model, q, s, lam, model.growth_laws(10.0))


@pytest.mark.parametrize("directions", [None, ["r", "t", "z"]], ids=str)
def test_compiled_fields_of_a_batch_of_variants_take_each_variants_parameters(directions):
    kg = [1.0, 5.0, 0.3] if directions is None else [{"r": 100.0, "t": 1.0, "z": 2.0}, {"r": 50.0, "t": 3.0, "z": 1.0},
                                                     {"r": 10.0, "t": 0.1, "z": 7.0}]
    arteries = [bg.Artery([layer(bg.HGO(mu=mu, k1=k1, k2=k2, fiber_angles=(29.0, -29.0)), k)])
                for mu, k1, k2, k in zip((3.0, 2.0, 4.5), (2.36, 1.0, 0.5), (0.84, 0.0, 3.0), kg)]
    model = Model(arteries, 8, directions)
    q, s, lam = states(model, 3 * 4, seed=2)
    compare(model, q, s, lam, model.growth_laws(10.0))


def test_a_state_without_positive_r2_is_nan_as_on_the_numpy_path():
    model = Model(ARTERIES["hgo"](), 8)
    q, s, lam = states(model, 3)
    s[1] = -5.0                                          # r^2 < 0 at the inner wall
    fast = model.fields(q, s, lam, model.growth_laws(10.0), "g")
    assert np.isnan(fast.r[1]).all() and np.isfinite(fast.r[[0, 2]]).all()
    s[:] = -5.0
    with pytest.raises(FloatingPointError):
        model.fields(q, s, lam, model.growth_laws(10.0), "y")


def test_a_run_is_the_same_on_both_paths():
    """A whole simulation (pre-onset equilibria, collocation steps, a dense output) on the compiled and on the
    numpy path: the equilibria before onset equal to rounding; after it the same steps, whose lengths the
    step control's rounding moves by ~1e-8 (as for identical variants batched, docs/performance.md), so the
    states at the end -- an event, where both stop exactly -- agree to well within the tolerance."""
    def run(compiled_path):
        sc = load_scene("fig6-two-layers")
        sim = bg.Simulation(sc.artery, sc.protocol, homeostatic_time=5.0, onset_time=10.0, nodes_per_layer=8,
                            rtol=1e-6, output_times=[11.0])
        if not compiled_path:
            sim.model.compiled = None
        return sim, sim.run(13.0)
    (a, ha), (b, hb) = run(True), run(False)
    assert a.model.compiled is not None and a.steps == b.steps and len(ha) == len(hb)
    before = hb.t <= 10.0
    for name in ("g", "r", "sigma_tt", "N", "energy", "external_work"):
        scale = np.max(np.abs(hb[name]))
        assert np.max(np.abs(ha[name][before] - hb[name][before])) <= 1e-12 * scale, name
        assert np.max(np.abs(ha[name][-1] - hb[name][-1])) <= 1e-8 * scale, name


def test_laws_the_kernel_does_not_know_keep_the_numpy_path():
    user = bg.Artery([layer(bg.Monoclinic(lambda I: 1.5 * (I.I1 - 3)))])
    assert Model(user, 8).compiled is None
    total = bg.Artery([layer(bg.NeoHookean(mu=1.0) + bg.HGO(**HGO))])
    assert Model(total, 8).compiled is None

    class Softer(bg.QuadraticGrowthEnergy):            # a growth law of its own: the numpy path for its layer
        def dg(self, g, I):
            return 0.5 * super().dg(g, I)
    model = Model(bg.Artery([bg.Layer(0.71, 0.97, bg.HGO(**HGO), Softer(kappa_g=1.0), bg.QuadraticDissipation(K=30.0))]),
                  8)
    q, s, lam = states(model, 2)
    laws = model.growth_laws(10.0)
    assert model.compiled(q, s, lam, laws, "y") is None
    fl = model.fields(q, s, lam, laws, "y")
    np.testing.assert_allclose(fl.local.psi_g, 0.5 * (q - 1.0), rtol=1e-14)


def test_the_environment_switches_the_kernel_off(monkeypatch):
    monkeypatch.setenv("BIOGROWTH_COMPILED", "0")
    assert not compiled.enabled() and Model(ARTERIES["hgo"](), 8).compiled is None
