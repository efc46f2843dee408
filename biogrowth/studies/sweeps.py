"""Parameter sweeps: one scene run over a grid or a list of samples, on any executor.

``sweep(base_scene, grid_or_samples)`` builds one scene per variant (the base scene with some
values replaced, named as in :mod:`biogrowth.studies.parameters`), runs them in tasks
(:mod:`~biogrowth.studies.tasks`) on a ``concurrent.futures.Executor``
(:mod:`~biogrowth.studies.executors`: a process pool by default, a thread pool, a Dask
``distributed`` client, or in the calling process) and returns a
:class:`~biogrowth.studies.results.SweepResult`: one row per variant, in variant order, with the
parameters, ``status`` (``ok`` / ``failed``), ``error``, ``wall_s`` and the summary outputs
flattened (``t20.thickness``, ``steady.g_inner``).

A variant that fails (no equilibrium, an invalid value) is a row with status ``failed`` and its
error; the sweep goes on. With ``out`` given, each finished row is appended at once to
``out/sweep.jsonl`` (keyed by a hash of the variant's resolved scene and the sweep's options),
and a sweep started again with ``resume=True`` skips every variant found there; ``out/sweep.csv``
is written when the sweep ends. Identical variants run once.

Variants are handed to the executor in tasks of up to ``batch_size`` (in variant order, the same
tasks on every executor); inside a task the variants of one shape run as one batch -- one
vectorised :class:`~biogrowth.simulation.Simulation` over all of them, not a Python loop. A
batch takes common steps, so a row agrees with the variant's own run to the integration
tolerance (not to rounding); ``batch_size=1`` runs each variant alone.
"""
from __future__ import annotations

import hashlib
import json
import math
from concurrent.futures import FIRST_COMPLETED, wait

from ..errors import BiogrowthError, InvalidInputError, check_number, one_line
from ..files import atomic_text
from ..progress import progress_bar
from . import designs
from .executors import SerialExecutor, make_executor
from .parameters import apply_resolved, base_dict, resolve_parameter
from .results import BASE, JSONL, RowLog, SweepResult, finite, output_folder, read_jsonl
from .tasks import check_batch_size, run_batch, task_size

#: outputs whose sensitivities ``sweep(..., sensitivities=True)`` reports (suffixes of the columns)
SENSITIVITY_OUTPUTS = ("thickness", "g_inner", "g_outer", "r_i")


def _check_base(base: dict):
    """The values set in every variant must give a valid scene with the base alone: a sweep that
    is wrong as a whole is refused before its first variant, not run as rows that all fail."""
    from ..scene import load_scene

    try:
        load_scene(base)
    except InvalidInputError as err:
        text = str(err).removeprefix("invalid scene: ").removeprefix("(scene): ")
        raise InvalidInputError(f"the values set in every variant (overrides, --set) make the base scene invalid: "
                                f"{text}", key=err.key) from None


def _hash(obj) -> str:
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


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
    * ``progress`` -- a progress bar (``tqdm.auto``: a widget in a notebook, a line on stderr in a
      terminal, after 2 s): None shows it where someone watches, False never, True always;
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
        batch_size = check_batch_size(batch_size)
    base = base_dict(base_scene)
    variants = designs.variants(grid_or_samples)
    names = list(dict.fromkeys(n for v in variants for n in v))
    fixed = dict(overrides or {})
    resolved = {n: resolve_parameter(base, n) for n in list(fixed) + names}
    if fixed:
        base = apply_resolved(base, [resolved[n] for n in fixed], fixed)
        _check_base(base)
    if sensitivities is True:
        sens_names = names
    elif sensitivities:
        sens_names = [sensitivities] if isinstance(sensitivities, str) else list(sensitivities)
        unknown = [n for n in sens_names if n not in names]
        if unknown:
            raise InvalidInputError(f"sensitivities to {unknown} asked for, but they are not swept ({names})")
    else:
        sens_names = []
    h = check_number(sensitivity_step, "sensitivity_step", gt=0, lt=1,
                     hint="a relative step such as 0.01 (the default)")
    suffixes = tuple(sensitivity_outputs or SENSITIVITY_OUTPUTS)

    # every variant's scene (and its perturbed scenes), keyed by hash; identical scenes run once
    scenes: dict[str, dict] = {}
    plans = []           # per variant: (row key, params, base scene key or error, {name: (key-, key+)})
    options = {"sensitivities": sens_names, "step": h, "outputs": list(suffixes)} if sens_names else {}

    def add_scene(params):
        scene = apply_resolved(base, [resolved[n] for n in params], params)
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
            if not resolved[name].is_continuous(base, value):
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
        out = output_folder(out)
        if resume:
            stored = read_jsonl(out / JSONL)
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

    bar = progress_bar(len(todo), "sweep", progress, unit="variant")
    failures = 0

    def tick(failed):
        nonlocal failures
        if failed:
            failures += 1
            bar.set_postfix(failed=failures, refresh=False)
        bar.update()

    log = None
    if out is not None:
        log = RowLog(out / JSONL, resume)

    def write(k):
        if log is not None and persist.get(k, True):
            log.write(plans[k][0], rows[k])

    for k in sorted(k for k in rows if k in persist):
        write(k)
        tick(True)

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
        row.update({c: finite(v) for c, v in res["outputs"].items()})
        if sens_names and res["status"] == "ok":
            row.update(_sensitivities(res["outputs"], perturbed, results, sens_names, h, suffixes))
        persist[k] = not any(results[d].get("executor_failure") for d in deps)
        rows[k] = row
        waiting.discard(k)
        write(k)
        tick(row["status"] != "ok")

    # tasks depend on the variants alone, never on the executor: the same batches, the same numbers
    size = task_size(len(needed), batch_size)
    queue = [needed[i:i + size] for i in range(0, len(needed), size)]
    pool, owned = make_executor(executor, workers, len(queue))
    limit = 1 if isinstance(pool, SerialExecutor) else max(len(queue), 1)
    inflight: dict = {}
    try:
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
        result.save(out)
    return result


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
                    value = finite((b - a) / (2 * h) / o)
            row[f"sens[{name}].{c}"] = value
    return row
