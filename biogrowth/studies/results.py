"""The table of a study: :class:`SweepResult`, one row per variant, and its files (CSV, JSON lines)."""
from __future__ import annotations

import csv
import difflib
import io
import json
import math
import os
import re
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError
from ..files import atomic_text

#: the file names a sweep writes into its ``out`` folder
JSONL, CSV, BASE, INDEX = "sweep.jsonl", "sweep.csv", "base_scene.json", "sweep-index.json"


class SweepResult:
    """The rows of a sweep in variant order: parameters, ``status``, ``error``, ``wall_s``, outputs.

    ``rows`` are plain dicts (missing outputs of a failed row are absent, read as None);
    ``columns`` all column names in order; ``column(name)`` one column as a list;
    ``array(name)`` as floats (NaN where missing); ``to_csv`` / ``to_jsonl`` write them.
    """

    def __init__(self, rows, parameters=(), skipped=0, keys=None):
        self.rows = list(rows)
        self.parameters = list(parameters)
        self.skipped = skipped
        self.keys = list(keys) if keys is not None else [None] * len(self.rows)

    @property
    def columns(self) -> list[str]:
        seen = dict.fromkeys(self.parameters)
        for row in self.rows:
            seen.update(dict.fromkeys(row))
        return list(seen)

    def column(self, name) -> list:
        if name not in self.parameters and not any(name in row for row in self.rows) and name not in self.columns:
            close = difflib.get_close_matches(name, self.columns, n=3, cutoff=0.5)
            raise KeyError(f"no column {name!r}" + (f"; did you mean {', '.join(close)}?" if close else ""))
        return [row.get(name) for row in self.rows]

    def array(self, name) -> np.ndarray:
        return np.array([np.nan if v is None or isinstance(v, str) else v for v in self.column(name)], dtype=float)

    @property
    def ok(self) -> list[dict]:
        return [r for r in self.rows if r.get("status") == "ok"]

    @property
    def failed(self) -> list[dict]:
        return [r for r in self.rows if r.get("status") != "ok"]

    def __len__(self):
        return len(self.rows)

    def __iter__(self):
        return iter(self.rows)

    def __getitem__(self, k):
        return self.rows[k]

    def __repr__(self):
        return (f"SweepResult({len(self.rows)} rows, {len(self.failed)} failed, parameters {self.parameters}, "
                f"{len(self.columns)} columns)")

    def headline(self) -> list[str]:
        """The outputs a reader looks at first: the last output time's thickness and ``g`` at the
        lumen, and the steady state's ``g`` there (when the sweep has them)."""
        columns = self.columns
        outputs = [c for c in columns if re.fullmatch(r"t[-+0-9.e]+\.(thickness|g_inner)", c)][-2:]
        return outputs + [c for c in ("steady.g_inner",) if c in columns]

    def _repr_html_(self, limit=20):
        from ..display import table
        from ..export import with_unit
        columns = self.columns
        shown = self.parameters + ["status"] + self.headline()
        rows = [[row.get(c, "") for c in shown] for row in self.rows[:limit]]
        more = f", first {limit} shown" if len(self.rows) > limit else ""
        return table(f"SweepResult: {len(self.rows)} variants, {len(self.failed)} failed, {len(columns)} columns{more}",
                     rows, [with_unit(c) for c in shown])

    def to_dataframe(self):
        """The rows as a pandas ``DataFrame`` in variant order; units in ``df.attrs["units"]``
        (:func:`biogrowth.export.sweep_dataframe`)."""
        from ..export import sweep_dataframe
        return sweep_dataframe(self)

    def csv_text(self) -> str:
        """The table as CSV text; output headers carry their unit (``t20.thickness [mm]``)."""
        from ..export import with_unit
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        columns = self.columns
        writer.writerow([c if c in self.parameters else with_unit(c) for c in columns])
        for row in self.rows:
            writer.writerow(["" if row.get(c) is None else _cell(row.get(c)) for c in columns])
        return buf.getvalue()

    def to_csv(self, path):
        """Write the table as CSV (floats in full precision; empty cells where a value is missing)."""
        atomic_text(Path(path), self.csv_text())

    def to_jsonl(self, path):
        """Write the rows as JSON lines ``{"key": ..., "row": {...}}`` (lossless)."""
        text = "".join(json.dumps({"key": k, "row": r}) + "\n" for k, r in zip(self.keys, self.rows))
        atomic_text(Path(path), text)

    def save(self, out: Path):
        """Write ``out/sweep.csv`` and ``out/sweep-index.json`` (the parameters and the row keys in
        variant order, which :meth:`read` restores; the rows themselves are in ``sweep.jsonl``)."""
        self.to_csv(out / CSV)
        atomic_text(out / INDEX, json.dumps({"parameters": self.parameters, "keys": self.keys}) + "\n")

    @classmethod
    def read(cls, path) -> "SweepResult":
        """The rows of a sweep's folder (or its ``sweep.jsonl``): in variant order with the
        parameters of the last sweep that finished there, then any other rows in file order."""
        path = Path(path)
        folder, path = (path, path / JSONL) if path.is_dir() else (path.parent, path)
        stored = read_jsonl(path)
        try:
            index = json.loads((folder / INDEX).read_text(encoding="utf-8"))
            keys, parameters = [str(k) for k in index["keys"]], [str(p) for p in index["parameters"]]
        except (OSError, ValueError, TypeError, KeyError):
            keys, parameters = [], []
        keys = [k for k in keys if k in stored] + [k for k in stored if k not in keys]
        return cls([stored[k] for k in keys], parameters, keys=keys)


def _cell(value):
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return value


def read_jsonl(path: Path) -> dict:
    """key -> row of every complete line; a line cut short by an interruption, or damaged (not
    UTF-8, not JSON), is ignored, so its variant runs again."""
    rows = {}
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return rows
    except OSError as err:
        raise InvalidInputError(f"{str(path)!r} cannot be read ({err.strerror}); choose another out "
                                "or resume=False") from None
    for line in data.splitlines():
        try:
            entry = json.loads(line.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError):
            continue
        if isinstance(entry, dict) and isinstance(entry.get("key"), str) and isinstance(entry.get("row"), dict):
            rows[entry["key"]] = entry["row"]
    return rows


def output_folder(out) -> Path:
    """A sweep's ``out`` folder, created if missing; :class:`InvalidInputError` if it cannot be."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"out {str(out)!r} is a file, not a folder; choose another out")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InvalidInputError(f"out {str(out)!r} cannot be created ({err.strerror}); choose another out") from None
    return out


class RowLog:
    """``sweep.jsonl`` opened for appending (``resume``) or anew: one durable line per finished row."""

    def __init__(self, path: Path, resume: bool):
        if resume and path.exists() and path.stat().st_size:
            with open(path, "rb") as fh:
                fh.seek(-1, os.SEEK_END)
                cut = fh.read(1) != b"\n"              # a line cut short by an interruption stays alone
        else:
            cut = False
        self.file = open(path, "ab" if resume else "wb")
        if cut:
            self.file.write(b"\n")

    def write(self, key, row):
        self.file.write((json.dumps({"key": key, "row": row}) + "\n").encode())
        self.file.flush()
        os.fsync(self.file.fileno())

    def close(self):
        self.file.close()


def finite(value):
    """``value``, or None for a non-finite float (a table holds no NaN)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
