"""Holzapfel-Gasser-Ogden fibre-reinforced law (the paper's eq. Fung-material)."""
from __future__ import annotations

import numpy as np

from ..errors import check_bool, check_number

from .elastic import ElasticEnergy, check_fiber_angles, zeros_gradient, zeros_hessian


class HGO(ElasticEnergy):
    """``W = mu/2 (I1-3) + sum_{j=4,6} k1/(2 k2) (exp(k2 (I_j-1)^2) - 1)``.

    Two fibre families at ``fiber_angles = (gamma1, gamma2)`` degrees from the circumferential
    direction (MODEL.md §3); ``mu``, ``k1`` in kPa, ``k2`` dimensionless (``k2 = 0`` is the
    quadratic limit ``k1/2 (I_j-1)^2``). With ``tension_only=True`` a family contributes only
    while stretched (``I_j > 1``), in the energy and hence in every derivative alike.
    """

    law = "hgo"
    batch_parameters = ("mu", "k1", "k2")
    families_alike = True                  # one k1, k2 for both families

    def __init__(self, mu: float, k1: float, k2: float, fiber_angles: tuple[float, float] = (29.0, -29.0),
                 tension_only: bool = False):
        self.mu = check_number(mu, "mu", gt=0, unit="kPa", hint="the matrix needs a positive shear modulus")
        self.k1 = check_number(k1, "k1", ge=0, unit="kPa", hint="use k1 = 0 for no fibres")
        self.k2 = check_number(k2, "k2", ge=0, hint="use k2 = 0 for the quadratic fibre limit")
        angles = check_fiber_angles(fiber_angles)
        self.tension_only = check_bool(tension_only, "tension_only")
        # isotropic when k1 = 0: the fibre invariants need not be computed at all
        self.fibres = self.k1 > 0
        self.fiber_angles = angles if self.fibres else None
        self._angles = angles

    @property
    def invariants_used(self):
        return (0, 3, 5) if self.fibres else (0,)

    def structure(self):
        return super().structure() + (self.fibres,)

    def _fibre(self, I4):
        """Energy, first and second derivative of one family as functions of I4 (or I6)."""
        x = I4 - 1.0
        k1, k2 = self.k1, self.k2
        x2 = x * x
        kx2 = k2 * x2
        ex = np.exp(kx2)
        # k1/(2 k2) expm1(k2 x^2), with its limit k1 x^2/2 where k2 = 0 (k2 may be one value per point)
        w = 0.5 * k1 * np.divide(np.expm1(kx2), k2, out=x2.copy(), where=k2 > 0)
        dw = k1 * x * ex
        d2w = k1 * (1.0 + 2.0 * kx2) * ex
        if self.tension_only:
            on = x > 0
            w, dw, d2w = w * on, dw * on, d2w * on
        return w, dw, d2w

    def energy(self, I):
        W = 0.5 * self.mu * (I[0] - 3.0)
        if self.fibres:
            W = W + self._fibre(I[3])[0] + self._fibre(I[5])[0]
        return W

    def gradient(self, I):
        W = zeros_gradient(I)
        W[0] = 0.5 * self.mu
        if self.fibres:
            W[3] = self._fibre(I[3])[1]
            W[5] = self._fibre(I[5])[1]
        return W

    def hessian(self, I):
        H = zeros_hessian(I)
        if self.fibres:
            H[3, 3] = self._fibre(I[3])[2]
            H[5, 5] = self._fibre(I[5])[2]
        return H

    def derivatives(self, I, second=True):
        W = 0.5 * self.mu * (I[0] - 3.0)
        Wi = zeros_gradient(I)
        Wi[0] = 0.5 * self.mu
        H = zeros_hessian(I) if second else None
        if self.fibres:                          # both families (I4, I6: rows 3 and 5) in one call
            w, dw, d2w = self._fibre(I[3:6:2])
            W = W + w[0] + w[1]
            Wi[3:6:2] = dw
            if second:
                H[3, 3], H[5, 5] = d2w
        return W, Wi, H

    def parameters(self):
        return {"mu": self.mu, "k1": self.k1, "k2": self.k2,
                "fiber_angles": list(self._angles), "tension_only": self.tension_only}
