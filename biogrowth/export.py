"""Data out, with units: a :class:`~biogrowth.history.History` as a pandas ``DataFrame`` or an
xarray ``Dataset``, a sweep's table as a ``DataFrame``, and the unit of every output name.

pandas and xarray are optional (``pip install "biogrowth[data]"``); without them these functions
say so in one line. Units follow INTERFACE.md (mm, kPa, nondimensional time, degrees) and come
from one table, :data:`biogrowth.history.QUANTITIES`, so a quantity added there is exported with
its unit everywhere.
"""
from __future__ import annotations

import re

import numpy as np

from .errors import InvalidInputError
from .history import QUANTITIES

#: units of outputs that are not recorded quantities (summary.json, sweep tables)
OTHER_UNITS = {"opening_angle": ("deg", "opening angle of the cut state"),
               "wall_s": ("s", "wall-clock time of the run"), "steps": ("-", "time steps taken")}
#: the summary names of fields at the faces of the wall (or of a layer)
FACES = {"_inner": 0, "_outer": -1}
#: summary prefixes of a field at the faces
SUMMARY_FIELDS = {"hoop": "sigma_tt"}


def quantity_of(name: str) -> str | None:
    """The recorded quantity behind an output name: ``g_inner`` -> ``g``, ``hoop_outer`` ->
    ``sigma_tt``, ``t20.media.thickness`` -> ``thickness``, ``thickness:media`` -> ``thickness``."""
    key = name.rsplit(".", 1)[-1].split(":", 1)[0]
    if key in QUANTITIES or key in OTHER_UNITS:
        return key
    for face in FACES:
        if key.endswith(face):
            base = key.removesuffix(face)
            base = SUMMARY_FIELDS.get(base, base)
            if base in QUANTITIES:
                return base
    return None


def unit_of(name: str) -> str | None:
    """The unit of an output name (``"kPa"``, ``"mm"``, ``"-"``), or None when it has none known."""
    if re.match(r"sens\[.*\]\.", name):
        return "-"                                   # d log(output) / d log(parameter)
    q = quantity_of(name)
    if q is None:
        return None
    return (QUANTITIES.get(q) or OTHER_UNITS[q])[0]


def description_of(name: str) -> str:
    q = quantity_of(name)
    return (QUANTITIES.get(q) or OTHER_UNITS.get(q) or ("", name))[1]


def units(names) -> dict:
    """``{name: unit}`` for the names whose unit is known."""
    return {n: u for n in names if (u := unit_of(n)) is not None}


def with_unit(name: str) -> str:
    """``name [unit]``, a column header (``name`` alone when the unit is not known)."""
    u = unit_of(name)
    return name if u is None else f"{name} [{u}]"


def summary_units(summary: dict) -> dict:
    """The ``units`` map of a ``summary.json``: every key of its outputs and steady state."""
    keys = set()
    for row in summary.get("outputs", []) + [summary.get("steady_state") or {}]:
        keys.update(k for k in row if k != "layers")
        for layer in row.get("layers", {}).values():
            keys.update(layer)
    return dict(sorted(units(keys).items()))


def _require(module: str, what: str):
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise InvalidInputError(f"{what} needs {module}, which is not installed: "
                                f'pip install "biogrowth[data]" (or pip install {module})') from None


def _layer_of(history) -> np.ndarray:
    layer = np.empty(len(history.R), dtype=object)
    for name, s in zip(history.layers, history.slices):
        layer[s] = name
    return layer


def history_dataframe(history, fields=None, form="wide"):
    """The history as a ``DataFrame``: one row per state (index ``t``) with the scalars and each
    layer's thickness; ``fields`` (names of per-node quantities, or True for all) added

    * ``form="wide"``: as columns ``<field>[<node>]``, one per node (``R`` in ``df.attrs["R"]``);
    * ``form="long"``: instead one row per state and node, with ``step``, ``t``, ``R``, ``layer``
      and a column per field (the scalars are left out: they are the wide frame's).

    ``df.attrs["units"]`` holds the unit of every column.
    """
    pd = _require("pandas", "History.to_dataframe")
    names = _field_names(history, fields)
    if form == "long":
        n_states, n_nodes = len(history), len(history.R)
        data = {"step": np.repeat(np.arange(n_states), n_nodes), "t": np.repeat(history.t, n_nodes),
                "R": np.tile(history.R, n_states), "layer": np.tile(_layer_of(history), n_states)}
        data.update({f: history[f].reshape(-1) for f in names})
        df = pd.DataFrame(data)
        df.attrs["units"] = units(["t", "R"] + names) | {"R": "mm"}
        return df
    if form != "wide":
        raise InvalidInputError(f"form must be 'wide' or 'long'; got {form!r}")
    scalars = [k for k in history.names() if np.ndim(history[k]) == 1 and k != "t"]
    data = {k: history[k] for k in scalars}
    for f in names:
        data.update({f"{f}[{j}]": history[f][:, j] for j in range(len(history.R))})
    df = pd.DataFrame(data, index=pd.Index(history.t, name="t"))
    df.attrs["units"] = units(["t"] + scalars) | {c: unit_of(c.split("[")[0]) for c in df.columns if "[" in c}
    df.attrs["R"] = history.R.tolist()
    return df


def _field_names(history, fields):
    known = [k for k in QUANTITIES if k in history.names() and np.ndim(history[k]) == 2]
    if fields is None or fields is False:
        return []
    if fields is True:
        return known
    fields = [fields] if isinstance(fields, str) else list(fields)
    unknown = [f for f in fields if f not in known]
    if unknown:
        raise InvalidInputError(f"fields {unknown} are not per-node quantities of this history; known: "
                                f"{', '.join(known)}")
    return fields


def history_dataset(history):
    """The history as an xarray ``Dataset``: scalars over ``t``, fields over ``t`` x ``R`` (with the
    ``layer`` of each node as a coordinate), each variable with ``units`` and ``description``
    attributes; the run's settings (``history.meta``) as the dataset's attributes."""
    xr = _require("xarray", "History.to_xarray")
    coords = {"t": ("t", history.t, {"units": "-", "description": "time"}),
              "R": ("R", history.R, {"units": "mm", "description": "referential radius of the node"}),
              "layer": ("R", _layer_of(history).astype(str), {"description": "the layer of the node"})}
    variables = {}
    for name in history.names():
        if name == "t":
            continue
        values = history[name]
        dims = ("t",) if np.ndim(values) == 1 else ("t", "R")
        variables[name] = (dims, np.asarray(values), {"units": unit_of(name) or "", "description": description_of(name)})
    attrs = {k: (v if isinstance(v, (str, int, float)) else str(v)) for k, v in history.meta.items()}
    return xr.Dataset(variables, coords=coords, attrs=attrs)


def sweep_dataframe(result):
    """A sweep's rows as a ``DataFrame`` in variant order (index ``variant``): the parameters first,
    then ``status``, ``error`` and the outputs; ``df.attrs["units"]`` and ``df.attrs["parameters"]``."""
    pd = _require("pandas", "SweepResult.to_dataframe")
    columns = result.columns
    df = pd.DataFrame([[row.get(c) for c in columns] for row in result.rows], columns=columns,
                      index=pd.RangeIndex(len(result.rows), name="variant"))
    df.attrs["units"] = units(c for c in columns if c not in result.parameters)
    df.attrs["parameters"] = list(result.parameters)
    return df
