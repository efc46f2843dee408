"""The output folder and the signals of ``biogrowth run`` (issue 19, classes 3 and 4).

* ``--out`` must name a folder (an empty or blank one would be the current folder);
* biogrowth removes only files it wrote (a record in the folder), and refuses a folder holding
  one of its output names that it did not write, before touching anything;
* one command writes a folder at a time: two runs into one folder never mix (the second is
  refused while the first holds it);
* Ctrl-C or SIGTERM while the command still imports is one line and exit 130, and a second
  signal during the clean-up does not stop the history from being saved and named;
* an I/O error (``ulimit -f``) names the file.
"""
import copy
import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import biogrowth as bg
from biogrowth import cli
from biogrowth.files import OutputFolder

from test_cli_robust import assert_complete, hidden, one_line, run_cli, start_cli, wait_until, write_scene
from test_fuzz import BASE


@pytest.fixture
def base_yaml(tmp_path):
    return write_scene(tmp_path / "base.yaml", copy.deepcopy(BASE))


# ---------------------------------------------------------------------------- which folder, whose files
@pytest.mark.parametrize("out", ["", "   ", "\t"])
def test_an_empty_out_is_refused_and_the_current_folder_untouched(tmp_path, base_yaml, out):
    (tmp_path / "summary.json").write_text("my own")
    (tmp_path / "history.csv").write_text("my own")
    proc = subprocess.run([sys.executable, "-m", "biogrowth.cli", "run", str(base_yaml), "--out", out],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 2 and "--out must name a folder" in one_line(proc.stderr)
    assert (tmp_path / "summary.json").read_text() == (tmp_path / "history.csv").read_text() == "my own"


@pytest.mark.parametrize("name", cli.REMOVED)
def test_a_file_biogrowth_did_not_write_is_never_removed(tmp_path, base_yaml, name):
    out = tmp_path / "out"
    out.mkdir()
    (out / name).write_text("my own")
    proc = run_cli("run", base_yaml, "--out", out)
    assert proc.returncode == 2
    assert f"holds {name}, which biogrowth did not write" in one_line(proc.stderr)
    assert (out / name).read_text() == "my own" and sorted(p.name for p in out.iterdir()) == [name]


def test_an_output_changed_after_the_run_is_no_longer_biogrowths(tmp_path, base_yaml):
    out = tmp_path / "out"
    assert run_cli("run", base_yaml, "--out", out).returncode == 0
    (out / "history.csv").write_text("edited by hand")
    proc = run_cli("run", base_yaml, "--out", out)
    assert proc.returncode == 2 and "holds history.csv, which biogrowth did not write" in one_line(proc.stderr)
    assert (out / "history.csv").read_text() == "edited by hand" and (out / "summary.json").exists()


def test_other_files_in_the_folder_are_left_alone(tmp_path, base_yaml):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("keep")
    (out / ".summary.json.bak").write_text("keep")              # a user's hidden copy, not a temporary file
    (out / ".summary.json.k3j_9x2q.json").write_text("left")    # what a killed atomic write leaves behind
    assert run_cli("run", base_yaml, "--out", out).returncode == 0
    assert (out / ".summary.json.bak").read_text() == "keep" and not (out / ".summary.json.k3j_9x2q.json").exists()
    assert run_cli("run", "media-neohookean-literal", "--out", out).returncode == 3      # a failed re-run
    assert (out / "notes.txt").read_text() == "keep"
    assert {p.name for p in out.iterdir() if not p.name.startswith(".")} == set(cli.PARTIAL) | {"notes.txt"}


def test_a_folder_is_written_by_one_command_at_a_time(tmp_path):
    with OutputFolder(tmp_path / "out", cli.REMOVED):
        with pytest.raises(bg.InvalidInputError, match="is in use by another biogrowth command"):
            with OutputFolder(tmp_path / "out", cli.REMOVED):
                pass
    with OutputFolder(tmp_path / "out", cli.REMOVED):        # released on leaving
        pass


def _consistent(out: Path):
    """The folder holds one run's files: a complete run (summary and history agree) or a failed one."""
    names = assert_complete(out)
    assert names in (set(cli.OUTPUTS), set(cli.PARTIAL)), names
    if names == set(cli.OUTPUTS):
        summary = json.loads((out / "summary.json").read_text())
        history = bg.History.load(out / "history.npz")
        assert summary["solver"]["nodes_per_layer"] == history.meta["nodes_per_layer"]
        assert summary["solver"]["steps"] == history.meta["steps"]
        assert history.t[-1] == summary["outputs"][-1]["t"]
    return names


def test_two_runs_into_one_folder_never_mix(tmp_path):
    """Started together: a run of 6 nodes and one of 9 (which agree on nothing but the names of their
    files), and a failing run beside a complete one. Whatever the order, the folder is one run's."""
    out = tmp_path / "out"
    scenes = []
    for k, nodes in enumerate((6, 9)):
        scene = copy.deepcopy(BASE)
        scene["run"]["nodes_per_layer"] = nodes
        scenes.append(write_scene(tmp_path / f"s{k}.yaml", scene))
    for pair in ([scenes[0], scenes[1]], [scenes[0], "media-neohookean-literal"]):
        procs = [start_cli("run", scene, "--out", out) for scene in pair]
        results = [(p.wait(timeout=300), p.communicate()[1]) for p in procs]
        for code, stderr in results:
            assert code in (0, 2, 3), stderr
            if code == 2:
                assert "is in use by another biogrowth command" in one_line(stderr)
        assert any(code != 2 for code, _ in results)
        _consistent(out)
        assert hidden(out) == []


# ---------------------------------------------------------------------------- signals
def _handlers_installed(pid):
    """True once the process catches SIGTERM (Linux: the SigCgt mask of /proc/PID/status)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    caught = int(next(line.split()[1] for line in status.splitlines() if line.startswith("SigCgt:")), 16)
    return bool(caught >> (signal.SIGTERM - 1) & 1)


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc")
@pytest.mark.parametrize("sig, word", [(signal.SIGTERM, "terminated"), (signal.SIGINT, "interrupted")])
def test_a_signal_while_importing_is_one_line_and_exit_130(tmp_path, base_yaml, sig, word):
    """The handlers are in place before the heavy imports (numpy, scipy, pydantic: a second or more)."""
    out = tmp_path / "out"
    proc = start_cli("run", base_yaml, "--out", out)
    try:
        assert wait_until(lambda: _handlers_installed(proc.pid), timeout=60, poll=0.001)
        proc.send_signal(sig)
        _, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    if proc.returncode == 0:                                 # imports were done already: a fast machine
        return
    assert proc.returncode == 130, stderr
    assert one_line(stderr).startswith(f"biogrowth: {word}")
    assert not out.exists() or assert_complete(out) <= set(cli.PARTIAL)


def test_a_signal_after_the_command_is_done_leaves_its_exit_code():
    """The shutdown resets Python's handlers: a late SIGTERM killed a finished run (-15); now it is ignored.
    (stdout is a pipe, flushed when the process exits: the line read means the command is done.)"""
    for delay in (0.0, 0.003, 0.01, 0.03):
        proc = subprocess.Popen([sys.executable, "-m", "biogrowth.cli", "scenes"], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        proc.stdout.readline()
        time.sleep(delay)
        try:
            proc.send_signal(signal.SIGTERM)
        except ProcessLookupError:                          # gone already
            pass
        proc.communicate(timeout=60)
        assert proc.returncode == 0, delay


SECOND_SIGNAL = """
import os, signal, sys
import biogrowth as bg
from biogrowth import cli, history

save = history.History.save
def save_and_get_signalled(self, path):          # a second SIGTERM arrives while the history is saved
    os.kill(os.getpid(), signal.SIGTERM)
    save(self, path)
history.History.save = save_and_get_signalled

def first_signal(sim):
    if sim.t > 1.0:
        os.kill(os.getpid(), signal.SIGTERM)
import biogrowth.scene as scene
execute = scene.execute
scene.execute = lambda sc, progress=None: execute(sc, progress=first_signal)
sys.exit(cli.main(["run", sys.argv[1], "--out", sys.argv[2]]))
"""


def test_a_second_sigterm_during_the_save_does_not_stop_it(tmp_path, base_yaml):
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-c", SECOND_SIGNAL, str(base_yaml), str(out)], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 130, proc.stderr
    line = one_line(proc.stderr)
    assert line.startswith("biogrowth: terminated; the history up to t = ") and "history-partial.csv" in line
    assert assert_complete(out) == set(cli.PARTIAL) and hidden(out) == []


# ---------------------------------------------------------------------------- I/O errors
def test_a_file_size_limit_names_the_file(tmp_path, base_yaml):
    out = tmp_path / "out"

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (10_000, 10_000))

    proc = subprocess.run([sys.executable, "-m", "biogrowth.cli", "run", str(base_yaml), "--out", str(out)],
                          capture_output=True, text=True, timeout=300, preexec_fn=limit)
    assert proc.returncode == 1, proc.stderr
    line = one_line(proc.stderr)
    assert line.startswith(f"biogrowth: error: cannot read or write {out / 'history.npz'}: File too large")
    assert "summary.json" not in {p.name for p in out.iterdir()} and hidden(out) == []
