"""Scenes: the file schema of INTERFACE.md as pydantic models, ``load_scene`` and ``run_scene``.

Reading is safe: a file is at most ``MAX_FILE_BYTES``, parsed with ``yaml.safe_load`` semantics
(YAML 1.2 numbers, so ``1e-6`` is a number) or ``json``, at most ``MAX_DEPTH`` levels deep and
``MAX_ELEMENTS`` values in all. Every number must be finite and a number (not a bool, not a
string); every failure is an :class:`InvalidInputError` whose message names the key path, the
value and the rule.
"""
from __future__ import annotations

import json
import os
import re
import stat
from importlib import resources
from pathlib import Path
from typing import Literal, Annotated, Union

import numpy as np
import yaml
from pydantic import (BaseModel, BeforeValidator, ConfigDict, Discriminator, Field, StrictBool, StrictStr,
                      Tag, ValidationError, field_validator, model_validator)

from .artery import MAX_LAYERS, Artery, Layer, check_name
from .growth_kinematics import DIRECTIONS, growth_kinematics
from .errors import (BiogrowthError, InvalidInputError, SolverError, is_bool, check_integer, integer_text,
                     key_path, one_line, plain, short_repr)
from .export import summary_units
from .mechanics import bind_growth_laws
from .registry import build_law, law_to_scene, problems, problems_of, pydantic_errors, suggest
from .residual import opening_angle
from .protocol import Protocol
from .simulation import MAX_NODES, METHODS, Simulation

#: a scene file larger than this is refused (bytes)
MAX_FILE_BYTES = 1_000_000
#: the deepest nesting of mappings and lists accepted
MAX_DEPTH = 20
#: the most values (mapping entries and list items, all levels) a scene may hold
MAX_ELEMENTS = 100_000
#: nodes per layer accepted (and at most MAX_NODES in all)
NODES_RANGE = (3, MAX_NODES)
#: the most output times, and the most [time, value] pairs of one series
MAX_OUTPUT_TIMES = 10_000
MAX_POINTS = 10_000


# ---------------------------------------------------------------------------- value types
def _number(v):
    if is_bool(v) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"must be a number; got {short_repr(v)}")
    try:
        x = float(v)
    except OverflowError:
        raise ValueError(f"must be a finite number; got {short_repr(v)}") from None
    if not np.isfinite(x):
        raise ValueError(f"must be a finite number; got {x!r}")
    return x


def _nodes(v):
    return check_integer(v, "nodes_per_layer", lo=NODES_RANGE[0], hi=NODES_RANGE[1],
                         hint="4-6 for a quick look, 12-16 for the paper's figures")


#: a finite real number (no bool, no string, no NaN/inf)
Num = Annotated[float, BeforeValidator(_number)]
Nodes = Annotated[int, BeforeValidator(_nodes)]
Pair = tuple[Num, Num]


def _kind(v):
    return "pairs" if isinstance(v, (list, tuple)) else "number"


#: a constant, or [[t, value], ...] piecewise linear
Series = Annotated[Union[Annotated[Num, Tag("number")],
                         Annotated[list[Pair], Field(min_length=1, max_length=MAX_POINTS), Tag("pairs")]],
                   Discriminator(_kind)]
#: union tags that pydantic puts into error locations (never scene keys)
_TAGS = {"number", "pairs", "field"}


def _check_increasing(times, what):
    """``times`` must increase strictly; the message names the offending entry."""
    for k in range(1, len(times)):
        if times[k] <= times[k - 1]:
            raise ValueError(f"{what} must increase strictly; [{k}] = {times[k]:g} follows "
                             f"{times[k - 1]:g} (sort them, drop duplicates)")


def _check_series(v, key):
    if isinstance(v, list):
        _check_increasing([t for t, _ in v], f"{key} times")
    return v


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class LinearFieldModel(_Strict):
    a: Num = 0.0
    b: Num = 0.0


Field1D = Annotated[Union[Annotated[Num, Tag("number")], Annotated[LinearFieldModel, Tag("field")]],
                    Discriminator(lambda v: "field" if isinstance(v, (dict, LinearFieldModel)) else "number")]


class EigenstrainModel(_Strict):
    omega1: Field1D = 0.0
    omega2: Field1D = 0.0


class LayerModel(_Strict):
    name: StrictStr
    inner_radius: Num = Field(gt=0, description="mm")
    outer_radius: Num = Field(gt=0, description="mm")
    elastic: dict = Field(description="an elastic law: {law: hgo | neo-hookean | ..., parameters}")
    growth_energy: dict = Field(description="a growth energy: {law: quadratic, kappa_g, kappa_hat}")
    dissipation: dict = Field(description="a dissipation potential: {law: quadratic, K}")
    eigenstrain: EigenstrainModel = EigenstrainModel()
    opening_angle: Num | None = Field(
        None, ge=0, lt=360, description="degrees: the stress-free state is a sector of angle 360 - opening_angle "
                                        "with this layer's radii (MODEL.md §12); not with eigenstrain.omega2")

    @field_validator("name")
    @classmethod
    def _name(cls, v):
        return check_name(v, "name")

    @model_validator(mode="after")
    def _radii(self):
        if not self.inner_radius < self.outer_radius:
            raise ValueError(f"outer_radius = {self.outer_radius:g} mm must exceed inner_radius = "
                             f"{self.inner_radius:g} mm (radii increase outwards)")
        return self

    def build(self, where: str):
        def field(v):
            return v.model_dump() if isinstance(v, LinearFieldModel) else v
        laws, errors = {}, []
        for kind in ("elastic", "growth_energy", "dissipation"):      # every law's problems at once
            try:
                laws[kind] = build_law(kind, getattr(self, kind), f"{where}.{kind}")
            except InvalidInputError as err:
                errors.append(err)
        if errors:
            raise problems([m for err in errors for m in problems_of(err)], key=errors[0].key)
        omega2 = field(self.eigenstrain.omega2) if "omega2" in self.eigenstrain.model_fields_set else None
        try:
            return Layer(self.inner_radius, self.outer_radius, laws["elastic"], laws["growth_energy"],
                         laws["dissipation"], field(self.eigenstrain.omega1), omega2, self.name,
                         self.opening_angle)
        except InvalidInputError as err:
            text = str(err).removeprefix(f"layer {self.name!r}: ")     # the path names the layer
            raise InvalidInputError(_at(where, InvalidInputError(text, key=err.key)), key=err.key) from None


class AxialModel(_Strict):
    stretch: Series | None = None
    force_control_from: Num | None = Field(None, ge=0)
    force: Series | None = None
    closed_end_force: Series | None = None

    @field_validator("stretch", "force", "closed_end_force")
    @classmethod
    def _ordered(cls, v, info):
        return _check_series(v, info.field_name)

    @model_validator(mode="after")
    def _one_mode(self):
        modes = [k for k in ("stretch", "force", "closed_end_force") if getattr(self, k) is not None]
        if len(modes) != 1:
            raise ValueError("give exactly one of 'stretch', 'force', 'closed_end_force'; got "
                             f"{modes or 'none'}")
        if self.force_control_from is not None and modes != ["stretch"]:
            raise ValueError("force_control_from needs 'stretch' control before it")
        return self


class FeedbackModel(_Strict):
    """``p_i = p(t) (r_i / r_i(from))^exponent`` from ``from`` on (MODEL.md §13)."""
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, populate_by_name=True)
    exponent: Num = Field(description="n: 0 is no feedback, > 0 a wider lumen raises the pressure")
    from_: Num | None = Field(None, alias="from", ge=0, description="t_f (default: growth.homeostatic_time)")


class LoadingModel(_Strict):
    pressure: Series
    axial: AxialModel = AxialModel(stretch=1.0)
    pressure_feedback: FeedbackModel | None = None

    @field_validator("pressure")
    @classmethod
    def _ordered(cls, v, info):
        return _check_series(v, info.field_name)


class GrowthModel(_Strict):
    homeostatic_time: Num = Field(ge=0)
    onset_time: Num = Field(ge=0)
    directions: Annotated[list[Literal["r", "t", "z"]], Field(min_length=1, max_length=3)] | None = Field(
        None, description="anisotropic growth F_g = diag(g_r, g_t, g_z) in these directions (MODEL.md §11); "
                          "omitted: isotropic F_g = g I")

    @field_validator("directions")
    @classmethod
    def _distinct(cls, v):
        if v is not None and len(set(v)) != len(v):
            raise ValueError(f"growth.directions must be distinct; got {v}")
        return v


class RunModel(_Strict):
    end_time: Num = Field(gt=0)
    output_times: Annotated[list[Num], Field(max_length=MAX_OUTPUT_TIMES)] = []
    steady_state: StrictBool = False
    stability: StrictBool = Field(False, description="with steady_state: also its stability, the eigenvalues of "
                                                     "the growth equations there (MODEL.md §13)")
    rtol: Num = Field(1e-8, ge=1e-14, lt=1)
    nodes_per_layer: Union[Nodes, Annotated[list[Nodes], Field(min_length=1, max_length=MAX_LAYERS)],
                           Literal["auto"]] = Field(
        "auto", description="GLL nodes per layer, one count per layer, or 'auto': the fewest whose "
                            "spatial error is below rtol/10 (Simulation.choose_nodes)")
    method: StrictStr = Field("collocation", description="time integrator: " + ", ".join(sorted(METHODS)))
    opening_angle: StrictBool = Field(False, description="also report the opening angle of the cut state (degrees, "
                                                         "MODEL.md §12) at each output and at the steady state")

    @field_validator("method")
    @classmethod
    def _method(cls, v):
        if v not in METHODS:
            raise ValueError(f"method must be one of {sorted(METHODS)}; got {v!r}{suggest(v, METHODS)}")
        return v

    @field_validator("output_times")
    @classmethod
    def _output_times(cls, v):
        _check_increasing(v, "output_times")
        return v


class SceneModel(_Strict):
    name: StrictStr
    layers: list[LayerModel] = Field(min_length=1, max_length=MAX_LAYERS)
    loading: LoadingModel
    growth: GrowthModel
    run: RunModel

    @field_validator("name")
    @classmethod
    def _name(cls, v):
        return check_name(v, "name", commas=True)

    @model_validator(mode="after")
    def _times(self):
        g, r = self.growth, self.run
        if not g.homeostatic_time <= g.onset_time <= r.end_time:
            raise ValueError(
                "times must satisfy homeostatic_time <= onset_time <= end_time; got growth.homeostatic_time = "
                f"{g.homeostatic_time:g}, growth.onset_time = {g.onset_time:g}, run.end_time = {r.end_time:g}")
        outside = [t for t in r.output_times if not 0 <= t <= r.end_time]
        if outside:
            raise ValueError(f"run.output_times must lie in [0, end_time = {r.end_time:g}]; got {outside[0]:g} "
                             "(raise run.end_time or drop it)")
        if isinstance(r.nodes_per_layer, list) and len(r.nodes_per_layer) != len(self.layers):
            raise ValueError(f"run.nodes_per_layer lists {len(r.nodes_per_layer)} counts for "
                             f"{len(self.layers)} layer(s); give one per layer or a single number")
        if r.nodes_per_layer != "auto":
            counts = r.nodes_per_layer if isinstance(r.nodes_per_layer, list) else [r.nodes_per_layer] * len(self.layers)
            if sum(counts) > MAX_NODES:
                raise ValueError(f"run.nodes_per_layer gives {sum(counts)} nodes in all ({len(self.layers)} layer(s)); "
                                 f"at most {MAX_NODES} (time grows as the cube of the count: 12-24 per layer "
                                 "resolve the paper's scenes)")
        fc = self.loading.axial.force_control_from
        if r.steady_state and fc is not None and fc > g.onset_time:
            raise ValueError(f"run.steady_state needs the wall force frozen by onset: loading.axial."
                             f"force_control_from = {fc:g} is after growth.onset_time = {g.onset_time:g}; "
                             "move it before onset or set steady_state: false")
        if r.stability and not r.steady_state:
            raise ValueError("run.stability needs run.steady_state: true (it is the stability of the steady state)")
        fb = self.loading.pressure_feedback
        if r.steady_state and fb is not None and fb.from_ is not None and fb.from_ > g.onset_time:
            raise ValueError(f"run.steady_state needs the feedback's inner radius frozen by onset: loading."
                             f"pressure_feedback.from = {fb.from_:g} is after growth.onset_time = "
                             f"{g.onset_time:g}; move it before onset or set steady_state: false")
        return self


def _at(where: str, err: InvalidInputError) -> str:
    """``where.key ...`` when the message starts with the key, else ``where: message``."""
    text = str(err)
    if text.startswith("invalid scene: "):
        return text
    if err.key and text.startswith(str(err.key)):
        return f"{where}.{text}"
    return f"{where}: {text}"


class Scene:
    """A validated scene: the :class:`Artery`, the :class:`Protocol` and the run settings."""

    def __init__(self, model: SceneModel):
        self.model = model
        self.name = model.name
        layers, errors = [], []
        for k, layer in enumerate(model.layers):                   # every layer's problems at once
            try:
                layers.append(layer.build(f"layers.{k}"))
            except InvalidInputError as err:
                errors.append(err)
        try:
            axial = {k: v for k, v in model.loading.axial.model_dump().items() if v is not None}
            fb = model.loading.pressure_feedback
            self.protocol = Protocol(model.loading.pressure, axial,
                                     None if fb is None else fb.model_dump(by_alias=True, exclude_none=True))
            if not errors:
                self.artery = Artery(layers)
                bind_growth_laws(self.artery, growth_kinematics(model.growth.directions))   # laws per direction fit
        except InvalidInputError as err:
            errors.append(err)
        if errors:
            found = [m.removeprefix("invalid scene: ") for err in errors for m in problems_of(err)]
            raise problems(found, "invalid scene: ", key=errors[0].key) from None
        self.run = model.run
        self.growth = model.growth

    @classmethod
    def from_objects(cls, name, artery: Artery, protocol: Protocol, *, homeostatic_time, onset_time,
                     directions=None, **run) -> "Scene":
        """The scene of objects built in code (``run`` takes the keys of the ``run`` section; ``directions``
        those of anisotropic growth, MODEL.md §11)."""
        return load_scene(scene_dict(name, artery, protocol, homeostatic_time, onset_time, directions=directions,
                                     **run))

    def to_dict(self) -> dict:
        """The scene mapping that rebuilds this scene (the round trip of ``load_scene``)."""
        return scene_dict(self.name, self.artery, self.protocol, self.growth.homeostatic_time,
                          self.growth.onset_time, directions=self.growth.directions, **self.run.model_dump())

    def __repr__(self):
        layers = ", ".join(f"{layer.name} {layer.inner_radius:g}-{layer.outer_radius:g} mm {layer.elastic.law}"
                           for layer in self.artery)
        return (f"Scene({self.name!r}: {layers}; homeostatic_time {self.growth.homeostatic_time:g}, onset_time "
                f"{self.growth.onset_time:g}, end_time {self.run.end_time:g}, outputs {list(self.run.output_times)})")

    def _repr_html_(self):
        from .display import table
        layers = [[layer.name, f"{layer.inner_radius:g} to {layer.outer_radius:g}"] for layer in self.artery]
        laws = [[layer.name, kind, ", ".join(f"{k}={v}" for k, v in law_to_scene(getattr(layer, kind)).items())]
                for layer in self.artery for kind in ("elastic", "growth_energy", "dissipation")]
        settings = [["loading", repr(self.protocol).removeprefix("Protocol(").removesuffix(")")],
                    ["growth", f"homeostatic_time {self.growth.homeostatic_time:g}, onset_time {self.growth.onset_time:g}"],
                    ["run", ", ".join(f"{k}={v}" for k, v in self.run.model_dump().items())]]
        return (table(f"Scene {self.name}", layers, ["layer", "radii (mm)"])
                + table("laws", laws, ["layer", "kind", "parameters (kPa, degrees)"])
                + table("loading and run", settings))

    def settings(self) -> dict:
        """The keyword arguments of :class:`Simulation` that the scene's ``growth`` and ``run`` ask for."""
        return dict(homeostatic_time=self.growth.homeostatic_time, onset_time=self.growth.onset_time,
                    nodes_per_layer=self.run.nodes_per_layer, rtol=self.run.rtol, method=self.run.method,
                    output_times=self.run.output_times, end_time=self.run.end_time,
                    directions=self.growth.directions)

    def simulation(self) -> Simulation:
        return Simulation(self.artery, self.protocol, **self.settings())


def scene_dict(name, artery: Artery, protocol: Protocol, homeostatic_time, onset_time, directions=None,
               **run) -> dict:
    """Write objects as a scene mapping (INTERFACE.md schema)."""
    layers = [{
        "name": layer.name, "inner_radius": layer.inner_radius, "outer_radius": layer.outer_radius,
        "elastic": law_to_scene(layer.elastic), "growth_energy": law_to_scene(layer.growth_energy),
        "dissipation": law_to_scene(layer.dissipation),
        "eigenstrain": {"omega1": layer.omega1.to_scene(), "omega2": layer.omega2.to_scene()},
    } for layer in artery]
    for layer, entry in zip(artery, layers):      # an opening angle is its own omega2 (MODEL.md §12)
        if layer.opening_angle is not None:
            del entry["eigenstrain"]["omega2"]
            entry["opening_angle"] = layer.opening_angle
    try:
        run = RunModel(**_plain_data(run, [0])).model_dump()
    except ValidationError as err:
        raise _invalid(err, ("run",)) from None
    growth = {"homeostatic_time": homeostatic_time, "onset_time": onset_time}
    if directions is not None:
        growth["directions"] = list(growth_kinematics(directions).components)
    return {"name": name, "layers": layers, "loading": protocol.to_scene(), "growth": growth, "run": run}


def builtin_scenes() -> list[str]:
    """Names of the scenes shipped in ``biogrowth/scenes``."""
    return sorted(p.name[:-5] for p in resources.files("biogrowth.scenes").iterdir() if p.name.endswith(".yaml"))


# ---------------------------------------------------------------------------- reading
#: the YAML 1.2 core schema (yaml.org/spec/1.2.2, 10.3): the plain scalars that are not strings, in the
#: order they are tried; anything else plain is a string (``yes``, ``1:30``, ``3_0``, ``2001-12-14``)
_CORE = {
    "null": r"~|null|Null|NULL|",
    "bool": r"true|True|TRUE|false|False|FALSE",
    "int": r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+",
    "float": r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)",
}
_FIRST = {"null": "~nN", "bool": "tTfF", "int": "-+0123456789", "float": "-+.0123456789"}
_PATTERNS = {kind: re.compile(rf"(?:{rx})\Z") for kind, rx in _CORE.items()}
#: the tags a scene may carry (explicitly or resolved): the core schema's
_ALLOWED_TAGS = {f"tag:yaml.org,2002:{kind}" for kind in ("str", "map", "seq", *_CORE)}
class _Refused(yaml.constructor.ConstructorError):
    """A scene's YAML that is well formed but breaks a rule of the scene reader (a tag, a key twice)."""

    def __init__(self, problem, node):
        super().__init__(None, None, problem, node.start_mark)


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """``yaml.SafeLoader`` (no Python objects) with the YAML 1.2 core schema: its plain scalars
    (``1e-6`` is a float, ``012`` the integer 12, ``yes`` a string) and only its tags; a tagged
    scalar must be of its kind, a key may appear once in a mapping. On libyaml's parser where
    PyYAML has it (a built-in scene parses in ~1 ms instead of ~15 ms)."""

    yaml_implicit_resolvers = {}

    def construct_object(self, node, deep=False):
        if node.tag not in _ALLOWED_TAGS:
            raise _Refused(f"the tag {node.tag.replace('tag:yaml.org,2002:', '!!')} is not allowed in a scene "
                           "(plain numbers, strings, true/false, lists and mappings)", node)
        return super().construct_object(node, deep)

    def construct_mapping(self, node, deep=False):
        mapping = super().construct_mapping(node, deep)
        if len(mapping) < len(node.value):                   # a key written twice
            seen = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep)
                if key in seen:
                    raise _Refused(f"the key {key!r} is written twice in one mapping (lines {seen[key]} and "
                                   f"{key_node.start_mark.line + 1}); keep one", key_node)
                seen[key] = key_node.start_mark.line + 1
        return mapping

    def _core(self, node, kind):
        text = self.construct_scalar(node)
        if not _PATTERNS[kind].match(text):
            raise _Refused(f"!!{kind} {short_repr(text)} is not a valid YAML 1.2 {kind}", node)
        return text

    def construct_yaml_null(self, node):
        self._core(node, "null")

    def construct_yaml_bool(self, node):
        return self._core(node, "bool").lower() == "true"

    def construct_yaml_int(self, node):
        try:
            return integer_text(self._core(node, "int"))
        except ValueError as err:
            raise _Refused(str(err), node) from None

    def construct_yaml_float(self, node):
        text = self._core(node, "float")
        if text.lstrip("+-").lower() in (".inf", ".nan"):
            return float(text.replace(".", ""))
        return float(text)


for _kind in _CORE:
    _Loader.add_implicit_resolver(f"tag:yaml.org,2002:{_kind}", _PATTERNS[_kind], list(_FIRST[_kind]) + (
        [""] if _kind == "null" else []))
    _Loader.add_constructor(f"tag:yaml.org,2002:{_kind}", getattr(_Loader, f"construct_yaml_{_kind}"))

#: flow brackets deeper than this are refused before parsing (the parsers recurse)
_MAX_FLOW_DEPTH = 100


def _flow_depth(text: str) -> int:
    depth = deepest = 0
    for ch in text:
        if ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth = max(0, depth - 1)
    return deepest


def check_structure(data, what="scene"):
    """Refuse nesting deeper than ``MAX_DEPTH`` or more than ``MAX_ELEMENTS`` values (iteratively)."""
    stack, count = [(data, 0)], 0
    while stack:
        node, depth = stack.pop()
        if isinstance(node, dict):
            children = list(node.values())
        elif isinstance(node, (list, tuple)):
            children = list(node)
        else:
            continue
        if depth >= MAX_DEPTH:
            raise InvalidInputError(f"{what} is nested more than {MAX_DEPTH} levels deep; a scene needs "
                                    "about 6 (see INTERFACE.md)")
        count += len(children)
        if count > MAX_ELEMENTS:
            raise InvalidInputError(f"{what} holds more than {MAX_ELEMENTS} values; shorten its lists "
                                    f"(at most {MAX_POINTS} pairs per series, {MAX_OUTPUT_TIMES} output times)")
        stack.extend((c, depth + 1) for c in children)


def _json(text: str, label: str):
    """JSON with the rules of the YAML reader: a key once per object, no integer beyond every number."""
    def pairs(items):
        out = dict(items)
        if len(out) < len(items):
            key = next(k for k in out if sum(1 for k2, _ in items if k2 == k) > 1)
            raise InvalidInputError(f"invalid scene {label}: the key {key!r} is written twice in one object; keep one")
        return out

    def integer(digits):
        try:
            return integer_text(digits)
        except ValueError as err:
            line = text.count("\n", 0, text.find(digits)) + 1
            raise InvalidInputError(f"invalid scene {label}, line {line}: {err}") from None

    return json.loads(text, object_pairs_hook=pairs, parse_int=integer)


def _parse(text: str, label: str, json_first: bool):
    # the depth is at most the number of opening brackets: count before walking the text
    if text.count("[") + text.count("{") > _MAX_FLOW_DEPTH and _flow_depth(text) > _MAX_FLOW_DEPTH:
        raise InvalidInputError(f"scene {label} is nested more than {MAX_DEPTH} levels deep")
    try:
        return _json(text, label) if json_first else yaml.load(text, Loader=_Loader)
    except RecursionError:
        raise InvalidInputError(f"scene {label} is nested more than {MAX_DEPTH} levels deep") from None
    except json.JSONDecodeError as err:
        raise InvalidInputError(f"scene {label} is not valid JSON: {err.msg} at line {err.lineno}, "
                                f"column {err.colno}") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = one_line(getattr(err, "problem", None) or str(err))
        if isinstance(err, _Refused):
            raise InvalidInputError(f"invalid scene {label}, {where}: {problem}") from None
        raise InvalidInputError(f"scene {label} is not valid YAML: {problem}{' at ' + where if where else ''}") from None


#: what a path that is not a regular file is, by its mode
_KINDS = [(stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO"),
          (stat.S_ISSOCK, "a socket")]


def _regular(st, label):
    if stat.S_ISDIR(st.st_mode):
        raise InvalidInputError(f"scene {label} is a folder; give a .yaml or .json file")
    if not stat.S_ISREG(st.st_mode):
        kind = next((name for test, name in _KINDS if test(st.st_mode)), "a special file")
        raise InvalidInputError(f"scene {label} is not a regular file ({kind}); give a .yaml or .json file")
    if st.st_size > MAX_FILE_BYTES:
        raise InvalidInputError(f"scene {label} is {st.st_size} bytes; scene files are at most "
                                f"{MAX_FILE_BYTES} bytes (a scene is a few hundred)")


def _read_file(path, label) -> bytes:
    """The bytes of a regular file of at most ``MAX_FILE_BYTES``: checked before it is opened (a FIFO
    or a device is never opened), again on the open file, and the read itself bounded (a size can lie)."""
    _regular(os.stat(path), label)
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    try:
        _regular(os.fstat(fd), label)
        chunks, total = [], 0
        while total <= MAX_FILE_BYTES:
            chunk = os.read(fd, MAX_FILE_BYTES + 1 - total)
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    finally:
        os.close(fd)
    if total > MAX_FILE_BYTES:
        raise InvalidInputError(f"scene {label} is longer than {MAX_FILE_BYTES} bytes; scene files are at most "
                                f"{MAX_FILE_BYTES} bytes (a scene is a few hundred)")
    return b"".join(chunks)


def _plain_data(node, budget):
    """A scene built in Python, with numpy numbers and arrays in it, as the plain data a file gives
    (:func:`plain`: the same rule as the constructors'); ``budget[0]`` counts the values that arrays
    bring, refused beyond ``MAX_ELEMENTS`` before they are converted."""
    if isinstance(node, dict):
        return {k: _plain_data(v, budget) for k, v in node.items()}
    if isinstance(node, (list, tuple)):
        return [_plain_data(v, budget) for v in node]
    budget[0] += getattr(node, "size", 0) if hasattr(node, "dtype") else 0
    if budget[0] > MAX_ELEMENTS:
        raise InvalidInputError(f"scene holds more than {MAX_ELEMENTS} values; shorten its lists "
                                f"(at most {MAX_POINTS} pairs per series, {MAX_OUTPUT_TIMES} output times)")
    return plain(node)


def _read(source) -> dict:
    if isinstance(source, dict):
        check_structure(source)                     # bounded depth before the walk below
        data = _plain_data(source, [0])
    else:
        if not isinstance(source, (str, os.PathLike)):
            raise InvalidInputError(f"a scene is a mapping, a file path or a built-in name; got "
                                    f"{short_repr(source)}")
        path = Path(source)
        label = repr(str(source))
        try:
            raw = _read_file(path, label)
        except (FileNotFoundError, NotADirectoryError, ValueError) as err:   # ValueError: a NUL in the path
            if isinstance(err, InvalidInputError):
                raise
            raw = None
        except OSError as err:
            raise InvalidInputError(f"scene {label} cannot be read: {err.strerror or err}") from None
        if raw is not None:
            try:
                text = raw.decode("utf-8")
            except UnicodeDecodeError:
                raise InvalidInputError(f"scene {label} is not UTF-8 text (is it a YAML/JSON file?)") from None
        elif str(source) in builtin_scenes():
            text = resources.files("biogrowth.scenes").joinpath(f"{source}.yaml").read_text()
        else:
            names = builtin_scenes()
            raise InvalidInputError(f"scene {label} is neither a file nor a built-in scene"
                                    f"{suggest(str(source), names)} (built-in: {', '.join(names)})")
        data = _parse(text, label, path.suffix.lower() == ".json")
    if not isinstance(data, dict):
        raise InvalidInputError(f"a scene must be a mapping (name:, layers:, loading:, growth:, run:) at the "
                                f"top level; got {type(data).__name__}")
    check_structure(data)
    return data


def _problem(e: dict, hint: str, prefix=()) -> str:
    """One pydantic error as key path, rule and value."""
    loc = tuple(prefix) + tuple(p for p in e["loc"] if p not in _TAGS and not (
        isinstance(p, str) and ("[" in p or p.startswith("function-"))))
    key = key_path(loc) or "(scene)"
    cause = (e.get("ctx") or {}).get("error")
    if e["type"] == "value_error" and cause is not None:
        text = one_line(cause)
        if loc and isinstance(loc[-1], str) and text.startswith(loc[-1] + " "):    # "pressure times must ..."
            return f"{key_path(loc[:-1])}.{text}" if loc[:-1] else text
        return f"{key}: {text}"
    if not hint and e["type"] == "extra_forbidden" and loc:
        hint = suggest(loc[-1], _KEYS)
    got = "" if e["type"] in ("missing", "extra_forbidden") else f"; got {short_repr(e.get('input'))}"
    return f"{key}: {one_line(e['msg'])}{got}{hint}"


def _invalid(err: ValidationError, prefix=(), data=None) -> InvalidInputError:
    """Every problem pydantic found, each naming the key path, the value and the rule, and those of
    the laws in ``data`` (the scene mapping: its laws are checked by their own models)."""
    found = [_problem(e, hint, prefix) for e, hint in pydantic_errors(err)]
    layers = data.get("layers") if isinstance(data, dict) else None
    for k, layer in enumerate(layers if isinstance(layers, list) else []):
        for kind in ("elastic", "growth_energy", "dissipation"):
            spec = layer.get(kind) if isinstance(layer, dict) else None
            if isinstance(spec, dict):
                try:
                    build_law(kind, spec, f"layers.{k}.{kind}")
                except InvalidInputError as law_err:
                    found += problems_of(law_err)
    return problems(list(dict.fromkeys(found)), "invalid scene: ")


def load_scene(source) -> Scene:
    """Validate a scene (a dict, a path, or a built-in name) and build its objects.

    Raises :class:`InvalidInputError` naming the key path, the value and the rule.
    """
    if isinstance(source, Scene):
        return source
    data = _read(source)
    try:
        model = SceneModel.model_validate(data)
    except ValidationError as err:
        raise _invalid(err, data=data) from None
    return Scene(model)


#: every key of the scene schema, for near-miss suggestions
_KEYS = sorted({field.alias or name for m in (SceneModel, LayerModel, LoadingModel, AxialModel, GrowthModel,
                                              RunModel, EigenstrainModel, LinearFieldModel, FeedbackModel)
                 for name, field in m.model_fields.items()})


def _growth_ends(state, start, stop) -> dict:
    """``g_inner``, ``g_outer`` (``J_g^(1/3)`` with anisotropic growth) at the nodes ``start`` and ``stop - 1``,
    and, with anisotropic growth, ``g_r_inner``, ... for every direction (1 where it does not grow)."""
    names = ["g"] + [f"g_{a}" for a in DIRECTIONS if f"g_{a}" in state.values]
    return {f"{name}_{side}": float(state[name][k]) for name in names for side, k in (("inner", start),
                                                                                       ("outer", stop - 1))}


def _summary_row(state, artery, slices, t=None) -> dict:
    hoop = state["sigma_tt"]
    row = {} if t is None else {"t": float(t)}
    row.update({k: float(state[k]) for k in ("p_i", "r_i", "r_o", "lam", "N", "thickness")})
    ends = _growth_ends(state, 0, len(hoop))
    row.update(g_inner=ends.pop("g_inner"), g_outer=ends.pop("g_outer"), hoop_inner=float(hoop[0]),
               hoop_outer=float(hoop[-1]), **ends)
    row["layers"] = {layer.name: {"thickness": state.layer_thickness[layer.name], **_growth_ends(state, s.start, s.stop)}
                     for layer, s in zip(artery, slices)}
    return row


def summarize(scene: Scene, sim: Simulation, history, steady=None, stability=None) -> dict:
    """The ``summary.json`` structure of INTERFACE.md (with its Part II additions for anisotropic growth);
    ``stability`` (a :class:`~biogrowth.linear_stability.Stability`) goes into ``steady_state``."""
    slices = sim.model.grid.slices
    outputs = []
    for t in scene.run.output_times:
        k = int(np.flatnonzero(history.t == t)[-1])
        outputs.append(_summary_row(history.state(k), scene.artery, slices, t))
    out = {"scene": scene.name, "outputs": outputs}
    if steady is not None:
        row = _summary_row(steady, scene.artery, slices)
        if stability is not None:
            row["stability"] = stability.summary()
        out["steady_state"] = row
    if scene.run.opening_angle:                   # the cut states of the outputs in one solve (MODEL.md §12)
        states = [history.state(int(np.flatnonzero(history.t == t)[-1])) for t in scene.run.output_times]
        for row, angle in zip(outputs, opening_angle(states) if states else []):
            row["opening_angle"] = float(angle)
        if steady is not None:
            out["steady_state"]["opening_angle"] = opening_angle(steady)
    out["solver"] = {"method": sim.method, "nodes_per_layer": list(sim.model.nodes_per_layer),
                     "rtol": sim.rtol, "steps": sim.steps, "wall_s": sim.wall_time}
    out["units"] = summary_units(out)
    return out


def run_scene(scene) -> dict:
    """Run a scene (dict, path or built-in name) and return the ``summary.json`` structure."""
    return execute(scene)[0]


def execute(scene, progress=None):
    """Run a scene; returns ``(summary, history, simulation, scene)``.

    ``progress(sim)``, if given, is called after every accepted step.

    Failures are :class:`BiogrowthError` subclasses; a :class:`NoEquilibriumError` or
    :class:`SolverError` raised during the run carries ``time`` and ``history`` (the states
    accepted until then, never discarded). Arithmetic failures of the numerics become a
    :class:`SolverError`; an interrupted run (KeyboardInterrupt) carries ``history`` too.
    """
    sc = scene if isinstance(scene, Scene) else load_scene(scene)
    sim = None
    try:
        sim = sc.simulation()
        for _ in sim.iterate(sc.run.end_time):
            if progress is not None:
                progress(sim)
        history = sim.run(sc.run.end_time)
        steady = sim.steady_state() if sc.run.steady_state else None
        summary = summarize(sc, sim, history, steady, _stability(sim) if sc.run.stability else None)
        _check_finite(summary, sim)
    except BiogrowthError as err:
        if sim is not None and not isinstance(err, InvalidInputError):
            if err.history is None:
                err.history = sim.history
            if err.time is None:
                err.time = sim.t
        raise
    except (ArithmeticError, np.linalg.LinAlgError) as err:
        t = sim.t if sim is not None else 0.0
        raise SolverError(f"the numerics failed at t = {t:g} ({type(err).__name__}: {one_line(err)}); the "
                          "history up to there is kept (try a smaller rtol, more nodes, or milder parameters)",
                          time=t, history=sim.history if sim is not None else None) from err
    except KeyboardInterrupt as err:
        if sim is not None:
            err.history = sim.history
        raise
    return summary, history, sim, sc


def _stability(sim):
    """The stability of the steady state just solved (MODEL.md §13), one per variant for a batch."""
    from .linear_stability import stability

    return stability(sim)


def _check_finite(summary, sim):
    """A last guard: no NaN or inf reaches a summary."""
    bad = []

    def walk(node, path):
        if isinstance(node, dict):
            for k, v in node.items():
                walk(v, f"{path}.{k}" if path else str(k))
        elif isinstance(node, (list, tuple)):
            for k, v in enumerate(node):
                walk(v, f"{path}.{k}")
        elif isinstance(node, float) and not np.isfinite(node):
            bad.append(path)

    walk(summary, "")
    if bad:
        raise SolverError(f"the summary holds a non-finite value at {bad[0]} (t = {sim.t:g}); try a smaller "
                          "rtol or more nodes", time=sim.t, history=sim.history)
