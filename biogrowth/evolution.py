"""The semi-discrete growth equation on one interval of constant parameters (MODEL.md §6-7, §11).

For each growth unknown ``k`` (one for isotropic growth, one per growing direction otherwise;
:mod:`biogrowth.growth_kinematics`), weak form over the grown volume, with GLL quadrature weights
``w`` and ``omega = w dv/dR``::

    sum_j omega_j phi'_k,j(gdot_d) = sum_j [omega_j (M_k,j - M_h,k,j - dpsi/dq_k,j) - T_k,j],   j in dof d
    T_k = D^T (w kappa_hat_k J_g R e^{omega2-omega1} D q_k)        (gradient term, per layer)

Its natural boundary condition is ``dq_k/dR = 0`` at ``R_i`` and ``R_o``; at an interface where
both layers have ``kappa_hat > 0`` the nodes share one degree of freedom (``q_k`` continuous) and
the flux is continuous weakly. Without the gradient term every node evolves on its own and the
weights cancel: ``phi'(gdot) = M - M_h - dpsi/dq`` pointwise.

The state of the ODE is ``[u, q]``: the degrees of freedom ``u`` of the growth unknowns
(component-major, :meth:`Model.growth_of`) and four bookkeeping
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

    gdot: np.ndarray        # (B, m, N) per unknown and node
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

    ``growth`` are the layers' growth energies frozen on the interval (bound to the model's growth
    kinematics), ``load_at(t)`` the :class:`Loads` at ``t``, one per variant of the model (a
    :class:`Load` for one variant will do), ``M_h`` the set point ``(V, m, N)``.

    :meth:`rates` eliminates the equilibrium by Newton at every call (the ODE that scipy's
    integrators see); :meth:`evaluate` gives the rates and the constraint with its derivatives
    at given ``(u, y)`` for a batch of states, so that an integrator can solve stages and
    equilibrium in one Newton system (:mod:`biogrowth.collocation`).
    """

    def __init__(self, model: Model, growth, load_at, M_h, guess, tol=None):
        self.model, self.growth, self.load_at = model, growth, load_at
        V, grid, m = model.variants, model.grid, model.m
        self.M_h = np.asarray(M_h, dtype=float).reshape(V, m, grid.size)      # one set point per variant
        self.guess = [float(guess[0]), float(guess[1])]
        self.tol = tol
        # first-order predictor of the equilibrium unknowns: y(u, t) ~ y0 + dy/du (u - u0) + dy/dt (t - t0)
        self._pred = None
        self._base = None          # (t, loads at t): the reference of :meth:`loads`
        self._layers = list(zip(model.artery, grid.slices, grid.D))
        self._nodal = model.dofs_per_component == grid.size    # every node its own dof: P is the identity
        self._P = np.zeros((grid.size, model.dofs_per_component))
        self._P[np.arange(grid.size), model.dof] = 1.0
        self._P_all = np.kron(np.eye(m), self._P)               # all components: (m N, n_dof)
        moduli = [law.quadratic_modulus for law in model.dissipation]      # (m, 1) or (m, V) per layer
        self._K = (np.concatenate([np.broadcast_to(np.asarray(k).T[:, :, None], (V, m, s.stop - s.start))
                                   for k, s in zip(moduli, grid.slices)], axis=-1)
                   if all(k is not None for k in moduli) else None)      # (V, m, N)

    def to_dofs(self, a):
        """Sum a nodal array ``(..., m, N)`` over the nodes of each degree of freedom: ``(..., n_dof)``."""
        a = a if self._nodal else a @ self._P
        return a.reshape(a.shape[:-2] + (-1,))

    def per_state(self, a, B):
        """A per-variant array ``(V, ...)`` repeated for a batch of ``B`` states (variant-major); with
        one variant it is returned as it is, ``(1, ...)``, and broadcasts."""
        V = self.model.variants
        return a if V == 1 or V == B else np.repeat(a, B // V, axis=0)

    # -------------------------------------------------------------- helpers
    def g_of(self, u):
        """The growth unknowns at the nodes, ``(..., m, N)``."""
        return self.model.growth_of(u)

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

    def _gradient(self, q, jac):
        """Gradient term ``T`` per unknown and node (batched, ``(B, m, N)``), its Jacobian
        ``(B, m, N, m, N)``, and the gradient energy density (scalar zeros when no layer has the term)."""
        m = self.model
        if not m.coupled:                          # no layer has kappa_hat > 0: no term
            return 0.0, 0.0, 0.0
        B, n_q, N = q.shape
        T, e_grad = np.zeros((B, n_q, N)), np.zeros((B, N))
        dT = np.zeros((B, n_q, N, n_q, N)) if jac else None
        b = m.growth_kinematics.log_derivatives(q)[0] if jac else None
        for layer, law, (_, s, D) in zip(m.artery, self.growth, self._layers):
            if not layer.growth_energy.has_gradient:
                continue
            kh = self.per_state(np.asarray(law.gradient_moduli).T[:, :, None], B)     # (1 or B, m, 1)
            gs = q[:, :, s]
            gR = gs @ D.T
            kappa = m.grid.w[s] * kh * m.growth_kinematics.volume_ratio(gs)[:, None] * m.flux_factor[s]
            T[:, :, s] = (kappa * gR) @ D
            e_grad[:, s] = (0.5 * kh * np.exp(-2 * m.omega1[s]) * gR ** 2).sum(axis=1)
            if jac:                                # through D q_k, and through J_g in kappa (d ln J / dq_l = b_l)
                idx = np.arange(n_q)
                dT[:, idx, s, idx, s] += np.einsum("ji,bkj,jl->kbil", D, kappa, D)
                dT[:, :, s, :, s] += np.einsum("ji,bkj,blj->bkilj", D, kappa * gR, b[:, :, s])
        return T, dT, e_grad

    def _invert(self, omega, B, gdot=None):
        """``udot`` with ``sum_{j in d} omega_j phi'_j(udot_d) = B_d`` (Newton; exact at once if quadratic).

        Batched: ``omega`` ``(B, N)``, ``B`` ``(B, n_dof)``; returns ``udot``, the tangent
        ``sum omega phi''`` per dof -- ``(B, n_dof)`` for a diagonal quadratic ``phi``, else blocks
        ``(B, n, m, m)`` coupling the unknowns of each of the ``n`` dofs -- and ``phi'`` per node
        ``(B, m, N)``. Given ``gdot`` ``(B, m, N)``, just ``phi'(gdot)``.
        """
        m = self.model
        n_states = omega.shape[0] if gdot is None else gdot.shape[0]
        per = n_states // m.variants
        K = None if self._K is None else self.per_state(self._K, n_states)
        if K is not None:                           # phi = sum K_k/2 gdot_k^2: phi' is linear
            if gdot is not None:
                return K * gdot
            Kd = self.to_dofs(omega[:, None] * K)
            x = B / Kd
            return x, Kd, K * m.growth_of(x)
        laws = [(expand(law, per * (s.stop - s.start)), s) for law, (_, s, _) in zip(m.dissipation, self._layers)]
        n_q = m.m

        def per_layer(x, what):
            """``what`` (force or stiffness) of every layer's law at nodal rates ``x`` ``(B, m, N)``."""
            out = np.empty(x.shape[:2] + ((n_q,) if what == "stiffness" else ()) + x.shape[2:])
            for law, s in laws:
                xs = x[:, :, s].transpose(1, 0, 2).reshape(n_q, -1)
                v = getattr(law, what)(xs)
                out[..., s] = np.moveaxis(v.reshape(v.shape[:-1] + (n_states, -1)), -2, 0)
            return out

        if gdot is not None:
            return per_layer(gdot, "force")

        def assemble(x):
            xn = m.growth_of(x)
            force, stiff = per_layer(xn, "force"), per_layer(xn, "stiffness")
            blocks = stiff * omega[:, None, None]
            blocks = (blocks if self._nodal else blocks @ self._P)      # (B, m, m, n)
            return self.to_dofs(omega[:, None] * force), np.moveaxis(blocks, -1, 1), force

        x = np.zeros_like(B)
        for _ in range(60):
            res, Kd, force = assemble(x)
            dx = self.solve_tangent(Kd, res - B)
            x = x - dx
            if np.max(np.abs(dx) - 1e-15 * (1 + np.abs(x))) <= 0:
                break
        res, Kd, force = assemble(x)
        return x, Kd, force

    def solve_tangent(self, Kd, X):
        """``Kd^-1 X`` for the dissipation tangent of :meth:`_invert` and ``X`` ``(B, n_dof, ...)``."""
        if Kd.ndim == 2:                            # diagonal
            return X / Kd.reshape(Kd.shape + (1,) * (X.ndim - 2))
        B, n = Kd.shape[:2]
        Xb = X.reshape((B, self.model.m, n) + X.shape[2:])
        out = np.einsum("bdkl,bld...->bkd...", np.linalg.inv(Kd), Xb)
        return out.reshape(X.shape)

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
        q = m.growth_of(U)
        if fields is None:
            lam = loads.value if stretch else Y[:, 1]
            fl = m.fields(q, Y[:, 0], lam, self.growth, "g" if jac else "y")
        else:
            fl = _batch(fields)
        omega = m.grid.w * fl.dvdR
        F = fl.force - self.per_state(self.M_h, len(q))
        T, dT, _ = self._gradient(q, jac)
        udot, Kd, phi1 = self._invert(omega, self.to_dofs(omega[:, None] * F - T))
        if not np.isfinite(udot).all():
            t = float(np.asarray(times)[0])
            raise SolverError(f"the growth rate is not finite at t = {t:g} (a law gave NaN/inf, or the driving "
                              "force overflowed); check the layer laws and their parameters", time=t)
        h, h_y, h_g, h_t, scale = m.constraint(fl, loads)
        ny = h.shape[1]
        F_y = fl.F_y[:, :ny]
        # d udot / d y at fixed u (the dissipation tangent Kd is that of phi')
        udot_y = self.solve_tangent(Kd, np.swapaxes(self.to_dofs(omega[:, None, None] * F_y), 1, 2))
        out = Rates(gdot=m.growth_of(udot), udot=udot, sdot=None, lamdot=None, book=None, energy=None, fields=fl,
                    h=h, h_scale=scale, h_y=h_y, h_u=self.to_dofs(h_g), h_t=h_t, udot_y=udot_y)
        if jac:
            B, n = q.shape[0], q.shape[1] * q.shape[2]
            dydg = -(_inverse(h_y) @ h_g.reshape(B, ny, n))                  # (B, ny, m N)
            A = fl.F_g.reshape(B, n, n) + np.swapaxes(F_y.reshape(B, ny, n), 1, 2) @ dydg
            A *= np.tile(omega, q.shape[1])[:, :, None]
            if m.coupled:
                A -= dT.reshape(B, n, n)
            # omega = w dv/dR grows with J_g: d omega / dq_l = omega b_l (b_l = d ln J_g / dq_l), on the diagonal in R
            b = m.growth_kinematics.log_derivatives(q)[0]
            np.einsum("bkili->bkli", A.reshape(q.shape + q.shape[1:]))[...] += (
                omega[:, None, None] * b[:, None] * (F - phi1)[:, :, None])
            out.jac = self.solve_tangent(Kd, A if self._nodal else self._P_all.T @ A @ self._P_all)
        if complete:
            self.complete(out, loads, phi1)
        return out

    def complete(self, r: Rates, loads: Loads, phi1=None):
        """Fill the rates of ``y`` that keep ``h = 0``, the bookkeeping rates and the stored energy of ``r``."""
        m, fl = self.model, r.fields
        q, gdot = fl.g, r.gdot
        omega = m.grid.w * fl.dvdR
        if phi1 is None:
            phi1 = self._invert(omega, None, gdot)
        ydot = -_matvec(_inverse(r.h_y), _matvec(r.h_u, r.udot) + r.h_t)
        r.sdot = ydot[:, 0]
        r.lamdot = loads.rate if loads.mode == "stretch" else ydot[:, 1]
        W = fl.local.W + self._gradient(q, False)[2]
        # dissipation, configurational work, energy of the supplied mass (mass supply S_m = sum_k gdot_k
        # d ln J_g / dq_k = sum_a gdot_a / g_a, MODEL.md §4, §11), summed over the unknowns: Int (...) dv
        supply = m.growth_kinematics.log_derivatives(q)[0] * W[:, None]
        density = np.stack([phi1 * gdot, -self.per_state(self.M_h, len(q)) * gdot, supply * gdot])
        rates = TWO_PI * np.einsum("bn,kbmn->bk", omega, density)
        r.book = np.empty((len(q), N_BOOK))
        # external work: 2 pi r_i lam p_i dr_i/dt + N dlam/dt with the applied p_i (MODEL.md §7, §13)
        r.book[:, 0] = np.pi * fl.lam * loads.applied(fl.s)[0] * r.sdot + fl.N * r.lamdot
        r.book[:, 1:] = rates
        r.energy = TWO_PI * np.einsum("bn,bn->b", omega, W)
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
