"""The documentation cannot drift from the code.

* ``docs/scene-reference.md`` is exactly what ``docs/scripts/scene_reference.py`` generates now,
  and the notes and rules that script adds to the schema are true of the code;
* every relative link (and image) in ``docs/*.md`` and ``README.md`` points to an existing file,
  and every ``#anchor`` to an existing heading;
* the statements table of ``docs/formulation.md`` §8 and its copy in ``docs/reproducing.md`` are
  what ``docs/scripts/statements.py`` computes now, and that page names every scene behind the figures;
* the code of the tutorial, of the residual-stress page and of the how-to runs as written (the how-to's
  contract test too).
"""
from __future__ import annotations

import copy
import difflib
import importlib.util
import os
import re
import shutil
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest
import yaml

import biogrowth as bg
from biogrowth import registry
from biogrowth.scene import builtin_scenes, load_scene

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.glob("*.md")) + [ROOT / "README.md"]


def _generator():
    path = DOCS / "scripts" / "scene_reference.py"
    spec = importlib.util.spec_from_file_location("scene_reference", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module               # dataclasses look their module up here
    spec.loader.exec_module(module)
    return module


sr = _generator()


# ------------------------------------------------------------------------------ scene reference
def test_scene_reference_is_up_to_date():
    current = (DOCS / "scene-reference.md").read_text()
    fresh = sr.generate()
    if current != fresh:
        diff = "".join(list(difflib.unified_diff(current.splitlines(True), fresh.splitlines(True),
                                                 "docs/scene-reference.md", "generated now"))[:60])
        pytest.fail("docs/scene-reference.md is out of date; regenerate it with\n"
                    f"    python docs/scripts/scene_reference.py\n{diff}")


def test_field_notes_name_existing_keys():
    fields = {(m.__name__, f) for m, _ in sr.models_and_paths() for f in m.model_fields}
    stale = set(sr.FIELD_NOTES) - fields
    assert not stale, f"FIELD_NOTES in docs/scripts/scene_reference.py name keys that no longer exist: {stale}"


def test_every_validator_is_documented():
    documented = {v for rule in sr.RULES for v in rule.validators}
    missing = sr.validator_names() - documented
    assert not missing, (f"validators with no rule in RULES of docs/scripts/scene_reference.py: "
                         f"{sorted(missing)}; describe what they check there")
    stale = documented - sr.validator_names()
    assert not stale, f"RULES name validators that no longer exist: {sorted(stale)}"


def _probe_scene():
    text = resources.files("biogrowth.scenes").joinpath(f"{sr.PROBE_SCENE}.yaml").read_text()
    return yaml.safe_load(text)


@pytest.mark.parametrize("rule", sr.RULES, ids=lambda r: f"{r.where}:{r.match}")
def test_documented_rule_is_enforced(rule):
    sections = {m.__name__ for m, _ in sr.models_and_paths()}
    sections |= {f"{k}/{n}" for k in registry.BASES for n in registry.laws(k)}
    assert rule.where in sections, f"rule listed under an unknown section {rule.where!r}"
    base = _probe_scene()
    load_scene(copy.deepcopy(base))                  # the untouched scene is valid
    broken = copy.deepcopy(base)
    rule.probe(broken)
    with pytest.raises(bg.InvalidInputError) as err:
        load_scene(broken)
    assert rule.match in str(err.value), f"refused, but not for the documented reason: {err.value}"


def _law_spec(kind, name):
    example = sr.law_examples().get((kind, name))
    assert example is not None, f"no built-in scene uses the {kind} law {name!r}: cannot probe its rules"
    return dict(example[1])


def _builds(kind, spec) -> bool:
    try:
        registry.build_law(kind, spec, "probe")
    except bg.InvalidInputError:
        return False
    return True


@pytest.mark.parametrize("key", sorted(sr.LAW_RULES), ids=lambda k: "/".join(k))
def test_documented_law_bound_is_the_constructors(key):
    """The bound is exact: the boundary value is refused (>) or accepted (>=), just beyond it the reverse."""
    kind, name, parameter = key
    rule = sr.LAW_RULES[key]
    assert parameter in registry.parameter_model(kind, name).model_fields, f"{name} has no parameter {parameter}"
    spec = _law_spec(kind, name)
    assert _builds(kind, spec)

    def builds(value):
        return _builds(kind, {**spec, parameter: value})

    op, *bounds = rule
    if op in ("gt", "ge"):
        x = bounds[0]
        eps = 1e-9 * max(1.0, abs(x))
        assert builds(x) == (op == "ge"), f"{name}.{parameter} = {x}: documented {sr.law_rule_text(rule)}"
        assert builds(x + eps), f"{name}.{parameter} = {x + eps} refused: documented {sr.law_rule_text(rule)}"
        assert not builds(x - eps), f"{name}.{parameter} = {x - eps} accepted: documented {sr.law_rule_text(rule)}"
    elif op == "each_in":
        lo, hi = bounds
        assert builds([lo, hi]) and builds([hi, lo])
        for bad in ([hi + 1e-6, lo], [lo, lo - 1e-6]):
            assert not builds(bad), f"{name}.{parameter} = {bad} accepted: documented {sr.law_rule_text(rule)}"
    else:
        pytest.fail(f"unknown rule {rule!r}")


# ------------------------------------------------------------------------------ links
FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
INLINE_CODE = re.compile(r"`[^`\n]*`")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
HEADING = re.compile(r"^#{1,6}\s+(.*?)\s*#*\s*$", re.M)
#: links that leave the repository (they break on any other machine): known, and owned elsewhere
OUTSIDE_REPO_ALLOWED = {
    # formulation.md (not ours to edit) links the shared spec; reported to its owner
    ("docs/formulation.md", "../../shared/spec/MODEL.md"),
}


def _prose(text: str) -> str:
    return INLINE_CODE.sub("`code`", FENCE.sub("", text))


def links(page: Path) -> list[str]:
    return [m[1] for m in LINK.finditer(_prose(page.read_text()))]


def anchors(page: Path) -> set[str]:
    seen, out = {}, set()
    for heading in HEADING.findall(FENCE.sub("", page.read_text())):
        base = sr.slug(heading)
        n = seen.get(base, 0)
        out.add(base if n == 0 else f"{base}-{n}")
        seen[base] = n + 1
    return out


def _relative(target: str) -> bool:
    return not re.match(r"^[a-z][a-z0-9+.-]*:", target)      # http:, https:, mailto:, ...


def test_the_link_checker_sees_links():
    assert "tutorial.md" in links(DOCS / "index.md")
    assert "img/fig1.png" in links(DOCS / "reproducing.md")
    assert "units-of-kappa_g-and-k-the-mpa-and-the-literal-reading" in anchors(DOCS / "reproducing.md")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_relative_links_resolve(page):
    broken = []
    for target in links(page):
        if not _relative(target):
            continue
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        inside = dest == ROOT or ROOT in dest.parents
        if not inside:
            assert (page.relative_to(ROOT).as_posix(), path) in OUTSIDE_REPO_ALLOWED, \
                f"{page.name}: {target} leaves the repository"
            continue
        if not dest.exists():
            broken.append(f"{target} (no file {dest.relative_to(ROOT)})")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            broken.append(f"{target} (no heading #{anchor} in {dest.relative_to(ROOT)})")
    assert not broken, f"{page.relative_to(ROOT)}: broken links: {broken}"


# ------------------------------------------------------------------------------ reproducing
def test_the_statements_in_the_docs_are_what_the_code_computes_now():
    """docs/formulation.md §8 (the table and the energy balance) and its copy in docs/reproducing.md are
    the blocks docs/scripts/statements.py computes from the code now: a number that drifts fails here."""
    proc = subprocess.run([sys.executable, str(DOCS / "scripts" / "statements.py"), "--check"], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.parametrize("script", ["anisotropic.py", "residual_stress.py"])
def test_the_generated_tables_are_what_the_code_computes_now(script):
    """docs/anisotropic.md's tables (the paper's hypertension scenes grown isotropically and anisotropically,
    MODEL.md §11) and docs/residual-stress.md's (their opening angles, §12) are what their scripts compute
    from the code now."""
    proc = subprocess.run([sys.executable, str(DOCS / "scripts" / script), "--check"], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_reproducing_names_every_figure_scene_and_image():
    import biogrowth.figures as figures

    page = (DOCS / "reproducing.md").read_text()
    source = Path(figures.__file__).read_text()
    used = {name for name in builtin_scenes() if f'"{name}"' in source}
    assert used, "no scene found in biogrowth/figures.py"
    missing = {name for name in used if f"`{name}`" not in page}
    assert not missing, f"docs/reproducing.md does not name the scenes {sorted(missing)}"
    for n in range(1, 8):
        assert f"](img/fig{n}.png)" in page
    assert "](img/fig1-literal.png)" in page


@pytest.mark.parametrize("name", ["reproducing.md", "cli.md", "index.md", "tutorial.md"])
def test_scene_names_in_docs_exist(name):
    import biogrowth.figures as figures

    known = set(builtin_scenes()) | set(figures.FIGURES)
    named = set(re.findall(r"`((?:media|fig\d)[\w.-]*)`", (DOCS / name).read_text()))
    assert named <= known, f"docs/{name} names scenes that do not exist: {sorted(named - known)}"


# ------------------------------------------------------------------------------ the docs' code runs
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def _materialise(page: Path, folder: Path) -> Path:
    """Write the ``# file: PATH`` blocks of a page to their files; the rest, in order, to one script."""
    script = []
    for block in BLOCK.findall(page.read_text()):
        first = block.splitlines()[0]
        m = re.match(r"#\s*file:\s*(\S+)", first)
        if m:
            dest = folder / m[1]
            dest.parent.mkdir(parents=True, exist_ok=True)
            dest.write_text(block)
        else:
            script.append(block)
    path = folder / f"{page.stem}.py"
    path.write_text("\n".join(script))
    return path


def _env(folder):
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(folder), env.get("PYTHONPATH")) if p)
    return env


@pytest.fixture(scope="module")
def doc_runs(tmp_path_factory):
    """Start the pages' code at once (they are independent); each test waits for its own."""
    runs = {}
    tutorial = tmp_path_factory.mktemp("tutorial")
    runs["tutorial"] = [[sys.executable, str(_materialise(DOCS / "tutorial.md", tutorial))]], tutorial
    residual = tmp_path_factory.mktemp("residual-stress")
    runs["residual-stress"] = [[sys.executable, str(_materialise(DOCS / "residual-stress.md", residual))]], residual
    stability = tmp_path_factory.mktemp("stability")
    runs["stability"] = [[sys.executable, str(_materialise(DOCS / "stability.md", stability))]], stability
    howto = tmp_path_factory.mktemp("howto")
    target = howto / "tests" / "constitutive"
    target.mkdir(parents=True)
    for name in ("__init__.py", "contract.py"):
        shutil.copy(ROOT / "tests" / "constitutive" / name, target / name)
    script = _materialise(DOCS / "howto-new-law.md", howto)
    runs["howto"] = [[sys.executable, str(script)],
                     [sys.executable, "biogrowth_with_my_laws.py", "check", "demiray.json"]], howto
    runs["howto-contract"] = [[sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                               "tests/constitutive/test_demiray.py", "tests/constitutive/test_mygrowth.py"]], howto
    started = {}
    for key, (commands, folder) in runs.items():
        started[key] = subprocess.Popen(commands[0], cwd=folder, env=_env(folder), stdout=subprocess.PIPE,
                                        stderr=subprocess.STDOUT, text=True)
    results = {}

    def result(key):
        if key not in results:
            commands, folder = runs[key]
            out, _ = started[key].communicate(timeout=300)
            code = started[key].returncode
            for command in commands[1:]:
                if code != 0:
                    break
                proc = subprocess.run(command, cwd=folder, env=_env(folder), capture_output=True,
                                      text=True, timeout=300)
                out, code = out + proc.stdout + proc.stderr, proc.returncode
            results[key] = code, out
        return results[key]

    yield result
    for proc in started.values():
        if proc.poll() is None:
            proc.kill()


@pytest.mark.parametrize("key", ["tutorial", "residual-stress", "stability", "howto", "howto-contract"])
def test_the_pages_code_runs(doc_runs, key):
    code, out = doc_runs(key)
    assert code == 0, f"the code of docs/{key} failed:\n{out[-4000:]}"
