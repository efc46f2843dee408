"""The command line under failure: exit codes, one line on stderr, nothing partial, nothing lost.

* exit 0 success, 2 invalid input, 3 no equilibrium or failed solve, 1 anything else (with a
  hint to rerun with --debug), 130 interrupted/terminated;
* a failed run saves ``history-partial.npz``/``.csv`` and never leaves a ``summary.json``;
* a run removes an earlier run's outputs when it starts; invalid input touches nothing;
* a run killed part-way leaves only complete files (temporary files are hidden and cleaned by
  the next run).
"""
import copy
import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

import biogrowth as bg
from biogrowth import cli
from biogrowth.files import OutputFolder, atomic_text, atomic_write

from test_fuzz import BASE

TESTS = Path(__file__).parent
PNG_END = b"IEND\xaeB`\x82"
KNOWN = set(cli.OUTPUTS) | set(cli.PARTIAL)


def run_cli(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "biogrowth.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout)


def start_cli(*args):
    return subprocess.Popen([sys.executable, "-m", "biogrowth.cli", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def one_line(stderr):
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    return lines[0]


def write_scene(path, scene):
    path.write_text(yaml.safe_dump(scene))
    return path


def wait_until(condition, timeout=120.0, poll=0.005):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(poll)
    return False


def assert_complete(out: Path):
    """Every visible file in ``out`` is one of ours and complete; returns the names present."""
    names = {p.name for p in out.iterdir() if not p.name.startswith(".")}
    assert names <= KNOWN, names - KNOWN
    for stem in ("history", "history-partial"):
        if f"{stem}.npz" in names:
            h = bg.History.load(out / f"{stem}.npz")
            assert len(h) > 0
            for name in h.names():
                assert np.all(np.isfinite(h[name])), name
        if f"{stem}.csv" in names:
            text = (out / f"{stem}.csv").read_text()
            assert text.endswith("\n")
            rows = np.loadtxt(out / f"{stem}.csv", delimiter=",", skiprows=1, ndmin=2)
            assert rows.shape[1] == len(text.splitlines()[0].split(","))
            if f"{stem}.npz" in names:
                assert rows.shape[0] == len(bg.History.load(out / f"{stem}.npz"))
    if "growth.png" in names:
        data = (out / "growth.png").read_bytes()
        assert data.startswith(b"\x89PNG\r\n\x1a\n") and data.endswith(PNG_END)
    if "summary.json" in names:
        summary = json.loads((out / "summary.json").read_text())
        assert summary["outputs"] and "solver" in summary
        assert {"history.npz", "history.csv", "growth.png"} <= names     # summary.json is written last
    return names


def hidden(out: Path):
    """Hidden files in ``out`` but the record of what biogrowth wrote there (OutputFolder.MANIFEST)."""
    return sorted(p.name for p in out.iterdir() if p.name.startswith(".") and p.name != OutputFolder.MANIFEST)


@pytest.fixture
def base_yaml(tmp_path):
    return write_scene(tmp_path / "base.yaml", copy.deepcopy(BASE))


# ---------------------------------------------------------------------------- exit codes
def test_success_writes_complete_outputs_quietly(tmp_path, base_yaml):
    out = tmp_path / "out"
    proc = run_cli("run", base_yaml, "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""                                  # no warnings, no noise
    assert assert_complete(out) == set(cli.OUTPUTS) and hidden(out) == []
    mask = os.umask(0)
    os.umask(mask)
    for name in cli.OUTPUTS:                                  # permissions as for any new file
        assert (out / name).stat().st_mode & 0o777 == 0o666 & ~mask


def test_invalid_scene_exits_2_with_one_line_and_touches_nothing(tmp_path, base_yaml):
    out = tmp_path / "out"
    assert run_cli("run", base_yaml, "--out", out).returncode == 0
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    bad = copy.deepcopy(BASE)
    bad["layers"][0]["elastic"]["mu"] = float("nan")
    proc = run_cli("run", write_scene(tmp_path / "bad.yaml", bad), "--out", out)
    assert proc.returncode == 2
    line = one_line(proc.stderr)
    assert line.startswith("biogrowth: error: invalid scene: layers.0.elastic.mu must be a finite number; got nan")
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before


@pytest.mark.parametrize("content, message", [
    ("name: [unclosed\n", "is not valid YAML"),
    ("[" * 3000 + "]" * 3000 + "\n", "nested more than 20 levels deep"),
    ("x" * 1_000_001, "scene files are at most 1000000 bytes"),
    ("- just\n- a list\n", "must be a mapping"),
], ids=["yaml-syntax", "deep", "huge", "list"])
def test_bad_files_exit_2_with_one_line(tmp_path, content, message):
    path = tmp_path / "bad.yaml"
    path.write_text(content)
    proc = run_cli("run", path, "--out", tmp_path / "out")
    assert proc.returncode == 2 and message in one_line(proc.stderr)
    assert not (tmp_path / "out" / "summary.json").exists()


@pytest.mark.parametrize("args, message", [
    (["rn", "x"], "invalid choice: 'rn'"),
    (["run"], "the following arguments are required: scene"),
    (["check", "no-such-scene"], "neither a file nor a built-in scene"),
])
def test_argument_errors_exit_2_with_one_line(args, message):
    proc = run_cli(*args)
    assert proc.returncode == 2 and message in one_line(proc.stderr)


def test_out_must_be_a_folder(tmp_path, base_yaml):
    target = tmp_path / "file"
    target.write_text("keep me")
    proc = run_cli("run", base_yaml, "--out", target)
    assert proc.returncode == 2 and "is a file, not a folder" in one_line(proc.stderr)
    assert target.read_text() == "keep me"


def test_limit_point_exits_3_names_both_pressures_and_saves_the_history(tmp_path, base_yaml):
    out = tmp_path / "out"
    assert run_cli("run", base_yaml, "--out", out).returncode == 0          # an earlier, complete run
    proc = run_cli("run", "media-neohookean-literal", "--out", out)
    assert proc.returncode == 3
    line = one_line(proc.stderr)
    assert line.startswith("biogrowth: error: no equilibrium at t = 5: the internal pressure 1.2 kPa exceeds "
                           "the largest reachable pressure 0.936")
    # the limit point is found before any time is spent (Simulation.check_reachable)
    assert "history-partial.npz" in line and "up to t = 0 (1 state)" in line
    assert assert_complete(out) == set(cli.PARTIAL)          # the earlier run's outputs are gone
    h = bg.History.load(out / "history-partial.npz")
    assert h.t[-1] == 0.0 and "1.2 kPa" in h.meta["failed"]["error"] and h.meta["failed"]["time"] == 5.0


def test_solver_failure_exits_3_and_saves_the_history(tmp_path):
    """A law that breaks part-way (tests/test_errors.py's brittle-test law) through the real CLI."""
    out = tmp_path / "out"
    scene = tmp_path / "brittle.yaml"
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import test_errors; from biogrowth.cli import main; "
            "sys.exit(main(['run', sys.argv[2], '--out', sys.argv[3]]))")
    import test_errors
    write_scene(scene, test_errors.brittle_scene())
    proc = subprocess.run([sys.executable, "-c", code, str(TESTS), str(scene), str(out)], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 3, proc.stderr
    line = one_line(proc.stderr)
    assert line.startswith("biogrowth: error: ") and "history-partial.npz" in line
    assert assert_complete(out) == set(cli.PARTIAL)
    assert bg.History.load(out / "history-partial.npz").t[-1] > 1.0          # growth had started


def test_a_successful_rerun_clears_an_earlier_failure(tmp_path, base_yaml):
    out = tmp_path / "out"
    assert run_cli("run", "media-neohookean-literal", "--out", out).returncode == 3
    assert assert_complete(out) == set(cli.PARTIAL)
    assert run_cli("run", base_yaml, "--out", out).returncode == 0
    assert assert_complete(out) == set(cli.OUTPUTS)


def test_debug_adds_the_traceback_and_keeps_the_exit_code(tmp_path):
    proc = run_cli("--debug", "run", "media-neohookean-literal", "--out", tmp_path / "out")
    assert proc.returncode == 3
    assert "Traceback (most recent call last)" in proc.stderr and "NoEquilibriumError" in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith("biogrowth: error: no equilibrium at t = 5")


def test_a_bug_exits_1_with_one_line_and_a_hint(monkeypatch, capsys):
    import biogrowth.scene

    def broken(source):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(biogrowth.scene, "load_scene", broken)
    assert cli.main(["check", "anything"]) == 1
    line = one_line(capsys.readouterr().err)
    assert line.startswith("biogrowth: internal error: ZeroDivisionError: division by zero")
    assert "rerun with --debug" in line
    assert cli.main(["--debug", "check", "anything"]) == 1
    assert "Traceback (most recent call last)" in capsys.readouterr().err


def test_atomic_write_leaves_nothing_when_the_writer_fails(tmp_path):
    target = tmp_path / "summary.json"
    target.write_text('{"old": true}')

    def failing(path):
        Path(path).write_text('{"trunc')
        raise OSError("disk full")

    with pytest.raises(OSError):
        atomic_write(target, failing)
    assert json.loads(target.read_text()) == {"old": True} and hidden(tmp_path) == []


def test_sweep_files_get_normal_permissions(tmp_path):
    """The atomic writer shared by the CLI and the sweeps gives a file the mode of a normal one."""
    old = os.umask(0o022)
    try:
        atomic_text(tmp_path / "table.csv", "a,b\n")
        (tmp_path / "plain.csv").write_text("a,b\n")
    finally:
        os.umask(old)
    mode = lambda name: stat.S_IMODE((tmp_path / name).stat().st_mode)  # noqa: E731
    assert mode("table.csv") == mode("plain.csv") == 0o644


# ---------------------------------------------------------------------------- killed part-way
def test_terminated_part_way_leaves_only_complete_files(tmp_path, base_yaml):
    """SIGTERM ~1 s into fig5-kappa-step: exit 130, one line, the history so far saved, no temp files."""
    out = tmp_path / "out"
    assert run_cli("run", base_yaml, "--out", out).returncode == 0          # an earlier, complete run
    proc = start_cli("run", "fig5-kappa-step", "--out", out)
    try:
        assert wait_until(lambda: not (out / "summary.json").exists())     # the run has started
        time.sleep(1.0)
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    names = assert_complete(out)
    assert hidden(out) == []
    if proc.returncode == 0:                                                # finished first: a fast machine
        assert names == set(cli.OUTPUTS)
        return
    assert proc.returncode == 130, stderr
    line = one_line(stderr)
    assert line.startswith("biogrowth: terminated; the history up to t = ")
    assert names == set(cli.PARTIAL)


def test_terminated_while_solving_exits_130_with_the_history_so_far(tmp_path):
    """A run slow on purpose (RK45 on the stiff gradient scene: thousands of steps): SIGTERM mid-solve."""
    out = tmp_path / "out"
    scene = tmp_path / "slow.yaml"
    slow = bg.load_scene("fig7-gradient").to_dict()
    slow["run"].update(method="RK45", rtol=1e-9, nodes_per_layer=32)
    write_scene(scene, slow)
    proc = start_cli("run", scene, "--out", out)
    try:
        assert wait_until(lambda: (out / "summary.json").parent.exists())
        time.sleep(4.0)                                                      # imports done, solving
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    assert one_line(stderr).startswith("biogrowth: terminated; the history up to t = ")
    assert assert_complete(out) == set(cli.PARTIAL) and hidden(out) == []
    assert bg.History.load(out / "history-partial.npz").t[-1] < 20.0


@pytest.mark.parametrize("moment", ["history.npz written", "growth.png being written"])
def test_killed_hard_leaves_only_complete_visible_files(tmp_path, base_yaml, moment):
    """SIGKILL (no clean-up possible) while outputs are being written: what is visible is complete."""
    out = tmp_path / "out"
    proc = start_cli("run", "fig5-kappa-step", "--out", out)
    try:
        if moment == "history.npz written":
            reached = wait_until(lambda: (out / "history.npz").exists())
        else:
            reached = wait_until(lambda: out.exists() and any(out.glob(".growth.png.*")))
        proc.kill()
        proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert reached, "the run never reached the moment to kill it"
    names = assert_complete(out)
    assert "summary.json" not in names or names == set(cli.OUTPUTS)
    assert all(name.startswith(".") for name in hidden(out))                # leftovers are hidden temp files
    # the next run clears the leftovers of the killed one
    assert run_cli("run", base_yaml, "--out", out).returncode == 0
    assert assert_complete(out) == set(cli.OUTPUTS) and hidden(out) == []
