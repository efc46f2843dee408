"""The Python entry points refuse what they cannot use, as the scene reader does (issue 19, classes 5, 6, 9).

* every argument of ``Simulation`` of the wrong kind is an :class:`InvalidInputError` naming it
  (never a raw TypeError, ValueError, KeyError or AttributeError);
* a time that is not finite, or before the current one, is refused by ``run``, ``iterate``,
  ``step``, ``advance`` and ``steady_state`` before any work (``run(inf)`` hung, ``run(nan)``
  returned one state);
* ``History.load`` of anything but a history, ``History.at`` outside the record, an unknown
  quantity: an :class:`InvalidInputError` (the last also a KeyError);
* a series is accepted in the same forms by ``bg.Protocol`` and by a scene dict (numpy arrays too).
"""
import copy
import math

import numpy as np
import pytest

import biogrowth as bg
from biogrowth.scene import load_scene

from test_fuzz import BASE


def one_line(err):
    text = str(err)
    assert text and "\n" not in text, text
    return text


@pytest.fixture(scope="module")
def scene():
    return load_scene(copy.deepcopy(BASE))


def simulation(scene, **changes):
    settings = dict(scene.settings(), nodes_per_layer=5)
    settings.update(changes)
    artery = settings.pop("artery", scene.artery)
    protocol = settings.pop("protocol", scene.protocol)
    return bg.Simulation(artery, protocol, **settings)


# ---------------------------------------------------------------------------- class 5: the arguments
@pytest.mark.parametrize("changes, key", [
    ({"output_times": 5}, "output_times"),
    ({"output_times": "1, 2"}, "output_times"),
    ({"output_times": (t for t in [0.5, float("nan")])}, "output_times"),
    ({"output_times": [0.5, "1"]}, "output_times"),
    ({"output_times": np.array(0.5)}, "output_times"),
    ({"pre_onset_samples": "x"}, "pre_onset_samples"),
    ({"pre_onset_samples": 0}, "pre_onset_samples"),
    ({"pre_onset_samples": 2.5}, "pre_onset_samples"),
    ({"max_steps": None}, "max_steps"),
    ({"end_time": "20"}, "end_time"),
    ({"end_time": math.nan}, "end_time"),
    ({"method": ["collocation"]}, "method"),
    ({"method": None}, "method"),
    ({"rtol": "1e-6"}, "rtol"),
    ({"nodes_per_layer": None}, "nodes_per_layer"),
    ({"nodes_per_layer": {"a": 1}}, "nodes_per_layer"),
    ({"artery": None}, "artery"),
    ({"artery": "media"}, "artery"),
    ({"artery": [None]}, "artery"),
    ({"protocol": None}, "protocol"),
    ({"protocol": [None]}, "protocol"),
    ({"protocol": {"pressure": 1.0}}, "protocol"),
    ({"homeostatic_time": None}, "homeostatic_time"),
])
def test_simulation_arguments_of_the_wrong_kind(scene, changes, key):
    with pytest.raises(bg.InvalidInputError) as info:
        simulation(scene, **changes)
    assert key in one_line(info.value)


def test_an_endless_generator_of_output_times_is_refused_not_consumed(scene):
    import itertools

    with pytest.raises(bg.InvalidInputError, match="output_times holds more than 10000"):
        simulation(scene, output_times=itertools.count())


def test_a_generator_of_output_times_is_a_list(scene):
    sim = simulation(scene, output_times=(t for t in [0.5, 1.0]))
    assert sim.output_times == [0.5, 1.0]


# ---------------------------------------------------------------------------- class 6: times
@pytest.mark.parametrize("t", [math.inf, -math.inf, math.nan, "20", None, [1.0], -1.0])
@pytest.mark.parametrize("entry", ["run", "iterate", "step", "advance"])
def test_times_that_are_not_finite_or_backwards_are_refused_before_any_work(scene, t, entry):
    sim = simulation(scene)
    with pytest.raises(bg.InvalidInputError) as info:
        out = getattr(sim, entry)(t)
        if entry == "iterate":
            next(out)
    one_line(info.value)
    assert len(sim.history) == 1 and sim.t == 0.0 and sim.output_times == [0.5, 1.0, 1.05]


def test_going_back_is_refused_and_names_both_times(scene):
    sim = simulation(scene)
    sim.run(1.0)
    for entry in ("run", "advance"):
        with pytest.raises(bg.InvalidInputError, match=r"0\.5 is before the current time t = 1"):
            getattr(sim, entry)(0.5)
    assert sim.run(1.0) is sim.history                      # the current time itself: nothing to do


@pytest.mark.parametrize("kwargs", [{"t": math.nan}, {"t": math.inf}, {"t": "x"}, {"t": -1.0},
                                    {"guess": [math.nan] * 5}, {"guess": [1.0, 1.0, 0.0, 1.0, 1.0]},
                                    {"guess": "abc"}, {"guess": [[1.0, 2.0]]}])
def test_steady_state_refuses_bad_input_as_input(scene, kwargs):
    sim = simulation(scene)
    sim.run(1.05)
    with pytest.raises(bg.InvalidInputError) as info:
        sim.steady_state(**kwargs)
    one_line(info.value)


def test_a_huge_but_finite_end_is_reached(scene):
    sim = simulation(scene, output_times=())
    h = sim.run(1e300)
    assert h.t[-1] == 1e300 and np.all(np.isfinite(h["g"]))


# ---------------------------------------------------------------------------- class 5: the history
@pytest.fixture(scope="module")
def history(scene):
    return simulation(scene).run(1.05)


@pytest.mark.parametrize("t", [25.0, -1.0, math.nan, math.inf, "1", None])
def test_history_at_outside_the_record(history, t):
    with pytest.raises(bg.InvalidInputError) as info:
        history.at(t, "g")
    one_line(info.value)


@pytest.mark.parametrize("name", ["nope", 5, None, "thickness:nope"])
def test_an_unknown_quantity_is_an_input_error_and_a_key_error(history, name):
    for call in (lambda: history[name], lambda: history.at(1.0, name)):
        with pytest.raises(bg.InvalidInputError) as info:
            call()
        assert isinstance(info.value, KeyError) and "no quantity" in one_line(info.value)


@pytest.mark.parametrize("k", [10_000, "0", None])
def test_a_state_outside_the_record(history, k):
    with pytest.raises(bg.InvalidInputError):
        history.state(k)


@pytest.mark.parametrize("content", [b"", b"garbage", b"PK\x03\x04broken zip", None, "no header", "bad header",
                                     "short column"])
def test_loading_anything_but_a_history_is_refused(tmp_path, history, content):
    path = tmp_path / "h.npz"
    if content is None:
        path = tmp_path / "missing.npz"
    elif content == "no header":
        np.savez(path, R=np.zeros(3))
    elif content == "bad header":
        history.save(path)
        data = dict(np.load(path))
        data["header"] = np.array('{"layers": 5}')
        np.savez(path, **data)
    elif content == "short column":
        history.save(path)
        data = dict(np.load(path))
        data["g"] = data["g"][:-1]
        np.savez(path, **data)
    else:
        path.write_bytes(content)
    with pytest.raises(bg.InvalidInputError) as info:
        bg.History.load(path)
    assert str(path) in one_line(info.value)


def test_a_saved_history_loads_back(tmp_path, history):
    history.save(tmp_path / "h.npz")
    back = bg.History.load(tmp_path / "h.npz")
    assert len(back) == len(history) and np.array_equal(back["g"], history["g"])


# ---------------------------------------------------------------------------- class 9: one rule for both doors
SERIES = [
    np.array([[0.0, 0.0], [5.0, 5.36]]),
    ((0.0, 0.0), (5.0, 5.36)),
    [np.array([0.0, 0.0]), np.array([5.0, 5.36])],
    np.float64(5.36),
    np.array(5.36),
    5,
]


@pytest.mark.parametrize("pressure", SERIES, ids=["array", "tuples", "list-of-arrays", "np-float", "0d-array", "int"])
def test_a_series_is_accepted_alike_by_the_protocol_and_by_a_scene_dict(pressure):
    protocol = bg.Protocol(pressure)
    scene = copy.deepcopy(BASE)
    scene["loading"]["pressure"] = pressure
    assert load_scene(scene).protocol.pressure.points == protocol.pressure.points


BAD_SERIES = [np.array([[0.0, 0.0, 1.0]]), np.array([[5.0, 1.0], [0.0, 2.0]]), np.array([[0.0, np.nan]]),
              np.zeros((0, 2)), np.array(["a", "b"]), np.array([True]), np.zeros((2, 2, 2))]


@pytest.mark.parametrize("pressure", BAD_SERIES, ids=["three-columns", "unsorted", "nan", "empty", "strings",
                                                      "bool", "3-d"])
def test_a_series_is_refused_alike_by_the_protocol_and_by_a_scene_dict(pressure):
    scene = copy.deepcopy(BASE)
    scene["loading"]["pressure"] = pressure
    for build in (lambda: bg.Protocol(pressure), lambda: load_scene(scene)):
        with pytest.raises(bg.InvalidInputError) as info:
            build()
        assert "pressure" in one_line(info.value)


def test_numbers_are_accepted_alike_as_numpy_numbers(scene):
    d = copy.deepcopy(BASE)
    d["layers"][0]["elastic"]["mu"] = np.float32(3.0)
    d["run"]["nodes_per_layer"] = np.int64(5)
    d["run"]["output_times"] = np.array([0.5, 1.0, 1.05])
    sc = load_scene(d)
    assert sc.run.nodes_per_layer == 5 and sc.run.output_times == [0.5, 1.0, 1.05]
    assert bg.HGO(mu=np.array(3.0), k1=2.36, k2=0.84, fiber_angles=[29, -29]).mu == 3.0
