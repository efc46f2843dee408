"""Generate ``docs/scene-reference.md`` from the scene schema and the law registry.

Everything the page states about keys, types, defaults and constraints is read from the code:
the pydantic models of :mod:`biogrowth.scene` (``SceneModel`` and every model nested in it, their
fields, annotations, defaults, descriptions and constraints), the law registry
(:func:`biogrowth.registry.laws`, :func:`biogrowth.registry.parameter_model`) and each law
class's docstring. The example scene and the per-law examples are the built-in scenes themselves.

Three tables below add what the code does not say in a form that can be read back:

* ``FIELD_NOTES`` -- a meaning for scene keys whose pydantic field has no ``description``;
* ``LAW_RULES`` -- the physical bounds the law constructors enforce (``mu > 0``, ...);
* ``RULES`` -- the rules of the validators (cross-key checks, ordering, ...) and of the objects
  built from a scene, each with the validators that enforce it and a probe that breaks it.

None of them can drift silently: ``tests/test_docs.py`` fails when a note names a key that no
longer exists, when a validator of the schema is covered by no rule, when a probe of a rule is
not refused with the key it names, or when a bound of ``LAW_RULES`` is not exactly the one the
constructor enforces.

Run from the repository root::

    python docs/scripts/scene_reference.py            # rewrite docs/scene-reference.md
    python docs/scripts/scene_reference.py --check    # exit 1 if the page is out of date
"""
from __future__ import annotations

import argparse
import inspect
import re
import sys
import types
import typing
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Callable, Union

import annotated_types as at
import yaml
from pydantic import BaseModel
from pydantic_core import PydanticUndefined

import biogrowth
from biogrowth import registry, scene

OUTPUT = Path(__file__).resolve().parents[1] / "scene-reference.md"
EXAMPLE_SCENE = "media-hgo-kg0.001"
KIND_TITLES = {"elastic": "Elastic laws", "growth_energy": "Growth energies", "dissipation": "Dissipation potentials"}

#: meaning of scene keys whose pydantic field has no ``description`` (the model's wins when present)
FIELD_NOTES = {
    ("SceneModel", "name"): "Names the scene in every output (`scene` in summary.json, plot titles).",
    ("SceneModel", "layers"): "The wall layers, inside out; each starts where the previous one ends.",
    ("SceneModel", "loading"): "Internal pressure and axial control in time.",
    ("SceneModel", "growth"): "When the homeostatic set point is frozen and when growth starts.",
    ("SceneModel", "run"): "End time, reported times and solver settings.",
    ("LayerModel", "name"): "Layer name, unique in the scene: the key in `layers` of summary.json and "
                            "in `history[\"thickness:NAME\"]`.",
    ("LayerModel", "inner_radius"): "Referential (initial, ungrown) inner radius.",
    ("LayerModel", "outer_radius"): "Referential outer radius.",
    ("LayerModel", "eigenstrain"): "Eigenstrains of the initial material metric "
                                   "`G0 = diag(exp(2 omega1), R^2 exp(2 omega2), 1)` (MODEL.md §2).",
    ("EigenstrainModel", "omega1"): "Radial eigenstrain `omega1(R)`: a number, or a linear field `{a, b}`.",
    ("EigenstrainModel", "omega2"): "Circumferential eigenstrain `omega2(R)`: a number, or a linear field `{a, b}`.",
    ("LinearFieldModel", "a"): "Constant part of `omega = a + b R`.",
    ("LinearFieldModel", "b"): "Slope of `omega = a + b R`, per mm (`R` in mm).",
    ("LoadingModel", "pressure"): "Internal pressure `p_i` (kPa): a number, or `[[t, p], ...]` interpolated "
                                  "linearly and held constant after the last time.",
    ("LoadingModel", "axial"): "The axial condition: exactly one of `stretch`, `force`, `closed_end_force`.",
    ("LoadingModel", "pressure_feedback"): "The pressure follows the lumen from a time on (MODEL.md §13); "
                                           "absent: no feedback.",
    ("AxialModel", "stretch"): "Stretch control: the axial stretch `lam` (-), a number or `[[t, lam], ...]`.",
    ("AxialModel", "force_control_from"): "With `stretch` only: hold the stretch until this time, then hold "
                                          "the wall force `N` reached there (the paper-like protocol).",
    ("AxialModel", "force"): "Force control: the wall axial force `N = 2 pi Int sigma_zz r dr` "
                             "(kPa mm²), a number or `[[t, N], ...]`.",
    ("AxialModel", "closed_end_force"): "Closed ends: the external end force `F` (kPa mm²), a number or "
                                        "`[[t, F], ...]`; the wall carries `N = F + pi r_i^2 p_i`.",
    ("GrowthModel", "homeostatic_time"): "`t_h`: the driving force here is frozen as the set point `M_h(R)`.",
    ("GrowthModel", "onset_time"): "`t_onset`: `g = 1` before it; growth is integrated from it on.",
    ("RunModel", "end_time"): "The run stops here.",
    ("RunModel", "output_times"): "Times recorded exactly and reported in `outputs` of summary.json.",
    ("RunModel", "steady_state"): "Also solve the grown steady state directly, under the load of `end_time` "
                                  "(reported as `steady_state`).",
    ("RunModel", "rtol"): "Relative accuracy asked of the time integration.",
    ("RunModel", "nodes_per_layer"): "Gauss-Lobatto-Legendre nodes per layer: one number for every layer, "
                                     "or a list with one per layer.",
    ("RunModel", "stability"): "Also the stability of the steady state: `steady_state.stability` in summary.json "
                               "(stable, slowest rate, growth time scale, the slowest eigenvalues; docs/stability.md).",
    ("RunModel", "method"): "Time integrator: `collocation` (default; Radau IIA collocation of growth and "
                            "equilibrium together, order 2s-1) or one of scipy's; the implicit ones get the "
                            "exact Jacobian.",
}

#: physical rules of the law constructors: (kind, law, parameter) -> (rule, bound(s))
#:   ("gt", x): > x;  ("ge", x): >= x;  ("each_in", lo, hi): every entry in [lo, hi]
LAW_RULES = {
    ("elastic", "hgo", "mu"): ("gt", 0.0),
    ("elastic", "hgo", "k1"): ("ge", 0.0),
    ("elastic", "hgo", "k2"): ("ge", 0.0),
    ("elastic", "hgo", "fiber_angles"): ("each_in", -90.0, 90.0),
    ("elastic", "neo-hookean", "mu"): ("gt", 0.0),
    ("growth_energy", "quadratic", "kappa_g"): ("ge", 0.0),
    ("growth_energy", "quadratic", "kappa_hat"): ("ge", 0.0),
    ("dissipation", "quadratic", "K"): ("gt", 0.0),
}


def _set(path, value):
    """A probe: set the key at ``path`` of a scene mapping to ``value``."""
    def mutate(d):
        node = d
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return mutate


@dataclass(frozen=True)
class Rule:
    """A rule of the schema, listed in the section ``where`` (a model name or ``kind/law``).

    ``probe`` breaks exactly this rule in the two-layer built-in scene ``PROBE_SCENE``; the
    scene must then be refused with a message containing ``match``. ``validators`` are the
    pydantic validators (``Model._name``) that enforce it; none when the objects built from the
    scene enforce it.
    """

    where: str
    text: str
    probe: Callable
    match: str
    validators: tuple = ()


PROBE_SCENE = "fig6-two-layers"


def _constants():
    """Limits quoted by the rules, read from the code (a rename fails loudly, never silently)."""
    from biogrowth import artery, simulation
    return {"MAX_NAME": artery.MAX_NAME, "NODES_LO": scene.NODES_RANGE[0], "NODES_HI": scene.NODES_RANGE[1],
            "MAX_NODES": simulation.MAX_NODES,
            "METHODS": ", ".join(f"`{m}`" for m in sorted(simulation.METHODS))}


RULES = [
    Rule("SceneModel", "`name` is 1 to {MAX_NAME} printable characters.",
         _set(("name",), ""), "name", ("SceneModel._name",)),
    Rule("SceneModel", "`growth.homeostatic_time` <= `growth.onset_time` <= `run.end_time`.",
         _set(("growth", "onset_time"), 30.0), "onset_time", ("SceneModel._times",)),
    Rule("SceneModel", "Every `run.output_times` lies in [0, `run.end_time`].",
         _set(("run", "output_times"), [5.0, 25.0]), "output_times", ("SceneModel._times",)),
    Rule("SceneModel", "A list `run.nodes_per_layer` has one count per layer.",
         _set(("run", "nodes_per_layer"), [12]), "nodes_per_layer", ("SceneModel._times",)),
    Rule("SceneModel", "The layers have at most {MAX_NODES} nodes in all (`run.nodes_per_layer` summed over the "
         "layers): the cost grows as the cube of the count (docs/performance.md).",
         _set(("run", "nodes_per_layer"), 201), "nodes in all", ("SceneModel._times",)),
    Rule("SceneModel", "`run.steady_state: true` needs the wall force frozen by onset: "
         "`loading.axial.force_control_from`, when given, is at most `growth.onset_time`.",
         _set(("loading", "axial", "force_control_from"), 15.0), "force_control_from", ("SceneModel._times",)),
    Rule("SceneModel", "`run.stability: true` needs `run.steady_state: true`.",
         lambda d: d["run"].update(stability=True, steady_state=False), "run.stability", ("SceneModel._times",)),
    Rule("SceneModel", "`run.steady_state: true` needs the feedback's inner radius frozen by onset: "
         "`loading.pressure_feedback.from`, when given, is at most `growth.onset_time`.",
         _set(("loading", "pressure_feedback"), {"exponent": 1.0, "from": 15.0}), "pressure_feedback.from",
         ("SceneModel._times",)),
    Rule("LayerModel", "`name` is 1 to {MAX_NAME} printable characters without commas (it heads CSV columns).",
         _set(("layers", 0, "name"), "media, inner"), "name", ("LayerModel._name",)),
    Rule("LayerModel", "`inner_radius` < `outer_radius`.",
         _set(("layers", 0, "outer_radius"), 0.5), "outer_radius", ("LayerModel._radii",)),
    Rule("LayerModel", "Layers are contiguous: `layers[k+1].inner_radius` equals `layers[k].outer_radius`.",
         _set(("layers", 1, "inner_radius"), 1.0), "must start at"),
    Rule("LayerModel", "Layer names are unique.", _set(("layers", 1, "name"), "media"), "unique"),
    Rule("LoadingModel", "The times of a `[[t, value], ...]` series (here and in `axial`) increase strictly.",
         _set(("loading", "pressure"), [[0.0, 0.0], [5.0, 5.36], [5.0, 6.7]]), "increase strictly",
         ("LoadingModel._ordered", "AxialModel._ordered")),
    Rule("AxialModel", "Exactly one of `stretch`, `force`, `closed_end_force` is given.",
         _set(("loading", "axial"), {"stretch": 1.0, "force": 0.0}), "exactly one", ("AxialModel._one_mode",)),
    Rule("AxialModel", "`force_control_from` goes with `stretch` only.",
         _set(("loading", "axial"), {"force": 0.0, "force_control_from": 5.0}), "force_control_from",
         ("AxialModel._one_mode",)),
    Rule("AxialModel", "A stretch is positive.", _set(("loading", "axial"), {"stretch": 0.0}), "stretch"),
    Rule("RunModel", "`method` is one of {METHODS}.", _set(("run", "method"), "radau5"), "method",
         ("RunModel._method",)),
    Rule("RunModel", "`output_times` increase strictly.", _set(("run", "output_times"), [10.0, 5.0]),
         "output_times", ("RunModel._output_times",)),
    Rule("RunModel", "`nodes_per_layer` (each count) is a whole number in [{NODES_LO}, {NODES_HI}].",
         _set(("run", "nodes_per_layer"), 2), "nodes_per_layer"),
    Rule("GrowthModel", "`directions` are distinct (any non-empty subset of `r`, `t`, `z`).",
         _set(("growth", "directions"), ["r", "r"]), "directions", ("GrowthModel._distinct",)),
    Rule("growth_energy/quadratic", "A `kappa_g` schedule `[[t, value], ...]` has strictly increasing times "
         "and holds each value from its time on (the first one also before it).",
         _set(("layers", 0, "growth_energy", "kappa_g"), [[0.0, 100.0], [0.0, 1.0]]), "kappa_g"),
    Rule("growth_energy/quadratic", "`kappa_g` and `kappa_hat` per direction (`{{r: .., t: .., z: ..}}`, each a "
         "number or, for `kappa_g`, a schedule) need `growth.directions` and give exactly the growing directions; "
         "one number means the same in every growing direction. `kappa_hat` is positive in every growing "
         "direction or zero in all (MODEL.md §11).",
         _set(("layers", 0, "growth_energy", "kappa_g"), {"r": 1.0}), "kappa_g"),
    Rule("dissipation/quadratic", "`K` per direction (`{{r: .., t: .., z: ..}}`) needs `growth.directions` and "
         "gives exactly the growing directions; one number means the same in every growing direction.",
         _set(("layers", 0, "dissipation", "K"), {"r": 30.0}), "K"),
]


def rules_for(where: str) -> list[str]:
    constants = _constants()
    return [r.text.format(**constants) for r in RULES if r.where == where]


# --------------------------------------------------------------------------------- formatting
def slug(heading: str) -> str:
    """The anchor GitHub gives a Markdown heading."""
    text = re.sub(r"[`*]", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def title(model: type) -> str:
    """``LinearFieldModel`` -> ``Linear field``; ``SceneModel`` -> ``Top level``."""
    if model is scene.SceneModel:
        return "Top level"
    words = re.findall(r"[A-Z][a-z]*", model.__name__.removesuffix("Model"))
    return " ".join([words[0]] + [w.lower() for w in words[1:]])


def link(model: type) -> str:
    return f"[{title(model)}](#{slug(title(model))})"


def yaml_text(value) -> str:
    """A value as it would be written in a scene file (flow style)."""
    def plain(v):
        if isinstance(v, BaseModel):
            return plain(v.model_dump(exclude_none=True))
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        return v
    text = yaml.safe_dump(plain(value), default_flow_style=True, sort_keys=False, width=10_000).strip()
    return text.removesuffix("...").strip()


NAMES = {float: "number", int: "integer", str: "string", bool: "true / false", dict: "mapping", Any: "any"}


def type_text(tp) -> str:
    """A Python annotation in words, nested models as links."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is Annotated:
        return type_text(args[0])
    if origin is typing.Literal:
        return " / ".join(f"`{a}`" for a in args)
    if origin in (Union, types.UnionType):
        return " or ".join(type_text(a) for a in args if a is not type(None))
    if origin in (list, typing.List):
        return f"list of {type_text(args[0])}" if args else "list"
    if origin in (tuple, typing.Tuple):
        if len(args) == 2 and args[1] is Ellipsis:
            return f"list of {type_text(args[0])}"
        return "[" + ", ".join(type_text(a) for a in args) + "]"
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return link(tp)
    return NAMES.get(tp, getattr(tp, "__name__", str(tp)))


def number(x) -> str:
    return format(x, "g") if isinstance(x, float) else str(x)


def constraint_text(metadata) -> str:
    """The annotated-types constraints pydantic stores on a field."""
    out = []
    for m in metadata:
        if isinstance(m, at.Gt):
            out.append(f"> {number(m.gt)}")
        elif isinstance(m, at.Ge):
            out.append(f">= {number(m.ge)}")
        elif isinstance(m, at.Lt):
            out.append(f"< {number(m.lt)}")
        elif isinstance(m, at.Le):
            out.append(f"<= {number(m.le)}")
        elif isinstance(m, at.MinLen):
            out.append(f"at least {m.min_length} item{'s' if m.min_length != 1 else ''}")
        elif isinstance(m, at.MaxLen):
            out.append(f"at most {m.max_length} items")
        elif isinstance(m, at.MultipleOf):
            out.append(f"multiple of {number(m.multiple_of)}")
    return ", ".join(out)


def law_rule_text(rule) -> str:
    if rule[0] == "gt":
        return f"> {number(rule[1])}"
    if rule[0] == "ge":
        return f">= {number(rule[1])}"
    if rule[0] == "each_in":
        return f"each in [{number(rule[1])}, {number(rule[2])}]"
    raise ValueError(f"unknown rule {rule!r}")


def default_text(field) -> str:
    if field.is_required():
        return "**required**"
    if field.default_factory is not None:
        return f"`{yaml_text(field.default_factory())}`"
    if field.default is None:
        return "(absent)"
    return f"`{yaml_text(field.default)}`"


def cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def markdown_doc(obj) -> str:
    """A docstring with reST roles and double backticks turned into Markdown."""
    doc = inspect.getdoc(obj) if obj.__doc__ else ""
    doc = re.sub(r":[a-z]+:`~?([^`]+)`", r"`\1`", doc or "")
    return doc.replace("``", "`")


def own_doc(model: type) -> str:
    """A model's own docstring (not pydantic's BaseModel docstring, which every model inherits)."""
    doc = model.__dict__.get("__doc__")
    return markdown_doc(model) if doc else ""


# --------------------------------------------------------------------------------- validators
def validator_names() -> set[str]:
    """``Model._function`` of every pydantic validator of the schema (each must be in a rule)."""
    names = set()
    for model, _ in models_and_paths():
        decorators = model.__pydantic_decorators__
        for d in list(decorators.model_validators.values()) + list(decorators.field_validators.values()):
            names.add(f"{model.__name__}.{d.cls_var_name}")
    return names


# --------------------------------------------------------------------------------- traversal
def nested_models(tp) -> list[type]:
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return [tp]
    return [m for a in typing.get_args(tp) for m in nested_models(a)]


def models_and_paths() -> list[tuple[type, list[str]]]:
    """Every model reachable from ``SceneModel``, depth first in field order, with its key paths."""
    order, paths = [], {}

    def visit(model, path):
        paths.setdefault(model, [])
        if path not in paths[model]:
            paths[model].append(path)
        if model in order:
            return
        order.append(model)
        for name, field in model.model_fields.items():
            is_list = typing.get_origin(field.annotation) in (list, typing.List)
            for sub in nested_models(field.annotation):
                key = f"{path}.{name}" if path else name
                visit(sub, key + ("[k]" if is_list and sub in typing.get_args(field.annotation) else ""))

    visit(scene.SceneModel, "")
    return [(m, paths[m]) for m in order]


def builtin_laws(kind: str) -> dict[str, type]:
    """The laws biogrowth itself registers (a user's registered laws are theirs to document)."""
    return {name: cls for name, cls in sorted(registry.laws(kind).items())
            if cls.__module__.split(".")[0] == "biogrowth"}


def law_examples() -> dict[tuple[str, str], tuple[str, dict]]:
    """(kind, law) -> (scene name, the law's mapping) from the first built-in scene that uses it."""
    found = {}
    names = scene.builtin_scenes()
    for name in [EXAMPLE_SCENE] + [n for n in names if n != EXAMPLE_SCENE]:
        data = yaml.safe_load(resources.files("biogrowth.scenes").joinpath(f"{name}.yaml").read_text())
        for layer in data.get("layers", []):
            for kind in registry.BASES:
                spec = layer.get(kind)
                if isinstance(spec, dict) and (kind, spec.get("law")) not in found:
                    found[(kind, spec.get("law"))] = (name, spec)
    return found


# --------------------------------------------------------------------------------- sections
def model_section(model: type, paths: list[str]) -> list[str]:
    out = [f"## {title(model)}", ""]
    where = ", ".join(f"`{p}`" for p in paths if p)
    out.append(f"`{model.__name__}`" + (f" at {where}" if where else ", the scene file itself") + ".")
    doc = own_doc(model)
    if doc:
        out += ["", doc]
    out += ["", "| key | type | default | constraint | meaning |", "|---|---|---|---|---|"]
    for name, field in model.model_fields.items():
        note = FIELD_NOTES.get((model.__name__, name), "")
        desc = field.description or ""
        meaning = f"{note.rstrip('.')} ({desc})." if note and desc else note or desc
        kind = name if name in registry.BASES and field.annotation is dict else None
        kind_text = f"a law mapping `{{law: NAME, ...}}`: see [{KIND_TITLES[kind].lower()}](#{slug(KIND_TITLES[kind])})" \
            if kind else ""
        out.append("| " + " | ".join(cell(c) for c in (
            f"`{field.alias or name}`", kind_text or type_text(field.annotation), default_text(field),
            constraint_text(field.metadata), meaning)) + " |")
    rules = rules_for(model.__name__)
    if rules:
        out += ["", "Rules:", ""] + [f"* {r}" for r in rules]
    return out + [""]


def law_heading(kind: str, name: str) -> str:
    return f"`{name}` ({kind.replace('_', ' ')})"


def law_section(kind: str, name: str, cls: type, example) -> list[str]:
    heading = law_heading(kind, name)
    public = getattr(biogrowth, cls.__name__, None) is cls
    where = f"biogrowth.{cls.__name__}" if public else f"{cls.__module__}.{cls.__name__}"
    out = [f"### {heading}", "", f"`law: {name}` builds `{where}`.", ""]
    doc = markdown_doc(cls)
    if doc:
        out += [doc, ""]
    model = registry.parameter_model(kind, name)
    params = [(p, f) for p, f in model.model_fields.items() if p != "law"]
    try:                                   # the constructor's annotations, where the model has none
        hints = typing.get_type_hints(cls.__init__)
    except Exception:
        hints = {}
    if params:
        out += ["| parameter | type | default | constraint |", "|---|---|---|---|"]
        for p, f in params:
            rule = LAW_RULES.get((kind, name, p))
            parts = [constraint_text(f.metadata), law_rule_text(rule) if rule else ""]
            annotation = hints.get(p, f.annotation) if f.annotation is Any else f.annotation
            out.append("| " + " | ".join(cell(c) for c in (
                f"`{p}`", type_text(annotation), default_text(f), ", ".join(x for x in parts if x))) + " |")
        out.append("")
    else:
        out += ["No parameters.", ""]
    rules = rules_for(f"{kind}/{name}")
    if rules:
        out += [f"* {r}" for r in rules] + [""]
    if example:
        scene_name, spec = example
        out += [f"In the built-in scene `{scene_name}`:", "", "```yaml", f"{kind}: {yaml_text(spec)}", "```", ""]
    return out


INTRO = """\
# Scene file reference

<!-- GENERATED by docs/scripts/scene_reference.py from biogrowth/scene.py and the law registry.
     Do not edit by hand: run `python docs/scripts/scene_reference.py` (tests/test_docs.py checks it). -->

A **scene** is one complete, validated problem: the layers of the wall and their laws, the
loading in time, when growth starts, and how to run. It is a YAML mapping (JSON works too), read by
`biogrowth run SCENE` / `biogrowth check SCENE` ([command line](cli.md)) and by
`biogrowth.load_scene(...)` / `biogrowth.run_scene(...)` in Python, which also accept the same
structure as a `dict`.

Units everywhere: length **mm**, stress and pressure **kPa**, time **nondimensional**, angles in
**degrees**. Every mapping refuses keys it does not know (with a *did you mean* for near misses),
every number must be finite, and an error names the key path and the rule; for `mu: -1` in the
example below:

    {error}

A valid scene can still fail to *solve* — a pressure beyond the limit point of the wall raises
`NoEquilibriumError` naming the largest reachable pressure (exit code 3 on the command line).

This page is generated from the code (the pydantic models of `biogrowth/scene.py`, the law
registry and the laws' docstrings), so it says what the installed version accepts.
"""


def example_error() -> str:
    """The message biogrowth gives for ``mu: -1`` in the example scene (quoted live, never stale)."""
    data = yaml.safe_load(resources.files("biogrowth.scenes").joinpath(f"{EXAMPLE_SCENE}.yaml").read_text())
    data["layers"][0]["elastic"]["mu"] = -1.0
    try:
        scene.load_scene(data)
    except biogrowth.InvalidInputError as err:
        return str(err)
    raise AssertionError("a negative shear modulus was accepted")


def generate() -> str:
    """The Markdown of ``docs/scene-reference.md``."""
    models = models_and_paths()
    kinds = [k for k in registry.BASES if builtin_laws(k)]
    out = [INTRO.format(error=example_error())]
    out += ["## Contents", ""]
    out += [f"* [{title(m)}](#{slug(title(m))})" + (f" — `{paths[0]}`" if paths[0] else "")
            for m, paths in models]
    out += [f"* [{KIND_TITLES[k]}](#{slug(KIND_TITLES[k])}): "
            + ", ".join(f"[`{n}`](#{slug(law_heading(k, n))})" for n in builtin_laws(k))
            for k in kinds]
    out += [""]
    text = resources.files("biogrowth.scenes").joinpath(f"{EXAMPLE_SCENE}.yaml").read_text()
    out += ["## An example", "",
            f"The built-in scene `{EXAMPLE_SCENE}` (`biogrowth run {EXAMPLE_SCENE}`; list them all with "
            "`biogrowth scenes`):", "", "```yaml", text.rstrip(), "```", ""]
    for model, paths in models:
        out += model_section(model, paths)
    examples = law_examples()
    for kind in kinds:
        out += [f"## {KIND_TITLES[kind]}", "",
                f"The `{kind}` key of a layer is a mapping `{{law: NAME, parameter: value, ...}}`; the "
                f"parameters are the keyword arguments of the law's constructor. A law of your own "
                f"joins with `biogrowth.register_law(\"{kind}\", NAME, cls)` "
                f"(see [adding a law](howto-new-law.md)).", ""]
        for name, cls in builtin_laws(kind).items():
            out += law_section(kind, name, cls, examples.get((kind, name)))
    return "\n".join(out).rstrip() + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the page is out of date")
    parser.add_argument("--out", type=Path, default=OUTPUT, help=f"where to write (default: {OUTPUT})")
    args = parser.parse_args(argv)
    text = generate()
    if args.check:
        current = args.out.read_text() if args.out.exists() else ""
        if current != text:
            print(f"{args.out} is out of date: run python docs/scripts/scene_reference.py", file=sys.stderr)
            return 1
        print(f"{args.out} is up to date")
        return 0
    args.out.write_text(text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
