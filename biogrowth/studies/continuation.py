"""Grown steady states followed in one parameter, with their stability (MODEL.md §13).

:func:`continuation` follows the steady states of a scene -- ``udot(u, y; lam) = 0`` with the
equilibrium ``h(u, y; lam) = 0`` under the load of the end time -- as one parameter ``lam``
changes, named as a sweep names it (:func:`biogrowth.studies.resolve_parameter`: a dotted path,
a short name, ``dp0_fraction``, ``fiber_angle``, ...). Pseudo-arclength continuation:

* the unknowns are ``w = (x, l)``, ``x = ln u`` (growth factors stay positive; steps are
  relative, so a branch whose ``g`` grows by decades is followed in few steps) and
  ``l = lam / scale`` (``scale``: the parameter range), with the inner product
  ``<a, b> = a_x . b_x / n + a_l b_l`` (``n`` degrees of freedom);
* predictor ``w_k + h T_k`` along the unit tangent (and ``y`` along its first-order change);
  corrector: Newton on ``udot = 0``, ``h = 0`` and one more row, the equilibrium eliminated to
  first order as in the steady Newton (:meth:`Simulation._steady_newton`):
  ``[J diag(u), f_l; row] dw = -[udot~, row . (w - w_pred)]`` with ``J`` the exact Jacobian
  along the constraint and ``f_l`` its parameter derivative. The row holds the parameter where
  the tangent's parameter component is at least :data:`NATURAL` (one problem built a step) and
  is the arclength ``T_k`` nearer a fold; there the problem is taken as linear in the parameter
  around the predicted value until the point is placed (:data:`MODEL_TOL`), then solved exactly
  with the parameter held. ``f_l`` is a secant with the previous point's problem (no extra
  build), a forward difference where there is none;
* step control: a step is refused and halved when the corrector fails, moves the point by more
  than half the step, or turns the tangent by more than :data:`MAX_TURN` (so that a step never
  crosses a fold, or two, unseen); otherwise the next step is sized for a predictor error of
  :data:`PREDICTOR` of it (at most doubled, at most ``max_step``);
* every point carries its stability (:func:`biogrowth.linear_stability.analyse`, the eigenvalues of
  the exact Jacobian); a fold is where the tangent's parameter component changes sign (a real
  eigenvalue crosses zero there): it is located by the Illinois method on that component along
  the corrector's hyperplanes and reported with its parameter value, and the branch is followed
  around it;
* a branch that leaves every bounded state without folding (``r_i`` beyond :data:`ESCAPE` times
  its value at the start, MODEL.md §13) stops there, reported with the parameter where it
  escapes; one that reaches an elastic limit point (the wall's radial stiffness changes sign, and
  the growth operator with the equilibrium eliminated has a pole) stops before it.

A problem at a parameter value is the scene mapping with the value set, as a sweep builds its
variants, with what is frozen before onset solved directly (:meth:`Simulation.freeze`).
"""
from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import BiogrowthError, InvalidInputError, SolverError, check_integer, check_number, short_repr
from ..evolution import _inverse
from ..mechanics import Model
from ..linear_stability import analyse
from ..progress import progress_bar
from .parameters import _walk, apply_parameters, base_dict, resolve_parameter

#: a corrector that needs more than twice this many Newton iterations (its model, then the exact solve)
#: refuses the step
MAX_ITERATIONS = 8
#: the corrector holds the parameter where the tangent's parameter component is at least this (away from a
#: fold the parameter is a good coordinate: one build a step); nearer a fold, or where holding it fails, the
#: corrector keeps to the arclength
NATURAL = 0.01
#: the corrector's model (the problem linear in the parameter) is iterated until its corrections are below
#: this; the point is then solved exactly with the parameter held
MODEL_TOL = 1e-7
#: the step is adapted so that the predictor misses the branch by about this fraction of it ...
PREDICTOR = 0.2
#: ... and shrinks when its corrector needed more evaluations than this (the model and the exact solve)
HARD = 7
#: the largest angle (radians, in the scaled inner product) between the tangents of consecutive points
MAX_TURN = 0.35
#: a branch escapes when r_i exceeds this multiple of its value at the start
ESCAPE = 1e3
#: the smallest step (scaled arclength) tried before the continuation gives up
MIN_STEP = 1e-9

#: units of the parameters a continuation is most often run in (the axis label; others say "scene units")
UNITS = {"kappa_g": "kPa", "kappa_hat": "kPa mm²", "K": "kPa", "mu": "kPa", "k1": "kPa", "k2": "-",
         "dp0_fraction": "of p0", "feedback_exponent": "-", "exponent": "-", "fiber_angle": "degrees"}

COLUMNS = ("parameter", "kind", "r_i", "r_o", "thickness", "lam", "N", "p_i", "g_inner", "g_outer",
           "hoop_inner", "hoop_outer", "stable", "elastic", "slowest_rate", "time_scale", "unstable_modes",
           "dparameter_ds")


class _Problems:
    """The steady-state problem of ``base`` at any value of the parameter ``name``: growth systems under
    the load of time ``t``, everything frozen before onset (``M_h``, a held wall force, the feedback's
    radius) solved for that value. Systems are built from the scene mapping with the value set, as a
    sweep builds its variants; the last few are kept."""

    def __init__(self, base: dict, name: str, t: float, nodes):
        resolve_parameter(base, name)                  # an unknown name fails here, with the names known
        self.base, self.name, self.t, self.nodes = base, name, float(t), nodes
        self._cache: dict = {}
        self._systems: dict = {}
        self._frozen = None              # (s, lam) of the last freezing equilibrium solved: the next guess
        self.builds = 0

    def simulation(self, lam):
        """A :class:`Simulation` of the scene at ``lam`` with everything frozen before onset solved
        (:meth:`Simulation.freeze`, from the last build's equilibrium: a Newton step or two)."""
        from ..scene import load_scene
        from ..simulation import Simulation

        key = float(lam)
        if key not in self._cache:
            sc = load_scene(apply_parameters(self.base, {self.name: key}))
            sim = Simulation(sc.artery, sc.protocol, pre_onset_samples=1, **dict(
                sc.settings(), nodes_per_layer=self.nodes, output_times=(), end_time=None, method="collocation"))
            s, lam_ = sim.freeze(None if self._frozen is None else tuple(np.array([v]) for v in self._frozen))
            self._frozen = (float(s[0]), float(lam_[0]))
            self.builds += 1
            if len(self._cache) > 8:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = sim
        return self._cache[key]

    def system(self, lam):
        """The growth system of the steady state at ``lam`` (built once)."""
        key = float(lam)
        if key not in self._systems:
            if len(self._systems) > 8:
                self._systems.pop(next(iter(self._systems)))
            self._systems[key] = self.simulation(lam).steady_system(self.t)
        return self._systems[key]

    def rates(self, lam, u, y, jac=True):
        """``(system, rates)`` at ``(u, y)`` under the problem at ``lam`` (the Jacobian if ``jac``)."""
        system = self.system(lam)
        return system, system.evaluate(u[None], y[None], [self.t], jac=jac, complete=False)

    def derivative(self, lam, u, y, r, scale):
        """``(d udot/d lam, d h/d lam)`` at ``(u, y)`` (``r``: the rates there at ``lam``): a secant with the
        nearest problem already built within ``0.05 scale`` of ``lam`` (the previous point's, in a
        continuation: no build), else a forward difference over ``1e-7 scale`` (backward where that is
        not a valid value)."""
        near = [v for v in self._systems if 1e-9 * scale < abs(v - lam) <= 0.05 * scale]
        if near:
            other = min(near, key=lambda v: abs(v - lam))
        else:
            other = lam + 1e-7 * scale
            try:
                self.system(other)
            except InvalidInputError:
                other = lam - 1e-7 * scale
        _, r1 = self.rates(other, u, y, jac=False)
        return (r1.udot[0] - r.udot[0]) / (other - lam), (r1.h[0] - r.h[0]) / (other - lam)

    def start(self, lam):
        """The steady state at ``lam`` by :meth:`Simulation.steady_solution` (its damped Newton) from
        ``g = 1``, or, where that stalls, from the end of the time run to ``t``: ``(u, y)``."""
        sim = self.simulation(lam)
        try:
            _, _, u, y, _ = sim.steady_solution(self.t)
        except SolverError:
            sim.run(self.t)
            _, _, u, y, _ = sim.steady_solution(self.t)
        return u[0], y[0]


@dataclass
class Branch:
    """A branch of grown steady states against one parameter (:func:`continuation`).

    ``points`` are dicts with the :data:`COLUMNS` (``kind``: ``start``, ``point``, ``fold``, ``end``,
    ``escape``), in the order followed, and ``stability`` their :class:`~biogrowth.linear_stability.Stability`;
    ``folds`` the fold points; ``escape`` the parameter beyond which the branch leaves every bounded
    state (None if it does not); ``status`` why it stopped; ``builds`` how many times a problem was
    built (a scene at a parameter value, advanced to its last freezing time).
    """

    parameter: str
    points: list = field(default_factory=list)
    stability: list = field(default_factory=list)
    folds: list = field(default_factory=list)
    escape: float | None = None
    status: str = ""
    builds: int = 0

    def column(self, name) -> np.ndarray:
        return np.array([p[name] for p in self.points])

    @property
    def values(self) -> np.ndarray:
        return self.column("parameter")

    def __len__(self):
        return len(self.points)

    def __repr__(self):
        folds = ", ".join(f"{f['parameter']:.6g}" for f in self.folds) or "none"
        esc = f", escapes near {self.escape:.6g}" if self.escape is not None else ""
        return (f"Branch({self.parameter}: {len(self)} points from {self.values[0]:.6g} to {self.values[-1]:.6g}, "
                f"folds at {folds}{esc}; {self.status})")

    def csv_text(self) -> str:
        """One row per steady state: :data:`COLUMNS`, then any per-direction quantities (anisotropic growth)."""
        columns = list(COLUMNS) + [c for c in (self.points[0] if self.points else {}) if c not in COLUMNS]
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(columns)
        for p in self.points:
            writer.writerow(["" if p[c] is None else repr(p[c]) if isinstance(p[c], float) else p[c]
                             for c in columns])
        return buf.getvalue()

    def to_csv(self, path):
        from pathlib import Path
        Path(path).write_text(self.csv_text())

    def summary(self) -> dict:
        """What ``biogrowth continue`` writes to branch.json: the folds, the escape, why it stopped."""
        return {"parameter": self.parameter, "points": len(self), "range": [self.values[0], self.values[-1]],
                "status": self.status, "folds": self.folds, "escape": self.escape}

    def plot(self, ax=None, quantities=("g_inner", "r_i")):
        """A bifurcation diagram: each of ``quantities`` against the parameter, stable solid, unstable
        dashed, folds and an escape marked. Returns the Figure (one panel per quantity unless ``ax``)."""
        from ..plotting import new_figure

        labels = {"g_inner": "steady $g(R_i)$ (-)", "g_outer": "steady $g(R_o)$ (-)", "r_i": "steady $r_i$ (mm)",
                  "thickness": "steady thickness (mm)", "p_i": "steady $p_i$ (kPa)",
                  "hoop_inner": r"steady $\sigma_{\theta\theta}(r_i)$ (kPa)", "slowest_rate": "slowest rate $s_1$ (1/time)"}
        if ax is None:
            axes = np.atleast_1d(new_figure(None, (5 * len(quantities), 3.8)).subplots(1, len(quantities)))
        else:
            axes = [ax]
        fig = axes[0].figure
        x, stable = self.values, self.column("stable").astype(bool)
        for a, q in zip(axes, quantities if ax is None else quantities[:1]):
            y = self.column(q).astype(float)
            for k in range(len(x) - 1):
                both = stable[k] and stable[k + 1]
                a.plot(x[k:k + 2], y[k:k + 2], "-" if both else "--", color="C0" if both else "C3", lw=1.6)
            a.plot([], [], "-", color="C0", label="stable")
            if not stable.all():
                a.plot([], [], "--", color="C3", label="unstable")
            for f in self.folds:
                a.plot(f["parameter"], f[q], "kx", ms=9, mew=2)
                a.annotate(f"fold {f['parameter']:.4g}", (f["parameter"], f[q]), textcoords="offset points",
                           xytext=(6, -12), fontsize=8)
            if self.escape is not None:
                a.axvline(self.escape, color="0.5", ls=":", lw=1)
                a.annotate(f"escapes near {self.escape:.4g}", (self.escape, y[-1]), textcoords="offset points",
                           xytext=(-6, -12), ha="right", fontsize=8)
            a.set(xlabel=f"{self.parameter} ({UNITS.get(self.parameter.split('.')[-1], 'scene units')})",
                  ylabel=labels.get(q, q))
            if q == "r_i" and np.nanmax(y) > 20 * np.nanmin(y):
                from matplotlib.ticker import LogLocator, ScalarFormatter
                a.set_yscale("log")
                a.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
                a.yaxis.set_major_formatter(ScalarFormatter())
                a.yaxis.set_minor_formatter("")
            a.legend(fontsize=8)
        return fig


def _row(sim, system, r, t, value, kind, st, tangent_l):
    """A point of the branch: what summary.json reports of a steady state (per direction too, for
    anisotropic growth; not per layer), and its stability."""
    from ..scene import _summary_row

    row = {"parameter": float(value), "kind": kind}
    row.update(_summary_row(sim.steady_state_of(system, r, t), sim.artery, sim.model.grid.slices))
    row.pop("layers")
    tau = st.time_scale
    row.update(stable=st.stable, elastic=st.elastic, slowest_rate=st.slowest_rate,
               time_scale=tau if math.isfinite(tau) else None, unstable_modes=int(np.sum(st.eigenvalues.real > 0)),
               dparameter_ds=float(tangent_l))
    return row


def continuation(scene, parameter, values_or_range, *, t=None, step=None, max_step=None, max_points=500,
                 max_folds=None, nodes_per_layer=None, progress=None) -> Branch:
    """Follow the grown steady states of ``scene`` in ``parameter`` (MODEL.md §13).

    ``values_or_range``: the end value (the start is the scene's own value), or ``(start, end)``.
    ``t``: the time whose load the steady states carry (default the scene's ``run.end_time``).
    ``step``, ``max_step``: the first and the largest step, in arclength scaled by the parameter
    range (defaults 0.02 and 0.05); ``max_points`` bounds the branch, ``max_folds`` stops it after
    that many folds; ``nodes_per_layer`` overrides the scene's (an ``auto`` count is chosen once, at
    the start). ``progress``: a bar (``tqdm.auto``) where someone watches (None), always (True) or
    never (False). Returns a :class:`Branch`; a start with no steady state raises
    :class:`~biogrowth.errors.SolverError`, anything later ends the branch with its ``status``.
    """
    from ..scene import load_scene
    from ..simulation import choose_nodes

    max_points = check_integer(max_points, "max_points", lo=1)
    step = None if step is None else check_number(step, "step", gt=0, le=1, hint="a fraction of the range")
    max_step = None if max_step is None else check_number(max_step, "max_step", gt=0, le=1,
                                                          hint="a fraction of the range")
    max_folds = None if max_folds is None else check_integer(max_folds, "max_folds", lo=1)
    base = base_dict(scene)
    resolve_parameter(base, parameter)
    start, end = _range(base, parameter, values_or_range)
    if start == end:
        raise InvalidInputError(f"continuation from {start:g} to {end:g}: the range is empty")
    sc0 = load_scene(apply_parameters(base, {parameter: start}))
    t = sc0.run.end_time if t is None else float(t)
    nodes = nodes_per_layer if nodes_per_layer is not None else sc0.run.nodes_per_layer
    if isinstance(nodes, str):
        nodes = choose_nodes(sc0.artery, sc0.protocol, sc0.growth.homeostatic_time, sc0.growth.onset_time, t,
                             sc0.run.rtol)
    problems = _Problems(base, parameter, t, nodes)
    scale, lo, hi = abs(end - start), min(start, end), max(start, end)
    h = 0.02 if step is None else float(step)
    h_max = max(h, 0.05 if max_step is None else float(max_step))
    branch = Branch(parameter)

    u, y = problems.start(start)
    n = len(u)
    weights = np.concatenate([np.full(n, 1.0 / n), [1.0]])
    natural = np.concatenate([np.zeros(n), [1.0]])      # the row <e_l, dw> = dl: the parameter held

    def dot(a, b):
        return float(np.sum(weights * a * b))

    def tangent(r, u, f_l, previous):
        """The unit tangent at a solved point, ``[J diag(u), f_l scale] T = 0``, oriented along ``previous``."""
        A = np.vstack([np.column_stack([r.jac[0] * u[None, :], f_l * scale]), weights * previous])
        T = np.linalg.solve(A, natural)
        T /= math.sqrt(dot(T, T))
        return T if dot(T, previous) > 0 else -T

    def correct(w_pred, row, y, exact=False):
        """Newton on ``udot = 0``, ``h = 0`` and ``row . (w - w_pred) = 0`` from ``w_pred`` (the equilibrium
        eliminated to first order); ``(w, y, system, rates, f_l, iterations, dy)``, or None if it fails;
        ``dy(dw)`` is the first-order change of ``y`` along ``dw`` on the branch there (the predictor's).

        With the parameter held (``row`` the natural one) the problem is built once. Otherwise, unless
        ``exact``, it is built once too, at the predicted parameter ``lam_b``, and the iterations take it
        as linear in the parameter there, ``udot(lam) = udot(lam_b) + (lam - lam_b) udot_lam`` (the
        derivative at the current state); placed so, the parameter is held where it came and the point
        solved there exactly: on the branch to rounding, off the hyperplane by the model's error.
        ``exact`` builds the problem at every iterate's parameter (the fold search, where a held
        parameter may lie just past the fold)."""
        w, y = w_pred.copy(), y.copy()
        lam_b, settled, held = w[-1] * scale, False, row is natural
        zero = (np.zeros(n), np.zeros(len(y)))
        for it in range(2 * MAX_ITERATIONS + 1):
            lam, u = w[-1] * scale, np.exp(w[:-1])
            if exact:
                lam_b = lam
            try:
                with np.errstate(all="ignore"):        # a trial state past every equilibrium: judged below
                    system, r = problems.rates(lam_b, u, y)
                    F_l, h_l = zero if held else problems.derivative(lam_b, u, y, r, scale)
            except (BiogrowthError, ArithmeticError):  # FloatingPointError of a trial state too
                return None
            dl = lam - lam_b                                   # 0 where the problem is the one at lam
            h_inv = _inverse(r.h_y[:1])[0]
            corr = h_inv @ (r.h[0] + dl * h_l)
            rate = r.udot[0] + dl * F_l - r.udot_y[0] @ corr   # udot with the equilibrium restored to first order
            if not (np.isfinite(rate).all() and np.isfinite(r.jac[0]).all()):
                return None
            if (np.linalg.norm(rate) <= 1e-13 * (1 + np.abs(r.jac[0]).max()) or settled) and np.all(
                    np.abs(r.h[0] + dl * h_l) <= Model.EQUILIBRIUM_TOL * r.h_scale[0]):
                if dl == 0:
                    if held:                           # the parameter derivative, for the tangent
                        F_l, h_l = problems.derivative(lam, u, y, r, scale)

                    def dy(dw, h_inv=h_inv, r=r, u=u, h_l=h_l):
                        return -h_inv @ (r.h_u[0] @ (u * dw[:-1]) + h_l * dw[-1] * scale)
                    return w, y, system, r, F_l - r.udot_y[0] @ (h_inv @ h_l), it, dy
                row, w_pred, lam_b, settled, held = natural, w.copy(), lam, False, True   # now exactly, at lam
                continue
            if it == 2 * MAX_ITERATIONS:
                return None
            f_l = F_l - r.udot_y[0] @ (h_inv @ h_l)
            A = np.vstack([np.column_stack([r.jac[0] * u[None, :], f_l * scale]), row])
            try:
                d = np.linalg.solve(A, -np.concatenate([rate, [row @ (w - w_pred)]]))
            except np.linalg.LinAlgError:
                return None
            y = y - (corr + h_inv @ (r.h_u[0] @ (u * d[:-1]) + h_l * d[-1] * scale))
            w = w + d
            settled = np.abs(d).max() < 1e-13      # a correction at rounding: nothing left to improve
            if not (np.all(y > 0) and np.all(np.abs(d[:-1]) < 5.0)):
                return None
            if not (held or exact) and np.abs(d).max() < MODEL_TOL:
                # the model has placed the point; its own error is larger than this: now exactly, held there
                row, w_pred, lam_b, settled, held = natural, w.copy(), w[-1] * scale, False, True
        return None

    def record(kind, w, system, r, T_l):
        st = analyse(system, r, t)[0]
        branch.points.append(_row(problems.simulation(w[-1] * scale), system, r, t, w[-1] * scale, kind, st, T_l))
        branch.stability.append(st)
        if kind == "fold":
            branch.folds.append(branch.points[-1])
        bar.update()
        bar.set_postfix_str(f"{parameter} = {w[-1] * scale:.6g}, folds {len(branch.folds)}", refresh=False)

    bar = progress_bar(None, "continue", progress, unit="point")
    w = np.concatenate([np.log(u), [start / scale]])
    out = correct(w, natural, y)
    if out is None:
        raise SolverError(f"continuation: the steady state at {parameter} = {start:g} gives no Jacobian (its "
                          "neighbourhood has no equilibrium)")
    w, y, system, r, f_l, _, dy = out
    T = tangent(r, u, f_l, np.sign(end - start) * natural)
    record("start", w, system, r, T[-1])
    r_start = branch.points[0]["r_i"]

    def locate_fold(w0, T0, y0, dy0, sigma1, T1_l):
        """The fold between ``w0`` (tangent ``T0``) and the point ``sigma1`` along it (tangent component
        ``T1_l``): the Illinois method on the tangent's parameter component, on the hyperplanes normal to ``T0``."""
        a, fa, b, fb, side, best = 0.0, T0[-1], sigma1, T1_l, 0, None
        for _ in range(40):
            c = b - fb * (b - a) / (fb - fa)
            out = correct(w0 + c * T0, weights * T0, y0 + dy0(c * T0), exact=True)
            if out is None:
                break
            wc, _, system, r, f_l, _, _ = out
            fc = tangent(r, np.exp(wc[:-1]), f_l, T0)[-1]
            best = (wc, system, r, fc)
            if abs(fc) < 1e-10 or abs(b - a) < 1e-13:
                break
            if fc * fb < 0:
                a, fa = b, fb
                fa *= 0.5 if side == -1 else 1.0
                side = -1
            else:
                fa *= 0.5 if side == 1 else 1.0
                side = 1
            b, fb = c, fc
        return best

    keep_to_arclength = False
    while len(branch.points) < max_points:
        if h < MIN_STEP:
            branch.status = f"stopped at {parameter} = {w[-1] * scale:.6g}: the step fell below {MIN_STEP:g}"
            break
        w_pred = w + h * T
        hold = abs(T[-1]) >= NATURAL and not keep_to_arclength
        out = correct(w_pred, natural if hold else weights * T, y + dy(h * T))
        if out is None:                                 # the parameter held: try the arclength, then halve
            keep_to_arclength = hold
            h *= 1.0 if hold else 0.5
            continue
        keep_to_arclength = False
        w_new, y_new, system, r, f_l, iterations, dy_new = out
        T_new = tangent(r, np.exp(w_new[:-1]), f_l, T)
        moved = math.sqrt(dot(w_new - w_pred, w_new - w_pred)) / h     # the predictor's error, relative
        if moved > 0.5 or dot(T_new, T) < math.cos(MAX_TURN):
            h *= 0.5
            continue
        if T_new[-1] * T[-1] < 0:                       # a fold between: the parameter turned back
            fold = locate_fold(w, T, y, dy, h, T_new[-1])
            if fold is not None:
                record("fold", *fold)
                if max_folds is not None and len(branch.folds) >= max_folds:
                    branch.status = (f"stopped after {len(branch.folds)} fold(s), the last at {parameter} = "
                                     f"{branch.folds[-1]['parameter']:.6g}")
                    break
        lam_new = w_new[-1] * scale
        if not lo <= lam_new <= hi:                     # the end of the range (or, after a fold, the start)
            target = hi if lam_new > hi else lo
            frac = (target - w[-1] * scale) / (lam_new - w[-1] * scale)
            guess = w + frac * (w_new - w)
            guess[-1] = target / scale
            out = correct(guess, natural, y + frac * (y_new - y))
            if out is None:
                branch.status = f"stopped before {parameter} = {target:.6g}: no steady state found there"
            else:
                w_end, _, system, r, f_l, _, _ = out
                record("end", w_end, system, r, tangent(r, np.exp(w_end[:-1]), f_l, T_new)[-1])
                branch.status = f"reached {parameter} = {target:.6g}"
            break
        record("point", w_new, system, r, T_new[-1])
        if branch.points[-1]["elastic"] != branch.points[-2]["elastic"]:
            # the wall's stiffness changed sign: the elastic equilibrium has a limit point here (under the
            # feedback, MODEL.md §13), where the reduced growth operator has a pole; not stepped across
            a, b = branch.points[-2]["parameter"], lam_new
            branch.status = (f"stopped at an elastic limit point between {parameter} = {a:.6g} and {b:.6g}: the "
                             "wall's radial stiffness vanishes there (past it the lumen snaps)")
            branch.points.pop()
            branch.stability.pop()
            break
        if branch.points[-1]["r_i"] > ESCAPE * r_start:
            branch.points[-1]["kind"] = "escape"
            branch.escape = lam_new
            branch.status = (f"escaped near {parameter} = {lam_new:.6g}: r_i = {branch.points[-1]['r_i']:.4g} mm, "
                             f"more than {ESCAPE:g} times its {r_start:.4g} mm at the start, without a fold")
            break
        w, T, y, dy = w_new, T_new, y_new, dy_new
        # the predictor's error grows like h^2: aim at PREDICTOR of the step, at most doubling it
        h = min(h * min(2.0, max(0.5, PREDICTOR / max(moved, 1e-12))), h_max)
        if iterations > HARD:
            h *= 0.7
    else:
        branch.status = f"stopped after max_points = {max_points} points"
    bar.close()
    branch.builds = problems.builds
    return branch


def _range(base, parameter, values_or_range):
    """``(start, end)`` of ``values_or_range``: an end value (the start is the scene's value) or a pair."""
    v = values_or_range
    if isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool):
        p = resolve_parameter(base, parameter)
        if p.derived is not None or not p.paths:
            raise InvalidInputError(f"continuation in {parameter!r}: give the range (start, end); the scene "
                                    "has no single value of a derived parameter")
        path = p.paths[0]
        current = _walk(base, list(path), parameter)[path[-1]]
        if not isinstance(current, (int, float)) or isinstance(current, bool):
            raise InvalidInputError(f"continuation in {parameter!r}: its value in the scene is "
                                    f"{short_repr(current)}, not a number; give the range (start, end)")
        return float(current), float(v)
    try:
        start, end = (float(a) for a in v)
    except (TypeError, ValueError):
        raise InvalidInputError(f"continuation range must be an end value or (start, end); got "
                                f"{short_repr(v)}") from None
    if not (math.isfinite(start) and math.isfinite(end)):
        raise InvalidInputError(f"continuation range must be finite; got ({start}, {end})")
    return start, end
