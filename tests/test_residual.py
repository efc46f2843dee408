"""Residual stress and the opening angle (MODEL.md §12).

The input: an opening angle is exactly the constant eigenstrain ``omega2 = ln(1 - alpha/360)``,
refused with an ``omega2``, outside [0, 360) or non-finite, and written back to scenes.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import biogrowth as bg
from biogrowth.artery import Artery, Layer
from biogrowth.constitutive import HGO, QuadraticDissipation, QuadraticGrowthEnergy
from biogrowth.errors import InvalidInputError
from biogrowth.mechanics import Model
from biogrowth.scene import load_scene, scene_dict

RI, RM, RO = 0.71, 0.97, 1.10          # rabbit carotid radii (mm), MODEL.md §9


def media(**eigen):
    return Layer(RI, RM, HGO(3.0, 2.36, 0.84, (29.0, -29.0)), QuadraticGrowthEnergy(1.0, 0.0),
                 QuadraticDissipation(30.0), name="media", **eigen)


def adventitia(**eigen):
    return Layer(RM, RO, HGO(0.3, 0.56, 0.71, (62.0, -62.0)), QuadraticGrowthEnergy(1.0, 0.0),
                 QuadraticDissipation(30.0), name="adventitia", **eigen)


# ---------------------------------------------------------------------------------- the input
@pytest.mark.parametrize("alpha", [0.0, 1e-3, 45.0, 160.0, 200.0])
def test_opening_angle_is_the_constant_eigenstrain(alpha):
    """omega2 = -ln k with k = 2 pi / (2 pi - alpha) (MODEL.md §12), and the model built from the
    opening angle is the model built from that omega2, bit for bit."""
    layer = media(opening_angle=alpha)
    a = math.radians(alpha)
    assert layer.opening_angle == alpha
    assert layer.omega2.value == pytest.approx(-math.log(2 * math.pi / (2 * math.pi - a)), rel=1e-14, abs=1e-16)
    assert media(opening_angle=357.5).omega2.value == pytest.approx(math.log(2.5 / 360), rel=1e-14)
    by_omega = media(omega2=layer.omega2.value)
    g = np.linspace(1.0, 1.2, 16)[None]
    fields = [Model(Artery([lay]), 16).fields(g, 0.8, 1.1, [lay.growth_energy], "g") for lay in (layer, by_omega)]
    for name in ("r", "P", "N", "sigma_rr", "p", "M", "P_y", "N_y", "F_y", "F_g"):
        np.testing.assert_array_equal(getattr(fields[0], name), getattr(fields[1], name))


@pytest.mark.parametrize("value, rule", [
    (-1.0, ">= 0 and < 360"), (360.0, ">= 0 and < 360"), (1e9, ">= 0 and < 360"),
    (float("nan"), "finite"), (float("inf"), "finite"), (True, "a number"), ("160", "a number"),
    (359.9, "at most 357.57"),
])
def test_bad_opening_angles_are_refused(value, rule):
    with pytest.raises(InvalidInputError, match="opening_angle") as err:
        media(opening_angle=value)
    assert rule in str(err.value)


@pytest.mark.parametrize("omega2", [0.0, 0.1, {"a": -1.9, "b": 1.54}])
def test_an_opening_angle_with_an_omega2_is_refused(omega2):
    with pytest.raises(InvalidInputError, match="give one of them") as err:
        media(opening_angle=160.0, omega2=omega2)
    assert err.value.key == "opening_angle"


def _scene(layers):
    return scene_dict("opened", Artery(layers), bg.Protocol([[0, 0.0], [1, 1.0]], {"stretch": 1.0}), 1.0, 1.0,
                      end_time=1.0)


def test_opening_angles_round_trip_through_scenes():
    """Layer -> scene -> Layer: the angle is written as ``opening_angle`` (no omega2 beside it)."""
    d = _scene([media(opening_angle=160.0), adventitia(omega2=0.05)])
    assert d["layers"][0]["opening_angle"] == 160.0 and "omega2" not in d["layers"][0]["eigenstrain"]
    assert "opening_angle" not in d["layers"][1]
    scene = load_scene(d)
    first, second = scene.artery.layers
    assert first.opening_angle == 160.0 and first.omega2.value == media(opening_angle=160.0).omega2.value
    assert second.opening_angle is None and second.omega2.value == 0.05
    assert scene.to_dict() == d


def test_scene_opening_angle_errors_name_the_key():
    d = _scene([media()])
    d["layers"][0]["opening_angle"] = 160.0
    d["layers"][0]["eigenstrain"]["omega2"] = 0.0
    with pytest.raises(InvalidInputError, match=r"^invalid scene: layers\.0\.opening_angle = 160.0 .*give one of them"):
        load_scene(d)
    del d["layers"][0]["eigenstrain"]["omega2"]
    d["layers"][0]["opening_angle"] = 400.0
    with pytest.raises(InvalidInputError, match=r"layers\.0\.opening_angle"):
        load_scene(d)
    d["layers"][0]["opening_angle"] = 160.0
    assert load_scene(d).artery.layers[0].opening_angle == 160.0


# ---------------------------------------------------------------------------------- the cut state
# Tolerances: the discrete fields are exact to rounding for these smooth profiles at 16 nodes per
# layer (GLL), so the round trip is held to 1e-11 degrees (observed <= 2e-13), the cut conditions
# computed by quadrature of the returned fields to 1e-11 of their scale (the spectral derivative
# of r enters: observed ~1e-14..1e-13), pointwise equilibrium by the differentiation matrix to 1e-8
# (at 24 nodes: the derivative of the strongest anisotropic profile converges as 1e-4, 8e-7, 4e-11
# at 12, 16, 24 nodes).
# A wrong term in a condition (a missing factor r, a sign) is an O(1) error in them.
from biogrowth.history import History, State
from biogrowth.residual import CutState, residual_stress, unloaded


def _cut(model, g, guess=None):
    cut = CutState(model)
    return cut, cut.solve(np.atleast_2d(g)[:, None], model.growth_laws(0.0), guess)


def _perturbed(cut, g):
    return cut.guess(np.atleast_2d(g)[:, None]) * np.array([0.9, 1.3, 1.1])


@pytest.mark.parametrize("alpha", [0.0, 10.0, 90.0, 160.0, 200.0, 357.5])     # 357.5: near flat (1/k_c = 0.007)
@pytest.mark.parametrize("layers", [1, 2])
def test_an_ungrown_layer_returns_its_opening_angle(alpha, layers):
    """The round trip of MODEL.md §12, from the guess (which is exact here) and from a perturbed one."""
    artery = Artery([media(opening_angle=alpha), adventitia(opening_angle=alpha)][:layers])
    assert abs(bg.opening_angle(artery) - alpha) <= 1e-11
    model = Model(artery, 16)
    g = np.ones(model.grid.size)
    cut, _ = _cut(model, g)
    sector = cut.solve(g[None, None], model.growth_laws(0.0), _perturbed(cut, g)).take(0)
    assert abs(sector.opening_angle - alpha) <= 1e-11
    # the sector is the stress-free state, with the sector's radii
    assert max(np.abs(getattr(sector, k)).max() for k in ("sigma_rr", "sigma_tt", "sigma_zz")) <= 1e-12
    np.testing.assert_allclose(sector.r, model.grid.R, rtol=1e-12)
    assert sector.lam == pytest.approx(1.0, abs=1e-12)


def test_uniform_isotropic_growth_returns_zero():
    model = Model(Artery([media(), adventitia()]), 16)
    g = np.full(model.grid.size, 1.2)
    cut, sector = _cut(model, g)
    again = cut.solve(g[None, None], model.growth_laws(0.0), _perturbed(cut, g))
    for s in (sector, again):
        assert abs(s.opening_angle[0]) <= 1e-11
        np.testing.assert_allclose(s.r[0], 1.2 * model.grid.R, rtol=1e-12)


@pytest.mark.parametrize("directions, a, b, c", [("rtz", 1.2, 1.0, 1.1), ("rtz", 1.0, 1.3, 0.9), ("rtz", 1.1, 2.0, 1.0),
                                                  ("rt", 0.9, 1.2, 1.0), ("t", 1.0, 1.64, 1.0)])
def test_the_uniform_anisotropic_identity(directions, a, b, c):
    """MODEL.md §11: uniform growth (g_r, g_t, g_z) = (a, b, c) cuts open into the stress-free sector
    of the ungrown tube with radii a R given the opening angle 360 (1 - b/a) (negative for b > a;
    g_t = 1.64 alone: -230 degrees)."""
    model = Model(Artery([media(), adventitia()]), 16, directions)
    value = {"r": a, "t": b, "z": c}
    q = np.array([[value[d]] for d in directions]) * np.ones((1, len(directions), model.grid.size))
    cut = CutState(model)
    for guess in (None, cut.guess(q) * np.array([0.9, 1.3, 1.1])):
        s = cut.solve(q, model.growth_laws(0.0), guess).take(0)
        assert s.opening_angle == pytest.approx(360.0 * (1.0 - b / a), abs=1e-11)
        np.testing.assert_allclose(s.r, a * model.grid.R, rtol=1e-12)
        assert s.lam == pytest.approx(c, rel=1e-12)
        assert max(np.abs(getattr(s, k)).max() for k in ("sigma_rr", "sigma_tt", "sigma_zz")) <= 1e-12


@pytest.mark.parametrize("alpha", [10.0, 90.0, 160.0])
def test_residual_hoop_stress_is_compressive_inside_and_tensile_outside(alpha):
    for artery in (Artery([media(opening_angle=alpha)]),
                   Artery([media(opening_angle=alpha), adventitia(opening_angle=alpha)])):
        ring = residual_stress(artery).ring
        assert ring.sigma_tt[0] < 0 < ring.sigma_tt[-1]
        assert abs(ring.sigma_rr[0]) <= 1e-12 and abs(ring.sigma_rr[-1]) <= 1e-12
        assert ring.opening_angle == 0.0


def _two_layer_eigen():
    return Artery([media(omega1=0.05, omega2={"a": -0.1, "b": 0.12}), adventitia(omega1=-0.03, omega2=0.04)])


def _grown(model, amplitude):
    R = model.grid.R
    return 1.0 + amplitude * (R - R[0]) / (R[-1] - R[0]) + 0.05 * np.sin(7.0 * R)


def _unknowns(model, amplitude):
    """Growth unknowns (1, m, N) of the model's kinematics: every direction its own profile."""
    q = np.stack([_grown(model, amplitude * (1.0 - 0.4 * k)) + 0.03 * k for k in range(model.growth_kinematics.m)])
    return q[None]


@pytest.mark.parametrize("directions", [None, "rtz", "tz"], ids=["isotropic", "rtz", "tz"])
@pytest.mark.parametrize("artery", [Artery([media()]), _two_layer_eigen()], ids=["media", "two-layer-eigen"])
@pytest.mark.parametrize("amplitude", [-0.15, 0.1, 0.4])
def test_the_cut_conditions_hold_by_quadrature_of_the_returned_fields(artery, amplitude, directions):
    """MODEL.md §12's conditions in their original form -- free faces, Int sigma_tt r dr = 0,
    Int sigma_zz r dr = 0, and the hoop resultant Int sigma_tt dr = 0 -- and radial equilibrium
    and incompressibility pointwise (the kinematics of §12 with g_r, g_t, g_z), from the returned
    r and stresses alone (r_R by the differentiation matrices, integrals by the quadrature weights)."""
    model = Model(artery, 24, directions)       # 24 nodes: the pointwise derivative of sigma_rr to 1e-8 (16: 1e-6)
    q = _unknowns(model, amplitude)
    s = CutState(model).solve(q, model.growth_laws(0.0)).take(0)
    g_r, g_t, g_z = np.broadcast_to(model.growth_kinematics.diagonal(q[0]), (3, model.grid.size))
    grid = model.grid
    r_R = np.concatenate([D @ s.r[sl] for D, sl in zip(grid.D, grid.slices)])
    stress = np.abs(s.sigma_tt).max()
    assert stress > 0.02                                  # a stressed cut state: the checks are not vacuous
    assert abs(s.sigma_rr[0]) <= 1e-12 * stress and abs(s.sigma_rr[-1]) <= 1e-12 * stress
    for f, weight in ((s.sigma_tt, s.r), (s.sigma_zz, s.r), (s.sigma_tt, 1.0)):
        assert abs(grid.w @ (f * weight * r_R)) <= 1e-11 * (grid.w @ np.abs(f * weight * r_R))
    dsig = np.concatenate([D @ s.sigma_rr[sl] for D, sl in zip(grid.D, grid.slices)])
    np.testing.assert_allclose(dsig, (s.sigma_tt - s.sigma_rr) * r_R / s.r, atol=1e-8 * stress / grid.R[0])
    k_c = 360.0 / s.angle
    l_t = s.r / (k_c * grid.R * g_t * np.exp(model.omega2))
    l_r = r_R / (g_r * np.exp(model.omega1))
    np.testing.assert_allclose(l_r * l_t * s.lam / g_z, 1.0, rtol=1e-9)


def test_the_cut_state_is_the_energy_minimum():
    """The three conditions are the stationarity of the stored energy in the unknowns: every
    perturbation of the solution raises it (second order)."""
    model = Model(_two_layer_eigen(), 16)
    g = _grown(model, 0.3)[None, None]
    gd = np.repeat(g, 3, axis=1)
    cut = CutState(model)
    laws = model.growth_laws(0.0)
    s = cut.solve(g, laws)
    q, lam = s.angle / 360.0, s.lam
    x = np.array([[2.0 * np.log(s.r[0, 0] * q[0]), q[0], lam[0]]])

    def energy(x):
        m = model
        a, qq, ll = np.exp(x[0, 0]), x[0, 1], x[0, 2]
        dvdR = m.grid.R * gd[0].prod(axis=0) * m.E
        rho2 = a + 2 * qq * (dvdR @ m._QT) / ll
        e = np.empty((1, 3, m.grid.size))
        e[0, 1] = 0.5 * np.log(rho2) - np.log(m.grid.R * gd[0, 1]) - m.omega2
        e[0, 2] = np.log(ll / gd[0, 2])
        e[0, 0] = -e[0, 1] - e[0, 2]
        return m.grid.w @ (m.local(e, g, laws).W[0] * dvdR)

    E0 = energy(x)
    for d in np.eye(3):
        for h in (1e-3, -1e-3):
            assert energy(x + h * d * np.maximum(np.abs(x), 1.0)) > E0


@pytest.mark.parametrize("law, directions", [("quadratic", None), ("invariant-dependent", None), ("quadratic", "rtz"),
                                             ("quadratic", "rz")])
def test_the_jacobian_matches_finite_differences(law, directions):
    from test_growth_energy_invariants import StiffeningGrowthEnergy

    artery = _two_layer_eigen()
    if law != "quadratic":
        artery = Artery([Layer(lay.inner_radius, lay.outer_radius, lay.elastic, StiffeningGrowthEnergy(20.0, 0.7),
                               lay.dissipation, lay.omega1, lay.omega2, lay.name) for lay in artery])
    model = Model(artery, 12, directions)
    cut = CutState(model)
    gd = np.concatenate([_unknowns(model, 0.3), _unknowns(model, -0.1)])
    laws = model.growth_laws(0.0)
    x = cut.guess(gd) * np.array([1.02, 1.1, 0.97])
    H, scale, _, _, J = cut.residual(gd, x, laws)
    for j in range(3):
        h = 1e-6 * np.maximum(np.abs(x[:, j]), 1.0)
        xp, xm = x.copy(), x.copy()
        xp[:, j] += h
        xm[:, j] -= h
        fd = (cut.residual(gd, xp, laws, False)[0] - cut.residual(gd, xm, laws, False)[0]) / (2 * h[:, None])
        np.testing.assert_allclose(J[:, :, j], fd, atol=1e-7 * np.abs(J).max())


def test_a_batch_is_its_states_and_variants_are_their_own():
    model = Model(Artery([media(), adventitia()]), 12)
    g = np.stack([_grown(model, a) for a in (-0.1, 0.0, 0.2, 0.5)])
    _, batch = _cut(model, g)
    for k in range(len(g)):
        _, one = _cut(model, g[k])
        np.testing.assert_allclose(batch.take(k).r, one.take(0).r, rtol=1e-13)
        assert batch.opening_angle[k] == pytest.approx(one.opening_angle[0], abs=1e-11)
    # two variants (a stiffer media in the second): each state solved with its own variant's laws
    stiff = Artery([Layer(RI, RM, HGO(6.0, 2.36, 0.84, (29.0, -29.0)), QuadraticGrowthEnergy(1.0, 0.0),
                          QuadraticDissipation(30.0), name="media"), adventitia()])
    both = Model([Artery([media(), adventitia()]), stiff], 12)
    gg = np.concatenate([g[2:], g[2:]])
    _, mixed = _cut(both, gg)
    _, alone = _cut(Model(stiff, 12), g[2:])
    np.testing.assert_allclose(mixed.opening_angle[:2], batch.opening_angle[2:], atol=1e-11)
    np.testing.assert_allclose(mixed.opening_angle[2:], alone.opening_angle, atol=1e-11)
    assert np.all(np.abs(mixed.opening_angle[2:] - mixed.opening_angle[:2]) > 1e-3)


def test_a_wall_that_turns_inside_out_is_a_clear_error():
    model = Model(Artery([media()]), 16)
    R = model.grid.R
    g = 1.0 - 1.0 * (R - R[0])                  # growth falling steeply outwards: the cut wall opens past flat
    state = State({"g": g, "t": 12.5}, {"media": 0.0}, model)
    with pytest.raises(bg.NoEquilibriumError, match=r"no cut state for the state at t = 12\.5: the cut wall turns "
                                                    r"inside out"):
        bg.opening_angle(state)


def test_a_state_newton_loses_is_followed_from_its_ungrown_wall():
    """From a start far off (the sector nearly flat, or too open and too long) Newton loses the
    state; the solve then follows it from the ungrown wall along 1 + s (g - 1) to the same sector."""
    model = Model(_two_layer_eigen(), 12, "rtz")
    q = _unknowns(model, 0.3)
    cut, laws = CutState(model), model.growth_laws(0.0)
    expected = cut.solve(q, laws).opening_angle[0]
    assert expected < -200.0                                 # the cut ends overlap by more than half a turn
    for start in ([1.0, 0.05, 1.0], [3.0, 0.1, 1.5]):
        x = np.array([[np.log(start[0]), start[1], start[2]]])
        assert not cut._newton(q, x, laws, 1e-13)[1][0]
        assert cut.solve(q, laws, guess=x).opening_angle[0] == pytest.approx(expected, abs=1e-10)


def test_inner_fibres_grown_longer_than_outer_ones_turn_the_cut_wall_inside_out():
    """Hoop growth falling from 1.4 at the inner wall to 1 at the media's outer wall (adventitia
    ungrown): the opening angle rises towards 360 with the growth (188, 281 degrees at 1.2, 1.3) and
    past about 1.385 there is no sector: a clear error, also after following the growth from 1."""
    model = Model(Artery([media(), adventitia()]), 12, "t")
    inside = np.arange(model.grid.size) < 12

    def grown(top):
        return np.where(inside, 1.0 + (top - 1.0) * (RM - model.grid.R) / (RM - RI), 1.0)[None, None]

    cut, laws = CutState(model), model.growth_laws(0.0)
    angles = [cut.solve(grown(top), laws).opening_angle[0] for top in (1.2, 1.3, 1.38)]
    assert 0.0 < angles[0] < angles[1] < angles[2] < 360.0
    with pytest.raises(bg.NoEquilibriumError, match="state 0 of the batch: the cut wall turns inside out"):
        cut.solve(grown(1.4), laws)


class _SteppingGrowthEnergy(QuadraticGrowthEnergy):
    """A growth energy whose stress depends on time (a step at t = 1): the cut state of a state
    at t uses the laws as they hold just after t."""

    depends_on_invariants = True

    def __init__(self, c):
        super().__init__(1.0, 0.0)
        self.c = c

    def energy(self, g, I):
        return super().energy(g, I) + self.c * ((g - 1.0) ** 2).sum(axis=0) * (I[0] - 3.0)

    def dI(self, g, I):
        out = np.zeros((9,) + np.shape(g)[1:])
        out[0] = self.c * ((g - 1.0) ** 2).sum(axis=0)
        return out

    def dIdI(self, g, I):
        return np.zeros((9, 9) + np.shape(g)[1:])

    def dgdI(self, g, I):
        out = np.zeros((len(g), 9) + np.shape(g)[1:])
        out[:, 0] = 2.0 * self.c * (g - 1.0)
        return out

    def breakpoints(self):
        return [1.0]

    def frozen(self, t):
        return _SteppingGrowthEnergy(self.c if t < 1.0 else 10.0 * self.c)


def test_states_on_both_sides_of_a_law_step_use_their_own_laws():
    layer = Layer(RI, RM, HGO(3.0, 2.36, 0.84, (29.0, -29.0)), _SteppingGrowthEnergy(0.5),
                  QuadraticDissipation(30.0), name="media")
    model = Model(Artery([layer]), 12)
    g = _grown(model, 0.3)
    states = [State({"g": g, "t": t}, {"media": 0.0}, model) for t in (0.5, 1.5, 0.7)]
    angles = bg.opening_angle(states)
    for t, angle in zip((0.5, 1.5, 0.7), angles):
        expected = CutState(model).solve(g[None, None], model.growth_laws(t)).opening_angle[0]
        assert angle == pytest.approx(expected, abs=1e-11)
    assert abs(angles[1] - angles[0]) > 1e-3 and angles[2] == pytest.approx(angles[0], abs=1e-11)


# ---------------------------------------------------------------------------------- runs and summaries
def _quick(name, **run):
    d = load_scene(name).to_dict()
    d["run"].update(nodes_per_layer=8, rtol=1e-6, **run)
    return d


def test_summaries_report_the_opening_angle_on_request():
    from biogrowth.scene import execute

    plain = execute(_quick("media-hgo-kg0.001", steady_state=True))[0]
    assert all("opening_angle" not in row for row in plain["outputs"]) and "opening_angle" not in plain["steady_state"]
    summary, history, sim, _ = execute(_quick("media-hgo-kg0.001", steady_state=True, opening_angle=True))
    for row in summary["outputs"]:
        k = int(np.flatnonzero(history.t == row["t"])[-1])
        assert row["opening_angle"] == pytest.approx(bg.opening_angle(history.state(k)), abs=1e-12)
        assert row["opening_angle"] == pytest.approx(history["opening_angle"][k], abs=1e-12)
        if row["t"] <= 10.0:                     # ungrown and free of eigenstrain: a stress-free ring
            assert abs(row["opening_angle"]) <= 1e-10
        strip = {k: v for k, v in row.items() if k != "opening_angle"}
        assert strip == next(r for r in plain["outputs"] if r["t"] == row["t"])
    assert summary["outputs"][-1]["opening_angle"] > 1.0       # growth produced residual stress
    assert summary["steady_state"]["opening_angle"] == pytest.approx(bg.opening_angle(sim.steady_state()), abs=1e-9)


def test_anisotropic_runs_report_the_opening_angle_of_their_growth_directions(tmp_path):
    from biogrowth.scene import execute

    d = _quick("media-hgo-kg0.1", steady_state=True, opening_angle=True)
    d["growth"]["directions"] = ["r", "t", "z"]
    summary, history, sim, scene = execute(d)
    state = history.state(len(history) - 1)
    model = sim.model
    q = np.stack([state[f"g_{a}"] for a in "rtz"])[None]
    expected = CutState(model).solve(q, model.growth_laws(state.t)).opening_angle[0]
    assert summary["outputs"][-1]["opening_angle"] == pytest.approx(expected, abs=1e-11)
    assert abs(expected - history["opening_angle"][-1]) <= 1e-11
    assert abs(expected) > 1.0 and abs(summary["outputs"][0]["opening_angle"]) <= 1e-10
    path = tmp_path / "h.npz"                       # a loaded anisotropic history, given its artery
    history.save(path)
    np.testing.assert_allclose(bg.opening_angle(History.load(path), artery=scene.artery), history["opening_angle"],
                               atol=1e-11)


def test_loaded_states_of_an_anisotropic_run_are_given_their_directions(tmp_path):
    """A state loaded from a file records g_r, g_t, g_z whatever grew: the directions that grew come
    with it (a History knows them; loose states are told), so laws per direction bind as in the run."""
    from biogrowth.scene import execute

    d = _quick("media-hgo-kg0.001-tz", opening_angle=True)
    summary, history, sim, scene = execute(d)
    path = tmp_path / "h.npz"
    history.save(path)
    loaded = History.load(path)
    last = loaded.state(len(loaded) - 1)
    with pytest.raises(bg.InvalidInputError, match="directions=scene.growth.directions"):
        bg.opening_angle(last, artery=scene.artery)
    angle = bg.opening_angle(last, artery=scene.artery, directions=["t", "z"])
    assert angle == pytest.approx(summary["outputs"][-1]["opening_angle"], abs=1e-10)
    assert bg.opening_angle(loaded, artery=scene.artery)[-1] == pytest.approx(angle, abs=1e-10)


def test_a_run_keeps_an_input_opening_angle_until_growth_starts(tmp_path):
    from biogrowth.scene import execute

    d = _quick("fig6-two-layers", opening_angle=True, output_times=[5.0, 10.0])
    d["run"]["end_time"] = 10.0
    for layer in d["layers"]:
        layer["opening_angle"] = 160.0
        layer["eigenstrain"].pop("omega2", None)
    summary, history, _, scene = execute(d)
    for row in summary["outputs"]:
        assert abs(row["opening_angle"] - 160.0) <= 1e-10
    path = tmp_path / "h.npz"
    history.save(path)
    loaded = History.load(path)
    with pytest.raises(InvalidInputError, match="artery="):
        bg.opening_angle(loaded)
    np.testing.assert_allclose(bg.opening_angle(loaded, artery=scene.artery), history["opening_angle"], atol=1e-12)


# ---------------------------------------------------------------------------------- pictures
def test_residual_stress_plots_draw_on_given_axes_and_keep_the_backend():
    import matplotlib
    import matplotlib.pyplot as plt

    from biogrowth.plotting import plot_opened_sector, plot_opening_angle, plot_residual_stress

    backend = matplotlib.get_backend()
    artery = Artery([media(opening_angle=160.0), adventitia(opening_angle=160.0)])
    residual = residual_stress(artery)
    assert residual.opening_angle == pytest.approx(160.0, abs=1e-11)
    fig, axes = plt.subplots(1, 2)
    assert plot_residual_stress(residual, ax=axes[0]) is fig
    assert plot_opened_sector(artery, ax=axes[1]) is fig
    for ax in axes:
        assert "(" in ax.get_xlabel() and "(" in ax.get_ylabel()
    alone = plot_opened_sector(residual)
    assert alone is not fig and len(alone.axes) == 1
    history = bg.scene.execute(_quick("media-hgo-kg0.1", end_time=11.0, output_times=[5.0, 11.0]))[1]
    curve = plot_opening_angle({"kappa_g = 100 kPa": history})
    line = curve.axes[0].lines[0]
    np.testing.assert_array_equal(line.get_ydata(), history["opening_angle"])
    assert "(degrees)" in curve.axes[0].get_ylabel()
    plt.close("all")
    assert matplotlib.get_backend() == backend
