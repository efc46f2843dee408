"""Law names in scene files (``law: hgo``) resolve here; a user's own law joins the same way.

A law is registered with its class; its scene parameters are the keyword arguments of the
constructor (types from the annotations, defaults from the signature), so a new law needs no
schema of its own::

    biogrowth.register_law("elastic", "mooney-rivlin", MooneyRivlin)

An installed package registers its laws without any code being run by the user, through the
entry-point group ``biogrowth.laws`` (:data:`ENTRY_POINTS`) in its ``pyproject.toml``::

    [project.entry-points."biogrowth.laws"]
    mooney-rivlin = "my_laws:MooneyRivlin"

Physical rules (``mu > 0``, angles within [-90, 90], ...) are checked by the constructors, so a
law built in Python and one read from a file obey the same rules.
"""
from __future__ import annotations

import difflib
import inspect
import typing
from typing import Any

from pydantic import BeforeValidator, ConfigDict, StrictBool, StrictStr, ValidationError, create_model

from .constitutive import (HGO, DissipationPotential, ElasticEnergy, GrowthEnergy, NeoHookean,
                           QuadraticDissipation, QuadraticGrowthEnergy)
from .errors import InvalidInputError, check_integer, check_number, key_path, one_line, short_repr

BASES = {"elastic": ElasticEnergy, "growth_energy": GrowthEnergy, "dissipation": DissipationPotential}
_LAWS: dict[str, dict[str, type]] = {kind: {} for kind in BASES}
_MODELS: dict[tuple[str, str], type] = {}


def register_law(kind: str, name: str, cls: type) -> type:
    """Make ``law: name`` in the ``kind`` section of a layer build ``cls(**parameters)``."""
    if kind not in BASES:
        raise InvalidInputError(f"kind must be one of {sorted(BASES)}; got {kind!r}")
    if not (isinstance(cls, type) and issubclass(cls, BASES[kind])):
        raise InvalidInputError(f"a {kind} law must subclass {BASES[kind].__name__}; got {cls!r}")
    if not cls.law:
        cls.law = name                 # the name written back by law_to_scene
    elif cls.law != name:
        raise InvalidInputError(f"{cls.__name__} declares law = {cls.law!r} but is registered as {name!r}: "
                                f"use the same name, so that scenes written from it load again")
    _LAWS[kind][name] = cls
    _MODELS.pop((kind, name), None)
    return cls


def laws(kind: str) -> dict[str, type]:
    """Registered laws of one kind, by name (installed packages' laws too, :func:`load_entry_points`)."""
    load_entry_points()
    return dict(_LAWS[kind])


#: the entry-point group through which an installed package adds laws, one entry per law:
#: ``law-name = "package.module:LawClass"`` (its base class says its kind); see docs/howto-new-law.md
ENTRY_POINTS = "biogrowth.laws"
#: law name -> why an installed package's law could not be registered (said when a scene uses it)
_BROKEN: dict[str, str] = {}
_LOADED = []


def load_entry_points():
    """Register, once, the laws that installed packages declare in :data:`ENTRY_POINTS`, so that a
    user's law works in scene files and on the command line without a launcher script. A law
    registered in code under the same name wins; a declaration that fails to load is reported
    only by a scene that names it."""
    if _LOADED:
        return
    _LOADED.append(True)
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINTS):
        where = f"{ep.value!r} (entry point {ep.name!r} of package {getattr(ep.dist, 'name', '?')!r})"
        try:
            cls = ep.load()
        except Exception as err:                    # a broken plugin must not break other scenes
            _BROKEN[ep.name] = f"{where} cannot be imported: {type(err).__name__}: {one_line(err)}"
            continue
        kind = next((k for k, base in BASES.items() if isinstance(cls, type) and issubclass(cls, base)), None)
        if kind is None:
            _BROKEN[ep.name] = (f"{where} is not a law class (a subclass of ElasticEnergy, GrowthEnergy or "
                                f"DissipationPotential)")
        elif ep.name not in _LAWS[kind]:
            try:
                register_law(kind, ep.name, cls)
            except InvalidInputError as err:
                _BROKEN[ep.name] = f"{where}: {err}"


def suggest(word: str, choices) -> str:
    """``"; did you mean 'x'?"`` for a near miss, else ``""``."""
    close = difflib.get_close_matches(str(word), list(choices), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def _number(v):
    return check_number(v, "value")


def _integer(v):
    return check_integer(v, "value")


#: constructor annotations read strictly from files: numbers are finite numbers (not bools, not
#: strings), flags are true/false; anything richer (tuples, schedules, unions) reaches the
#: constructor as written, and the constructor checks it (the same rules as in Python)
_STRICT = {float: typing.Annotated[float, BeforeValidator(_number)],
           int: typing.Annotated[int, BeforeValidator(_integer)],
           bool: StrictBool, str: StrictStr}


def pydantic_errors(err) -> list[tuple[dict, str]]:
    """Every pydantic error to report, in order, each with a near-name hint.

    A misspelt required key gives two errors, "Field required" for the right name and "Extra
    inputs" for the typo; the typo is the one to name (with the right name as the hint), once.
    """
    errors = err.errors()
    partner = {}
    for i, e in enumerate(errors):
        if e["type"] == "missing":
            parent, name = tuple(e["loc"][:-1]), str(e["loc"][-1])
            typo = next((j for j, x in enumerate(errors) if x["type"] == "extra_forbidden" and j not in partner.values()
                         and tuple(x["loc"][:-1]) == parent and suggest(x["loc"][-1], [name])), None)
            if typo is not None:
                partner[i] = typo
    out = []
    for i, e in enumerate(errors):
        if i in partner:
            name = str(e["loc"][-1])
            out.append((errors[partner[i]], f"; did you mean {name!r}? ({name!r} is required)"))
        elif i not in partner.values():
            out.append((e, ""))
    return out


def problems(messages: list[str], prefix: str = "", key=None) -> InvalidInputError:
    """One :class:`InvalidInputError` for every problem found (``err.problems`` lists them): the
    message is the problem itself, or ``N problems: (1) ...; (2) ...`` -- all at once, so that a
    file is fixed in one go, not one error a run."""
    text = messages[0] if len(messages) == 1 else f"{len(messages)} problems: " + "; ".join(
        f"({k}) {m}" for k, m in enumerate(messages, 1))
    err = InvalidInputError(prefix + text, key=key if len(messages) == 1 else None)
    err.problems = list(messages)
    return err


def problems_of(err: InvalidInputError) -> list[str]:
    """The problems an error reports (one, or those :func:`problems` collected)."""
    return list(getattr(err, "problems", None) or [str(err)])


def parameter_model(kind: str, name: str):
    """The pydantic model of a law's scene parameters, built from its constructor signature."""
    key = (kind, name)
    if key not in _MODELS:
        cls = _LAWS[kind][name]
        fields = {"law": (str, name)}
        try:
            hints = typing.get_type_hints(cls.__init__)
        except Exception:                           # unresolvable annotations: accept any value
            hints = {}
        for p in list(inspect.signature(cls.__init__).parameters.values())[1:]:
            if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                continue
            annotation = _STRICT.get(hints.get(p.name, Any), Any)
            default = p.default if p.default is not inspect.Parameter.empty else ...
            fields[p.name] = (annotation, default)
        _MODELS[key] = create_model(f"{cls.__name__}Parameters",
                                    __config__=ConfigDict(extra="forbid", allow_inf_nan=False), **fields)
    return _MODELS[key]


def build_law(kind: str, spec: dict, where: str):
    """Build a law from its scene mapping; errors name ``where`` (the key path) and the rule."""
    if not isinstance(spec, dict):
        raise InvalidInputError(f"{where} must be a mapping with a 'law' key; got {short_repr(spec)}")
    name = spec.get("law")
    load_entry_points()
    known = sorted(_LAWS[kind])
    if isinstance(name, str) and name not in _LAWS[kind] and name in _BROKEN:
        raise InvalidInputError(f"{where}.law: {name!r} is declared by an installed package, but {_BROKEN[name]}")
    if not isinstance(name, str) or name not in _LAWS[kind]:
        what = "missing" if name is None else f"unknown {kind} law {short_repr(name)}"
        raise InvalidInputError(f"{where}.law: {what}{suggest(name, known) if isinstance(name, str) else ''} "
                                f"(known: {', '.join(known)})")
    model = parameter_model(kind, name)
    try:
        params = model.model_validate(spec)
    except ValidationError as err:
        found = []
        for e, hint in pydantic_errors(err):
            key = key_path(e["loc"])
            if not hint and e["type"] == "extra_forbidden":
                hint = suggest(e["loc"][-1], model.model_fields)
            cause = (e.get("ctx") or {}).get("error")
            if isinstance(cause, InvalidInputError):      # "value must be ..." from a strict number
                found.append((f"{where}.{key} {str(cause).replace('value ', '', 1)}", key))
                continue
            got = "" if e["type"] in ("missing", "extra_forbidden") else f"; got {short_repr(e.get('input'))}"
            found.append((f"{where}.{key}: {one_line(e['msg'])}{got}{hint}", key))
        raise problems([m for m, _ in found], key=found[0][1]) from None
    kwargs = {k: v for k, v in params.model_dump().items() if k != "law"}
    try:
        return _LAWS[kind][name](**kwargs)
    except InvalidInputError as err:
        text = str(err)
        if err.key and text.startswith(str(err.key)):
            raise InvalidInputError(f"{where}.{text}", key=err.key) from None
        at = f"{where}.{err.key}" if err.key else where
        raise InvalidInputError(f"{at}: {text}", key=err.key) from None
    except (TypeError, ValueError, ArithmeticError) as err:
        raise InvalidInputError(f"{where}: {name} law refused its parameters: {one_line(err)}") from None


def law_to_scene(law) -> dict:
    """The scene mapping of a law object (inverse of :func:`build_law`).

    Only registered laws have a file form; a sum of laws or a ``Monoclinic`` built from a Python
    function is refused with what to do instead.
    """
    kind = next((k for k, base in BASES.items() if isinstance(law, base)), None)
    if kind is None or _LAWS[kind].get(law.law) is not type(law):
        raise InvalidInputError(
            f"{type(law).__name__} has no scene-file form: only registered laws can be written to a "
            f"scene (register a subclass with biogrowth.register_law(kind, name, cls); a sum of laws "
            f"or a Monoclinic law built from a Python function exists in Python only)")
    return {"law": law.law, **law.parameters()}


register_law("elastic", "hgo", HGO)
register_law("elastic", "neo-hookean", NeoHookean)
register_law("growth_energy", "quadratic", QuadraticGrowthEnergy)
register_law("dissipation", "quadratic", QuadraticDissipation)
