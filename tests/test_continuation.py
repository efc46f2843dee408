"""Continuation of grown steady states in one parameter (MODEL.md §13).

Checked against direct steady-state solves, which know nothing of the continuation: a branch
without a fold agrees with them point by point (1e-8), its stability with bg.stability there;
the fold of a branch lies within one spacing of where brute-force steady solves on a fine grid
(each from the previous solution) stop finding a steady state; the eigenvalue crossing zero
there, the branch unstable past it; an escape (r_i without bound, no fold) is reported; the
command line writes the branch. Scenes at 8 nodes per layer (the steady states are converged
to ~1e-4 there, and the comparisons are at equal nodes).
"""
from __future__ import annotations

import json

import numpy as np
import pytest

import biogrowth as bg
from biogrowth.scene import _summary_row
from biogrowth.studies import apply_parameters, base_dict
from biogrowth.studies.continuation import continuation

ISOTROPIC = "media-neohookean-kg0.001"       # the paper's isotropic media, kappa_g = 1 kPa


def scene(name, **values):
    d = apply_parameters(base_dict(name), {"run.nodes_per_layer": 8, **values})
    return d


def direct(base, parameter, value, guess=None):
    """The steady state at ``value`` of a scene of its own, as biogrowth run computes it."""
    sc = bg.load_scene(apply_parameters(base, {parameter: value}))
    sim = sc.simulation()
    return sim, sim.steady_state(sc.run.end_time, guess=guess)


@pytest.mark.parametrize("directions", [None, ["t", "z"]], ids=["isotropic growth", "anisotropic [t, z]"])
def test_a_branch_without_a_fold_agrees_with_direct_steady_states(directions):
    base = scene("media-hgo-kg0.001")
    if directions:
        base["growth"]["directions"] = directions
    branch = continuation(base, "kappa_g", 4.0, max_step=0.2)
    assert branch.status == "reached kappa_g = 4" and not branch.folds and branch.escape is None
    assert branch.values[0] == 1.0 and branch.values[-1] == 4.0 and 6 <= len(branch) <= 12
    assert np.all(np.diff(branch.values) > 0)
    for p, st in zip(branch.points, branch.stability):
        sim, state = direct(base, "kappa_g", p["parameter"])
        for name in ("r_i", "r_o", "thickness", "lam", "p_i"):
            assert p[name] == pytest.approx(state[name], rel=1e-8), (p["parameter"], name)
        summary = _summary_row(state, sim.artery, sim.model.grid.slices)
        for name in ("g_inner", "g_outer", "hoop_inner", "hoop_outer") + (("g_t_inner", "g_z_outer") if directions else ()):
            assert p[name] == pytest.approx(summary[name], rel=1e-8), name
        ref = bg.stability(sim, t=20.0)
        np.testing.assert_allclose(st.eigenvalues[:3], ref.eigenvalues[:3], rtol=1e-7)
        assert p["stable"] and p["slowest_rate"] == st.slowest_rate
    if directions is None:              # isotropic growth: a stiffer growth energy grows less, and settles faster
        assert np.all(np.diff(branch.column("g_inner")) < 0)
        assert np.all(np.diff(branch.column("slowest_rate")) < 0)
    else:                               # the mode shapes are per growing direction
        assert branch.stability[0].shapes.shape[1:] == (2, 8)


def test_the_fold_agrees_with_brute_force_steady_solves():
    """The isotropic media under pressure feedback: the grown steady states fold at the critical
    exponent n*; past it there is none near the stable branch (the wall runs away)."""
    base = scene(ISOTROPIC)
    branch = continuation(base, "feedback_exponent", (0.15, 0.25), max_points=60)
    assert len(branch.folds) == 1, branch
    fold = branch.folds[0]
    n_star = fold["parameter"]
    assert 0.18 < n_star < 0.21
    k = branch.points.index(fold)
    before, after = branch.points[:k], branch.points[k + 1:]
    assert all(p["stable"] and p["unstable_modes"] == 0 for p in before)
    assert after and all(not p["stable"] and p["unstable_modes"] == 1 and p["parameter"] < n_star for p in after)
    assert all(p["parameter"] < n_star for p in before)
    # a real eigenvalue crosses zero at the fold
    st = branch.stability[k]
    assert abs(st.slowest_rate) < 1e-9 * abs(branch.stability[0].slowest_rate) and st.eigenvalues[0].imag == 0
    assert abs(fold["dparameter_ds"]) < 1e-9
    # brute force: steady solves up a grid (spacing 5e-4 from 0.19), each from the previous solution
    spacing, guess, last_ok = 5e-4, None, None
    for n in np.concatenate([[0.0, 0.1, 0.15, 0.17, 0.18, 0.185], np.arange(0.190, 0.2, spacing)]):
        try:
            sim, state = direct(base, "feedback_exponent", float(n), guess)
        except bg.SolverError:
            break
        guess = state["g"]                        # one layer, kappa_hat = 0: a degree of freedom per node
        last_ok = float(n)
    else:
        pytest.fail("the grid has a steady state beyond the fold")
    assert last_ok is not None
    assert last_ok <= n_star < last_ok + spacing, (last_ok, n_star)


def test_a_branch_that_escapes_without_a_fold_is_reported():
    """The HGO media under strong feedback: stable steady states all the way while r_i grows by decades."""
    base = scene("media-hgo-kg0.001")
    branch = continuation(base, "feedback_exponent", (0.5, 1.5), max_step=0.2, max_points=200)
    assert branch.escape is not None and not branch.folds
    assert 1.0 < branch.escape < 1.5 and len(branch) < 100 and branch.points[-1]["kind"] == "escape"
    assert branch.points[-1]["r_i"] > 1e3 * branch.points[0]["r_i"]
    assert all(p["stable"] for p in branch.points)
    assert "escaped near feedback_exponent" in branch.status and "without a fold" in branch.status


def test_continuation_input_errors():
    base = scene("media-hgo-kg0.001")
    with pytest.raises(bg.InvalidInputError, match="kappa_gg.*did you mean 'kappa_g'"):
        continuation(base, "kappa_gg", 2.0)
    with pytest.raises(bg.InvalidInputError, match="range is empty"):
        continuation(base, "kappa_g", 1.0)
    with pytest.raises(bg.InvalidInputError, match="give the range"):
        continuation(base, "dp0_fraction", 0.5)
    with pytest.raises(bg.InvalidInputError, match="end value or \\(start, end\\)"):
        continuation(base, "kappa_g", "two")


def test_the_command_line_writes_the_branch(tmp_path, capsys):
    from biogrowth.cli import main

    out = tmp_path / "branch"
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene(ISOTROPIC)))
    assert main(["continue", str(path), "--parameter", "feedback_exponent", "--from", "0.19", "--to", "0.2",
                 "--out", str(out), "--max-points", "25"]) == 0
    text = capsys.readouterr().out
    assert "fold at feedback_exponent = 0.1957" in text
    summary = json.loads((out / "branch.json").read_text())
    assert summary["parameter"] == "feedback_exponent" and len(summary["folds"]) == 1
    rows = (out / "branch.csv").read_text().splitlines()
    assert rows[0].startswith("parameter,kind,r_i") and len(rows) == summary["points"] + 1
    assert (out / "branch.png").stat().st_size > 10_000
    assert main(["continue", str(path), "--parameter", "nope", "--to", "1", "--out", str(out)]) == 2


def test_a_stability_map_row_ends_at_its_fold():
    from biogrowth.studies.stability_map import stability_map

    m = stability_map(ISOTROPIC, "kappa_g", [1.0], "dp0_fraction", (0.0, 1.0),
                      fixed={"feedback_exponent": 0.1, "run.nodes_per_layer": 8}, max_step=0.1)
    (value, end, why), = m.limits()
    branch = m.branches[0]
    assert value == 1.0 and why == "fold" and end == branch.folds[0]["parameter"] and 0.5 < end < 0.6
    assert "stopped after 1 fold" in branch.status
    assert all(p["stable"] for p in branch.points[:-1])
    fig = m.plot()
    ax = fig.axes[0]
    assert "(of p0)" in ax.get_xlabel() and "(kPa)" in ax.get_ylabel()
    import matplotlib.pyplot as plt
    plt.close(fig)


def test_the_parameter_derivative_of_the_growth_rates():
    """For kappa_g the derivative is known: K udot = M - M_h - kappa_g (g - 1) per node (kappa_hat = 0,
    MODEL.md §6), so d udot / d kappa_g = -(g - 1) / K at fixed (u, y), and the equilibrium does not
    depend on it. The continuation's difference (forward, then a secant with a built neighbour) gives it."""
    from biogrowth.studies.continuation import _Problems

    for neighbour in (None, 1.03):
        problems = _Problems(scene("media-hgo-kg0.001"), "kappa_g", 20.0, 8)
        u, y = problems.start(1.0)
        _, r = problems.rates(1.0, u, y)
        if neighbour is not None:
            problems.system(neighbour)                               # built already: a secant with it
        F_l, h_l = problems.derivative(1.0, u, y, r, 1.0)
        exact = -(u - 1.0) / 30.0
        # udot is linear in kappa_g: the secant is exact to rounding; the forward difference over 1e-7 to
        # its rounding, eps |udot terms| / 1e-7
        np.testing.assert_allclose(F_l, exact, rtol=1e-9 if neighbour else 1e-5)
        assert np.all(np.abs(h_l) <= 1e-9 * np.abs(r.h_scale[0]))
