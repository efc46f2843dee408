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
from .constitutive import expand
from .mechanics import TWO_PI, Fields, Loads, Model, _batch

N_BOOK = 4
BOOK_NAMES = ("external_work", "dissipation", "configurational_work", "mass_supply_energy")


@dataclass
class Rates:
    """Rates at a batch of ``B`` states (:meth:`GrowthSystem.evaluate`; shapes below), or at one
    state after :meth:`take` (the same without the leading ``B``)."""

    gdot: np.ndarray        # (B, N) per node
    udot: np.ndarray        # (B, n_dof) per degree of freedom
    sdot: np.ndarray        # (B,)
    lamdot: np.ndarray      # (B,)
    book: np.ndarray        # (B, 4) bookkeeping rates
    energy: np.ndarray      # (B,) stored energy E
    fields: Fields
    jac: np.ndarray = None  # (B, n_dof, n_dof) d udot / d u, equilibrium eliminated
    # the equilibrium constraint h(u, y, t) = 0 at (u, y), which need not satisfy it
    h: np.ndarray = None        # (B, ny) residual
    h_scale: np.ndarray = None  # (B, ny) its natural scale
    h_y: np.ndarray = None      # (B, ny, ny)
    h_u: np.ndarray = None      # (B, ny, n_dof)
    h_t: np.ndarray = None      # (B, ny)
    udot_y: np.ndarray = None   # (B, n_dof, ny) d udot / d y at fixed u

    def take(self, k) -> Rates:
        out = {}
        for name in self.__dataclass_fields__:
            v = getattr(self, name)
            out[name] = v.take(k) if isinstance(v, Fields) else (
                (float(v[k]) if np.ndim(v) == 1 else v[k]) if isinstance(v, np.ndarray) else v)
        return Rates(**out)


def _matvec(A, x):
    """Batched matrix-vector products ``sum_j A[..., i, j] x[..., j]`` (a matmul: on these small
    batches about half the overhead of the equivalent einsum)."""
    return (A @ x[..., None])[..., 0]


def _inverse(A):
    """Inverses of a batch ``(B, n, n)`` of 1x1 or 2x2 constraint Jacobians, in closed form."""
    if A.shape[-1] == 1:
        return 1.0 / A
    out = np.empty_like(A)
    det = A[:, 0, 0] * A[:, 1, 1] - A[:, 0, 1] * A[:, 1, 0]
    out[:, 0, 0], out[:, 1, 1] = A[:, 1, 1] / det, A[:, 0, 0] / det
    out[:, 0, 1], out[:, 1, 0] = -A[:, 0, 1] / det, -A[:, 1, 0] / det
    return out


class GrowthSystem:
    """``du/dt = f(u, t)`` for one interval, equilibrium ``h(u, y, t) = 0`` for ``y = (s[, lam])``.

    ``growth`` are the layers' growth energies frozen on the interval, ``load_at(t)`` the
    :class:`Loads` at ``t``, one per variant of the model (a :class:`Load` for one variant will do),
    ``M_h`` the set point ``(V, N)``.

    :meth:`rates` eliminates the equilibrium by Newton at every call (the ODE that scipy's
    integrators see); :meth:`evaluate` gives the rates and the constraint with its derivatives
    at given ``(u, y)`` for a batch of states, so that an integrator can solve stages and
    equilibrium in one Newton system (:mod:`biogrowth.collocation`).
    """

    def __init__(self, model: Model, growth, load_at, M_h, guess, tol=None):
        self.model, self.growth, self.load_at = model, growth, load_at
        V, grid = model.variants, model.grid
        self.M_h = np.asarray(M_h, dtype=float).reshape(V, grid.size)      # one set point per variant
        self.guess = [float(guess[0]), float(guess[1])]
        self.tol = tol
        # first-order predictor of the equilibrium unknowns: y(u, t) ~ y0 + dy/du (u - u0) + dy/dt (t - t0)
        self._pred = None
        self._base = None          # (t, loads at t): the reference of :meth:`loads`
        self._layers = list(zip(model.artery, grid.slices, grid.D))
        self._P = np.zeros((grid.size, model.n_dof))
        self._P[np.arange(grid.size), model.dof] = 1.0
        self._nodal = model.n_dof == grid.size    # every node its own dof: P is the identity
        moduli = [law.quadratic_modulus for law in model.dissipation]
        self._K = (np.concatenate([np.broadcast_to(np.reshape(k, (-1, 1)), (V, s.stop - s.start))
                                   for k, s in zip(moduli, grid.slices)], axis=1)
                   if all(k is not None for k in moduli) else None)      # (V, N)

    def to_dofs(self, a):
        """Sum a nodal array ``(..., N)`` over the nodes of each degree of freedom: ``a @ P``."""
        return a if self._nodal else a @ self._P

    def per_state(self, a, B):
        """A per-variant array ``(V, ...)`` repeated for a batch of ``B`` states (variant-major); with
        one variant it is returned as it is, ``(1, ...)``, and broadcasts."""
        V = self.model.variants
        return a if V == 1 or V == B else np.repeat(a, B // V, axis=0)

    # -------------------------------------------------------------- helpers
    def g_of(self, u):
        return u[..., self.model.dof]

    @staticmethod
    def unknowns(s, lam, mode):
        """The equilibrium unknowns ``y`` of ``(s, lam)``: ``(s,)`` under stretch control, else ``(s, lam)``
        (with a leading batch axis for batched ones)."""
        return np.stack([s] if mode == "stretch" else [s, lam], axis=-1)

    def loads(self, times) -> Loads:
        """The loads at ``times`` within the interval: the protocol is linear there, so they are
        carried along the rates from the loads at the first time asked for (computed once)."""
        times = np.asarray(times, dtype=float)
        if self._base is None:
            self._base = (float(times[0]), self.load_at(float(times[0])))
        t_ref, base = self._base
        return Loads.linear(base, times - t_ref)

    def check_growth(self, g, t):
        if not np.isfinite(g).all() or (g <= 0).any():
            raise SolverError(f"the growth factor left (0, inf) at t = {t:g} (min {np.min(g):.3g}, "
                              f"max {np.max(g):.3g}); tighten rtol or check the growth parameters", time=t)

    def equilibrium(self, u, t, derivatives="y"):
        """The equilibrium of one state ``u`` at ``t`` (one variant), from a predicted guess."""
        g = self.g_of(u)
        self.check_growth(g, t)
        load = self.load_at(t)
        load = load[0] if isinstance(load, Loads) else load
        guess = self.guess
        if self._pred is not None:
            u0, t0, y0, dydu, dydt = self._pred
            y = y0 + dydu @ (u - u0) + dydt * (t - t0)
            if y[0] > 0 and (len(y) == 1 or y[1] > 0):
                guess = [y[0], y[1] if len(y) > 1 else self.guess[1]]
        fl = self.model.solve(g, load, self.growth, guess, derivatives, time=t, tol=self.tol)
        self.guess = [fl.s, fl.lam]
        return fl, load

    def _gradient(self, g, jac):
        """Gradient term ``T`` per node (batched), its Jacobian, and the gradient energy density (scalar
        zeros when no layer has the term)."""
        m = self.model
        if not m.coupled:                          # no layer has kappa_hat > 0: no term
            return 0.0, 0.0, 0.0
        B, N = g.shape
        T, e_grad = np.zeros((B, N)), np.zeros((B, N))
        dT = np.zeros((B, N, N)) if jac else None
        for layer, law, (_, s, D) in zip(m.artery, self.growth, self._layers):
            if layer.growth_energy.kappa_hat == 0:
                continue
            kh = self.per_state(np.reshape(law.kappa_hat, (-1, 1)), B)      # (1, 1) or (B, 1)
            gs = g[:, s]
            gR = gs @ D.T
            kappa = m.grid.w[s] * kh * gs ** 3 * m.flux_factor[s]
            T[:, s] = (kappa * gR) @ D
            e_grad[:, s] = 0.5 * kh * np.exp(-2 * m.omega1[s]) * gR ** 2
            if jac:
                dT[:, s, s] = np.einsum("ji,bj,jk->bik", D, kappa, D) + D.T * (3 * kappa / gs * gR)[:, None, :]
        return T, dT, e_grad

    def _invert(self, omega, B, gdot=None):
        """``udot`` with ``sum_{j in d} omega_j phi'_j(udot_d) = B_d`` (Newton; exact at once if quadratic).

        Batched: ``omega`` ``(B, N)``, ``B`` ``(B, n_dof)``; returns ``udot``, the tangent
        ``sum omega phi''`` per dof and ``phi'`` per node. Given ``gdot``, just ``phi'(gdot)``.
        """
        m, dof = self.model, self.model.dof
        n_states = omega.shape[0] if gdot is None else gdot.shape[0]
        per = n_states // m.variants
        K = None if self._K is None else self.per_state(self._K, n_states)
        if K is not None:                           # phi = K/2 gdot^2: phi' is linear
            if gdot is not None:
                return K * gdot
            Kd = self.to_dofs(omega * K)
            x = B / Kd
            return x, Kd, K * x[:, dof]
        laws = [(expand(law, per * (s.stop - s.start)), s) for law, (_, s, _) in zip(m.dissipation, self._layers)]
        if gdot is not None:
            force = np.empty_like(gdot)
            for law, s in laws:
                force[:, s] = law.force(gdot[:, s].ravel()).reshape(n_states, -1)
            return force
        stiff = np.empty_like(omega)

        def assemble(x):
            force = np.empty_like(omega)
            for law, s in laws:
                force[:, s] = law.force(x[:, dof[s]].ravel()).reshape(n_states, -1)
                stiff[:, s] = law.stiffness(x[:, dof[s]].ravel()).reshape(n_states, -1)
            return self.to_dofs(omega * force), self.to_dofs(omega * stiff), force

        x = np.zeros_like(B)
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
        """Rates at ``u`` with the equilibrium solved at ``t`` (the ODE ``du/dt = f(u, t)``)."""
        fl, load = self.equilibrium(u, t, "g" if jac else "y")
        y = self.unknowns(fl.s, fl.lam, load.mode)
        out = self.evaluate(u[None], y[None], [t], jac=jac, fields=fl, loads=Loads.of([load])).take(0)
        h_inv = _inverse(out.h_y[None])[0]
        self._pred = (u.copy(), t, y, -h_inv @ out.h_u, -h_inv @ out.h_t)
        return out

    def evaluate(self, U, Y, times, jac=False, fields=None, loads=None, complete=True) -> Rates:
        """Rates and the equilibrium constraint at a batch of states ``(U, Y)`` at ``times``.

        ``U`` is ``(B, n_dof)``, ``Y`` ``(B, ny)``. With ``jac`` the Jacobian of ``udot`` along
        the constraint manifold, ``d udot/du - d udot/dy h_y^-1 h_u``, per state. ``complete``
        adds what only a recorded state needs (:meth:`complete`).
        """
        m = self.model
        loads = self.loads(times) if loads is None else loads
        stretch = loads.mode == "stretch"
        g = U[:, m.dof]
        if fields is None:
            lam = loads.value if stretch else Y[:, 1]
            fl = m.fields(g, Y[:, 0], lam, self.growth, "g" if jac else "y")
        else:
            fl = _batch(fields)
        omega = m.grid.w * fl.dvdR
        F = fl.force - self.per_state(self.M_h, len(g))
        T, dT, _ = self._gradient(g, jac)
        udot, Kd, phi1 = self._invert(omega, self.to_dofs(omega * F - T))
        if not np.isfinite(udot).all():
            t = float(np.asarray(times)[0])
            raise SolverError(f"the growth rate is not finite at t = {t:g} (a law gave NaN/inf, or the driving "
                              "force overflowed); check the layer laws and their parameters", time=t)
        h, h_y, h_g, h_t, scale = m.constraint(fl, loads)
        ny = h.shape[1]
        F_y = fl.F_y[:, :ny]
        # d udot / d y at fixed u (the dissipation tangent Kd is that of phi')
        udot_y = np.swapaxes(self.to_dofs(omega[:, None, :] * F_y), 1, 2) / Kd[:, :, None]
        out = Rates(gdot=udot[:, m.dof], udot=udot, sdot=None, lamdot=None, book=None, energy=None, fields=fl,
                    h=h, h_scale=scale, h_y=h_y, h_u=self.to_dofs(h_g), h_t=h_t, udot_y=udot_y)
        if jac:
            dydg = -np.einsum("bij,bjn->bin", _inverse(h_y), h_g)
            dFdg = fl.F_g + np.einsum("bkn,bkj->bnj", F_y, dydg)
            A = omega[:, :, None] * dFdg - dT
            diag = np.arange(g.shape[1])
            A[:, diag, diag] += 3.0 * omega / g * (F - phi1)
            out.jac = (A if self._nodal else self._P.T @ A @ self._P) / Kd[:, :, None]
        if complete:
            self.complete(out, loads, phi1)
        return out

    def complete(self, r: Rates, loads: Loads, phi1=None):
        """Fill the rates of ``y`` that keep ``h = 0``, the bookkeeping rates and the stored energy of ``r``."""
        m, fl = self.model, r.fields
        g, gdot = fl.g, r.gdot
        if phi1 is None:
            phi1 = self._invert(m.grid.w * fl.dvdR, None, gdot)
        omega = m.grid.w * fl.dvdR
        ydot = -_matvec(_inverse(r.h_y), _matvec(r.h_u, r.udot) + r.h_t)
        r.sdot = ydot[:, 0]
        r.lamdot = loads.rate if loads.mode == "stretch" else ydot[:, 1]
        W = fl.local.W + self._gradient(g, False)[2]
        # dissipation, configurational work, energy of the supplied mass, stored energy: Int (...) dv
        density = np.stack([phi1 * gdot, -self.per_state(self.M_h, len(g)) * gdot, 3.0 * gdot / g * W, W])
        rates = TWO_PI * np.einsum("bn,kbn->bk", omega, density)
        r.book = np.empty((len(g), N_BOOK))
        # external work: 2 pi r_i lam p_i dr_i/dt + N dlam/dt with the applied p_i (MODEL.md §7, §13)
        r.book[:, 0] = np.pi * fl.lam * loads.applied(fl.s)[0] * r.sdot + fl.N * r.lamdot
        r.book[:, 1:] = rates[:, :3]
        r.energy = rates[:, 3]
        return r

    def fun(self, t, y):
        r = self.rates(y[:self.model.n_dof], t)
        return np.concatenate([r.udot, r.book])

    def jac(self, t, y):
        r = self.rates(y[:self.model.n_dof], t, jac=True)
        n = self.model.n_dof
        J = np.zeros((n + N_BOOK, n + N_BOOK))
        J[:n, :n] = r.jac
        return J
