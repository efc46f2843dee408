"""The dissipation-potential contract (MODEL.md §6-7)."""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..errors import check_number

from .batch import Batchable


class DissipationPotential(Batchable, ABC):
    """A convex potential ``phi(gdot)`` with ``phi(0) = 0``, ``phi'(0) = 0``, per unit grown volume.

    The growth law is ``phi'(gdot) = driving force``; the dissipation rate ``phi'(gdot) gdot``
    is then non-negative (MODEL.md §7).
    """

    law: str = ""
    #: a constant ``phi''`` (``phi = K/2 gdot^2``) when the law is quadratic, else ``None``;
    #: the solver then inverts ``phi'`` in closed form instead of by Newton
    quadratic_modulus: float | None = None

    @abstractmethod
    def potential(self, rate):
        """``phi(gdot)``."""

    @abstractmethod
    def force(self, rate):
        """``phi'(gdot)``, the dissipative force."""

    @abstractmethod
    def stiffness(self, rate):
        """``phi''(gdot) > 0``."""

    def dissipation(self, rate):
        """Rate of dissipation ``phi'(gdot) gdot >= 0``."""
        return self.force(rate) * rate

    @abstractmethod
    def parameters(self) -> dict:
        """The constructor arguments, as a scene file writes them."""

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.parameters().items())
        return f"{type(self).__name__}({args})"


class QuadraticDissipation(DissipationPotential):
    """``phi = K/2 gdot^2`` with ``K > 0`` (kPa per unit time; paper eq. Anisotropic-Dissipation)."""

    law = "quadratic"
    batch_parameters = ("K",)

    def __init__(self, K: float):
        self.K = check_number(K, "K", gt=0, unit="kPa per unit time",
                              hint="K = 0 would make growth instantaneous; take a small positive K")

    @property
    def quadratic_modulus(self):
        return self.K

    def potential(self, rate):
        return 0.5 * self.K * np.square(rate)

    def force(self, rate):
        return self.K * np.asarray(rate, dtype=float)

    def stiffness(self, rate):
        return self.K * np.ones(np.shape(rate))

    def parameters(self):
        return {"K": self.K}
