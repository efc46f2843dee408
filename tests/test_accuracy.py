"""The accuracy asked for is the accuracy delivered (within a small factor), by default settings."""
import numpy as np
import pytest

import biogrowth as bg
from biogrowth.scene import load_scene

T_END = 10.6          # the growth transient of the paper scene lives in the first time unit


def history(rtol, **kw):
    scene = load_scene("media-hgo-kg0.001")
    sim = bg.Simulation(scene.artery, scene.protocol, homeostatic_time=5.0, onset_time=10.0,
                        rtol=rtol, end_time=T_END, **kw)
    return sim.run(T_END), sim


@pytest.fixture(scope="module")
def reference():
    return history(1e-12, nodes_per_layer=16, method="Radau")[0]


@pytest.mark.parametrize("rtol", [1e-4, 1e-6, 1e-8])
def test_requested_tolerance_is_delivered_within_a_small_factor(reference, rtol):
    h, sim = history(rtol, nodes_per_layer="auto")
    times = np.linspace(10.0, T_END, 61)
    err = max(abs(h.at(t, "g")[0] / reference.at(t, "g")[0] - 1) for t in times)
    assert err <= 3 * rtol, (rtol, err, sim.model.nodes_per_layer)
    assert err >= 1e-3 * rtol, f"{err:.1e} at rtol {rtol:g}: far more accurate than asked (wasted work)"


def test_auto_resolution_grows_with_the_accuracy_asked_and_with_the_gradient_term():
    plain = load_scene("media-hgo-kg0.001")
    grad = load_scene("fig7-gradient")
    n = {}
    for name, scene in (("plain", plain), ("gradient", grad)):
        for rtol in (1e-4, 1e-8):
            n[name, rtol] = bg.simulation.choose_nodes(scene.artery, scene.protocol, 5.0, 10.0, 20.0, rtol)
    assert n["plain", 1e-4] <= n["plain", 1e-8]
    assert n["gradient", 1e-8] > n["plain", 1e-8]


def test_auto_nodes_are_chosen_once_per_scene_shape(monkeypatch):
    """nodes_per_layer: auto remembers its choice by the scene's shape (issue 18): a second simulation of the
    same scene does not probe again; another rtol, another law parameter or eigenstrain does."""
    from biogrowth import simulation
    calls = []
    probe = simulation._probe_nodes
    monkeypatch.setattr(simulation, "_node_cache", {})
    monkeypatch.setattr(simulation, "_probe_nodes", lambda *a: calls.append(a) or probe(*a))
    scene = load_scene("media-neohookean-kg0.001")

    def run(artery=scene.artery, rtol=1e-4):
        return bg.Simulation(artery, scene.protocol, homeostatic_time=5.0, onset_time=10.0, rtol=rtol,
                             end_time=12.0, nodes_per_layer="auto").model.nodes_per_layer
    n = run()
    assert run() == n and len(calls) == 1
    run(rtol=1e-6)
    assert len(calls) == 2
    layer = scene.artery.layers[0]
    stiffer = bg.Artery([bg.Layer(layer.inner_radius, layer.outer_radius, bg.NeoHookean(mu=2 * layer.elastic.mu),
                                  layer.growth_energy, layer.dissipation, name=layer.name)])
    run(stiffer)
    assert len(calls) == 3
    bent = bg.Artery([bg.Layer(layer.inner_radius, layer.outer_radius, layer.elastic, layer.growth_energy,
                               layer.dissipation, name=layer.name, omega2=bg.LinearEigenstrain(0.0, 0.1))])
    run(bent)
    assert len(calls) == 4
