"""Residual stress: the unloaded ring, its cut state and the opening angle (MODEL.md §12).

Unloaded (``p_i = 0``, no axial force) a grown wall stays a closed ring, stressed by its growth
and eigenstrain fields: :meth:`biogrowth.mechanics.Model.solve_many` under those loads. Cut once
radially (all layers bonded) it springs open into a sector ``theta = Theta / k_c``, ``z = lam_c Z``
whose angle measures that stress: the opening angle ``alpha_c = 360 (1 - 1/k_c)`` degrees.

The sector is solved for in the unknowns ``(rho_i^2, q, lam_c)`` with ``q = 1/k_c`` and
``rho = r q`` (``2 pi rho`` is the length of a circumferential fibre of the sector), in which its
kinematics (MODEL.md §12, ``J_g = g_r g_t g_z``, ``dv = R J_g e^{omega1+omega2} dR``, ``V(R) = Int_{R_i}^R dv``)

    rho^2 = rho_i^2 + (2 q / lam_c) V,    l_t = rho / (R g_t e^{omega2}),    l_z = lam_c / g_z,    l_r = 1 / (l_t l_z)

stay regular where the sector opens flat (``q -> 0``, ``alpha_c -> 360``) and where it overlaps
(``q > 1``, negative angles). MODEL.md §12's three conditions, each after one exact integration
by parts (radial equilibrium, ``d(r sigma_rr)/dr = sigma_tt``; ``tau_a = sigma_bar_aa - sigma_bar_rr``):

* faces free, ``sigma_rr(r_i) = sigma_rr(r_o) = 0``: ``Int tau_t dr / r = (q / lam_c) Int tau_t dv / rho^2 = 0``;
* no bending moment: ``Int sigma_tt r dr = [r^2 sigma_rr] / 2 + (k_c / 2 lam_c) Int tau_t dv``, so ``Int tau_t dv = 0``;
* no axial force: ``Int sigma_zz r dr = [r^2 sigma_rr] / 2 + (k_c / lam_c) Int (tau_z - tau_t / 2) dv``, so
  ``Int (tau_z - tau_t / 2) dv = 0``

(in this form they are the stationarity of the stored energy ``Int W dv`` in the three unknowns).
Newton with their exact Jacobian, batched over states and variants; the constitutive response is
:meth:`Model.local`'s, on :class:`Model`'s nodes and quadrature.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .artery import Artery
from .errors import InvalidInputError, NoEquilibriumError, short_repr
from .history import History, State, growth_unknowns
from .mechanics import Loads, Model, _take

#: relative residual of the three conditions at an accepted cut state
CUT_TOL = 1e-13
#: largest Newton correction of (ln rho_i^2, q / q, lam_c / lam_c) at an accepted cut state
SETTLED = 1e-9


@dataclass
class Sector:
    """An unloaded configuration of the wall that subtends ``angle`` degrees: the closed ring
    (360) or the opened sector (``360 - alpha``). Batched (a leading axis ``B`` on every array) or,
    after :meth:`take`, one state.
    """

    R: np.ndarray            # (N,) referential node radii
    r: np.ndarray            # (B, N) radius of each node's circumferential fibre
    lam: np.ndarray          # (B,) axial stretch
    angle: np.ndarray        # (B,) the angle the wall subtends (degrees)
    sigma_rr: np.ndarray     # (B, N) physical Cauchy stresses (kPa)
    sigma_tt: np.ndarray
    sigma_zz: np.ndarray

    @property
    def opening_angle(self):
        """``360 - angle`` degrees: 0 for the closed ring, ``alpha_c`` for the opened sector."""
        return 360.0 - self.angle

    def take(self, k) -> Sector:
        one = _take(self, k)
        one.R = self.R                      # the nodes are shared, not batched
        return one


class CutState:
    """The cut state of MODEL.md §12 on a :class:`Model`: :meth:`solve` for a batch of growth fields,
    given as the growth unknowns ``g`` ``(B, m, N)`` of the model's growth kinematics (MODEL.md §11)."""

    def __init__(self, model: Model):
        self.model = model

    def _directions(self, g):
        """``(g_r, g_t, g_z)`` at the nodes, ``(B, 3, N)``, of the growth unknowns ``g``."""
        g = np.asarray(g, dtype=float)
        return np.broadcast_to(self.model.growth_kinematics.diagonal(g), g.shape[:-2] + (3, g.shape[-1]))

    def _response(self, e, g, laws):
        """:meth:`Model.local` at the log stretches ``e`` of states grown by ``g``: (tau, dtau)."""
        loc = self.model.local(e, g, laws)
        return loc.tau, loc.dtau

    def residual(self, g, x, laws, jacobian=True):
        """The three conditions ``H`` ``(B, 3)`` at ``x = (ln rho_i^2, q, lam_c)`` ``(B, 3)``, their natural
        scales and (with ``jacobian``) ``dH/dx`` ``(B, 3, 3)``; also ``rho^2`` and ``tau``."""
        m = self.model
        R, w = m.grid.R, m.grid.w
        gd = self._directions(g)
        a, q, lam = np.exp(x[:, 0])[:, None], x[:, 1:2], x[:, 2:3]
        dvdR = R * gd.prod(axis=1) * m.E
        V = dvdR @ m._QT
        rho2 = a + 2.0 * q * V / lam
        if not (rho2.min() > 0 and np.isfinite(rho2.sum())):
            raise FloatingPointError("non-positive rho^2")
        e = np.empty(gd.shape)
        e[:, 1] = 0.5 * np.log(rho2) - np.log(R * gd[:, 1]) - m.omega2
        e[:, 2] = np.log(lam / gd[:, 2])
        e[:, 0] = -e[:, 1] - e[:, 2]
        tau, dtau = self._response(e, g, laws)
        tau_t, tau_z = tau[:, 0], tau[:, 1]
        u = tau_z - 0.5 * tau_t
        c = dvdR / (lam * rho2)
        H = np.stack([(tau_t * c) @ w, (tau_t * dvdR) @ w, (u * dvdR) @ w], axis=1)
        scale = np.stack([np.abs(tau_t * c) @ w, np.abs(tau_t * dvdR) @ w,
                          (np.abs(tau_z) + 0.5 * np.abs(tau_t)) * dvdR @ w], axis=1) + 1e-300
        if not jacobian:
            return H, scale, rho2, tau
        # d e_t / d x through rho^2; d e_z / d lam_c = 1 / lam_c
        et_x = np.stack([0.5 * a / rho2, V / (lam * rho2), -q * V / (lam ** 2 * rho2)], axis=1)   # (B, 3, N)
        ez_x = np.zeros_like(et_x)
        ez_x[:, 2] = 1.0 / lam
        dtau_t = dtau[:, 0, 0][:, None] * et_x + dtau[:, 0, 1][:, None] * ez_x
        dtau_z = dtau[:, 1, 0][:, None] * et_x + dtau[:, 1, 1][:, None] * ez_x
        dc = -2.0 * c[:, None] * et_x
        dc[:, 2] -= c / lam
        J = np.empty(x.shape + (3,))
        J[:, 0] = (dtau_t * c[:, None] + tau_t[:, None] * dc) @ w
        J[:, 1] = (dtau_t * dvdR[:, None]) @ w
        J[:, 2] = ((dtau_z - 0.5 * dtau_t) * dvdR[:, None]) @ w
        return H, scale, rho2, tau, J

    def guess(self, g) -> np.ndarray:
        """``x`` of the sector whose fibres come closest to their natural hoop length ``R g_t e^{omega2}``
        (``rho^2 = rho_i^2 + (2 q / lam_c) V`` fitted to its square in the least squares over the
        wall, weighted by volume), with ``lam_c`` the volume mean of ``g_z``: exact for an ungrown
        layer given an opening angle, for uniform isotropic growth and for the uniform anisotropic
        identity of MODEL.md §11."""
        m = self.model
        R, w = m.grid.R, m.grid.w
        gd = self._directions(g)
        dv = R * gd.prod(axis=1) * m.E * w
        lam = np.exp((np.log(gd[:, 2]) * dv).sum(axis=1) / dv.sum(axis=1))
        V = (R * gd.prod(axis=1) * m.E) @ m._QT
        target = (R * gd[:, 1] * np.exp(m.omega2)) ** 2
        A = np.stack([np.stack([dv.sum(axis=1), (dv * V).sum(axis=1)], axis=1),
                      np.stack([(dv * V).sum(axis=1), (dv * V * V).sum(axis=1)], axis=1)], axis=1)
        a, beta = np.linalg.solve(A, np.stack([(dv * target).sum(axis=1), (dv * V * target).sum(axis=1)],
                                              axis=1)[..., None])[..., 0].T
        q = 0.5 * beta * lam
        fit = (a > 0) & (q > 0)
        return np.stack([np.log(np.where(fit, a, target[:, 0])), np.where(fit, q, 1.0), lam], axis=1)

    def solve(self, g, laws, guess=None, labels=None, tol=CUT_TOL) -> Sector:
        """The opened sectors of states grown by ``g`` ``(B, m, N)`` (the growth unknowns at the nodes)
        under the growth ``laws`` (one per layer, as :meth:`Model.local` takes them).

        Newton from ``guess`` (default :meth:`guess`), batched; a state it does not converge is
        followed from its ungrown wall along ``1 + s (g - 1)``, ``s`` from 0 to 1. ``labels`` name the
        states in errors (e.g. ``"t = 12.5"``): a state whose sector is not found -- the cut wall
        turns inside out (``1/k_c`` falls to 0: the sector would open past flat), or Newton does not
        converge -- raises :class:`NoEquilibriumError` naming it.
        """
        g = np.asarray(g, dtype=float)
        x = self.guess(g) if guess is None else np.array(guess, dtype=float).reshape(len(g), 3)
        x, done = self._newton(g, x, laws, tol)
        for k in np.flatnonzero(~done):
            x[k], done[k] = self._follow(g[k:k + 1], laws, tol)
        if not done.all():
            self._fail(x, done, labels)
        return self.sector(g, x, laws)

    def _newton(self, g, x, laws, tol, maxiter=60):
        """Newton on the three conditions from ``x``, batched: ``(x, done)``."""
        B = len(g)
        done = np.zeros(B, dtype=bool)
        with np.errstate(all="ignore"):
            for _ in range(maxiter):
                try:
                    H, scale, _, _, J = self.residual(g, x, laws)
                except FloatingPointError:
                    break
                dx = -np.linalg.solve(J, H[..., None])[..., 0]
                if not np.isfinite(dx).all():
                    break
                rel = np.abs(dx) / np.stack([np.ones(B), x[:, 1], x[:, 2]], axis=1)    # relative corrections
                done = (np.all(np.abs(H) <= tol * scale, axis=1) & (rel.max(axis=1) <= SETTLED)) | (
                    rel.max(axis=1) < 1e-15)
                if done.all() or (x[~done, 1] < 1e-12).any():      # done, or a sector opening past flat
                    break
                # steps limited to halve or double rho_i^2, and to move q and lam_c by at most half their value
                step = np.minimum(1.0, np.minimum.reduce([
                    0.7 / np.maximum(np.abs(dx[:, 0]), 1e-300), 0.5 * x[:, 1] / np.maximum(np.abs(dx[:, 1]), 1e-300),
                    0.5 * x[:, 2] / np.maximum(np.abs(dx[:, 2]), 1e-300)]))
                x = np.where(done[:, None], x, x + step[:, None] * dx)
        return x, done

    def _follow(self, g, laws, tol, smallest=1.0 / 256):
        """One state's cut state followed from its ungrown wall (``s = 0``) along ``1 + s (g - 1)``:
        ``(x, found)``; where it is lost, the last trial (its ``1/k_c`` tells whether the wall turned
        inside out on the way)."""
        s, ds = 0.0, 0.25
        x, found = self._newton(1.0 + 0.0 * g, self.guess(1.0 + 0.0 * g), laws, tol)
        if not found[0]:
            return x[0], False
        while s < 1.0:
            trial = min(1.0, s + ds)
            y, ok = self._newton(1.0 + trial * (g - 1.0), x, laws, tol)
            if ok[0]:
                s, x, ds = trial, y, 2.0 * ds
            elif ds > smallest:
                ds *= 0.5
            else:
                return y[0], False
        return x[0], True

    @staticmethod
    def _fail(x, done, labels):
        k = int(np.flatnonzero(~done)[0])
        which = f"the state {labels[k]}" if labels is not None else f"state {k} of the batch"
        q = x[k, 1]
        if q < 1e-3:
            why = (f"the cut wall turns inside out (1/k_c fell to {q:.3g}: the sector opens flat, past an "
                   "opening angle of 360 degrees, and curls the other way)")
        else:
            why = f"Newton did not converge (last 1/k_c = {q:.6g}, lam_c = {x[k, 2]:.6g})"
        raise NoEquilibriumError(f"no cut state for {which}: {why}; its opening angle is not defined")

    def sector(self, g, x, laws) -> Sector:
        """The opened sector at ``x``: radii, stretch, angle and the stresses through the wall."""
        m = self.model
        H, _, rho2, tau = self.residual(g, x, laws, jacobian=False)
        q, lam = x[:, 1], x[:, 2]
        dvdR = m.grid.R * self._directions(g).prod(axis=1) * m.E
        f = tau[:, 0] * dvdR / (lam[:, None] * rho2)          # d sigma_rr / dR = tau_t r_R / r = q f
        sigma_rr = q[:, None] * (f @ m._QT - H[:, :1])          # zero at R_o; at R_i to the first condition
        return Sector(R=m.grid.R, r=np.sqrt(rho2) / q[:, None], lam=lam, angle=360.0 * q, sigma_rr=sigma_rr,
                      sigma_tt=sigma_rr + tau[:, 0], sigma_zz=sigma_rr + tau[:, 1])


def unloaded(model: Model, g, laws, guess=None) -> Sector:
    """The closed rings of states grown by ``g`` ``(B, m, N)`` (growth unknowns) with the loads removed (``p_i = 0``, no axial
    force): :meth:`Model.solve_many` under those loads (MODEL.md §5)."""
    g = np.asarray(g, dtype=float)
    B = len(g)
    zero = np.zeros(B)
    if guess is None:
        guess = (model.artery.inner_radius ** 2, 1.0)
    fl = model.solve_many(g, Loads("force", zero, zero, zero, zero), laws, guess)
    return Sector(R=model.grid.R, r=fl.r, lam=fl.lam, angle=np.full(B, 360.0), sigma_rr=fl.sigma_rr,
                  sigma_tt=fl.sigma_rr + fl.local.tau[:, 0], sigma_zz=fl.sigma_rr + fl.local.tau[:, 1])


# ---------------------------------------------------------------------------- states, histories, arteries
def _context(source, artery, directions=None):
    """``(model, g (S, m, N), t (S,), labels)`` of a :class:`State`, a list of states of one run, a
    :class:`History` or an ungrown :class:`Artery` (``artery`` stands in for a model not known)."""
    if isinstance(source, Artery):
        model = Model(source, 16)
        return model, np.ones((1, 1, model.grid.size)), np.zeros(1), ["of the ungrown artery"]
    if isinstance(source, History):
        states = [source.state(k) for k in range(len(source))]
        model, variant = source.model, source.variant
        nodes = source.meta.get("nodes_per_layer")
        directions = source.meta.get("directions") if directions is None else directions
    else:
        states = [source] if isinstance(source, State) else list(source)
        if not states or not all(isinstance(s, State) for s in states):
            raise InvalidInputError(f"opening_angle takes a State, a list of states, a History or an Artery; got "
                                    f"{short_repr(source)}")
        model, variant = states[0].model, states[0].variant
        if any(s.model is not model or s.variant != variant for s in states):
            raise InvalidInputError("the states given to opening_angle come from different runs or variants; "
                                    "pass them one run at a time")
        nodes = None if model is None else model.nodes_per_layer
        if model is not None:
            directions = model.growth_kinematics
        elif "g_r" in states[0].values and directions is None:    # loaded from a file, of an anisotropic run
            raise InvalidInputError("these states were loaded from a file of an anisotropic run and do not know "
                                    "which directions grew; pass them with the artery: opening_angle(states, "
                                    "artery=scene.artery, directions=scene.growth.directions) (or pass the History, "
                                    "which knows)", key="directions")
    if artery is not None:
        model, variant = Model(artery, nodes or len(states[0]["g"]), directions), 0
    if model is None:
        raise InvalidInputError("these states were loaded from a file and do not know their artery; pass it: "
                                "opening_angle(history, artery=scene.artery)", key="artery")
    if model.variants > 1:                     # the cut state of one variant: that variant's laws alone
        model = Model(model.arteries[variant], model.nodes_per_layer, model.growth_kinematics)
    g = np.array([growth_unknowns(s.values, model.growth_kinematics) for s in states], dtype=float)
    t = np.array([s.t for s in states], dtype=float)
    return model, g, t, [f"at t = {tk:g}" for tk in t]


def _cut(model, g, t, labels) -> Sector:
    """The opened sectors of states ``g`` ``(S, m, N)`` at times ``t``: one batched solve per interval of
    constant growth laws (as they hold just after each ``t``, :meth:`GrowthEnergy.frozen`)."""
    steps = sorted({b for layer in model.artery for b in layer.growth_energy.breakpoints()})
    interval = np.searchsorted(steps, t, side="right")
    cut, parts = CutState(model), {}
    for k in np.unique(interval):
        idx = np.flatnonzero(interval == k)
        parts[k] = (idx, cut.solve(g[idx], model.growth_laws(float(t[idx[0]])),
                                   labels=[labels[i] for i in idx]))
    if len(parts) == 1:
        return parts[interval[0]][1]
    out = {}
    for name in Sector.__dataclass_fields__:
        if name == "R":
            continue
        first = getattr(next(iter(parts.values()))[1], name)
        out[name] = np.empty((len(t),) + first.shape[1:])
        for idx, sec in parts.values():
            out[name][idx] = getattr(sec, name)
    return Sector(R=model.grid.R, **out)


def opening_angle(source, artery=None, directions=None):
    """The opening angle (degrees) of the cut state of MODEL.md §12: of a :class:`State` (a float), of
    every state of a :class:`History` or a list of states (an array), or of an ungrown :class:`Artery`
    (its layers' opening angles and eigenstrains alone, a float).

    Negative where the cut wall closes and overlaps. A wall whose cut state is not found (it turns
    inside out) raises :class:`NoEquilibriumError` naming the state. ``artery`` supplies the artery of
    states loaded from a file, and ``directions`` (the scene's ``growth.directions``) the growth
    kinematics of such states of an anisotropic run (a loaded History knows them).
    """
    angles = _cut(*_context(source, artery, directions)).opening_angle
    return float(angles[0]) if isinstance(source, (State, Artery)) else angles


@dataclass
class ResidualStress:
    """The residual stress of one state: the closed ``ring`` with the loads removed and the ``opened``
    sector after one radial cut (:class:`Sector`, one state each)."""

    ring: Sector
    opened: Sector

    @property
    def opening_angle(self) -> float:
        return float(self.opened.opening_angle)


def residual_stress(source, artery=None, directions=None) -> ResidualStress:
    """The unloaded ring and its cut state (MODEL.md §12) of one :class:`State`, or of an ungrown
    :class:`Artery` (the residual stress of its layers' opening angles and eigenstrains)."""
    if not isinstance(source, (State, Artery)):
        raise InvalidInputError(f"residual_stress takes one State or an Artery; got {short_repr(source)}")
    model, g, t, labels = _context(source, artery, directions)
    laws = model.growth_laws(float(t[0]))
    return ResidualStress(ring=unloaded(model, g, laws).take(0), opened=_cut(model, g, t, labels).take(0))
