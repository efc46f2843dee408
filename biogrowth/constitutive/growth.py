"""The growth-energy contract and the paper's quadratic growth energy (MODEL.md §6).

A growth energy per unit grown volume has a local part ``psi(g, I)`` and a gradient part
``kappa_hat/2 |grad g|^2`` with ``|grad g|^2 = exp(-2 omega1) g_R^2``. The solver sees the local
part only through ``psi``, ``dpsi/dg``, ``d2psi/dg2`` and, for laws whose moduli depend on the
deformation, ``dpsi/dI_i``, ``d2psi/dI_i dI_j`` and ``d2psi/dg dI_i``.

Parameters that step in time (a ``kappa_g`` schedule) are handled by :meth:`GrowthEnergy.frozen`:
on each interval between :meth:`breakpoints` the solver uses a law with constant parameters, so
the integrator restarts exactly at every step.
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..errors import InvalidInputError, check_number, check_pairs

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


class GrowthEnergy(Batchable, ABC):
    """Growth energy ``W_g = psi(g, I) + kappa_hat/2 |grad g|^2`` per unit grown volume."""

    law: str = ""
    #: gradient modulus ``kappa_hat`` (kPa mm^2); 0 switches the gradient term off
    kappa_hat: float = 0.0
    #: True when ``psi`` depends on the invariants (its I-derivatives then enter the stress)
    depends_on_invariants: bool = False

    @abstractmethod
    def energy(self, g, I):
        """``psi(g, I)``."""

    @abstractmethod
    def dg(self, g, I):
        """``dpsi/dg`` at fixed invariants."""

    @abstractmethod
    def dgdg(self, g, I):
        """``d2psi/dg2`` at fixed invariants."""

    def dI(self, g, I):
        """``dpsi/dI_i``, shape ``(9, *points)``."""
        return np.zeros((N_INVARIANTS,) + np.shape(g))

    def dIdI(self, g, I):
        """``d2psi/dI_i dI_j``, shape ``(9, 9, *points)``."""
        return np.zeros((N_INVARIANTS, N_INVARIANTS) + np.shape(g))

    def dgdI(self, g, I):
        """``d2psi/dg dI_i``, shape ``(9, *points)``."""
        return np.zeros((N_INVARIANTS,) + np.shape(g))

    def breakpoints(self) -> list[float]:
        """Times at which a parameter steps (the integrator restarts there)."""
        return []

    def frozen(self, t: float) -> GrowthEnergy:
        """The law with its parameters as they hold just after time ``t``."""
        return self

    @abstractmethod
    def parameters(self) -> dict:
        """The constructor arguments, as a scene file writes them."""

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.parameters().items())
        return f"{type(self).__name__}({args})"


class QuadraticGrowthEnergy(GrowthEnergy):
    """``W_g = kappa_g/2 (g-1)^2 + kappa_hat/2 |grad g|^2`` (paper eq. Anisotropic-Growth-Energy-Gradient).

    ``kappa_g`` (kPa) is a number or a step :class:`Schedule` ``[[t, value], ...]``;
    ``kappa_hat`` (kPa mm^2) is a number.
    """

    law = "quadratic"
    batch_parameters = ("modulus", "kappa_hat")

    def __init__(self, kappa_g: float | list[tuple[float, float]], kappa_hat: float = 0.0):
        try:
            self.kappa_g = kappa_g if isinstance(kappa_g, Schedule) else Schedule(
                kappa_g, "kappa_g", value_rule={"ge": 0, "unit": "kPa"})
        except InvalidInputError as err:
            raise InvalidInputError(str(err), key="kappa_g") from None
        if any(v < 0 for v in self.kappa_g.values):
            raise InvalidInputError(f"kappa_g must be >= 0 kPa; got {self.kappa_g.values}", key="kappa_g")
        self.kappa_hat = check_number(kappa_hat, "kappa_hat", ge=0, unit="kPa mm^2",
                                      hint="use kappa_hat = 0 to switch the gradient term off")
        #: the kappa_g in effect: the schedule's first value (a law frozen in time has only one)
        self.modulus = self.kappa_g.steps[0][1]

    def structure(self):
        # variants batch together when their schedules step at the same times (kappa_g's values and
        # kappa_hat may differ; a subclass's other parameters may not)
        rest = {k: v for k, v in self.parameters().items() if k not in ("kappa_g", "kappa_hat")}
        return (type(self), repr(sorted(rest.items())), tuple(self.kappa_g.breakpoints), self.kappa_hat > 0)

    def energy(self, g, I):
        return 0.5 * self.modulus * (g - 1.0) ** 2

    def dg(self, g, I):
        return self.modulus * (g - 1.0)

    def dgdg(self, g, I):
        return self.modulus * np.ones(np.shape(g))

    def breakpoints(self):
        return self.kappa_g.breakpoints

    def frozen(self, t):
        if len(self.kappa_g.steps) == 1:
            return self
        return QuadraticGrowthEnergy(self.kappa_g(t), self.kappa_hat)

    def parameters(self):
        return {"kappa_g": self.kappa_g.to_scene(), "kappa_hat": self.kappa_hat}
