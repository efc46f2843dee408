"""Kinematics (MODEL.md §2-4) against direct tensor formulas and finite differences.

The finite-difference machinery (and its error model) is the constitutive contract's,
``tests/constitutive/contract.py``; pytest puts ``tests/`` on ``sys.path`` for this file.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad

from biogrowth.kinematics import (CylindricalInvariants, log_stretches,
                                  principal_stress)

from constitutive.contract import (CONTRACT_SETTINGS, EPS, assert_matches_fd,
                                   assert_rounding_close, central_difference,
                                   check_dI_dg_fixed_F, compressible_log_stretches, dI_dg_fixed_F, fibre_angles,
                                   growth_factors, incompressible_log_stretches, tile_like)


def fibres(angles):
    g1, g2 = np.radians(angles)
    return np.array([0.0, np.cos(g1), np.sin(g1)]), np.array([0.0, np.cos(g2), np.sin(g2)])


def tensor_invariants(C, N1, N2):
    """I1..I9 of a general symmetric 3x3 ``C`` from their definitions (MODEL.md §3)."""
    I1 = np.trace(C)
    return np.array([
        I1,
        0.5 * (I1 ** 2 - np.trace(C @ C)),
        np.linalg.det(C),
        N1 @ C @ N1,
        N1 @ C @ C @ N1,
        N2 @ C @ N2,
        N2 @ C @ C @ N2,
        (N1 @ N2) * (N1 @ C @ N2),
        (N1 @ N2) ** 2,
    ])


def tensor_dI_dC(C, N1, N2):
    """Symmetric derivatives ``dI_i/dC`` (9, 3, 3), written from the definitions."""
    eye = np.eye(3)
    sym = lambda a, b: 0.5 * (np.outer(a, b) + np.outer(b, a))  # noqa: E731
    return np.array([
        eye,
        np.trace(C) * eye - C,
        np.linalg.det(C) * np.linalg.inv(C),
        np.outer(N1, N1),
        2.0 * sym(N1, C @ N1),
        np.outer(N2, N2),
        2.0 * sym(N2, C @ N2),
        (N1 @ N2) * sym(N1, N2),       # the signed N1 . N2 (MODEL.md §4, §8.6)
        np.zeros((3, 3)),
    ])


def per_point(e, angles, fn):
    N1, N2 = fibres(angles)
    return np.stack([fn(np.diag(np.exp(2.0 * e[:, j])), N1, N2) for j in range(e.shape[1])],
                    axis=-1)


# ----------------------------------------------------------------------------------------
# invariants
# ----------------------------------------------------------------------------------------
@CONTRACT_SETTINGS
@given(e=compressible_log_stretches(), angles=fibre_angles())
def test_invariants_match_tensor_definitions(e, angles):
    inv = CylindricalInvariants(angles)
    direct = per_point(e, angles, tensor_invariants)
    I, _, _ = inv.evaluate(e)
    np.testing.assert_array_equal(I, inv.invariants(e))
    # two rounding paths to the same numbers: terms are at most I1^3 (I3 <= (I1/3)^3)
    assert_rounding_close(I, direct, np.maximum(1.0, direct[0]) ** 3, "invariants")


@pytest.mark.parametrize("angles", [(60.0, -60.0), (80.0, -80.0), (-45.0, 90.0), (90.0, -90.0)])
def test_fibres_more_than_90_degrees_apart(angles):
    """I8 carries the sign of cos(g1 - g2): sqrt(I9) would lose it."""
    e = np.array([[-0.3], [0.2], [0.1]])
    I = CylindricalInvariants(angles).invariants(e)[:, 0]
    g1, g2 = np.radians(angles)
    cg = np.cos(g1 - g2)
    assert cg < 0
    lt2, lz2 = np.exp(0.4), np.exp(0.2)
    expected = cg * (np.cos(g1) * np.cos(g2) * lt2 + np.sin(g1) * np.sin(g2) * lz2)
    assert I[7] == pytest.approx(expected, rel=1e-14, abs=1e-15)
    assert I[8] == pytest.approx(cg ** 2, rel=1e-14)
    unsigned = np.sqrt(I[8]) * (np.cos(g1) * np.cos(g2) * lt2 + np.sin(g1) * np.sin(g2) * lz2)
    if abs(unsigned) > 1e-12:
        assert I[7] != pytest.approx(unsigned, rel=1e-3)
    # cos^2, not cos^4, in I5 (MODEL.md §8.3)
    assert I[4] == pytest.approx(np.cos(g1) ** 2 * lt2 ** 2 + np.sin(g1) ** 2 * lz2 ** 2, rel=1e-14)


@CONTRACT_SETTINGS
@given(e=incompressible_log_stretches(), angles=fibre_angles())
def test_incompressible_reduced_forms(e, angles):
    """With det C = 1: I3 = 1 and I2 = l_r^-2 + l_t^-2 + l_z^-2 (MODEL.md §3)."""
    I = CylindricalInvariants(angles).invariants(e)
    scale = np.exp(2.0 * np.abs(e)).sum(axis=0) ** 2
    assert_rounding_close(I[2], 1.0, scale, "I3")
    assert_rounding_close(I[1], np.exp(-2.0 * e).sum(axis=0), scale, "I2")


@CONTRACT_SETTINGS
@given(e=compressible_log_stretches(), angles=fibre_angles())
def test_first_and_second_derivatives(e, angles):
    inv = CylindricalInvariants(angles)
    I, G, H = inv.evaluate(e)
    assert G.shape == (9, 3) + e.shape[1:] and H.shape == (9, 3, 3) + e.shape[1:]
    assert inv.evaluate(e, second=False)[2] is None
    for a in range(3):
        fd, allowed = central_difference(inv.invariants, e, a)
        assert_matches_fd(G[:, a], fd, allowed, f"dI/de_{'rtz'[a]}")
        fd, allowed = central_difference(lambda x: inv.evaluate(x, second=False)[1], e, a)
        assert_matches_fd(H[:, :, a], fd, allowed, f"d2I/de de_{'rtz'[a]}")
    assert_rounding_close(H, np.swapaxes(H, 1, 2), np.max(np.abs(H), axis=(1, 2), keepdims=True),
                          "d2I/de2 symmetry")


@CONTRACT_SETTINGS
@given(e=compressible_log_stretches(), angles=fibre_angles(), law_rows=st.booleans())
def test_derivatives_along_the_incompressible_directions(e, angles, law_rows):
    """``reduced``: derivatives in (e_t, e_z) with e_r = c - e_t - e_z, by finite differences, and
    the same I, dI/de as ``evaluate`` (also for the rows of one law only)."""
    inv = CylindricalInvariants(angles, (0, 3, 5) if law_rows else None)
    I, G, Gr, Hr = inv.reduced(e)
    I0, G0, _ = inv.evaluate(e)
    np.testing.assert_array_equal(I, I0)
    np.testing.assert_array_equal(G, G0)
    c = e.sum(axis=0)

    def along(x, what):                     # x = (e_t, e_z); e_r follows
        full = np.stack([tile_like(c, x) - x[0] - x[1], x[0], x[1]])
        I_, G_, Gr_, _ = inv.reduced(full)
        return I_[inv.used] if what == "I" else Gr_
    for a in range(2):
        fd, allowed = central_difference(lambda x: along(x, "I"), e[1:], a)
        assert_matches_fd(Gr[:, a], fd, allowed, f"dI/de_{'tz'[a]} along e_r = c - e_t - e_z")
        fd, allowed = central_difference(lambda x: along(x, "G"), e[1:], a)
        assert_matches_fd(Hr[:, :, a], fd, allowed, f"d2I/de de_{'tz'[a]} along e_r = c - e_t - e_z")


@CONTRACT_SETTINGS
@given(e=compressible_log_stretches(), angles=fibre_angles(), data=st.data())
def test_dI_dg_at_fixed_F(e, angles, data):
    """frak I_i: g -> g (1 + eps) at fixed F lowers every e_a by ln(1 + eps)."""
    g = data.draw(growth_factors(e.shape[1]))
    check_dI_dg_fixed_F(CylindricalInvariants(angles), e, g)
    inv = CylindricalInvariants(angles)
    _, G, _ = inv.evaluate(e, second=False)
    # I3 = det C is not stationary: dI3/dg = -6 I3 / g (it is 1 only on solutions)
    I3 = inv.invariants(e)[2]
    np.testing.assert_allclose(dI_dg_fixed_F(G, g)[2], -6.0 * I3 / g, rtol=1e-14)


# ----------------------------------------------------------------------------------------
# stretches of the grown, inflated and extended tube
# ----------------------------------------------------------------------------------------
@CONTRACT_SETTINGS
@given(r_i=st.floats(0.3, 1.5), lam=st.floats(0.7, 1.6), amp=st.floats(-0.3, 0.5),
       wave=st.floats(0.0, 20.0), a1=st.floats(-0.5, 0.5), b1=st.floats(-0.5, 0.5),
       a2=st.floats(-2.0, 0.5), b2=st.floats(-0.5, 1.6))
def test_log_stretches_match_the_closed_forms(r_i, lam, amp, wave, a1, b1, a2, b2):
    """r^2 = r_i^2 + (2/lam) Int_{R_i}^R xi g^3 e^{omega1+omega2}: then l_r = r_R/(g e^omega1)
    = R g^2 e^omega2 / (lam r), l_t = r/(R g e^omega2), l_z = lam/g and l_r l_t l_z = 1."""
    R_i = 0.71
    g = lambda R: 1.0 + amp * np.sin(wave * (R - R_i)) ** 2       # noqa: E731  g > 0.7
    w1 = lambda R: a1 + b1 * R                                     # noqa: E731
    w2 = lambda R: a2 + b2 * R                                     # noqa: E731
    source = lambda x: x * g(x) ** 3 * np.exp(w1(x) + w2(x))       # noqa: E731

    def radius(R):
        integral = quad(source, R_i, R, epsabs=0.0, epsrel=1e-13, limit=200)[0]
        return np.sqrt(r_i ** 2 + 2.0 / lam * integral)

    R = np.linspace(R_i, 1.10, 5)[1:]
    r = np.array([radius(x) for x in R])
    e = log_stretches(R, r, lam, g(R), g(R), w2(R))
    l_r, l_t, l_z = np.exp(e)
    # direct closed forms: a handful of roundings of O(1) numbers
    assert_rounding_close(l_t, r / (R * g(R) * np.exp(w2(R))), l_t, "l_t")
    assert_rounding_close(l_z, lam / g(R), l_z, "l_z")
    assert_rounding_close(l_r, R * g(R) ** 2 * np.exp(w2(R)) / (lam * r), l_r, "l_r closed form")
    assert_rounding_close(l_r * l_t * l_z, 1.0, 1.0, "J")
    # l_r from the radial gradient of the integral: r_R by central differences of the
    # quadrature (the contract's error model: step doubling + measured quadrature noise)
    r_R, allowed = central_difference(lambda X: np.array([radius(x) for x in X[0]]), R[None, :], 0)
    l_r_fd = r_R / (g(R) * np.exp(w1(R)))
    assert_matches_fd(l_r, l_r_fd, allowed / (g(R) * np.exp(w1(R))), "l_r = r_R / (g e^omega1)")
    # and r_R = R g^3 e^{omega1+omega2} / (lam r) exactly (derivative of the r^2 formula)
    assert_matches_fd(R * g(R) ** 3 * np.exp(w1(R) + w2(R)) / (lam * r), r_R, allowed, "r_R")


# ----------------------------------------------------------------------------------------
# stress: sigma_bar = 2 F dW/dC F^T
# ----------------------------------------------------------------------------------------
@CONTRACT_SETTINGS
@given(data=st.data(), angles=fibre_angles())
def test_tensor_derivatives_of_the_invariants(data, angles):
    """The reference dI/dC used below, against FD of the definitions for a general
    symmetric positive definite C (off-diagonal terms included)."""
    N1, N2 = fibres(angles)
    A = np.array(data.draw(st.lists(st.floats(-0.4, 0.4), min_size=9, max_size=9))).reshape(3, 3)
    C = np.eye(3) + 0.5 * (A + A.T)
    C = C @ C                                          # SPD
    S = tensor_dI_dC(C, N1, N2)
    for a in range(3):
        for b in range(a, 3):
            D = np.zeros((3, 3))
            D[a, b] = D[b, a] = 1.0
            # directional derivative along the symmetric D is S : D = (2 - delta_ab) S_ab
            def f(x, D=D):
                return np.stack([tensor_invariants(C + t * D, N1, N2) for t in x[0]], axis=-1)
            fd, allowed = central_difference(f, np.zeros((1, 1)), 0)
            assert_matches_fd((2.0 - (a == b)) * S[:, a, b, None], fd, allowed, f"dI/dC_{a}{b}")


@CONTRACT_SETTINGS
@given(e=compressible_log_stretches(), angles=fibre_angles(),
       W=st.lists(st.floats(-5.0, 5.0), min_size=9, max_size=9))
def test_stress_components_match_the_tensor_formula(e, angles, W):
    """sigma_bar = 2 F (sum_i W_i dI_i/dC) F^T with F = diag(l): the diagonal is
    principal_stress, the tz component shear_stress (for any W_i; the formula is linear)."""
    inv = CylindricalInvariants(angles)
    N1, N2 = fibres(angles)
    W_i = np.repeat(np.array(W)[:, None], e.shape[1], axis=1)
    _, G, _ = inv.evaluate(e, second=False)
    diag, shear = principal_stress(W_i, G), inv.shear_stress(W_i, e)
    for j in range(e.shape[1]):
        F = np.diag(np.exp(e[:, j]))
        terms = 2.0 * F @ (W_i[:, j, None, None] * tensor_dI_dC(F @ F, N1, N2)) @ F
        sigma = terms.sum(axis=0)
        # rounding scale: the terms with |N1|, |N2|, so that N1 . N2 = cos(g1 - g2) counts as the sum of
        # magnitudes it is made of (near g1 - g2 = 90 deg it is a cancellation: relative error ~ eps / cos)
        bound = 2.0 * F @ (np.abs(W_i[:, j, None, None]) * tensor_dI_dC(F @ F, np.abs(N1), np.abs(N2))) @ F
        scale = np.abs(bound).sum(axis=0)
        assert_rounding_close(diag[:, j], np.diag(sigma), np.diag(scale), "sigma_bar diagonal")
        assert_rounding_close(shear[j], sigma[1, 2], scale[1, 2], "sigma_bar tz")
        assert_rounding_close(sigma[0, 1], 0.0, scale[0, 1], "sigma_bar rt")
        assert_rounding_close(sigma[0, 2], 0.0, scale[0, 2], "sigma_bar rz")


@CONTRACT_SETTINGS
@given(e=compressible_log_stretches(), angle=st.floats(-90.0, 90.0),
       W=st.lists(st.floats(-5.0, 5.0), min_size=9, max_size=9))
def test_shear_vanishes_for_symmetric_families(e, angle, W):
    """g2 = -g1 with equal properties (W4 = W6, W5 = W7): sigma_tz = 0 (MODEL.md §4)."""
    W = np.array(W)
    W[5], W[6] = W[3], W[4]
    W_i = np.repeat(W[:, None], e.shape[1], axis=1)
    inv = CylindricalInvariants((angle, -angle))
    shear = inv.shear_stress(W_i, e)
    c = np.exp(2.0 * np.abs(e)).max(axis=0)
    assert_rounding_close(shear, 0.0, 2.0 * np.abs(W).sum() * c ** 3, "sigma_tz")


def test_shear_by_hand():
    """One point worked by hand: a single fibre at 45 degrees, only W4 = 1."""
    e = np.array([[-0.2], [0.15], [0.05]])
    W_i = np.zeros((9, 1))
    W_i[3] = 1.0
    s = CylindricalInvariants((45.0, 0.0)).shear_stress(W_i, e)
    # sigma_tz = 2 l_t l_z W4 (N1 (x) N1)_tz = 2 l_t l_z * 1/2
    assert s[0] == pytest.approx(np.exp(0.2), rel=4 * EPS)
