"""What one task of a study runs: scene mappings, those of one shape as one vectorised batch.

A task is a list of variant scenes handed to an executor; :func:`run_batch` runs the variants
of one shape (:func:`batch_key`) as one :class:`~biogrowth.simulation.Simulation` over all of
them, and every variant gives a result, never an exception: ``{"status": "ok" | "failed",
"error", "wall_s", "outputs"}`` with the ``summary.json`` flattened (:func:`flatten_summary`).
"""
from __future__ import annotations

import time

import numpy as np

from ..errors import BiogrowthError, InvalidInputError, one_line, short_repr
from ..mechanics import layer_shape
from ..simulation import Simulation

#: the most variants one task runs together by default (:func:`run_batch`)
BATCH_SIZE = 100
#: by default a sweep is cut into at least this many tasks (when it has as many variants), for the workers
MIN_TASKS = 8


def task_size(n_variants: int, batch_size=None) -> int:
    """Variants per task: ``batch_size``, or by default up to :data:`BATCH_SIZE` and few enough for at
    least :data:`MIN_TASKS` tasks (a sweep of fewer than ``2 MIN_TASKS`` variants runs each alone)."""
    return batch_size or max(1, min(BATCH_SIZE, n_variants // MIN_TASKS))


def check_batch_size(value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InvalidInputError(f"batch_size must be a whole number >= 1; got {short_repr(value)}", key="batch_size")
    return int(value)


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
            if key == "stability":                 # its scalars (the eigenvalues stay in summary.json)
                row.update({f"{prefix}.{k}": v for k, v in value.items() if k != "eigenvalues"})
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
    from ..scene import execute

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
    return (layers, sc.protocol.mode, sc.protocol.force_control_from, sc.protocol.feedback_time(
        sc.growth.homeostatic_time), run.steady_state, run.stability,
            repr(sorted((k, v) for k, v in settings.items())))


def run_batch(scenes: list[dict]) -> list[dict]:
    """Run scene mappings; those of one shape (:func:`batch_key`) together, as one batch of variants.

    Returns one result per scene, as :func:`run_variant` does (``wall_s`` is the batch's wall time
    shared among its variants). A batch that fails drops the variants it names, or else splits in
    two, and tries again; a variant left alone runs through :func:`run_variant`, which gives its
    own error. Each variant's numbers agree with its own run to the integration tolerance (the
    batch takes common steps, set by its worst variant).
    """
    from ..scene import load_scene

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
    from ..scene import _check_finite, _stability, summarize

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
        stable = _stability(sim) if scs[0].run.stability else [None] * len(scs)
        summaries = [summarize(sc, sim, h, st, sb) for sc, h, st, sb in zip(scs, histories, steady, stable)]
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
