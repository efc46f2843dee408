"""The error family and every failure path in Python: bad input, limit points, failed solves, loading.

Each error is a :class:`BiogrowthError`; its one-line message names the key or the time, the
values and what to try; run-time errors keep the history recorded before them.
"""
import copy
import json
import math

import numpy as np
import pytest
import yaml

import biogrowth as bg
from biogrowth.errors import InvalidTypeError, check_bool, check_integer, check_number, check_pairs
from biogrowth.registry import register_law
from biogrowth.scene import MAX_DEPTH, MAX_FILE_BYTES, execute, load_scene, run_scene

from test_fuzz import BASE


def one_line(err):
    text = str(err)
    assert text and "\n" not in text, text
    return text


def scene(**changes):
    """BASE with ``{"a.b.0.c": value}`` changes (``None`` value deletes the key)."""
    d = copy.deepcopy(BASE)
    for path, value in changes.items():
        keys = [int(k) if k.isdigit() else k for k in path.split("__")]
        node = d
        for k in keys[:-1]:
            node = node[k]
        if value is None:
            del node[keys[-1]]
        else:
            node[keys[-1]] = value
    return d


def layer(a=0.71, b=0.97, name="media", **kw):
    return bg.Layer(a, b, bg.NeoHookean(3.0), bg.QuadraticGrowthEnergy(1.0), bg.QuadraticDissipation(30.0),
                    name=name, **kw)


# ---------------------------------------------------------------------------- the family
def test_the_family():
    assert issubclass(bg.InvalidInputError, bg.BiogrowthError) and issubclass(bg.InvalidInputError, ValueError)
    assert issubclass(InvalidTypeError, bg.InvalidInputError) and issubclass(InvalidTypeError, TypeError)
    for cls in (bg.NoEquilibriumError, bg.SolverError):
        assert issubclass(cls, bg.BiogrowthError) and not issubclass(cls, ValueError)
    err = bg.NoEquilibriumError("x", requested=2.0, largest=1.0, time=5.0, history=None)
    assert (err.requested, err.largest, err.time, err.history, err.last_state) == (2.0, 1.0, 5.0, None, None)
    err = bg.SolverError("y", time=3.0)
    assert err.time == 3.0 and err.history is None and err.last_state is None
    assert bg.InvalidInputError("z", key="mu").key == "mu"


@pytest.mark.parametrize("call, message", [
    (lambda: check_number(True, "mu"), "mu must be a number; got True"),
    (lambda: check_number(np.bool_(True), "mu"), "mu must be a number"),
    (lambda: check_number("3", "mu"), "mu must be a number; got '3'"),
    (lambda: check_number(math.nan, "mu"), "mu must be a finite number; got nan"),
    (lambda: check_number(-math.inf, "mu"), "mu must be a finite number; got -inf"),
    (lambda: check_number(10 ** 400, "mu"), "mu must be a finite number"),
    (lambda: check_number(0.0, "K", gt=0, unit="kPa", hint="try 30"), "K must be > 0 kPa; got 0 kPa; try 30"),
    (lambda: check_integer(2, "n", lo=3, hi=200), r"n must be in \[3, 200\]; got 2"),
    (lambda: check_integer(4.5, "n"), "n must be a whole number; got 4.5"),
    (lambda: check_integer(True, "n"), "n must be a whole number; got True"),
    (lambda: check_bool(1, "flag"), "flag must be true or false; got 1"),
    (lambda: check_pairs([[0, 1], [0, 2]], "p"), r"p times must increase strictly; \[1\] time 0 follows 0"),
    (lambda: check_pairs([[0, 1], [1, math.nan]], "p"), r"p\[1\] value must be a finite number; got nan"),
    (lambda: check_pairs([[0, 1, 2]], "p"), r"p\[0\] must be a \[time, value\] pair"),
    (lambda: check_pairs([], "p"), "p needs at least one"),
    (lambda: check_pairs([[float(k), 0.0] for k in range(10_001)], "p"), "at most 10000"),
])
def test_checks_name_the_key_the_value_and_the_rule(call, message):
    with pytest.raises(bg.InvalidInputError, match=message) as info:
        call()
    one_line(info.value)


def test_checks_accept_numpy_numbers():
    assert check_number(np.float32(2.5), "x") == 2.5 and check_integer(np.int64(7), "n") == 7
    assert check_integer(8.0, "n") == 8 and check_pairs(3.0, "p") == ((0.0, 3.0),)


# ---------------------------------------------------------------------------- Python constructors
@pytest.mark.parametrize("build, key", [
    (lambda: bg.NeoHookean(0.0), "mu"),
    (lambda: bg.NeoHookean(True), "mu"),
    (lambda: bg.NeoHookean(math.nan), "mu"),
    (lambda: bg.HGO(3.0, -1.0, 0.84), "k1"),
    (lambda: bg.HGO(3.0, 2.36, math.inf), "k2"),
    (lambda: bg.HGO(3.0, 2.36, 0.84, fiber_angles=(29.0, 90.5)), "fiber_angles"),
    (lambda: bg.HGO(3.0, 2.36, 0.84, fiber_angles=(29.0,)), "fiber_angles"),
    (lambda: bg.HGO(3.0, 2.36, 0.84, fiber_angles=(math.nan, 0.0)), "fiber_angles"),
    (lambda: bg.HGO(3.0, 2.36, 0.84, tension_only="yes"), "tension_only"),
    (lambda: bg.Monoclinic(lambda I: I.I1, fiber_angles=(-91.0, 0.0)), "fiber_angles"),
    (lambda: bg.QuadraticDissipation(0.0), "K"),
    (lambda: bg.QuadraticDissipation(-1e-300), "K"),
    (lambda: bg.QuadraticGrowthEnergy(-1.0), "kappa_g"),
    (lambda: bg.QuadraticGrowthEnergy([[0, 1.0], [20, math.nan]]), "kappa_g"),
    (lambda: bg.QuadraticGrowthEnergy([[20, 1.0], [0, 2.0]]), "kappa_g"),
    (lambda: bg.QuadraticGrowthEnergy([[0, 1.0], [20, True]]), "kappa_g"),
    (lambda: bg.QuadraticGrowthEnergy(1.0, kappa_hat=-0.1), "kappa_hat"),
    (lambda: bg.ElasticSum([bg.NeoHookean(1.0), "fibres"]), "terms"),
    (lambda: layer(0.97, 0.71), "outer_radius"),
    (lambda: layer(-0.1, 0.97), "inner_radius"),
    (lambda: layer(0.71, math.inf), "outer_radius"),
    (lambda: layer(True, 0.97), "inner_radius"),
    (lambda: layer(1e-300, 0.97), "inner_radius"),          # its square underflows
    (lambda: layer(0.71, 1e300), "outer_radius"),
    (lambda: layer(1.0, 1.0 + 1e-9), "outer_radius"),       # nodes would coincide
    (lambda: layer(name="a,b"), "name"),
    (lambda: layer(name=""), "name"),
    (lambda: layer(omega2={"a": 1.0, "c": 2.0}), "eigenstrain.omega2"),
    (lambda: layer(omega2={"a": -1.9, "b": 100.0}), "eigenstrain.omega2"),
    (lambda: layer(omega1=math.nan), "eigenstrain.omega1"),
])
def test_constructors_refuse_non_physical_input(build, key):
    with pytest.raises(bg.InvalidInputError) as info:
        build()
    assert info.value.key == key
    assert key.split(".")[-1] in one_line(info.value)


def test_monoclinic_needs_a_function():
    with pytest.raises(InvalidTypeError, match="callable energy"):
        bg.Monoclinic(3.0)
    with pytest.raises(TypeError):                 # also a TypeError, as Python users expect
        bg.Monoclinic(3.0)


@pytest.mark.parametrize("layers, message", [
    ([], "at least one layer"),
    (lambda: [layer(0.71, 0.97, "media"), layer(0.98, 1.10, "adventitia")], r"must start at 0.97 mm"),
    (lambda: [layer(0.71, 0.97, "media"), layer(0.97, 1.10, "media")], "unique"),
    (lambda: [layer(), "adventitia"], r"layers\[1\] must be a Layer"),
    (lambda: "media", "a list of Layer objects"),
])
def test_artery_layers_are_contiguous(layers, message):
    with pytest.raises(bg.InvalidInputError, match=message):
        bg.Artery(layers() if callable(layers) else layers)


def test_artery_layer_count_is_bounded():
    radii = np.linspace(0.5, 1.5, 23)
    layers = [layer(a, b, f"l{k}") for k, (a, b) in enumerate(zip(radii, radii[1:]))]
    with pytest.raises(bg.InvalidInputError, match="at most 20 layers"):
        bg.Artery(layers)


@pytest.mark.parametrize("pressure, axial, message", [
    ([[0, 0.0], [5, 1.0], [5, 2.0]], None, "loading.pressure times must increase strictly"),
    ([[0, 0.0], [5, math.inf]], None, r"loading.pressure\[1\] value must be a finite number"),
    ([[0, 0.0], [True, 1.0]], None, r"loading.pressure\[1\] time must be a number"),
    ("high", None, "loading.pressure must be a number or a list"),
    (1.0, {"stretch": 0.0}, r"loading.axial.stretch\[0\] value must be > 0"),
    (1.0, {"stretch": 1.0, "force": 1.0}, "exactly one of"),
    (1.0, {"force": 1.0, "force_control_from": 5.0}, "needs 'stretch' control"),
    (1.0, {"stretch": 1.0, "force_control_from": -1.0}, "force_control_from must be >= 0"),
    (1.0, {"stretch": 1.0, "force_control_from": math.nan}, "force_control_from must be a finite number"),
    (1.0, [1.0], "loading.axial must be a mapping"),
])
def test_protocol_refuses_bad_schedules(pressure, axial, message):
    with pytest.raises(bg.InvalidInputError, match=message) as info:
        bg.Protocol(pressure, axial)
    one_line(info.value)


# ---------------------------------------------------------------------------- scenes
@pytest.mark.parametrize("changes, message", [
    ({"growth__homeostatic_time": 2.0, "growth__onset_time": 1.0},
     r"\(scene\): times must satisfy homeostatic_time <= onset_time <= end_time; got growth.homeostatic_time = 2"),
    ({"run__end_time": 0.9}, r"run.end_time = 0.9"),
    ({"run__output_times": [1.0, 0.5]}, r"run.output_times must increase strictly; \[1\] = 0.5 follows 1"),
    ({"run__output_times": [0.5, 0.5]}, r"run.output_times must increase strictly"),
    ({"run__output_times": [0.5, 2.0]}, r"run.output_times must lie in \[0, end_time = 1.05\]; got 2"),
    ({"run__output_times": [0.0] * 10_001}, r"run.output_times: List should have at most 10000 items"),
    ({"run__nodes_per_layer": 2}, r"run.nodes_per_layer must be in \[3, 400\]; got 2"),
    ({"run__nodes_per_layer": 401}, r"run.nodes_per_layer must be in \[3, 400\]; got 401"),
    ({"run__nodes_per_layer": [5, 5]}, r"run.nodes_per_layer lists 2 counts for 1 layer"),
    ({"run__nodes_per_layer": True}, r"run.nodes_per_layer must be a whole number; got True"),
    ({"run__steady_state": "yes"}, r"run.steady_state: Input should be a valid boolean; got 'yes'"),
    ({"run__method": "radau"}, r"did you mean 'Radau'"),
    ({"run__steady_state": True, "loading__axial__force_control_from": 1.02},
     r"run.steady_state needs the wall force frozen by onset: loading.axial.force_control_from = 1.02"),
    ({"layers__0__outer_radius": 0.5}, r"layers.0: outer_radius = 0.5 mm must exceed inner_radius = 0.71 mm"),
    ({"layers__0__inner_radius": -1e-300}, r"layers.0.inner_radius: Input should be greater than 0"),
    ({"layers__0__elastic__mu": math.nan}, r"layers.0.elastic.mu must be a finite number; got nan"),
    ({"layers__0__elastic__mu": True}, r"layers.0.elastic.mu must be a number; got True"),
    ({"layers__0__elastic__law": ["hgo"]}, r"layers.0.elastic.law: unknown elastic law \['hgo'\]"),
    ({"layers__0__elastic__law": None}, r"layers.0.elastic.law: missing"),
    ({"layers__0__dissipation__K": 0.0}, r"layers.0.dissipation.K must be > 0"),
    ({"layers__0__growth_energy__kappa_g": [[0, 1.0], [0.5, math.inf]]},
     r"layers.0.growth_energy.kappa_g\[1\] value must be a finite number; got inf"),
    ({"layers__0__eigenstrain__omega1": {"a": 1.0, "bb": 2.0}}, r"layers.0.eigenstrain.omega1.bb"),
    ({"layers__0__name": "a,b"}, r"layers.0.name must be 1 to 100 printable characters without commas"),
    ({"loading__pressure": [[0, 0.0], [0.5, math.nan]]}, r"loading.pressure.1.1: must be a finite number; got nan"),
    ({"loading__pressure": [[0, 0.0], [0, 1.0]]}, r"loading.pressure times must increase strictly"),
    ({"loading__pressure": [[0.0, 1.0]] * 10_001}, r"loading.pressure: List should have at most 10000 items"),
    ({"name": None}, r"name: Field required"),
    ({"extra": 1}, r"extra: Extra inputs are not permitted"),
])
def test_scene_rules(changes, message):
    with pytest.raises(bg.InvalidInputError, match=message) as info:
        load_scene(scene(**changes))
    assert one_line(info.value).startswith("invalid scene: ")


def test_layer_counts_are_bounded():
    d = copy.deepcopy(BASE)
    radii = np.linspace(0.5, 1.5, 23)
    d["layers"] = [dict(copy.deepcopy(BASE["layers"][0]), name=f"l{k}", inner_radius=float(a), outer_radius=float(b))
                   for k, (a, b) in enumerate(zip(radii, radii[1:]))]
    with pytest.raises(bg.InvalidInputError, match=r"layers: List should have at most 20 items"):
        load_scene(d)


def test_contiguity_in_a_scene_names_the_layers():
    d = copy.deepcopy(BASE)
    d["layers"].append(dict(copy.deepcopy(BASE["layers"][0]), name="adventitia", inner_radius=1.0, outer_radius=1.1))
    with pytest.raises(bg.InvalidInputError, match=r"invalid scene: layers\[1\] \('adventitia'\) must start at 0.97"):
        load_scene(d)


def test_simulation_objects_refuse_what_scenes_refuse():
    artery = bg.Artery([layer()])
    with pytest.raises(bg.InvalidInputError, match="run.rtol"):
        bg.scene.Scene.from_objects("x", artery, bg.Protocol(1.0), homeostatic_time=0, onset_time=0,
                                    end_time=1, rtol=10.0)
    with pytest.raises(bg.InvalidInputError, match="growth.homeostatic_time: must be a number; got True"):
        bg.scene.Scene.from_objects("x", artery, bg.Protocol(1.0), homeostatic_time=True, onset_time=0,
                                    end_time=1)


# ---------------------------------------------------------------------------- safe loading
def test_yaml_numbers_are_read_as_yaml_1_2(tmp_path):
    path = tmp_path / "s.yaml"
    d = copy.deepcopy(BASE)
    path.write_text(yaml.safe_dump(d).replace("rtol: 0.0001", "rtol: 1e-4"))
    assert "rtol: 1e-4" in path.read_text()
    assert load_scene(path).run.rtol == 1e-4


@pytest.mark.parametrize("text, suffix, message", [
    ("name: [unclosed\n", ".yaml", r"is not valid YAML: .* at line \d+, column \d+"),
    ('{"name": ', ".json", r"is not valid JSON: .* at line 1"),
    ("- 1\n- 2\n", ".yaml", "must be a mapping .* got list"),
    ("!!python/object/apply:os.system ['echo hacked']\n", ".yaml", "the tag !!python/object/apply:os.system is not allowed"),
    ("[" * 5000 + "]" * 5000, ".yaml", f"nested more than {MAX_DEPTH} levels deep"),
    ("a: " + "[" * 30 + "]" * 30 + "\n", ".yaml", f"nested more than {MAX_DEPTH} levels deep"),
    ('{"a": ' + "[" * 5000 + "]" * 5000 + "}", ".json", f"nested more than {MAX_DEPTH} levels deep"),
], ids=["yaml-syntax", "json-syntax", "list", "python-tag", "deep-flow", "deep-value", "deep-json"])
def test_unsafe_or_broken_files_are_refused(tmp_path, text, suffix, message):
    path = tmp_path / f"bad{suffix}"
    path.write_text(text)
    with pytest.raises(bg.InvalidInputError, match=message) as info:
        load_scene(path)
    one_line(info.value)


def test_block_style_deep_nesting_is_refused(tmp_path):
    lines = [" " * (2 * k) + f"k{k}:" for k in range(30)]
    path = tmp_path / "deep.yaml"
    path.write_text("\n".join(lines) + " 1\n")
    with pytest.raises(bg.InvalidInputError, match="nested more than"):
        load_scene(path)


def test_alias_bombs_are_refused(tmp_path):
    """A 'billion laughs' file: a few lines that expand to 10^9 values through YAML aliases."""
    lines = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for k in range(1, 9):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 10) + "]")
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(bg.InvalidInputError, match="holds more than 100000 values"):
        load_scene(path)


def test_huge_files_are_refused_before_reading(tmp_path):
    path = tmp_path / "huge.yaml"
    path.write_text(yaml.safe_dump(BASE) + "#" * (MAX_FILE_BYTES + 10) + "\n")
    with pytest.raises(bg.InvalidInputError, match=f"at most {MAX_FILE_BYTES} bytes"):
        load_scene(path)


def test_nan_in_json_is_refused(tmp_path):
    path = tmp_path / "nan.json"
    path.write_text(json.dumps(BASE).replace('"mu": 3.0', '"mu": NaN'))
    with pytest.raises(bg.InvalidInputError, match="layers.0.elastic.mu must be a finite number; got nan"):
        load_scene(path)


@pytest.mark.parametrize("source, message", [
    ("media-hgo-kg0.01", "neither a file nor a built-in scene; did you mean 'media-hgo-kg0.001'"),
    (42, "a scene is a mapping, a file path or a built-in name; got 42"),
    ([BASE], "a scene is a mapping"),
])
def test_bad_sources(source, message):
    with pytest.raises(bg.InvalidInputError, match=message):
        load_scene(source)


def test_folders_and_binary_files_are_refused(tmp_path):
    with pytest.raises(bg.InvalidInputError, match="is a folder"):
        load_scene(tmp_path)
    path = tmp_path / "x.yaml"
    path.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(bg.InvalidInputError, match="not UTF-8"):
        load_scene(path)


def test_history_files_never_unpickle(tmp_path):
    path = tmp_path / "evil.npz"
    np.savez(path, header=np.array([object()], dtype=object))
    with pytest.raises(ValueError, match="allow_pickle"):
        bg.History.load(path)


# ---------------------------------------------------------------------------- limit point
def test_limit_point_names_both_pressures_the_time_and_keeps_the_history():
    with pytest.raises(bg.NoEquilibriumError) as info:
        run_scene("media-neohookean-literal")
    err = info.value
    text = one_line(err)
    assert err.requested == pytest.approx(1.2) and err.largest == pytest.approx(0.936, abs=1e-3)
    assert err.time == 5.0
    assert "1.2 kPa" in text and "0.936" in text and "t = 5" in text and "lower the pressure" in text
    h = err.history
    assert h is not None and len(h) >= 1 and h.t[-1] < 5.0
    assert err.last_state.t == h.t[-1]
    for name in h.names():
        assert np.all(np.isfinite(h[name])), name


# ---------------------------------------------------------------------------- failed solves
class BrittleGrowth(bg.QuadraticGrowthEnergy):
    """``kappa_g (g-1)^2 / 2`` until g = 1.001, NaN beyond: a law that breaks part-way through a run."""

    law = "brittle-test"

    def dg(self, g, I):
        return np.where(np.asarray(g) > 1.001, np.nan, super().dg(g, I))


register_law("growth_energy", "brittle-test", BrittleGrowth)


def brittle_scene():
    d = scene(run__end_time=1.5, run__output_times=[0.5, 1.0, 1.5])
    d["layers"][0]["growth_energy"]["law"] = "brittle-test"
    return d


def test_solver_failure_keeps_the_history_up_to_the_last_good_state():
    with pytest.raises(bg.SolverError) as info:
        run_scene(brittle_scene())
    err = info.value
    one_line(err)
    h = err.history
    assert h is not None and len(h) > 4                      # pre-onset states and some growth
    assert h.t[-1] > 1.0 and np.isfinite(err.time) and err.time >= h.t[-1]
    assert err.last_state.t == h.t[-1] and err.last_state["g"].max() <= 1.001
    for name in h.names():
        assert np.all(np.isfinite(h[name])), name


def test_an_interrupted_run_keeps_its_history():
    """Interrupted after its first growth step, the run keeps the pre-onset and the growth states."""
    calls = []
    scene = copy.deepcopy(BASE)
    onset = scene["growth"]["onset_time"]
    scene["run"].update(end_time=onset + 2.0, output_times=[onset + 2.0])     # several growth steps

    def stop(sim):
        calls.append(sim.t)
        if sim.t > onset:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt) as info:
        execute(scene, progress=stop)
    kept = info.value.history
    assert onset < calls[-1] < onset + 2.0 and kept.t[-1] == calls[-1]
    assert kept["g"].max() > 1.0 and np.any(kept.t < onset)


def test_run_errors_carry_the_time_and_history_through_execute():
    """A NoEquilibriumError from the run has ``history`` whatever the core attaches."""
    d = scene(loading__pressure=[[0, 0.0], [0.5, 0.5], [1.0, 5.0]])
    d["layers"][0]["elastic"] = {"law": "neo-hookean", "mu": 3.0}      # reaches at most ~0.936 kPa
    with pytest.raises(bg.NoEquilibriumError) as info:
        run_scene(d)
    err = info.value
    assert err.largest is not None and err.largest < err.requested and err.history is not None and np.isfinite(err.time)
    assert f"{err.requested:.6g} kPa" in one_line(err)
