"""Laws from installed packages (the ``biogrowth.laws`` entry-point group), and every problem of a
scene reported at once."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

import biogrowth as bg
from biogrowth.studies import base_dict

PACKAGE = '''
from biogrowth import NeoHookean


class DoubledNeoHookean(NeoHookean):
    """A neo-Hookean matrix of twice the shear modulus (a stand-in for a user's own law)."""

    law = "doubled-neo-hookean"

    def __init__(self, mu: float):
        super().__init__(mu=2 * mu)

    def parameters(self):
        return {"mu": self.mu / 2}


NOT_A_LAW = 42
'''
ENTRY_POINTS = """
[biogrowth.laws]
doubled-neo-hookean = biogrowth_dummy_laws:DoubledNeoHookean
not-a-law = biogrowth_dummy_laws:NOT_A_LAW
missing-law = biogrowth_dummy_laws:Nowhere
"""


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """A folder of installed packages, as pip lays one out: the module and its .dist-info metadata."""
    site = tmp_path_factory.mktemp("site")
    (site / "biogrowth_dummy_laws.py").write_text(PACKAGE)
    info = site / "biogrowth_dummy_laws-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: biogrowth-dummy-laws\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(ENTRY_POINTS)
    (info / "top_level.txt").write_text("biogrowth_dummy_laws\n")
    return site


def _scene(tmp_path, law):
    scene = base_dict("media-neohookean-kg0.001")
    scene["layers"][0]["elastic"] = {"law": law, "mu": 1.5}
    scene["run"].update(end_time=11.0, output_times=[11.0], nodes_per_layer=5, rtol=1e-4, steady_state=False)
    path = tmp_path / f"{law}.json"
    path.write_text(json.dumps(scene))
    return path


def _cli(site, *args):
    return subprocess.run([sys.executable, "-m", "biogrowth.cli", "--no-progress", *map(str, args)],
                          env={"PYTHONPATH": str(site), "PATH": ""}, capture_output=True, text=True, timeout=300)


def test_an_installed_packages_law_works_in_scene_files_and_the_cli(site, tmp_path):
    scene = _scene(tmp_path, "doubled-neo-hookean")
    check = _cli(site, "check", scene)
    assert check.returncode == 0, check.stderr
    run = _cli(site, "run", scene, "--out", tmp_path / "out")
    assert run.returncode == 0, run.stderr
    # the law really is the package's: mu = 1.5 doubled is the built-in law at mu = 3
    plain = bg.run_scene(json.loads(_scene(tmp_path, "neo-hookean").read_text().replace('"mu": 1.5', '"mu": 3.0')))
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["outputs"][-1]["r_i"] == pytest.approx(plain["outputs"][-1]["r_i"], rel=1e-12)
    code = ("import biogrowth.registry as r, biogrowth_dummy_laws as d; "
            "assert r.laws('elastic')['doubled-neo-hookean'] is d.DoubledNeoHookean")
    assert subprocess.run([sys.executable, "-c", code], env={"PYTHONPATH": str(site)}).returncode == 0


def test_a_broken_declaration_is_said_by_the_scene_that_uses_it(site, tmp_path):
    for law, words in (("not-a-law", "is not a law class"), ("missing-law", "cannot be imported")):
        check = _cli(site, "check", _scene(tmp_path, law))
        assert check.returncode == 2
        line = check.stderr.strip()
        assert "\n" not in line and f"layers.0.elastic.law: {law!r} is declared by an installed package" in line
        assert words in line and "biogrowth-dummy-laws" in line
    assert _cli(site, "check", "media-hgo-kg0.001").returncode == 0         # other scenes are unaffected


def test_every_problem_of_a_scene_is_reported_at_once():
    scene = base_dict("fig6-two-layers")
    scene["layers"][0]["elastic"]["mu"] = -1
    scene["layers"][1]["elastic"]["k22"] = 1.0
    scene["layers"][1]["dissipation"]["K"] = 0
    scene["run"]["rtol"] = 2
    scene["run"]["end_tme"] = 3
    with pytest.raises(bg.InvalidInputError) as caught:
        bg.load_scene(scene)
    err = caught.value
    text = str(err)
    assert text.startswith("invalid scene: 5 problems: (1) ") and "\n" not in text
    keys = ["run.rtol", "run.end_tme", "layers.0.elastic.mu", "layers.1.elastic.k22", "layers.1.dissipation.K"]
    assert [p.split(":")[0].split(" ")[0] for p in err.problems] == keys
    assert "did you mean 'end_time'" in text and "did you mean 'k2'" in text and "must be > 0" in text
    del scene["run"]["end_tme"]
    scene["run"]["rtol"] = 1e-6                        # the schema holds: the laws' problems, all of them
    with pytest.raises(bg.InvalidInputError, match=r"^invalid scene: 3 problems: \(1\) layers\.0\.elastic\.mu"):
        bg.load_scene(scene)
    scene["layers"][1]["elastic"].pop("k22")
    scene["layers"][1]["dissipation"]["K"] = 30.0      # one problem: the message as it always was
    with pytest.raises(bg.InvalidInputError) as caught:
        bg.load_scene(scene)
    assert str(caught.value).startswith("invalid scene: layers.0.elastic.mu must be > 0 kPa; got -1 kPa")
    assert caught.value.problems == [str(caught.value).removeprefix("invalid scene: ")]


def test_the_command_line_reports_every_problem_on_one_line(tmp_path, capsys):
    from biogrowth.cli import main

    scene = base_dict("fig6-two-layers")
    scene["layers"][0]["elastic"]["mu"] = -1            # a law's constructor says the first rule it finds
    scene["layers"][1]["elastic"]["k1"] = -2
    scene["growth"]["onset_time"] = "ten"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(scene))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "3 problems" in err
    for key in ("growth.onset_time", "layers.0.elastic.mu", "layers.1.elastic.k1"):
        assert key in err, textwrap.shorten(err, 300)
