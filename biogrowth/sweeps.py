"""Parameter sweeps: one scene run over a grid or a list of samples, on any executor.

``sweep(base_scene, grid_or_samples)`` builds one scene per variant (the base scene with some
values replaced), runs each like ``biogrowth run`` (:func:`biogrowth.scene.execute`) on a
``concurrent.futures.Executor`` -- a process pool by default, a thread pool, a Dask
``distributed`` client, or in the calling process -- and returns a :class:`SweepResult`: one
row per variant, in variant order, with the parameters, ``status`` (``ok`` / ``failed``),
``error``, ``wall_s`` and the summary outputs flattened (``t20.thickness``, ``steady.g_inner``).

Parameters are named by

* a dotted path into the scene mapping, indexing dicts and lists: ``layers.0.elastic.k2``,
  ``run.end_time``, ``growth.onset_time``;
* a short name, applied to every layer that has it: ``k2``, ``kappa_g``, ``K``, ``mu``, ``k1``,
  ``kappa_hat``, ``omega1``; or else a key of the ``run`` or ``growth`` section (``rtol``,
  ``nodes_per_layer``, ``end_time``, ``onset_time``);
* a derived parameter (:data:`DERIVED`): ``fiber_angle`` (fibre families at +-angle, every HGO
  layer, or ``layers.N.fiber_angle`` for one) and ``dp0_fraction`` (the paper's pressure
  ``[[0, 0], [t_h, p0], [t_on, (1 + f) p0], [t_end, (1 + f) p0]]``, ``p0`` the base pressure at
  the homeostatic time ``t_h``, ``t_on`` the onset, ``t_end`` the variant's end time).

Plain paths are applied first (in the order given), then the derived parameters.

A variant that fails (no equilibrium, an invalid value) is a row with status ``failed`` and its
error; the sweep goes on. With ``out`` given, each finished row is appended at once to
``out/sweep.jsonl`` (keyed by a hash of the variant's resolved scene and the sweep's options),
and a sweep started again with ``resume=True`` skips every variant found there; ``out/sweep.csv``
is written when the sweep ends. Identical variants run once.

Variants are handed to the executor in tasks of up to ``batch_size`` (in variant order, the same
tasks on every executor); inside a task the variants of one shape run as one batch -- one
vectorised :class:`~biogrowth.simulation.Simulation` over all of them (:func:`run_batch`), not a
Python loop. A batch takes common steps, so a row agrees with the variant's own run to the
integration tolerance (not to rounding); ``batch_size=1`` runs each variant alone.
"""
from __future__ import annotations

import contextlib
import copy
import csv
import ctypes
import difflib
import hashlib
import io
import itertools
import json
import math
import os
import re
import sys
import time
from concurrent.futures import (FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, ThreadPoolExecutor,
                                wait)
from pathlib import Path

import numpy as np

from .errors import BiogrowthError, InvalidInputError, one_line, short_repr
from .files import atomic_text
from .mechanics import layer_shape
from .simulation import Simulation

#: the file names written into ``out``
JSONL, CSV, BASE = "sweep.jsonl", "sweep.csv", "base_scene.json"
#: sections of a layer searched for a short parameter name, in order
LAYER_SECTIONS = ("elastic", "growth_energy", "dissipation", "eigenstrain")
#: top-level sections searched for a short name that no layer has
TOP_SECTIONS = ("run", "growth")
#: the most variants one task runs together by default (:func:`run_batch`)
BATCH_SIZE = 100
#: by default a sweep is cut into at least this many tasks (when it has as many variants), for the workers
MIN_TASKS = 8
#: outputs whose sensitivities ``sweep(..., sensitivities=True)`` reports (suffixes of the columns)
SENSITIVITY_OUTPUTS = ("thickness", "g_inner", "g_outer", "r_i")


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


#: derived parameters: name -> ``f(scene_dict, value, layers)``, applied after the plain paths, in
#: this order; ``layers`` is None (every layer) or the layer indices of a ``layers.N.name`` path
DERIVED = {"fiber_angle": _set_fiber_angle, "dp0_fraction": _set_dp0_fraction}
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
    from .scene import load_scene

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


class _Param:
    """A parameter name resolved against the base scene: concrete paths, or a derived setter."""

    def __init__(self, name, paths=(), derived=None, layers=None):
        self.name, self.paths, self.derived, self.layers = name, tuple(paths), derived, layers


def resolve_parameter(scene: dict, name: str) -> _Param:
    """Resolve ``name`` (path, short name or derived) against the complete scene mapping ``scene``."""
    if name in DERIVED:
        return _Param(name, derived=name)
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
        return _Param(name, paths=paths)
    if parts[-1] in LAYER_DERIVED and len(parts) == 3 and parts[0] == "layers":
        _walk(scene, parts[:2], name)
        return _Param(name, derived=parts[-1], layers=(parts[1],))
    _walk(scene, parts, name)
    return _Param(name, paths=[tuple(parts)])


def _plain(value):
    """numpy scalars and tuples as plain JSON values."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


def _apply(scene: dict, resolved: list[_Param], values: dict) -> dict:
    out = copy.deepcopy(scene)
    for p in resolved:
        if p.derived is None:
            for path in p.paths:
                holder = _walk(out, list(path), p.name)
                value = _plain(values[p.name])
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
                setter(out, _plain(values[p.name]), p.layers)
    return out


def apply_parameters(scene, values: dict) -> dict:
    """The scene mapping of ``scene`` with ``values`` (name -> value) set; the base is not changed."""
    base = scene if isinstance(scene, dict) and _is_complete(scene) else base_dict(scene)
    return _apply(base, [resolve_parameter(base, n) for n in values], values)


def _is_complete(scene: dict) -> bool:
    return all(k in scene for k in ("name", "layers", "loading", "growth", "run"))


def expand_grid(grid: dict) -> list[dict]:
    """Every combination of a grid ``{name: [values]}``; the first name varies slowest."""
    if not isinstance(grid, dict):
        raise InvalidInputError(f"a grid is a mapping name -> list of values; got {short_repr(grid)}")
    axes = []
    for name, values in grid.items():
        if isinstance(values, np.ndarray):
            values = values.tolist()
        if not isinstance(values, (list, tuple)):
            values = [values]
        if not values:
            raise InvalidInputError(f"grid axis {name!r} has no values")
        axes.append([_plain(v) for v in values])
    return [dict(zip(grid, combo)) for combo in itertools.product(*axes)]


def latin_hypercube(bounds: dict, n: int, seed=None, *, log=()) -> list[dict]:
    """``n`` Latin-hypercube samples of ``bounds`` ``{name: (lo, hi)}`` (scipy.stats.qmc).

    Each name in ``log`` (or every name when ``log=True``) is sampled uniformly in log space
    (``0 < lo``). The same ``seed`` gives the same samples.
    """
    from scipy.stats import qmc

    if not isinstance(bounds, dict) or not bounds:
        raise InvalidInputError("latin_hypercube needs bounds {name: (lo, hi), ...}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise InvalidInputError(f"latin_hypercube needs n >= 1 samples; got {short_repr(n)}")
    names = list(bounds)
    in_log = set(names) if log is True else set(log or ())
    lo, hi = [], []
    for name in names:
        try:
            a, b = (float(x) for x in bounds[name])
        except (TypeError, ValueError):
            raise InvalidInputError(f"bounds of {name!r} must be (lo, hi); got {short_repr(bounds[name])}") from None
        if not (math.isfinite(a) and math.isfinite(b) and a < b):
            raise InvalidInputError(f"bounds of {name!r} must be finite with lo < hi; got ({a:g}, {b:g})")
        if name in in_log:
            if a <= 0:
                raise InvalidInputError(f"{name!r} is sampled in log space, so its lower bound must be > 0; "
                                        f"got {a:g}")
            a, b = math.log(a), math.log(b)
        lo.append(a)
        hi.append(b)
    try:
        sampler = qmc.LatinHypercube(d=len(names), rng=seed)
    except TypeError:                                   # scipy < 1.15
        sampler = qmc.LatinHypercube(d=len(names), seed=seed)
    points = qmc.scale(sampler.random(int(n)), lo, hi)
    return [{name: float(math.exp(x) if name in in_log else x) for name, x in zip(names, row)} for row in points]


def _variants(grid_or_samples) -> list[dict]:
    if isinstance(grid_or_samples, dict):
        return expand_grid(grid_or_samples)
    if isinstance(grid_or_samples, (list, tuple)):
        out = []
        for k, sample in enumerate(grid_or_samples):
            if not isinstance(sample, dict):
                raise InvalidInputError(f"sample {k} must be a mapping name -> value; got {short_repr(sample)}")
            out.append({name: _plain(v) for name, v in sample.items()})
        return out
    raise InvalidInputError("grid_or_samples is a grid {name: [values]} or a list of {name: value}; got "
                            f"{short_repr(grid_or_samples)}")


def _hash(obj) -> str:
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


# ---------------------------------------------------------------------------- one run
def flatten_summary(summary: dict) -> dict:
    """The ``summary.json`` structure as one flat row: ``t20.thickness``, ``steady.g_inner``, ``steps``.

    Per-layer values (``t20.media.thickness``) are included when the artery has several layers.
    """
    row = {}

    def add(prefix, entry):
        for key, value in entry.items():
            if key == "t":
                continue
            if key == "layers":
                if len(value) > 1:
                    for name, values in value.items():
                        for k, v in values.items():
                            row[f"{prefix}.{name}.{k}"] = v
                continue
            row[f"{prefix}.{key}"] = value

    for entry in summary.get("outputs", []):
        add(f"t{entry['t']:.12g}", entry)
    if "steady_state" in summary:
        add("steady", summary["steady_state"])
    row["steps"] = summary.get("solver", {}).get("steps")
    return row


def run_variant(scene: dict) -> dict:
    """Run one scene mapping; never raises for a failing variant (runs in the workers).

    Returns ``{"status": "ok" | "failed", "error": message, "wall_s": seconds, "outputs": {...}}``.
    """
    from .scene import execute

    start = time.perf_counter()
    try:
        summary = execute(scene)[0]
        outputs, status, error = flatten_summary(summary), "ok", ""
    except Exception as err:                    # a BiogrowthError, or a bug: either way a row, not a lost sweep
        outputs, status = {}, "failed"
        error = f"{type(err).__name__}: {one_line(err) or type(err).__name__}"
        if not isinstance(err, BiogrowthError):
            error = "internal error (a bug, please report it): " + error
    return {"status": status, "error": error, "wall_s": time.perf_counter() - start, "outputs": outputs}


def _check_batch_size(value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InvalidInputError(f"batch_size must be a whole number >= 1; got {short_repr(value)}", key="batch_size")
    return int(value)


def batch_key(sc):
    """What variants must share to run as one batch (:class:`~biogrowth.simulation.Simulation` with
    lists of arteries): geometry, eigenstrains, law structures, axial control, times, run settings;
    None for a scene that runs alone (an ``auto`` node count, a scipy method)."""
    run = sc.run
    if run.method != "collocation" or isinstance(run.nodes_per_layer, str):
        return None
    layers = tuple((repr(layer_shape(layer)), layer.elastic.structure(), layer.growth_energy.structure(),
                    layer.dissipation.structure()) for layer in sc.artery)
    settings = sc.settings()
    return (layers, sc.protocol.mode, sc.protocol.force_control_from, run.steady_state,
            repr(sorted((k, v) for k, v in settings.items())))


def run_batch(scenes: list[dict]) -> list[dict]:
    """Run scene mappings; those of one shape (:func:`batch_key`) together, as one batch of variants.

    Returns one result per scene, as :func:`run_variant` does (``wall_s`` is the batch's wall time
    shared among its variants). A batch that fails drops the variants it names, or else splits in
    two, and tries again; a variant left alone runs through :func:`run_variant`, which gives its
    own error. Each variant's numbers agree with its own run to the integration tolerance (the
    batch takes common steps, set by its worst variant).
    """
    from .scene import load_scene

    results: list[dict | None] = [None] * len(scenes)
    groups: dict = {}
    built = [None] * len(scenes)
    for k, scene in enumerate(scenes):
        try:
            built[k] = load_scene(scene)
            key = batch_key(built[k])
        except Exception:                          # invalid: run_variant reports it as a row
            key = None
        groups.setdefault(("alone", k) if key is None else key, []).append(k)
    for members in groups.values():
        _run_group([(scenes[k], built[k]) for k in members], members, results)
    return results


def _run_group(scenes, members, results, retries=1):
    """Run ``scenes`` (pairs of a mapping and its Scene) as one batch into ``results[members]``.

    On a failure the variants it names run alone, the others as a batch again (or, when the
    failure names none, as two halves) -- ``retries`` times at most, then every one alone. The
    number of batch attempts is bounded however many variants fail (a failed attempt may have
    crawled towards a limit point, which costs about one run alone).
    """
    from .scene import _check_finite, summarize

    if len(scenes) <= 1:
        for k, (scene, _) in zip(members, scenes):
            results[k] = run_variant(scene)
        return
    start = time.perf_counter()
    try:
        scs = [sc for _, sc in scenes]
        sim = Simulation([sc.artery for sc in scs], [sc.protocol for sc in scs], **scs[0].settings())
        histories = sim.run(scs[0].run.end_time)
        steady = sim.steady_state() if scs[0].run.steady_state else [None] * len(scs)
        summaries = [summarize(sc, sim, h, st) for sc, h, st in zip(scs, histories, steady)]
        for summary in summaries:
            _check_finite(summary, sim)
    except Exception as err:                    # anything (a law that does not batch, too): retry smaller
        bad = sorted(set(getattr(err, "variants", None) or []))
        for v in bad:
            results[members[v]] = run_variant(scenes[v][0])
        keep = [v for v in range(len(scenes)) if v not in bad]
        parts = [keep] if bad else [keep[:len(keep) // 2], keep[len(keep) // 2:]]
        for part in parts:
            if retries > 0:
                _run_group([scenes[v] for v in part], [members[v] for v in part], results, retries - 1)
            else:
                for v in part:
                    results[members[v]] = run_variant(scenes[v][0])
        return
    wall = (time.perf_counter() - start) / len(scs)
    for k, summary in zip(members, summaries):
        summary["solver"]["wall_s"] = wall
        summary["solver"]["variants_in_batch"] = len(scs)
        results[k] = {"status": "ok", "error": "", "wall_s": wall, "outputs": flatten_summary(summary)}


# ---------------------------------------------------------------------------- executors
class SerialExecutor(Executor):
    """Runs each task in the calling process when it is submitted (``executor="serial"``)."""

    def submit(self, fn, /, *args, **kwargs):
        fut = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as err:               # noqa: BLE001 -- handed to the future
            if isinstance(err, KeyboardInterrupt):
                raise
            fut.set_exception(err)
        return fut


#: the worker processes a sweep starts use one BLAS / OpenMP thread each: the workers themselves use
#: the cores (2 workers with 2 OpenBLAS threads each on a 2-core machine took 2.5x the time of 2
#: single-threaded ones; one process gains nothing from the second thread). A value the user set wins.
WORKER_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
#: the thread-count setters of the OpenBLAS builds numpy and scipy ship (and of a plain OpenBLAS)
OPENBLAS_SETTERS = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads", "openblas_set_num_threads",
                    "openblas_set_num_threads64_")


@contextlib.contextmanager
def _single_threaded_libraries():
    saved = {k: os.environ.get(k) for k in WORKER_ENV}
    os.environ.update({k: v for k, v in WORKER_ENV.items() if saved[k] is None})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)


def _limit_blas_threads():
    """In a worker: one thread for every OpenBLAS already loaded (a forked worker inherits the parent's
    libraries, which read OPENBLAS_NUM_THREADS only when they were loaded). Linux only (it reads
    /proc/self/maps); elsewhere the workers are spawned and read :data:`WORKER_ENV`."""
    if os.environ.get("OPENBLAS_NUM_THREADS", "1") != "1":
        return                                      # the user asked for threads
    try:
        with open("/proc/self/maps", encoding="utf-8") as f:
            paths = {line.split()[-1] for line in f if "openblas" in line.lower() and "/" in line}
    except OSError:
        return
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        setter = next((getattr(lib, name) for name in OPENBLAS_SETTERS if hasattr(lib, name)), None)
        if setter is not None:
            setter(1)


def usable_cpus() -> int:
    """The CPUs this process may run on: its affinity mask where the system has one (``taskset``,
    container cpusets), else ``os.cpu_count()``. The default number of workers."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                         # macOS, Windows
        return os.cpu_count() or 1


def task_size(n_variants: int, batch_size=None) -> int:
    """Variants per task: ``batch_size``, or by default up to :data:`BATCH_SIZE` and few enough for at
    least :data:`MIN_TASKS` tasks (a sweep of fewer than ``2 MIN_TASKS`` variants runs each alone)."""
    return batch_size or max(1, min(BATCH_SIZE, n_variants // MIN_TASKS))


def _executor(executor, workers, n_tasks):
    """``(executor, owned)``; ``owned`` executors are shut down by the sweep."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, (int, np.integer))
                                or workers < 1):
        raise InvalidInputError(f"workers must be a whole number >= 1; got {short_repr(workers)}")
    n = max(1, min(int(workers or usable_cpus()), max(n_tasks, 1)))
    if executor == "serial" or (executor is None and (workers == 1 or n_tasks <= 1)):
        return SerialExecutor(), True
    if executor is None or executor == "process":
        with _single_threaded_libraries():          # spawned workers read it when they import numpy
            pool = ProcessPoolExecutor(max_workers=n, initializer=_limit_blas_threads)
            # start every worker now, while the environment says so: n tasks at once (a finished one
            # would let a spawning pool reuse its worker instead of starting the next)
            wait([pool.submit(_limit_blas_threads) for _ in range(n)])
        return pool, True
    if executor == "thread":
        return ThreadPoolExecutor(max_workers=n), True
    if isinstance(executor, Executor):
        return executor, False
    if hasattr(executor, "get_executor"):          # a dask.distributed Client
        return executor.get_executor(), False
    raise InvalidInputError(f"executor must be a concurrent.futures.Executor, a dask Client, 'process', "
                            f"'thread' or 'serial'; got {short_repr(executor)}")


# ---------------------------------------------------------------------------- progress
class Progress:
    """A one-line progress bar on stderr, drawn only when the stream is a terminal."""

    def __init__(self, total, label="sweep", stream=None, enabled=None, width=28, interval=0.1):
        self.stream = sys.stderr if stream is None else stream
        if enabled is None:
            try:
                enabled = bool(self.stream.isatty())
            except (AttributeError, ValueError):
                enabled = False
        self.enabled, self.total, self.label, self.width, self.interval = enabled, total, label, width, interval
        self.done = self.failed = 0
        self.start = time.perf_counter()
        self._drawn = 0.0
        self._any = False

    def update(self, failed=False):
        self.done += 1
        self.failed += bool(failed)
        self.draw(force=self.done >= self.total)

    def line(self) -> str:
        frac = self.done / self.total if self.total else 1.0
        full = int(round(frac * self.width))
        elapsed = time.perf_counter() - self.start
        eta = elapsed / self.done * (self.total - self.done) if self.done else float("nan")
        text = (f"{self.label} [{'#' * full}{'.' * (self.width - full)}] {self.done}/{self.total}"
                f" {100 * frac:3.0f}%  {_clock(elapsed)}")
        if self.done < self.total and self.done:
            text += f"  eta {_clock(eta)}"
        if self.failed:
            text += f"  {self.failed} failed"
        return text

    def draw(self, force=False):
        if not self.enabled or not self.total:
            return
        now = time.perf_counter()
        if not force and now - self._drawn < self.interval:
            return
        self._drawn = now
        self.stream.write("\r" + self.line() + "\x1b[K")
        self.stream.flush()
        self._any = True

    def close(self):
        if self.enabled and self._any:
            self.stream.write("\n")
            self.stream.flush()


def _clock(seconds) -> str:
    if not math.isfinite(seconds):
        return "?"
    m, s = divmod(int(round(seconds)), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


# ---------------------------------------------------------------------------- results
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

    def csv_text(self) -> str:
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        columns = self.columns
        writer.writerow(columns)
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

    @classmethod
    def read(cls, path) -> "SweepResult":
        """The rows stored in a ``sweep.jsonl`` (or a folder holding one), in file order."""
        path = Path(path)
        if path.is_dir():
            path = path / JSONL
        stored = _read_jsonl(path)
        return cls([r for r in stored.values()], keys=list(stored))


def _cell(value):
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return value


def _read_jsonl(path: Path) -> dict:
    """key -> row of every complete line (a line cut short by an interruption is ignored)."""
    rows = {}
    if not path.exists():
        return rows
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            try:
                entry = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(entry, dict) and isinstance(entry.get("key"), str) and isinstance(entry.get("row"), dict):
                rows[entry["key"]] = entry["row"]
    return rows


def _finite(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


# ---------------------------------------------------------------------------- the sweep
def sweep(base_scene, grid_or_samples, executor=None, out=None, resume=True, *, workers=None,
          overrides=None, sensitivities=False, sensitivity_step=0.01, sensitivity_outputs=None,
          progress=None, batch_size=None) -> SweepResult:
    """Run ``base_scene`` over a grid or a list of samples; one row per variant, in variant order.

    * ``base_scene`` -- a scene mapping, a file path, a built-in name or a :class:`Scene`;
    * ``grid_or_samples`` -- ``{name: [values]}`` (every combination, the first name slowest), or
      a list ``[{name: value}, ...]`` (e.g. :func:`latin_hypercube`); names as in the module doc;
    * ``executor`` -- None (a process pool of ``workers``, default :func:`usable_cpus`; in the
      calling process when ``workers=1`` or a single run), ``"process"``, ``"thread"``,
      ``"serial"``, any ``concurrent.futures.Executor`` or a ``dask.distributed`` ``Client``
      (its ``get_executor()``); executors passed in are not shut down;
    * ``out`` -- a folder: ``sweep.jsonl`` gets every row when it finishes, ``sweep.csv`` the table
      at the end, ``base_scene.json`` the base; with ``resume`` the variants already in
      ``sweep.jsonl`` are not run again (``resume=False`` starts the file anew);
    * ``overrides`` -- ``{name: value}`` set in every variant before its own values (e.g.
      ``{"run.end_time": 11, "run.nodes_per_layer": 6}``);
    * ``sensitivities`` -- True (every swept number) or a list of names: adds columns
      ``sens[name].<output>`` = d log(output) / d log(name), by central differences with the
      relative step ``sensitivity_step`` (2 more runs per variant and name); outputs are the
      columns ending in ``sensitivity_outputs`` (default :data:`SENSITIVITY_OUTPUTS`);
    * ``progress`` -- a progress bar on stderr: None draws it when stderr is a terminal;
    * ``batch_size`` -- variants per task, run together as batches of variants of one shape
      (:func:`run_batch`: one vectorised simulation, common steps); tasks are cut in variant order,
      so that the batches -- and the numbers -- are the same on every executor. None (default):
      up to :data:`BATCH_SIZE`, and small enough for at least :data:`MIN_TASKS` tasks (so a sweep
      of fewer than 16 variants runs each alone); a number: exactly that many (1: each alone).

    Variants that fail are rows with ``status = "failed"`` and the ``error``. If the executor
    itself fails a task (a worker died), the row says ``executor: ...`` and is not stored in
    ``sweep.jsonl``, so that a resumed sweep runs it again.
    """
    if batch_size is not None:
        batch_size = _check_batch_size(batch_size)
    base = base_dict(base_scene)
    variants = _variants(grid_or_samples)
    names = list(dict.fromkeys(n for v in variants for n in v))
    fixed = dict(overrides or {})
    resolved = {n: resolve_parameter(base, n) for n in list(fixed) + names}
    if fixed:
        base = _apply(base, [resolved[n] for n in fixed], fixed)
    if sensitivities is True:
        sens_names = names
    elif sensitivities:
        sens_names = [sensitivities] if isinstance(sensitivities, str) else list(sensitivities)
        unknown = [n for n in sens_names if n not in names]
        if unknown:
            raise InvalidInputError(f"sensitivities to {unknown} asked for, but they are not swept ({names})")
    else:
        sens_names = []
    h = float(sensitivity_step)
    if sens_names and not (0 < h < 1):
        raise InvalidInputError(f"sensitivity_step must be in (0, 1); got {h!r}")
    suffixes = tuple(sensitivity_outputs or SENSITIVITY_OUTPUTS)

    # every variant's scene (and its perturbed scenes), keyed by hash; identical scenes run once
    scenes: dict[str, dict] = {}
    plans = []           # per variant: (row key, params, base scene key or error, {name: (key-, key+)})
    options = {"sensitivities": sens_names, "step": h, "outputs": list(suffixes)} if sens_names else {}

    def add_scene(params):
        scene = _apply(base, [resolved[n] for n in params], params)
        key = _hash(scene)
        scenes.setdefault(key, scene)
        return key

    for params in variants:
        try:
            key = add_scene(params)
        except BiogrowthError as err:                    # e.g. dp0_fraction with onset = homeostatic time
            row_key = _hash({"params": params, "error": str(err), **options})
            plans.append((row_key, params, err, {}))
            continue
        perturbed = {}
        for name in sens_names:
            value = params.get(name)
            if not _continuous(base, resolved[name], value):
                continue                                    # counts, flags, text, zero: no relative change
            try:
                perturbed[name] = tuple(add_scene({**params, name: float(value) * math.exp(s * h)})
                                        for s in (-1, 1))
            except BiogrowthError:
                continue
        row_key = _hash({"scene": key, **options, "perturbed": perturbed} if sens_names else {"scene": key})
        plans.append((row_key, params, key, perturbed))

    stored = {}
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        if resume:
            stored = _read_jsonl(out / JSONL)
        atomic_text(out / BASE, json.dumps(base, indent=2) + "\n")
    todo = [k for k, plan in enumerate(plans) if plan[0] not in stored]
    needed = list(dict.fromkeys(s for k in todo if not isinstance(plans[k][2], BiogrowthError)
                                for s in [plans[k][2]] + [x for pair in plans[k][3].values() for x in pair]))

    rows: dict[int, dict] = {}
    persist: dict[int, bool] = {}
    for k, plan in enumerate(plans):
        if plan[0] in stored:
            rows[k] = {**{n: plan[1].get(n) for n in names}, **{c: v for c, v in stored[plan[0]].items()
                                                                 if c not in names}}
        elif isinstance(plan[2], BiogrowthError):
            rows[k] = {**{n: plan[1].get(n) for n in names}, "status": "failed",
                       "error": f"{type(plan[2]).__name__}: {one_line(plan[2])}", "wall_s": 0.0}
            persist[k] = True
    waiting = {k for k in todo if k not in rows}
    results: dict[str, dict] = {}

    bar = Progress(len(todo), enabled=progress)
    log = None
    if out is not None:
        log = open(out / JSONL, "a+" if resume else "w", encoding="utf-8")
        log.seek(0, os.SEEK_END)
        if log.tell() > 0:
            log.seek(log.tell() - 1)
            last = log.read(1)
            log.seek(0, os.SEEK_END)
            if last != "\n":
                log.write("\n")                    # a line cut short by an interruption stays alone

    def write(k):
        if log is not None and persist.get(k, True):
            log.write(json.dumps({"key": plans[k][0], "row": rows[k]}) + "\n")
            log.flush()
            os.fsync(log.fileno())

    for k in sorted(k for k in rows if k in persist):
        write(k)
        bar.update(failed=True)

    dependents: dict[str, list[int]] = {}
    for k in sorted(waiting):
        _, _, key, perturbed = plans[k]
        for d in dict.fromkeys([key] + [x for pair in perturbed.values() for x in pair]):
            dependents.setdefault(d, []).append(k)

    def finish(k):
        _, params, key, perturbed = plans[k]
        deps = [key] + [x for pair in perturbed.values() for x in pair]
        if k not in waiting or not all(d in results for d in deps):
            return
        res = results[key]
        row = {n: params.get(n) for n in names}
        row.update(status=res["status"], error=res["error"], wall_s=res["wall_s"])
        row.update({c: _finite(v) for c, v in res["outputs"].items()})
        if sens_names and res["status"] == "ok":
            row.update(_sensitivities(res["outputs"], perturbed, results, sens_names, h, suffixes))
        persist[k] = not any(results[d].get("executor_failure") for d in deps)
        rows[k] = row
        waiting.discard(k)
        write(k)
        bar.update(failed=row["status"] != "ok")

    # tasks depend on the variants alone, never on the executor: the same batches, the same numbers
    size = task_size(len(needed), batch_size)
    queue = [needed[i:i + size] for i in range(0, len(needed), size)]
    pool, owned = _executor(executor, workers, len(queue))
    limit = 1 if isinstance(pool, SerialExecutor) else max(len(queue), 1)
    inflight: dict = {}
    try:
        bar.draw(force=True)
        while queue or inflight:
            while queue and len(inflight) < limit:
                chunk = queue.pop(0)
                inflight[pool.submit(run_batch, [scenes[key] for key in chunk])] = chunk
            done, _ = wait(list(inflight), return_when=FIRST_COMPLETED)
            for fut in done:
                chunk = inflight.pop(fut)
                try:
                    outcome = fut.result()
                except Exception as err:           # the executor failed the task (a worker died, ...)
                    outcome = [{"status": "failed", "error": f"executor: {type(err).__name__}: {one_line(err)}",
                                "wall_s": None, "outputs": {}, "executor_failure": True}] * len(chunk)
                for key, res in zip(chunk, outcome):
                    results[key] = res
                    for k in dependents.get(key, ()):
                        finish(k)
    except BaseException:
        for fut in inflight:
            fut.cancel()
        if owned:
            pool.shutdown(wait=False, cancel_futures=True)
            owned = False
        raise
    finally:
        bar.close()
        if log is not None:
            log.close()
        if owned:
            pool.shutdown(wait=True)

    result = SweepResult([rows[k] for k in range(len(plans))], names, skipped=len(plans) - len(todo),
                         keys=[plan[0] for plan in plans])
    if out is not None:
        result.to_csv(out / CSV)
    return result


def _continuous(base, param: _Param, value) -> bool:
    """Whether ``value`` of ``param`` can be changed by a small relative step."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value == 0 or not math.isfinite(value):
        return False
    if param.derived is None:
        old = _walk(base, list(param.paths[0]), param.name)[param.paths[0][-1]]
        if isinstance(old, bool) or (isinstance(old, int) and not isinstance(old, bool)):
            return False                                    # nodes_per_layer and other counts
    return True


def _sensitivities(outputs, perturbed, results, names, h, suffixes) -> dict:
    cols = [c for c in outputs if c.endswith(suffixes) and isinstance(outputs[c], float)]
    row = {}
    for name in names:
        pair = perturbed.get(name)
        for c in cols:
            value = None
            if pair is not None:
                lo, hi = (results[p] for p in pair)
                o, a, b = outputs[c], lo["outputs"].get(c), hi["outputs"].get(c)
                if lo["status"] == hi["status"] == "ok" and a is not None and b is not None and o != 0:
                    value = _finite((b - a) / (2 * h) / o)
            row[f"sens[{name}].{c}"] = value
    return row


# ---------------------------------------------------------------------------- Fig. 4 through a sweep
#: the three one-at-a-time studies of the paper's Fig. 4: (title, parameter, {label: value})
FIG4_STUDIES = (("fibre angle", "fiber_angle", {"0°": 0.0, "29°": 29.0, "60°": 60.0}),
                ("$k_2$", "k2", {"0.0084": 0.0084, "0.084": 0.084, "0.84": 0.84}),
                ("$\\Delta p_0$", "dp0_fraction", {"0.1 $p_0$": 0.1, "0.25 $p_0$": 0.25, "0.5 $p_0$": 0.5}))


def figure4_via_sweep(out, *, base="media-hgo-kg0.001", times=None, end_time=None, nodes_per_layer=None,
                      rtol=None, executor=None, workers=None, resume=True, progress=None):
    """The paper's Fig. 4 (g at R_i and R_o against time, three studies) computed by :func:`sweep`.

    Sweeps ``fiber_angle``, ``k2`` and ``dp0_fraction`` one at a time on ``base``, with the output
    times ``times`` as the curves' points (default: every 0.5 before onset, every 0.1 for three
    time units after it, every 0.25 after that, up to the end time); writes
    ``out/fig4.png`` and the sweep's files in ``out/fig4-sweep``. Returns ``(png path, SweepResult)``.
    Smaller ``end_time``, ``nodes_per_layer`` or a larger ``rtol`` make a quick version.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    scene = base_dict(base)
    t_end = float(end_time if end_time is not None else scene["run"]["end_time"])
    if times is None:                       # fine just after onset, where g rises fast
        t_on = float(scene["growth"]["onset_time"])
        times = np.round(np.concatenate([np.arange(0.0, t_on, 0.5), np.arange(t_on, t_on + 3, 0.1),
                                         np.arange(t_on + 3, t_end + 1e-9, 0.25)]), 12)
    times = sorted({float(t) for t in times if 0 <= t <= t_end} | {t_end})
    fixed = {"run.end_time": t_end, "run.output_times": times, "run.steady_state": False}
    if nodes_per_layer is not None:
        fixed["run.nodes_per_layer"] = nodes_per_layer
    if rtol is not None:
        fixed["run.rtol"] = rtol
    samples = [{param: value} for _, param, cases in FIG4_STUDIES for value in cases.values()]
    result = sweep(scene, samples, executor=executor, out=out / "fig4-sweep", resume=resume, workers=workers,
                   overrides=fixed, progress=progress)
    prefixes = [f"t{t:.12g}" for t in times]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.5), constrained_layout=True, sharey=True)
    k = 0
    for ax, (title, param, cases) in zip(axes, FIG4_STUDIES):
        for (label, _), color in zip(cases.items(), plt.cm.tab10.colors):
            row = result.rows[k]
            k += 1
            if row["status"] != "ok":
                ax.plot([], [], color=color, label=f"{label}: failed")
                continue
            ax.plot(times, [row[f"{p}.g_inner"] for p in prefixes], color=color, label=f"{label}, $R_i$")
            ax.plot(times, [row[f"{p}.g_outer"] for p in prefixes], "--", color=color, label=f"{label}, $R_o$")
        ax.set(xlabel="time $t$ (-)", title=f"Fig. 4: {title} (via sweep)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("growth factor $g$ (-)")
    path = out / "fig4.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path, result


# ---------------------------------------------------------------------------- command line
def _parse_value(text: str):
    text = text.strip()
    if re.fullmatch(r"[-+]?\d+", text):
        return int(text)
    try:
        x = float(text)
    except ValueError:
        low = text.lower()
        if low in ("true", "false"):
            return low == "true"
        return text
    if not math.isfinite(x):
        raise InvalidInputError(f"a parameter value must be finite; got {text!r}")
    return x


def _parse_assignment(text: str, flag: str):
    name, sep, values = text.partition("=")
    if not sep or not name.strip() or not values.strip():
        raise InvalidInputError(f"{flag} takes KEY=VALUE[,VALUE...]; got {text!r}")
    return name.strip(), values


def parse_params(specs, lhs=None, seed=0):
    """The grid (or, with ``lhs = n``, the samples) of ``--param`` texts ``KEY=V1,V2`` / ``KEY=LO:HI``."""
    if lhs is None:
        grid = {}
        for spec in specs:
            name, values = _parse_assignment(spec, "--param")
            items = [v for v in values.split(",") if v.strip()]
            if not items:
                raise InvalidInputError(f"--param {name} has no values")
            grid[name] = [_parse_value(v) for v in items]
        return grid
    bounds, log = {}, []
    for spec in specs:
        name, values = _parse_assignment(spec, "--param")
        text = values.strip()
        if text.startswith("log:"):
            log.append(name)
            text = text[4:]
        lo, sep, hi = text.partition(":")
        if not sep:
            raise InvalidInputError(f"with --lhs, --param takes KEY=LO:HI (or KEY=log:LO:HI); got {spec!r}")
        a, b = _parse_value(lo), _parse_value(hi)
        if isinstance(a, (str, bool)) or isinstance(b, (str, bool)):
            raise InvalidInputError(f"--param {name}: bounds must be numbers; got {values!r}")
        bounds[name] = (a, b)
    return latin_hypercube(bounds, lhs, seed, log=log)


def cmd_sweep(args):
    """``biogrowth sweep``: run, write OUT/sweep.csv and sweep.jsonl, print the table (exit 0)."""
    grid = parse_params(args.param, args.lhs, args.seed)
    overrides = {}
    for spec in args.set or []:
        name, value = _parse_assignment(spec, "--set")
        items = [_parse_value(v) for v in value.split(",") if v.strip()]
        overrides[name] = items if "," in value else items[0]
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out {str(out)!r} is a file, not a folder; choose another --out")
    if args.workers is not None and args.workers < 1:
        raise InvalidInputError(f"--workers must be >= 1; got {args.workers}")
    if args.batch_size is not None and args.batch_size < 1:
        raise InvalidInputError(f"--batch-size must be >= 1; got {args.batch_size}")
    executor = "thread" if args.threads else None
    result = sweep(args.scene, grid, executor=executor, out=out, resume=args.resume, workers=args.workers,
                   overrides=overrides, sensitivities=args.sensitivities, batch_size=args.batch_size)
    print(format_table(result))
    failed = len(result.failed)
    print(f"{len(result)} variant(s), {len(result) - result.skipped} run now, {result.skipped} from {out / JSONL}"
          f"{f', {failed} failed' if failed else ''}; wrote {out / CSV} and {out / JSONL}")
    return 0


def format_table(result: SweepResult, limit=40) -> str:
    """The parameters, status and the last output time's thickness and g at the lumen, as text."""
    if not result.rows:
        return "(no variants)"
    columns = result.columns
    outputs = [c for c in columns if re.fullmatch(r"t[-+0-9.e]+\.(thickness|g_inner)", c)][-2:]
    outputs += [c for c in ("steady.g_inner",) if c in columns]
    shown = result.parameters + ["status"] + outputs
    lines = ["  ".join(f"{c:>14}" for c in shown)]
    for row in result.rows[:limit]:
        cells = []
        for c in shown:
            v = row.get(c)
            cells.append(f"{v:14.6g}" if isinstance(v, float) else f"{'' if v is None else str(v):>14}")
        line = "  ".join(cells)
        if row.get("status") != "ok":
            line += f"  {str(row.get('error', ''))[:100]}"
        lines.append(line)
    if len(result.rows) > limit:
        lines.append(f"... {len(result.rows) - limit} more rows in the CSV")
    return "\n".join(lines)


def add_sweep_command(subparsers):
    """Register ``biogrowth sweep SCENE --param KEY=V1,V2,... --out DIR --workers N`` (and its handler)."""
    p = subparsers.add_parser(
        "sweep", help="run a scene over a grid (or Latin-hypercube samples) of parameters; write sweep.csv",
        description="Run SCENE for every combination of the --param values (or --lhs N Latin-hypercube "
                    "samples of their ranges). KEY is a dotted scene path (layers.0.elastic.k2), a short name "
                    "applied to every layer (k2, kappa_g, K, mu, k1) or a derived parameter (fiber_angle, "
                    "dp0_fraction). Each finished task is appended to OUT/sweep.jsonl at once; run again "
                    "to resume. Failing variants are rows with status 'failed'. Variants of one shape run "
                    "together, vectorised (--batch-size).")
    p.add_argument("scene")
    p.add_argument("--param", action="append", required=True, metavar="KEY=V1,V2,...",
                   help="a swept parameter and its values (repeatable; with --lhs: KEY=LO:HI or KEY=log:LO:HI)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a value set in every variant, e.g. run.end_time=11 (repeatable)")
    p.add_argument("--lhs", type=int, metavar="N", help="N Latin-hypercube samples of the --param ranges")
    p.add_argument("--seed", type=int, default=0, help="seed of the --lhs samples (default 0)")
    p.add_argument("--out", default="sweep", help="output folder (default: sweep)")
    p.add_argument("--workers", type=int, default=None,
                   help="processes (default: the CPUs this process may use; 1: no pool)")
    p.add_argument("--threads", action="store_true", help="use threads instead of processes")
    p.add_argument("--batch-size", type=int, default=None, metavar="N",
                   help=f"N variants per task, run together as one vectorised batch (default: up to {BATCH_SIZE}, and "
                        f"at least {MIN_TASKS} tasks; 1: each alone)")
    p.add_argument("--sensitivities", action="store_true",
                   help="add d log(output) / d log(parameter) columns (2 more runs per variant and parameter)")
    p.add_argument("--no-resume", dest="resume", action="store_false",
                   help="run every variant again (default: skip the ones in OUT/sweep.jsonl)")
    p.set_defaults(func=cmd_sweep)
    return p
