"""The dissipation-potential contract (MODEL.md §6-7, §11).

A potential ``phi(gdot)`` of the rate of the growth vector (``(m, *points)``, as a growth
energy's ``g``; one component for isotropic growth): convex, ``phi(0) = 0``, ``phi'(0) = 0``.
The growth law is ``phi'(gdot) = driving force``; the dissipation rate ``phi'(gdot) . gdot`` is
then non-negative (MODEL.md §7). A law is bound to the growth kinematics before use
(:meth:`DissipationPotential.for_growth`), as a growth energy is.
"""
from __future__ import annotations

import copy
from abc import ABC, abstractmethod

import numpy as np

from ..errors import check_number

from .batch import Batchable
from .growth import by_component, per_direction


class DissipationPotential(Batchable, ABC):
    """A convex potential ``phi(gdot)`` with ``phi(0) = 0``, ``phi'(0) = 0``, per unit grown volume."""

    law: str = ""
    #: the growth kinematics the law is bound to (:meth:`for_growth`), None before
    kinematics = None

    @property
    def quadratic_modulus(self):
        """The moduli ``K_k`` ``(m, 1)`` (one column per variant once stacked) when ``phi = sum_k K_k/2
        gdot_k^2``, else ``None``; the solver then inverts ``phi'`` in closed form instead of by Newton."""
        return None

    @abstractmethod
    def potential(self, rate):
        """``phi(gdot)``, shape ``points``."""

    @abstractmethod
    def force(self, rate):
        """``phi'(gdot) = dphi/dgdot_k``, the dissipative force, ``(m, *points)``."""

    @abstractmethod
    def stiffness(self, rate):
        """``phi''(gdot) = d2phi/dgdot_k dgdot_l``, positive definite, ``(m, m, *points)``."""

    def dissipation(self, rate):
        """Rate of dissipation ``phi'(gdot) . gdot >= 0``, shape ``points``."""
        return (self.force(rate) * rate).sum(axis=0)

    def for_growth(self, kinematics) -> DissipationPotential:
        """The law bound to ``kinematics`` (parameters per direction arranged by component)."""
        out = copy.copy(self)
        out.kinematics = kinematics
        return out

    @abstractmethod
    def parameters(self) -> dict:
        """The constructor arguments, as a scene file writes them."""

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.parameters().items())
        return f"{type(self).__name__}({args})"


class QuadraticDissipation(DissipationPotential):
    """``phi = sum_k K_k/2 gdot_k^2`` with ``K_k > 0`` (kPa per unit time; paper eq.
    Anisotropic-Dissipation; MODEL.md §6, §11): ``K`` a number (the same in every growing
    direction) or a mapping by direction ``{r: .., t: .., z: ..}``."""

    law = "quadratic"
    batch_parameters = ("moduli",)

    def __init__(self, K: float | dict):
        self.K = per_direction(K, "K", lambda v, key: check_number(
            v, key, gt=0, unit="kPa per unit time",
            hint="K = 0 would make growth instantaneous; take a small positive K"))
        #: ``K_k`` per unknown, ``(m, 1)``: for one value, bound to one unknown until :meth:`for_growth`
        self.moduli = None if isinstance(self.K, dict) else np.array([[self.K]])

    def for_growth(self, kinematics):
        out = super().for_growth(kinematics)
        out.moduli = np.reshape(np.asarray(by_component(self.K, "K", kinematics), dtype=float), (-1, 1))
        return out

    def structure(self):
        return (type(self), repr(sorted(self.K)) if isinstance(self.K, dict) else None, self.kinematics)

    @property
    def quadratic_modulus(self):
        return self.moduli

    def potential(self, rate):
        return 0.5 * (self.moduli * np.square(rate)).sum(axis=0)

    def force(self, rate):
        return self.moduli * np.asarray(rate, dtype=float)

    def stiffness(self, rate):
        m = np.shape(rate)[0]
        out = np.zeros((m,) + np.shape(rate))
        out[np.arange(m), np.arange(m)] = self.moduli * np.ones(np.shape(rate)[1:])
        return out

    def parameters(self):
        return {"K": dict(self.K) if isinstance(self.K, dict) else self.K}
