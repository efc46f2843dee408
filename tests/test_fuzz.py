"""Fuzzing scenes: every input is either refused with a BiogrowthError or runs to finite outputs.

Two properties, over scene dictionaries perturbed from a small valid scene:

* ``load_scene`` returns a scene or raises :class:`InvalidInputError` (one line, naming a key) --
  for any value, type, missing or extra key, extreme magnitude, huge list or deep nesting;
* ``run_scene`` on a bounded subset that validates (4-6 nodes, end time just past onset,
  rtol 1e-4) returns a summary with only finite numbers, or raises a :class:`BiogrowthError`
  whose history (if any) is finite -- never another exception type.

The examples are derandomized, so the test is reproducible and its runtime stable (about 30 s);
set ``BIOGROWTH_FUZZ=explore`` to search afresh with many more examples.
"""
import contextlib
import copy
import math
import os
import signal

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import biogrowth as bg
from biogrowth.scene import load_scene, run_scene

T_ON = 1.0
BASE = {
    "name": "fuzz",
    "layers": [{
        "name": "media", "inner_radius": 0.71, "outer_radius": 0.97,
        "elastic": {"law": "hgo", "mu": 3.0, "k1": 2.36, "k2": 0.84, "fiber_angles": [29.0, -29.0]},
        "growth_energy": {"law": "quadratic", "kappa_g": 1.0, "kappa_hat": 0.0},
        "dissipation": {"law": "quadratic", "K": 30.0},
        "eigenstrain": {"omega1": 0.0, "omega2": {"a": 0.0, "b": 0.0}},
    }],
    "loading": {"pressure": [[0, 0.0], [0.5, 5.36], [T_ON, 6.70]],
                "axial": {"stretch": 1.0, "force_control_from": 0.5}},
    "growth": {"homeostatic_time": 0.5, "onset_time": T_ON},
    "run": {"end_time": T_ON + 0.05, "output_times": [0.5, T_ON, T_ON + 0.05], "steady_state": False,
            "rtol": 1e-4, "nodes_per_layer": 5},
}

class Hang(Exception):
    """An example computed for longer than the watchdog allows."""


@contextlib.contextmanager
def watchdog(seconds=30):
    """Fail what computes for ``seconds`` of CPU time: a hang (a busy machine's waiting is not counted,
    so this is no timing test)."""
    if not hasattr(signal, "ITIMER_PROF"):
        yield
        return

    def hung(signum, frame):
        raise Hang(f"no answer after {seconds} s of computing")

    previous = signal.signal(signal.SIGPROF, hung)
    signal.setitimer(signal.ITIMER_PROF, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGPROF, previous)


settings.register_profile("ci", derandomize=True, database=None, deadline=None, print_blob=True,
                          suppress_health_check=list(HealthCheck))
settings.register_profile("explore", deadline=None, max_examples=2000,
                          suppress_health_check=list(HealthCheck))
PROFILE = os.environ.get("BIOGROWTH_FUZZ", "ci")
N_VALIDATE = 60 if PROFILE == "ci" else 2000
N_RUN = 8 if PROFILE == "ci" else 200


def _paths(node, prefix=()):
    """Every path into the scene: to mappings, lists and leaves alike."""
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for k, v in enumerate(node):
            out += _paths(v, prefix + (k,))
    return out


PATHS = _paths(BASE)[1:]


def _get(scene, path):
    node = scene
    for p in path:
        node = node[p]
    return node


NUMBER_PATHS = [p for p in PATHS if isinstance(_get(BASE, p), (int, float)) and not isinstance(_get(BASE, p), bool)]
#: the physical values a run may perturb (times and run settings stay fixed so runs stay short)
PHYSICAL_PATHS = [p for p in NUMBER_PATHS if p[0] in ("layers", "loading") and not (
    p[:2] == ("loading", "pressure") and p[-1] == 0) and p[-1] not in ("inner_radius", "outer_radius")]

EXTREMES = [math.nan, math.inf, -math.inf, 1e300, -1e300, 1e-300, -1e-300, 0.0, -0.0, -1.0, 1e-10, 1e10,
            91.0, -90.0, 2 ** 63, 10 ** 400, True, False]
WEIRD = st.one_of(
    st.sampled_from(EXTREMES + [None, "", "x", "1e-3", "nan", [], {}, [[]], [1, 2, 3], [[0, 1, 2]],
                                {"a": 1}, "HUGE", "DEEP"]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-10 ** 30, 10 ** 30),
    st.text(max_size=4),
    st.lists(st.floats(allow_nan=True), max_size=4),
)
MUTATION = st.tuples(st.sampled_from(["replace", "delete", "extra", "scale"]), st.sampled_from(PATHS), WEIRD,
                     st.sampled_from([1e-300, 1e-8, 0.1, 0.9, 1.1, 10.0, 1e8, 1e300, -1.0]))


def _expand(value):
    if value == "HUGE":
        return [[float(k), 1.0] for k in range(20_000)]
    if value == "DEEP":
        deep = 1.0
        for _ in range(40):
            deep = [deep]
        return deep
    return value


def mutate(scene, mutation):
    kind, path, value, factor = mutation
    try:
        parent, key = _get(scene, path[:-1]), path[-1]
        target = parent[key]
    except (KeyError, IndexError, TypeError):
        return                                        # an earlier mutation removed or replaced this path
    if kind == "replace":
        parent[key] = _expand(value)
    elif kind == "delete":
        del parent[key]
    elif kind == "extra" and isinstance(target, dict):
        target[value if isinstance(value, str) and value else "unexpected_key"] = 1.0
    elif kind == "scale" and isinstance(target, (int, float)) and not isinstance(target, bool):
        parent[key] = target * factor


def _finite(node, path="summary"):
    if isinstance(node, dict):
        for k, v in node.items():
            _finite(v, f"{path}.{k}")
    elif isinstance(node, (list, tuple)):
        for k, v in enumerate(node):
            _finite(v, f"{path}.{k}")
    elif isinstance(node, (float, np.floating)):
        assert math.isfinite(node), f"non-finite {path} = {node}"


def _one_line(err):
    text = str(err)
    assert text and "\n" not in text, f"error message must be one non-empty line: {text!r}"


@settings(settings.get_profile(PROFILE), max_examples=N_VALIDATE)
@given(st.lists(MUTATION, min_size=1, max_size=3))
def test_load_scene_refuses_cleanly_or_accepts(mutations):
    scene = copy.deepcopy(BASE)
    for m in mutations:
        mutate(scene, m)
    try:
        sc = load_scene(scene)
    except bg.InvalidInputError as err:
        _one_line(err)
        assert "invalid scene" in str(err) or "scene" in str(err)
        return
    # accepted: the scene rebuilds itself and holds only finite numbers
    d = sc.to_dict()
    _finite(d, "scene")
    assert load_scene(d).to_dict() == d


@settings(settings.get_profile(PROFILE), max_examples=N_RUN)
@given(st.lists(st.tuples(st.sampled_from(PHYSICAL_PATHS),
                          st.sampled_from([1e-300, 1e-6, 0.3, 3.0, 1e6, 1e300, -1.0, 0.0])),
                min_size=1, max_size=2),
       st.integers(4, 6), st.booleans())
def test_run_scene_finite_or_biogrowth_error(changes, nodes, steady):
    scene = copy.deepcopy(BASE)
    for path, factor in changes:
        parent = _get(scene, path[:-1])
        parent[path[-1]] = parent[path[-1]] * factor if parent[path[-1]] != 0 else factor
    scene["run"].update(nodes_per_layer=nodes, steady_state=steady)
    try:
        sc = load_scene(scene)
    except bg.InvalidInputError as err:
        _one_line(err)
        return
    try:
        with watchdog(30):
            summary = run_scene(sc)
    except bg.BiogrowthError as err:
        _one_line(err)
        if err.history is not None:
            for name in err.history.names():
                assert np.all(np.isfinite(err.history[name])), f"non-finite {name} in the kept history"
        return
    _finite(summary)
    assert [row["t"] for row in summary["outputs"]] == BASE["run"]["output_times"]


def test_fuzz_base_scene_runs():
    """The unperturbed base scene is valid and runs quickly (the fuzz starts from a good point)."""
    with watchdog(5):
        summary = run_scene(copy.deepcopy(BASE))
    _finite(summary)
    assert summary["outputs"][-1]["g_inner"] > 1.0


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, True, "3.0", None, [1.0], 10 ** 400],
                         ids=["nan", "inf", "-inf", "bool", "str", "None", "list", "1e400"])
@pytest.mark.parametrize("path", NUMBER_PATHS, ids=[".".join(map(str, p)) for p in NUMBER_PATHS])
def test_every_number_refuses_non_numbers(path, value):
    """Each number of the scene, one by one, refuses NaN, inf, bools, strings, None, lists, overflow."""
    if value is None and path[-1] == "force_control_from":
        pytest.skip("force_control_from: null means 'not given' (stretch control throughout)")
    scene = copy.deepcopy(BASE)
    _get(scene, path[:-1])[path[-1]] = value
    with pytest.raises(bg.InvalidInputError) as info:
        load_scene(scene)
    _one_line(info.value)
    shown = ".".join(str(p) for p in path[:-1])
    assert shown.split(".")[0] in str(info.value) or "(scene)" in str(info.value)
