"""Notebooks: plots show inline in a real kernel (nbclient) and keep showing after biogrowth has
plotted; the teaching notebooks in docs/notebooks run top to bottom; the explorer's sliders
redraw headless.

The notebooks are independent, so they are started together (one subprocess each, each with
its own kernel) and every test waits for its own.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "docs" / "notebooks").glob("*.ipynb"))
TIMEOUT_S = 300
#: execute the notebook argv[1] in the folder argv[2], write it with its outputs to argv[3]
RUNNER = """
import sys, nbformat, nbclient
nb = nbformat.read(sys.argv[1], as_version=4)
try:
    nbclient.NotebookClient(nb, timeout=240, kernel_name="python3",
                            resources={"metadata": {"path": sys.argv[2]}}).execute()
finally:
    nbformat.write(nb, sys.argv[3])
"""

INLINE = [
    "import biogrowth as bg\n"
    "sc = bg.load_scene('media-hgo-kg0.001')\n"
    "sim = bg.Simulation(sc.artery, sc.protocol, homeostatic_time=5, onset_time=10, nodes_per_layer=5, rtol=1e-4,\n"
    "                    output_times=[5, 10, 20])\n"
    "history = sim.run(20)",
    "history.plot();",
    "import matplotlib.pyplot as plt\nplt.plot([0, 1], [1, 0]);",
    "history",
    "import matplotlib\nprint(matplotlib.get_backend())",
    "import tqdm.notebook\nfrom biogrowth.progress import progress_bar\nbar = progress_bar(3, 'sweep')\n"
    "print(isinstance(bar, tqdm.notebook.tqdm), bar.disable)",
]


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """Start every notebook (and the inline-plot one) at once; ``executed(name)`` waits for one."""
    folder = tmp_path_factory.mktemp("notebooks")
    inline = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in INLINE])
    nbformat.write(inline, folder / "inline.ipynb")
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}       # the kernel's own (inline) backend
    started = {}
    for path in [folder / "inline.ipynb"] + NOTEBOOKS:
        work = folder / path.stem
        work.mkdir()
        started[path.stem] = (subprocess.Popen([sys.executable, "-c", RUNNER, str(path), str(work),
                                                str(work / "executed.ipynb")], cwd=work, env=env,
                                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True), work)
    done = {}

    def result(stem):
        if stem not in done:
            proc, work = started[stem]
            out, _ = proc.communicate(timeout=TIMEOUT_S)
            nb = nbformat.read(work / "executed.ipynb", as_version=4) if (work / "executed.ipynb").exists() else None
            done[stem] = proc.returncode, out, nb
        return done[stem]

    yield result
    for proc, _ in started.values():
        if proc.poll() is None:
            proc.kill()


def _kinds(cell):
    return {kind for output in cell.outputs for kind in output.get("data", {})}


def test_plots_show_inline_after_history_plot_and_after_plain_pyplot(executed):
    code, out, nb = executed("inline")
    assert code == 0, out[-3000:]
    cells = nb.cells
    assert "image/png" in _kinds(cells[1]), "History.plot() showed no figure"
    assert sum("image/png" in o.get("data", {}) for o in cells[1].outputs) == 1       # once, not twice
    assert "image/png" in _kinds(cells[2]), "a plain plt.plot after History.plot() showed no figure"
    assert "text/html" in _kinds(cells[3]) and "last state" in cells[3].outputs[0]["data"]["text/html"]
    assert "inline" in cells[4].outputs[0]["text"]                          # the backend is the notebook's
    assert cells[5].outputs[-1]["text"].split() == ["True", "False"]        # a widget bar, shown


def test_there_are_teaching_notebooks():
    names = {p.stem for p in NOTEBOOKS}
    assert len(names) >= 7 and any("explorer" in n for n in names)
    for path in NOTEBOOKS:
        nb = nbformat.read(path, as_version=4)
        first = nb.cells[0].source
        assert first.startswith("# ") and "**Learning goal.**" in first, path.name
        hidden = [c for c in nb.cells if c.cell_type == "code" and c.metadata.get("jupyter", {}).get("source_hidden")]
        assert hidden and all("solution" in c.metadata.get("tags", []) for c in hidden), path.name
        assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), f"{path.name} is stored run"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs_top_to_bottom(executed, path):
    code, out, nb = executed(path.stem)
    assert code == 0, f"{path.name} failed:\n{out[-4000:]}"
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors


def test_explorer_sliders_redraw_headless():
    pytest.importorskip("ipywidgets")
    from biogrowth.explorer import SLIDERS, Explorer

    explorer = Explorer("media-hgo-kg0.001")
    sliders = explorer.sliders()
    assert set(sliders) == set(SLIDERS)
    growth, hoop = explorer.axes
    before = growth.get_lines()[0].get_ydata()[-1]
    sliders["kappa_g"].value = 10.0                       # a stiffer growth energy: less growth
    after = growth.get_lines()[0].get_ydata()[-1]
    assert explorer.values["kappa_g"] == 10.0 and after < before
    assert after == pytest.approx(explorer.history["g"][-1, 0])
    for name, value in (("dp0_fraction", 0.5), ("fiber_angle", 60.0), ("k2", 0.1)):
        old = explorer.history["g"][-1, 0]
        sliders[name].value = value
        assert explorer.history["g"][-1, 0] != old, name
        assert f"{name} = {value:g}" in explorer.fig._suptitle.get_text()
    assert hoop.get_lines() and len(explorer.fig.axes) == 3        # the two panels and one colour bar
    widget = explorer.widget()
    assert type(widget).__name__ == "VBox"
    kept = growth.get_lines()[0].get_ydata().copy()
    assert explorer.update(k2=-1.0) is None                       # a value the law refuses: said, not raised
    assert "InvalidInputError" in explorer.message and "k2" in explorer.message
    assert (growth.get_lines()[0].get_ydata() == kept).all()      # the last good curves stay
