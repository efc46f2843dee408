"""Equilibrium, wall force, variational structure and growth Jacobian of the discrete model.

MODEL.md §2, §4-6. Every check compares :class:`biogrowth.mechanics.Model` (and
:class:`biogrowth.evolution.GrowthSystem`) against something computed independently here:
a closed form integrated by ``scipy.integrate.quad``, a direct quadrature of the stress, or
finite differences of the stored energy / of the growth rates.

Tolerances
----------
* closed forms and quadratures: the spectral (GLL) discretisation is exact to rounding for
  these smooth fields at 12-16 nodes per layer, so ``1e-10`` relative (1e-11 for the
  quadrature of the same discrete fields) leaves a margin of ~1e3 over what is observed;
* finite differences: 4th-order central differences with relative step ``1e-4`` have
  truncation ~``h^4 ~ 1e-16`` and rounding ~``eps/h ~ 1e-12``; ``1e-9`` relative is demanded.
  A wrong sign, factor or missing term is an O(1) relative error;
* the Jacobian: 4th-order central differences with ``h = 1e-4`` (truncation ~``h^4``, rounding and
  the equilibrium residual (1e-13) over ``h``: measured below ~1e-10 of the largest entry);
  ``1e-8`` of the largest entry is demanded.
"""
from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq, minimize_scalar

from biogrowth.artery import Artery, Layer
from biogrowth.constitutive import HGO, Monoclinic, NeoHookean, QuadraticDissipation, QuadraticGrowthEnergy
from biogrowth.errors import NoEquilibriumError
from biogrowth.evolution import GrowthSystem
from biogrowth.growth_kinematics import growth_kinematics
from biogrowth.mechanics import Model
from biogrowth.protocol import Load, Protocol
from biogrowth.simulation import Simulation

TWO_PI = 2.0 * np.pi
RI, RM, RO = 0.71, 0.97, 1.10          # rabbit carotid radii (mm), MODEL.md §9


# ---------------------------------------------------------------------------------- builders
def media(kappa_g=1.0, K=30.0, kappa_hat=0.0, omega1=0.0, omega2=0.0, outer=RM):
    return Layer(RI, outer, HGO(3.0, 2.36, 0.84, (29.0, -29.0)), QuadraticGrowthEnergy(kappa_g, kappa_hat),
                 QuadraticDissipation(K), omega1=omega1, omega2=omega2, name="media")


def adventitia(kappa_g=2.0, K=10.0, kappa_hat=0.0, omega1=0.0, omega2=0.0):
    return Layer(RM, RO, HGO(0.3, 0.56, 0.71, (62.0, -62.0)), QuadraticGrowthEnergy(kappa_g, kappa_hat),
                 QuadraticDissipation(K), omega1=omega1, omega2=omega2, name="adventitia")


def two_layer_eigen(kh_media=0.0, kh_adv=0.0):
    """Two HGO layers with constant and linear eigenstrains: the least symmetric paper scene."""
    return Artery([media(kappa_hat=kh_media, omega1=0.05, omega2={"a": -0.1, "b": 0.12}),
                   adventitia(kappa_hat=kh_adv, omega1=-0.03, omega2=0.04)])


def monoclinic_layer():
    """A single layer with a law using I2, I4..I9 and unequal fibre angles (non-zero shear)."""
    def energy(I):
        return (1.5 * (I.I1 - 3.0) + 0.2 * (I.I2 - 3.0) + 0.5 * (I.I4 - 1.0) ** 2
                + 0.3 * (I.I6 - 1.0) ** 2 + 0.1 * (I.I5 - 1.0) ** 2 + 0.05 * (I.I7 - 1.0) ** 2
                + 0.2 * (I.I8 - I.I9) ** 2)
    law = Monoclinic(energy, fiber_angles=(40.0, -20.0))
    return Artery([Layer(RI, RO, law, QuadraticGrowthEnergy(1.0), QuadraticDissipation(30.0),
                         omega2=0.05, name="mono")])


ARTERIES = {"hgo-two-layers-eigenstrains": two_layer_eigen, "monoclinic": monoclinic_layer}


def laws(artery, directions=None):
    """The layers' growth energies bound to the growth kinematics (isotropic by default)."""
    return [layer.growth_energy.for_growth(growth_kinematics(directions)) for layer in artery]


def wavy_g(model, amplitude=0.1, k=8.0):
    """A smooth non-uniform growth field ``1 + a sin(k R)`` of every growth unknown, ``(m, N)``
    (each component with its own phase)."""
    return 1.0 + amplitude * np.sin(k * model.grid.R + np.arange(model.m)[:, None])


def stored_energy(model, g, s, lam, growth):
    """``E = 2 pi sum_j w_j W_j (dv/dR)_j`` at fixed ``g`` (MODEL.md §7), from the local energy only."""
    fl = model.fields(g, s, lam, growth, "none")
    return TWO_PI * float(model.grid.w @ (fl.local.W * fl.dvdR))


def d4(f, x, h):
    """4th-order central difference."""
    return (8.0 * (f(x + h) - f(x - h)) - (f(x + 2 * h) - f(x - 2 * h))) / (12.0 * h)


# ---------------------------------------------------------------------------------- neo-Hookean
MU = 3.0


def neo_hookean_tube():
    return Artery([Layer(RI, RO, NeoHookean(MU), QuadraticGrowthEnergy(1.0), QuadraticDissipation(30.0))])


def closed_form_pressure(r_i, lam):
    """``p_i = Int_{r_i}^{r_o} mu (l_t^2 - l_r^2) / r dr`` with ``R^2 = R_i^2 + lam (r^2 - r_i^2)``."""
    def integrand(r):
        R = np.sqrt(RI ** 2 + lam * (r * r - r_i * r_i))
        l_t = r / R
        l_r = 1.0 / (l_t * lam)
        return MU * (l_t ** 2 - l_r ** 2) / r

    r_o = np.sqrt(r_i ** 2 + (RO ** 2 - RI ** 2) / lam)
    value, err = quad(integrand, r_i, r_o, epsabs=0.0, epsrel=1e-13, limit=200)
    assert err <= 1e-13 * abs(value)
    return value


def limit_pressure(lam):
    return MU / lam * np.log(RO / RI)


@pytest.mark.parametrize("lam", [1.0, 1.25, 0.85])
@pytest.mark.parametrize("fraction", [0.1, 0.6, 0.95])
def test_neo_hookean_inflation_matches_closed_form(lam, fraction):
    artery = neo_hookean_tube()
    m = Model(artery, 12)
    p_i = fraction * limit_pressure(lam)
    fl = m.solve(np.ones((1, m.grid.size)), Load(p_i, 0.0, "stretch", lam, 0.0), laws(artery), (RI ** 2, 1.0),
                 time=0.0)
    assert fl.lam == lam
    assert fl.P == pytest.approx(p_i, rel=1e-13)
    # the closed form, evaluated at the computed radius, gives back the applied pressure
    assert closed_form_pressure(fl.r_i, lam) == pytest.approx(p_i, rel=1e-10, abs=0)
    # and the whole radial map is the incompressible one
    r_exact = np.sqrt(fl.r_i ** 2 + (m.grid.R ** 2 - RI ** 2) / lam)
    np.testing.assert_allclose(fl.r, r_exact, rtol=1e-13, atol=0)
    # stress is from the same closed form: sigma_rr(R_i) = -p_i, sigma_rr(R_o) = 0
    assert fl.sigma_rr[0] == pytest.approx(-p_i, rel=1e-12)
    assert abs(fl.sigma_rr[-1]) <= 1e-12 * p_i


def _numbers(text):
    return [float(x) for x in re.findall(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?", text)]


def _names(text, value, rel=1e-5):
    """True when ``text`` prints ``value`` (to the 6 significant figures of a %g)."""
    return any(abs(x - value) <= rel * abs(value) for x in _numbers(text))


@pytest.mark.parametrize("lam", [1.0, 1.3])
def test_limit_pressure_of_neo_hookean_tube(lam):
    artery = neo_hookean_tube()
    m = Model(artery, 10)
    limit = limit_pressure(lam)
    g = np.ones((1, m.grid.size))
    with pytest.raises(NoEquilibriumError) as info:
        m.solve(g, Load(1.001 * limit, 0.0, "stretch", lam, 0.0), laws(artery), (RI ** 2, 1.0), time=7.5)
    err = info.value
    assert err.requested == 1.001 * limit
    assert err.largest is not None
    assert err.largest < limit
    assert err.largest > (1.0 - 1e-3) * limit
    assert err.time == 7.5
    message = str(err)
    assert _names(message, err.requested), message
    assert _names(message, err.largest), message
    assert not _names(message, limit * 0.9)            # guard: the matcher is not trivially true
    assert "7.5" in message, message
    # just below the limit the tube inflates (to a large radius) and the pressure is met
    fl = m.solve(g, Load(0.999 * limit, 0.0, "stretch", lam, 0.0), laws(artery), (RI ** 2, 1.0), time=7.5)
    assert fl.P == pytest.approx(0.999 * limit, rel=1e-12)
    assert fl.r_i > 3 * RI
    assert closed_form_pressure(fl.r_i, lam) == pytest.approx(0.999 * limit, rel=1e-8)


def test_limit_pressure_stops_a_simulation_with_a_clear_error():
    """The error surfaces through Simulation.run, at a recorded time, with that time's pressure."""
    artery = neo_hookean_tube()
    limit = limit_pressure(1.0)
    prot = Protocol([[0.0, 0.0], [4.0, 1.2 * limit]], {"stretch": 1.0})
    sim = Simulation(artery, prot, homeostatic_time=4.0, onset_time=4.0, nodes_per_layer=8)
    with pytest.raises(NoEquilibriumError) as info:
        sim.run(4.0)
    err = info.value
    assert err.time is not None and 0.0 < err.time <= 4.0
    assert err.requested == pytest.approx(prot.pressure(err.time), rel=1e-14)
    assert err.requested > limit and err.largest < limit
    assert _names(str(err), err.requested) and _names(str(err), err.largest)
    # every state recorded before the error was an equilibrium below the limit
    assert np.all(sim.history["p_i"] < limit)



def _largest_pressure(m, artery):
    """The largest pressure of the discrete tube under stretch 1 (its pressure-radius maximum)."""
    g = np.ones((1, m.grid.size))
    P = lambda x: m.fields(g, np.exp(x), 1.0, laws(artery), "none").P
    x0 = np.log(RI ** 2)
    res = minimize_scalar(lambda x: -P(x), bracket=(x0, x0 + 1.0), tol=1e-12)
    return -res.fun, res.x, P


@pytest.mark.parametrize("above", [1e-9, 1e-11])
def test_no_equilibrium_is_claimed_where_the_curve_is_flat_just_above_the_limit(above):
    """Within the residual tolerance of the largest reachable pressure the pressure-radius curve is
    too flat for the residual to fix the radius: such a point is not an equilibrium (Newton's
    correction must be small too). It was returned before, at r_i ~ 300 mm."""
    artery = neo_hookean_tube()
    m = Model(artery, 8)
    largest, x_max, P = _largest_pressure(m, artery)
    g = np.ones((1, m.grid.size))
    with pytest.raises(NoEquilibriumError):
        m.solve(g, Load(largest * (1 + above), 0.0, "stretch", 1.0, 0.0), laws(artery), (RI ** 2, 1.0), tol=1e-10)
    # just below it the radius returned is the equilibrium's, though the residual alone would allow far more
    p = largest * (1 - 1e-9)
    fl = m.solve(g, Load(p, 0.0, "stretch", 1.0, 0.0), laws(artery), (RI ** 2, 1.0), tol=1e-10)
    exact = np.exp(brentq(lambda x: P(x) - p, np.log(RI ** 2), x_max, xtol=1e-15))
    assert abs(fl.s / exact - 1) <= 1e-6
    # the batched Newton of a simulation's loading ramp says so too
    prot = Protocol([[0.0, 0.0], [5.0, largest * (1 + above)], [6.0, largest * (1 + above)]], {"stretch": 1.0})
    sim = Simulation(artery, prot, homeostatic_time=5.0, onset_time=6.0, nodes_per_layer=8, rtol=1e-4)
    with pytest.raises(NoEquilibriumError):
        sim.run(6.0)

# ---------------------------------------------------------------------------------- wall force
@pytest.mark.parametrize("make", ARTERIES.values(), ids=ARTERIES.keys())
@pytest.mark.parametrize("lam", [1.0, 1.1])
def test_wall_force_equals_direct_quadrature_and_tractions(make, lam):
    artery = make()
    m = Model(artery, 16)
    g = wavy_g(m)
    p_i = 6.7
    fl = m.solve(g, Load(p_i, 0.0, "stretch", lam, 0.0), laws(artery), (RI ** 2, 1.0))
    sigma_zz = fl.sigma_rr + fl.local.tau[1]
    N_direct = TWO_PI / lam * float(m.grid.w @ (sigma_zz * fl.dvdR))
    assert fl.N == pytest.approx(N_direct, rel=1e-11)
    # dv/dR as MODEL.md §4 defines it, and the radius of §2 from a cumulative quadrature
    E = np.exp(np.concatenate([layer.omega1(m.grid.R[s]) + layer.omega2(m.grid.R[s])
                               for layer, s in zip(artery, m.grid.slices)]))
    np.testing.assert_allclose(fl.dvdR, m.grid.R * g[0] ** 3 * E, rtol=1e-14)
    # boundary tractions
    assert fl.sigma_rr[0] == pytest.approx(-p_i, rel=1e-12)
    assert abs(fl.sigma_rr[-1]) <= 1e-12 * p_i
    # radius and radial traction are continuous across an interface (the node appears twice)
    for s0, s1 in zip(m.grid.slices, m.grid.slices[1:]):
        assert fl.r[s1.start] == pytest.approx(fl.r[s0.stop - 1], rel=1e-14)
        assert fl.sigma_rr[s1.start] == pytest.approx(fl.sigma_rr[s0.stop - 1], rel=1e-12, abs=1e-12 * p_i)
    # Lagrange multiplier p = sigma_bar_rr - sigma_rr
    np.testing.assert_allclose(fl.p, fl.local.sig[0] - fl.sigma_rr, rtol=1e-13, atol=1e-13 * p_i)


def _shear_computed(model, fl):
    """sigma_tz of every layer from the kinematics, never skipped."""
    from biogrowth.kinematics import log_stretches
    _, g_t, g_z = model.growth_kinematics.tensor(fl.g)
    e = log_stretches(model.grid.R, fl.r, fl.lam, g_t, g_z, model.omega2)
    return np.concatenate([kin.shear_stress(fl.local.Wi[:, s], e[:, s])
                           for kin, s in zip(model.kinematics, model.grid.slices)])


@pytest.mark.parametrize("make, skipped", [(two_layer_eigen, True), (monoclinic_layer, False),
                                           (lambda: Artery([Layer(RI, RO, HGO(3.0, 2.36, 0.84, (29.0, -40.0)),
                                                                  QuadraticGrowthEnergy(1.0),
                                                                  QuadraticDissipation(30.0))]), False)])
def test_shear_stress_is_skipped_only_where_it_vanishes(make, skipped):
    """sigma_tz is not computed for mirror fibres of a law whose families are alike (HGO at +-gamma,
    MODEL.md §4): there the full computation gives zero to rounding; unequal angles or families
    (a monoclinic law) are computed, and their shear is not small."""
    artery = make()
    m = Model(artery, 12)
    fl = m.solve(wavy_g(m), Load(6.7, 0.0, "stretch", 1.1, 0.0), laws(artery), (RI ** 2, 1.0))
    full, shear = _shear_computed(m, fl), m.shear(fl)
    stress = np.abs(fl.local.tau).max()
    assert (not any(m.sheared)) == skipped
    if skipped:
        assert np.all(shear == 0.0) and np.abs(full).max() <= 1e-14 * stress
    else:
        np.testing.assert_array_equal(shear, full)
        assert np.abs(full).max() > 1e-3 * stress


def test_force_and_closed_end_solutions_meet_their_axial_condition():
    artery = two_layer_eigen()
    m = Model(artery, 12)
    g = wavy_g(m)
    p_i, N, F = 6.7, 7.5, 3.0
    fl = m.solve(g, Load(p_i, 0.0, "force", N, 0.0), laws(artery), (RI ** 2, 1.0))
    assert fl.P == pytest.approx(p_i, rel=1e-12) and fl.N == pytest.approx(N, rel=1e-12)
    fc = m.solve(g, Load(p_i, 0.0, "closed_end", F, 0.0), laws(artery), (RI ** 2, 1.0))
    assert fc.P == pytest.approx(p_i, rel=1e-12)
    assert fc.N - np.pi * fc.r_i ** 2 * p_i == pytest.approx(F, rel=1e-11)
    # the closed-end solution, re-solved under stretch control at its lam, is the same state
    fs = m.solve(g, Load(p_i, 0.0, "stretch", fc.lam, 0.0), laws(artery), (RI ** 2, 1.0))
    assert fs.r_i == pytest.approx(fc.r_i, rel=1e-12) and fs.N == pytest.approx(fc.N, rel=1e-11)


# ---------------------------------------------------------------------------------- variational
@pytest.mark.parametrize("make", ARTERIES.values(), ids=ARTERIES.keys())
@pytest.mark.parametrize("lam", [1.0, 1.1])
def test_discrete_model_is_variational(make, lam):
    """``p_i = dE/dr_i / (2 pi r_i lam)`` and ``N = dE/dlam`` (fixed g) of the *discrete* energy."""
    artery = make()
    m = Model(artery, 10)                         # coarse on purpose: the identities are discrete
    g = wavy_g(m)
    gr = laws(artery)
    p_i = 6.7
    fl = m.solve(g, Load(p_i, 0.0, "stretch", lam, 0.0), gr, (RI ** 2, 1.0))
    r_i = fl.r_i
    dE_dri = d4(lambda x: stored_energy(m, g, x * x, lam, gr), r_i, 1e-4 * r_i)
    dE_dlam = d4(lambda x: stored_energy(m, g, r_i * r_i, x, gr), lam, 1e-4 * lam)
    assert dE_dri / (TWO_PI * r_i * lam) == pytest.approx(p_i, rel=1e-9)
    assert dE_dlam == pytest.approx(fl.N, rel=1e-9)
    # the same away from equilibrium: P(s, lam) and N(s, lam) are the energy's derivatives
    s, lam2 = (1.1 * r_i) ** 2, 1.05 * lam
    off = m.fields(g, s, lam2, gr, "y")
    ri2 = np.sqrt(s)
    dE_dri = d4(lambda x: stored_energy(m, g, x * x, lam2, gr), ri2, 1e-4 * ri2)
    dE_dlam = d4(lambda x: stored_energy(m, g, s, x, gr), lam2, 1e-4 * lam2)
    assert dE_dri / (TWO_PI * ri2 * lam2) == pytest.approx(off.P, rel=1e-9)
    assert dE_dlam == pytest.approx(off.N, rel=1e-9)
    # and the exact (s, lam)-derivatives the Newton solves use agree with differences of P, N
    for k, f in enumerate((lambda x: m.fields(g, x, lam2, gr, "none"),
                           lambda x: m.fields(g, s, x, gr, "none"))):
        x0 = (s, lam2)[k]
        assert off.P_y[k] == pytest.approx(d4(lambda x: f(x).P, x0, 1e-4 * x0), rel=1e-8)
        assert off.N_y[k] == pytest.approx(d4(lambda x: f(x).N, x0, 1e-4 * x0), rel=1e-8)


# ---------------------------------------------------------------------------------- convergence
@pytest.mark.parametrize("mode", ["stretch", "force"])
def test_spatial_convergence_is_exponential(mode):
    artery = two_layer_eigen()
    load = Load(6.7, 0.0, "stretch", 1.1, 0.0) if mode == "stretch" else Load(6.7, 0.0, "force", 7.5, 0.0)

    def solve(n):
        m = Model(artery, n)
        fl = m.solve(wavy_g(m), load, laws(artery), (RI ** 2, 1.0))
        return np.array([fl.r_i, fl.N, fl.lam])

    ref = solve(40)
    errors = {n: np.abs(solve(n) - ref) / np.abs(ref) for n in (4, 8, 16)}
    quantities = [0, 1] if mode == "stretch" else [0, 2]          # r_i, N  or  r_i, lam
    for q in quantities:
        e4, e8, e16 = errors[4][q], errors[8][q], errors[16][q]
        assert e4 > 1e-6, "the 4-node solution should be visibly under-resolved"
        assert e8 < 1e-2 * e4                       # orders of magnitude per doubling
        assert e16 < e8 and e16 < 1e-10
    if mode == "force":
        assert errors[16][1] < 1e-12              # N is imposed


# ---------------------------------------------------------------------------------- driving force
@pytest.mark.parametrize("make", ARTERIES.values(), ids=ARTERIES.keys())
@pytest.mark.parametrize("mode", ["stretch", "force"])
def test_driving_force_is_trace_of_stress_over_g(make, mode):
    artery = make()
    m = Model(artery, 12)
    g = wavy_g(m)
    load = Load(6.7, 0.0, "stretch", 1.05, 0.0) if mode == "stretch" else Load(6.7, 0.0, "force", 7.5, 0.0)
    fl = m.solve(g, load, laws(artery), (RI ** 2, 1.0))
    sigma_rr = fl.sigma_rr
    sigma_tt = sigma_rr + fl.local.tau[0]
    sigma_zz = sigma_rr + fl.local.tau[1]
    trace = sigma_rr + sigma_tt + sigma_zz
    scale = np.abs(sigma_rr) + np.abs(sigma_tt) + np.abs(sigma_zz) + np.abs(fl.p)
    g = g[0]
    assert np.all(np.abs(fl.M[0] - trace / g) <= 1e-12 * scale / g), np.max(np.abs(fl.M[0] - trace / g))
    # and the growth force adds -dpsi/dg = -kappa_g (g - 1)
    kappa = np.concatenate([np.full(s.stop - s.start, layer.growth_energy.kappa_g(0.0))
                            for layer, s in zip(artery, m.grid.slices)])
    np.testing.assert_allclose(fl.force[0], fl.M[0] - kappa * (g - 1.0), rtol=1e-14, atol=1e-14 * scale.max())


# ---------------------------------------------------------------------------------- Jacobian
def _loads(N_h):
    return {
        "stretch": Load(6.7, 0.3, "stretch", 1.05, 0.0),
        "force": Load(6.7, 0.3, "force", 1.1 * N_h, 0.2),
        "closed_end": Load(6.7, 0.3, "closed_end", 2.0, 0.2),
    }


@pytest.mark.parametrize("mode", ["stretch", "force", "closed_end"])
@pytest.mark.parametrize("kappa_hat", [(0.0, 0.0), (0.01, 0.02), (0.01, 0.0)], ids=["local", "shared", "mixed"])
@pytest.mark.parametrize("directions", [None, "rtz", "t"], ids=["isotropic", "rtz", "t"])
def test_growth_jacobian_matches_finite_differences(mode, kappa_hat, directions):
    """The exact Jacobian of the growth rates along the equilibrium (MODEL.md §6, §11) against central
    differences of the rates, for isotropic and anisotropic growth."""
    artery = two_layer_eigen(*kappa_hat)
    m = Model(artery, 8, directions)
    shared = kappa_hat[0] > 0 and kappa_hat[1] > 0
    assert m.n_dof == m.m * (m.grid.size - (1 if shared else 0))
    gr = laws(artery, directions)
    home = m.solve(np.ones((m.m, m.grid.size)), Load(5.36, 0.0, "stretch", 1.0, 0.0), gr, (RI ** 2, 1.0))
    load = _loads(home.N)[mode]
    system = GrowthSystem(m, gr, lambda t: load, home.M, (home.s, home.lam))
    # a non-uniform state: the first node of each degree of freedom sets its value, each component its own
    first = np.unique(m.dof, return_index=True)[1]
    u = (1.0 + 0.05 * np.sin(7.0 * m.grid.R[first] + np.arange(m.m)[:, None])).ravel()
    t = 10.0
    rates = system.rates(u, t, jac=True)
    J = rates.jac
    assert J.shape == (m.n_dof, m.n_dof)
    h = 1e-4
    J_fd = np.empty_like(J)
    for k in range(m.n_dof):
        du = np.zeros(m.n_dof)
        du[k] = h
        rate = lambda x: system.rates(u + x * du, t).udot          # noqa: E731
        J_fd[:, k] = (8 * (rate(1) - rate(-1)) - (rate(2) - rate(-2))) / (12 * h)
    scale = np.abs(J_fd).max()
    assert np.abs(J - J_fd).max() <= 1e-8 * scale, np.abs(J - J_fd).max() / scale
    # the full ODE Jacobian embeds it, with zero rows/columns for the bookkeeping integrals
    y = np.concatenate([u, np.zeros(4)])
    Jy = system.jac(t, y)
    np.testing.assert_allclose(Jy[:m.n_dof, :m.n_dof], J, rtol=1e-12, atol=1e-12 * scale)
    assert not np.any(Jy[m.n_dof:]) and not np.any(Jy[:, m.n_dof:])
