"""Kinematics of the grown, inflated and extended tube (MODEL.md §2-3).

Elastic principal stretches in orthonormal frames (MODEL.md §2; §11 for ``F_g = diag(g_r, g_t, g_z)``)::

    l_r = R g_t g_z e^{omega2} / (lam r),   l_t = r / (R g_t e^{omega2}),   l_z = lam / g_z

Everything here works with logarithmic stretches ``e = (e_r, e_t, e_z) = ln(l_r, l_t, l_z)``.
The invariants of ``C_e = diag(c_r, c_t, c_z)``, ``c_a = exp(2 e_a)`` (MODEL.md §3), are linear
combinations of ten monomials ``c^alpha = exp(2 alpha . e)``, so their first and second
derivatives in ``e`` follow exactly from one coefficient table. The derivative of an energy in
``e_a`` is the principal stress: ``sigma_bar_aa = l_a dW/dl_a = dW/de_a`` (MODEL.md §4).
"""
from __future__ import annotations

import numpy as np

#: exponents alpha of the monomials c_r^a c_t^b c_z^c that make up I1..I9
MONOMIALS = np.array([
    (1, 0, 0), (0, 1, 0), (0, 0, 1),      # c_r, c_t, c_z
    (0, 2, 0), (0, 0, 2),                 # c_t^2, c_z^2
    (1, 1, 0), (0, 1, 1), (1, 0, 1),      # c_r c_t, c_t c_z, c_z c_r
    (1, 1, 1), (0, 0, 0),                 # c_r c_t c_z, 1
], dtype=float)


def log_stretches(R, r, lam, g_t, g_z, omega2):
    """``(e_r, e_t, e_z)`` of MODEL.md §2/§11, shape ``(..., 3, n)``; ``e_r = -e_t - e_z`` (``J = 1``).
    Isotropic growth: ``g_t = g_z = g``."""
    e = np.empty(np.shape(r)[:-1] + (3, np.shape(r)[-1]))
    e[..., 1, :] = np.log(r / (R * g_t)) - omega2
    e[..., 2, :] = np.log(lam / g_z)
    e[..., 0, :] = -e[..., 1, :] - e[..., 2, :]
    return e


class CylindricalInvariants:
    """I1..I9 of MODEL.md §3 and their derivatives in the log stretches, for one layer.

    ``fiber_angles`` (degrees) are the angles ``gamma_j`` of the two families from the
    circumferential direction, ``N_j = cos(gamma_j) e_t + sin(gamma_j) e_z``.
    """

    def __init__(self, fiber_angles=None, used=None):
        g1, g2 = np.radians(fiber_angles if fiber_angles is not None else (0.0, 0.0))
        c1, s1, c2, s2 = np.cos(g1), np.sin(g1), np.cos(g2), np.sin(g2)
        cg = c1 * c2 + s1 * s2   # signed N1 . N2 (MODEL.md §4), as the dot product: cos(g1 - g2) loses its
                                 # relative accuracy where the fibres are nearly 90 degrees apart
        A = np.zeros((9, len(MONOMIALS)))
        A[0, [0, 1, 2]] = 1.0                                    # I1 = c_r + c_t + c_z
        A[1, [5, 6, 7]] = 1.0                                    # I2 = det C tr C^-1
        A[2, 8] = 1.0                                            # I3 = det C
        A[3, [1, 2]] = c1 ** 2, s1 ** 2                          # I4
        A[4, [3, 4]] = c1 ** 2, s1 ** 2                          # I5 (cos^2, MODEL.md §8.3)
        A[5, [1, 2]] = c2 ** 2, s2 ** 2                          # I6
        A[6, [3, 4]] = c2 ** 2, s2 ** 2                          # I7
        A[7, [1, 2]] = cg * c1 * c2, cg * s1 * s2                # I8
        A[8, 9] = cg ** 2                                        # I9
        # dI/dC_tz (symmetric component), as a combination of the same monomials
        B = np.zeros_like(A)
        B[3, 9] = c1 * s1
        B[4, [1, 2]] = c1 * s1
        B[5, 9] = c2 * s2
        B[6, [1, 2]] = c2 * s2
        B[7, 9] = 0.5 * cg * (c1 * s2 + s1 * c2)
        self.coefficients = A
        self.shear_coefficients = B
        self.mirror = bool(g2 == -g1)             # gamma2 = -gamma1: orthotropic for families alike
        cols = np.flatnonzero(np.any(B != 0, axis=0))                   # none without fibres
        self.has_shear = len(cols) > 0
        self._shear_B, self._shear_M2 = B[:, cols], 2.0 * MONOMIALS[cols]
        # only the invariants a law uses (rows ``used``) and the monomials they need are evaluated
        self.used = np.arange(9) if used is None else np.array(sorted(used), dtype=int)
        self.used_pairs = np.ix_(self.used, self.used)      # W_ij of the used rows: W_ij[used_pairs]
        self._cols = np.flatnonzero(np.any(A[self.used] != 0, axis=0))
        Au = A[np.ix_(self.used, self._cols)]
        Mu = MONOMIALS[self._cols]
        self._Mu2 = 2.0 * Mu                     # m = exp(2 alpha . e) = exp(Mu2 @ e)
        A1 = Au[:, :, None] * (2 * Mu)[None]                                            # (k,m,3)
        A2 = Au[:, :, None, None] * (4 * Mu[:, :, None] * Mu[:, None, :])[None]         # (k,m,3,3)
        # along the incompressible directions (e_r = -e_t - e_z): exponents alpha_a - alpha_r, a = t, z
        Mr = Mu[:, 1:] - Mu[:, :1]
        A1r = Au[:, :, None] * (2 * Mr)[None]                                           # (k,m,2)
        A2r = Au[:, :, None, None] * (4 * Mr[:, :, None] * Mr[:, None, :])[None]        # (k,m,2,2)
        # as matrices acting on the monomials, I = Au m, G = A1 m, H = A2 m: rows stacked, one matmul
        rows = lambda a: a.reshape(a.shape[0], a.shape[1], -1).transpose(0, 2, 1).reshape(-1, len(self._cols))
        self._IGH = np.vstack([Au, rows(A1), rows(A2)])
        self._IG = self._IGH[:4 * len(self.used)]             # without H
        self._IGr = np.vstack([self._IG, rows(A1r), rows(A2r)])   # I, G, then along e_r = -e_t - e_z

    @staticmethod
    def monomials(e):
        return np.exp(2.0 * np.tensordot(MONOMIALS, e, axes=(1, 0)))

    def invariants(self, e):
        """``I``, shape ``(9, n)``."""
        return self.coefficients @ self.monomials(e)

    def evaluate(self, e, second: bool = True):
        """``I (9,n)``, ``dI/de (k,3,n)`` and, if asked, ``d2I/de2 (k,3,3,n)`` for the ``k`` used rows.

        Rows of ``I`` outside ``used`` are NaN, so a law that reads an invariant it did not
        declare fails loudly instead of silently.
        """
        I, out = self._apply(self._IGH if second else self._IG, e)
        n, k = e.shape[1], len(self.used)
        return I, out[k:4 * k].reshape(k, 3, n), out[4 * k:].reshape(k, 3, 3, n) if second else None

    def reduced(self, e):
        """``I``, ``dI/de`` as :meth:`evaluate`, and the first and second derivatives along the
        incompressible directions ``e_r = -e_t - e_z``: ``dI/de_a - dI/de_r`` ``(k,2,n)`` and
        ``d2I/de_a de_b`` there ``(k,2,2,n)``, ``a, b in (t, z)`` (what the reduced stress Hessian needs)."""
        I, out = self._apply(self._IGr, e)
        n, k = e.shape[1], len(self.used)
        return I, out[k:4 * k].reshape(k, 3, n), out[4 * k:6 * k].reshape(k, 2, n), out[6 * k:].reshape(k, 2, 2, n)

    def _apply(self, rows, e):
        """The stacked coefficient ``rows`` on the monomials at ``e``, and ``I`` (9, n) from its first
        ``k`` rows (NaN outside ``used``)."""
        out = rows @ np.exp(self._Mu2 @ e)
        I = np.full((9, e.shape[1]), np.nan)
        I[self.used] = out[:len(self.used)]
        return I, out

    def shear_stress(self, W_i, e):
        """Physical Cauchy shear ``sigma_tz = 2 l_t l_z sum_i W_i dI_i/dC_tz`` (MODEL.md §4)."""
        if not self.has_shear:                       # no fibre families: no invariant depends on C_tz
            return np.zeros(e.shape[1:])
        dI = self._shear_B @ np.exp(self._shear_M2 @ e)      # the monomials the coefficients use
        return 2.0 * np.exp(e[1] + e[2]) * np.einsum("in,in->n", W_i, dI)



def principal_stress(W_i, G):
    """``sigma_bar_aa = sum_i W_i dI_i/de_a``, shape ``(3, n)``."""
    return np.einsum("in,ian->an", W_i, G)


def stress_hessian(W_i, W_ij, G, H):
    """``d sigma_bar_aa / d e_b = sum_ij W_ij G_ia G_jb + sum_i W_i H_iab``, shape ``(3,3,n)``; with the
    derivatives of :meth:`CylindricalInvariants.reduced` ``d tau_a / d e_b`` along ``e_r = -e_t - e_z``
    (``tau_a = sigma_bar_aa - sigma_bar_rr``), ``(2,2,n)``."""
    WG = np.einsum("ijn,jbn->ibn", W_ij, G)
    return np.einsum("ian,ibn->abn", G, WG) + np.einsum("in,iabn->abn", W_i, H)
