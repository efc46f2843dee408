"""Calibration: fit scene parameters to observations with ``scipy.optimize.least_squares``.

``calibrate(scene, parameters, targets)`` varies the chosen parameters of a scene -- dotted
paths or short names, exactly as in :mod:`biogrowth.studies.parameters` (``kappa_g``, ``k2``,
``layers.0.elastic.mu``, ``dp0_fraction``, ...) -- until the model matches the targets:

* a value of a quantity at a time: ``{"quantity": "g_inner", "t": 20, "value": 1.15}``;
* a history: ``{"quantity": "thickness", "t": [5, 10, 20], "value": [0.177, 0.18, 0.21]}``;
* a ratio to the same quantity at ``t_ref`` -- the thickening:
  ``{"quantity": "thickness", "t": 20, "t_ref": 5, "value": 1.20}`` (:func:`thickening`);
* ``"t": "steady"``: the grown steady state under the load at the scene's ``run.end_time``,
  solved directly (no time stepping; the cheap way when the end time is long after onset).

Quantities: ``thickness``, ``r_i``, ``r_o``, ``lam``, ``N``, ``p_i``, ``g_inner``, ``g_outer``,
``hoop_inner``, ``hoop_outer`` and ``thickness:<layer>``. Each residual is
``(model - value) / sigma``; without ``sigma`` it is relative, ``(model - value) / |value|``.

Positive parameters are fitted in log space (their bounds too). The result carries the fit, the
residuals, the Jacobian at the solution, standard errors from ``(J^T J)^-1`` scaled by the
residual variance ``sum r^2 / dof`` when ``dof = observations - parameters > 0`` (or unscaled
with ``absolute_sigma=True``, when ``sigma`` are measurement standard deviations), the condition
number of ``J^T J``, and the sensitivities ``d log(model) / d log(parameter)`` of each target.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import BiogrowthError, InvalidInputError, short_repr
from .parameters import apply_resolved, base_dict, plain, resolve_parameter

#: quantities a target may name (besides ``thickness:<layer>``)
QUANTITIES = ("thickness", "r_i", "r_o", "lam", "N", "p_i", "g_inner", "g_outer", "hoop_inner", "hoop_outer")
STEADY = "steady"


@dataclass(frozen=True)
class Target:
    """One observation: ``quantity`` at ``t`` (a time or ``"steady"``), over its value at ``t_ref`` if given."""

    quantity: str
    t: float | str
    value: float
    t_ref: float | str | None = None
    sigma: float | None = None

    @property
    def label(self) -> str:
        when = lambda t: "steady" if t == STEADY else f"t{t:.12g}"       # noqa: E731
        text = f"{when(self.t)}.{self.quantity}"
        return text if self.t_ref is None else f"{text}/{when(self.t_ref)}.{self.quantity}"

    @property
    def scale(self) -> float:
        if self.sigma is not None:
            return float(self.sigma)
        return abs(self.value) if self.value != 0 else 1.0


def thickening(ratio, t=20.0, t_ref=5.0, sigma=None) -> dict:
    """The target ``thickness(t) / thickness(t_ref) = ratio`` (``t`` may be ``"steady"``)."""
    return {"quantity": "thickness", "t": t, "t_ref": t_ref, "value": ratio, "sigma": sigma}


def observations(quantity, times, values, sigma=None) -> dict:
    """The targets ``quantity(times[k]) = values[k]`` (a history)."""
    return {"quantity": quantity, "t": list(times), "value": list(values), "sigma": sigma}


def _time(t, what):
    if t == STEADY:
        return STEADY
    if isinstance(t, bool) or not isinstance(t, (int, float, np.integer, np.floating)) or not math.isfinite(t) or t < 0:
        raise InvalidInputError(f"{what} must be a time >= 0 or 'steady'; got {short_repr(t)}")
    return float(t)


def _number(v, what, positive=False):
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not math.isfinite(v):
        raise InvalidInputError(f"{what} must be a finite number; got {short_repr(v)}")
    if positive and v <= 0:
        raise InvalidInputError(f"{what} must be > 0; got {v!r}")
    return float(v)


def parse_targets(targets) -> list[Target]:
    """Targets as :class:`Target` objects (a dict, a Target, or a list of them; lists in ``t`` expand)."""
    if isinstance(targets, (dict, Target)):
        targets = [targets]
    if not isinstance(targets, (list, tuple)) or not targets:
        raise InvalidInputError("targets must be a non-empty list of {quantity, t, value[, t_ref, sigma]}")
    out = []
    for k, spec in enumerate(targets):
        if isinstance(spec, Target):
            out.append(spec)
            continue
        if not isinstance(spec, dict):
            raise InvalidInputError(f"target {k} must be a mapping; got {short_repr(spec)}")
        unknown = set(spec) - {"quantity", "t", "value", "t_ref", "sigma"}
        if unknown or not {"quantity", "t", "value"} <= set(spec):
            raise InvalidInputError(f"target {k} takes quantity, t, value and optionally t_ref, sigma; got "
                                    f"{sorted(spec)}")
        q = spec["quantity"]
        if q == "thickening":
            q = "thickness"
            if spec.get("t_ref") is None:
                raise InvalidInputError(f"target {k}: a thickening needs t_ref (thickness(t) / thickness(t_ref))")
        if not isinstance(q, str) or not (q in QUANTITIES or q.startswith("thickness:")):
            raise InvalidInputError(f"target {k}: unknown quantity {short_repr(q)} (known: {', '.join(QUANTITIES)}, "
                                    "thickness:<layer>)")
        times, values, sigmas = spec["t"], spec["value"], spec.get("sigma")
        many = isinstance(times, (list, tuple, np.ndarray))
        times = list(times) if many else [times]
        values = list(values) if isinstance(values, (list, tuple, np.ndarray)) else [values] * (1 if not many else 0)
        if len(values) != len(times):
            raise InvalidInputError(f"target {k}: {len(times)} times but {len(values)} values")
        sigmas = (list(sigmas) if isinstance(sigmas, (list, tuple, np.ndarray)) else [sigmas] * len(times))
        if len(sigmas) != len(times):
            raise InvalidInputError(f"target {k}: {len(times)} times but {len(sigmas)} sigmas")
        t_ref = spec.get("t_ref")
        for t, v, s in zip(times, values, sigmas):
            out.append(Target(q, _time(t, f"target {k} t"), _number(v, f"target {k} value"),
                              None if t_ref is None else _time(t_ref, f"target {k} t_ref"),
                              None if s is None else _number(s, f"target {k} sigma", positive=True)))
    return out


def _state_value(state, quantity):
    if quantity == "g_inner":
        return float(state["g"][0])
    if quantity == "g_outer":
        return float(state["g"][-1])
    if quantity == "hoop_inner":
        return float(state["sigma_tt"][0])
    if quantity == "hoop_outer":
        return float(state["sigma_tt"][-1])
    if quantity.startswith("thickness:"):
        name = quantity.split(":", 1)[1]
        if name not in state.layer_thickness:
            raise InvalidInputError(f"no layer {name!r} (layers: {', '.join(state.layer_thickness)})")
        return float(state.layer_thickness[name])
    return float(state[quantity])


def model_values(scene: dict, targets: list[Target]) -> np.ndarray:
    """The model's value of each target for the scene mapping ``scene`` (one simulation).

    Runs only as far as the latest target time (equilibria before onset, time integration after
    it), and solves the steady state directly when a target asks for it.
    """
    from ..scene import load_scene

    times = sorted({t for tg in targets for t in (tg.t, tg.t_ref) if t is not None and t != STEADY})
    scene = {**scene, "run": {**scene["run"], "output_times": [t for t in times if t <= scene["run"]["end_time"]]}}
    sc = load_scene(scene)
    sim = sc.simulation()              # the scene's own settings; its output times are the target times
    states = {t: sim.advance(t) for t in times}
    if any(STEADY in (tg.t, tg.t_ref) for tg in targets):
        states[STEADY] = sim.steady_state(t=sc.run.end_time)
    out = []
    for tg in targets:
        v = _state_value(states[tg.t], tg.quantity)
        if tg.t_ref is not None:
            v /= _state_value(states[tg.t_ref], tg.quantity)
        out.append(v)
    return np.array(out)


@dataclass
class _Spec:
    name: str
    initial: float
    lower: float
    upper: float
    log: bool


def _parse_parameters(parameters, log) -> list[_Spec]:
    if not isinstance(parameters, dict) or not parameters:
        raise InvalidInputError("parameters must be a mapping name -> initial value (or (initial, lo, hi), or "
                                "{initial, bounds, log})")
    specs = []
    for name, spec in parameters.items():
        in_log = log if not isinstance(log, dict) else log.get(name)
        lo, hi = -math.inf, math.inf
        if isinstance(spec, dict):
            unknown = set(spec) - {"initial", "bounds", "log"}
            if unknown or "initial" not in spec:
                raise InvalidInputError(f"parameter {name!r} takes initial and optionally bounds, log; got "
                                        f"{sorted(spec)}")
            initial = spec["initial"]
            if spec.get("bounds") is not None:
                lo, hi = spec["bounds"]
            in_log = spec.get("log", in_log)
        elif isinstance(spec, (list, tuple)):
            if len(spec) != 3:
                raise InvalidInputError(f"parameter {name!r}: give (initial, lo, hi); got {short_repr(spec)}")
            initial, lo, hi = spec
        else:
            initial = spec
        initial = _number(initial, f"parameter {name!r} initial value")
        lo = -math.inf if lo is None else float(lo)
        hi = math.inf if hi is None else float(hi)
        if not lo < hi or not lo <= initial <= hi:
            raise InvalidInputError(f"parameter {name!r}: need lo < hi and lo <= initial <= hi; got "
                                    f"initial {initial:g}, bounds ({lo:g}, {hi:g})")
        if in_log is None:                       # positive, and not bounded below by a negative number
            in_log = initial > 0 and (lo >= 0 or lo == -math.inf)
        if in_log and (initial <= 0 or -math.inf < lo < 0):
            raise InvalidInputError(f"parameter {name!r} is fitted in log space, so it must be positive (initial "
                                    f"{initial:g}, lower bound {lo:g}); pass log=False for it")
        specs.append(_Spec(name, initial, lo, hi, bool(in_log)))
    return specs


@dataclass
class CalibrationResult:
    """The fit. ``parameters`` fitted values; ``standard_errors`` in the parameters' units (NaN when
    ``dof = 0`` and the errors are scaled); ``relative_standard_errors`` = se / |value|;
    ``covariance`` in the fitted coordinates (log p for log parameters); ``condition_number`` of
    ``J^T J``; ``sensitivities[target][parameter]`` = d log(model) / d log(parameter)."""

    parameters: dict
    initial: dict
    standard_errors: dict
    relative_standard_errors: dict
    log: dict
    targets: list
    observed: np.ndarray
    model: np.ndarray
    residuals: np.ndarray
    jacobian: np.ndarray
    covariance: np.ndarray
    covariance_unscaled: np.ndarray
    condition_number: float
    dof: int
    cost: float
    success: bool
    message: str
    nfev: int
    failures: int
    sensitivities: dict
    scene: dict = field(repr=False)
    optimize: object = field(repr=False)

    def summary(self) -> str:
        lines = [f"calibration: {'converged' if self.success else 'NOT converged'} ({self.message}); "
                 f"{self.nfev} model runs, cost {self.cost:.3g}, dof {self.dof}, cond(J^T J) {self.condition_number:.3g}"]
        for name, value in self.parameters.items():
            se = self.standard_errors[name]
            err = f" +- {se:.3g} ({100 * self.relative_standard_errors[name]:.2g} %)" if math.isfinite(se) else \
                " (no standard error: dof = 0)"
            lines.append(f"  {name:>24} = {value:.10g}{err}  (from {self.initial[name]:g}"
                         f"{', log space' if self.log[name] else ''})")
        for tg, obs, mod, res in zip(self.targets, self.observed, self.model, self.residuals):
            sens = ", ".join(f"{p} {s:+.3g}" for p, s in self.sensitivities[tg.label].items())
            lines.append(f"  {tg.label:>24}: observed {obs:.8g}, model {mod:.8g}, residual {res:+.3g}; "
                         f"d log/d log: {sens}")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """A JSON-ready record (NaN written as None)."""
        def f(x):
            x = float(x)
            return x if math.isfinite(x) else None
        return {"parameters": {k: f(v) for k, v in self.parameters.items()},
                "initial": dict(self.initial), "log": dict(self.log),
                "standard_errors": {k: f(v) for k, v in self.standard_errors.items()},
                "relative_standard_errors": {k: f(v) for k, v in self.relative_standard_errors.items()},
                "targets": [{"label": t.label, "observed": f(o), "model": f(m), "residual": f(r)}
                            for t, o, m, r in zip(self.targets, self.observed, self.model, self.residuals)],
                "condition_number": f(self.condition_number), "dof": self.dof, "cost": f(self.cost),
                "success": bool(self.success), "message": self.message, "nfev": self.nfev,
                "failures": self.failures,
                "sensitivities": {k: {p: f(s) for p, s in v.items()} for k, v in self.sensitivities.items()}}


def calibrate(scene, parameters, targets, *, overrides=None, log=None, absolute_sigma=False, diff_step=1e-4,
              jac="3-point", method="trf", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=200,
              verbose=0) -> CalibrationResult:
    """Fit ``parameters`` of ``scene`` to ``targets`` by nonlinear least squares.

    * ``scene`` -- a scene mapping, a path or a built-in name; ``overrides`` ``{name: value}`` are
      set first (e.g. ``{"run.nodes_per_layer": 8}``);
    * ``parameters`` -- ``{name: initial}``, ``{name: (initial, lo, hi)}`` or
      ``{name: {"initial": v, "bounds": (lo, hi), "log": bool}}``; names as in :mod:`biogrowth.studies.parameters`;
    * ``targets`` -- see the module doc (:func:`thickening`, :func:`observations`);
    * ``log`` -- None: fit parameters with a positive initial value in log space unless their lower
      bound is negative (pass ``log=False``, or ``{name: False}``, for a parameter that may change
      sign); True / False for all; a dict for some;
    * ``diff_step``, ``jac`` -- the finite-difference Jacobian of ``least_squares`` (relative step
      in the fitted coordinates; central differences by default, robust to the time integrator's
      ``rtol`` noise); the rest goes to ``least_squares``.

    A model that fails at a trial point (no equilibrium, an invalid value) counts in ``failures``
    and returns large residuals there, so that the step is refused; a failure at the initial
    values raises.
    """
    from scipy.optimize import least_squares

    base = base_dict(scene)
    if overrides:
        base = apply_resolved(base, [resolve_parameter(base, n) for n in overrides], dict(overrides))
    specs = _parse_parameters(parameters, log)
    resolved = [resolve_parameter(base, s.name) for s in specs]
    tgs = parse_targets(targets)
    observed = np.array([t.value for t in tgs])
    scale = np.array([t.scale for t in tgs])
    n, m = len(specs), len(tgs)

    def values_of(x):
        return {s.name: float(math.exp(v)) if s.log else float(v) for s, v in zip(specs, x)}

    cache: dict[bytes, np.ndarray] = {}
    count = {"runs": 0, "failures": 0}
    penalty = {"value": None}

    def model_at(x):
        key = np.asarray(x, dtype=float).tobytes()
        if key not in cache:
            count["runs"] += 1
            cache[key] = model_values(apply_resolved(base, resolved, values_of(x)), tgs)
        return cache[key]

    def fun(x):
        try:
            return (model_at(x) - observed) / scale
        except BiogrowthError:
            if penalty["value"] is None:
                raise
            count["failures"] += 1
            return penalty["value"]

    x0 = np.array([math.log(s.initial) if s.log else s.initial for s in specs])
    lower = np.array([(math.log(s.lower) if s.lower > 0 else -math.inf) if s.log else s.lower for s in specs])
    upper = np.array([math.log(s.upper) if s.log else s.upper for s in specs])
    r0 = fun(x0)                                  # raises if the model fails at the initial values
    penalty["value"] = np.full(m, 1e3 * (1.0 + float(np.abs(r0).max())))
    res = least_squares(fun, x0, jac=jac, bounds=(lower, upper), method=method, diff_step=diff_step,
                        x_scale=1.0, xtol=xtol, ftol=ftol, gtol=gtol, max_nfev=max_nfev, verbose=verbose)
    x = res.x
    fitted = values_of(x)
    J = np.asarray(res.jac, dtype=float)
    residuals = np.asarray(res.fun, dtype=float)
    model = observed + scale * residuals
    JTJ = J.T @ J
    cond = float(np.linalg.cond(JTJ)) if np.all(np.isfinite(JTJ)) else math.inf
    unscaled = np.linalg.pinv(JTJ)
    dof = m - n
    if absolute_sigma:
        cov = unscaled
    elif dof > 0:
        cov = unscaled * float(residuals @ residuals) / dof
    else:
        cov = np.full((n, n), np.nan)
    se_fit = np.sqrt(np.clip(np.diag(cov), 0, None))
    se, rel = {}, {}
    for s, v, e in zip(specs, x, se_fit):
        p = fitted[s.name]
        se[s.name] = float(p * e) if s.log else float(e)
        rel[s.name] = float(e) if s.log else (float(e / abs(p)) if p != 0 else math.inf)
    sens = {}
    for i, tg in enumerate(tgs):
        row = {}
        for j, s in enumerate(specs):
            dm_dx = scale[i] * J[i, j]
            dm_dlogp = dm_dx if s.log else dm_dx * fitted[s.name]
            row[s.name] = float(dm_dlogp / model[i]) if model[i] != 0 else math.nan
        sens[tg.label] = row
    return CalibrationResult(
        parameters=fitted, initial={s.name: s.initial for s in specs}, standard_errors=se,
        relative_standard_errors=rel, log={s.name: s.log for s in specs}, targets=tgs, observed=observed,
        model=model, residuals=residuals, jacobian=J, covariance=cov, covariance_unscaled=unscaled,
        condition_number=cond, dof=dof, cost=float(res.cost), success=bool(res.success), message=str(res.message),
        nfev=count["runs"], failures=count["failures"], sensitivities=sens,
        scene=apply_resolved(base, resolved, {k: plain(v) for k, v in fitted.items()}), optimize=res)
