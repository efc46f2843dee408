"""Radau IIA collocation of the growth equation, with the equilibrium as its algebraic constraint.

The semi-discrete growth problem (MODEL.md §5-7, :mod:`biogrowth.evolution`) is an index-1 DAE
in the degrees of freedom ``u`` of ``g`` and the equilibrium unknowns ``y = (s[, lam])``::

    u' = f(u, y, t),        0 = h(u, y, t).

A step of length ``h`` is the collocation polynomial of degree ``s`` through ``(t0, u0)`` and
the ``s`` Radau IIA nodes ``t0 + c_i h`` (order ``2s - 1`` at the step end, stage order ``s``;
L-stable and stiffly accurate, so the stiff gradient term costs no stability)::

    U_i = u0 + h sum_j a_ij f(U_j, Y_j, t_j),        h(U_i, Y_i, t_i) = 0.

Stages and equilibria are solved together by one simplified Newton iteration, each iteration
one batched evaluation of all stages (:meth:`GrowthSystem.evaluate`), no Newton inside the
right-hand side. Eliminating the constraint to first order at every stage gives::

    (I - h A (x) J) dZ = -(Z - h A F~),     F~_i = f_i - f_y,i h_y,i^-1 h_i,
    dY_i = -h_y,i^-1 (h_i + h_u,i dZ_i),

with ``Z_i = U_i - u0`` and ``J`` the Jacobian of ``f`` along the constraint, exact at the
predicted end of the step: the first evaluation of every step (at the predictor) also gives the
Jacobian of its last stage, which is held for the step's Newton iterations and for the next
step's predictor -- a fresh Jacobian every step for the price of one evaluation with
derivatives (measured: 0.74-0.86x of the time of a Jacobian refreshed only after slow
convergence, on the paper scenes). With ``A = T diag(mu) T^-1`` the stage matrix
is ``(T (x) I) diag(I - h mu_k J) (T^-1 (x) I)``: complex blocks of the size of ``J`` instead of
one real matrix ``s`` times larger (Hairer & Wanner's transformation), one per conjugate pair of
eigenvalues (and one for the real eigenvalue of odd ``s``), inverted twice per attempted step:
with the predictor's Jacobian and with the one at the predicted end. The
error of a step is estimated by the spectral tail of its polynomial: its highest Legendre
coefficient on the step, relative to ``rtol |u| + atol``. The polynomial itself is the dense
output (:meth:`History.at`).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre as L

from .errors import BiogrowthError, SolverError, one_line
from .evolution import GrowthSystem, Rates, _inverse, _matvec
from .mechanics import Loads, Model


@lru_cache(maxsize=None)
def radau_iia(s: int):
    """Nodes ``c``, matrix ``A`` of the ``s``-stage Radau IIA method, and its Legendre transform.

    ``c`` are the roots of ``P_s(2t-1) - P_{s-1}(2t-1)`` (``c_s = 1``), ``A_ij = Int_0^{c_i} l_j``
    for the Lagrange basis ``l_j`` on ``c``; ``legendre @ [u0, U_1..U_s]`` are the Legendre
    coefficients (degree 0..s) of the polynomial through ``(0, u0), (c_i, U_i)`` on [0, 1].
    """
    coef = np.zeros(s + 1)
    coef[s], coef[s - 1] = 1.0, -1.0
    x = np.sort(np.real(L.legroots(coef)))
    c = 0.5 * (x + 1.0)
    c[-1] = 1.0
    eye = np.eye(s)
    V = L.legvander(2 * c - 1, s - 1)
    Vint = np.stack([0.5 * L.legval(2 * c - 1, L.legint(eye[k], lbnd=-1.0)) for k in range(s)], axis=1)
    A = Vint @ np.linalg.inv(V)
    legendre = np.linalg.inv(L.legvander(2 * np.concatenate([[0.0], c]) - 1, s))
    for a in (c, A, legendre):
        a.setflags(write=False)
    return c, A, legendre


@lru_cache(maxsize=None)
def eigen(s: int):
    """``A = T diag(mu) T^-1`` for the ``s``-stage Radau IIA matrix, one eigenvalue per conjugate pair.

    The eigenvalues are distinct: one real for odd ``s``, the rest complex-conjugate pairs. Only
    ``mu`` with ``Im mu >= 0`` are returned. With ``t = p + i q`` the eigenvector of such a pair,
    ``A`` maps ``alpha p + beta q`` to the combination whose coordinate ``alpha - i beta`` is
    ``mu (alpha - i beta)``: so a real vector's coordinates are read off the inverse of the *real*
    basis ``(p, q, ...)`` -- ``Tinv[k] = R[2k] - i R[2k+1]`` -- and ``T diag(mu) T^-1 x =
    Re(T_r diag(mu_r) Tinv_r x)``. (The complex inverse of ``T`` with the partners' projectors
    folded together loses the cancellation of their imaginary parts: 1e-8 relative at 12 stages.)
    ``T`` is well enough conditioned (3 at s = 2, 330 at s = 6, 4e3 at s = 8, 7e5 at s = 12, 1e7 at
    s = 14) for the Newton matrix, which need only be approximate."""
    mu, T = np.linalg.eig(radau_iia(s)[1])
    real = np.abs(mu.imag) <= 1e-12 * np.abs(mu)
    keep = real | (mu.imag > 0)
    if keep.sum() != (s + 1) // 2 or real.sum() != s % 2:
        raise ArithmeticError(f"the {s}-stage Radau matrix should have {s // 2} conjugate pairs of eigenvalues "
                              f"and {s % 2} real one; got {mu}")
    T, real = T[:, keep], real[keep]
    basis = [part for t, r in zip(T.T, real) for part in ((t.real,) if r else (t.real, t.imag))]
    R = iter(np.linalg.inv(np.column_stack(basis)))
    Tinv = np.array([next(R) + 0j if r else next(R) - 1j * next(R) for r in real])
    mu = np.where(real, mu[keep].real, mu[keep])
    for a in (mu, T, Tinv):
        a.setflags(write=False)
    return mu, T, Tinv


def stage_inverses(J, h, s):
    """``(I - h mu_k J)^-1`` for the eigenvalues ``mu_k`` of :func:`eigen`, per variant: ``(V, k, n, n)``."""
    mu = eigen(s)[0]
    return np.linalg.inv(np.eye(J.shape[-1]) - h * mu[None, :, None, None] * J[:, None, :, :])


def stage_solve(inverses, rhs):
    """``(I - h A (x) J)^-1 rhs`` for ``rhs`` ``(V, s, n)`` from the :func:`stage_inverses`."""
    _, T, Tinv = eigen(rhs.shape[1])
    return (T @ _matvec(inverses, Tinv @ rhs)).real


def default_stages(rtol: float, points: int = 1, coupled: bool = False) -> int:
    """Stages for a tolerance, the size of an evaluation (``points`` = variants x dofs per stage) and
    whether the gradient term couples the nodes (``coupled``).

    An evaluation serves all stages at once. While it is small (``points <= 64``: a single run of
    the paper scenes) it costs about the same for 4 or 16 stages (the per-call work, not the
    per-node work, dominates), so more stages buy longer steps almost for free. Without the
    gradient term the growth Jacobian is local and its stage systems small: 12 stages (order 23).
    Measured against 8 (the previous rule) on 4 scenes x 2 node counts (8, 12) at each rtol, one
    core, medians of 5: 0.92x, 0.92x, 0.94x of the time at rtol 1e-4, 1e-6, 1e-8 (worst 1.06x,
    0.98x, 1.01x; 11, 13, 14 stages alike within 5 %, 10 and 16 less good), errors alike; 0.97x of
    10 stages at 1e-10. With the gradient term (fig7-gradient, 12 and 24 nodes) more stages cost
    more than they save -- 12 took 0.99-1.59x of 8 -- and the rule stays: 8 down to rtol 1e-8, then
    one per digit up to 10. A larger evaluation (a batch of variants) costs in proportion to its
    stages, and the order ``2s - 1`` grows with the digits asked for instead: 4, 6, 7, 9 stages at
    1e-4, 1e-6, 1e-8, 1e-10. Measured on batches of media-hgo-kg0.001 variants (12 nodes, rtol 1e-6,
    per variant): 6 stages against 8 took 0.99x at 4 variants (48 points), 0.92x at 16, 0.92x at
    40, 0.88x at 100.
    """
    digits = -np.log10(rtol)
    if points <= 64:
        return 12 if not coupled else int(np.clip(np.floor(digits), 8, 10))
    return int(np.clip(np.floor(0.75 * digits + 1.5), 4, 9))


@dataclass
class Step:
    """One accepted step of every variant: the stage times (the last is the step end), the states
    there and the bookkeeping; ``U``, ``Y``, ``q`` are ``(V, s, ...)``, ``rates`` and ``loads`` are
    batched over the ``V s`` states, variant-major."""

    times: np.ndarray       # (s,)
    U: np.ndarray           # (V, s, n_dof)
    Y: np.ndarray           # (V, s, ny)
    q: np.ndarray           # (V, s, 4)
    rates: Rates            # batched over the stages (fields, gdot, energy, ...)
    loads: Loads            # the loads at the stage times


class Collocation:
    """Adaptive Radau IIA collocation from ``(t0, u0, y0, q0)`` to ``t_bound`` (see the module docstring).

    ``y0`` must be in equilibrium with ``u0`` (as the simulation's states are). ``step()``
    returns the next accepted :class:`Step`; ``status`` becomes ``"finished"`` at ``t_bound``.
    ``stages`` defaults to :func:`default_stages` of ``rtol``; ``fixed_step`` switches the error
    control off (steps of that length; ``rtol`` then sets only Newton's tolerances). ``start``
    may give the rates at ``(t0, u0, y0)`` with their Jacobian, if the caller has evaluated them.

    With a model of ``V`` variants, ``u0``, ``y0``, ``q0`` are ``(V, ...)`` (one variant may be
    given without the leading axis): all variants take the same steps, each Newton iteration is
    one evaluation of every stage of every variant, and the error and Newton's convergence are
    measured by the worst variant. The linear algebra is block diagonal, one block per variant.
    """

    #: Newton stops when its estimated remaining error is below this fraction of the tolerance
    NEWTON_TOL = 0.01
    MAX_NEWTON = 12

    def __init__(self, system: GrowthSystem, t0, u0, y0, q0, t_bound, rtol, stages=None, eq_tol=None,
                 fixed_step=None, start=None):
        self.system = system
        self.t, self.t_bound = float(t0), float(t_bound)
        self.u, self.y, self.q = (np.array(a, dtype=float, ndmin=2) for a in (u0, y0, q0))
        self.variants = len(self.u)
        self.rtol = float(rtol)
        self.atol = self.rtol                      # g is of order one
        self.stages = (default_stages(rtol, self.u.size, system.model.coupled) if stages is None
                       else int(stages))
        self.c, self.A, self.legendre = radau_iia(self.stages)
        self.eq_tol = eq_tol if eq_tol is not None else Model.equilibrium_tol(self.rtol)
        # Newton's tolerance, as a fraction of rtol; never below rounding (as in Hairer's RADAU)
        self.newton_tol = max(self.NEWTON_TOL, 10 * np.finfo(float).eps / self.rtol)
        self.status = "running"
        self.fixed_step = None if fixed_step is None else float(fixed_step)
        self.newton_iterations = 0
        self.rejected = 0
        start = self._jacobian_at(self.t, self.u, self.y, start)
        udot = start.udot
        self._tangent(start, 0)
        self._rate = None                          # Newton's contraction rate in the last step
        # first step: h^s |u''| ~ 1e-2 tolerance, and no more than the time to change u by rtol^(1/s)
        scale = self.atol + self.rtol * np.abs(self.u)
        speed = np.max(np.abs(udot) / np.abs(self.u))
        curvature = np.max(np.abs(np.einsum("vij,vj->vi", self.J, udot)) / scale)
        span = self.t_bound - self.t
        self.h = min(span, np.inf if speed == 0 else self.rtol ** (1.0 / self.stages) / speed,
                     np.inf if curvature == 0 else (1e-2 / curvature) ** (1.0 / self.stages))

    def _jacobian_at(self, t, u, y, rates=None):
        """The Jacobian at ``(t, u, y)`` becomes the predictor's; returns the rates there (``rates``, if given)."""
        if rates is not None and rates.jac is None:
            raise ValueError("the start rates must carry the Jacobian (GrowthSystem.evaluate with jac=True)")
        r = self.system.evaluate(u, y, [t], jac=True) if rates is None else rates
        if not np.isfinite(r.jac).all():
            raise SolverError(f"the growth Jacobian is not finite at t = {t:g} (a law overflowed: check its "
                              f"parameters, k2 especially)", time=t)
        self.J = r.jac                             # (V, n, n)
        return r

    def _tangent(self, r, k):
        """Rates at the step start (state ``k`` of each variant in rates ``r``): ``udot`` and the
        tangent of the constraint."""
        per = len(r.udot) // self.variants
        idx = np.arange(self.variants) * per + k
        h_inv = _inverse(r.h_y[idx])
        self._start = (r.udot[idx], -(h_inv @ r.h_u[idx]), -_matvec(h_inv, r.h_t[idx]))

    # ------------------------------------------------------------------ one step
    def _predict(self, h):
        """The linearly implicit predictor: one Newton step from the step start held constant,
        ``(I - h A (x) J) Z = h (A 1) (x) udot0 = h c (x) udot0``, and ``Y`` on the constraint's tangent.

        Exact for a linear autonomous ``f``; unlike extrapolating the last step's polynomial it
        stays good when the step grows (the steps here grow by 1.5-4x while the transient decays).
        """
        udot, dydu, dydt = self._start
        Z = stage_solve(stage_inverses(self.J, h, self.stages), h * self.c[None, :, None] * udot[:, None, :])
        Y = self.y[:, None, :] + Z @ np.swapaxes(dydu, 1, 2) + (self.c * h)[None, :, None] * dydt[:, None, :]
        return Z, Y

    #: why a step fails, when Newton does not converge (the default reason; whether the load has an
    #: equilibrium there is for :meth:`_diagnose` to say, not for this message to guess)
    NO_CONVERGENCE = "Newton's iteration for the stages and the equilibrium does not converge there"

    def _newton(self, h):
        """Stages ``(Z, Y)``, their rates and loads and the Jacobian at the predicted end of a step
        ``h``, or ``(None, reason)``."""
        V, s, n = self.variants, self.stages, self.u.shape[1]
        times = self.t + self.c * h
        loads = self.system.loads(times)
        Z, Y = self._predict(h)
        scale = self.atol + self.rtol * np.abs(self.u)[:, None, :]
        eta, norm_prev, theta = None, None, None
        rate = self._rate
        for it in range(self.MAX_NEWTON + 1):
            try:
                with np.errstate(all="ignore"):
                    r = self.system.evaluate((self.u[:, None, :] + Z).reshape(V * s, n), Y.reshape(V * s, -1),
                                             times, jac=it == 0, loads=loads, complete=False)
            except (FloatingPointError, BiogrowthError) as err:
                return None, one_line(err) or type(err).__name__
            self.newton_iterations += 1
            if it == 0:                                # the Jacobian at the predicted end of the step
                J_end = r.jac.reshape(V, s, n, n)[:, -1]
                if not np.isfinite(J_end).all():
                    return None, "the growth Jacobian is not finite there (a law overflowed): check its parameters"
                inverses = stage_inverses(J_end, h, s)
            h_inv = _inverse(r.h_y)
            corr = _matvec(h_inv, r.h)             # the equilibrium's own Newton correction of y
            if eta is not None and eta <= self.newton_tol and Model.balanced(
                    r.h, r.h_scale, corr, r.fields.s, r.fields.lam, self.eq_tol).all():
                self._rate = theta if it > 1 else rate
                return (Z, Y, r, loads, J_end), None
            if it == self.MAX_NEWTON:
                break
            Ft = (r.udot - _matvec(r.udot_y, corr)).reshape(V, s, n)
            rhs = -(Z - h * (self.A @ Ft))
            if not np.isfinite(rhs).all():
                return None, ("the growth rates are not finite there (a law overflowed): check the layer laws "
                              "and their parameters, k2 especially")
            dZ = stage_solve(inverses, rhs)
            dY = -(corr + _matvec(h_inv, _matvec(r.h_u, dZ.reshape(V * s, n))))
            if not (np.isfinite(dZ).all() and np.isfinite(dY).all()):
                break
            norm = float((np.abs(dZ) / scale).max())
            if norm * self.rtol <= Model.ROUNDING:   # an update at the rounding of g (of order one: atol = rtol)
                eta = 0.0                          # is convergence: the ratio of two such updates is noise
            elif norm_prev is not None:
                theta = norm / norm_prev if norm_prev > 0 else 0.0
                if theta >= 0.99:                  # diverging: a smaller step (or a fresh Jacobian)
                    break
                eta = theta / (1.0 - theta) * norm
            else:                                  # first iteration: the last step's contraction rate
                eta = rate / (1.0 - rate) * norm if rate is not None else (0.0 if norm == 0 else None)
            norm_prev = norm
            Z, Y = Z + dZ, Y + dY.reshape(Y.shape)
            if (Y[..., 0] <= 0).any() or (Y.shape[-1] > 1 and (Y[..., 1] <= 0).any()):
                break
        return None, self.NO_CONVERGENCE

    def error(self, Z):
        """Estimated error of the step's polynomial through ``u0`` and ``u0 + Z``, relative to the
        tolerance (max over the dofs).

        The Legendre coefficients ``a_k`` of the polynomial decay geometrically when the step
        resolves the solution; the error of the degree-``s`` polynomial is then about the next
        one: the envelope ``max(|a_s|, |a_{s-1}| rho)`` times the decay rate per degree
        ``rho = sqrt(max(|a_s|, |a_{s-1}|) / max(|a_{s-2}|, |a_{s-3}|))`` (from pairs, so that
        odd/even alternation does not fool it), capped at one. The estimate scales like
        ``h^(s+1)`` (the controller's exponent). With fewer than four stages: ``|a_s|``. The
        coefficients (``k >= 1``; a constant has none) come from the increments ``Z``, not from
        ``u0 + Z``: the top ones are many digits below ``u``, and would carry its rounding.
        """
        a = np.abs(np.einsum("kj,vjn->kvn", self.legendre[1:, 1:], Z))    # degrees 1..s: a[k - 1] is a_k
        s = self.stages
        if s < 4:                                  # too few coefficients for a rate: |a_s| (conservative)
            est = a[s - 1]
        else:
            rho = np.sqrt(np.maximum(a[s - 1], a[s - 2]) / np.maximum(np.maximum(a[s - 3], a[s - 4]), 1e-300))
            rho = np.minimum(rho, 1.0)
            est = np.maximum(a[s - 1], a[s - 2] * rho) * rho
        return float(np.max(est / (self.atol + self.rtol * np.maximum(np.abs(self.u), np.abs(self.u + Z[:, -1])))))

    def step(self) -> Step:
        """Take one accepted step (shrinking it until Newton converges and the error is below ``rtol``)."""
        if self.status != "running":
            raise RuntimeError("the collocation has reached t_bound")
        span = self.t_bound - self.t
        if span <= 1e-12 * max(1.0, abs(self.t)):      # a sliver to the bound (two events ~1 ulp apart)
            return self._sliver()
        fresh, retry, why = False, False, self.NO_CONVERGENCE
        while True:
            if self.fixed_step is not None:
                h = span if self.t + self.fixed_step * (1 + 1e-9) >= self.t_bound else self.fixed_step
            elif not retry and self.t + 1.25 * self.h >= self.t_bound:
                h = span                           # stretch to the bound, but never again after a rejection
            else:
                h = min(self.h, span / 1.25) if retry else self.h
            if h <= 1e-12 * max(1.0, abs(self.t)):
                raise SolverError(f"the growth equation cannot be integrated beyond t = {self.t:g} (the step "
                                  f"size fell below {h:.1e}): {why}", time=self.t)
            out, why = self._newton(h)
            if out is None and self.fixed_step is not None and fresh:
                raise SolverError(f"the collocation step {h:g} from t = {self.t:g} failed: {why}", time=self.t)
            if out is None:
                self.rejected += 1
                if not fresh:                      # first the predictor's Jacobian afresh, then smaller steps
                    self._jacobian_at(self.t, self.u, self.y)
                    fresh = True
                else:
                    if h <= 1e-6 * max(1.0, abs(self.t)):     # crawling: g barely changes over such a step
                        self._diagnose(h)
                        if why == self.NO_CONVERGENCE:         # the load is not to blame: the solver is
                            why = (f"{why}, although the equilibrium there exists (solved alone at t = "
                                   f"{self.t + h:g}): the solver failed, not the load or the laws; try a smaller "
                                   "rtol, or method 'Radau'")
                    self.h = 0.25 * h
                retry = True
                continue
            Z, Y, r, loads, J_end = out
            U = self.u[:, None, :] + Z
            err = 0.0 if self.fixed_step is not None else self.error(Z)
            factor = 4.0 if err == 0 else min(4.0, max(0.2, 0.9 * err ** (-1.0 / (self.stages + 1))))
            if err > 1.0:
                self.rejected += 1
                self.h = h * min(factor, 0.9)
                why = "the error estimate stays above the tolerance (the solution varies faster than the steps)"
                retry = True
                continue
            break
        self.system.complete(r, loads)
        q = self.q[:, None, :] + h * np.einsum("ij,vjb->vib", self.A, r.book.reshape(self.variants, self.stages, -1))
        step = Step(times=self.t + self.c * h, U=U, Y=Y, q=q, rates=r, loads=loads)
        step.times[-1] = self.t + h if h != span else self.t_bound
        self.t, self.u, self.y, self.q = float(step.times[-1]), U[:, -1].copy(), Y[:, -1].copy(), q[:, -1].copy()
        self._tangent(r, len(step.times) - 1)
        self.J = J_end                             # the next step's predictor starts from it
        self.h = h * factor
        if self.t >= self.t_bound:
            self.status = "finished"
        return step

    def _sliver(self) -> Step:
        """The state carried over a gap of rounding size to ``t_bound`` (one stage, nothing integrated)."""
        times = np.array([self.t_bound])
        loads = self.system.loads(times)
        r = self.system.evaluate(self.u, self.y, times, loads=loads)
        self.t, self.status = self.t_bound, "finished"
        return Step(times=times, U=self.u[:, None].copy(), Y=self.y[:, None].copy(), q=self.q[:, None].copy(),
                    rates=r, loads=loads)

    def _diagnose(self, h):
        """After repeated Newton failures: is there an equilibrium at ``t + h`` for the current ``g``?

        Solved alone (with bracketing), a load beyond the limit point of the pressure-radius
        curve raises :class:`NoEquilibriumError` naming both pressures, instead of the steps
        shrinking towards it for ever. In a batch of variants the equilibria of all are solved
        together: a :class:`SolverError` names the variants without one (run them alone for the
        reason), or, if all have one, says that the batch cannot go on.
        """
        if self.variants > 1:                      # the variants without an equilibrium there are named
            system, t = self.system, self.t + h
            system.model.solve_many(system.g_of(self.u), system.loads([t]), system.growth,
                                    (self.y[:, 0], self.y[:, -1]), tol=self.eq_tol, time=np.full(self.variants, t))
            raise SolverError(f"a batch of {self.variants} variants cannot be stepped beyond t = {self.t:g} "
                              f"(step {h:.1e}): {self.NO_CONVERGENCE}, although every variant has an equilibrium "
                              "there: the solver failed, not the loads; run the variants alone", time=self.t)
        y = self.y[0]                              # from the last accepted equilibrium, not the interval's start
        self.system.guess = [float(y[0]), float(y[-1]) if len(y) > 1 else self.system.guess[1]]
        self.system.equilibrium(self.u[0], self.t + h)
