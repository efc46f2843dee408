"""The contract checks can fail: each is fed a deliberately wrong law (or kinematic formula)
at fixed points and must raise. A mutation of relative size 1e-4 is used where possible,
100 times the tolerance, so these also show the checks are not vacuous at their tolerance."""
from __future__ import annotations

import numpy as np
import pytest

from biogrowth.growth_kinematics import Anisotropic, Isotropic

from biogrowth.constitutive import (HGO, ConstantEigenstrain, NeoHookean, QuadraticDissipation,
                                    QuadraticGrowthEnergy)
from biogrowth.kinematics import CylindricalInvariants

from . import contract as c

E = np.array([[-0.3, 0.05, -0.6], [0.1, 0.3, 0.5], [0.2, -0.35, 0.1]])   # (3, 3) log stretches
E_INC = np.stack([-E[1] - E[2], E[1], E[2]])
G = np.array([0.8, 1.1, 1.6])


def hgo():
    return HGO(3.0, 2.36, 0.84, (29.0, -40.0))


def invariants(law, e=E_INC):
    return CylindricalInvariants(law.fiber_angles).invariants(e)


class GradientOff(NeoHookean):
    def gradient(self, I):
        W = super().gradient(I)
        W[0] *= 1 + 1e-4
        return W


class HGOGradientMissingExp(HGO):
    def gradient(self, I):
        W = super().gradient(I)
        W[3] = self.k1 * (I[3] - 1.0)          # drops exp(k2 (I4-1)^2)
        return W


class HGOHessianMissingTerm(HGO):
    def hessian(self, I):
        H = super().hessian(I)
        x = I[3] - 1.0
        H[3, 3] = self.k1 * np.exp(self.k2 * x * x)     # drops 2 k2 x^2
        return H


class HessianAsymmetric(HGO):
    def hessian(self, I):
        H = super().hessian(I)
        H[3, 5] = 1e-3
        return H


class ResidualStress(NeoHookean):
    """W = mu/2 (I1-3) + (I4-1): a linear fibre term stresses the reference configuration."""
    fiber_angles = (30.0, -30.0)

    def energy(self, I):
        return super().energy(I) + (I[3] - 1.0)

    def gradient(self, I):
        W = super().gradient(I)
        W[3] = 1.0
        return W


class NotZeroAtIdentity(NeoHookean):
    def energy(self, I):
        return 0.5 * self.mu * I[0]


def test_wrong_gradient_is_caught():
    with pytest.raises(AssertionError, match="dW/dI1"):
        c.check_gradient(GradientOff(2.0), invariants(NeoHookean(1.0)))
    law = HGOGradientMissingExp(3.0, 2.36, 0.84, (29.0, -40.0))
    with pytest.raises(AssertionError, match="dW/dI4"):
        c.check_gradient(law, invariants(law))
    # the same gradient error shows up as a stress that is not the energy derivative
    with pytest.raises(AssertionError, match="sigma_bar"):
        c.check_principal_stress(law, E)


def test_wrong_hessian_is_caught():
    law = HGOHessianMissingTerm(3.0, 2.36, 0.84, (29.0, -40.0))
    with pytest.raises(AssertionError, match="dI4"):
        c.check_hessian(law, invariants(law))
    with pytest.raises(AssertionError, match="d sigma_bar"):
        c.check_stress_hessian(law, E)
    law = HessianAsymmetric(3.0, 2.36, 0.84, (29.0, -40.0))
    with pytest.raises(AssertionError, match="symmetry"):
        c.check_hessian_symmetric(law, invariants(law))


def test_reference_state_checks_fail_when_they_should():
    with pytest.raises(AssertionError, match="deviatoric"):
        c.check_stress_free_reference(ResidualStress(1.0))
    with pytest.raises(AssertionError, match="identity"):
        c.check_zero_at_identity(NotZeroAtIdentity(1.0))


class HGOStifferSecondFamily(HGO):
    """Still claims families_alike, but the second family is 1e-4 stiffer."""
    def energy(self, I):
        return super().energy(I) + 1e-4 * self._fibre(I[5])[0]

    def gradient(self, I):
        W = super().gradient(I)
        W[5] *= 1 + 1e-4
        return W


def test_families_alike_is_checked():
    """A law whose families differ by 1e-4 fails the swap check; the genuine HGO passes it."""
    law = HGOStifferSecondFamily(3.0, 2.36, 0.84, (29.0, -40.0))
    with pytest.raises(AssertionError, match="swap"):
        c.check_families_alike(law, invariants(law))
    c.check_families_alike(hgo(), invariants(hgo()))
    c.check_families_alike(hgo() + NeoHookean(1.0), invariants(hgo()))
    assert NeoHookean(1.0).families_alike and (hgo() + NeoHookean(1.0)).families_alike   # isotropic: trivially

    class DerivativesOff(HGO):               # derivatives() disagrees with gradient() in the second family
        def derivatives(self, I, second=True):
            W, Wi, H = super().derivatives(I, second)
            Wi[5] *= 1 + 1e-4
            return W, Wi, H
    with pytest.raises(AssertionError, match="derivatives"):
        c.check_families_alike(DerivativesOff(3.0, 2.36, 0.84, (29.0, -40.0)), invariants(hgo()))


def test_wrong_kinematics_is_caught(monkeypatch):
    """A 1e-4 error in dI4/de (G), in the stress Hessian assembly or in dI/dg is caught."""
    law = HGO(3.0, 2.36, 0.84, (29.0, -40.0)) + NeoHookean(1.0)

    class BadG(CylindricalInvariants):
        def __init__(self, angles=None):
            super().__init__(angles)
            k = len(self.used)                 # the rows of I, then of G (3 i + a), then of H
            self._IGH = self._IGH.copy()
            self._IGH[k + 9:k + 12] *= 1 + 1e-4     # dI4/de: G rows 3 i + a, i = 3 (I4)
            self._IG = self._IGH[:4 * k]
            self._IGr = self._IGr.copy()           # and the rows the solver's reduced() uses
            self._IGr[k + 9:k + 12] *= 1 + 1e-4

    monkeypatch.setattr(c, "CylindricalInvariants", BadG)
    with pytest.raises(AssertionError, match="sigma_bar"):
        c.check_principal_stress(law, E)
    monkeypatch.undo()

    def no_second_order(W_i, W_ij, G_, H):
        return np.einsum("ijn,ian,jbn->abn", W_ij, G_, G_)
    monkeypatch.setattr(c, "stress_hessian", no_second_order)
    with pytest.raises(AssertionError, match="d sigma_bar"):
        c.check_stress_hessian(law, E)
    monkeypatch.undo()

    monkeypatch.setattr(c, "dI_dg_fixed_F", lambda G_, g: -G_.sum(axis=1) / g * (1 + 1e-4))
    with pytest.raises(AssertionError, match="dI/dg"):
        c.check_dI_dg_fixed_F(CylindricalInvariants((29.0, -40.0)), E, G)
    monkeypatch.undo()
    # and the genuine functions pass at the same points
    c.check_principal_stress(law, E)
    c.check_stress_hessian(law, E)
    c.check_dI_dg_fixed_F(CylindricalInvariants((29.0, -40.0)), E, G)
    c.check_driving_force_identity(law, E, G)


class GrowthDgOff(QuadraticGrowthEnergy):
    def dg(self, g, I):
        return super().dg(g, I) * (1 + 1e-4)


class GrowthCrossTermForgotten(QuadraticGrowthEnergy):
    """A coupling ``c/2 (g_0 - 1)(g_1 - 1)`` in the energy and gradient, but not in the Hessian."""

    def energy(self, g, I):
        return super().energy(g, I) + 0.5 * (g[0] - 1) * (g[1] - 1)

    def dg(self, g, I):
        return super().dg(g, I) + 0.5 * (g[::-1] - 1)


class GrowthLeftContinuous(QuadraticGrowthEnergy):
    """Uses the value *before* a breakpoint at the breakpoint itself."""

    def frozen(self, t):
        return QuadraticGrowthEnergy(self.kappa_g(np.nextafter(t, -np.inf)), self.kappa_hat).for_growth(
            self.kinematics)


class GrowthForgetsKappaHat(QuadraticGrowthEnergy):
    def frozen(self, t):
        return QuadraticGrowthEnergy(self.kappa_g(t), 0.0).for_growth(self.kinematics)


def test_wrong_growth_law_is_caught():
    I, g = invariants(hgo()), G[None]
    iso = Isotropic()
    with pytest.raises(AssertionError, match="dpsi/dg"):
        c.check_growth_derivatives(GrowthDgOff(0.1).for_growth(iso), g, I)
    two = np.stack([G, G[::-1]])
    with pytest.raises(AssertionError, match="d2psi/dg dg"):
        c.check_growth_derivatives(GrowthCrossTermForgotten(0.1).for_growth(Anisotropic("rt")), two, I)
    law = GrowthLeftContinuous([[0, 0.1], [20, 0.001]]).for_growth(iso)
    with pytest.raises(AssertionError, match="frozen laws differ"):
        c.check_frozen(law, 20.0, g, I)
    with pytest.raises(AssertionError):
        c.check_frozen(GrowthForgetsKappaHat([[0, 0.1], [20, 0.001]], 0.5).for_growth(iso), 3.0, g, I)
    c.check_frozen(QuadraticGrowthEnergy([[0, 0.1], [20, 0.001]], 0.5).for_growth(iso), 20.0, g, I)
    c.check_growth_derivatives(QuadraticGrowthEnergy(0.1).for_growth(Anisotropic("rt")), two, I)


class NegativeDissipation(QuadraticDissipation):
    def force(self, rate):
        return -super().force(rate)


class NonConvex(QuadraticDissipation):
    def potential(self, rate):
        return super().potential(rate) - np.square(np.square(rate)).sum(axis=0)


class OffsetForce(QuadraticDissipation):
    def potential(self, rate):
        return 0.5 * (self.moduli * (np.square(rate - 1.0) - 1.0)).sum(axis=0)

    def force(self, rate):
        return self.moduli * (np.asarray(rate) - 1.0)


class ForceOff(QuadraticDissipation):
    def force(self, rate):
        return super().force(rate) * (1 + 1e-4)


class StiffnessNotSymmetric(QuadraticDissipation):
    def stiffness(self, rate):
        out = super().stiffness(rate)
        out[0, 1] += 1e-3
        return out


def test_wrong_dissipation_is_caught():
    iso, two = Isotropic(), Anisotropic("rz")
    x = np.array([[-3.0, 0.5, 2.0]])
    with pytest.raises(AssertionError, match="negative dissipation"):
        c.check_dissipation_positive(NegativeDissipation(1.0).for_growth(iso), x)
    with pytest.raises(AssertionError, match="not convex"):
        c.check_convexity(NonConvex(1.0).for_growth(iso), np.array([[-2.0]]), np.array([[2.0]]), 0.5)
    with pytest.raises(AssertionError, match="phi'"):
        c.check_dissipation_origin(OffsetForce(1.0).for_growth(iso), 1)
    with pytest.raises(AssertionError, match="phi'_0 vs FD"):
        c.check_dissipation_derivatives(ForceOff(1.0).for_growth(iso), x)
    with pytest.raises(AssertionError, match="phi''"):
        c.check_dissipation_derivatives(StiffnessNotSymmetric(1.0).for_growth(two), np.vstack([x, -x]))
    c.check_dissipation_derivatives(QuadraticDissipation(1.0).for_growth(two), np.vstack([x, -x]))


class LyingZero(ConstantEigenstrain):
    @property
    def is_zero(self):
        return True


def test_wrong_eigenstrain_is_caught():
    with pytest.raises(AssertionError):
        c.check_eigenstrain_field(LyingZero(0.2), np.array([0.7, 0.8, 0.9]))
