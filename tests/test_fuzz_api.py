"""Fuzzing the Python entry points: any argument gives a result or a BiogrowthError (issue 19).

Over arguments drawn from numbers (NaN, inf, extremes, integers beyond any float, numpy numbers
and arrays), strings, None, lists, mappings and generators, one or two at a time in an otherwise
valid call:

* the laws, ``Layer``, ``Artery``, ``Protocol`` and ``Simulation`` are built or refuse with a
  :class:`BiogrowthError`;
* a simulation's ``run``, ``iterate``, ``step``, ``advance`` and ``steady_state`` return finite
  states or raise a :class:`BiogrowthError`; so do a history's ``[]``, ``at`` and ``state``;
* a scene file with any scalar in place of one value is read or refused as input;

never another exception, never a NaN returned, never a hang (a watchdog stops an example after
30 s of CPU time and fails it). Derandomized like tests/test_fuzz.py (its profiles; ``BIOGROWTH_FUZZ=explore``
searches afresh with many more examples).
"""
import copy
import math

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import biogrowth as bg
from biogrowth.scene import load_scene

from test_fuzz import BASE, PROFILE, watchdog

N = 40 if PROFILE == "ci" else 1000


def answers(call):
    """``call()``'s result, or None when it refused with a one-line BiogrowthError; anything else fails."""
    with watchdog():
        try:
            return call()
        except bg.BiogrowthError as err:
            text = str(err)
            assert text and "\n" not in text, f"not one line: {text!r}"
            return None


def finite(value):
    """No NaN or inf in a returned state, history or array."""
    if isinstance(value, list):
        for v in value:
            finite(v)
    elif isinstance(value, bg.History):
        for name in value.names():
            assert np.all(np.isfinite(value[name])), name
    elif isinstance(value, bg.State):
        for name, v in value.values.items():
            assert np.all(np.isfinite(v)), name
    elif value is not None:
        assert np.all(np.isfinite(value))


EXTREMES = [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1e-300, 1e300, -1e300, 1e-9, 2 ** 63, 10 ** 400,
            10 ** 5000, True, False, None, "", "1", "nan", "auto", [], {}, [1.0], [[0.0, 1.0]], [[0.0, 1.0, 2.0]],
            [[1.0, 0.0], [0.0, 1.0]], {"stretch": 1.0}, {"force": [[0, 1.0]]}, np.float64(2.0), np.int64(7),
            np.array(3.0), np.array([1.0, 2.0]), np.zeros((2, 2)), np.array([[0.0, 1.0], [5.0, 5.36]]), 1j]
VALUE = st.one_of(st.sampled_from(EXTREMES), st.floats(allow_nan=True, allow_infinity=True),
                  st.integers(-10 ** 20, 10 ** 20), st.text(max_size=5),
                  st.lists(st.floats(-10, 10), max_size=3))


# ---------------------------------------------------------------------------- constructors
def hgo(**kw):
    args = dict(mu=3.0, k1=2.36, k2=0.84, fiber_angles=[29.0, -29.0])
    args.update(kw)
    return bg.HGO(**args)


def layer(**kw):
    args = dict(inner_radius=0.71, outer_radius=0.97, elastic=bg.NeoHookean(3.0),
                growth_energy=bg.QuadraticGrowthEnergy(1.0), dissipation=bg.QuadraticDissipation(30.0), name="m")
    args.update(kw)
    a = args
    return bg.Layer(a.pop("inner_radius"), a.pop("outer_radius"), a.pop("elastic"), a.pop("growth_energy"),
                    a.pop("dissipation"), **a)


CONSTRUCTORS = {
    "HGO": (hgo, ["mu", "k1", "k2", "fiber_angles", "tension_only"]),
    "NeoHookean": (lambda **kw: bg.NeoHookean(**{"mu": 3.0, **kw}), ["mu"]),
    "QuadraticGrowthEnergy": (lambda **kw: bg.QuadraticGrowthEnergy(**{"kappa_g": 1.0, **kw}),
                              ["kappa_g", "kappa_hat"]),
    "QuadraticDissipation": (lambda **kw: bg.QuadraticDissipation(**{"K": 30.0, **kw}), ["K"]),
    "Layer": (layer, ["inner_radius", "outer_radius", "elastic", "growth_energy", "dissipation", "omega1", "omega2",
                      "name"]),
    "Artery": (lambda layers=None: bg.Artery([layer()] if layers is None else layers), ["layers"]),
    "Protocol": (lambda **kw: bg.Protocol(**{"pressure": 5.36, **kw}), ["pressure", "axial"]),
}


@settings(settings.get_profile(PROFILE), max_examples=3 * N)
@given(st.sampled_from(sorted(CONSTRUCTORS)), st.data())
def test_constructors_build_or_refuse(name, data):
    build, params = CONSTRUCTORS[name]
    keys = data.draw(st.lists(st.sampled_from(params), min_size=1, max_size=2, unique=True))
    answers(lambda: build(**{k: data.draw(VALUE) for k in keys}))


SCENE = load_scene(copy.deepcopy(BASE))
SETTINGS = dict(SCENE.settings(), nodes_per_layer=5)
SIM_ARGS = ["artery", "protocol", "homeostatic_time", "onset_time", "nodes_per_layer", "rtol", "method",
            "output_times", "pre_onset_samples", "end_time", "max_steps"]


def simulation(**changes):
    args = {**SETTINGS, "artery": SCENE.artery, "protocol": SCENE.protocol, **changes}
    return bg.Simulation(args.pop("artery"), args.pop("protocol"), **args)


@settings(settings.get_profile(PROFILE), max_examples=2 * N)
@given(st.lists(st.sampled_from(SIM_ARGS), min_size=1, max_size=2, unique=True), st.data())
def test_simulation_builds_or_refuses(keys, data):
    changes = {}
    for k in keys:
        value = data.draw(VALUE)
        if k == "output_times" and data.draw(st.booleans()):
            value = iter([0.5, value])                                      # a generator
        changes[k] = value
    sim = answers(lambda: simulation(**changes))
    if sim is not None:
        finite(sim.history if sim.history is not None else sim.histories)


# ---------------------------------------------------------------------------- running
TIME = st.one_of(VALUE, st.sampled_from([0.5, 1.0, 1.05, 2.0, 50.0, 1e300]), st.floats(0, 3))


@settings(settings.get_profile(PROFILE), max_examples=N)
@given(st.lists(st.tuples(st.sampled_from(["run", "iterate", "step", "advance", "steady_state", "guess"]), TIME),
                min_size=1, max_size=3))
def test_running_gives_finite_states_or_refuses(calls):
    sim = simulation()
    for entry, t in calls:
        if entry == "iterate":
            call = lambda: list(sim.iterate(t))                             # noqa: E731
        elif entry == "steady_state":
            call = lambda: sim.steady_state(t)                              # noqa: E731
        elif entry == "guess":
            call = lambda: sim.steady_state(1.05, guess=t)                  # noqa: E731
        else:
            call = lambda: getattr(sim, entry)(t)                           # noqa: E731
        finite(answers(call))
    finite(sim.history)


HISTORY = simulation().run(1.05)


@settings(settings.get_profile(PROFILE), max_examples=N)
@given(st.sampled_from(["item", "at", "state"]), VALUE, st.sampled_from(["g", "r_i", "thickness:media", "nope"]))
def test_a_history_answers_or_refuses(entry, value, name):
    if entry == "item":
        call = lambda: HISTORY[value]                                       # noqa: E731
    elif entry == "at":
        call = lambda: HISTORY.at(value, name)                              # noqa: E731
    else:
        call = lambda: HISTORY.state(value)                                 # noqa: E731
    out = answers(call)
    if not isinstance(out, bg.State):
        finite(out)


# ---------------------------------------------------------------------------- scene files
LINES = yaml.safe_dump(copy.deepcopy(BASE), sort_keys=False).splitlines()
VALUE_LINES = [k for k, line in enumerate(LINES) if line.rstrip().endswith(tuple("0123456789e")) and ": " in line]
SCALAR = st.one_of(st.sampled_from(["!!int abc", "!!float x", "!!bool maybe", "!!timestamp 2001-12-14", "yes", "1:30",
                                    "3_0", "012", "0o17", "0x1F", ".inf", ".nan", "~", "9" * 5000, "!!python/none ''",
                                    "*nope", "&a 1", "[1, 2", "{a: 1}", "'quoted'", "!!binary aGk=", "- 1"]),
                   st.text(alphabet="0123456789.eE+-_:!xyo ", max_size=8))


@settings(settings.get_profile(PROFILE), max_examples=N)
@given(st.sampled_from(VALUE_LINES), SCALAR, st.booleans())
def test_a_scene_file_with_any_scalar_is_read_or_refused(tmp_path_factory, k, scalar, twice):
    lines = list(LINES)
    key = lines[k].split(": ")[0]
    lines[k] = f"{key}: {scalar}" + (f"\n{key}: 1.0" if twice else "")
    path = tmp_path_factory.mktemp("scene") / "s.yaml"
    path.write_text("\n".join(lines) + "\n")
    answers(lambda: load_scene(path))
