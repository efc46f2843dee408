"""The time-stepper: drives an :class:`Artery` under a :class:`Protocol` (MODEL.md §5-7).

Before ``onset_time`` nothing grows (``g = 1``): the states are equilibria at sample times
(solved together, one batched Newton per interval), no time integration. The homeostatic set
point ``M_h(R) = M(R, t_h)`` is frozen at ``homeostatic_time``. From onset the growth equation
(:mod:`biogrowth.evolution`) is integrated by an implicit, stiffly stable method with error
control -- by default Radau IIA collocation with the equilibrium as its algebraic constraint
(:mod:`biogrowth.collocation`) -- restarted exactly at every event: protocol kinks, parameter
steps, the switch to force control and the times given to ``advance``. An output time inside a
growth step is served by that step's dense output (its collocation polynomial), not by a restart.
"""
from __future__ import annotations

import time as _time

from collections.abc import Mapping

import numpy as np

from .artery import Artery
from .errors import (BiogrowthError, GrowthRunawayError, InvalidInputError, InvalidTypeError, NoEquilibriumError,
                     SolverError, check_integer, check_items, check_number, plain, short_repr)
from .collocation import Collocation
from .evolution import BOOK_NAMES, N_BOOK, GrowthSystem, _inverse
from .growth_kinematics import DIRECTIONS
from .history import History, State, growth_fields, lagrange
from .mechanics import TWO_PI, Loads, Model, _batch, layer_shape
from .protocol import Protocol

#: time integrators by name. "collocation" (the default) is biogrowth's own Radau IIA collocation of the
#: growth DAE (stages and equilibrium in one Newton system, batched); the others are scipy's OdeSolver
#: classes on the ODE with the equilibrium solved inside the right-hand side (implicit ones get the exact
#: Jacobian). On the paper scenes the default takes 11-42x less time than BDF at the same rtol and nodes,
#: with errors of the same order, below rtol (docs/performance.md)
class _Methods(Mapping):
    """Name -> integrator class; scipy's are imported when one is first asked for (``scipy.integrate`` takes
    ~0.3 s to import, and a default run never needs it)."""

    NAMES = ("collocation", "Radau", "BDF", "LSODA", "RK45", "RK23", "DOP853")

    def __getitem__(self, name):
        if name not in self.NAMES:
            raise KeyError(name)
        if name == "collocation":
            return Collocation
        import scipy.integrate
        return getattr(scipy.integrate, name)

    def __iter__(self):
        return iter(self.NAMES)

    def __len__(self):
        return len(self.NAMES)


METHODS = _Methods()
IMPLICIT = {"collocation", "Radau", "BDF", "LSODA"}
#: growth ran away when r_i exceeds this multiple of its value at onset (MODEL.md §13: past a fold the wall
#: has no grown steady state and grows without bound; no growth that settles comes near it) while the wall
#: stays stiff: its radial stiffness s dh/ds at least RUNAWAY_STIFFNESS of its pressure scale (softer, the
#: lumen widens because the load nears the elastic limit point, which is reported as such when passed)
RUNAWAY_FACTOR = 10.0
RUNAWAY_STIFFNESS = 0.1
#: under pressure feedback a load step may move ln r_i by 2 PATH_STEP and ln lam by PATH_STEP before the
#: step is checked for a jump to another equilibrium branch (Simulation._follow_path)
PATH_STEP = 0.05
#: the most nodes of a simulation, all layers together. The growth Jacobian and the stage systems
#: are dense in the nodes, so time grows about as N^3 and memory as N^2: a paper-like run took 0.8 s
#: and 110 MB at 200 nodes, 2.5 s and 150 MB at 400, 33 s and 460 MB at 1000 (one core,
#: benchmarks/size.py; docs/performance.md)
MAX_NODES = 400


def _objects(value, key, kind) -> list:
    """``value``, a list of ``kind`` (at most 100,000: a parameter study's variants)."""
    items = check_items(value, key, most=100_000, what=f"a {kind.__name__} or a list of them")
    for k, item in enumerate(items):
        if not isinstance(item, kind):
            raise InvalidTypeError(f"{key}[{k}] must be a {kind.__name__}; got {short_repr(item)}", key=key)
    return items


class Simulation:
    """Growth of ``artery`` under ``protocol``.

    ``step()`` takes one accepted step, ``advance(t)`` goes exactly to ``t``, ``iterate(t_end)``
    yields each accepted :class:`State`, ``run(t_end)`` returns the :class:`History`, and
    ``steady_state()`` solves the grown equilibrium directly (MODEL.md §6).

    ``nodes_per_layer="auto"`` chooses the resolution from the scene and ``rtol``
    (:func:`choose_nodes`); ``end_time`` is then the time whose load it resolves.

    **Variants.** ``artery`` may be a list of ``V`` arteries of one shape and ``protocol`` a list
    of ``V`` protocols (or one for all): the variants of a parameter study, advanced together by
    the collocation integrator -- every evaluation serves every variant, the steps are common
    and set by the worst variant. There is then one :class:`History` per variant
    (``histories``; ``history`` is None for more than one); ``step``, ``advance``, ``iterate`` and ``steady_state``
    give a list of states (one per variant) and ``run`` the list of histories -- also for a list
    of one artery. Variants share the geometry, the law classes and their
    switches (:mod:`biogrowth.constitutive.batch`), the axial mode and the event times.
    """

    def __init__(self, artery: Artery | list[Artery], protocol: Protocol | list[Protocol], *, homeostatic_time: float,
                 onset_time: float, nodes_per_layer=16, rtol: float = 1e-8, method: str = "collocation",
                 output_times=(), pre_onset_samples: int = 10, end_time: float | None = None,
                 max_steps: int = 200_000, directions=None):
        t_h = check_number(homeostatic_time, "homeostatic_time", ge=0)
        t_on = check_number(onset_time, "onset_time", ge=0)
        if not t_h <= t_on:
            raise InvalidInputError(
                f"growth times must satisfy 0 <= homeostatic_time <= onset_time; got {t_h}, {t_on}")
        if not isinstance(method, str) or method not in METHODS:
            raise InvalidInputError(f"method must be one of {sorted(METHODS)}; got {short_repr(method)}", key="method")
        #: True when the arteries were given as a list: states and histories then come as lists too
        self.batched = not isinstance(artery, Artery)
        arteries = [artery] if isinstance(artery, Artery) else _objects(artery, "artery", Artery)
        protocols = ([protocol] * len(arteries) if isinstance(protocol, Protocol) else
                     _objects(protocol, "protocol", Protocol))
        V = len(arteries)
        if V == 0:
            raise InvalidInputError("a batch of variants needs at least one artery; got an empty list")
        if len(protocols) != V:
            raise InvalidInputError(f"a batch of variants needs one protocol per artery (or one for all); got "
                                    f"{len(arteries)} arteries and {len(protocols)} protocols")
        if V > 1:
            if method != "collocation":
                raise InvalidInputError(f"a batch of variants is integrated by method 'collocation'; got {method!r}")
            if isinstance(nodes_per_layer, str):
                raise InvalidInputError("nodes_per_layer='auto' chooses a count per scene; give a batch of "
                                        "variants a count", key="nodes_per_layer")
            shape = {(p.mode, p.force_control_from, p.feedback_time(t_h)) for p in protocols}
            if len(shape) > 1:
                raise InvalidInputError(f"the variants of a batch share their axial control and feedback time; got "
                                        f"{sorted(shape, key=repr)}")
        artery, protocol = arteries[0], protocols[0]
        rtol = check_number(rtol, "rtol", ge=1e-14, lt=1)
        if not isinstance(nodes_per_layer, str):          # 'auto' is checked below
            counts = [nodes_per_layer] * len(artery) if np.ndim(nodes_per_layer) == 0 else list(nodes_per_layer)
            if len(counts) != len(artery):
                raise InvalidInputError(f"nodes_per_layer lists {len(counts)} counts for {len(artery)} layer(s); "
                                        "give one per layer or a single number", key="nodes_per_layer")
            nodes_per_layer = [check_integer(n, "nodes_per_layer", lo=3, hi=MAX_NODES) for n in counts]
            if sum(nodes_per_layer) > MAX_NODES:
                raise InvalidInputError(f"nodes_per_layer gives {sum(nodes_per_layer)} nodes in all; at most "
                                        f"{MAX_NODES} (time grows as the cube of the count: 12-24 per layer "
                                        "resolve the paper's scenes)", key="nodes_per_layer")
        output_times = [check_number(t, "output_times", ge=0) for t in
                        check_items(output_times, "output_times", most=10_000, what="a list of times")]
        self.artery, self.protocol = artery, protocol
        self.arteries, self.protocols, self.variants = arteries, protocols, V
        self.homeostatic_time, self.onset_time = t_h, t_on
        self.rtol, self.method = float(rtol), method
        self.output_times = sorted(float(t) for t in output_times)
        self.pre_onset_samples = check_integer(pre_onset_samples, "pre_onset_samples", lo=1, hi=10_000)
        self.max_steps = check_integer(max_steps, "max_steps", lo=1)
        self.end_time = None if end_time is None else check_number(end_time, "end_time", ge=0)
        if isinstance(nodes_per_layer, str):
            if nodes_per_layer != "auto":
                raise InvalidInputError(f"nodes_per_layer must be a count, a list of counts or 'auto'; "
                                        f"got {nodes_per_layer!r}")
            nodes_per_layer = choose_nodes(artery, protocol, t_h, t_on, self.end_time or t_on, self.rtol,
                                           directions)
        self.model = Model(arteries, nodes_per_layer, directions)
        m = self.model
        self.growth_kinematics = m.growth_kinematics
        #: one History per variant; ``history`` is the only one when there is one variant
        self.histories = [History(m.grid.R, [layer.name for layer in artery], m.grid.slices,
                                  meta={"method": method, "rtol": rtol, "nodes_per_layer": m.nodes_per_layer,
                                        "output_times": self.output_times, "homeostatic_time": t_h,
                                        "onset_time": t_on, "directions": m.growth_kinematics.to_scene()},
                                  model=m, variant=v, fields=growth_fields(m.growth_kinematics)) for v in range(V)]
        self.history = self.histories[0] if V == 1 else None
        self.t = 0.0
        # the state of every variant: g's degrees of freedom (V, n_dof), the bookkeeping (V, 4), (s, lam)
        self.u = np.ones((V, m.n_dof))
        self.q = np.zeros((V, N_BOOK))
        self.guess = (np.full(V, artery.inner_radius ** 2), np.ones(V))
        self.M_h = None
        self.N_frozen = None
        #: t_f of the pressure feedback (MODEL.md §13; None without), and r_i there per variant once reached
        self.feedback_time = protocol.feedback_time(t_h)
        self.r_frozen = None
        self.r_onset = None                 # r_i at onset per variant, the scale of a runaway
        self._steady_last = None            # (t, u, y) of the steady state solved last
        self._stops = set()                 # the times given to advance(): the integrator stops there
        self.steps = 0
        self.wall_time = 0.0
        self._solver = None
        self._system = None
        self._segment = 0
        self._step_id = -1
        self._last = None               # fields of the last equilibrium before onset (equilibrium derivatives)
        self._E0 = None
        self._record_equilibria([0.0], 0.0)

    def __repr__(self):
        layers = ", ".join(layer.name for layer in self.artery)
        which = f"{self.variants} variants of " if self.batched else ""
        return (f"Simulation({which}{len(self.artery)} layer(s) {layers} on {sum(self.model.nodes_per_layer)} nodes, "
                f"t = {self.t:g}, {self.steps} steps, {self.method} rtol {self.rtol:g}, "
                f"homeostatic_time {self.homeostatic_time:g}, onset_time {self.onset_time:g})")

    # ------------------------------------------------------------------ events and loads
    def events(self, t_end):
        """The times the integrator stops at exactly (and restarts from): the growth times, ``t_end``, the
        protocol's and the laws' breakpoints, the times given to :meth:`advance`, and the output times it
        does not serve from its dense output (:meth:`_dense`)."""
        times = {0.0, self.homeostatic_time, self.onset_time, float(t_end)} | self._stops
        times |= {t for t in self.output_times if not self._dense(t)}
        for protocol, artery in zip(self.protocols, self.arteries):
            times |= set(protocol.breakpoints)
            for layer in artery:
                times |= set(layer.growth_energy.breakpoints())
        return sorted(t for t in times if 0.0 <= t <= t_end)

    def _dense(self, t):
        """Is the output time ``t`` served by the dense output of the collocation step that covers it (a state
        recorded there, solved at the step's polynomial, the integrator not restarted)? Past onset, yes; the
        scipy methods and the equilibria before onset stop there instead."""
        return self.method == "collocation" and t > self.onset_time

    def _laws(self, t_mid):
        return self.model.growth_laws(t_mid)

    def _loads(self, times, t_mid) -> Loads:
        """The loads of every variant at ``times`` (variant-major), with the rates of the piece at ``t_mid``
        (the protocol is linear on it: the loads are carried from those at the first time)."""
        none = [None] * self.variants
        held = none if self.N_frozen is None else self.N_frozen
        radius = none if self.r_frozen is None else self.r_frozen
        base = Loads.of([p.load(times[0], t_mid, None if f is None else float(f), None if r is None else float(r))
                         for p, f, r in zip(self.protocols, held, radius)])
        return Loads.linear(base, np.asarray(times, dtype=float) - times[0])

    def _load_at(self, t_mid):
        return lambda t: self._loads([t], t_mid)

    def _one(self, states):
        """The state of each variant: a :class:`State`, or a list of them when the arteries came as a list."""
        return list(states) if self.batched else states[0]

    # ------------------------------------------------------------------ recording
    def _states(self, times, fl, loads, gdot, energy, book):
        """The :class:`State` of each of the ``V len(times)`` batched fields (variant-major: the
        state ``b`` is variant ``b // len(times)`` at ``times[b % len(times)]``); ``book`` are the
        bookkeeping integrals."""
        m = self.model
        loc = fl.local
        r = fl.r
        shear = m.shear(fl)
        # the states own their rows: copies of the batch arrays, never views of arrays a solver reuses
        growth = self._growth_record(fl, np.asarray(gdot))
        r = r.copy()
        sigma_tt, sigma_zz = fl.sigma_rr + loc.tau[:, 0], fl.sigma_rr + loc.tau[:, 1]
        sigma_rr, p = fl.sigma_rr.copy(), fl.p.copy()
        B = len(r)
        # the scalars of every state, one row per quantity, as Python floats in one conversion
        t_all = np.broadcast_to(np.asarray(times, dtype=float), (B // len(times), len(times))).ravel()
        named = {"t": t_all, "p_i": loads.applied(fl.s)[0], "r_i": r[:, 0], "r_o": r[:, -1], "lam": fl.lam, "N": fl.N,
                 "thickness": r[:, -1] - r[:, 0], "energy": energy}
        named.update(zip(BOOK_NAMES, np.asarray(book, dtype=float).T))
        scalars = np.empty((len(named), B))
        scalars[:] = list(named.values())
        finite = np.isfinite(np.concatenate([scalars.T, r, sigma_rr, loc.tau.reshape(B, -1), shear, p,
                                             *growth.values()], axis=1)).all(axis=1)
        scalars = dict(zip(named, scalars.tolist()))
        layers = {layer.name: (r[:, sl.stop - 1] - r[:, sl.start]).tolist()
                  for layer, sl in zip(self.artery, m.grid.slices)}
        arrays = {"g": growth.pop("g"), "gdot": growth.pop("gdot"), "r": r, "sigma_rr": sigma_rr,
                  "sigma_tt": sigma_tt, "sigma_zz": sigma_zz, "sigma_tz": shear, "p": p, **growth}
        names = list(scalars) + list(arrays)
        rows = zip(*scalars.values(), *arrays.values(), strict=True)   # a 2-D array iterates over its rows
        out = []
        for k, (row, layer_row) in enumerate(zip(rows, zip(*layers.values(), strict=True), strict=True)):
            values = dict(zip(names, row))
            thick = dict(zip(layers, layer_row))
            if not finite[k]:
                t = values["t"]
                bad = [key for key, v in values.items() if not np.all(np.isfinite(v))]
                variant = f" in variant {k // len(times)}" if self.variants > 1 else ""
                raise SolverError(f"non-finite {', '.join(bad)} at t = {t:g}{variant}; the history up to the last "
                                  f"good state is kept", time=t, history=self.history,
                                  variants=[k // len(times)] if self.variants > 1 else None)
            out.append(State(values, thick, m, k // len(times)))
        return out

    def _growth_record(self, fl, gdot):
        """The growth fields of a batch of states (``(B, N)`` each, named as :func:`growth_fields`): ``g``,
        its rate and the driving force ``M`` (isotropic growth), or ``g = J_g^(1/3)`` and its rate, ``g_a``,
        their rates and the driving forces ``M_a = sigma_aa / g_a`` per direction (MODEL.md §11)."""
        kin = self.model.growth_kinematics
        q = fl.g
        if kin.isotropic:
            return {"g": q[:, 0].copy(), "gdot": gdot[:, 0].copy(), "M": fl.M[:, 0].copy()}
        J = kin.volume_ratio(q)
        g = np.cbrt(J)
        supply = (kin.log_derivatives(q)[0] * gdot).sum(axis=1)            # d ln J_g / dt
        out = {"g": g, "gdot": g * supply / 3.0}
        g3 = kin.diagonal(q)
        for k, a in enumerate(DIRECTIONS):
            out[f"g_{a}"] = g3[:, k].copy()
        for a in DIRECTIONS:                                                  # a direction that does not grow: 0
            out[f"gdot_{a}"] = gdot[:, kin.components.index(a)].copy() if a in kin.components else np.zeros_like(g)
        for k, a in enumerate(DIRECTIONS):
            out[f"M_{a}"] = fl.M_a[:, k].copy()
        return out

    def _record(self, states, step=-1):
        """Append batched states (variant-major) to each variant's history; returns the last of each."""
        per = len(states) // self.variants
        for k, state in enumerate(states):
            self.histories[k // per].append(state, self._segment, step)
        return self._one(states[per - 1::per])

    def _last_of(self, n):
        """Indices of the last state of each variant in a batch of ``V n`` states."""
        return np.arange(self.variants) * n + n - 1

    def _record_equilibria(self, times, t_mid):
        """Equilibria at ``times`` (one batched solve) with ``g`` as it is (no growth before onset).

        To the integration's residual, except where the last of them freezes the set point ``M_h`` or the
        wall force: those hold for the rest of the run, so they are solved to rounding."""
        m, k = self.model, len(times)
        loads = self._loads(times, t_mid)
        g = np.repeat(m.growth_of(self.u), k, axis=0)
        if self._last is not None and loads.feedback:    # the last equilibrium under a feedback from now on
            start = self._loads([self.t], t_mid)
            self._check_stable(m.constraint(self._last, start)[1], [self.t], start)
        laws, guess = self._laws(t_mid), self._tangent_guess(times, self._load_at(t_mid))
        frozen = {self.homeostatic_time, self.protocol.force_control_from}
        tol = m.EQUILIBRIUM_TOL if times[-1] in frozen else m.equilibrium_tol(self.rtol)
        fl = m.solve_many(g, loads, laws, guess, tol=tol, fallback=False)
        if fl is None:                        # past a limit point? name the largest reachable pressure
            if self.variants == 1:
                self.check_reachable(times[-1])
            fl = m.solve_many(g, loads, laws, guess, tol=tol, time=np.tile(times, self.variants))
        if loads.feedback:      # the feedback can turn the path back; without it, Part I as it was
            if self._last is not None:
                fl = self._follow_path(times, fl, loads, t_mid, laws, tol)
            self._check_stable(m.constraint(fl, loads)[1], times, loads)
        energy = TWO_PI * np.einsum("n,bn->b", m.grid.w, fl.local.W * fl.dvdR)
        if self._E0 is None:
            self._E0 = energy[::k].copy()
        book = np.zeros((len(g), N_BOOK))
        book[:, 0] = energy - np.repeat(self._E0, k)     # elastic loading: the external work is the energy stored
        last = self._record(self._states(times, fl, loads, np.zeros_like(g), energy, book))
        ends = self._last_of(k)
        self._last = fl.take(ends)
        self.guess = (self._last.s, self._last.lam)
        self.t = float(times[-1])
        self.q = book[ends]
        self._on_event(self.t, self._last)
        return last

    def _follow_path(self, times, fl, loads, t_mid, laws, tol):
        """Under pressure feedback, equilibria solved together from the last one may have jumped to another
        branch near a limit point (MODEL.md §13). From the last equilibrium the path is followed to each
        sample: a load step that moves ``ln r_i`` by more than ``2 PATH_STEP`` or ``ln lam`` by more than
        :data:`PATH_STEP` is halved, each step solved from the state before it, and the samples are the
        states so reached. A path that cannot go on with a step of 1e-9 of the interval has reached a
        limit point: the run stops (NoEquilibriumError) instead of jumping silently. Returns the fields."""
        m, k, V = self.model, len(times), self.variants
        g = m.growth_of(self.u)

        def far(a, b):
            return (np.abs(np.log(b.s / a.s)) > 2 * PATH_STEP) | (np.abs(np.log(b.lam / a.lam)) > PATH_STEP)

        a, t_a, moved = self._last, self.t, False
        s, lam, shortest = fl.s.copy(), fl.lam.copy(), 1e-9 * (times[-1] - self.t)
        for j, t in enumerate(times):
            rows = np.arange(V) * k + j
            b = fl.take(rows)
            if not far(a, b).any():
                a, t_a = b, t
                continue
            step = t - t_a
            while t_a < t:
                t_b = min(t, t_a + step)
                c = m.solve_many(g, self._loads([t_b], t_mid), laws, (a.s, a.lam), tol=tol, fallback=False)
                if c is not None and not far(a, c).any():
                    a, t_a, step = c, t_b, 2 * step
                    continue
                step *= 0.5
                if step < shortest:
                    raise NoEquilibriumError(
                        f"no equilibrium near the path beyond t = {t_a:.9g} (r_i = {np.sqrt(a.s).max():.5g} mm): the "
                        "pressure-radius curve under the pressure feedback has a limit point there (MODEL.md §13); "
                        "the lumen would snap to another branch, which a quasi-static run does not follow",
                        time=t_a, history=self.history)
            s[rows], lam[rows], moved = a.s, a.lam, True
        if not moved:
            return fl
        g = np.repeat(g, k, axis=0)
        return m.solve_many(g, loads, laws, (s, lam), tol=tol, time=np.tile(times, V))

    def _tangent_guess(self, times, load_at):
        """``(s, lam)`` of every variant at ``times`` (variant-major) along the tangent of the
        equilibrium path at the last equilibrium."""
        s0, lam0 = (np.repeat(a, len(times)) for a in self.guess)
        guess = s0, lam0
        if self._last is not None:
            _, h_y, _, h_t, _ = self.model.constraint(self._last, load_at(self.t))
            dydt = -np.einsum("vij,vj->vi", _inverse(h_y), h_t)
            dt = np.tile(np.asarray(times, dtype=float) - self.t, self.variants)
            rate = np.repeat(dydt, len(times), axis=0)
            trial = (s0 + dt * rate[:, 0], lam0 + dt * rate[:, 1] if rate.shape[1] > 1 else lam0)
            if np.all(trial[0] > 0) and np.all(trial[1] > 0):
                guess = trial
        return guess

    def _on_event(self, t, fl):
        """At the homeostatic time the set point ``M_h`` (V, N) is frozen, at ``force_control_from`` the wall
        force, at the feedback time the inner radius the pressure refers to (MODEL.md §13)."""
        if t == self.homeostatic_time and self.M_h is None:
            self.M_h = fl.M.copy()
        fc = self.protocol.force_control_from
        if fc is not None and t == fc and self.N_frozen is None:
            self.N_frozen = fl.N.copy()
        if t == self.feedback_time and self.r_frozen is None:
            self.r_frozen = np.sqrt(fl.s).copy()
        if t == self.onset_time and self.r_onset is None:
            self.r_onset = np.sqrt(fl.s).copy()

    # ------------------------------------------------------------------ stepping
    def _target(self, t, key):
        """``t`` as a time to go to: a finite number, not before the current time."""
        t = check_number(t, key)
        if t < self.t:
            raise InvalidInputError(f"{key} = {t:g} is before the current time t = {self.t:g}: a simulation runs "
                                    "forward only (make a new Simulation to start again)", key=key)
        return t

    def step(self, t_end):
        """Take one accepted step towards ``t_end``; returns the new :class:`State` (None at the end)."""
        t_end = self._target(t_end, "t_end")
        if self.t >= t_end:
            return None
        start = _time.perf_counter()
        try:
            events = self.events(t_end)
            t_next = next(t for t in events if t > self.t)
            if self.t < self.onset_time:          # equilibria only, all samples of the interval at once
                t_prev = max(t for t in events if t <= self.t)
                k = max(1, self.pre_onset_samples)
                times = [t for t in t_prev + (t_next - t_prev) * np.arange(1, k + 1) / k if t > self.t]
                times[-1] = t_next
                self._segment += 1
                state = self._record_equilibria(times, 0.5 * (t_prev + t_next))
            else:
                state = self._integrate_step(t_next)
        except BiogrowthError as err:
            if getattr(err, "history", None) is None:   # every error of a run keeps what it computed
                err.history = self.history
            if getattr(err, "time", None) is None:
                err.time = self.t
            raise
        except (ArithmeticError, np.linalg.LinAlgError) as err:
            self._solver = None
            raise SolverError(f"the numerics failed after t = {self.t:g} ({type(err).__name__}: {err}); the "
                              "history up to there is kept (try a smaller rtol or milder parameters)",
                              time=self.t, history=self.history) from err
        finally:
            self.wall_time += _time.perf_counter() - start
        self.steps += 1
        return state

    def _integrate_step(self, t_next):
        m, n = self.model, self.model.n_dof
        if self.method == "collocation":
            return self._collocation_step(t_next)
        if self._solver is None:
            self._system = self._growth_system(t_next)
            y0 = np.concatenate([self.u[0], self.q[0]])
            # the bookkeeping's scale: the stored energy, or for a wall that stores (almost) none, the energy
            # of changing its radius by a few percent (pi s^2 |dP/ds| 1e-3): never the rounding of zero
            fl = self._last
            escale = max(abs(self.history["energy"][-1]), 1e-3 * np.pi * float(fl.s[0] ** 2 * abs(fl.P_y[0, 0])))
            atol = np.concatenate([np.full(n, self.rtol), np.full(N_BOOK, 1e-3 * self.rtol * escale)])
            kwargs = dict(rtol=self.rtol, atol=atol)
            if self.method in IMPLICIT:
                kwargs["jac"] = self._system.jac
            self._solver = METHODS[self.method](self._system.fun, self.t, y0, t_next, **kwargs)
            self._segment += 1
        solver = self._solver
        if self.steps >= self.max_steps:
            raise SolverError(f"the step limit max_steps = {self.max_steps} was reached at t = {self.t:g} "
                              f"({self.method}); the problem is stiff for this method: use method='collocation' "
                              f"(the default), 'BDF' or 'Radau'", time=self.t, history=self.history)
        try:
            message = solver.step()
        except BiogrowthError as err:            # an explicit method's trial states may be far from any equilibrium
            if self.method not in IMPLICIT:
                err.args = (f"{err.args[0]}; {self.method} is explicit and the growth equation is stiff: its trial "
                            f"states can leave the physical range (use method='collocation', the default, or "
                            f"'BDF'/'Radau')",) + err.args[1:]
            raise
        if solver.status == "failed":
            self._solver = None
            raise SolverError(f"time integration failed at t = {solver.t:g}: {message}; the history up "
                              f"to there is kept (try a smaller rtol or an implicit method: 'collocation', 'BDF', 'Radau')",
                              time=solver.t, history=self.history)
        self.t = float(solver.t)
        self.u = solver.y[None, :n].copy()
        self.q = solver.y[None, n:].copy()
        rates = self._system.rates(self.u[0], self.t)
        fl = _batch(rates.fields)
        self._check_stable(rates.h_y[None], [self.t], lambda: self._system.load_at(self.t))
        self._check_runaway(fl, rates.h_y[None], rates.h_scale[None], [self.t])
        state = self._record(self._states([self.t], fl, self._system.load_at(self.t), rates.gdot[None],
                                          [rates.energy], self.q))
        self._accepted(fl, [0], solver.status == "finished", t_next)
        return state

    def _check_stable(self, h_y, times, loads):
        """Equilibria past a limit point are not followed: a negative stiffness (:meth:`Model.stiffness`) at
        any of the batched states (variant-major, each variant at ``times``) stops the run with the history
        kept; ``loads`` (or a function giving them) name the cause."""
        radial, axial = Model.stiffness(h_y)
        bad = (radial <= 0) | (axial <= 0)
        if not bad.any():
            return
        loads = loads() if callable(loads) else loads
        k = int(np.flatnonzero(bad)[0])
        t = float(times[k % len(times)])
        variant = f" (variant {k // len(times)})" if self.variants > 1 else ""
        cause = (f"the pressure, following the lumen as (r_i / r_i(t_f))^{float(loads.exponent[k]):g}, rises faster "
                 "with r_i than the wall resists it" if loads.feedback and loads.exponent[k] != 0 else
                 "the wall's radial stiffness under this load is negative")
        raise NoEquilibriumError(f"no stable equilibrium at t = {t:g}{variant}: {cause} (past a limit point of the "
                                 f"pressure-radius curve, MODEL.md §13); the lumen would snap open. The history up "
                                 f"to there is kept", time=t, history=self.history)

    def _check_runaway(self, fl, h_y, h_scale, times):
        """Growth that ran away (MODEL.md §13): ``r_i`` beyond :data:`RUNAWAY_FACTOR` times its value at onset
        in a stiff wall (:data:`RUNAWAY_STIFFNESS`), at any of the batched states of a step (variant-major,
        each variant at ``times``; constraint Jacobian ``h_y``, scales ``h_scale``), stops the run before
        they are recorded (the history up to the last step is kept), with the rate at which it still grows."""
        per = len(times)
        onset = np.sqrt(fl.s[::per]) if self.r_onset is None else self.r_onset
        r_i = fl.r[:, 0]
        far = ~(r_i <= RUNAWAY_FACTOR * np.repeat(onset, per))        # NaN too
        if not far.any():
            return
        far &= Model.stiffness(h_y)[0] * fl.s >= RUNAWAY_STIFFNESS * h_scale[:, 0]
        if not far.any():
            return
        k = int(np.flatnonzero(far)[0])
        v, t = k // per, float(times[k % per])
        h = self.histories[v]
        rate = ""
        if len(h) >= 2 and h.t[-1] > h.t[-2]:
            rate = (f", growing at d ln r_i/dt = {np.log(h['r_i'][-1] / h['r_i'][-2]) / (h.t[-1] - h.t[-2]):.3g} "
                    f"at t = {h.t[-1]:g}")
        variant = f" in variant {v}" if self.variants > 1 else ""
        raise GrowthRunawayError(
            f"growth ran away{variant} by t = {t:g}: r_i = {r_i[k]:.4g} mm, more than {RUNAWAY_FACTOR:g} times its "
            f"{onset[v]:.4g} mm at onset{rate}; past a fold of the grown steady states there is none to settle in "
            f"(MODEL.md §13; biogrowth continue locates folds and escapes). The history up to t = {h.t[-1]:g} is kept",
            time=t, history=h, variants=[v] if self.variants > 1 else None, quantity="r_i")

    def _accepted(self, fl, ends, finished, t_next):
        """After an accepted step: the equilibria ``ends`` of its batched fields ``fl`` (the last of each
        variant) guess the next ones; at the end of the interval the integrator restarts and the event
        at ``t_next`` acts. A growth factor that ran away stops the run (:meth:`_check_growth_factors`)."""
        self._check_growth_factors()
        self.guess = (fl.s[ends], fl.lam[ends])
        if finished:
            self._solver = None
            self.t = t_next
            self._on_event(t_next, fl.take(ends))

    #: a growth factor outside this range has run away (MODEL.md §11): 1/100 or 100 times the initial size
    RUNAWAY = (1e-2, 1e2)

    def _outside_bounds(self, u):
        """Where a growth unknown of the states ``u`` (V, n_dof) lies outside :data:`RUNAWAY`: ``(variant, text)``
        for the worst one (``"g_r at R = 0.71 mm (layer 'media') fell to 0.008 (collapsing towards 0)"``), or None."""
        q = self.model.growth_of(u)                      # (V, m, N)
        lo, hi = self.RUNAWAY
        bad = (q < lo) | (q > hi)
        if not bad.any():
            return None
        v, k, j = np.unravel_index(int(np.argmax(np.where(bad, np.abs(np.log(q)), -np.inf))), q.shape)
        kin, grid = self.model.growth_kinematics, self.model.grid
        name = "g" if kin.isotropic else f"g_{kin.components[k]}"
        layer = self.artery.layers[int(grid.layer_of_node[j])].name
        how = f"fell to {q[v, k, j]:.3g} (collapsing towards 0)" if q[v, k, j] < lo else \
            f"rose to {q[v, k, j]:.3g} (growing without bound)"
        return int(v), name, f"{name} at R = {grid.R[j]:.4g} mm (layer {layer!r}) {how}"

    def _check_growth_factors(self):
        """A growth unknown that collapsed towards 0 or grew without bound (outside :data:`RUNAWAY`) ends
        the run with a :class:`GrowthRunawayError`: there is no bounded grown state to approach
        (MODEL.md §11's collapsing radial growth at the inner wall, §13's runaway past a fold)."""
        bad = self._outside_bounds(self.u)
        if bad is None:
            return
        v, name, text = bad
        variant = f" in variant {v}" if self.variants > 1 else ""
        raise GrowthRunawayError(
            f"growth ran away at t = {self.t:g}{variant}: {text}; the growth law has no bounded grown state here "
            f"(e.g. MODEL.md §11: the radial growth at the inner wall collapses when kappa_g of r is below a "
            f"critical value)", time=self.t, history=self.history, variants=[v] if self.variants > 1 else None,
            quantity=name)

    def _growth_system(self, t_next):
        """The growth equation on the interval from the current time to the event ``t_next``."""
        if self.M_h is None:
            raise InvalidInputError("the homeostatic set point is not known: homeostatic_time was not reached")
        t_mid = 0.5 * (self.t + t_next)
        return GrowthSystem(self.model, self._laws(t_mid), self._load_at(t_mid), self.M_h,
                            (self.guess[0][0], self.guess[1][0]), tol=Model.equilibrium_tol(self.rtol))

    def _unknowns(self, system, t, u, guess):
        """The equilibrium unknowns ``y`` (V, ny) of the states ``u`` (V, n_dof) at ``t``, from ``guess``."""
        m = self.model
        g = m.growth_of(u)
        system.check_growth(g, t)
        loads = system.loads([t])
        fl = m.solve_many(g, loads, system.growth, guess, tol=system.tol or m.EQUILIBRIUM_TOL,
                          time=np.full(self.variants, t))
        return system.unknowns(fl.s, fl.lam, loads.mode)

    def _start(self, system):
        """The equilibrium unknowns at the start of a growth interval, and the rates there with their
        Jacobian: the last equilibrium is checked by one evaluation and solved afresh only if the event
        moved it (a law whose energy depends on the deformation changed, say); then the rates are None."""
        system.check_growth(self.model.growth_of(self.u), self.t)
        s, lam = self.guess
        y = system.unknowns(s, lam, system.loads([self.t]).mode)
        r = system.evaluate(self.u, y, [self.t], jac=True)
        self._check_stable(r.h_y, [self.t], lambda: system.loads([self.t]))
        dx, dl = Model._newton_step(r.h, r.h_y, s)
        if Model.converged(r.h, r.h_scale, dx, dl, r.fields.lam, system.tol or Model.EQUILIBRIUM_TOL).all():
            return y, r
        return self._unknowns(system, self.t, self.u, self.guess), None

    def _collocation_step(self, t_next):
        """One step of :class:`Collocation`: all its stages are recorded (its polynomial is the dense output)."""
        if self._solver is None:
            self._system = system = self._growth_system(t_next)
            y0, start = self._start(system)
            self._solver = Collocation(system, self.t, self.u, y0, self.q, t_next, self.rtol, start=start)
            self._segment += 1
        solver = self._solver
        if self.steps >= self.max_steps:
            raise SolverError(f"the step limit max_steps = {self.max_steps} was reached at t = {self.t:g} "
                              f"({self.method})", time=self.t, history=self.history)
        start = (self.t, self.u, solver.y.copy(), self.q)
        step = solver.step()
        rates, k = step.rates, len(step.times)
        self._check_stable(rates.h_y, step.times, step.loads)
        self._check_runaway(rates.fields, rates.h_y, rates.h_scale, step.times)
        self._step_id += 1
        states = self._states(step.times, rates.fields, step.loads, rates.gdot, rates.energy,
                              step.q.reshape(self.variants * k, -1))
        outputs = [t for t in self.output_times if start[0] < t < step.times[-1] and self._dense(t)
                   and t not in step.times]
        if outputs:
            states = self._with_outputs(states, step, start, outputs)
        state = self._record(states, self._step_id)
        self.t, self.u, self.q = solver.t, solver.u.copy(), solver.q.copy()
        self._accepted(rates.fields, self._last_of(k), solver.status == "finished", t_next)
        return state

    def _with_outputs(self, states, step, start, outputs):
        """The stage states of a collocation ``step`` (variant-major) with the states at the output times
        inside it put in their places: ``u`` and the bookkeeping from the step's collocation polynomial
        through its ``start`` ``(t0, u0, y0, q0)`` and its stages (the dense output, within the step's
        tolerance), the equilibrium solved there from the polynomial's ``y``, and the rates at that state."""
        m, system, V, k = self.model, self._system, self.variants, len(step.times)
        t0, u0, y0, q0 = start
        times = np.asarray(outputs, dtype=float)
        weights = lagrange(np.concatenate([[t0], step.times]), times)            # (outputs, 1 + stages)

        def dense(a0, stages):                        # (V, ...) and (V, k, ...) -> (V len(times), ...)
            both = np.concatenate([a0[:, None], stages], axis=1)
            return np.einsum("oj,vj...->vo...", weights, both).reshape((V * len(times),) + a0.shape[1:])

        u, y, book = dense(u0, step.U), dense(y0, step.Y), dense(q0, step.q)
        system.check_growth(m.growth_of(u), float(times[0]))
        loads = system.loads(times)
        fl = m.solve_many(m.growth_of(u), loads, system.growth, (y[:, 0], y[:, -1]),
                          tol=system.tol or m.EQUILIBRIUM_TOL, time=np.tile(times, V))
        r = system.evaluate(u, system.unknowns(fl.s, fl.lam, loads.mode), times, loads=loads)
        extra = self._states(times, r.fields, loads, r.gdot, r.energy, book)
        per = len(times)
        out = []
        for v in range(V):                            # in time order within each variant
            mine = states[v * k:(v + 1) * k] + extra[v * per:(v + 1) * per]
            out.extend(sorted(mine, key=lambda st: st.t))
        return out

    def advance(self, t):
        """Integrate exactly to ``t`` (an event is placed there); returns the state at ``t``."""
        t = self._target(t, "t")
        if t not in self.output_times:
            self.output_times = sorted(self.output_times + [t])
            for h in self.histories:
                h.meta["output_times"] = self.output_times
        if t not in self._stops:
            self._stops.add(t)
            self._solver = None          # restart exactly from the last accepted state
        while self.t < t:
            self.step(t)
        return self._one([h.state(len(h) - 1) for h in self.histories])

    def iterate(self, t_end):
        """Yield every accepted state up to ``t_end`` (checked when called, before the first step)."""
        t_end = self._target(t_end, "t_end")

        def states():
            while self.t < t_end:
                yield self.step(t_end)
        return states()

    def check_reachable(self, t_end):
        """Before any time is spent: the highest pressure before onset must admit an equilibrium.

        Solves the ungrown tube at that pressure (under stretch control, where the axial
        condition is known in advance); beyond the limit point this raises
        :class:`NoEquilibriumError` naming the requested and the largest reachable pressure.
        The pre-onset equilibria call it when their batched Newton does not converge.
        """
        if self.protocol.mode != "stretch":
            return
        horizon = min(float(t_end), self.onset_time)
        for later in (self.protocol.force_control_from, self.feedback_time):
            if later is not None:                # after it the held force / the feedback's radius is not known yet
                horizon = min(horizon, later)
        times = [t for t in self.protocol.pressure.breakpoints if 0.0 <= t <= horizon] + [horizon]
        t_peak = max(times, key=self.protocol.pressure)
        load = self.protocol.load(t_peak, t_peak)
        s, lam = self._tangent_guess([t_peak], lambda t: Loads.of([self.protocol.load(t, 0.5 * t_peak)]))
        self.model.solve(self.model.growth_of(self.u[0]), load, self._laws(t_peak), (s[0], lam[0]), "none", time=t_peak)

    def run(self, t_end):
        """Run to ``t_end`` and return the :class:`History` (a list of them, one per variant, for a batch)."""
        for _ in self.iterate(self._target(t_end, "t_end")):
            pass
        for h in self.histories:
            h.meta.update(steps=self.steps, wall_s=self.wall_time)
        return self._one(self.histories)

    # ------------------------------------------------------------------ steady state
    def steady_state(self, t=None, guess=None) -> State:
        """The grown equilibrium ``M - M_h - dpsi/dg + div = 0`` under the load at ``t``, by Newton.

        ``t`` defaults to the current time once past onset; the set point ``M_h`` (and a frozen wall force,
        the feedback's inner radius) must be known, i.e. the simulation must have passed
        ``homeostatic_time`` (and ``force_control_from``, the feedback time); if not, a copy is advanced
        there first (no growth before onset). ``guess``: ``g`` per degree of freedom (default: the current one).
        """
        system, t, _, _, r = self.steady_solution(t, guess)
        return self.steady_state_of(system, r, t)

    def steady_state_of(self, system, rates, t):
        """The :class:`State` (one per variant) of steady ``rates`` of ``system`` at ``t``, as
        :meth:`steady_state` returns it: no history behind it, so its bookkeeping integrals are zero
        (and its stored energy too where ``rates`` do not carry it)."""
        energy = np.zeros(self.variants) if rates.energy is None else rates.energy
        return self._one(self._states([t], rates.fields, system.loads([t]), rates.gdot, energy,
                                      np.zeros((self.variants, N_BOOK))))

    def freeze(self, guess=None):
        """Freeze what the run freezes before onset -- ``M_h`` at the homeostatic time, the wall force at
        ``force_control_from``, ``r_i`` at the feedback time -- from equilibria solved directly at those
        times, in time order, from ``guess = (s, lam)`` per variant (default: the current). Nothing has
        grown before onset, so each depends only on the load there: the values are the run's (to the
        equilibrium's tolerance). Nothing is recorded and the time does not move; for the steady states
        of many variants (:mod:`biogrowth.studies.continuation`). Returns the ``(s, lam)`` solved at the
        last of the times (the next ``guess``)."""
        m = self.model
        fc = self.protocol.force_control_from
        times = sorted({t for t in (self.homeostatic_time, fc, self.feedback_time) if t is not None})
        s, lam = self.guess if guess is None else guess
        g = m.growth_of(self.u)
        for t in times:
            before = t - 1e-9 * (1.0 + t)          # the load as the interval ending at t has it
            fl = m.solve_many(g, self._loads([t], before), self._laws(before), (s, lam), tol=m.EQUILIBRIUM_TOL,
                              time=np.full(self.variants, t))
            self._on_event(t, fl)
            s, lam = fl.s, fl.lam
        return s, lam

    def steady_system(self, t) -> GrowthSystem:
        """The growth equation under the load at ``t`` (laws and axial mode as they hold just after it), with
        what is frozen before onset known: from this simulation, or from a copy advanced there."""
        frozen = {"homeostatic_time": (self.homeostatic_time, self.M_h),
                  "force_control_from": (self.protocol.force_control_from, self.N_frozen),
                  "the pressure feedback's time": (self.feedback_time, self.r_frozen)}
        times = {what: t_k for what, (t_k, _) in frozen.items() if t_k is not None}
        probe = Simulation(self.arteries, self.protocols, homeostatic_time=self.homeostatic_time,
                           onset_time=self.onset_time, nodes_per_layer=self.model.nodes_per_layer,
                           rtol=self.rtol, method=self.method, directions=self.growth_kinematics) if any(
            value is None for t_k, value in frozen.values() if t_k is not None) else self
        if probe is not self:
            late = [what for what, t_k in times.items() if t_k > self.onset_time]
            if late:
                raise InvalidInputError(f"the steady state needs what is frozen at {late[0]} (t = {times[late[0]]:g}), "
                                        "which is after onset: run the simulation past it first")
            probe.advance(max(times.values()))
        after = t + 1e-12          # laws and axial mode as they hold just after t
        return GrowthSystem(self.model, self._laws(after), probe._load_at(after), probe.M_h,
                            (self.guess[0][0], self.guess[1][0]))

    def steady_solution(self, t=None, guess=None, jac=False):
        """The steady state as the solver sees it: ``(system, t, u, y, rates)`` -- the growth equation
        (:meth:`steady_system`), the time of the load, the degrees of freedom ``u`` (V, n_dof), the
        equilibrium unknowns ``y`` and the :class:`~biogrowth.evolution.Rates` there (with the
        Jacobian if ``jac``: :mod:`biogrowth.linear_stability`)."""
        if t is None and self.t < self.onset_time:
            raise InvalidInputError("steady_state() needs the time of the load (t=...) until the "
                                    "simulation has run past onset_time")
        t = self.t if t is None else check_number(t, "t", ge=0)
        system = self.steady_system(t)
        last = self._steady_last if self._steady_last is not None and self._steady_last[0] == t else None
        y = None
        if guess is None:          # from the current state, or from the steady state last solved at t
            u, y = (last[1].copy(), last[2].copy()) if last is not None else (self.u.copy(), None)
        else:
            try:
                u = np.array(plain(guess), dtype=float, ndmin=2)
            except (TypeError, ValueError, OverflowError):
                u = np.zeros((0, 0))                 # refused below, as any shape but the right one
            if u.ndim != 2 or u.shape[1:] != (self.model.n_dof,) or len(u) not in (1, self.variants):
                raise InvalidInputError(f"steady_state guess must hold {self.model.n_dof} values of g (one per "
                                        f"degree of freedom){' per variant' if self.variants > 1 else ''}; got "
                                        f"shape {np.shape(guess)}", key="guess")
            if not (np.isfinite(u).all() and (u > 0).all()):
                raise InvalidInputError(f"steady_state guess must hold finite, positive values of g; got "
                                        f"{short_repr(guess)}", key="guess")
            u = np.repeat(u, self.variants // len(u), axis=0)
        if y is None:
            y = self._unknowns(system, t, u, self.guess)
        u, y, r = self._steady_newton(system, t, u, y, jac=jac)
        bad = self._outside_bounds(u)
        if bad is not None:                    # a root of the equations, but no bounded grown state (MODEL.md §11)
            v, _, text = bad
            variant = f" of variant {v}" if self.variants > 1 else ""
            raise SolverError(f"the steady state{variant} at t = {t:g} is not a grown state: {text}, outside "
                              f"[{self.RUNAWAY[0]:g}, {self.RUNAWAY[1]:g}]; growth runs away there (MODEL.md §11, §13)",
                              time=t, variants=[v] if self.variants > 1 else None)
        self._steady_last = (t, u.copy(), y.copy())
        return system, t, u, y, r

    def _steady_newton(self, system, t, u, y, maxiter=100, jac=False):
        """Newton on ``udot(u, y) = 0`` and the equilibrium ``h(u, y) = 0`` together, for every variant.

        The step eliminates the equilibrium to first order (as in :mod:`biogrowth.collocation`):
        ``J du = -(udot - udot_y h_y^-1 h)`` with ``J`` the exact Jacobian along the constraint, then
        ``dy = -h_y^-1 (h + h_u du)``; each variant's step is halved until its corrected rate falls.
        Returns ``(u, y, rates)`` at the solution (the rates with their Jacobian if ``jac``). Where that stalls
        (far from the grown state: anisotropic growth moves ``g_t`` by tens of per cent), the same iteration
        follows pseudo-time from the guess instead (:meth:`_steady_iterate`).
        """
        try:
            return self._steady_iterate(system, t, u, y, maxiter, jac, transient=False)
        except SolverError as stalled:
            try:
                return self._steady_iterate(system, t, u, y, 4 * maxiter, jac, transient=True)
            except SolverError:
                raise stalled from None

    def _steady_iterate(self, system, t, u, y, maxiter, jac, transient):
        """The iteration of :meth:`_steady_newton`. With ``transient``: pseudo-transient continuation,
        implicit Euler steps ``(I/delta - J) du = udot`` of a pseudo-time step ``delta`` that grows as the
        rate falls (``delta <- delta |udot_old| / |udot_new|``, switched evolution relaxation) and shrinks
        where a step leaves the physical range: it follows the growth law's own descent to a stable grown
        state and becomes Newton's iteration (``delta -> inf``) near it."""
        loads = system.loads([t])
        tol = self.model.EQUILIBRIUM_TOL

        def at(u, y):
            r = system.evaluate(u, y, [t], jac=True, loads=loads, complete=False)
            h_inv = _inverse(r.h_y)
            corr = np.einsum("bij,bj->bi", h_inv, r.h)
            rate = r.udot - np.einsum("bdk,bk->bd", r.udot_y, corr)
            return r, h_inv, corr, rate, np.linalg.norm(rate, axis=1)

        r, h_inv, corr, rate, norm = at(u, y)
        eye = np.eye(r.jac.shape[-1])
        delta = 1.0 / np.abs(r.jac).max(axis=(1, 2))        # the fastest growth time scale
        for _ in range(maxiter):
            done = (norm <= 1e-13 * (1 + np.abs(r.jac).max(axis=(1, 2)))) & Model.balanced(
                r.h, r.h_scale, corr, r.fields.s, r.fields.lam, tol)
            if done.all():
                break
            matrix = r.jac - eye / delta[:, None, None] if transient else r.jac
            du = -np.linalg.solve(matrix, rate[..., None])[..., 0]
            dy = -(corr + np.einsum("bij,bj->bi", h_inv, np.einsum("bkn,bn->bk", r.h_u, du)))
            step = np.where(done, 0.0, 1.0)
            while True:
                trial_u, trial_y = u + step[:, None] * du, y + step[:, None] * dy
                ok = np.all(trial_u > 0, axis=1) & np.all(trial_y > 0, axis=1)
                try:
                    trial = at(np.where(ok[:, None], trial_u, u), np.where(ok[:, None], trial_y, y)) if ok.any() else None
                except (BiogrowthError, FloatingPointError):
                    trial = None
                if transient:            # any physical state is accepted; the residual may rise for a while
                    better = ok & np.isfinite(trial[4]) if trial is not None else np.zeros_like(ok)
                else:
                    better = (ok & (trial[4] < (1 - 1e-4 * step) * norm)) if trial is not None else np.zeros_like(ok)
                if np.all(better | done):
                    break
                if transient:
                    delta = np.where(better | done, delta, 0.25 * delta)
                    du = np.where((better | done)[:, None], du, -np.linalg.solve(
                        r.jac - eye / delta[:, None, None], rate[..., None])[..., 0])
                    dy = -(corr + np.einsum("bij,bj->bi", h_inv, np.einsum("bkn,bn->bk", r.h_u, du)))
                    small = delta * np.abs(r.jac).max(axis=(1, 2)) < 1e-10
                else:
                    step = np.where(better | done, step, 0.5 * step)
                    small = step < 1e-10
                if np.any(small[~(better | done)]):
                    bad = [int(v) for v in np.flatnonzero(~(better | done))]
                    which = f" of variant(s) {bad}" if self.variants > 1 else ""
                    raise SolverError(f"the steady state{which} at t = {t:g} was not found (Newton stalled at "
                                      f"|gdot| = {float(np.max(norm[bad])):.3g}); try a guess closer to it (past a fold of the grown "
                                      f"steady states there is none, biogrowth.continuation locates folds; or growth "
                                      f"runs away, MODEL.md §11, §13)", time=t,
                                      variants=bad if self.variants > 1 else None)
            if transient:
                delta = np.minimum(delta * np.minimum(10.0, norm / np.maximum(trial[4], 1e-300)), 1e30)
            u, y = trial_u, trial_y
            r, h_inv, corr, rate, norm = trial
        else:
            raise SolverError(f"the steady state at t = {t:g} did not converge (growth may have no steady state "
                              f"there: it runs away, MODEL.md §11, §13)", time=t)
        return u, y, system.evaluate(u, y, [t], jac=jac, loads=loads)


#: node counts per layer tried by :func:`choose_nodes`, coarse to fine
NODE_LADDER = (6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64)


#: node counts chosen by :func:`choose_nodes`, by the scene's shape (:func:`_scene_key`): at most this many
NODE_CACHE_SIZE = 256
_node_cache: dict = {}


def _scene_key(artery, protocol, homeostatic_time, onset_time, t_end, rtol, directions):
    """What the node count of :func:`choose_nodes` depends on, as a hashable key: the layers (radii,
    eigenstrains, the laws' classes and parameters), the protocol, the times, ``rtol`` and the growth
    kinematics. A law's repr names its parameters (a user's law without them: its identity)."""
    layers = tuple((repr(sorted(layer_shape(layer).items())), type(layer.elastic), repr(layer.elastic),
                    type(layer.growth_energy), repr(layer.growth_energy), type(layer.dissipation),
                    repr(layer.dissipation)) for layer in artery)
    return (layers, repr(protocol.to_scene()), float(homeostatic_time), float(onset_time), float(t_end),
            float(rtol), repr(directions if directions is None or isinstance(directions, str) else
                              getattr(directions, "components", list(directions))))


def choose_nodes(artery, protocol, homeostatic_time, onset_time, t_end, rtol, directions=None) -> int:
    """A node count per layer whose spatial error is below ``rtol / 10``; remembered by the scene's shape
    (:func:`_scene_key`), so that a scene run again (a benchmark, a notebook cell, a study) does not
    solve its probes again.

    The error is estimated a posteriori on the grown steady state under the load at ``t_end``
    (or the equilibrium there, if nothing grows by then): with exponential convergence the
    change from one count to the next finer one bounds the error of the coarser; the finer one
    is returned, a margin for the transient, which the steady state does not probe. The probe
    quantities are ``g`` (each ``g_a`` with anisotropic growth) and the deformed radius at every layer
    boundary, where boundary layers of the gradient term sit (MODEL.md §6). A scene whose growth has no
    steady state (it runs away, MODEL.md §11) is resolved at onset instead.
    """
    key = _scene_key(artery, protocol, homeostatic_time, onset_time, t_end, rtol, directions)
    if key not in _node_cache:
        if len(_node_cache) >= NODE_CACHE_SIZE:
            _node_cache.pop(next(iter(_node_cache)))           # the oldest
        _node_cache[key] = _probe_nodes(artery, protocol, homeostatic_time, onset_time, t_end, rtol, directions)
    return _node_cache[key]


def _probe_nodes(artery, protocol, homeostatic_time, onset_time, t_end, rtol, directions):
    """:func:`choose_nodes` without its memory: the probes up the ladder."""
    previous, grows = None, t_end > onset_time
    ladder = [n for n in NODE_LADDER if n * len(artery) <= MAX_NODES]
    for n in ladder:
        sim = Simulation(artery, protocol, homeostatic_time=homeostatic_time, onset_time=onset_time,
                         nodes_per_layer=n, rtol=min(rtol, 1e-8), pre_onset_samples=1, directions=directions)
        state = None
        if grows:
            try:
                state = sim.steady_state(t_end)
            except SolverError:                # no grown steady state: probe the resolution at onset
                grows, previous = False, None
        if state is None:
            state = sim.advance(min(t_end, onset_time))
        ends = np.array([i for s in sim.model.grid.slices for i in (s.start, s.stop - 1)])
        probe = np.concatenate([state[name][ends] for name in ("g", "g_r", "g_t", "g_z", "r") if name in state.values])
        if previous is not None and np.max(np.abs(probe - previous) / np.abs(probe)) < 0.1 * rtol:
            return n
        previous = probe
    return ladder[-1]
