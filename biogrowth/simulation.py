"""The time-stepper: drives an :class:`Artery` under a :class:`Protocol` (MODEL.md §5-7).

Before ``onset_time`` nothing grows (``g = 1``): the states are equilibria at sample times
(solved together, one batched Newton per interval), no time integration. The homeostatic set
point ``M_h(R) = M(R, t_h)`` is frozen at ``homeostatic_time``. From onset the growth equation
(:mod:`biogrowth.evolution`) is integrated by an implicit, stiffly stable method with error
control -- by default Radau IIA collocation with the equilibrium as its algebraic constraint
(:mod:`biogrowth.collocation`) -- restarted exactly at every event: protocol kinks, parameter
steps, the switch to force control and the requested output times.
"""
from __future__ import annotations

import time as _time

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK23, RK45, Radau

from .artery import Artery
from .errors import BiogrowthError, InvalidInputError, SolverError, check_integer, check_number
from .collocation import Collocation
from .evolution import BOOK_NAMES, N_BOOK, GrowthSystem
from .history import History, State
from .mechanics import TWO_PI, Loads, Model, _batch
from .protocol import Protocol

#: time integrators by name. "collocation" (the default) is biogrowth's own Radau IIA collocation of the
#: growth DAE (stages and equilibrium in one Newton system, batched); the others are scipy's OdeSolver
#: classes on the ODE with the equilibrium solved inside the right-hand side (implicit ones get the exact
#: Jacobian). On the paper scenes the default takes 6-24x less time than BDF at the same rtol and nodes,
#: with errors of the same order, below rtol (docs/performance.md)
METHODS = {"collocation": Collocation, "Radau": Radau, "BDF": BDF, "LSODA": LSODA, "RK45": RK45, "RK23": RK23,
           "DOP853": DOP853}
IMPLICIT = {"collocation", "Radau", "BDF", "LSODA"}


class Simulation:
    """Growth of ``artery`` under ``protocol``.

    ``step()`` takes one accepted step, ``advance(t)`` goes exactly to ``t``, ``iterate(t_end)``
    yields each accepted :class:`State`, ``run(t_end)`` returns the :class:`History`, and
    ``steady_state()`` solves the grown equilibrium directly (MODEL.md §6).

    ``nodes_per_layer="auto"`` chooses the resolution from the scene and ``rtol``
    (:func:`choose_nodes`); ``end_time`` is then the time whose load it resolves.
    """

    def __init__(self, artery: Artery, protocol: Protocol, *, homeostatic_time: float,
                 onset_time: float, nodes_per_layer=16, rtol: float = 1e-8, method: str = "collocation",
                 output_times=(), pre_onset_samples: int = 10, end_time: float | None = None,
                 max_steps: int = 200_000):
        t_h = check_number(homeostatic_time, "homeostatic_time", ge=0)
        t_on = check_number(onset_time, "onset_time", ge=0)
        if not t_h <= t_on:
            raise InvalidInputError(
                f"growth times must satisfy 0 <= homeostatic_time <= onset_time; got {t_h}, {t_on}")
        if method not in METHODS:
            raise InvalidInputError(f"method must be one of {sorted(METHODS)}; got {method!r}")
        rtol = check_number(rtol, "rtol", ge=1e-14, lt=1)
        if not isinstance(nodes_per_layer, str):          # 'auto' is checked below
            counts = [nodes_per_layer] * len(artery) if np.ndim(nodes_per_layer) == 0 else list(nodes_per_layer)
            if len(counts) != len(artery):
                raise InvalidInputError(f"nodes_per_layer lists {len(counts)} counts for {len(artery)} layer(s); "
                                        "give one per layer or a single number", key="nodes_per_layer")
            nodes_per_layer = [check_integer(n, "nodes_per_layer", lo=3, hi=200) for n in counts]
        if len(output_times) > 10_000:
            raise InvalidInputError(f"output_times holds {len(output_times)} times; at most 10000",
                                    key="output_times")
        output_times = [check_number(t, "output_times", ge=0) for t in output_times]
        self.artery, self.protocol = artery, protocol
        self.homeostatic_time, self.onset_time = t_h, t_on
        self.rtol, self.method = float(rtol), method
        self.output_times = sorted(float(t) for t in output_times)
        self.pre_onset_samples = int(pre_onset_samples)
        self.max_steps = int(max_steps)
        self.end_time = None if end_time is None else float(end_time)
        if isinstance(nodes_per_layer, str):
            if nodes_per_layer != "auto":
                raise InvalidInputError(f"nodes_per_layer must be a count, a list of counts or 'auto'; "
                                        f"got {nodes_per_layer!r}")
            nodes_per_layer = choose_nodes(artery, protocol, t_h, t_on, self.end_time or t_on, self.rtol)
        self.model = Model(artery, nodes_per_layer)
        m = self.model
        self.history = History(m.grid.R, [layer.name for layer in artery], m.grid.slices,
                               meta={"method": method, "rtol": rtol, "nodes_per_layer": m.nodes_per_layer,
                                     "output_times": self.output_times})
        self.t = 0.0
        self.u = np.ones(m.n_dof)
        self.q = np.zeros(N_BOOK)
        self.guess = (artery.inner_radius ** 2, 1.0)
        self.M_h = None
        self.N_frozen = None
        self.steps = 0
        self.wall_time = 0.0
        self._solver = None
        self._system = None
        self._segment = 0
        self._step_id = -1
        self._last = None               # fields (with derivatives in y) of the last equilibrium before onset
        self._E0 = None
        self._record_equilibria([0.0], 0.0)

    # ------------------------------------------------------------------ events and loads
    def events(self, t_end):
        times = {0.0, self.homeostatic_time, self.onset_time, float(t_end)}
        times |= set(self.protocol.breakpoints) | set(self.output_times)
        for layer in self.artery:
            times |= set(layer.growth_energy.breakpoints())
        return sorted(t for t in times if 0.0 <= t <= t_end)

    def _laws(self, t_mid):
        return [layer.growth_energy.frozen(t_mid) for layer in self.artery]

    def _load_at(self, t_mid):
        return lambda t: self.protocol.load(t, t_mid, self.N_frozen)

    # ------------------------------------------------------------------ recording
    def _states(self, times, fl, loads, gdot, energy, book):
        """The :class:`State` at each of ``times`` from batched fields; ``book`` are the bookkeeping integrals."""
        m = self.model
        loc = fl.local
        r = fl.r
        shear = m.shear(fl)
        # the states own their rows: copies of the batch arrays, never views of arrays a solver reuses
        g, gdot, r = fl.g.copy(), np.array(gdot), r.copy()
        sigma_tt, sigma_zz = fl.sigma_rr + loc.tau[:, 0], fl.sigma_rr + loc.tau[:, 1]
        sigma_rr, p, M = fl.sigma_rr.copy(), fl.p.copy(), fl.M.copy()
        finite = np.isfinite(np.sum(r, 1) + fl.sigma_rr.sum(1) + loc.tau.sum((1, 2)) + shear.sum(1) + fl.p.sum(1)
                             + fl.M.sum(1) + gdot.sum(1) + fl.g.sum(1) + fl.N + fl.lam + np.asarray(energy)
                             + np.sum(book, 1))
        out = []
        for k, t in enumerate(times):
            values = {
                "t": float(t), "p_i": float(loads.p_i[k]), "r_i": float(r[k, 0]), "r_o": float(r[k, -1]),
                "lam": float(fl.lam[k]), "N": float(fl.N[k]), "thickness": float(r[k, -1] - r[k, 0]),
                "energy": float(energy[k]),
                "g": g[k], "gdot": gdot[k], "r": r[k], "sigma_rr": sigma_rr[k],
                "sigma_tt": sigma_tt[k], "sigma_zz": sigma_zz[k], "sigma_tz": shear[k], "p": p[k], "M": M[k],
            }
            for name, value in zip(BOOK_NAMES, book[k]):
                values[name] = float(value)
            thick = {layer.name: float(r[k, s.stop - 1] - r[k, s.start]) for layer, s in zip(self.artery, m.grid.slices)}
            if not finite[k]:
                bad = [key for key, v in values.items() if not np.all(np.isfinite(v))]
                raise SolverError(f"non-finite {', '.join(bad)} at t = {t:g}; the history up to the last "
                                  f"good state is kept", time=t, history=self.history)
            out.append(State(values, thick))
        return out

    def _state(self, t, fl, load, gdot, energy, book):
        """The :class:`State` at ``t`` from the fields of one state."""
        return self._states([t], _batch(fl), Loads.of([load]), gdot[None], [energy], np.asarray(book)[None])[0]

    def _record_equilibria(self, times, t_mid):
        """Equilibria at ``times`` (one batched solve) with ``g`` as it is (no growth before onset)."""
        m = self.model
        load_at = self._load_at(t_mid)
        loads = Loads.of([load_at(t) for t in times])
        g = np.repeat(self.u[m.dof][None], len(times), axis=0)
        laws, guess = self._laws(t_mid), self._tangent_guess(times, load_at)
        tol = m.equilibrium_tol(self.rtol)
        fl = m.solve_many(g, loads, laws, guess, tol=tol, fallback=False)
        if fl is None:                        # past a limit point? name the largest reachable pressure
            self.check_reachable(times[-1])
            fl = m.solve_many(g, loads, laws, guess, tol=tol, time=list(times))
        energy = TWO_PI * np.einsum("n,bn->b", m.grid.w, fl.local.W * fl.dvdR)
        if self._E0 is None:
            self._E0 = energy[0]
        book = np.zeros((len(times), N_BOOK))
        book[:, 0] = energy - self._E0       # elastic loading: the external work is the energy stored
        states = self._states(times, fl, loads, np.zeros_like(g), energy, book)
        for state in states:
            self.history.append(state, self._segment)
        last = fl.take(len(times) - 1)
        self._last = _batch(last)
        self.guess = (last.s, last.lam)
        self.t = float(times[-1])
        self.q = book[-1].copy()
        self._on_event(self.t, last)
        return states[-1]

    def _tangent_guess(self, times, load_at):
        """``(s, lam)`` at ``times`` along the tangent of the equilibrium path at the last equilibrium."""
        s0, lam0 = self.guess
        guess = np.full(len(times), s0), np.full(len(times), lam0)
        if self._last is not None:
            _, h_y, _, h_t, _ = self.model.constraint(self._last, Loads.of([load_at(self.t)]))
            dydt = -np.linalg.solve(h_y[0], h_t[0])
            dt = np.asarray(times, dtype=float) - self.t
            trial = (s0 + dt * dydt[0], lam0 + dt * dydt[1] if len(dydt) > 1 else guess[1])
            if np.all(trial[0] > 0) and np.all(trial[1] > 0):
                guess = trial
        return guess

    def _on_event(self, t, fl):
        if t == self.homeostatic_time and self.M_h is None:
            self.M_h = fl.M.copy()
        fc = self.protocol.force_control_from
        if fc is not None and t == fc and self.N_frozen is None:
            self.N_frozen = fl.N

    # ------------------------------------------------------------------ stepping
    def step(self, t_end):
        """Take one accepted step towards ``t_end``; returns the new :class:`State` (None at the end)."""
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
            y0 = np.concatenate([self.u, self.q])
            escale = max(abs(self.history["energy"][-1]), 1e-30)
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
        message = solver.step()
        if solver.status == "failed":
            self._solver = None
            raise SolverError(f"time integration failed at t = {solver.t:g}: {message}; the history up "
                              f"to there is kept (try a smaller rtol or an implicit method: 'collocation', 'BDF', 'Radau')",
                              time=solver.t, history=self.history)
        self.t = float(solver.t)
        self.u = solver.y[:n].copy()
        self.q = solver.y[n:].copy()
        rates = self._system.rates(self.u, self.t)
        self.guess = (rates.fields.s, rates.fields.lam)
        state = self._state(self.t, rates.fields, self._system.load_at(self.t), rates.gdot, rates.energy, self.q)
        self.history.append(state, self._segment)
        if solver.status == "finished":
            self._solver = None
            self.t = t_next
            self._on_event(t_next, rates.fields)
        return state

    def _growth_system(self, t_next):
        """The growth equation on the interval from the current time to the event ``t_next``."""
        if self.M_h is None:
            raise InvalidInputError("the homeostatic set point is not known: homeostatic_time was not reached")
        t_mid = 0.5 * (self.t + t_next)
        return GrowthSystem(self.model, self._laws(t_mid), self._load_at(t_mid), self.M_h, self.guess,
                            tol=Model.equilibrium_tol(self.rtol))

    def _collocation_step(self, t_next):
        """One step of :class:`Collocation`: all its stages are recorded (its polynomial is the dense output)."""
        if self._solver is None:
            self._system = system = self._growth_system(t_next)
            fl, load = system.equilibrium(self.u, self.t)
            self._solver = Collocation(system, self.t, self.u, system.unknowns(fl, load.mode), self.q, t_next,
                                       self.rtol)
            self._segment += 1
        solver = self._solver
        if self.steps >= self.max_steps:
            raise SolverError(f"the step limit max_steps = {self.max_steps} was reached at t = {self.t:g} "
                              f"({self.method})", time=self.t, history=self.history)
        step = solver.step()
        rates = step.rates
        states = self._states(step.times, rates.fields, step.loads, rates.gdot, rates.energy, step.q)
        self._step_id += 1
        for state in states:
            self.history.append(state, self._segment, self._step_id)
        self.t, self.u, self.q = solver.t, solver.u.copy(), solver.q.copy()
        last = rates.fields.take(len(step.times) - 1)
        self.guess = (last.s, last.lam)
        if solver.status == "finished":
            self._solver = None
            self.t = t_next
            self._on_event(t_next, last)
        return states[-1]

    def advance(self, t):
        """Integrate exactly to ``t`` (an event is placed there); returns the state at ``t``."""
        t = float(t)
        if t < self.t:
            raise InvalidInputError(f"cannot advance backwards from t = {self.t} to {t}")
        if t not in self.output_times:
            self.output_times = sorted(self.output_times + [t])
            self.history.meta["output_times"] = self.output_times
            self._solver = None          # restart exactly from the last accepted state
        while self.t < t:
            self.step(t)
        return self.history.state(len(self.history) - 1)

    def iterate(self, t_end):
        """Yield every accepted state up to ``t_end``."""
        while self.t < t_end:
            yield self.step(t_end)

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
        fc = self.protocol.force_control_from
        if fc is not None:                       # after it the held force is not known yet
            horizon = min(horizon, fc)
        times = [t for t in self.protocol.pressure.breakpoints if 0.0 <= t <= horizon] + [horizon]
        t_peak = max(times, key=self.protocol.pressure)
        load = self.protocol.load(t_peak, t_peak)
        s, lam = self._tangent_guess([t_peak], lambda t: self.protocol.load(t, 0.5 * t_peak))
        self.model.solve(self.u[self.model.dof], load, self._laws(t_peak), (s[0], lam[0]), "none", time=t_peak)

    def run(self, t_end) -> History:
        """Run to ``t_end`` and return the :class:`History`."""
        for _ in self.iterate(t_end):
            pass
        self.history.meta.update(steps=self.steps, wall_s=self.wall_time)
        return self.history

    # ------------------------------------------------------------------ steady state
    def steady_state(self, t=None, guess=None) -> State:
        """The grown equilibrium ``M - M_h - dpsi/dg + div = 0`` under the load at ``t``, by Newton.

        ``t`` defaults to the current time once past onset; the set point ``M_h`` (and a frozen wall force) must
        be known, i.e. the simulation must have passed ``homeostatic_time``
        (and ``force_control_from``); if not, it is advanced there first (no growth before onset).
        """
        if t is None and self.t < self.onset_time:
            raise InvalidInputError("steady_state() needs the time of the load (t=...) until the "
                                    "simulation has run past onset_time")
        t = self.t if t is None else float(t)
        need = [self.homeostatic_time]
        if self.protocol.force_control_from is not None:
            need.append(self.protocol.force_control_from)
        probe = Simulation(self.artery, self.protocol, homeostatic_time=self.homeostatic_time,
                           onset_time=self.onset_time, nodes_per_layer=self.model.nodes_per_layer,
                           rtol=self.rtol, method=self.method) if self.M_h is None or (
            len(need) > 1 and self.N_frozen is None) else self
        if probe is not self:
            if max(need) > self.onset_time:
                raise InvalidInputError("the steady state needs the wall force frozen at force_control_from, "
                                        "which is after onset: run the simulation past it first")
            probe.advance(max(need))
        after = t + 1e-12          # laws and axial mode as they hold just after t
        system = GrowthSystem(self.model, self._laws(after), lambda tt: self.protocol.load(
            tt, after, probe.N_frozen), probe.M_h, self.guess)
        u = (self.u if guess is None else np.asarray(guess, dtype=float)).copy()
        r = system.rates(u, t, jac=True)
        norm = np.linalg.norm(r.udot)
        for _ in range(100):
            if norm <= 1e-13 * (1 + np.abs(r.jac).max()):
                break
            du = np.linalg.solve(r.jac, -r.udot)
            step = 1.0
            while True:
                trial = u + step * du
                try:
                    rt = system.rates(trial, t, jac=True) if np.all(trial > 0) else None
                except BiogrowthError:
                    rt = None
                if rt is not None and np.linalg.norm(rt.udot) < (1 - 1e-4 * step) * norm:
                    break
                step *= 0.5
                if step < 1e-10:
                    raise SolverError(f"the steady state at t = {t:g} was not found (Newton stalled at "
                                      f"|gdot| = {norm:.3g}); try a guess closer to it", time=t)
            u, r, norm = trial, rt, np.linalg.norm(rt.udot)
        else:
            raise SolverError(f"the steady state at t = {t:g} did not converge", time=t)
        # a steady state has no history: its bookkeeping integrals are zero
        return self._state(t, r.fields, system.load_at(t), r.gdot, r.energy, np.zeros(N_BOOK))


#: node counts per layer tried by :func:`choose_nodes`, coarse to fine
NODE_LADDER = (6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64)


def choose_nodes(artery, protocol, homeostatic_time, onset_time, t_end, rtol) -> int:
    """A node count per layer whose spatial error is below ``rtol / 10``.

    The error is estimated a posteriori on the grown steady state under the load at ``t_end``
    (or the equilibrium there, if nothing grows by then): with exponential convergence the
    change from one count to the next finer one bounds the error of the coarser; the finer one
    is returned, a margin for the transient, which the steady state does not probe. The probe
    quantities are ``g`` and the deformed radius at every layer boundary, where boundary layers
    of the gradient term sit (MODEL.md §6).
    """
    previous = None
    for n in NODE_LADDER:
        sim = Simulation(artery, protocol, homeostatic_time=homeostatic_time, onset_time=onset_time,
                         nodes_per_layer=n, rtol=min(rtol, 1e-8), pre_onset_samples=1)
        if t_end > onset_time:
            state = sim.steady_state(t_end)
        else:
            state = sim.advance(t_end)
        ends = np.array([i for s in sim.model.grid.slices for i in (s.start, s.stop - 1)])
        probe = np.concatenate([state["g"][ends], state["r"][ends]])
        if previous is not None and np.max(np.abs(probe - previous) / np.abs(probe)) < 0.1 * rtol:
            return n
        previous = probe
    return NODE_LADDER[-1]
