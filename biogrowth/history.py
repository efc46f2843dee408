"""The typed record of a run: every accepted state, arrays by name, save/load losslessly."""
from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field

import numpy as np

from .errors import InvalidInputError, InvalidKeyError, check_integer, check_number, one_line, short_repr

#: name -> (unit, description) of every recorded quantity
QUANTITIES = {
    "t": ("-", "time"),
    "p_i": ("kPa", "internal pressure"),
    "r_i": ("mm", "deformed inner radius"),
    "r_o": ("mm", "deformed outer radius"),
    "lam": ("-", "axial stretch"),
    "N": ("kPa mm^2", "wall axial force"),
    "thickness": ("mm", "wall thickness r_o - r_i"),
    "energy": ("kPa mm^2", "stored energy per unit reference length"),
    "external_work": ("kPa mm^2", "work of pressure and axial force since t = 0"),
    "dissipation": ("kPa mm^2", "energy dissipated since onset"),
    "configurational_work": ("kPa mm^2", "work of B_g = -M_h since onset"),
    "mass_supply_energy": ("kPa mm^2", "energy brought by supplied mass since onset"),
    "g": ("-", "growth factor at the nodes"),
    "gdot": ("1/time", "growth rate at the nodes"),
    "r": ("mm", "deformed radius at the nodes"),
    "sigma_rr": ("kPa", "radial Cauchy stress"),
    "sigma_tt": ("kPa", "hoop Cauchy stress"),
    "sigma_zz": ("kPa", "axial Cauchy stress"),
    "sigma_tz": ("kPa", "shear Cauchy stress"),
    "p": ("kPa", "Lagrange multiplier of incompressibility"),
    "M": ("kPa", "growth driving force"),
    # anisotropic growth F_g = diag(g_r, g_t, g_z) (MODEL.md §11); "g" is then J_g^(1/3)
    **{f"g_{a}": ("-", f"growth factor g_{a} at the nodes") for a in "rtz"},
    **{f"gdot_{a}": ("1/time", f"growth rate of g_{a} at the nodes") for a in "rtz"},
    **{f"M_{a}": ("kPa", f"growth driving force of g_{a}, sigma_{a}{a} / g_{a}") for a in "rtz"},
}
SCALARS = [k for k in QUANTITIES if k in ("t", "p_i", "r_i", "r_o", "lam", "N", "thickness", "energy",
                                             "external_work", "dissipation", "configurational_work",
                                             "mass_supply_energy")]
#: the fields of a run with isotropic growth (Part I)
FIELDS = ["g", "gdot", "r", "sigma_rr", "sigma_tt", "sigma_zz", "sigma_tz", "p", "M"]
#: a field and its rate, for dense output
RATES = {"g": "gdot", **{f"g_{a}": f"gdot_{a}" for a in "rtz"}}


def growth_fields(kinematics) -> list[str]:
    """The fields a run records under ``kinematics``: Part I's, or with anisotropic growth (MODEL.md §11)
    ``g`` = ``J_g^(1/3)`` and its rate, ``g_a``, their rates and ``M_a`` per direction instead of ``M``."""
    if kinematics.isotropic:
        return list(FIELDS)
    return ([k for k in FIELDS if k != "M"] + [f"g_{a}" for a in "rtz"] + [f"gdot_{a}" for a in "rtz"]
            + [f"M_{a}" for a in "rtz"])


def growth_unknowns(values, kinematics) -> np.ndarray:
    """The growth unknowns ``(m, N)`` of a recorded state's ``values`` under ``kinematics`` (the inverse of
    what :func:`growth_fields` records: ``g``, or the growing directions' ``g_a``)."""
    if kinematics.isotropic:
        return np.asarray(values["g"], dtype=float)[None]
    return np.stack([np.asarray(values[f"g_{a}"], dtype=float) for a in kinematics.components])


def lagrange(nodes, x):
    """Values at ``x`` of the Lagrange basis on ``nodes``: shape ``(len(x), len(nodes))``."""
    nodes, x = np.asarray(nodes, dtype=float), np.atleast_1d(np.asarray(x, dtype=float))
    diff = x[:, None] - nodes[None, :]
    out = np.ones((len(x), len(nodes)))
    for j in range(len(nodes)):
        others = np.delete(np.arange(len(nodes)), j)
        out[:, j] = np.prod(diff[:, others] / (nodes[j] - nodes[others]), axis=1)
    return out


@dataclass(frozen=True)
class State:
    """One accepted state. Field arrays are per node (``R``), scalars are per unit length.

    ``model`` is the :class:`~biogrowth.mechanics.Model` whose nodes the fields live on and
    ``variant`` the state's variant in it (what :func:`biogrowth.opening_angle` needs; None for a
    state loaded from a file).
    """

    values: dict
    layer_thickness: dict
    model: object = field(default=None, repr=False, compare=False)
    variant: int = field(default=0, repr=False, compare=False)

    def __getitem__(self, name):
        return self.values[name]

    @property
    def t(self) -> float:
        return self.values["t"]

    def __repr__(self):
        from .display import inline, key_numbers
        return f"State({inline(key_numbers(self))}; {np.size(self.values['g'])} nodes)"


class History:
    """Accepted states in time order; ``history["g"]`` is a read-only ``(steps, nodes)`` array.

    ``R`` are the referential node radii, ``layers`` the layer names with their node slices.
    Segments (``segment`` per state) separate intervals between integrator restarts; dense
    output interpolates within a segment only, never across a kink. A collocation integrator
    records every stage of a step under one ``step`` number; dense output within such a step is
    its collocation polynomial (the polynomial through the step's start and its stages).
    """

    def __init__(self, R, layers, slices, meta=None, model=None, variant=0, fields=None):
        self.model, self.variant = model, int(variant)      # as for State (None once loaded from a file)
        self.R = np.asarray(R, dtype=float)
        #: the recorded quantities, scalars first (:data:`SCALARS`, then the fields of the run's growth kinematics)
        self.quantities = SCALARS + list(FIELDS if fields is None else fields)
        self.R.setflags(write=False)
        self.layers = list(layers)
        self.slices = [slice(int(s.start), int(s.stop)) for s in slices]
        self.meta = dict(meta or {})
        # one entry per state: appending is a single list operation, so the record stays consistent
        # even when it is read (and saved) from a signal handler in the middle of a run
        self._entries: list[tuple[State, int, int]] = []
        self._cache = {}

    # ---------------------------------------------------------------- building
    #: states of one segment closer than this (relative to max(1, |t|)) are merged: an integrator's
    #: last step to its bound can be ~1e-15 long, which would make interpolation ill-conditioned
    MERGE_TOL = 1e-9

    def append(self, state: State, segment: int, step: int = -1):
        """Append ``state``; ``step >= 0`` marks it a stage of that collocation step."""
        entry = (state, int(segment), int(step))
        last = self._entries[-1] if self._entries else None
        if (last is not None and last[1] == entry[1] and step < 0
                and 0.0 <= state.t - last[0].t <= self.MERGE_TOL * max(1.0, abs(state.t))):
            self._entries[-1] = entry
        else:
            self._entries.append(entry)

    # ---------------------------------------------------------------- reading
    def __len__(self):
        return len(self._entries)

    def __getitem__(self, name) -> np.ndarray:
        entries = list(self._entries)               # a consistent snapshot
        if not isinstance(name, str):
            raise InvalidKeyError(f"no quantity {short_repr(name)}: quantities are named by strings, such as 'g'")
        key = (name, len(entries), entries[-1][0].t if entries else None)
        if key not in self._cache:
            if name in self.quantities:
                a = np.array([e[0].values[name] for e in entries], dtype=float)
            elif name.startswith("thickness:") and name[10:] in self.layers:
                a = np.array([e[0].layer_thickness[name[10:]] for e in entries], dtype=float)
            elif name == "segment":
                a = np.array([e[1] for e in entries], dtype=int)
            elif name == "step":
                a = np.array([e[2] for e in entries], dtype=int)
            elif name == "opening_angle":            # on request: the cut state of every state (MODEL.md §12)
                from .residual import opening_angle
                a = np.array(opening_angle(self), dtype=float)
            else:
                raise InvalidKeyError(f"no quantity {short_repr(name)}; known: {sorted(self.quantities)}, "
                               f"{['thickness:' + n for n in self.layers]} and 'opening_angle' (computed on request)")
            a.setflags(write=False)
            self._cache = {k: v for k, v in self._cache.items() if k[1:] == key[1:]}
            self._cache[key] = a
        return self._cache[key]

    @property
    def t(self):
        return self["t"]

    def names(self):
        return list(self.quantities) + ["thickness:" + n for n in self.layers]

    def state(self, k) -> State:
        """The ``k``-th state (negative from the end, as for a list)."""
        k = check_integer(k, "k", lo=-len(self), hi=len(self) - 1)
        return self._entries[k][0]

    def at(self, t, name):
        """``name`` at time ``t`` by interpolation within the segment containing ``t``.

        Within a collocation step: the polynomial through the step's start and its stages. Else
        ``g`` (and ``g_a``) uses the recorded ``gdot`` (cubic Hermite); other quantities, and ``g`` next to a
        restart (where ``gdot`` may jump), a cubic through neighbouring states of the same
        segment. Scalars come back as floats, fields as arrays.
        """
        values = self[name]                         # an unknown name first
        times, seg = self.t, self["segment"]
        t = check_number(t, "t")
        if not times[0] <= t <= times[-1]:
            raise InvalidInputError(f"t = {t:g} is outside the recorded interval [{times[0]:g}, {times[-1]:g}]",
                                    key="t")
        exact = np.flatnonzero(times == t)
        if exact.size:
            value = self[name][exact[-1]]
            return float(value) if np.ndim(value) == 0 else np.array(value)
        k = int(np.searchsorted(times, t) - 1)
        steps = self["step"]
        if steps[k + 1] >= 0:
            idx = np.flatnonzero(steps == steps[k + 1])
            # the step starts at the state before its stages; in the first step of a segment that
            # state ends the previous one, and only g (the state itself) is continuous there
            if name in RATES or seg[idx[0] - 1] == seg[idx[0]] or len(idx) == 1:
                idx = np.concatenate([[idx[0] - 1], idx])
            # a state a rounding error after another (an output time next to a stage) adds no information
            # to the polynomial, only ill-conditioning: interpolate through the first of them
            idx = idx[np.concatenate([[True], np.diff(times[idx]) > self.MERGE_TOL * max(1.0, abs(t))])]
            out = lagrange(times[idx], [t])[0] @ values[idx].reshape(len(idx), -1)
            return float(out[0]) if values.ndim == 1 else out.reshape(values.shape[1:])
        # the state at a restart ends one segment and starts the next: rates may jump there
        boundary = seg[k] != seg[k + 1]
        if name in RATES and not boundary:
            h = times[k + 1] - times[k]
            x = (t - times[k]) / h
            rate = self[RATES[name]]
            g0, g1, d0, d1 = values[k], values[k + 1], rate[k] * h, rate[k + 1] * h
            return ((2 * x ** 3 - 3 * x ** 2 + 1) * g0 + (x ** 3 - 2 * x ** 2 + x) * d0
                    + (-2 * x ** 3 + 3 * x ** 2) * g1 + (x ** 3 - x ** 2) * d1)
        same = seg[k + 1]
        idx = [j for j in range(k - 1, k + 4) if 0 <= j < len(times) and
               (j == k or (seg[j] == same and (j > k or not boundary)))][:4]
        out = lagrange(times[idx], [t])[0] @ values[idx].reshape(len(idx), -1)
        return float(out[0]) if values.ndim == 1 else out.reshape(values.shape[1:])

    # ---------------------------------------------------------------- looking at it
    def __repr__(self):
        if not self._entries:
            return f"History(no states; layers {self.layers})"
        from .display import inline, key_numbers
        t = self.t
        return (f"History({len(self)} states, t from {t[0]:g} to {t[-1]:g}, {self.meta.get('steps', '?')} steps, "
                f"{len(self.layers)} layer(s) {', '.join(self.layers)} on {len(self.R)} nodes; last: "
                f"{inline(key_numbers(self.state(len(self) - 1)))})")

    def _repr_html_(self):
        from .display import key_numbers, quantity_rows, table
        if not self._entries:
            return table("History: no states yet", [])
        meta = [["states", len(self), ""], ["time", f"{self.t[0]:g} to {self.t[-1]:g}", "-"]]
        meta += [[k, self.meta[k], ""] for k in ("method", "rtol", "nodes_per_layer", "steps") if k in self.meta]
        meta += [["layers", ", ".join(f"{n} (R {self.R[s.start]:.4g} to {self.R[s.stop - 1]:.4g} mm)"
                                      for n, s in zip(self.layers, self.slices)), ""]]
        last = quantity_rows(key_numbers(self.state(len(self) - 1)))
        return (table("History", meta, ["", "value", "unit"])
                + table("last state", last, ["quantity", "value", "unit"]))

    def plot(self, *names, ax=None, fig=None, times=None):
        """Plot the run and return the :class:`~matplotlib.figure.Figure` (the backend is untouched).

        No names: the overview (:func:`biogrowth.plotting.plot_history`) on ``fig``. A per-node
        quantity (``"sigma_tt"``, ``"g"``): its profiles through the wall at ``times`` (default the
        output times) on ``ax``. Otherwise the named scalars (``"thickness"``, ``"r_i"``) or faces of
        a field (``"g_inner"``, ``"sigma_tt_outer"``) against time on ``ax``.
        """
        from . import plotting
        if not names:
            return plotting.plot_history(self, fig=fig)
        if len(names) == 1 and names[0] in QUANTITIES and np.ndim(self[names[0]]) == 2:
            return plotting.plot_profiles(self, names[0], times=times, ax=ax)
        return plotting.plot_time(self, names, ax=ax)

    def to_dataframe(self, fields=None, form="wide"):
        """A pandas ``DataFrame`` (:func:`biogrowth.export.history_dataframe`): scalars over time,
        ``fields`` by node (``form="wide"``) or in long form; units in ``df.attrs["units"]``."""
        from .export import history_dataframe
        return history_dataframe(self, fields, form)

    def to_xarray(self):
        """An xarray ``Dataset`` (:func:`biogrowth.export.history_dataset`): fields over time x radius,
        units and descriptions as attributes."""
        from .export import history_dataset
        return history_dataset(self)

    # ---------------------------------------------------------------- files
    def save(self, path):
        """Write a lossless ``.npz`` (arrays plus JSON metadata)."""
        arrays = {k: self[k] for k in self.quantities}
        arrays.update({"thickness:" + n: self["thickness:" + n] for n in self.layers})
        arrays["segment"] = self["segment"]
        arrays["step"] = self["step"]
        arrays["R"] = self.R
        header = {"layers": self.layers, "slices": [[s.start, s.stop] for s in self.slices],
                  "meta": self.meta, "fields": [k for k in self.quantities if k not in SCALARS]}
        arrays["header"] = np.array(json.dumps(header))
        with open(path, "wb") as fh:
            np.savez(fh, **arrays)

    @classmethod
    def load(cls, path) -> History:
        """The history saved by :meth:`save` (never unpickled: ``allow_pickle=False``).

        Anything else -- a missing or unreadable file, not an ``.npz``, one without the names and
        the shapes :meth:`save` writes -- is an :class:`InvalidInputError` naming the file and why."""
        try:
            return cls._load(path)
        except (OSError, EOFError, ValueError, KeyError, TypeError, IndexError, zipfile.BadZipFile) as err:
            why = getattr(err, "strerror", None) or one_line(err) or type(err).__name__
            raise InvalidInputError(f"{str(path)!r} is not a biogrowth history file ({short_repr(why, 160)}; "
                                    "History.save writes them, never unpickled)", key="path") from None

    @classmethod
    def _load(cls, path) -> History:
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(str(data["header"]))
            layers, slices, meta = header["layers"], header["slices"], header["meta"]
            if not (isinstance(layers, list) and isinstance(meta, dict) and len(slices) == len(layers)):
                raise ValueError("its header does not describe the layers")
            fields = header.get("fields")
            if fields is not None and not (isinstance(fields, list) and set(fields) <= set(QUANTITIES)):
                raise ValueError("its header names fields that are not recorded quantities")
            h = cls(data["R"], layers, [slice(int(a), int(b)) for a, b in slices], meta, fields=fields)
            columns = {k: np.array(data[k]) for k in h.quantities}
            thick = {n: np.array(data["thickness:" + n]) for n in h.layers}
            segments = np.array(data["segment"])
            steps = np.array(data["step"]) if "step" in data else np.full(len(segments), -1)
            count, N = len(segments), len(h.R)
            shapes = {k: ((count,) if k in SCALARS else (count, N)) for k in QUANTITIES}
            arrays = {**columns, **{f"thickness:{k}": a for k, a in thick.items()}, "step": steps}
            bad = [k for k, a in arrays.items() if a.shape != shapes.get(k, (count,))]
            if bad:
                raise ValueError(f"{bad[0]} has shape {arrays[bad[0]].shape}, not {shapes.get(bad[0], (count,))}")
            h._entries = [(State({k: (float(columns[k][i]) if columns[k].ndim == 1 else columns[k][i])
                                  for k in h.quantities}, {n: float(thick[n][i]) for n in h.layers}),
                           int(seg), int(step)) for i, (seg, step) in enumerate(zip(segments, steps))]
        return h

    def to_csv(self, path):
        """One row per state: the scalars, per-layer thickness, and ``g``, ``sigma_tt`` at the ends;
        each header ``name [unit]``."""
        cols = SCALARS + ["thickness:" + n for n in self.layers]
        ends = ["g"] + [f"g_{a}" for a in "rtz" if f"g_{a}" in self.quantities]
        header = cols + [f"{k}_{side}" for k in ends for side in ("inner", "outer")] + ["hoop_inner", "hoop_outer"]
        data = np.column_stack([self[c] for c in cols] + [self[k][:, j] for k in ends for j in (0, -1)] + [
            self["sigma_tt"][:, 0], self["sigma_tt"][:, -1]])
        from .export import with_unit
        np.savetxt(path, data, delimiter=",", header=",".join(with_unit(c) for c in header), comments="",
                   fmt="%.17g")
