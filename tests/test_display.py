"""What a user sees and takes away (issue 17): reprs and HTML tables, plots that leave the backend alone,
exports with units (DataFrame, xarray, CSV headers, summary.json), the command line's --version
and help."""
from __future__ import annotations

import json

import matplotlib
import numpy as np
import pytest

import biogrowth as bg
from biogrowth.cli import build_parser, main
from biogrowth.export import unit_of, units
from biogrowth.scene import load_scene
from biogrowth.studies import sweep


@pytest.fixture(scope="module")
def two_layer():
    sc = load_scene("fig6-two-layers")
    sim = bg.Simulation(sc.artery, sc.protocol, homeostatic_time=5.0, onset_time=10.0, nodes_per_layer=5,
                        rtol=1e-4, output_times=[5.0, 10.0, 15.0, 20.0])
    return sc, sim, sim.run(20.0)


# ------------------------------------------------------------------------------ objects describe themselves
def test_reprs_are_summaries_not_arrays(two_layer):
    sc, sim, h = two_layer
    last = h.state(len(h) - 1)
    texts = {"scene": repr(sc), "protocol": repr(sc.protocol), "simulation": repr(sim), "history": repr(h),
             "state": repr(last)}
    for what, text in texts.items():
        assert len(text) < 400 and "array(" not in text and " object at 0x" not in text, (what, text)
    assert "fig6-two-layers" in texts["scene"] and "media 0.71-0.97 mm hgo" in texts["scene"]
    assert "kPa" in texts["protocol"] and "5.36" in texts["protocol"] and "held" in texts["protocol"]
    fed = bg.Protocol([[0, 0], [5, 5.36]], {"stretch": 1.0}, pressure_feedback={"exponent": 1.0, "from": 5.0})
    assert "pressure feedback exponent 1 from t = 5" in repr(fed) and "feedback" not in texts["protocol"]
    assert f"t = 20, {sim.steps} steps" in texts["simulation"] and "2 layer(s)" in texts["simulation"]
    assert f"{len(h)} states, t from 0 to 20" in texts["history"] and "media, adventitia" in texts["history"]
    g = last["g"]
    assert f"g_inner={g[0]:.6g}" in texts["state"] and f"thickness={last['thickness']:.6g} mm" in texts["state"]
    assert f"g_inner={g[0]:.6g}" in texts["history"]


def test_html_tables_in_notebooks(two_layer):
    sc, _, h = two_layer
    page = h._repr_html_()
    assert page.startswith("<table>") and "last state" in page and "kPa" in page and "collocation" in page
    assert f"{h.state(len(h) - 1)['thickness']:.6g}" in page
    page = sc._repr_html_()
    assert "adventitia" in page and "k2=0.71" in page and "homeostatic_time 5" in page
    result = sweep("media-hgo-kg0.001", {"kappa_g": [100.0, 1.0]}, executor="serial", progress=False,
                   overrides={"run.end_time": 11.0, "run.output_times": [11.0], "run.nodes_per_layer": 5,
                              "run.rtol": 1e-4})
    page = result._repr_html_()
    assert "2 variants, 0 failed" in page and "t11.thickness [mm]" in page and page.count("<tr>") == 3
    assert "<script" not in bg.History([0.71, 0.97], ["<script>"], [slice(0, 2)])._repr_html_()


# ------------------------------------------------------------------------------ plots belong to the user
def test_plots_return_the_figure_and_leave_the_backend_alone(two_layer):
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    _, _, h = two_layer
    backend = matplotlib.get_backend()
    overview = h.plot()
    assert isinstance(overview, Figure) and len(overview.axes) == 4          # three panels and a colour bar
    fig, ax = plt.subplots()
    assert h.plot("sigma_tt", ax=ax) is fig and h.plot("thickness", "r_i", ax=ax) is fig
    own = bg.plotting.plot_history(h, fig=Figure())                       # drawn on the figure given
    assert own.axes and matplotlib.get_backend() == backend
    for f in (overview, fig):
        for a in f.axes:
            if a.get_label() == "<colorbar>":
                continue
            assert a.get_xlabel() and "(" in a.get_ylabel(), a.get_title()
            legend = a.get_legend()
            assert legend is None or len(legend.get_texts()) > 1              # no one-entry legends
    plt.close("all")


def test_profiles_draw_each_layer_apart_and_colour_time(two_layer):
    import matplotlib.pyplot as plt

    _, _, h = two_layer
    fig = h.plot("sigma_tt", times=[10.0, 15.0, 20.0])
    ax = fig.axes[0]
    lines = ax.get_lines()
    assert len(lines) == 3 * len(h.layers)                                 # one line per layer and time
    interface = h.R[h.slices[0].stop - 1]
    for line in lines:
        R = line.get_xdata()
        assert R.max() <= interface + 1e-12 or R.min() >= interface - 1e-12    # none across the interface
    assert len({tuple(line.get_color()) for line in lines}) == 3             # time by colour
    assert len(fig.axes) == 2 and "time" in fig.axes[1].get_ylabel()         # with its colour bar
    np.testing.assert_allclose(lines[-1].get_ydata(), h.at(20.0, "sigma_tt")[h.slices[-1]])
    growth = h.plot("g_inner", "g_outer").axes[0]
    texts = [t.get_text().strip() for t in growth.texts]
    assert {"normotensive ramp", "hypertensive ramp", "onset"} <= set(texts)
    plt.close("all")


# ------------------------------------------------------------------------------ data out, with units
def test_units_of_output_names():
    assert [unit_of(n) for n in ("p_i", "g_inner", "hoop_outer", "t20.media.thickness", "thickness:media",
                                 "sens[k2].steady.g_inner", "steady.r_i", "wall_s", "no-such")] == \
        ["kPa", "-", "kPa", "mm", "mm", "-", "mm", "s", None]
    assert units(["N", "status"]) == {"N": "kPa mm^2"}


def test_history_to_dataframe_and_xarray(two_layer):
    pytest.importorskip("pandas")
    pytest.importorskip("xarray")
    _, _, h = two_layer
    df = h.to_dataframe()
    assert len(df) == len(h) and df.index.name == "t" and np.array_equal(df.index, h.t)
    np.testing.assert_array_equal(df["thickness:adventitia"], h["thickness:adventitia"])
    assert df.attrs["units"]["p_i"] == "kPa" and df.attrs["units"]["N"] == "kPa mm^2"
    wide = h.to_dataframe(fields=["g"])
    np.testing.assert_array_equal(wide[f"g[{len(h.R) - 1}]"], h["g"][:, -1])
    long = h.to_dataframe(fields=True, form="long")
    assert len(long) == len(h) * len(h.R) and set(long["layer"]) == {"media", "adventitia"}
    np.testing.assert_array_equal(long["sigma_tt"].to_numpy().reshape(len(h), -1), h["sigma_tt"])
    assert long.attrs["units"]["R"] == "mm" and long.attrs["units"]["sigma_tt"] == "kPa"
    with pytest.raises(bg.InvalidInputError, match="not per-node quantities"):
        h.to_dataframe(fields=["thickness"])
    ds = h.to_xarray()
    assert ds["sigma_tt"].dims == ("t", "R") and ds["sigma_tt"].attrs == {"units": "kPa",
                                                                         "description": "hoop Cauchy stress"}
    assert ds["r_i"].attrs["units"] == "mm" and ds["R"].attrs["units"] == "mm"
    assert list(ds["layer"].values[h.slices[1]]) == ["adventitia"] * (h.slices[1].stop - h.slices[1].start)
    np.testing.assert_array_equal(ds["g"].sel(t=20.0).values, h.at(20.0, "g"))
    assert ds.attrs["onset_time"] == 10.0


def test_missing_pandas_is_one_clear_error(two_layer, monkeypatch):
    import builtins

    real = builtins.__import__

    def no_pandas(name, *args, **kw):
        if name.split(".")[0] in ("pandas", "xarray"):
            raise ImportError(f"No module named {name!r}")
        return real(name, *args, **kw)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    import importlib
    monkeypatch.setattr(importlib, "import_module", lambda name: no_pandas(name))
    for call, words in ((lambda: two_layer[2].to_dataframe(), "needs pandas"),
                        (lambda: two_layer[2].to_xarray(), "needs xarray")):
        with pytest.raises(bg.InvalidInputError, match=words + r", which is not installed: pip install"):
            call()


def test_sweep_to_dataframe_in_variant_order():
    pytest.importorskip("pandas")
    fast = {"run.end_time": 11.0, "run.output_times": [11.0], "run.nodes_per_layer": 5, "run.rtol": 1e-4}
    result = sweep("media-neohookean-kg0.001", {"kappa_g": [100.0, 1.0], "K": [30.0, -1.0]}, executor="serial",
                   overrides=fast, progress=False)
    df = result.to_dataframe()
    assert list(df.columns[:3]) == ["kappa_g", "K", "status"] and df.index.name == "variant"
    assert list(df["kappa_g"]) == [100.0, 100.0, 1.0, 1.0] and list(df["status"]) == ["ok", "failed"] * 2
    assert df.attrs["units"]["t11.thickness"] == "mm" and df.attrs["parameters"] == ["kappa_g", "K"]
    np.testing.assert_array_equal(df["t11.thickness"].to_numpy(dtype=float), result.array("t11.thickness"))


def test_units_in_csv_headers_and_summary(tmp_path, two_layer):
    _, _, h = two_layer
    h.to_csv(tmp_path / "h.csv")
    header = (tmp_path / "h.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["t [-]", "p_i [kPa]", "r_i [mm]"] and "thickness:media [mm]" in header
    assert "hoop_inner [kPa]" in header
    rows = np.loadtxt(tmp_path / "h.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(rows[:, 0], h.t)
    assert main(["--no-progress", "run", "media-hgo-kg0.001", "--out", str(tmp_path / "run")]) == 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    keys = set(summary["outputs"][0]) - {"layers"}
    assert keys <= set(summary["units"]) and summary["units"]["hoop_inner"] == "kPa"
    assert summary["units"]["N"] == "kPa mm^2" and summary["units"]["r_o"] == "mm"


# ------------------------------------------------------------------------------ the command line's rough edges
def test_version_and_help_for_every_argument(capsys):
    from importlib.metadata import version

    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0 and capsys.readouterr().out.strip() == f"biogrowth {version('biogrowth')}"
    assert bg.__version__ == version("biogrowth")
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    for name, sub in commands.items():
        for action in sub._actions:
            assert action.help, (name, action.dest)                       # positional arguments too


# ------------------------------------------------------------------------------ named parameter sets
def test_materials_are_the_papers_values_with_their_source():
    """bg.materials gives the values of MODEL.md §9 -- the same as the built-in two-layer scene."""
    scene = load_scene("fig6-two-layers").to_dict()
    for material, layer in zip((bg.materials.RABBIT_CAROTID_MEDIA, bg.materials.RABBIT_CAROTID_ADVENTITIA),
                               scene["layers"]):
        assert layer["name"] == material.name
        assert (layer["inner_radius"], layer["outer_radius"]) == material.radii
        law = material.elastic()
        assert isinstance(law, bg.HGO)
        assert {k: v for k, v in layer["elastic"].items() if k in material.parameters} == \
            {k: (list(v) if isinstance(v, tuple) else v) for k, v in material.parameters.items()}
        assert "MODEL.md §9" in material.source and "Holzapfel" in material.source
        built = material.layer(bg.QuadraticGrowthEnergy(kappa_g=1.0), bg.QuadraticDissipation(K=30.0), k2=0.1)
        assert built.elastic.k2 == 0.1 and built.name == material.name and built.inner_radius == material.radii[0]
    assert set(bg.materials.MATERIALS) == {"rabbit-carotid-media", "rabbit-carotid-adventitia"}
    assert "[Kumar & Yavari" in str(bg.materials.RABBIT_CAROTID_MEDIA)
