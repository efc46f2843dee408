"""The paper's figures: every figure draws from the scenes it declares, and writes a PNG."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

import biogrowth as bg  # noqa: E402
from biogrowth.figures import FIGURES, make_figures, scenes_of  # noqa: E402
from biogrowth.scene import builtin_scenes, load_scene  # noqa: E402


@pytest.fixture(scope="module")
def short_history():
    scene = load_scene("media-hgo-kg0.001")
    sim = bg.Simulation(scene.artery, scene.protocol, homeostatic_time=5.0, onset_time=10.0,
                        nodes_per_layer=6, rtol=1e-4, output_times=[5.0, 10.0, 20.0])
    return sim.run(20.0)


@pytest.mark.parametrize("figure", sorted(FIGURES))
def test_figure_uses_only_its_declared_builtin_scenes(figure, short_history):
    asked = []

    def run(name):
        asked.append(name)
        return short_history

    fig = FIGURES[figure](run)
    plt.close(fig)
    assert set(asked) == set(scenes_of(figure))
    # a built-in scene, or one grown in given directions: "scene@r,t,z" (MODEL.md §11)
    assert {name.partition("@")[0] for name in asked} <= set(builtin_scenes())
    for ax in fig.axes:     # every panel's axes are labelled (on it or on a panel sharing the axis)
        bar = getattr(ax, "_colorbar", None)
        if bar is not None:                  # a colour bar: labelled along its long side, with units
            label = bar.ax.get_ylabel() if bar.orientation == "vertical" else bar.ax.get_xlabel()
            assert "(" in label, (figure, "colour bar")
            continue
        xs = [a.get_xlabel() for a in ax.get_shared_x_axes().get_siblings(ax)]
        ys = [a.get_ylabel() for a in ax.get_shared_y_axes().get_siblings(ax)]
        assert any(xs) and any(ys), (figure, ax.get_title())
        assert all("(" in label for label in xs + ys if label), "labels carry units"


def test_make_figures_writes_pngs(tmp_path):
    written = make_figures(tmp_path, ["fig5", "fig6"], report=lambda *_: None, workers=1)
    assert [p.name for p in written] == ["fig5.png", "fig6.png"]
    assert all(p.stat().st_size > 10_000 for p in written)
