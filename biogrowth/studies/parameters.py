"""Scene parameters by name: the one way a sweep, a calibration or a continuation names a value.

A parameter is named by

* a dotted path into the scene mapping, indexing dicts and lists: ``layers.0.elastic.k2``,
  ``run.end_time``, ``growth.onset_time``;
* a short name, applied to every layer that has it: ``k2``, ``kappa_g``, ``K``, ``mu``, ``k1``,
  ``kappa_hat``, ``omega1``; or else a key of the ``run`` or ``growth`` section (``rtol``,
  ``nodes_per_layer``, ``end_time``, ``onset_time``);
* a derived parameter (:data:`DERIVED`): ``fiber_angle`` (fibre families at +-angle, every HGO
  layer, or ``layers.N.fiber_angle`` for one) and ``dp0_fraction`` (the paper's pressure
  ``[[0, 0], [t_h, p0], [t_on, (1 + f) p0], [t_end, (1 + f) p0]]``, ``p0`` the base pressure at
  the homeostatic time ``t_h``, ``t_on`` the onset, ``t_end`` the variant's end time), and
  ``feedback_exponent`` (``loading.pressure_feedback.exponent``, the feedback added from ``t_h``
  when the scene has none; MODEL.md §13).

Plain paths are applied first (in the order given), then the derived parameters.
:func:`resolve_parameter` checks a name against a complete scene mapping once
(:func:`base_dict`); :func:`apply_resolved` sets values of resolved parameters in a copy.
"""
from __future__ import annotations

import copy
import difflib
import json
import math
import re

import numpy as np

from ..errors import InvalidInputError, short_repr

#: sections of a layer searched for a short parameter name, in order
LAYER_SECTIONS = ("elastic", "growth_energy", "dissipation", "eigenstrain")
#: top-level sections searched for a short name that no layer has
TOP_SECTIONS = ("run", "growth")


# ---------------------------------------------------------------------------- derived parameters
def _pressure_at(series, t) -> float:
    if not isinstance(series, list):
        return float(series)
    times = [float(p[0]) for p in series]
    values = [float(p[1]) for p in series]
    return float(np.interp(t, times, values))


def _set_dp0_fraction(scene: dict, value, layers=None):
    """The paper's pressure with the step ``(1 + f) p0`` at onset (Fig. 4)."""
    f = _scalar(value, "dp0_fraction")
    growth, run = scene["growth"], scene["run"]
    t_h, t_on, t_end = float(growth["homeostatic_time"]), float(growth["onset_time"]), float(run["end_time"])
    p0 = _pressure_at(scene["loading"]["pressure"], t_h)
    points = [[0.0, 0.0], [t_h, p0], [t_on, p0 * (1 + f)], [t_end, p0 * (1 + f)]]
    if t_h <= 0:
        points = points[1:]
    if not t_h < t_on:
        raise InvalidInputError(f"dp0_fraction needs homeostatic_time < onset_time (the ramp from p0 to "
                                f"(1 + f) p0 runs between them); got {t_h:g} and {t_on:g}")
    if not t_on < t_end:
        points = points[:-1]
    scene["loading"]["pressure"] = points


def _set_fiber_angle(scene: dict, value, layers=None):
    """Fibre families at ``+angle`` and ``-angle`` (degrees) in every layer that has fibres."""
    a = _scalar(value, "fiber_angle")
    hit = 0
    for k, layer in enumerate(scene["layers"]):
        if layers is not None and k not in layers:
            continue
        elastic = layer.get("elastic", {})
        if "fiber_angles" in elastic:
            elastic["fiber_angles"] = [a, -a]
            hit += 1
    if not hit:
        raise InvalidInputError("fiber_angle: no layer of the scene has fiber_angles (an HGO law)")


def _set_feedback_exponent(scene: dict, value, layers=None):
    """The pressure feedback's exponent ``n`` (MODEL.md §13), the feedback added (from ``t_h``) if the scene
    has none: ``loading.pressure_feedback.exponent`` of a scene that may lack the key."""
    feedback = scene["loading"].get("pressure_feedback") or {}
    scene["loading"]["pressure_feedback"] = {**feedback, "exponent": _scalar(value, "feedback_exponent")}


#: derived parameters: name -> ``f(scene_dict, value, layers)``, applied after the plain paths, in
#: this order; ``layers`` is None (every layer) or the layer indices of a ``layers.N.name`` path
DERIVED = {"fiber_angle": _set_fiber_angle, "dp0_fraction": _set_dp0_fraction,
           "feedback_exponent": _set_feedback_exponent}
#: derived parameters that may stand at the end of a ``layers.N.`` path
LAYER_DERIVED = {"fiber_angle"}


def _scalar(value, name) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InvalidInputError(f"{name} must be a number; got {short_repr(value)}")
    return float(value)


# ---------------------------------------------------------------------------- scenes and paths
def base_dict(scene) -> dict:
    """The complete scene mapping of a dict, a path, a built-in name or a :class:`Scene`.

    Validated and written back with every default filled in (``load_scene(scene).to_dict()``), so
    short names find keys the file left out.
    """
    from ..scene import load_scene

    return json.loads(json.dumps(load_scene(scene).to_dict()))


def _split(path: str) -> list:
    if not isinstance(path, str) or not path or any(not p for p in path.split(".")):
        raise InvalidInputError(f"a parameter is a dotted scene path or a short name; got {short_repr(path)}")
    return [int(p) if re.fullmatch(r"\d+", p) else p for p in path.split(".")]


def _walk(scene, parts, name):
    """The container holding the last of ``parts``; every part must exist (lists: valid indices)."""
    node = scene
    for depth, p in enumerate(parts):
        where = ".".join(str(x) for x in parts[:depth]) or "the scene"
        if isinstance(node, list):
            if not isinstance(p, int) or not 0 <= p < len(node):
                raise InvalidInputError(f"parameter {name!r}: {where} is a list of {len(node)}; "
                                        f"{p!r} is not an index of it")
        elif isinstance(node, dict):
            if p not in node:
                keys = [str(k) for k in node]
                close = difflib.get_close_matches(str(p), keys, n=1, cutoff=0.6)
                hint = (f"; did you mean {'.'.join([str(x) for x in parts[:depth]] + [close[0]])!r}?"
                        if close else "")
                raise InvalidInputError(f"parameter {name!r}: {where} has no key {p!r}{hint} "
                                        f"(keys: {', '.join(keys)})")
        else:
            raise InvalidInputError(f"parameter {name!r}: {where} is a value, not a mapping or a list")
        if depth == len(parts) - 1:
            return node
        node = node[p]
    return node


#: the layer sections whose moduli may be given per direction of anisotropic growth (MODEL.md §11)
PER_DIRECTION_SECTIONS = ("growth_energy", "dissipation")


def _per_direction(scene, parts, name):
    """A path that names one direction of a law's parameter (``layers.0.growth_energy.kappa_g.t``) where the
    scene gives one value for all: that value becomes a mapping over the scene's growth directions, so the
    path exists (in ``scene``, changed in place). Other paths are left alone."""
    if not (len(parts) == 5 and parts[0] == "layers" and parts[2] in PER_DIRECTION_SECTIONS
            and parts[4] in ("r", "t", "z")):
        return
    holder = _walk(scene, parts[:4], name)
    if isinstance(holder[parts[3]], dict):
        return
    directions = (scene.get("growth") or {}).get("directions")
    if not directions:
        raise InvalidInputError(f"parameter {name!r} names the direction {parts[4]!r}, but growth in this scene is "
                                "isotropic (no growth.directions): set growth.directions, or name the parameter "
                                f"{'.'.join(map(str, parts[:4]))!r}")
    if parts[4] not in directions:
        raise InvalidInputError(f"parameter {name!r}: {parts[4]!r} is not a growing direction of this scene "
                                f"(growth.directions: {list(directions)})")
    holder[parts[3]] = {d: copy.deepcopy(holder[parts[3]]) for d in directions}


class Parameter:
    """A parameter name resolved against a base scene: its concrete paths, or a derived setter."""

    def __init__(self, name, paths=(), derived=None, layers=None):
        self.name, self.paths, self.derived, self.layers = name, tuple(paths), derived, layers

    def __repr__(self):
        where = f"derived {self.derived!r}" if self.derived else ", ".join(".".join(map(str, p)) for p in self.paths)
        return f"Parameter({self.name!r}: {where})"

    def is_continuous(self, base: dict, value) -> bool:
        """Whether ``value`` can be changed by a small relative step (not a count, a flag, zero)."""
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value == 0 or not math.isfinite(value):
            return False
        if self.derived is None:
            old = _walk(base, list(self.paths[0]), self.name)[self.paths[0][-1]]
            if isinstance(old, bool) or (isinstance(old, int) and not isinstance(old, bool)):
                return False                                    # nodes_per_layer and other counts
        return True


def resolve_parameter(scene: dict, name: str) -> Parameter:
    """Resolve ``name`` (path, short name or derived) against the complete scene mapping ``scene``."""
    if name in DERIVED:
        return Parameter(name, derived=name)
    parts = _split(name)
    if len(parts) == 1:
        key = parts[0]
        paths = [("layers", k, section, key) for k, layer in enumerate(scene["layers"])
                 for section in LAYER_SECTIONS if isinstance(layer.get(section), dict) and key in layer[section]
                 and key != "law"]
        if not paths:
            paths = [(section, key) for section in TOP_SECTIONS if key in scene.get(section, {})]
        if not paths:
            known = sorted({k for layer in scene["layers"] for s in LAYER_SECTIONS
                            if isinstance(layer.get(s), dict) for k in layer[s] if k != "law"}
                           | {k for s in TOP_SECTIONS for k in scene.get(s, {})} | set(DERIVED))
            close = difflib.get_close_matches(str(key), known, n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise InvalidInputError(f"parameter {name!r} is no short name of this scene{hint} (short names: "
                                    f"{', '.join(known)}; or give a dotted path like layers.0.elastic.k2)")
        return Parameter(name, paths=paths)
    if parts[-1] in LAYER_DERIVED and len(parts) == 3 and parts[0] == "layers":
        _walk(scene, parts[:2], name)
        return Parameter(name, derived=parts[-1], layers=(parts[1],))
    trial = copy.deepcopy(scene)
    _per_direction(trial, parts, name)
    _walk(trial, parts, name)
    return Parameter(name, paths=[tuple(parts)])


def plain(value):
    """numpy scalars and arrays, tuples as plain JSON values."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (tuple, list)):
        return [plain(v) for v in value]
    return value


def apply_resolved(scene: dict, resolved: list[Parameter], values: dict) -> dict:
    """A copy of the complete scene mapping ``scene`` with ``values[p.name]`` set for each resolved ``p``."""
    out = copy.deepcopy(scene)
    for p in resolved:
        if p.derived is None:
            for path in p.paths:
                _per_direction(out, list(path), p.name)
                holder = _walk(out, list(path), p.name)
                value = plain(values[p.name])
                old = holder[path[-1]]
                if isinstance(old, float) and isinstance(value, int) and not isinstance(value, bool):
                    value = float(value)           # 1 and 1.0 give the same scene (and the same hash)
                elif (isinstance(old, list) and old and all(isinstance(x, (int, float)) for x in old)
                      and isinstance(value, (int, float)) and not isinstance(value, bool)):
                    value = [float(value) if isinstance(old[0], float) else value]   # output_times = 11
                if (isinstance(old, list) and old and isinstance(old[0], float) and isinstance(value, list)
                        and all(isinstance(x, int) and not isinstance(x, bool) for x in value)):
                    value = [float(x) for x in value]
                holder[path[-1]] = value
    for name, setter in DERIVED.items():
        for p in resolved:
            if p.derived == name:
                setter(out, plain(values[p.name]), p.layers)
    return out


def apply_parameters(scene, values: dict) -> dict:
    """The scene mapping of ``scene`` with ``values`` (name -> value) set; the base is not changed."""
    base = scene if isinstance(scene, dict) and _is_complete(scene) else base_dict(scene)
    return apply_resolved(base, [resolve_parameter(base, n) for n in values], values)


def _is_complete(scene: dict) -> bool:
    return all(k in scene for k in ("name", "layers", "loading", "growth", "run"))
