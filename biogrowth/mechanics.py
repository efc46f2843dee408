"""Equilibrium of the grown tube and the growth driving forces (MODEL.md §2, §4-6, §11).

Given the growth unknowns ``q`` at the nodes (:mod:`biogrowth.growth_kinematics`: one per node for
isotropic growth, one per growing direction for ``F_g = diag(g_r, g_t, g_z)``), the unknowns are
``s = r_i^2`` and, under force control, ``lam``. With ``dv/dR = R J_g e^{omega1+omega2}`` (per
radian, per unit length; ``J_g = g^3`` when isotropic) and ``V(R) = Int_{R_i}^R dv``:

* radius (MODEL.md §2): ``r^2 = s + 2 V / lam``;
* radial equilibrium (§5): ``p_i = Int (sigma_bar_tt - sigma_bar_rr) (r_R/r) dR`` with
  ``r_R/r = (dv/dR) / (lam r^2)``, and ``sigma_rr(R) = -Int_R^{R_o} (...) dR``;
* wall force (§5) ``N = (2 pi/lam) Int sigma_zz dv``, written after one exact integration by
  parts as ``N = pi r_i^2 p_i + (2 pi/lam) Int (tau_z - tau_t/2) dv`` with
  ``tau_t = sigma_bar_tt - sigma_bar_rr``, ``tau_z = sigma_bar_zz - sigma_bar_rr``: the form that
  is exactly ``dE/dlam`` of the discrete energy;
* driving forces (§6, §11) ``M_a = -sum_i W_i dI_i/dg_a|_F - p / g_a = (sigma_bar_aa - p) / g_a`` per
  direction (at fixed ``F`` only ``l_a`` depends on ``g_a``, ``dI_i/dg_a = -(dI_i/de_a) / g_a``), with
  ``p = sigma_bar_rr - sigma_rr``, projected on the unknowns by the growth kinematics (isotropic:
  ``M = sum_a M_a = -sum_i W_i dI_i/dg|_F - 3 p / g``).

``sigma_rr = Q f - w.f`` (collocation) meets both traction conditions exactly. With it ``M`` is
the variational derivative of the discrete energy up to the (exponentially small) quadrature
error, so the semi-discrete energy balance of MODEL.md §7 closes to that error. The adjoint form
``-(Q^T (w f)) / w`` would close it exactly at any node count, but converges far more slowly at
the walls (g(R_i) error 2e-7 against 1e-9 at 8 nodes, 5e-9 against 2e-14 at 12), so it is not used.

Every derivative the Newton solves and the growth Jacobian need is computed here exactly, by
the chain rule from the laws' ``W_i``, ``W_ij`` (vectorised over nodes; loops run over layers).
For the Jacobian the growth force of unknown ``k`` is written ``F_k = a_tk tau_t + a_zk tau_z
+ b_k sigma_rr - dpsi/dq_k`` with ``a_tk = d ln g_t/dq_k``, ``a_zk = d ln g_z/dq_k``,
``b_k = d ln J_g/dq_k`` (``M_a = (tau_a + sigma_rr)/g_a``, ``tau_r = 0``); the kinematics supplies
these coefficients and their derivatives, so one set of formulas serves every kinematics.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .artery import Artery
from .compiled import CompiledFields
from .constitutive import expand, stack
from .errors import InvalidInputError, NoEquilibriumError, SolverError
from .growth_kinematics import growth_kinematics
from .kinematics import CylindricalInvariants, log_stretches, principal_stress, stress_hessian
from .protocol import Load
from .radial import RadialGrid

TWO_PI = 2.0 * np.pi


class Loads:
    """The loads at a batch of times, as arrays (all under one axial mode).

    ``p_i`` is the protocol's pressure ``p(t)``; with pressure feedback (``exponent`` ``n`` not 0)
    the pressure applied to the lumen is ``p(t) (s / s_ref)^(n/2) = p(t) (r_i / r_i(t_f))^n``
    (MODEL.md §13): :meth:`applied`.
    """

    def __init__(self, mode, p_i, dp_i, value, rate, exponent=0.0, s_ref=1.0):
        self.mode = mode
        self.p_i, self.dp_i, self.value, self.rate = (np.asarray(a, dtype=float) for a in (p_i, dp_i, value, rate))
        self.feedback = (exponent != 0 if isinstance(exponent, (int, float)) else   # the usual cases first:
                         any(e != 0 for e in exponent) if isinstance(exponent, list) else bool(np.any(exponent)))
        # per load with feedback; without, the scalars (nothing reads them)
        self.exponent, self.s_ref = ((np.broadcast_to(np.asarray(a, dtype=float), self.p_i.shape) for a in
                                      (exponent, s_ref)) if self.feedback else (0.0, 1.0))

    def applied(self, s):
        """The applied pressure at ``s = r_i^2`` and its derivatives in ``s`` and in ``t`` (MODEL.md §13):
        ``p_i = p(t) (s / s_ref)^(n/2)``, ``d p_i/ds = (n / 2s) p_i``, ``d p_i/dt = p'(t) (s / s_ref)^(n/2)``.
        Without feedback: ``p(t)``, 0 and ``p'(t)`` exactly."""
        if not self.feedback:
            return self.p_i, 0.0, self.dp_i
        f = (s / self.s_ref) ** (0.5 * self.exponent)
        p = self.p_i * f
        return p, 0.5 * self.exponent * p / s, self.dp_i * f

    @classmethod
    def of(cls, loads) -> Loads:
        """From a list of :class:`Load`."""
        loads = list(loads)
        mode = loads[0].mode
        if any(ld.mode != mode for ld in loads):
            raise ValueError("a batch of loads must share one axial mode")
        return cls(mode, *([getattr(ld, k) for ld in loads] for k in _LOAD_KEYS))

    @classmethod
    def linear(cls, base, dt) -> Loads:
        """``base`` (a :class:`Load`, or one per variant) carried along its rates to the times
        ``t + dt`` (exact within one linear piece); variant-major: all times of a variant together."""
        base = base if isinstance(base, Loads) else cls.of([base])
        dt = np.tile(np.asarray(dt, dtype=float), len(base))
        k = len(dt) // len(base)
        p, dp, v, rate = (np.repeat(a, k) for a in (base.p_i, base.dp_i, base.value, base.rate))
        n, s_ref = (np.repeat(a, k) for a in (base.exponent, base.s_ref)) if base.feedback else (0.0, 1.0)
        return cls(base.mode, p + dp * dt, dp, v + rate * dt, rate, n, s_ref)

    def __len__(self):
        return len(self.p_i)

    def __getitem__(self, k) -> Load:
        fb = (float(self.exponent[k]), float(self.s_ref[k])) if self.feedback else ()
        return Load(float(self.p_i[k]), float(self.dp_i[k]), self.mode, float(self.value[k]), float(self.rate[k]), *fb)


_LOAD_KEYS = ("p_i", "dp_i", "value", "rate", "exponent", "s_ref")


def _to_states(x, B):
    """A layer's ``(..., B n)`` point array as ``(B, ..., n)`` (a view)."""
    lead = x.ndim - 1
    return x.reshape(x.shape[:-1] + (B, -1)).transpose((lead,) + tuple(range(lead)) + (lead + 1,))


def _take(obj, k):
    """Batch element ``k`` of a batched dataclass: every array is indexed on its first (batch) axis."""
    out = {}
    for name in obj.__dataclass_fields__:
        v = getattr(obj, name)
        if isinstance(v, np.ndarray):
            v = v[k]
            v = float(v) if v.ndim == 0 else v
        elif isinstance(v, Local):
            v = v.take(k)
        out[name] = v
    return type(obj)(**out)


def _batch(obj):
    """A one-state dataclass as a batch of one (the inverse of ``take(0)``)."""
    out = {}
    for name in obj.__dataclass_fields__:
        v = getattr(obj, name)
        if isinstance(v, (np.ndarray, float, np.floating)):
            v = np.asarray(v)[None]
        elif isinstance(v, Local):
            v = _batch(v)
        out[name] = v
    return type(obj)(**out)


@dataclass
class Local:
    """Constitutive response at every node for given log stretches and growth unknowns ``q``.

    Batched (the batch axis first: ``W`` is ``(B, N)``, ``sig`` ``(B, 3, N)``) or, after
    :meth:`take`, one state (``W`` ``(N,)``, ``sig`` ``(3, N)``); ``m`` unknowns per node.
    """

    W: np.ndarray          # W_e + psi (local energy per grown volume)
    sig: np.ndarray        # (3, N) sigma_bar_aa
    psi_g: np.ndarray      # (m, N) dpsi/dq_k
    Wi: np.ndarray         # (9, N) W_i of elastic plus growth energy
    tau: np.ndarray = None       # (2, N) (tau_t, tau_z)
    dtau: np.ndarray = None      # (2, 2, N) d tau_a / d e_b (reduced)
    tau_g: np.ndarray = None     # (m, 2, N) explicit q-derivative of tau
    psi_ge: np.ndarray = None    # (m, 2, N) reduced e-derivative of dpsi/dq_k
    psi_gg: np.ndarray = None    # (m, m, N) d2psi/dq_k dq_l

    def take(self, k) -> Local:
        return _take(self, k)


@dataclass
class Fields:
    """Everything at one equilibrium candidate ``(q, s, lam)``; derivatives where asked for.

    Shapes are those of one state (``m`` growth unknowns per node); a batch of ``B`` states
    carries a leading axis ``B`` on every array (scalars become ``(B,)``) and :meth:`take`
    returns one of them.
    """

    g: np.ndarray            # (m, N) the growth unknowns q
    s: float
    lam: float
    r: np.ndarray
    dvdR: np.ndarray
    local: Local
    P: float                 # computed internal pressure
    P_scale: float           # Int |f| dR, the natural scale of P (for Newton's convergence test)
    N: float                 # wall axial force
    sigma_rr: np.ndarray     # radial stress (exact boundary tractions)
    p: np.ndarray            # Lagrange multiplier field, sigma_bar_rr - sigma_rr
    M_a: np.ndarray          # (3, N) driving force per direction, sigma_aa / g_a (MODEL.md §11)
    M: np.ndarray            # (m, N) driving force per unknown (MODEL.md §6; isotropic: sum_a M_a)
    force: np.ndarray        # (m, N) growth force M - dpsi/dq (before M_h and the gradient term)
    # derivatives with respect to y = (s, lam): shape (2,), or (2, m, N) for the force
    P_y: np.ndarray = None
    N_y: np.ndarray = None
    F_y: np.ndarray = None
    # derivatives with respect to q at fixed (s, lam): (m, N) for P and N, dF_k(R_i)/dq_l(R_j) (m, N, m, N)
    P_g: np.ndarray = None
    N_g: np.ndarray = None
    F_g: np.ndarray = None

    @property
    def r_i(self):
        return self.r[..., 0]

    def take(self, k) -> Fields:
        return _take(self, k)


def _compiled_fields(q, s, lam, arrays, derivatives) -> Fields:
    """:class:`Fields` from the arrays of the compiled evaluation (:mod:`biogrowth.compiled`), as
    :meth:`Model.fields` gives them at the ``derivatives`` asked for."""
    (r, dvdR, _, W, Wi, sig, tau, dtau, psi_g, psi_gg, P, P_scale, N, sigma_rr, p, M_a, M, force, P_y, N_y, F_y,
     P_g, N_g, F_g, _) = arrays
    second = derivatives != "none"
    zeros = np.zeros((q.shape[0], q.shape[1], 2, q.shape[2])) if second else None
    loc = Local(W=W, sig=sig, psi_g=psi_g, Wi=Wi, tau=tau, dtau=dtau if second else None, tau_g=zeros,
                psi_ge=zeros, psi_gg=psi_gg if second else None)
    out = Fields(g=q, s=s, lam=lam, r=r, dvdR=dvdR, local=loc, P=P, P_scale=P_scale, N=N, sigma_rr=sigma_rr, p=p,
                 M_a=M_a, M=M, force=force)
    if second:
        out.P_y, out.N_y = P_y, N_y
    if derivatives in ("y", "g"):
        out.F_y, out.P_g, out.N_g = F_y, P_g, N_g
    if derivatives == "g":
        out.F_g = F_g
    return out


def layer_shape(layer) -> dict:
    """What the layers of batched variants must share (beyond their laws' structure), by scene key."""
    return {"name": layer.name, "inner_radius": layer.inner_radius, "outer_radius": layer.outer_radius,
            "eigenstrain.omega1": layer.omega1.to_scene(), "eigenstrain.omega2": layer.omega2.to_scene()}


def _same_shape(arteries):
    """Variants batch together when they differ only in the laws' batch parameters."""
    first = arteries[0]
    for k, other in enumerate(arteries[1:], 1):
        if len(other) != len(first):
            raise InvalidInputError(f"variant {k} has {len(other)} layer(s), variant 0 {len(first)}; the variants of "
                                    "a batch share their geometry (run such variants separately)")
        for i, (a, b) in enumerate(zip(first, other)):
            theirs = layer_shape(b)
            for what, x in layer_shape(a).items():
                y = theirs[what]
                if x != y:
                    raise InvalidInputError(
                        f"variant {k} differs from variant 0 in layers.{i}.{what} ({y!r} against {x!r}); the variants "
                        "of a batch share their geometry, layer names and eigenstrains (run such variants separately)",
                        key=f"layers.{i}.{what}")


def bind_growth_laws(artery, kinematics):
    """The layers' growth energies and dissipation potentials bound to the growth kinematics (two lists);
    a parameter that does not fit it (per direction under isotropic growth, a growing direction without a
    value) is an :class:`InvalidInputError` naming its scene key (``layers.0.growth_energy.kappa_g``)."""
    out = ([], [])
    for i, layer in enumerate(artery):
        for kind, laws in zip(("growth_energy", "dissipation"), out):
            try:
                laws.append(getattr(layer, kind).for_growth(kinematics))
            except InvalidInputError as err:
                key = f"layers.{i}.{kind}.{err.key}" if err.key else f"layers.{i}.{kind}"
                raise InvalidInputError(f"layers.{i}.{kind}.{err}" if err.key and str(err).startswith(err.key)
                                        else f"{key}: {err}", key=key) from None
    return out


class Model:
    """An :class:`Artery` on a :class:`RadialGrid`: node arrays and the equilibrium maps.

    :meth:`fields` and :meth:`local` are vectorised over nodes and over a batch of states
    (``q`` of shape ``(B, m, N)``): one call serves all stages of a time step, or all output times.

    ``directions`` chooses the growth kinematics (:func:`~biogrowth.growth_kinematics.growth_kinematics`:
    None for isotropic growth, MODEL.md §2; the growing directions for §11); the layers' growth
    energies and dissipation potentials are bound to it. The growth unknowns of a state are
    ``u`` ``(n_dof,)``, component-major (``m`` blocks of ``dofs_per_component``), and
    :meth:`growth_of` maps them to the nodes.

    ``artery`` may be a list of arteries of one shape (same layers, radii and eigenstrains; laws
    that differ only in their ``batch_parameters``): the *variants* of a parameter study. A batch
    of states then holds ``B / variants`` states of each variant, variant-major, and each state
    is evaluated with its own variant's parameters (:mod:`biogrowth.constitutive.batch`).
    """

    def __init__(self, artery, nodes_per_layer, directions=None):
        arteries = [artery] if isinstance(artery, Artery) else list(artery)
        _same_shape(arteries)
        artery = arteries[0]
        if np.ndim(nodes_per_layer) == 0:
            nodes_per_layer = [int(nodes_per_layer)] * len(artery)
        self.artery, self.arteries, self.variants = artery, arteries, len(arteries)
        self.growth_kinematics = kin = growth_kinematics(directions)
        # the laws bound to the growth kinematics (per variant, per layer)
        bound = [bind_growth_laws(a, kin) for a in arteries]
        self._growth = [growth for growth, _ in bound]
        bound_dissipation = [dissipation for _, dissipation in bound]
        # the laws of every variant, stacked (the artery's own laws when there is one variant)
        self.elastic = [stack(a.layers[i].elastic for a in arteries) for i in range(len(artery))]
        self.dissipation = [stack(d[i] for d in bound_dissipation) for i in range(len(artery))]
        for i in range(len(artery)):               # growth laws are stacked per interval; check them now
            stack(laws[i] for laws in self._growth)
        self.nodes_per_layer = [int(n) for n in nodes_per_layer]
        self.grid = RadialGrid.build(artery.radii, self.nodes_per_layer)
        R = self.grid.R
        self._QT = np.ascontiguousarray(self.grid.Q.T)
        self.omega1 = np.concatenate([layer.omega1(R[s]) for layer, s in zip(artery, self.grid.slices)])
        self.omega2 = np.concatenate([layer.omega2(R[s]) for layer, s in zip(artery, self.grid.slices)])
        self.E = np.exp(self.omega1 + self.omega2)
        self.flux_factor = R * np.exp(self.omega2 - self.omega1)     # R e^{omega2 - omega1}
        self.kinematics = [CylindricalInvariants(
            layer.elastic.fiber_angles,
            None if layer.growth_energy.depends_on_invariants else layer.elastic.invariants_used)
            for layer in artery]
        # per layer: is sigma_tz computed? It vanishes for mirror fibres whose families are alike (MODEL.md §4)
        self.sheared = [kin.has_shear and not (kin.mirror and layer.elastic.families_alike
                                               and not layer.growth_energy.depends_on_invariants)
                        for kin, layer in zip(self.kinematics, artery)]
        # degrees of freedom of each growth component: interface nodes share one when both sides
        # have the gradient term (kappa_hat > 0; MODEL.md §6, §11)
        dof, next_dof = np.empty(self.grid.size, dtype=int), 0
        for k, (layer, s) in enumerate(zip(artery, self.grid.slices)):
            n = s.stop - s.start
            shared = k > 0 and layer.growth_energy.has_gradient and artery.layers[k - 1].growth_energy.has_gradient
            first = next_dof - 1 if shared else next_dof
            dof[s] = np.arange(first, first + n)
            next_dof = first + n
        self.dof = dof
        self.dofs_per_component = next_dof
        self._nodal = next_dof == self.grid.size             # every node its own degree of freedom
        self.m = kin.m
        self.n_dof = kin.m * next_dof
        self.coupled = any(layer.growth_energy.has_gradient for layer in artery)
        #: the compiled evaluation of :meth:`fields` for the built-in laws (:mod:`biogrowth.compiled`), or None
        self.compiled = CompiledFields.of(self)

    def growth_of(self, u):
        """The growth unknowns at the nodes ``(..., m, N)`` of degrees of freedom ``u`` ``(..., n_dof)``."""
        u = np.asarray(u)
        u = u.reshape(u.shape[:-1] + (self.m, self.dofs_per_component))
        return u if self._nodal else u[..., self.dof]

    def growth_laws(self, t):
        """The growth energy of each layer as it holds just after ``t``, stacked over the variants (bound to the
        growth kinematics: a user's ``frozen`` may return a law not bound yet)."""
        def bound(law):
            return law if law.kinematics == self.growth_kinematics else law.for_growth(self.growth_kinematics)
        return [stack(bound(laws[i].frozen(t)) for laws in self._growth) for i in range(len(self.artery))]

    # ------------------------------------------------------------------ local response
    def local(self, e, q, growth, second=True) -> Local:
        """Constitutive response per node; ``growth`` is one (frozen, bound) growth energy per layer.

        ``e`` is ``(B, 3, N)`` and ``q`` ``(B, m, N)``: within a layer the laws see all ``B n``
        points of the batch at once, as ``(9, B n)`` invariants and an ``(m, B n)`` growth vector.
        """
        B, m, N = q.shape
        per_variant = B // self.variants          # states of each variant in the batch
        parts = []
        for elastic, kin, gl, s in zip(self.elastic, self.kinematics, growth, self.grid.slices):
            n = s.stop - s.start
            elastic, gl = expand(elastic, per_variant * n), expand(gl, per_variant * n)
            el = e[:, :, s].transpose(1, 0, 2).reshape(3, B * n)
            gs = q[:, :, s].transpose(1, 0, 2).reshape(m, B * n)
            I, G, Gr, Hr = kin.reduced(el) if second else kin.evaluate(el, False) + (None,)
            used = kin.used                              # the solver contracts over these rows only
            We, Wi, Wij = elastic.derivatives(I, second)
            if gl.depends_on_invariants:
                Wi = Wi + gl.dI(gs, I)
            Wu = Wi[used]
            part = {"W": We + gl.energy(gs, I), "Wi": Wi, "sig": principal_stress(Wu, G), "psi_g": gl.dg(gs, I)}
            if second:
                if gl.depends_on_invariants:
                    Wij = Wij + gl.dIdI(gs, I)
                    # d sigma_bar / dq_k at fixed e, reduced to d tau / dq_k
                    dg_sig = np.einsum("kin,ian->kan", gl.dgdI(gs, I)[:, used], G)
                    part["tau_g"] = dg_sig[:, 1:] - dg_sig[:, :1]
                    part["psi_ge"] = part["tau_g"].copy()                    # reduced d(dpsi/dq)/de: the same
                else:
                    part["tau_g"], part["psi_ge"] = np.zeros((m, 2, B * n)), np.zeros((m, 2, B * n))
                # d tau_a / d e_b along e_r = -e_t - e_z (tau_a = sigma_bar_aa - sigma_bar_rr): the stress
                # Hessian in the reduced directions
                part["dtau"] = stress_hessian(Wu, Wij[kin.used_pairs], Gr, Hr)
                part["psi_gg"] = gl.dgdg(gs, I)
            parts.append({k: _to_states(v, B) for k, v in part.items()})
        if len(parts) == 1:
            out = parts[0]
        else:                                            # the layers side by side along the nodes
            out = {k: np.concatenate([p[k] for p in parts], axis=-1) for k in parts[0]}
        loc = Local(**out)
        loc.tau = loc.sig[:, 1:] - loc.sig[:, :1]
        return loc

    def shear(self, fl) -> np.ndarray:
        """Physical shear stress ``sigma_tz`` at every node (MODEL.md §4; output only); batched like ``fl``."""
        if np.ndim(fl.g) == 2:
            return self.shear(_batch(fl))[0]
        out = np.zeros(fl.r.shape)
        if not any(self.sheared):
            return out
        _, g_t, g_z = self.growth_kinematics.tensor(fl.g)
        e = log_stretches(self.grid.R, fl.r, fl.lam[:, None], g_t, g_z, self.omega2)
        B = fl.g.shape[0]
        for kin, s, shear in zip(self.kinematics, self.grid.slices, self.sheared):
            if not shear:
                continue
            n = s.stop - s.start
            el = e[:, :, s].transpose(1, 0, 2).reshape(3, B * n)
            Wi = fl.local.Wi[:, :, s].transpose(1, 0, 2).reshape(9, B * n)
            out[:, s] = kin.shear_stress(Wi, el).reshape(B, n)
        return out

    # ------------------------------------------------------------------ fields and derivatives
    def fields(self, g, s, lam, growth, derivatives="y") -> Fields:
        """Fields at ``(q, s, lam)`` with the ``derivatives``: ``"none"``; ``"equilibrium"``: of ``P`` and
        ``N`` in ``y = (s, lam)`` (what Newton on the equilibrium needs); ``"y"``: also of the growth force
        in ``y`` and of ``P``, ``N`` in ``q`` (what the collocation's Newton needs); ``"g"``: all.

        ``g`` (the growth unknowns ``q``) of shape ``(m, N)`` with scalar ``s``, ``lam`` gives one state;
        ``(B, m, N)`` with ``(B,)`` arrays a batch (every output with a leading axis ``B``).
        """
        q = np.asarray(g, dtype=float)
        if q.ndim == 2:
            return self.fields(q[None], np.array([s], dtype=float), np.array([lam], dtype=float), growth,
                               derivatives).take(0)
        s, lam = np.asarray(s, dtype=float), np.asarray(lam, dtype=float)
        if self.compiled is not None:
            arrays = self.compiled(q, s, lam, growth, derivatives)
            if arrays is not None:
                return _compiled_fields(q, s, lam, arrays, derivatives)
        grid, kin = self.grid, self.growth_kinematics
        R, w, Q, QT = grid.R, grid.w, grid.Q, self._QT
        B, m, N = q.shape
        lc = lam[:, None]
        _, g_t, g_z = kin.tensor(q)
        dvdR = R * kin.volume_ratio(q) * self.E
        V = dvdR @ QT
        r2 = s[:, None] + 2.0 * V / lc
        if not (r2.min() > 0 and np.isfinite(r2.sum())):   # NaN fails the first test, inf the second
            ok = (r2.min(axis=1) > 0) & np.isfinite(r2.sum(axis=1))
            if not ok.any():
                raise FloatingPointError("non-positive r^2")
            r2 = np.where(ok[:, None], r2, np.nan)   # those states' fields are NaN: the callers judge each state
        r = np.sqrt(r2)
        e = log_stretches(R, r, lc, g_t, g_z, self.omega2)
        second = derivatives != "none"
        loc = self.local(e, q, growth, second=second)
        tau_t, tau_z = loc.tau[:, 0], loc.tau[:, 1]
        c = dvdR / (lc * r2)
        f = tau_t * c
        P = f @ w
        sigma_rr = f @ QT - P[:, None]            # sigma_rr(R_o) = 0 and sigma_rr(R_i) = -P exactly
        p = loc.sig[:, 0] - sigma_rr
        # M_a = -sum_i W_i dI_i/dg_a|_F - p/g_a with dI_i/dg_a|_F = -(dI_i/de_a)/g_a (MODEL.md §6, §11)
        M_a = (loc.sig - p[:, None]) / kin.diagonal(q)
        M = kin.project(M_a)
        u = tau_z - 0.5 * tau_t
        k = TWO_PI / lam
        Nw = k * ((u * dvdR) @ w)
        N_ = Nw + np.pi * s * P
        out = Fields(g=q, s=s, lam=lam, r=r, dvdR=dvdR, local=loc, P=P, P_scale=np.abs(f) @ w,
                     N=N_, sigma_rr=sigma_rr, p=p, M_a=M_a, M=M, force=M - loc.psi_g)
        if not second:
            return out
        # d e_t/ds, d e_t/dlam through r; d e_z/dlam = 1/lam
        Ls = 0.5 / r2
        Ll = -V / (lc ** 2 * r2)
        il = 1.0 / lc
        t_tt, t_tz, t_zt, t_zz = loc.dtau[:, 0, 0], loc.dtau[:, 0, 1], loc.dtau[:, 1, 0], loc.dtau[:, 1, 1]
        # f = tau_t c, with dc/de_t = -2 c (through r^2) and dc/dlam = -c / lam at fixed r
        a_f = c * (t_tt - 2 * tau_t)
        f_s = a_f * Ls
        f_l = a_f * Ll + c * (t_tz - tau_t) * il
        P_s, P_l = f_s @ w, f_l @ w
        # u = tau_z - tau_t / 2
        u_t, u_z = t_zt - 0.5 * t_tt, t_zz - 0.5 * t_tz
        a_u = dvdR * u_t
        N_s = k * ((a_u * Ls) @ w) + np.pi * (P + s * P_s)
        N_l = -Nw / lam + k * ((a_u * Ll + dvdR * u_z * il) @ w) + np.pi * s * P_l
        out.P_y, out.N_y = np.empty((B, 2)), np.empty((B, 2))
        out.P_y[:, 0], out.P_y[:, 1], out.N_y[:, 0], out.N_y[:, 1] = P_s, P_l, N_s, N_l
        if derivatives == "equilibrium":
            return out
        # growth force F_k = a_tk tau_t + a_zk tau_z + b_k sigma_rr - dpsi/dq_k (module docstring)
        b, a_t, a_z = kin.log_derivatives(q)                          # (B, m, N) each
        sig_s, sig_l = f_s @ QT - P_s[:, None], f_l @ QT - P_l[:, None]
        m_t = a_t * t_tt[:, None] + a_z * t_zt[:, None] - loc.psi_ge[:, :, 0]      # d(local F)/d e_t
        m_z = a_t * t_tz[:, None] + a_z * t_zz[:, None] - loc.psi_ge[:, :, 1]      # d(local F)/d e_z
        out.F_y = np.empty((B, 2, m, N))
        out.F_y[:, 0] = m_t * Ls[:, None] + b * sig_s[:, None]
        out.F_y[:, 1] = m_t * Ll[:, None] + m_z * il[:, None] + b * sig_l[:, None]
        # d e_t,i / d q_l,j through r: L_l[i, j] = Q[i, j] dvdR_j b_l,j / (lam r_i^2); direct: -a_t, -a_z
        rowc = 1.0 / (lc * r2)
        colc = dvdR[:, None] * b
        t_tg, t_zg = loc.tau_g[:, :, 0], loc.tau_g[:, :, 1]
        b_f = c[:, None] * (b * tau_t[:, None] - a_t * t_tt[:, None] - a_z * t_tz[:, None] + t_tg)
        out.P_g = ((w * a_f * rowc) @ Q)[:, None] * colc + w * b_f
        b_u = dvdR[:, None] * (b * u[:, None] - a_t * u_t[:, None] - a_z * u_z[:, None] + t_zg - 0.5 * t_tg)
        out.N_g = (k[:, None, None] * (((w * a_u * rowc) @ Q)[:, None] * colc + w * b_u)
                   + np.pi * s[:, None, None] * out.P_g)
        if derivatives != "g":
            return out
        diag = np.arange(N)
        L = (rowc[:, None, :, None] * Q) * colc[:, :, None, :]                 # (B, m_l, N_i, N_j)
        f_g = a_f[:, None, :, None] * L
        f_g[:, :, diag, diag] += b_f
        sig_g = Q @ f_g - out.P_g[:, :, None, :]
        db, da_t, da_z = kin.log_hessians(q)                                    # (B, m_k, m_l, N)
        m_g = (da_t * tau_t[:, None, None] + da_z * tau_z[:, None, None] + a_t[:, :, None] * t_tg[:, None]
               + a_z[:, :, None] * t_zg[:, None] - loc.psi_gg)
        local = (m_g - m_t[:, :, None] * a_t[:, None] - m_z[:, :, None] * a_z[:, None]
                 + sigma_rr[:, None, None] * db)                               # the diagonal in R
        F_g = (m_t[:, :, :, None, None] * np.swapaxes(L, 1, 2)[:, None]
               + b[:, :, :, None, None] * np.swapaxes(sig_g, 1, 2)[:, None])   # (B, m_k, N_i, m_l, N_j)
        np.einsum("bkili->bkli", F_g)[...] += local                            # a view of the diagonal in R
        out.F_g = F_g
        return out

    # ------------------------------------------------------------------ equilibrium
    @staticmethod
    def constraint(fl: Fields, loads: Loads):
        """The equilibrium constraint ``h(g, y, t) = 0`` at a batch of fields, ``y = (s[, lam])``.

        Returns ``h`` ``(B, ny)``, ``h_y`` ``(B, ny, ny)``, ``h_g`` per unknown and node ``(B, ny, m, N)`` (None for
        fields without g-derivatives), the explicit time rate ``h_t`` ``(B, ny)`` and the natural
        scales ``(B, ny)``.
        """
        B = len(loads.p_i)
        ny = 1 if loads.mode == "stretch" else 2
        h, h_y = np.empty((B, ny)), np.empty((B, ny, ny))
        h_g = None if fl.P_g is None else np.empty((B, ny) + fl.P_g.shape[1:])
        h_t, scale = np.empty((B, ny)), np.empty((B, ny))
        p, p_s, p_t = loads.applied(fl.s)         # the applied pressure (MODEL.md §13: it may follow r_i)
        h[:, 0] = fl.P - p                         # radial: the computed pressure balances p_i
        if h_g is not None:
            h_g[:, 0] = fl.P_g
        scale[:, 0] = np.abs(p) + fl.P_scale
        if ny == 1:                                # h = P(s, lam(t), g) - p_i(t, s)
            h_y[:, 0, 0] = fl.P_y[:, 0] - p_s
            h_t[:, 0] = fl.P_y[:, 1] * loads.rate - p_t
            return h, h_y, h_g, h_t, scale
        h_y[:, 0] = fl.P_y
        h_y[:, 0, 0] -= p_s
        h_t[:, 0] = -p_t
        if h_g is not None:
            h_g[:, 1] = fl.N_g
        h_y[:, 1] = fl.N_y
        if loads.mode == "force":
            h[:, 1] = fl.N - loads.value
            h_t[:, 1] = -loads.rate
        else:                                      # closed ends: N = F + pi r_i^2 p_i
            h[:, 1] = fl.N - np.pi * fl.s * p - loads.value
            h_y[:, 1, 0] -= np.pi * (p + fl.s * p_s)
            h_t[:, 1] = -np.pi * fl.s * p_t - loads.rate
        scale[:, 1] = np.abs(loads.value) + np.abs(fl.N) + np.pi * fl.s * np.abs(p) + 1e-300
        return h, h_y, h_g, h_t, scale

    def solve_many(self, g, loads: Loads, growth, guess, tol=None, time=None, fallback=True) -> Fields:
        """Equilibria of a batch of states ``g`` ``(B, N)`` under ``loads`` from ``guess = (s, lam)`` (numbers, or one per state).

        One batched Newton (as in :meth:`solve`); a state whose iteration breaks down is held while
        the others go on. A state it cannot converge is solved alone by :meth:`solve` (bracketing,
        limit points), or, without ``fallback``, None is returned; with several variants a
        :class:`SolverError` names the variants of those states.
        Returns batched fields with the equilibrium's derivatives (``"equilibrium"``).
        """
        tol = tol or self.EQUILIBRIUM_TOL
        B = len(loads.p_i)
        stretch = loads.mode == "stretch"
        x = np.log(np.broadcast_to(np.asarray(guess[0], dtype=float), (B,))).copy()
        lam = loads.value.copy() if stretch else np.broadcast_to(np.asarray(guess[1], dtype=float), (B,)).copy()
        done = np.zeros(B, dtype=bool)
        failed = np.zeros(B, dtype=bool)          # states whose Newton broke down: held, judged at the end
        with np.errstate(all="ignore"):
            for _ in range(40):
                try:
                    fl = self.fields(g, np.exp(x), lam, growth, "equilibrium")
                except FloatingPointError:         # every state unphysical
                    failed = ~done
                    break
                h, J, _, _, scale = self.constraint(fl, loads)
                failed |= ~done & ~(np.isfinite(h).all(axis=1) & np.isfinite(J).all(axis=(1, 2)))
                p, p_s, _ = loads.applied(fl.s)
                dx, dl = self._newton_step(h, J, fl.s, fl.P, p, p_s)
                done |= ~failed & self.converged(h, scale, dx, dl, lam, tol)
                if (done | failed).all():
                    break
                step = np.minimum(1.0, np.minimum(0.5 / np.maximum(np.abs(dx), 1e-300),
                                                  0.2 * lam / np.maximum(np.abs(dl), 1e-300)))
                moving = ~(done | failed)
                x_new, lam_new = x + step * dx, lam + step * dl
                broke = moving & ~(np.isfinite(x_new) & np.isfinite(lam_new) & (lam_new > 0))
                failed |= broke
                x, lam = np.where(moving & ~broke, x_new, x), np.where(moving & ~broke, lam_new, lam)
        if done.all():
            return fl
        if not fallback:
            return None
        if self.variants > 1:                      # the bracketing fallback solves one variant at a time
            per = B // self.variants
            bad = sorted({int(k) // per for k in np.flatnonzero(~done)})
            where = "" if time is None else f" at t = {float(np.min(np.asarray(time)[~done])):g}"
            raise SolverError(f"the batched equilibrium did not converge{where} for variant(s) {bad}; run them "
                              f"alone for the reason", time=None if time is None else float(np.min(time)),
                              variants=bad)
        s = np.exp(x)
        for k in np.flatnonzero(~done):
            start = (float(np.broadcast_to(guess[0], (B,))[k]), float(np.broadcast_to(guess[1], (B,))[k]))
            one = self.solve(g[k], loads[k], growth, start, "y", time=None if time is None else time[k], tol=tol)
            s[k], lam[k] = one.s, one.lam
        return self.fields(g, s, lam, growth, "equilibrium")

    @staticmethod
    def stiffness(h_y):
        """The radial stiffness ``d h_0/ds`` of equilibria along their axial condition (the Schur complement
        of the constraint Jacobian ``h_y``, ``h_0 = P - p_i``) and the axial one ``d h_1/d lam`` (inf under
        stretch control). Under stretch control and with closed ends the load is conservative and the
        potential energy has the gradient ``(pi lam h_0, h_1)`` in ``(s, lam)`` (``dE/ds = pi lam P``,
        ``dE/dlam = N``, MODEL.md §7), so an equilibrium is elastically stable where both are positive;
        under force control (a pressure on the lumen and a held wall force are not conservative in
        ``(s, lam)``) the sign change of ``det h_y`` still marks the limit point. Past a limit point of the
        pressure-radius curve (MODEL.md §5, under the feedback of §13 too) the radial one is negative and
        the lumen would snap."""
        if h_y.shape[-1] == 1:
            return h_y[..., 0, 0], np.full(h_y.shape[:-2], np.inf)
        a, b, c, d = h_y[..., 0, 0], h_y[..., 0, 1], h_y[..., 1, 0], h_y[..., 1, 1]
        return a - b * c / d, d

    def residual(self, fl: Fields, load: Load):
        """:meth:`constraint` of one state: the residual ``h``, its Jacobian in the unknowns, the scales."""
        h, J, _, _, scale = self.constraint(_batch(fl), Loads.of([load]))
        return h[0], J[0], scale[0]

    #: relative residual to which equilibrium is solved (callers may pass a looser one)
    EQUILIBRIUM_TOL = 1e-13
    #: largest Newton correction of ``ln s`` (and of ``lam / lam``) at an accepted equilibrium
    SETTLED = 1e-6
    #: a relative correction below this is rounding: a few dozen ulps, the noise of a pressure summed
    #: over the nodes (at zero load ~10 ulps of ``ln s``); nothing is left to improve
    ROUNDING = 1e-14

    @staticmethod
    def _newton_step(h, J, s, P=None, p_i=None, p_s=0.0):
        """Newton's correction ``(d ln s, d lam)`` for the constraint ``h`` with Jacobian ``J`` in
        ``(s[, lam])``; batched over leading axes (``d lam = 0`` under stretch control).

        Given the computed and the applied pressure ``P``, ``p_i`` (and ``p_s = d p_i/ds`` under
        pressure feedback), the radial row is Newton on ``ln(P / p_i)`` where the iterate overshoots
        (``P > p_i > 0``; the same root, only the step changes): on a stiffening pressure-radius
        curve the tangent there is steeper than the chord to the root, so the plain step falls
        short, while ``ln P`` of nearly exponential fibres is nearly linear in ``ln s`` (the
        pre-onset solves of the built-in scenes: 182 -> 167 evaluations; from below, where the
        plain step is the better one, it is kept).
        """
        if P is not None:
            over = (P > p_i) & (p_i > 0)
            if over.any():
                safe_P, safe_p = np.where(over, P, 1.0), np.where(over, p_i, 1.0)
                h, J = h.copy(), J.copy()
                h[..., 0] = np.where(over, np.log(safe_P / safe_p), h[..., 0])
                # d ln(P / p_i) = (dP - dp_i) / P + dp_i (1/P - 1/p_i): the row of h over P, and the
                # feedback's share corrected (p_s = 0 without feedback)
                J[..., 0, :] = np.where(over[..., None], J[..., 0, :] / safe_P[..., None], J[..., 0, :])
                if np.any(p_s):
                    J[..., 0, 0] += np.where(over, p_s * (1.0 / safe_P - 1.0 / safe_p), 0.0)
        if h.shape[-1] == 1:                       # unknown ln s: dh/dln s = s dh/ds
            return -h[..., 0] / (J[..., 0, 0] * s), np.zeros_like(h[..., 0])
        a, b, c, d = J[..., 0, 0] * s, J[..., 0, 1], J[..., 1, 0] * s, J[..., 1, 1]
        det = a * d - b * c
        return -(d * h[..., 0] - b * h[..., 1]) / det, -(a * h[..., 1] - c * h[..., 0]) / det

    @classmethod
    def converged(cls, h, scale, dx, dl, lam, tol, settle=True):
        """Equilibrium reached, per state: the residual ``h`` within ``tol`` of its ``scale`` -- or Newton's
        next correction ``(dx, dl)`` of ``(ln s, lam)`` at rounding (nothing left to improve); with
        ``settle``, also that correction small (``SETTLED``).

        The correction at rounding is the only test where the scale itself is rounding (zero pressure,
        zero axial force: the stresses vanish and ``h`` is their rounding), and it asks no more than
        the residual (a relative radius to ``ROUNDING``). A residual within tolerance where the
        pressure-radius curve is flat (next to a limit point, or on an asymptote above the largest
        reachable pressure) does not pin the radius down, and is not taken for an equilibrium when
        settling."""
        dx, dl = np.abs(dx), np.abs(dl)
        ok = (np.abs(h) <= tol * scale).all(axis=-1) | ((dx < cls.ROUNDING) & (dl < cls.ROUNDING * lam))
        return ok & (dx <= cls.SETTLED) & (dl <= cls.SETTLED * lam) if settle else ok

    @classmethod
    def balanced(cls, h, scale, corr, s, lam, tol):
        """:meth:`converged` without settling, given Newton's correction ``corr`` ``(B, ny)`` of ``y = (s[, lam])``:
        the equilibria inside a Newton judged by its own measure (collocation stages, the steady state)."""
        return cls.converged(h, scale, corr[:, 0] / s, corr[:, 1] if corr.shape[1] > 1 else 0.0, lam, tol, False)

    @classmethod
    def equilibrium_tol(cls, rtol: float) -> float:
        """The residual that suits a time integration to ``rtol``: ``1e-3 rtol`` within [1e-13, 1e-7]."""
        return min(1e-7, max(cls.EQUILIBRIUM_TOL, 1e-3 * rtol))

    def solve(self, g, load: Load, growth, guess, derivatives="y", time=None, tol=None) -> Fields:
        """Equilibrium ``(s, lam)`` for ``g`` under ``load``, from ``guess = (s, lam)``.

        Newton with exact derivatives from the guess; if that fails, a bracketing search along
        the pressure-radius curve, which also finds the limit point when the pressure is
        beyond it (:class:`NoEquilibriumError` names both pressures).
        """
        if self.variants > 1:
            raise ValueError("Model.solve solves one state of one variant; use solve_many for a batch of variants")
        s, lam = guess
        if load.mode == "stretch":
            lam = load.value
        with np.errstate(all="ignore"):
            fl = self._newton(g, load, growth, s, lam, tol=tol or self.EQUILIBRIUM_TOL)
            if fl is None:
                fl = self._bracket(g, load, growth, s, lam, time)
        if derivatives == "g" or derivatives == "none":
            fl = self.fields(g, fl.s, fl.lam, growth, derivatives)
        return fl

    def _newton(self, g, load, growth, s, lam, maxiter=40, tol=EQUILIBRIUM_TOL):
        """Newton in ``(ln s, lam)`` with exact derivatives and step limits; None if it fails."""
        if not (s > 0 and math.isfinite(s) and lam > 0 and math.isfinite(lam)):
            return None                          # e.g. r_i^2 underflowed: let the bracket report it
        x = math.log(s)
        for _ in range(maxiter):
            try:
                fl = self.fields(g, math.exp(x), lam, growth, "y")
            except FloatingPointError:
                return None
            h, J, scale = self.residual(fl, load)
            if not (math.isfinite(h.sum()) and math.isfinite(J.sum())):
                return None
            p, p_s, _ = (float(np.ravel(a)[0]) for a in Loads.of([load]).applied(fl.s))
            dx, dl = (float(v) for v in self._newton_step(h, J, fl.s, np.asarray(fl.P), p, p_s))
            if self.converged(h, scale, dx, dl, lam, tol):
                return fl
            if not (math.isfinite(dx) and math.isfinite(dl)):
                return None
            step = min(1.0, 0.5 / max(abs(dx), 1e-300), 0.2 * lam / max(abs(dl), 1e-300))
            x += step * dx
            lam += step * dl
            if lam <= 0:
                return None
        return None

    def _axial(self, g, load, growth, s, lam):
        """Fields at ``s`` with the axial condition solved for ``lam`` (1-D Newton)."""
        if load.mode == "stretch":
            return self.fields(g, s, load.value, growth, "y")
        for _ in range(60):
            fl = self.fields(g, s, lam, growth, "y")
            h, J, scale = self.residual(fl, load)
            d = -h[1] / J[1, 1]
            if abs(h[1]) <= self.EQUILIBRIUM_TOL * scale[1] or abs(d) < self.ROUNDING * lam:
                return fl
            if not np.isfinite(d):
                break
            lam = lam + max(-0.5 * lam, min(0.5 * lam, d))
        raise FloatingPointError("axial equilibrium not found")

    def _bracket(self, g, load, growth, s0, lam0, time):
        """The search along the pressure-radius curve behind :meth:`solve`. Under pressure feedback
        it follows ``P(s) (s_ref / s)^(n/2)``, the pressure ``p(t)`` that would balance the wall at
        ``s`` (MODEL.md §13): its maximum is the limit point under feedback."""
        from scipy.optimize import brentq

        lam = [lam0]
        n = load.exponent

        def pressure(x):
            try:
                fl = self._axial(g, load, growth, np.exp(x), lam[0])
            except FloatingPointError:
                return np.nan, None
            if not np.isfinite(fl.P):
                return np.nan, None
            lam[0] = fl.lam
            return (fl.P * (load.s_ref / fl.s) ** (0.5 * n) if n else fl.P), fl

        target = load.p_i
        x_lo_limit = np.log((1e-3 * self.artery.inner_radius) ** 2)
        x_hi_limit = np.log((100.0 * self.artery.outer_radius) ** 2)
        x = float(np.log(s0))
        P0, _ = pressure(x)
        if not np.isfinite(P0):
            x = float(np.log(self.artery.inner_radius ** 2))
            P0, _ = pressure(x)
        if not np.isfinite(P0):
            where = f" at t = {time:g}" if time is not None else ""
            raise NoEquilibriumError(
                f"no equilibrium{where}: the wall stresses are not finite near the current radius "
                f"(they overflow); check the moduli (k2 especially), the eigenstrains and the axial stretch",
                requested=target, largest=None, time=time)

        def walk(x0, P_start, direction, climb, roots=True):
            """Walk from ``x0`` in ``direction`` with growing steps. Returns the fields at a root of the
            target if the walk brackets one (and ``roots``), else ``(why, x, P)`` where it stopped: with
            ``climb`` at a maximum (``"maximum"``: the pressure stopped rising along the walk), at
            non-finite stresses (``"overflow"``) or at the radius limits (``"limits"``)."""
            nonlocal best
            dx, xa, Pa = 0.02, x0, P_start
            while True:
                xb = xa + direction * dx
                Pb, _ = pressure(xb)
                if not np.isfinite(Pb):
                    dx *= 0.3                       # overshoot into overflow: come back closer
                    if dx < 1e-8:
                        return "overflow", xa, Pa
                    continue
                best = max(best, Pb)
                if roots and (Pb - target) * (Pa - target) <= 0:
                    lo, hi = sorted((xa, xb))
                    try:
                        x_star = brentq(lambda y: pressure(y)[0] - target, lo, hi, xtol=1e-15, rtol=1e-15)
                    except ValueError:               # NaN between two finite ends: the stresses overflow there
                        where = f" at t = {time:g}" if time is not None else ""
                        raise NoEquilibriumError(
                            f"no equilibrium{where} for the internal pressure {target:.6g} kPa: the wall stresses "
                            f"overflow before it is reached; lower the pressure or check the moduli (k2 "
                            f"especially)", requested=target, largest=None, time=time) from None
                    fl = self._newton(g, load, growth, np.exp(x_star), lam[0])
                    return fl if fl is not None else pressure(x_star)[1]
                if climb and Pb <= Pa:              # past the maximum of the pressure-radius curve
                    return "maximum", xa, Pa
                xa, Pa = xb, Pb
                dx *= 1.5
                if not (x_lo_limit < xa < x_hi_limit):
                    return "limits", xa, Pa

        best, upward = P0, P0 < target
        stop = walk(x, P0, 1.0, True) if upward else walk(x, P0, -1.0, False)
        if isinstance(stop, tuple) and stop[0] == "maximum" and stop[1] == x:
            # falling from the start: the guess lies past the maximum (e.g. a tangent guess next to the limit
            # point), where every root is elastically unstable; the stable ones are below the maximum
            top = walk(x, P0, -1.0, True, roots=False)
            upward = not (top[0] == "maximum" and top[2] >= target)
            stop = top if upward else walk(top[1], top[2], -1.0, False)
        if not isinstance(stop, tuple):
            return stop
        why, xa, Pa = stop
        overflow, direction = why == "overflow", 1.0 if upward else -1.0
        where = f" at t = {time:g}" if time is not None else ""
        feedback = (f" with the pressure following the lumen, p(t) (r_i / r_i(t_f))^{n:g}: pressures are "
                    f"p(t), the factor taken out" if n else "")
        if overflow:                              # the search ran into non-finite stresses, not a maximum
            raise NoEquilibriumError(
                f"no equilibrium{where} for the internal pressure {target:.6g} kPa: the wall stresses are "
                f"not finite beyond r_i = {np.exp(0.5 * xa):.6g} mm (lowest pressure found {min(Pa, P0):.6g}, "
                f"highest {best:.6g} kPa); the load may be past a limit point, or the laws overflow "
                f"(check the moduli, k2 especially)", requested=target, largest=None, time=time)
        if direction > 0:
            raise NoEquilibriumError(
                f"no equilibrium{where}: the internal pressure {target:.6g} kPa exceeds the largest "
                f"reachable pressure {best:.6g} kPa (limit point of the pressure-radius curve under "
                f"{load.mode} control{feedback}); lower the pressure or stiffen the wall",
                requested=target, largest=best, time=time)
        found = f" (lowest pressure found {Pa:.6g} kPa)" if np.isfinite(Pa) else ""
        raise NoEquilibriumError(
            f"no equilibrium{where} for the internal pressure {target:.6g} kPa: no inner radius "
            f"balances it{found}; the growth field may be unphysical (try a smaller rtol or an "
            f"implicit method)", requested=target, largest=None, time=time)
