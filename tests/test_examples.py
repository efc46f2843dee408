"""Every script in examples/ runs as written, writing only into the folder it is given.

The scripts are independent, so they are started together (one subprocess each) and every test
waits for its own; the last test checks that none of them wrote into the repository.
"""
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
TIMEOUT_S = 300


SKIP = {".git", "__pycache__", ".hypothesis", ".pytest_cache", ".benchmarks"}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    start = time.time()
    started = {}
    for script in EXAMPLES:
        out = tmp_path_factory.mktemp(script.stem) / "out"
        proc = subprocess.Popen([sys.executable, str(script), str(out)], cwd=ROOT,
                                env=dict(os.environ, MPLBACKEND="Agg"), stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        started[script.stem] = proc, out
    done = {}

    def result(stem):
        if stem not in done:
            proc, out = started[stem]
            stdout, stderr = proc.communicate(timeout=TIMEOUT_S)
            done[stem] = proc.returncode, stdout, stderr, out
        return done[stem]

    result.start = start
    yield result
    for proc, _ in started.values():
        if proc.poll() is None:
            proc.kill()


def test_there_are_examples():
    assert {"quickstart", "new_law", "two_layer", "parameter_study"} <= {p.stem for p in EXAMPLES}


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs(runs, script):
    code, stdout, stderr, out = runs(script.stem)
    assert code == 0, f"{script.name} failed (exit {code}):\n{stdout}\n{stderr}"
    assert stdout.strip(), f"{script.name} printed nothing"
    written = list(out.iterdir())
    assert written and all(p.stat().st_size > 0 for p in written), f"{script.name} wrote nothing into {out}"


def test_examples_write_nothing_into_the_repository(runs):
    """No file named like an example's output appeared anywhere in the repository during the runs."""
    names = set()
    for script in EXAMPLES:
        out = runs(script.stem)[3]                     # waits for the script
        names |= {p.name for p in out.iterdir()} if out.exists() else set()
    assert names
    strays = [p for p in ROOT.rglob("*") if p.name in names and not SKIP & set(p.parts)
              and p.stat().st_mtime >= runs.start - 1]
    assert not strays, f"examples wrote into the repository: {strays}"
