"""Scenes, run_scene and the command line (INTERFACE.md)."""
import copy
import json
import subprocess
import sys

import numpy as np
import pytest
import yaml

import biogrowth as bg
from biogrowth.scene import builtin_scenes, load_scene

SMALL = {
    "name": "small",
    "layers": [{
        "name": "media", "inner_radius": 0.71, "outer_radius": 0.97,
        "elastic": {"law": "hgo", "mu": 3.0, "k1": 2.36, "k2": 0.84, "fiber_angles": [29.0, -29.0]},
        "growth_energy": {"law": "quadratic", "kappa_g": 1.0, "kappa_hat": 0.0},
        "dissipation": {"law": "quadratic", "K": 30.0},
    }],
    "loading": {"pressure": [[0, 0.0], [5, 5.36], [10, 6.70], [12, 6.70]],
                "axial": {"stretch": 1.0, "force_control_from": 5.0}},
    "growth": {"homeostatic_time": 5.0, "onset_time": 10.0},
    "run": {"end_time": 10.5, "output_times": [5.0, 10.0, 10.5], "steady_state": True,
            "rtol": 1e-6, "nodes_per_layer": 8},
}

OUTPUT_KEYS = {"t", "p_i", "r_i", "r_o", "lam", "N", "thickness", "g_inner", "g_outer",
               "hoop_inner", "hoop_outer", "layers"}


@pytest.mark.parametrize("name", builtin_scenes())
def test_builtin_scenes_validate(name):
    scene = load_scene(name)
    assert scene.name == name
    assert len(scene.artery) >= 1


def test_run_scene_structure_and_values():
    summary = bg.run_scene(copy.deepcopy(SMALL))
    assert summary["scene"] == "small"
    assert [row["t"] for row in summary["outputs"]] == [5.0, 10.0, 10.5]
    for row in summary["outputs"]:
        assert set(row) == OUTPUT_KEYS
        assert row["thickness"] == pytest.approx(row["r_o"] - row["r_i"], rel=1e-14)
        assert set(row["layers"]) == {"media"}
    assert set(summary["steady_state"]) == OUTPUT_KEYS - {"t"}
    assert summary["outputs"][1]["g_inner"] == 1.0           # nothing grows before onset
    assert summary["outputs"][2]["g_inner"] > 1.0            # the pressure step drives growth
    assert set(summary["solver"]) == {"method", "nodes_per_layer", "rtol", "steps", "wall_s"}
    assert all(np.isfinite(v) for row in summary["outputs"] for k, v in row.items() if k != "layers")


@pytest.mark.parametrize("path, value, key", [
    (("layers", 0, "outer_radius"), 0.5, "layers.0"),
    (("layers", 0, "elastic", "mu"), -1.0, "layers.0.elastic.mu"),
    (("layers", 0, "dissipation", "K"), 0.0, "layers.0.dissipation.K"),
    (("layers", 0, "elastic", "fiber_angles"), [120.0, 0.0], "layers.0.elastic.fiber_angles"),
    (("growth", "onset_time"), 2.0, "(scene)"),
    (("run", "rtol"), 10.0, "run.rtol"),
])
def test_invalid_scenes_name_the_key(path, value, key):
    scene = copy.deepcopy(SMALL)
    node = scene
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    with pytest.raises(bg.InvalidInputError, match=key.replace(".", r"\.").replace("(", r"\(").replace(")", r"\)")):
        load_scene(scene)


def test_unknown_key_is_refused():
    scene = copy.deepcopy(SMALL)
    scene["run"]["end_tme"] = 3.0
    with pytest.raises(bg.InvalidInputError, match=r"run\.end_tme"):
        load_scene(scene)


def test_cli_matches_python_api(tmp_path):
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(SMALL))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "biogrowth.cli", "run", str(path), "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    written = json.loads((out / "summary.json").read_text())
    direct = bg.run_scene(copy.deepcopy(SMALL))
    for a, b in zip(written["outputs"], direct["outputs"]):
        for k in OUTPUT_KEYS - {"layers"}:
            assert a[k] == b[k]
    assert (out / "history.csv").exists() and (out / "growth.png").exists()
    h = bg.History.load(out / "history.npz")
    assert h["g"].shape[1] == 8


def test_cli_invalid_scene_exit_code(tmp_path):
    bad = copy.deepcopy(SMALL)
    bad["layers"][0]["dissipation"]["K"] = -1.0
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(bad))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "biogrowth.cli", "run", str(path), "--out", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "K" in proc.stderr
    assert not (out / "summary.json").exists()


@pytest.mark.parametrize("name", builtin_scenes())
def test_builtin_scenes_round_trip(name):
    scene = load_scene(name)
    again = load_scene(scene.to_dict())
    assert again.to_dict() == scene.to_dict()
    assert repr(again.artery) == repr(scene.artery)


def test_objects_write_themselves_as_a_scene():
    layer = bg.Layer(0.71, 0.97, bg.NeoHookean(3.0), bg.QuadraticGrowthEnergy([[0, 100.0], [20, 1.0]]),
                     bg.QuadraticDissipation(30.0), omega2={"a": -1.9, "b": 1.54}, name="media")
    protocol = bg.Protocol([[0, 0], [5, 0.7]], {"closed_end_force": [[0, 0.0], [5, 1.0]]})
    scene = bg.scene.Scene.from_objects("code", bg.Artery([layer]), protocol, homeostatic_time=5,
                                        onset_time=5, end_time=6, output_times=[5, 6])
    d = scene.to_dict()
    assert d["layers"][0]["growth_energy"]["kappa_g"] == [[0.0, 100.0], [20.0, 1.0]]
    assert d["layers"][0]["eigenstrain"]["omega2"] == {"a": -1.9, "b": 1.54}
    assert d["loading"]["axial"] == {"closed_end_force": [[0.0, 0.0], [5.0, 1.0]]}
    assert load_scene(d).to_dict() == d


@pytest.mark.parametrize("mutate, message", [
    (lambda s: s["layers"][0]["elastic"].update(law="hgoo"), "did you mean 'hgo'"),
    (lambda s: s["layers"][0]["elastic"].update(mue=1.0), "did you mean 'mu'"),
    (lambda s: s["run"].update(output_time=[1.0]), "did you mean 'output_times'"),
])
def test_near_names_are_suggested(mutate, message):
    scene = copy.deepcopy(SMALL)
    mutate(scene)
    with pytest.raises(bg.InvalidInputError, match=message):
        load_scene(scene)


def test_a_users_law_joins_the_registry():
    from biogrowth.registry import register_law

    class MooneyRivlin(bg.ElasticEnergy):
        law = "mooney-rivlin-test"

        def __init__(self, c1: float, c2: float):
            self.c1, self.c2 = c1, c2

        def energy(self, I):
            return self.c1 * (I[0] - 3) + self.c2 * (I[1] - 3)

        def gradient(self, I):
            W = np.zeros_like(I)
            W[0], W[1] = self.c1, self.c2
            return W

        def hessian(self, I):
            return np.zeros((9,) + I.shape)

        def parameters(self):
            return {"c1": self.c1, "c2": self.c2}

    register_law("elastic", "mooney-rivlin-test", MooneyRivlin)
    scene = copy.deepcopy(SMALL)
    scene["layers"][0]["elastic"] = {"law": "mooney-rivlin-test", "c1": 1.0, "c2": 0.2}
    scene["loading"]["pressure"] = [[0, 0.0], [5, 0.5], [10, 0.6]]
    summary = bg.run_scene(scene)
    assert summary["outputs"][-1]["g_inner"] > 1.0
    assert load_scene(scene).to_dict()["layers"][0]["elastic"] == {"law": "mooney-rivlin-test", "c1": 1.0, "c2": 0.2}


def test_laws_without_a_file_form_are_refused_when_written():
    base = bg.Layer(0.71, 0.97, bg.NeoHookean(3.0) + bg.HGO(0.0 + 1e-3, 2.36, 0.84), bg.QuadraticGrowthEnergy(1.0),
                    bg.QuadraticDissipation(30.0), name="media")
    mono = bg.Layer(0.71, 0.97, bg.Monoclinic(lambda I: 1.5 * (I.I1 - 3)), bg.QuadraticGrowthEnergy(1.0),
                    bg.QuadraticDissipation(30.0), name="media")
    protocol = bg.Protocol([[0, 0], [5, 0.5]])
    for layer in (base, mono):
        with pytest.raises(bg.InvalidInputError, match="no scene-file form"):
            bg.scene.scene_dict("x", bg.Artery([layer]), protocol, 5, 5, end_time=6)


def test_a_registered_name_must_match_the_class_law():
    from biogrowth.registry import register_law

    class Named(bg.NeoHookean):
        law = "named-a"

    with pytest.raises(bg.InvalidInputError, match="registered as 'named-b'"):
        register_law("elastic", "named-b", Named)

    class Unnamed(bg.NeoHookean):
        law = ""

    register_law("elastic", "unnamed-test", Unnamed)
    assert Unnamed.law == "unnamed-test"


@pytest.mark.parametrize("section, right, wrong", [
    ("run", "end_time", "end_tme"),
    ("growth", "homeostatic_time", "homeostatic_tme"),
])
def test_a_misspelt_required_key_is_named_with_the_right_name(section, right, wrong):
    scene = copy.deepcopy(SMALL)
    scene[section][wrong] = scene[section].pop(right)
    with pytest.raises(bg.InvalidInputError, match=rf"{section}\.{wrong}: .*did you mean '{right}'"):
        load_scene(scene)


def test_a_misspelt_required_law_parameter_is_named_with_the_right_name():
    scene = copy.deepcopy(SMALL)
    scene["layers"][0]["growth_energy"]["kappa_gg"] = scene["layers"][0]["growth_energy"].pop("kappa_g")
    with pytest.raises(bg.InvalidInputError, match=r"kappa_gg.*did you mean 'kappa_g'"):
        load_scene(scene)
