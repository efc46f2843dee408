"""The semi-discrete growth equation on one interval of constant parameters (MODEL.md §6-7).

Weak form over the grown volume, with GLL quadrature weights ``w`` and ``omega = w dv/dR``::

    sum_j omega_j phi'_j(gdot_d) = sum_j [omega_j (M_j - M_h,j - dpsi/dg_j) - T_j],   j in dof d
    T = D^T (w kappa_hat g^3 R e^{omega2-omega1} D g)        (gradient term, per layer)

Its natural boundary condition is ``g_R = 0`` at ``R_i`` and ``R_o``; at an interface where both
layers have ``kappa_hat > 0`` the nodes share one degree of freedom (``g`` continuous) and the
flux is continuous weakly. Without the gradient term every node evolves on its own and the
weights cancel: ``phi'(gdot) = M - M_h - dpsi/dg`` pointwise.

The state of the ODE is ``[u, q]``: the degrees of freedom ``u`` of ``g`` and four bookkeeping
integrals ``q = (external work, dissipation, work of B_g = -M_h, energy of supplied mass)``
(MODEL.md §7), all per unit reference length. The Jacobian of ``du/dt`` is exact; the
bookkeeping rows are left zero, as nothing depends on ``q``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SolverError
from .mechanics import TWO_PI, Fields, Model

N_BOOK = 4
BOOK_NAMES = ("external_work", "dissipation", "configurational_work", "mass_supply_energy")


@dataclass
class Rates:
    """Rates at one state."""

    gdot: np.ndarray        # per node
    udot: np.ndarray        # per degree of freedom
    sdot: float
    lamdot: float
    book: np.ndarray        # (4,) bookkeeping rates
    energy: float           # stored energy E
    fields: Fields
    jac: np.ndarray = None  # d udot / d u


def _inverse(A):
    """Inverse of the 1x1 or 2x2 constraint Jacobian, in closed form."""
    if A.shape == (1, 1):
        return np.array([[1.0 / A[0, 0]]])
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    return np.array([[A[1, 1], -A[0, 1]], [-A[1, 0], A[0, 0]]]) / det


class GrowthSystem:
    """``du/dt = f(u, t)`` for one interval, equilibrium eliminated by Newton at every call."""

    def __init__(self, model: Model, growth, load_at, M_h, guess, tol=None):
        self.model, self.growth, self.load_at = model, growth, load_at
        self.M_h = np.asarray(M_h)
        self.guess = [float(guess[0]), float(guess[1])]
        self.tol = tol
        # first-order predictor of the equilibrium unknowns: y(g, t) ~ y0 + dy/dg (g - g0) + dy/dt (t - t0)
        self._pred = None
        grid = model.grid
        self._layers = list(zip(model.artery, grid.slices, grid.D))
        self._P = np.zeros((grid.size, model.n_dof))
        self._P[np.arange(grid.size), model.dof] = 1.0
        moduli = [layer.dissipation.quadratic_modulus for layer in model.artery]
        self._K = (np.concatenate([np.full(s.stop - s.start, k) for k, s in zip(moduli, grid.slices)])
                   if all(k is not None for k in moduli) else None)

    # -------------------------------------------------------------- helpers
    def g_of(self, u):
        return u[self.model.dof]

    def equilibrium(self, u, t, derivatives="y"):
        g = self.g_of(u)
        if not np.all(np.isfinite(g)) or np.any(g <= 0):
            raise SolverError(f"the growth factor left (0, inf) at t = {t:g} (min {np.min(g):.3g}, "
                              f"max {np.max(g):.3g}); tighten rtol or check the growth parameters", time=t)
        load = self.load_at(t)
        guess = self.guess
        if self._pred is not None:
            g0, t0, y0, dydg, dydt = self._pred
            y = y0 + dydg @ (g - g0) + dydt * (t - t0)
            if y[0] > 0 and (len(y) == 1 or y[1] > 0):
                guess = [y[0], y[1] if len(y) > 1 else self.guess[1]]
        fl = self.model.solve(g, load, self.growth, guess, derivatives, time=t, tol=self.tol)
        self.guess = [fl.s, fl.lam]
        return fl, load

    def _gradient(self, g, jac):
        """Gradient term ``T`` per node, its Jacobian, and the gradient energy density per node."""
        m = self.model
        N = m.grid.size
        T, e_grad = np.zeros(N), np.zeros(N)
        dT = np.zeros((N, N)) if jac else None
        for layer, s, D in self._layers:
            kh = layer.growth_energy.kappa_hat
            if kh == 0:
                continue
            gs = g[s]
            gR = D @ gs
            kappa = m.grid.w[s] * kh * gs ** 3 * m.flux_factor[s]
            T[s] = D.T @ (kappa * gR)
            e_grad[s] = 0.5 * kh * np.exp(-2 * m.omega1[s]) * gR ** 2
            if jac:
                dT[s, s] = D.T @ (kappa[:, None] * D) + D.T @ np.diag(3 * kappa / gs * gR)
        return T, dT, e_grad

    def _invert(self, omega, B):
        """``udot`` with ``sum_{j in d} omega_j phi'_j(udot_d) = B_d`` (Newton; exact at once if quadratic)."""
        m, dof = self.model, self.model.dof
        if self._K is not None:                     # phi = K/2 gdot^2: phi' is linear
            Kd = np.bincount(dof, omega * self._K, m.n_dof)
            x = B / Kd
            return x, Kd, self._K * x[dof]
        stiff = np.empty_like(omega)

        def assemble(x):
            force = np.empty_like(omega)
            for layer, s, _ in self._layers:
                force[s] = layer.dissipation.force(x[dof[s]])
                stiff[s] = layer.dissipation.stiffness(x[dof[s]])
            return (np.bincount(dof, omega * force, m.n_dof),
                    np.bincount(dof, omega * stiff, m.n_dof), force)

        x = np.zeros(m.n_dof)
        for _ in range(60):
            res, Kd, force = assemble(x)
            dx = (res - B) / Kd
            x = x - dx
            if np.max(np.abs(dx) - 1e-15 * (1 + np.abs(x))) <= 0:
                break
        res, Kd, force = assemble(x)
        return x, Kd, force

    # -------------------------------------------------------------- the ODE
    def rates(self, u, t, jac=False) -> Rates:
        m = self.model
        fl, load = self.equilibrium(u, t, "g" if jac else "y")
        g = fl.g
        omega = m.grid.w * fl.dvdR
        F = fl.force - self.M_h
        T, dT, e_grad = self._gradient(g, jac)
        B = np.bincount(m.dof, omega * F - T, m.n_dof)
        udot, Kd, phi1 = self._invert(omega, B)
        if not np.all(np.isfinite(udot)):
            raise SolverError(f"the growth rate is not finite at t = {t:g} (a law gave NaN/inf, or the driving "
                              "force overflowed); check the layer laws and their parameters", time=t)
        gdot = udot[m.dof]
        # equilibrium unknowns: h(g, y, t) = 0  ->  h_y ydot = -(h_g gdot + h_t)
        h_y, h_g, h_t = self._constraint_derivatives(fl, load)
        y0 = np.array([fl.s]) if load.mode == "stretch" else np.array([fl.s, fl.lam])
        h_inv = _inverse(h_y)
        dydg = -h_inv @ h_g
        self._pred = (g, t, y0, dydg, -h_inv @ h_t)
        ydot = dydg @ gdot - h_inv @ h_t
        if load.mode == "stretch":
            sdot, lamdot = ydot[0], load.rate
        else:
            sdot, lamdot = ydot
        W = fl.local.W + e_grad
        book = TWO_PI * np.array([
            0.0,
            omega @ (phi1 * gdot),
            omega @ (-self.M_h * gdot),
            omega @ (3.0 * gdot / g * W),
        ])
        book[0] = np.pi * fl.lam * load.p_i * sdot + fl.N * lamdot
        out = Rates(gdot=gdot, udot=udot, sdot=sdot, lamdot=lamdot, book=book,
                    energy=TWO_PI * float(omega @ W), fields=fl)
        if jac:
            F_y = fl.F_y[:1] if load.mode == "stretch" else fl.F_y
            dFdg = fl.F_g + F_y.T @ dydg
            A = omega[:, None] * dFdg - dT
            A[np.diag_indices_from(A)] += 3.0 * omega / g * (F - phi1)
            out.jac = (self._P.T @ A @ self._P) / Kd[:, None]
        return out

    @staticmethod
    def _constraint_derivatives(fl, load):
        """``h_y``, ``h_g`` and ``h_t`` of the equilibrium constraint (as in Model.residual)."""
        if load.mode == "stretch":                # h = P(s, lam(t), g) - p_i(t)
            return np.array([[fl.P_y[0]]]), fl.P_g[None, :], np.array([fl.P_y[1] * load.rate - load.dp_i])
        if load.mode == "force":
            J2, h2t = fl.N_y, -load.rate
        else:
            J2 = fl.N_y - np.array([np.pi * load.p_i, 0.0])
            h2t = -np.pi * fl.s * load.dp_i - load.rate
        return np.array([fl.P_y, J2]), np.stack([fl.P_g, fl.N_g]), np.array([-load.dp_i, h2t])

    def fun(self, t, y):
        r = self.rates(y[:self.model.n_dof], t)
        return np.concatenate([r.udot, r.book])

    def jac(self, t, y):
        r = self.rates(y[:self.model.n_dof], t, jac=True)
        n = self.model.n_dof
        J = np.zeros((n + N_BOOK, n + N_BOOK))
        J[:n, :n] = r.jac
        return J
