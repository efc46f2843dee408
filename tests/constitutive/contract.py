"""Reusable contract tests for constitutive laws (Cantera / PyBaMM style).

One base class per contract (:class:`ElasticEnergyContract`, :class:`GrowthEnergyContract`,
:class:`DissipationContract`, :class:`EigenstrainContract`); each concrete law gets a
``Test...`` subclass in ``test_laws.py`` that sets ``law_class`` and implements
``make_law(data)`` (hypothesis draws the parameters). ``test_meta.py`` fails when a concrete
law of :mod:`biogrowth.constitutive` has no such subclass.

The checks themselves are plain functions (``check_*``) so that ``test_sensitivity.py`` can
feed them deliberately wrong laws and prove that they fail.

Finite-difference tolerances (used throughout)
----------------------------------------------
A central difference ``D(h) = (f(x+h) - f(x-h)) / 2h`` has truncation error ``c h^2`` with
``c = f'''/6`` and rounding error about ``eps |f| / h``; ``h = eps^(1/3) * max(1, |x|)``
(about 6e-6) balances the two. The error of ``D(h)`` is *estimated from the energy alone*
(never from the derivative under test) by step doubling: ``D(2h) - D(h) = 3 c h^2 + rounding``,
which bounds the truncation error of ``D(h)`` three times over. A derivative passes when

    |analytic - D(h)| <= FD_RTOL |D(h)| + |D(2h) - D(h)| + ROUNDING_SAFETY noise / h,

``noise`` the larger of ``eps |f|`` on the stencil and the measured rounding noise of ``f``
(:func:`noise_level`). ``FD_RTOL = 1e-6`` is the agreement asked for: a wrong
factor, sign or missing term (relative errors of order 1) fails by six orders of magnitude,
while a correct derivative of a smooth law has an actual FD error near 1e-10. Identities that
hold algebraically (no finite difference) are checked to rounding, ``~ 64 eps`` times the sum of
the magnitudes of the terms involved.
"""
from __future__ import annotations

import inspect
from math import comb

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from biogrowth.constitutive import N_INVARIANTS
from biogrowth.kinematics import (CylindricalInvariants, principal_stress,
                                  stress_hessian)

EPS = np.finfo(float).eps
TINY = np.finfo(float).tiny
#: central-difference step relative to max(1, |x|): balances h^2 truncation and eps/h rounding
FD_STEP = EPS ** (1.0 / 3.0)
#: relative agreement demanded of an analytic derivative with its (error-estimated) FD
FD_RTOL = 1e-6
#: rounding of a central difference is ~ eps |f| / h; this is the safety factor on that bound
ROUNDING_SAFETY = 100.0
#: algebraic identities: a sum of m terms has rounding error <= ~m eps sum|terms|; 64 covers m <= 27
IDENTITY_SAFETY = 64.0

#: hypothesis examples per property test (modest: the suite runs in seconds)
MAX_EXAMPLES = 25
CONTRACT_SETTINGS = settings(max_examples=MAX_EXAMPLES, deadline=None,
                             suppress_health_check=[HealthCheck.too_slow])

# ----------------------------------------------------------------------------------------
# strategies
# ----------------------------------------------------------------------------------------
E_MIN, E_MAX = -0.4, 0.6
N_POINTS = st.integers(min_value=1, max_value=3)


def _log_strain(lo=E_MIN, hi=E_MAX):
    return st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False)


@st.composite
def incompressible_log_stretches(draw, n=N_POINTS):
    """Admissible deformations: ``e_t, e_z`` in [-0.4, 0.6], ``e_r = -e_t - e_z``; shape (3, n)."""
    m = draw(n) if isinstance(n, st.SearchStrategy) else n
    pts = draw(st.lists(st.tuples(_log_strain(), _log_strain()), min_size=m, max_size=m))
    e_t, e_z = np.array(pts, dtype=float).T
    return np.stack([-e_t - e_z, e_t, e_z])


@st.composite
def compressible_log_stretches(draw, n=N_POINTS):
    """Three independent log stretches in [-0.4, 0.6]; shape (3, n) (``I3 != 1`` in general)."""
    m = draw(n) if isinstance(n, st.SearchStrategy) else n
    pts = draw(st.lists(st.tuples(_log_strain(), _log_strain(), _log_strain()),
                        min_size=m, max_size=m))
    return np.array(pts, dtype=float).T


def fibre_angles():
    """Two fibre angles in degrees, each in [-90, 90] (so up to 180 degrees apart)."""
    a = st.floats(min_value=-90.0, max_value=90.0, allow_nan=False)
    return st.tuples(a, a)


def growth_factors(n):
    return st.lists(st.floats(min_value=0.5, max_value=2.0), min_size=n, max_size=n).map(
        lambda v: np.array(v, dtype=float))


# ----------------------------------------------------------------------------------------
# finite differences with an a-posteriori error estimate
# ----------------------------------------------------------------------------------------
def step_for(x):
    """The central-difference step for the values ``x``: ``eps^(1/3) max(1, |x|)``."""
    return FD_STEP * np.maximum(1.0, np.abs(x))


#: stencil offsets in units of h: D(h), D(2h), then seven points h/4 apart for the noise
OFFSETS = np.array([1.0, -1.0, 2.0, -2.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75])


def tile_like(a, X):
    """Repeat per-point data ``a`` (last axis n) to match a stencil batch ``X`` (last axis r n)."""
    a = np.asarray(a)
    return np.tile(a, X.shape[-1] // a.shape[-1])


def central_difference(f, x, k, h=None):
    """Derivative of ``f`` along row ``k`` of ``x`` (shape (m, n); ``f`` maps it to (..., n)).

    Returns ``(D(h), allowed_error)`` where ``allowed_error`` is the step-doubling estimate of
    the truncation error plus the rounding bound (module docstring); both have ``f``'s shape.
    The whole stencil is evaluated in one vectorised call, the points side by side: a closure
    ``f`` that captures per-point data must expand it with :func:`tile_like`.
    """
    x = np.asarray(x, dtype=float)
    n, r = x.shape[-1], len(OFFSETS)
    h = np.broadcast_to(step_for(x[k]) if h is None else h, (n,))
    X = np.tile(x, r)
    X[k] = X[k] + np.repeat(OFFSETS, n) * np.tile(h, r)
    F = np.asarray(f(X), dtype=float)
    F = np.moveaxis(F.reshape(F.shape[:-1] + (r, n)), -2, 0)          # (r, ..., n)
    taken = X[k].reshape(r, n)                 # divide by the steps actually taken (rounded)
    d1 = (F[0] - F[1]) / (taken[0] - taken[1])
    d2 = (F[2] - F[3]) / (taken[2] - taken[3])
    # below the smallest normal number relative precision is lost (subnormals): TINY floor
    noise = np.maximum(EPS * np.max(np.abs(F[:4]), axis=0) + TINY, noise_level(F[4:]))
    return d1, np.abs(d2 - d1) + ROUNDING_SAFETY * noise / h


def noise_level(v):
    """Rounding noise (standard deviation) of samples ``v`` of ``f`` on seven points ``h/4``
    apart, after Moré & Wild's ECnoise.

    ``eps |f|`` underestimates the noise when ``f`` is a small difference of large terms
    (``exp(b x^2) - 1`` near ``x = 0``, ``mu/2 (I1 - 3)`` near the identity). The 4th-6th
    differences of the smooth part are ``<= f^(4) (h/4)^4 ~ 1e-23 f^(4)`` while those of
    independent noise of deviation ``s`` have deviation ``sqrt(C(2m, m)) s``; the largest
    normalised difference estimates ``s``.
    """
    est = [np.abs(np.diff(v, n=m, axis=0)) / np.sqrt(comb(2 * m, m)) for m in (4, 5, 6)]
    return np.max(np.concatenate(est, axis=0), axis=0)


def assert_matches_fd(analytic, fd, allowed, what, rtol=FD_RTOL):
    """``|analytic - fd| <= rtol |fd| + allowed`` elementwise, with a readable failure."""
    analytic = np.asarray(analytic, dtype=float)
    fd = np.broadcast_to(fd, analytic.shape)
    tol = rtol * np.abs(fd) + allowed
    err = np.abs(analytic - fd)
    bad = ~(err <= tol)
    if bad.any():
        idx = np.unravel_index(np.argmax(np.where(bad, err / np.maximum(tol, 1e-300), 0)), err.shape)
        raise AssertionError(
            f"{what}: analytic {analytic[idx]!r} vs finite difference {fd[idx]!r} at index {idx} "
            f"(error {err[idx]:.3e} > tolerance {tol[idx]:.3e}; {int(bad.sum())} entries fail)")


def assert_rounding_close(a, b, scale, what, safety=IDENTITY_SAFETY):
    """``|a - b| <= safety eps scale``: for identities that hold exactly up to rounding."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    # below the smallest normal number relative precision is lost (subnormals): TINY floor
    tol = safety * EPS * np.asarray(scale, dtype=float) + TINY
    err = np.abs(a - b)
    if not np.all(err <= tol):
        i = np.unravel_index(np.argmax(err - tol), np.broadcast(err, tol).shape)
        raise AssertionError(f"{what}: {np.broadcast_to(a, err.shape)[i]!r} vs "
                             f"{np.broadcast_to(b, err.shape)[i]!r} (error {err[i]:.3e}, "
                             f"rounding tolerance {np.broadcast_to(tol, err.shape)[i]:.3e})")


# ----------------------------------------------------------------------------------------
# elastic-energy checks
# ----------------------------------------------------------------------------------------
def kinematics_for(law):
    return CylindricalInvariants(law.fiber_angles)


def check_shapes(law, I):
    n = I.shape[1:]
    W, dW = law.energy(I), law.gradient(I)
    assert np.shape(W) == n
    assert np.shape(dW) == (N_INVARIANTS,) + n
    assert np.shape(law.hessian(I)) == (N_INVARIANTS, N_INVARIANTS) + n
    # evaluating a batch equals evaluating each point alone
    for j in range(I.shape[1]):
        col = I[:, j:j + 1]
        np.testing.assert_array_equal(law.energy(col), W[j:j + 1])
        np.testing.assert_array_equal(law.gradient(col), dW[:, j:j + 1])


def check_zero_at_identity(law):
    inv = kinematics_for(law)
    I = inv.invariants(np.zeros((3, 1)))
    # W(I(0)) = 0 up to the rounding of I (a few eps |I_i|) propagated by W_i
    scale = np.sum(np.abs(law.gradient(I)) * np.abs(I), axis=0) + EPS
    assert_rounding_close(law.energy(I), 0.0, scale, "energy at the identity")


def check_stress_free_reference(law):
    """At e = 0 the stress is a pure pressure: sigma_r = sigma_t = sigma_z."""
    inv = kinematics_for(law)
    I, G, _ = inv.evaluate(np.zeros((3, 1)), second=False)
    W = law.gradient(I)
    s = principal_stress(W, G)
    # rounding of the terms, and of the invariants themselves (I4 = cos^2 + sin^2 is 1 only to an ulp)
    # carried into W_i by the Hessian: |W_ij| eps |I_j| (a stiff k1 with k2 = 0 makes it the larger)
    dW = np.einsum("ijn,jn->in", np.abs(law.hessian(I)), np.abs(I))
    scale = np.sum((np.abs(W) + dW)[:, None, :] * np.abs(G), axis=(0, 1))
    assert_rounding_close(s - s.mean(axis=0), 0.0, scale, "deviatoric stress at the identity")


def check_gradient(law, I):
    W = law.gradient(I)
    for k in range(N_INVARIANTS):
        fd, allowed = central_difference(law.energy, I, k)
        assert_matches_fd(W[k], fd, allowed, f"dW/dI{k + 1}")


def check_hessian(law, I, H=None):
    H = law.hessian(I) if H is None else H
    for k in range(N_INVARIANTS):
        fd, allowed = central_difference(law.gradient, I, k)
        assert_matches_fd(H[:, k], fd, allowed, f"d(dW/dI_i)/dI{k + 1}")


def check_hessian_symmetric(law, I, H=None):
    H = law.hessian(I) if H is None else H
    scale = np.max(np.abs(H), axis=(0, 1))
    assert_rounding_close(H, np.swapaxes(H, 0, 1), scale, "Hessian symmetry")


def energy_of_log_stretches(law):
    inv = kinematics_for(law)
    return lambda e: law.energy(inv.invariants(e))


def check_principal_stress(law, e):
    """sigma_bar_aa = l_a dW/dl_a = dW/de_a with the three e_a independent (MODEL.md §4)."""
    inv = kinematics_for(law)
    I, G, _ = inv.evaluate(e, second=False)
    s = principal_stress(law.gradient(I), G)
    for a in range(3):
        fd, allowed = central_difference(energy_of_log_stretches(law), e, a)
        assert_matches_fd(s[a], fd, allowed, f"sigma_bar[{'rtz'[a]}] vs dW/de_{'rtz'[a]}")


def check_stress_hessian(law, e):
    inv = kinematics_for(law)
    I, G, H = inv.evaluate(e)
    S = stress_hessian(law.gradient(I), law.hessian(I), G, H)

    def stress(x):
        Ix, Gx, _ = inv.evaluate(x, second=False)
        return principal_stress(law.gradient(Ix), Gx)

    for b in range(3):
        fd, allowed = central_difference(stress, e, b)
        assert_matches_fd(S[:, b], fd, allowed, f"d sigma_bar / d e_{'rtz'[b]}")
    assert_rounding_close(S, np.swapaxes(S, 0, 1), np.max(np.abs(S), axis=(0, 1)),
                          "stress Hessian symmetry")


def invariants_after_regrowth(inv, e, g):
    """``I`` as a function of a new growth factor ``g'`` (row 0 of the argument) at fixed F.

    ``F = l g`` is fixed, so ``e_a(g') = e_a(g) - ln(g'/g)``: changing ``g`` to ``g (1 + eps)``
    lowers every ``e_a`` by ``ln(1 + eps)``.
    """
    return lambda gp: inv.invariants(tile_like(e, gp) - np.log(gp[0] / tile_like(g, gp)))


def check_families_alike(law, I):
    """``W`` unchanged and ``W_i`` swapped when the fibre families swap (``I4 <-> I6``, ``I5 <-> I7``)."""
    swap = [0, 1, 2, 5, 6, 3, 4, 7, 8]
    W, Wi = law.energy(I), law.gradient(I)
    scale = np.abs(W) + np.abs(Wi * I).sum(axis=0)
    assert_rounding_close(law.energy(I[swap]), W, scale, "W after swapping the fibre families")
    assert_rounding_close(law.gradient(I[swap]), Wi[swap], np.abs(Wi).max(axis=0), "W_i after the swap")
    # and the gradient the solver takes, from derivatives()
    assert_rounding_close(law.derivatives(I[swap], False)[1], Wi[swap], np.abs(Wi).max(axis=0),
                          "W_i of derivatives() after the swap")


def dI_dg_fixed_F(G, g):
    """``dI_i/dg`` at fixed deformation (the paper's frak I_i; MODEL.md §6): every ``e_a`` falls by ``dg/g``.
    (The solver writes the driving force directly as ``(sigma_bar_aa - p)/g_a``, MODEL.md §11; this is the
    definition it is checked against.)"""
    return -G.sum(axis=1) / g


def check_dI_dg_fixed_F(inv, e, g):
    """``dI_dg_fixed_F`` (the paper's frak I) against an independent FD in g at fixed F."""
    _, G, _ = inv.evaluate(e, second=False)
    dI = dI_dg_fixed_F(G, g)
    fd, allowed = central_difference(invariants_after_regrowth(inv, e, g), g[None, :], 0)
    assert_matches_fd(dI, fd, allowed, "dI/dg at fixed F")


def check_driving_force_identity(law, e, g):
    """``-sum_i W_i dI_i/dg|_F = tr(sigma_bar)/g`` (MODEL.md §6), algebraically and by FD of W."""
    inv = kinematics_for(law)
    I, G, _ = inv.evaluate(e, second=False)
    W = law.gradient(I)
    dI = dI_dg_fixed_F(G, g)
    lhs = -np.sum(W * dI, axis=0)
    trace = principal_stress(W, G).sum(axis=0) / g
    assert_rounding_close(lhs, trace, np.sum(np.abs(W * dI), axis=0), "-W_i dI_i/dg vs tr(sigma)/g")
    # independent of dI_dg_fixed_F: differentiate the energy itself in g at fixed F
    regrow = invariants_after_regrowth(inv, e, g)
    fd, allowed = central_difference(lambda gp: law.energy(regrow(gp)), g[None, :], 0)
    assert_matches_fd(-trace, fd, allowed, "dW/dg at fixed F vs -tr(sigma_bar)/g")


# ----------------------------------------------------------------------------------------
# batching over variants (biogrowth.constitutive.batch)
# ----------------------------------------------------------------------------------------
def batch_of(law, draw_law, n=2):
    """``law`` and up to ``n`` more drawn laws of its structure (and ``law`` again, so at least two)."""
    more = [draw_law() for _ in range(n)]
    return [law] + [m for m in more if m.structure() == law.structure()] + [law]


def check_batch(laws, evaluate, points):
    """A stacked law on all variants' points at once gives each variant's own values, to rounding.

    ``evaluate(law, p)`` returns a tuple of arrays whose last axis runs over the points ``p``;
    ``points`` is one point set per variant (same size), joined variant-major along the last axis.
    """
    from biogrowth.constitutive import expand, stack

    n = np.shape(points[0])[-1]
    joined = np.concatenate(points, axis=-1) if np.ndim(points[0]) else np.array(points)
    together = evaluate(expand(stack(laws), n), joined)
    for v, (law, p) in enumerate(zip(laws, points)):
        alone = evaluate(law, p)
        for a, b in zip(together, alone):
            part = np.asarray(a)[..., v * n:(v + 1) * n]
            np.testing.assert_allclose(part, np.broadcast_to(b, part.shape), rtol=4 * EPS, atol=0)


def contract(**strategies):
    """Mark ``contract_<name>(self, data, ...)`` as a property of the contract.

    Every subclass of :class:`LawContract` gets its own hypothesis test ``test_<name>``
    (so each law has its own example database entry and its own ``max_examples``), drawing
    ``data=st.data()`` and the given ``strategies``.
    """
    def mark(body):
        body._contract_strategies = dict(data=st.data(), **strategies)
        return body
    return mark


def _hypothesis_test(cls, name, body):
    def test(self, *args, **kwargs):
        return body(self, *args, **kwargs)
    test.__name__, test.__qualname__ = name, f"{cls.__qualname__}.{name}"
    test.__module__, test.__doc__ = cls.__module__, body.__doc__
    test.__signature__ = inspect.signature(body)
    run = settings(max_examples=cls.max_examples, deadline=None,
                   suppress_health_check=[HealthCheck.too_slow])
    return run(given(**body._contract_strategies)(test))


class LawContract:
    """Common root of every contract test class; ``law_class`` is what it covers."""

    #: the class under test (``test_meta.py`` maps concrete laws to test classes through this)
    law_class: type | None = None
    #: hypothesis examples for each contract property
    max_examples: int = MAX_EXAMPLES

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        for attr in dir(cls):
            body = getattr(cls, attr)
            if attr.startswith("contract_") and hasattr(body, "_contract_strategies"):
                name = "test_" + attr[len("contract_"):]
                if name not in cls.__dict__:          # an explicit test_<name> wins
                    setattr(cls, name, _hypothesis_test(cls, name, body))

    def make_law(self, data):
        raise NotImplementedError(f"{type(self).__name__} must implement make_law(data)")


class ElasticEnergyContract(LawContract):
    """Every elastic energy: derivatives consistent with the energy, stress with the kinematics."""

    #: the reference configuration is stress free up to a pressure (sigma_r = sigma_t = sigma_z)
    stress_free_reference: bool = True
    #: energy vanishes at e = 0
    zero_at_identity: bool = True

    def nonsmooth(self, law, I):
        """Points (columns of ``I``) too close to a kink of the law for a finite difference;
        a law whose derivatives jump (tension-only fibres) overrides this."""
        return np.zeros(I.shape[1], dtype=bool)

    def smooth_columns(self, law, x, I=None):
        """The columns of ``x`` (``I`` or ``e``) whose FD stencils do not straddle a kink."""
        I = x if I is None else I
        keep = ~self.nonsmooth(law, I)
        return x[:, keep] if keep.any() else None

    def points(self, data, law):
        """Invariants at admissible (incompressible) deformations, away from kinks."""
        I = kinematics_for(law).invariants(data.draw(incompressible_log_stretches()))
        return self.smooth_columns(law, I)

    def strains(self, data, law):
        """Independent (compressible) log stretches, away from kinks."""
        e = data.draw(compressible_log_stretches())
        return self.smooth_columns(law, e, kinematics_for(law).invariants(e))

    @contract()
    def contract_shapes_and_batching(self, data):
        law = self.make_law(data)
        check_shapes(law, kinematics_for(law).invariants(data.draw(incompressible_log_stretches())))

    @contract()
    def contract_batches_over_variants(self, data):
        """Stacked with laws of its structure, the law evaluates every variant in one call."""
        law = self.make_law(data)
        laws = batch_of(law, lambda: self.make_law(data))
        inv = kinematics_for(law)
        n = data.draw(N_POINTS)
        points = [inv.invariants(data.draw(incompressible_log_stretches(n))) for _ in laws]
        check_batch(laws, lambda lw, I: (lw.energy(I), lw.gradient(I), lw.hessian(I), *lw.derivatives(I)[:2]),
                    points)

    @contract()
    def contract_unused_invariants_have_zero_derivatives(self, data):
        """The solver contracts only over ``invariants_used``: the rest must be exactly zero."""
        law = self.make_law(data)
        I = kinematics_for(law).invariants(data.draw(incompressible_log_stretches()))
        unused = [k for k in range(N_INVARIANTS) if k not in law.invariants_used]
        assert np.all(law.gradient(I)[unused] == 0.0)
        H = law.hessian(I)
        assert np.all(H[unused] == 0.0) and np.all(H[:, unused] == 0.0)

    @contract()
    def contract_zero_at_identity(self, data):
        if not self.zero_at_identity:
            return
        check_zero_at_identity(self.make_law(data))

    @contract()
    def contract_stress_free_reference(self, data):
        if not self.stress_free_reference:
            return
        check_stress_free_reference(self.make_law(data))

    @contract()
    def contract_gradient_matches_energy(self, data):
        law = self.make_law(data)
        I = self.points(data, law)
        assume(I is not None)
        check_gradient(law, I)

    @contract()
    def contract_hessian_matches_gradient(self, data):
        law = self.make_law(data)
        I = self.points(data, law)
        assume(I is not None)
        H = law.hessian(I)
        check_hessian(law, I, H)
        check_hessian_symmetric(law, I, H)

    @contract()
    def contract_principal_stress_is_energy_derivative(self, data):
        law = self.make_law(data)
        e = self.strains(data, law)
        assume(e is not None)
        check_principal_stress(law, e)

    @contract()
    def contract_stress_hessian(self, data):
        law = self.make_law(data)
        e = self.strains(data, law)
        assume(e is not None)
        check_stress_hessian(law, e)

    @contract()
    def contract_families_alike(self, data):
        """A law that declares ``families_alike`` is unchanged when the two fibre families swap
        (``I4 <-> I6``, ``I5 <-> I7``), its gradient swapped with them (what makes sigma_tz vanish for
        mirror fibres, MODEL.md §4, which the solver then skips)."""
        law = self.make_law(data)
        if law.families_alike:
            check_families_alike(law, kinematics_for(law).invariants(data.draw(compressible_log_stretches())))

    @contract()
    def contract_driving_force_identity(self, data):
        law = self.make_law(data)
        e = self.strains(data, law)
        assume(e is not None)
        g = data.draw(growth_factors(e.shape[1]))
        check_dI_dg_fixed_F(kinematics_for(law), e, g)
        check_driving_force_identity(law, e, g)


# ----------------------------------------------------------------------------------------
# growth energy (MODEL.md §6, §11: a function of the growth vector, (m, points))
# ----------------------------------------------------------------------------------------
def growth_kinematics_all():
    """Every growth kinematics: isotropic, and anisotropic in each non-empty subset of r, t, z."""
    from itertools import combinations

    from biogrowth.growth_kinematics import Anisotropic, Isotropic
    subsets = [c for n in (1, 2, 3) for c in combinations("rtz", n)]
    return [Isotropic()] + [Anisotropic(c) for c in subsets]


def growth_vectors(m, n):
    """``(m, n)`` growth factors."""
    return st.lists(st.floats(min_value=0.5, max_value=2.0), min_size=m * n, max_size=m * n).map(
        lambda v: np.array(v, dtype=float).reshape(m, n))


def check_growth_derivatives(law, g, I):
    """Shapes of every derivative of a growth energy of the vector ``g`` ``(m, n)``, each against a
    finite difference of the derivative below it (energy -> gradient -> Hessian)."""
    m, n = g.shape
    assert np.shape(law.energy(g, I)) == (n,)
    assert np.shape(law.dg(g, I)) == (m, n)
    assert np.shape(law.dgdg(g, I)) == (m, m, n)
    assert np.shape(law.dI(g, I)) == (N_INVARIANTS, n)
    assert np.shape(law.dIdI(g, I)) == (N_INVARIANTS, N_INVARIANTS, n)
    assert np.shape(law.dgdI(g, I)) == (m, N_INVARIANTS, n)
    dg, dgdg, dI, dIdI, dgdI = law.dg(g, I), law.dgdg(g, I), law.dI(g, I), law.dIdI(g, I), law.dgdI(g, I)
    for k in range(m):
        fd, allowed = central_difference(lambda x: law.energy(x, tile_like(I, x)), g, k)
        assert_matches_fd(dg[k], fd, allowed, f"dpsi/dg_{k}")
        fd, allowed = central_difference(lambda x: law.dg(x, tile_like(I, x)), g, k)
        assert_matches_fd(dgdg[:, k], fd, allowed, f"d2psi/dg dg_{k}")
        fd, allowed = central_difference(lambda x: law.dI(x, tile_like(I, x)), g, k)
        assert_matches_fd(dgdI[k], fd, allowed, f"d(dpsi/dI)/dg_{k}")
    assert_rounding_close(dgdg, np.swapaxes(dgdg, 0, 1), np.abs(dgdg).max(axis=(0, 1)), "Hessian symmetry")
    for k in range(N_INVARIANTS):
        fd, allowed = central_difference(lambda x: law.energy(tile_like(g, x), x), I, k)
        assert_matches_fd(dI[k], fd, allowed, f"dpsi/dI{k + 1}")
        fd, allowed = central_difference(lambda x: law.dI(tile_like(g, x), x), I, k)
        assert_matches_fd(dIdI[:, k], fd, allowed, f"d(dpsi/dI_i)/dI{k + 1}")
        fd, allowed = central_difference(lambda x: law.dg(tile_like(g, x), x), I, k)
        assert_matches_fd(dgdI[:, k], fd, allowed, f"d(dpsi/dg)/dI{k + 1}")
    if not law.depends_on_invariants:
        assert not np.any(dI) and not np.any(dIdI) and not np.any(dgdI), \
            "depends_on_invariants is False but an I-derivative is non-zero"


def _same_law(a, b, g, I):
    for name in ("energy", "dg", "dgdg"):
        np.testing.assert_array_equal(getattr(a, name)(g, I), getattr(b, name)(g, I),
                                      err_msg=f"frozen laws differ in {name}")
    assert a.kappa_hat == b.kappa_hat
    np.testing.assert_array_equal(a.gradient_moduli, b.gradient_moduli)


def check_frozen(law, t, g, I):
    """``frozen(t)`` is constant in time, keeps ``kappa_hat`` and its binding, and is the same law on
    each interval ``[b_k, b_{k+1})`` between breakpoints."""
    bps = list(law.breakpoints())
    assert all(np.isfinite(bps)), bps
    assert all(b > a for a, b in zip(bps, bps[1:])), f"breakpoints must increase: {bps}"
    f = law.frozen(t)
    assert f.breakpoints() == [], "a frozen law must not step again"
    assert f.kappa_hat == law.kappa_hat and f.kinematics == law.kinematics
    _same_law(f.frozen(t + 1e3), f, g, I)          # frozen is frozen
    edges = [-np.inf] + bps + [np.inf]
    k = int(np.searchsorted(bps, t, side="right"))  # t in [edges[k], edges[k+1])
    lo, hi = edges[k], edges[k + 1]
    # the same law on the whole interval: at its start ("just after" a breakpoint includes
    # it), inside, and one ulp before its end
    if np.isfinite(lo) and np.isfinite(hi):
        inside = [lo, 0.5 * (lo + hi), np.nextafter(hi, -np.inf)]
    elif np.isfinite(lo):
        inside = [lo, lo + 1.0, lo + 1e3]
    elif np.isfinite(hi):
        inside = [hi - 1e3, hi - 1.0, np.nextafter(hi, -np.inf)]
    else:
        inside = [t - 1e3, t + 1e3]
    for s in inside:
        _same_law(law.frozen(s), f, g, I)
    if not bps:
        _same_law(f, law, g, I)


class _BoundContract(LawContract):
    """A law bound to a growth kinematics drawn from all of them (isotropic, every set of
    directions). ``make_law`` may read ``self.growth`` (the kinematics drawn) to give parameters per
    direction."""

    growth = None

    def bound_law(self, data):
        self.growth = data.draw(st.sampled_from(growth_kinematics_all()), label="kinematics")
        return self.make_law(data).for_growth(self.growth)


class GrowthEnergyContract(_BoundContract):
    def points(self, data):
        e = data.draw(incompressible_log_stretches())
        I = CylindricalInvariants(data.draw(fibre_angles())).invariants(e)
        return data.draw(growth_vectors(self.growth.m, e.shape[1])), I

    @contract()
    def contract_derivatives_match_energy(self, data):
        law = self.bound_law(data)
        g, I = self.points(data)
        check_growth_derivatives(law, g, I)

    @contract()
    def contract_batches_over_variants(self, data):
        """Frozen and stacked with laws of its structure, the law evaluates every variant in one call."""
        law = self.bound_law(data)
        laws = [lw.frozen(0.0) for lw in batch_of(law, lambda: self.make_law(data).for_growth(self.growth))]
        pts = [self.points(data) for _ in laws]
        n = min(g.shape[1] for g, _ in pts)
        m = self.growth.m
        points = [np.vstack([g[:, :n], I[:, :n]]) for g, I in pts]

        def evaluate(lw, p):
            g, I = p[:m], p[m:]
            return (lw.energy(g, I), lw.dg(g, I), lw.dgdg(g, I), lw.dI(g, I), lw.dIdI(g, I), lw.dgdI(g, I))
        check_batch(laws, evaluate, points)

    @contract(t=st.floats(min_value=-50.0, max_value=100.0))
    def contract_frozen_respects_breakpoints(self, data, t):
        law = self.bound_law(data)
        g, I = self.points(data)
        check_frozen(law, t, g, I)
        for b in law.breakpoints():                # exactly at and just around each step
            check_frozen(law, b, g, I)
            check_frozen(law, np.nextafter(b, -np.inf), g, I)

    @contract()
    def contract_frozen_derivatives(self, data):
        law = self.bound_law(data)
        g, I = self.points(data)
        t = data.draw(st.sampled_from([0.0] + list(law.breakpoints())), label="t")
        check_growth_derivatives(law.frozen(t), g, I)


# ----------------------------------------------------------------------------------------
# dissipation potential (MODEL.md §6-7, §11: a function of the rate of the growth vector)
# ----------------------------------------------------------------------------------------
def rates(m):
    r = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)
    return st.integers(1, 6).flatmap(lambda n: st.lists(r, min_size=m * n, max_size=m * n)).map(
        lambda v: np.array(v, dtype=float).reshape(m, -1))


def check_dissipation_origin(phi, m):
    z = np.zeros((m, 3))
    assert np.all(phi.potential(z) == 0), "phi(0) must be 0"
    assert np.all(phi.force(z) == 0), "phi'(0) must be 0"
    assert np.all(phi.dissipation(z) == 0)


def check_dissipation_positive(phi, x):
    d = phi.dissipation(x)
    assert np.shape(d) == np.shape(x)[1:]
    np.testing.assert_array_equal(d, (phi.force(x) * x).sum(axis=0))
    assert np.all(d >= 0), f"negative dissipation {d} at rates {x}"
    assert np.all(phi.potential(x) >= 0), "phi must be non-negative (convex, minimum 0 at 0)"
    K = np.moveaxis(phi.stiffness(x), -1, 0)
    assert np.all(np.linalg.eigvalsh(0.5 * (K + np.swapaxes(K, 1, 2))) > 0), "phi'' must be positive definite"


def check_convexity(phi, x, y, a):
    lhs = phi.potential(a * x + (1 - a) * y)
    rhs = a * phi.potential(x) + (1 - a) * phi.potential(y)
    # the two sides are evaluated in floating point: allow rounding of the larger side
    tol = IDENTITY_SAFETY * EPS * (np.abs(lhs) + np.abs(rhs))
    assert np.all(lhs <= rhs + tol), f"phi not convex: {lhs} > {rhs}"


def check_dissipation_derivatives(phi, x):
    K = phi.stiffness(x)
    for k in range(x.shape[0]):
        fd, allowed = central_difference(lambda y: phi.potential(y), x, k)
        assert_matches_fd(phi.force(x)[k], fd, allowed, f"phi'_{k} vs FD of phi")
        fd, allowed = central_difference(lambda y: phi.force(y), x, k)
        assert_matches_fd(K[:, k], fd, allowed, f"phi''[:, {k}] vs FD of phi'")
    assert_rounding_close(K, np.swapaxes(K, 0, 1), np.abs(K).max(axis=(0, 1)), "phi'' symmetry")


class DissipationContract(_BoundContract):
    def rates(self, data):
        return data.draw(rates(self.growth.m), label="rates")

    @contract()
    def contract_origin(self, data):
        check_dissipation_origin(self.bound_law(data), self.growth.m)

    @contract()
    def contract_positive_dissipation(self, data):
        law = self.bound_law(data)
        check_dissipation_positive(law, self.rates(data))

    @contract(a=st.floats(0.0, 1.0))
    def contract_convex(self, data, a):
        law = self.bound_law(data)
        x, y = self.rates(data), self.rates(data)
        n = min(x.shape[1], y.shape[1])
        check_convexity(law, x[:, :n], y[:, :n], a)

    @contract()
    def contract_batches_over_variants(self, data):
        """Stacked with laws of its structure, the law evaluates every variant in one call."""
        law = self.bound_law(data)
        x = self.rates(data)
        laws = batch_of(law, lambda: self.make_law(data).for_growth(self.growth))
        check_batch(laws, lambda lw, r: (lw.potential(r), lw.force(r), lw.stiffness(r), lw.dissipation(r)),
                    [x * (1 + v) for v in range(len(laws))])

    @contract()
    def contract_force_and_stiffness_match_potential(self, data):
        law = self.bound_law(data)
        check_dissipation_derivatives(law, self.rates(data))


# ----------------------------------------------------------------------------------------
# eigenstrain fields
# ----------------------------------------------------------------------------------------
def radii():
    return st.lists(st.floats(min_value=0.1, max_value=5.0), min_size=3, max_size=6,
                    unique=True).map(lambda v: np.array(v, dtype=float))


def check_eigenstrain_field(field, R):
    from biogrowth.constitutive import as_eigenstrain
    w = field(R)
    assert np.shape(w) == np.shape(R) and np.all(np.isfinite(w))
    assert np.shape(field(R.reshape(1, -1))) == (1, R.size)
    assert np.shape(field(float(R[0]))) == ()
    # is_zero says exactly whether the field vanishes (at three or more distinct radii)
    assert field.is_zero == bool(np.all(w == 0.0)), (field, w)
    # the scene form round-trips
    np.testing.assert_array_equal(as_eigenstrain(field.to_scene())(R), w)
    assert as_eigenstrain(field) is field
    repr(field)


class EigenstrainContract(LawContract):
    @contract(R=radii())
    def contract_field(self, data, R):
        check_eigenstrain_field(self.make_law(data), R)
