"""The growth-energy contract and the paper's quadratic growth energy (MODEL.md §6, §11).

A growth energy per unit grown volume has a local part ``psi(g, I)`` and a gradient part
``sum_k kappa_hat_k/2 |grad g_k|^2`` with ``|grad g_k|^2 = exp(-2 omega1) (d g_k/dR)^2``.

``g`` is the *growth vector*: the unknowns of the scene's growth kinematics, shape
``(m, *points)`` -- one component (``g``) for isotropic growth ``F_g = g I`` (Part I), one per
growing direction (``r``, ``t``, ``z``) for ``F_g = diag(g_r, g_t, g_z)`` (MODEL.md §11). The
solver sees the local part only through ``psi``, its gradient ``dpsi/dg_k`` ``(m, *points)`` and
Hessian ``d2psi/dg_k dg_l`` ``(m, m, *points)`` and, for laws whose moduli depend on the
deformation, ``dpsi/dI_i`` ``(9, *points)``, ``d2psi/dI_i dI_j`` and ``d2psi/dg_k dI_i``
``(m, 9, *points)`` -- as it sees an elastic law through ``W_i``, ``W_ij``.

Before use a law is bound to the kinematics (:meth:`GrowthEnergy.for_growth`): parameters given
per direction (``{r: .., t: .., z: ..}``) are then arranged by component, and a law that couples
the directions (a volumetric term in ``J_g``) can ask ``self.kinematics.volume_ratio(g)``.

Parameters that step in time (a ``kappa_g`` schedule) are handled by :meth:`GrowthEnergy.frozen`:
on each interval between :meth:`breakpoints` the solver uses a law with constant parameters, so
the integrator restarts exactly at every step.
"""
from __future__ import annotations

import copy
from abc import ABC, abstractmethod

import numpy as np

from ..errors import InvalidInputError, check_number, check_pairs, short_repr

from .batch import Batchable
from .elastic import N_INVARIANTS


class Schedule:
    """A piecewise-constant value in time: ``[[t0, v0], [t1, v1], ...]`` holds ``v_k`` from ``t_k`` on.

    Before ``t0`` the first value holds. A plain number is a constant schedule.
    """

    def __init__(self, steps, key: str = "schedule", value_rule: dict | None = None):
        self.steps = check_pairs(steps, key, value_rule=value_rule)

    def __call__(self, t: float) -> float:
        value = self.steps[0][1]
        for tk, vk in self.steps:
            if t >= tk:
                value = vk
        return value

    @property
    def values(self) -> list[float]:
        return [v for _, v in self.steps]

    @property
    def breakpoints(self) -> list[float]:
        return [t for t, _ in self.steps[1:]]

    def to_scene(self):
        return self.steps[0][1] if len(self.steps) == 1 else [list(s) for s in self.steps]


def per_direction(value, key, check):
    """A parameter given once or per direction: ``check(v, key)`` of a number, or a dict of them by
    direction ``r``, ``t``, ``z`` (MODEL.md §11: one value means the same in every growing direction)."""
    if not isinstance(value, dict):
        return check(value, key)
    if not value or any(d not in ("r", "t", "z") for d in value):
        raise InvalidInputError(f"{key} per direction must be a mapping from r, t, z to values; got "
                                f"{short_repr(value)}", key=key)
    return {d: check(value[d], f"{key}.{d}") for d in ("r", "t", "z") if d in value}


def by_component(value, key, kinematics):
    """A parameter from :func:`per_direction` as one value per unknown of ``kinematics`` (a list)."""
    if not isinstance(value, dict):
        return [value] * kinematics.m
    if kinematics.components == ("g",):
        raise InvalidInputError(f"{key} is given per direction ({', '.join(value)}), but growth is isotropic "
                                "(F_g = g I has one growth factor): give one value, or make growth anisotropic "
                                "with growth.directions (Simulation(..., directions=...))", key=key)
    missing = [d for d in kinematics.components if d not in value]
    extra = [d for d in value if d not in kinematics.components]
    if missing or extra:
        what = (f"no value for the growing direction(s) {', '.join(missing)}" if missing else
                f"a value for direction(s) {', '.join(extra)} that do not grow")
        raise InvalidInputError(f"{key} gives {what}; growth.directions are {list(kinematics.components)}: give "
                                f"one value per growing direction, or a single number for all", key=key)
    return [value[d] for d in kinematics.components]


class GrowthEnergy(Batchable, ABC):
    """Growth energy ``W_g = psi(g, I) + sum_k kappa_hat_k/2 |grad g_k|^2`` per unit grown volume.

    ``g`` is the growth vector ``(m, *points)`` of the module docstring.
    """

    law: str = ""
    #: gradient modulus ``kappa_hat`` (kPa mm^2), a number or one per direction; 0 switches the term off
    kappa_hat: float | dict = 0.0
    #: True when ``psi`` depends on the invariants (its I-derivatives then enter the stress)
    depends_on_invariants: bool = False
    #: the growth kinematics the law is bound to (:meth:`for_growth`), None before
    kinematics = None
    #: ``kappa_hat`` per unknown ``(m, 1)``, set by :meth:`for_growth`
    gradient_moduli = None

    @abstractmethod
    def energy(self, g, I):
        """``psi(g, I)``, shape ``points``."""

    @abstractmethod
    def dg(self, g, I):
        """``dpsi/dg_k`` at fixed invariants, ``(m, *points)``."""

    @abstractmethod
    def dgdg(self, g, I):
        """``d2psi/dg_k dg_l`` at fixed invariants, ``(m, m, *points)``."""

    def dI(self, g, I):
        """``dpsi/dI_i``, shape ``(9, *points)``."""
        return np.zeros((N_INVARIANTS,) + np.shape(g)[1:])

    def dIdI(self, g, I):
        """``d2psi/dI_i dI_j``, shape ``(9, 9, *points)``."""
        return np.zeros((N_INVARIANTS, N_INVARIANTS) + np.shape(g)[1:])

    def dgdI(self, g, I):
        """``d2psi/dg_k dI_i``, shape ``(m, 9, *points)``."""
        return np.zeros((np.shape(g)[0], N_INVARIANTS) + np.shape(g)[1:])

    def for_growth(self, kinematics) -> GrowthEnergy:
        """The law bound to ``kinematics`` (see the module docstring); checks per-direction parameters."""
        out = copy.copy(self)
        out.kinematics = kinematics
        out.gradient_moduli = np.reshape(np.asarray(by_component(self.kappa_hat, "kappa_hat", kinematics),
                                                    dtype=float), (-1, 1))
        k = out.gradient_moduli[:, 0]
        if (k > 0).any() and not (k > 0).all():
            raise InvalidInputError(
                f"kappa_hat must be positive in every growing direction or zero in all; got {self.kappa_hat!r} "
                "(MODEL.md §11: otherwise J_g may jump at an interface where g_k is continuous, and the flux "
                "condition becomes nonlinear)", key="kappa_hat")
        return out

    @property
    def has_gradient(self) -> bool:
        """Does the gradient term act (``kappa_hat > 0``)?"""
        k = self.kappa_hat
        return any(v > 0 for v in k.values()) if isinstance(k, dict) else k > 0

    def breakpoints(self) -> list[float]:
        """Times at which a parameter steps (the integrator restarts there)."""
        return []

    def frozen(self, t: float) -> GrowthEnergy:
        """The law with its parameters as they hold just after time ``t`` (bound as this one is)."""
        return self

    @abstractmethod
    def parameters(self) -> dict:
        """The constructor arguments, as a scene file writes them."""

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.parameters().items())
        return f"{type(self).__name__}({args})"


class QuadraticGrowthEnergy(GrowthEnergy):
    """``W_g = sum_k kappa_g,k/2 (g_k-1)^2 + kappa_hat_k/2 |grad g_k|^2`` (paper eq.
    Anisotropic-Growth-Energy-Gradient; MODEL.md §6, §11).

    ``kappa_g`` (kPa) is a number or a step :class:`Schedule` ``[[t, value], ...]``, or (anisotropic
    growth) a mapping of them by direction ``{r: .., t: .., z: ..}``; ``kappa_hat`` (kPa mm^2) a
    number or a mapping by direction. One value means the same in every growing direction.
    """

    law = "quadratic"
    batch_parameters = ("modulus", "gradient_moduli")

    def __init__(self, kappa_g: float | list[tuple[float, float]] | dict, kappa_hat: float | dict = 0.0):
        def schedule(v, key):
            try:
                out = v if isinstance(v, Schedule) else Schedule(v, key, value_rule={"ge": 0, "unit": "kPa"})
            except InvalidInputError as err:
                raise InvalidInputError(str(err), key="kappa_g") from None
            if any(x < 0 for x in out.values):
                raise InvalidInputError(f"{key} must be >= 0 kPa; got {out.values}", key="kappa_g")
            return out
        self.kappa_g = per_direction(kappa_g, "kappa_g", schedule)
        self.kappa_hat = per_direction(kappa_hat, "kappa_hat", lambda v, key: check_number(
            v, key, ge=0, unit="kPa mm^2", hint="use kappa_hat = 0 to switch the gradient term off"))
        #: the kappa_g in effect, one per unknown ``(m, 1)`` (the schedules' first values; a frozen law has
        #: only one) and kappa_hat per unknown: for one value, bound to one unknown until :meth:`for_growth`
        self.modulus = None if isinstance(self.kappa_g, dict) else np.array([[self.kappa_g.steps[0][1]]])
        self.gradient_moduli = None if isinstance(self.kappa_hat, dict) else np.array([[self.kappa_hat]])

    def _schedules(self):
        return list(self.kappa_g.values()) if isinstance(self.kappa_g, dict) else [self.kappa_g]

    def for_growth(self, kinematics):
        out = super().for_growth(kinematics)
        out.modulus = np.array([[s.steps[0][1]] for s in by_component(self.kappa_g, "kappa_g", kinematics)])
        return out

    def structure(self):
        # variants batch together when their schedules step at the same times (kappa_g's values and
        # kappa_hat may differ; a subclass's other parameters may not)
        rest = {k: v for k, v in self.parameters().items() if k not in ("kappa_g", "kappa_hat")}
        per = {k: sorted(v) if isinstance(v, dict) else None for k, v in (("kappa_g", self.kappa_g),
                                                                            ("kappa_hat", self.kappa_hat))}
        return (type(self), repr(sorted(rest.items())), repr(per), tuple(self.breakpoints()), self.has_gradient,
                self.kinematics)

    def energy(self, g, I):
        return (0.5 * self.modulus * (g - 1.0) ** 2).sum(axis=0)

    def dg(self, g, I):
        return self.modulus * (g - 1.0)

    def dgdg(self, g, I):
        m = np.shape(g)[0]
        return np.eye(m)[:, :, None] * (self.modulus * np.ones(np.shape(g)[1:]))

    def breakpoints(self):
        return sorted({t for s in self._schedules() for t in s.breakpoints})

    def frozen(self, t):
        if not self.breakpoints():
            return self
        kappa = ({d: s(t) for d, s in self.kappa_g.items()} if isinstance(self.kappa_g, dict)
                 else self.kappa_g(t))
        out = type(self)(kappa, self.kappa_hat)
        return out if self.kinematics is None else out.for_growth(self.kinematics)

    def parameters(self):
        kappa = ({d: s.to_scene() for d, s in self.kappa_g.items()} if isinstance(self.kappa_g, dict)
                 else self.kappa_g.to_scene())
        return {"kappa_g": kappa, "kappa_hat": dict(self.kappa_hat) if isinstance(self.kappa_hat, dict)
                else self.kappa_hat}
