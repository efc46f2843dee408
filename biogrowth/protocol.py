"""Loading in time (MODEL.md §5): internal pressure, one axial control, and the pressure feedback
``p_i = p(t) (r_i / r_i(t_f))^n`` of MODEL.md §13."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InvalidInputError, check_number, check_pairs, short_repr


class PiecewiseLinear:
    """``[[t0, v0], [t1, v1], ...]`` interpolated linearly, held constant outside; a number is constant."""

    def __init__(self, points, key: str = "value", value_rule: dict | None = None):
        pts = check_pairs(points, key, value_rule=value_rule)
        self.points = pts
        self._t = np.array([t for t, _ in pts])
        self._v = np.array([v for _, v in pts])

    def __call__(self, t):
        return float(np.interp(t, self._t, self._v))

    def slope(self, t):
        """Slope on the piece that contains ``t`` (pass a time strictly inside the piece)."""
        k = np.searchsorted(self._t, t, side="right") - 1
        if k < 0 or k >= len(self._t) - 1:
            return 0.0
        return float((self._v[k + 1] - self._v[k]) / (self._t[k + 1] - self._t[k]))

    @property
    def breakpoints(self):
        return list(self._t)

    def to_scene(self):
        return self.points[0][1] if len(self.points) == 1 else [list(p) for p in self.points]


@dataclass(frozen=True)
class Load:
    """The load at one instant: pressure and the axial condition, with their rates."""

    p_i: float
    dp_i: float
    mode: str            # "stretch", "force" (wall force N) or "closed_end" (end force F)
    value: float         # lam, N or F
    rate: float          # its time derivative
    exponent: float = 0.0    # pressure feedback n: p_i = p_i(t) (s / s_ref)^(n/2) (MODEL.md §13)
    s_ref: float = 1.0       # r_i(t_f)^2, frozen at the feedback time


class Protocol:
    """Internal pressure ``p_i(t)`` (kPa, piecewise linear) and one axial control.

    ``axial`` is one of (MODEL.md §5, INTERFACE.md):

    * ``{"stretch": lam}`` or ``{"stretch": [[t, lam], ...]}`` -- stretch control;
    * ``{"stretch": lam, "force_control_from": T}`` -- stretch until ``T``, then hold the wall
      force ``N`` reached at ``T`` (the paper-like protocol);
    * ``{"force": [[t, N], ...]}`` -- wall force ``N = 2 pi Int sigma_zz r dr`` (kPa mm^2);
    * ``{"closed_end_force": [[t, F], ...]}`` -- external end force, ``N = F + pi r_i^2 p_i``.

    ``pressure_feedback = {"exponent": n, "from": t_f}`` makes the applied pressure follow the lumen,
    ``p_i = p(t) (r_i / r_i(t_f))^n`` from ``t_f`` on (MODEL.md §13; ``from`` omitted: the
    homeostatic time, which the :class:`~biogrowth.simulation.Simulation` knows). ``n = 0`` is
    no feedback.
    """

    def __init__(self, pressure, axial=None, pressure_feedback=None):
        self.pressure = PiecewiseLinear(pressure, "loading.pressure")
        self.feedback_exponent, self.feedback_from = _feedback(pressure_feedback)
        self._feedback_given = pressure_feedback is not None     # written back even with n = 0
        if axial is not None and not isinstance(axial, dict):
            raise InvalidInputError("loading.axial must be a mapping such as {'stretch': 1.0}; "
                                    f"got {short_repr(axial)}", key="loading.axial")
        axial = {"stretch": 1.0} if axial is None else dict(axial)
        modes = [k for k in ("stretch", "force", "closed_end_force") if k in axial]
        unknown = set(axial) - {"stretch", "force", "closed_end_force", "force_control_from"}
        if unknown or len(modes) != 1:
            raise InvalidInputError(
                "loading.axial must have exactly one of 'stretch', 'force', 'closed_end_force' "
                f"(and 'force_control_from' only with 'stretch'); got {sorted(axial)}")
        self.mode = {"stretch": "stretch", "force": "force", "closed_end_force": "closed_end"}[modes[0]]
        rule = {"gt": 0, "hint": "a stretch is a ratio of lengths, e.g. 1.0"} if self.mode == "stretch" else None
        self.axial = PiecewiseLinear(axial[modes[0]], f"loading.axial.{modes[0]}", value_rule=rule)
        self.force_control_from = axial.get("force_control_from")
        if self.force_control_from is not None:
            if self.mode != "stretch":
                raise InvalidInputError("loading.axial.force_control_from needs 'stretch' control before it; "
                                        f"got {sorted(axial)}", key="loading.axial.force_control_from")
            self.force_control_from = check_number(
                self.force_control_from, "loading.axial.force_control_from", ge=0,
                hint="it is the time from which the wall force reached then is held")

    def load(self, t: float, t_piece: float | None = None, frozen_force: float | None = None,
             frozen_radius: float | None = None) -> Load:
        """The load at ``t``; rates are those of the piece containing ``t_piece`` (default ``t``).

        After ``force_control_from`` the axial condition is the wall force ``frozen_force``; with
        pressure feedback and the inner radius ``frozen_radius = r_i(t_f)`` known (the caller
        freezes it at the feedback time), the pressure follows the lumen.
        """
        tp = t if t_piece is None else t_piece
        p, dp = self.pressure(t), self.pressure.slope(tp)
        fb = {} if frozen_radius is None or self.feedback_exponent == 0 else {
            "exponent": self.feedback_exponent, "s_ref": float(frozen_radius) ** 2}
        if self.force_control_from is not None and tp > self.force_control_from:
            if frozen_force is None:
                raise InvalidInputError("the wall force to hold after force_control_from is not known yet")
            return Load(p, dp, "force", frozen_force, 0.0, **fb)
        return Load(p, dp, self.mode, self.axial(t), self.axial.slope(tp), **fb)

    def feedback_time(self, homeostatic_time: float) -> float | None:
        """``t_f``, from which the pressure follows the lumen (None without feedback: ``n = 0``)."""
        if self.feedback_exponent == 0:
            return None
        return homeostatic_time if self.feedback_from is None else self.feedback_from

    @property
    def breakpoints(self) -> list[float]:
        """Times where a rate may jump (the integrator restarts there)."""
        times = set(self.pressure.breakpoints) | set(self.axial.breakpoints)
        if self.force_control_from is not None:
            times.add(self.force_control_from)
        if self.feedback_exponent != 0 and self.feedback_from is not None:
            times.add(self.feedback_from)
        return sorted(times)

    def __repr__(self):
        unit = {"stretch": "", "force": " kPa mm^2", "closed_end": " kPa mm^2"}[self.mode]
        held = ("" if self.force_control_from is None
                else f", then the wall force reached at t = {self.force_control_from:g} held")
        feedback = ("" if not self._feedback_given else
                    f", pressure feedback exponent {self.feedback_exponent:g} from t = {self.feedback_from}")
        return (f"Protocol(pressure {self.pressure.to_scene()} kPa, axial {self.mode} "
                f"{self.axial.to_scene()}{unit}{held}{feedback})")

    def to_scene(self) -> dict:
        key = {"stretch": "stretch", "force": "force", "closed_end": "closed_end_force"}[self.mode]
        axial = {key: self.axial.to_scene()}
        if self.force_control_from is not None:
            axial["force_control_from"] = self.force_control_from
        out = {"pressure": self.pressure.to_scene(), "axial": axial}
        if self._feedback_given:
            out["pressure_feedback"] = {"exponent": self.feedback_exponent}
            if self.feedback_from is not None:
                out["pressure_feedback"]["from"] = self.feedback_from
        return out


def _feedback(spec):
    """``(n, t_f or None)`` of a ``pressure_feedback`` mapping (None: ``(0, None)``), checked."""
    if spec is None:
        return 0.0, None
    key = "loading.pressure_feedback"
    if not isinstance(spec, dict):
        raise InvalidInputError(f"{key} must be a mapping such as {{'exponent': 1.0, 'from': 5.0}}; got "
                                f"{short_repr(spec)}", key=key)
    unknown = set(spec) - {"exponent", "from"}
    if unknown or "exponent" not in spec:
        raise InvalidInputError(f"{key} takes 'exponent' (required) and 'from'; got {sorted(spec)}", key=key)
    n = check_number(spec["exponent"], f"{key}.exponent",
                     hint="p_i = p(t) (r_i / r_i(from))^exponent; 0 is no feedback")
    t_f = spec.get("from")
    if t_f is not None:
        t_f = check_number(t_f, f"{key}.from", ge=0, hint="the time whose inner radius the pressure refers to")
    return n, t_f
