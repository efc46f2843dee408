"""Sweeps: parameter names, grids and samples, the same numbers on every executor, failures kept
as rows, resuming from ``sweep.jsonl``, sensitivities, the progress bar, the command and Fig. 4.

Every variant is made fast: the single-layer HGO scene to t = 11 (just past onset), 6 nodes,
rtol 1e-5.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

from biogrowth import register_law
from biogrowth.constitutive import NeoHookean
from biogrowth.errors import InvalidInputError
from biogrowth.cli import build_parser, parse_params
from biogrowth.figures import figure4_via_sweep
from biogrowth.studies import SweepResult, apply_parameters, base_dict, expand_grid, latin_hypercube, resolve_parameter, sweep
from biogrowth.studies.executors import SerialExecutor, make_executor, usable_cpus
from biogrowth.studies.results import JSONL
from biogrowth.studies.tasks import task_size

BASE = "media-hgo-kg0.001"
FAST = {"run.end_time": 11.0, "run.output_times": [5.0, 10.0, 11.0], "run.nodes_per_layer": 6, "run.rtol": 1e-5}
GRID = {"kappa_g": [100.0, 1.0], "layers.0.elastic.k2": [0.084, 0.84]}


def _numbers(result):
    """Every numeric column but the wall times, as one array per column."""
    return {c: result.array(c) for c in result.columns if c != "wall_s" and c not in ("status", "error")}


class Counting(SerialExecutor):
    """A serial executor that counts the runs submitted to it."""

    def __init__(self):
        self.calls = 0

    def submit(self, fn, /, *args, **kwargs):
        self.calls += 1
        return super().submit(fn, *args, **kwargs)


class Interrupting(Counting):
    """Interrupted (Ctrl-C) at the ``after``-th submission."""

    def __init__(self, after):
        super().__init__()
        self.after = after

    def submit(self, fn, /, *args, **kwargs):
        if self.calls == self.after:
            raise KeyboardInterrupt
        return super().submit(fn, *args, **kwargs)


# ------------------------------------------------------------------------------ names and values
def test_paths_short_names_and_derived_parameters():
    base = base_dict("fig6-two-layers")
    scene = apply_parameters(base, {"k2": 0.1, "layers.1.elastic.mu": 0.5, "kappa_g": 7, "rtol": 1e-4})
    assert [layer["elastic"]["k2"] for layer in scene["layers"]] == [0.1, 0.1]        # every layer
    assert scene["layers"][1]["elastic"]["mu"] == 0.5 and scene["layers"][0]["elastic"]["mu"] == 3.0
    assert scene["layers"][0]["growth_energy"]["kappa_g"] == 7.0                        # 7 -> 7.0
    assert isinstance(scene["layers"][0]["growth_energy"]["kappa_g"], float)
    assert scene["run"]["rtol"] == 1e-4
    assert base["layers"][0]["elastic"]["k2"] == 0.84                                   # base unchanged
    one = apply_parameters(base, {"layers.1.fiber_angle": 45})
    assert one["layers"][0]["elastic"]["fiber_angles"] == [29.0, -29.0]
    assert one["layers"][1]["elastic"]["fiber_angles"] == [45.0, -45.0]
    for bad, words in (("kapa_g", "did you mean 'kappa_g'"), ("layers.0.elastic.kk2", "did you mean 'layers.0.elastic.k2'"),
                       ("layers.5.elastic.k2", "not an index"), ("run..rtol", "dotted")):
        with pytest.raises(InvalidInputError, match=words.replace("(", r"\(").replace(".", r"\.")):
            resolve_parameter(base, bad)


@pytest.mark.parametrize("name, values", [("fig4-dp0-0.1", {"dp0_fraction": 0.1}),
                                          ("fig4-dp0-0.5", {"dp0_fraction": 0.5}),
                                          ("fig4-angle0", {"fiber_angle": 0.0}),
                                          ("fig4-angle60", {"fiber_angle": 60}),
                                          ("fig4-k2-0.0084", {"k2": 0.0084})])
def test_derived_parameters_rebuild_the_fig4_scenes(name, values):
    scene = apply_parameters(BASE, values)
    scene["name"] = name
    assert scene == base_dict(name)


def test_dp0_fraction_follows_the_end_time():
    scene = apply_parameters(BASE, {"run.end_time": 11.0, "dp0_fraction": 0.5})
    assert scene["loading"]["pressure"] == [[0.0, 0.0], [5.0, 5.36], [10.0, 5.36 * 1.5], [11.0, 5.36 * 1.5]]


def test_grid_and_latin_hypercube():
    assert expand_grid({"a": [1, 2], "b": [3, 4, 5]})[:4] == [{"a": 1, "b": 3}, {"a": 1, "b": 4}, {"a": 1, "b": 5},
                                                                {"a": 2, "b": 3}]
    samples = latin_hypercube({"k2": (0.01, 1.0), "mu": (1.0, 5.0)}, 8, seed=3, log=["k2"])
    assert samples == latin_hypercube({"k2": (0.01, 1.0), "mu": (1.0, 5.0)}, 8, seed=3, log=["k2"])
    assert len(samples) == 8 and all(0.01 <= s["k2"] <= 1 and 1 <= s["mu"] <= 5 for s in samples)
    # one sample in each of the 8 strata of every axis (log strata for k2)
    assert sorted(int((s["mu"] - 1) / 4 * 8) for s in samples) == list(range(8))
    assert sorted(int((math.log(s["k2"]) - math.log(0.01)) / math.log(100) * 8) for s in samples) == list(range(8))
    with pytest.raises(InvalidInputError, match="lower bound must be > 0"):
        latin_hypercube({"k2": (0.0, 1.0)}, 4, log=True)
    assert parse_params(["k2=0.0084,0.084", "nodes_per_layer=6"]) == {"k2": [0.0084, 0.084], "nodes_per_layer": [6]}
    assert len(parse_params(["k2=log:0.01:1", "mu=1:5"], lhs=5, seed=1)) == 5


# ------------------------------------------------------------------------------ executors
@pytest.fixture(scope="module")
def serial():
    return sweep(BASE, GRID, executor="serial", overrides=FAST, progress=False)


def test_serial_sweep_rows_in_variant_order(serial):
    assert len(serial) == 4 and serial.parameters == ["kappa_g", "layers.0.elastic.k2"]
    assert serial.column("kappa_g") == [100.0, 100.0, 1.0, 1.0]
    assert serial.column("layers.0.elastic.k2") == [0.084, 0.84, 0.084, 0.84]
    assert serial.column("status") == ["ok"] * 4
    for c in ("t11.thickness", "t11.g_inner", "t5.thickness", "steady.g_inner", "steps", "wall_s"):
        assert np.all(np.isfinite(serial.array(c))), c
    g = serial.array("steady.g_inner")
    assert g[2] > g[0] and g[3] > g[1]                 # a softer growth energy grows more
    assert np.all(serial.array("t10.g_inner") == 1.0)  # nothing grows before onset
    with pytest.raises(KeyError, match="did you mean"):
        serial.column("t11.thicknes")


@pytest.mark.parametrize("make", [lambda: ProcessPoolExecutor(2), lambda: ThreadPoolExecutor(2)],
                         ids=["processes", "threads"])
def test_the_same_numbers_on_pools(serial, make):
    with make() as pool:
        result = sweep(BASE, GRID, executor=pool, overrides=FAST, progress=False)
    assert result.columns == serial.columns
    for c, values in _numbers(serial).items():
        np.testing.assert_allclose(result.array(c), values, rtol=1e-12, atol=0, err_msg=c)


def test_the_same_numbers_on_a_dask_cluster(serial):
    pytest.importorskip("dask")
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        result = sweep(BASE, GRID, executor=client, overrides=FAST, progress=False)     # the client itself
        again = sweep(BASE, dict(GRID, kappa_g=[1.0]), executor=client.get_executor(), overrides=FAST, progress=False)
    for c, values in _numbers(serial).items():
        np.testing.assert_allclose(result.array(c), values, rtol=1e-12, atol=0, err_msg=c)
    np.testing.assert_allclose(again.array("t11.thickness"), serial.array("t11.thickness")[2:], rtol=1e-12)


def test_a_failing_variant_is_a_row_not_a_lost_sweep(tmp_path):
    result = sweep("media-neohookean-kg0.001", [{"K": 30.0}, {"K": -1.0}, {"dp0_fraction": 1.0}],
                   executor="serial", out=tmp_path, overrides=FAST, progress=False)
    assert result.column("status") == ["ok", "failed", "failed"]
    assert result.column("error")[0] == ""
    assert "InvalidInputError" in result.column("error")[1] and "dissipation.K" in result.column("error")[1]
    assert "NoEquilibriumError" in result.column("error")[2] and "limit point" in result.column("error")[2]
    assert result[1].get("t11.thickness") is None and np.isnan(result.array("t11.thickness")[1])
    assert len(result.failed) == 2
    lines = (tmp_path / JSONL).read_text().splitlines()
    assert len(lines) == 3 and all(json.loads(line)["row"]["status"] for line in lines)
    csv_lines = (tmp_path / "sweep.csv").read_text().splitlines()
    assert csv_lines[0].startswith("K,dp0_fraction,status,error,wall_s [s]") and len(csv_lines) == 4
    assert "t11.thickness [mm]" in csv_lines[0] and "t11.g_inner [-]" in csv_lines[0]


def test_resume_skips_what_is_done(tmp_path):
    samples = [{"kappa_g": v} for v in (100.0, 10.0, 1.0)]
    with pytest.raises(KeyboardInterrupt):
        sweep(BASE, samples, executor=Interrupting(after=1), out=tmp_path, overrides=FAST, progress=False)
    assert len((tmp_path / JSONL).read_text().splitlines()) == 1           # the finished one was written
    with open(tmp_path / JSONL, "a") as fh:                                # an interruption mid-line
        fh.write('{"key": "0123", "row": {"kap')
    counting = Counting()
    result = sweep(BASE, samples, executor=counting, out=tmp_path, overrides=FAST, progress=False)
    assert counting.calls == 2 and result.skipped == 1
    assert result.column("kappa_g") == [100.0, 10.0, 1.0] and result.column("status") == ["ok"] * 3
    stored = SweepResult.read(tmp_path)                                   # in variant order, with its parameters
    assert len(stored) == 3 and stored.parameters == ["kappa_g"] and stored.column("kappa_g") == [100.0, 10.0, 1.0]
    assert [r["t11.thickness"] for r in stored] == result.column("t11.thickness")
    counting = Counting()
    again = sweep(BASE, samples, executor=counting, out=tmp_path, overrides=FAST, progress=False)
    assert counting.calls == 0 and again.skipped == 3
    for c in result.columns:
        assert again.column(c) == result.column(c), c                     # lossless, wall times too
    counting = Counting()
    sweep(BASE, samples[:1], executor=counting, out=tmp_path, overrides=FAST, resume=False, progress=False)
    assert counting.calls == 1 and len((tmp_path / JSONL).read_text().splitlines()) == 1


def test_identical_variants_run_once():
    counting = Counting()
    result = sweep(BASE, [{"fiber_angle": 29.0}, {"k2": 0.84}, {"kappa_g": 1}], executor=counting,
                   overrides=FAST, progress=False)
    assert counting.calls == 1 and len(result) == 3
    assert result.array("t11.thickness")[0] == result.array("t11.thickness")[2]


def test_sensitivities():
    counting = Counting()
    result = sweep(BASE, [{"kappa_g": 1.0}, {"kappa_g": 1}], executor=counting, overrides=FAST, sensitivities=True,
                   sensitivity_step=0.05, progress=False)
    assert counting.calls == 3                                  # the variant and its two neighbours
    row = result[0]
    assert result[1] == {**row, "kappa_g": 1}                   # 1 and 1.0 are the same variant
    assert row["sens[kappa_g].t5.thickness"] == 0.0             # before onset nothing depends on kappa_g
    s = row["sens[kappa_g].steady.thickness"]
    assert s < 0
    # against a direct difference of two steady states (d log thickness / d log kappa_g)
    lo, hi = (sweep(BASE, {"kappa_g": [math.exp(x)]}, executor="serial", overrides=FAST, progress=False)[0]
              for x in (-0.05, 0.05))
    assert s == pytest.approx((hi["steady.thickness"] - lo["steady.thickness"]) / 0.1 / row["steady.thickness"],
                              rel=1e-9)
    with pytest.raises(InvalidInputError, match="not swept"):
        sweep(BASE, {"kappa_g": [1.0]}, overrides=FAST, sensitivities=["k2"])


def test_progress_bar_is_tqdm_and_can_be_switched_off(capsys, monkeypatch):
    """The bar is tqdm's (a widget in a notebook, a line on stderr in a terminal), shown after 2 s
    of work, where someone watches (not into a pipe or a file); ``progress=False`` never."""
    import biogrowth.progress as progress
    from tqdm.std import tqdm

    bar = progress.progress_bar(3, "sweep", True, unit="variant")
    assert isinstance(bar, tqdm) and not bar.disable and bar.delay == progress.DELAY_S
    bar.close()
    assert progress.progress_bar(3, "sweep", False).disable
    assert progress.progress_bar(3, "sweep", None).disable          # pytest's stderr is no terminal
    monkeypatch.setattr(progress, "DELAY_S", 0)
    sweep(BASE, {"kappa_g": [100.0, 1.0]}, executor="serial", overrides=FAST, progress=True,
          sensitivities=True)
    err = capsys.readouterr().err
    assert "sweep: 100%" in err and "2/2" in err and "variant" in err
    sweep(BASE, {"kappa_g": [100.0, 1.0]}, executor="serial", overrides=FAST, progress=False)
    assert capsys.readouterr().err == ""


# ------------------------------------------------------------------------------ command and Fig. 4
def test_sweep_command(tmp_path, capsys):
    parser = build_parser()
    out = tmp_path / "out"
    args = parser.parse_args(["sweep", BASE, "--param", "kappa_g=100,1", "--param", "K=30,-1",
                              "--set", "run.end_time=11", "--set", "run.output_times=10,11",
                              "--set", "run.nodes_per_layer=6", "--set", "run.rtol=1e-5",
                              "--out", str(out), "--workers", "1"])
    assert args.func(args) == 0
    text = capsys.readouterr().out
    assert "4 variant(s), 4 run now, 0 from" in text and "2 failed" in text and "t11.thickness" in text
    assert (out / "sweep.csv").exists() and len((out / JSONL).read_text().splitlines()) == 4
    assert args.func(args) == 0
    assert "0 run now, 4 from" in capsys.readouterr().out


def test_figure4_via_sweep(tmp_path):
    png, result = figure4_via_sweep(tmp_path, end_time=11.0, times=[0, 5, 10, 10.5, 11], nodes_per_layer=6,
                                    rtol=1e-4, workers=2, progress=False)
    assert png.exists() and png.stat().st_size > 10_000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(result) == 9 and result.column("status") == ["ok"] * 9
    g = result.array("t11.g_inner")
    assert g[0] != g[2] and g[3] != g[5] and g[6] < g[7] < g[8]      # a larger pressure step grows more
    assert (tmp_path / "fig4-sweep" / "sweep.csv").exists()


# ------------------------------------------------------------------------------ batches of variants
BATCH_GRID = {"mu": [0.6, 3.0, 5.0], "dp0_fraction": [0.1, 0.3], "kappa_g": [1.0, 10.0, 100.0]}


@pytest.fixture(scope="module")
def batched():
    return sweep("media-neohookean-kg0.001", BATCH_GRID, executor="serial", overrides=FAST, progress=False,
                 batch_size=3)


def test_batched_rows_match_each_variants_own_run(batched):
    """18 variants in tasks of 3, run as batches: each row agrees with the variant run alone to the
    integration tolerance (the batch's steps are common), a variant without equilibrium fails alone."""
    alone = sweep("media-neohookean-kg0.001", BATCH_GRID, executor="serial", overrides=FAST, progress=False,
                  batch_size=1)
    assert batched.column("status") == alone.column("status")
    assert "ok" in batched.column("status") and "failed" in batched.column("status")
    for a, b in zip(batched, alone):
        if b["status"] == "failed":
            assert a["error"] == b["error"] and "NoEquilibriumError" in a["error"]
            continue
        for c in ("t11.thickness", "t11.g_inner", "t11.r_i", "steady.g_inner", "steady.thickness"):
            assert abs(a[c] / b[c] - 1) < 10 * FAST["run.rtol"], (c, a[c], b[c])
    assert sum(r["status"] == "ok" for r in batched) >= 12


def test_batched_numbers_are_the_same_on_every_executor(batched):
    with ThreadPoolExecutor(2) as pool:
        result = sweep("media-neohookean-kg0.001", BATCH_GRID, executor=pool, overrides=FAST, progress=False,
                       batch_size=3)
    for c, values in _numbers(batched).items():
        np.testing.assert_allclose(result.array(c), values, rtol=1e-12, atol=0, err_msg=c)


class BranchyNeoHookean(NeoHookean):
    """A law that declares a batch parameter but branches on it (``if mu > 5``): it cannot batch."""

    law = "branchy-test"
    batched_calls = 0

    def hessian(self, I):
        BranchyNeoHookean.batched_calls += np.ndim(self.mu) > 0
        if self.mu > 5.0:
            raise AssertionError("unreachable in this test")
        return super().hessian(I)


register_law("elastic", "branchy-test", BranchyNeoHookean)


def test_a_law_that_does_not_batch_falls_back_to_single_runs():
    """The batch raises (the truth value of an array); the variants then run alone and are rows."""
    base = apply_parameters(base_dict("media-neohookean-kg0.001"), FAST)
    base["layers"][0]["elastic"]["law"] = "branchy-test"
    grid = {"mu": [3.0, 3.5, 4.0, 4.5], "K": [20.0, 30.0, 40.0, 50.0]}
    batched = sweep(base, grid, executor="serial", progress=False, batch_size=4)
    assert BranchyNeoHookean.batched_calls > 0                # the batches were tried
    alone = sweep(base, grid, executor="serial", progress=False, batch_size=1)
    assert batched.column("status") == ["ok"] * 16
    for c, values in _numbers(alone).items():
        np.testing.assert_allclose(batched.array(c), values, rtol=1e-12, atol=0, err_msg=c)


def test_an_explicit_batch_size_is_the_task_size(serial, tmp_path):
    """batch_size=4 runs the 4-variant grid as one batch (one shared wall time), within rtol of alone;
    a bad batch_size is refused before anything is written."""
    result = sweep(BASE, GRID, executor="serial", overrides=FAST, progress=False, batch_size=4)
    assert len(set(result.column("wall_s"))) == 1 and len(set(result.column("steps"))) == 1
    for c in ("t11.thickness", "t11.g_inner", "steady.g_inner"):
        np.testing.assert_allclose(result.array(c), serial.array(c), rtol=10 * FAST["run.rtol"], err_msg=c)
    out = tmp_path / "kept"
    sweep(BASE, {"kappa_g": [100.0]}, executor="serial", overrides=FAST, progress=False, out=out)
    before = (out / JSONL).read_text()
    with pytest.raises(InvalidInputError, match="batch_size must be a whole number >= 1"):
        sweep(BASE, GRID, executor="serial", overrides=FAST, progress=False, out=out, resume=False, batch_size=0)
    assert (out / JSONL).read_text() == before


def test_default_tasks_are_at_least_eight_and_at_most_a_hundred_variants():
    """Under 16 variants each runs alone; then at least 8 tasks of up to 100; a given size is exact."""
    sizes = {n: task_size(n) for n in (1, 8, 15, 16, 17, 40, 799, 800, 1000, 5000)}
    assert sizes == {1: 1, 8: 1, 15: 1, 16: 2, 17: 2, 40: 5, 799: 99, 800: 100, 1000: 100, 5000: 100}
    for n, size in sizes.items():
        assert size == 1 or -(-n // size) >= 8
    assert task_size(15, 7) == 7 and task_size(1000, 1) == 1


def test_default_workers_follow_the_affinity_mask(monkeypatch):
    """Under taskset or a container cpuset the default pool is as large as the CPUs allowed."""
    import os
    if not hasattr(os, "sched_getaffinity"):
        pytest.skip("no affinity masks on this system")
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {3})
    assert usable_cpus() == 1
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 5})
    assert usable_cpus() == 3


# ------------------------------------------------------------------------------ worker processes
def test_pool_workers_use_one_blas_thread():
    """threadpoolctl limits every BLAS and OpenMP library a worker has loaded to one thread."""
    from threadpoolctl import threadpool_info

    pool, owned = make_executor("process", 2, 2)
    try:
        infos = [f.result() for f in [pool.submit(threadpool_info) for _ in range(4)]]
    finally:
        pool.shutdown()
    libraries = [lib for info in infos for lib in info]
    assert libraries and all(lib["num_threads"] == 1 for lib in libraries), libraries


def _children(pid) -> list[int]:
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry))
    return found


def _running(pid) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads the process table in /proc")
def test_pool_workers_exit_when_the_sweep_is_killed(tmp_path):
    """SIGKILL of ``biogrowth sweep --workers 2``: its workers exit too, and a caller reading the
    sweep's stdout sees the end of it (the workers held it open, idle, for minutes)."""
    values = ",".join(f"{1 + k / 1000:.4f}" for k in range(400))
    proc = subprocess.Popen([sys.executable, "-m", "biogrowth.cli", "sweep", BASE, "--param", f"kappa_g={values}",
                             "--workers", "2", "--batch-size", "1", "--out", str(tmp_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    workers = []
    try:
        deadline = time.monotonic() + 120               # running: the first task's row is written
        while not ((tmp_path / JSONL).exists() and (tmp_path / JSONL).stat().st_size) and proc.poll() is None \
                and time.monotonic() < deadline:
            time.sleep(0.05)
        workers = _children(proc.pid)
        assert len(workers) == 2 and proc.poll() is None, "the sweep's pool did not start"
        proc.send_signal(signal.SIGKILL)
        reader = threading.Thread(target=proc.stdout.read, daemon=True)
        reader.start()
        reader.join(timeout=30)
        assert not reader.is_alive(), "stdout stayed open after the sweep was killed"
        deadline = time.monotonic() + 30
        while any(_running(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not any(_running(w) for w in workers), "pool workers outlived the sweep"
    finally:
        for pid in [proc.pid] + [w for w in workers if _running(w)]:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        proc.wait()


# ------------------------------------------------------------------------------ wrong input, whole or in part
def test_a_sweep_wrong_as_a_whole_is_refused_before_its_first_variant(tmp_path, capsys):
    """Values set in every variant that break the base scene: one error, nothing run or written."""
    counting = Counting()
    for overrides, words in (({"run.end_time": 11.0}, "run.output_times must lie in [0, end_time = 11]"),
                             ({"run.end_time": "abc"}, "run.end_time: must be a number; got 'abc'")):
        with pytest.raises(InvalidInputError, match=r"make the base scene invalid: " + words.replace("[", r"\[")):
            sweep(BASE, {"kappa_g": [1.0, 2.0]}, executor=counting, overrides=overrides, out=tmp_path / "o")
    assert counting.calls == 0 and not (tmp_path / "o").exists()
    from biogrowth.cli import main
    for value in ("11", "abc"):
        assert main(["sweep", BASE, "--param", "kappa_g=1,2", "--set", f"run.end_time={value}",
                     "--out", str(tmp_path / "cli"), "--workers", "1"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "make the base scene invalid" in err and "run.end_time" in err
    assert not (tmp_path / "cli").exists()


def test_wrong_sweep_arguments_are_input_errors(tmp_path):
    """A file as ``out``, a folder that cannot be made, a step that is not a number."""
    afile = tmp_path / "afile"
    afile.write_text("mine\n")
    for out, words in ((afile, "is a file, not a folder"), (afile / "sub", "cannot be created")):
        with pytest.raises(InvalidInputError, match=words):
            sweep(BASE, {"kappa_g": [1.0]}, executor="serial", overrides=FAST, out=out)
    assert afile.read_text() == "mine\n"
    for step, words in (("x", "sensitivity_step must be a number; got 'x'"), (0.0, "sensitivity_step must be > 0 and < 1; got 0"),
                        (1.5, "sensitivity_step must be > 0 and < 1; got 1.5"), (float("nan"), "must be a finite number")):
        with pytest.raises(InvalidInputError, match=words):
            sweep(BASE, {"kappa_g": [1.0]}, executor="serial", overrides=FAST, sensitivities=True,
                  sensitivity_step=step)


def test_a_damaged_line_in_sweep_jsonl_is_run_again(tmp_path):
    """Bytes that are not UTF-8 (a disk error, another program) spoil their line only."""
    samples = [{"kappa_g": v} for v in (100.0, 1.0)]
    first = sweep(BASE, samples, executor="serial", out=tmp_path, overrides=FAST, progress=False)
    lines = (tmp_path / JSONL).read_bytes().splitlines(keepends=True)
    (tmp_path / JSONL).write_bytes(lines[0] + b'{"key": "\xff\xfe", "row": {}}\n' + lines[1][:20] + b"\xff")
    counting = Counting()
    again = sweep(BASE, samples, executor=counting, out=tmp_path, overrides=FAST, progress=False)
    assert counting.calls == 1 and again.skipped == 1
    assert again.column("t11.thickness") == first.column("t11.thickness")
    assert len(SweepResult.read(tmp_path)) == 2
