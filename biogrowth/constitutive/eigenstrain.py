"""Eigenstrain fields ``omega1(R)``, ``omega2(R)`` of the initial material metric (MODEL.md §2)."""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..errors import InvalidInputError, check_number


class EigenstrainField(ABC):
    """A radial field ``omega(R)``: ``G0 = diag(exp(2 omega1), R^2 exp(2 omega2), 1)``."""

    @abstractmethod
    def __call__(self, R):
        """``omega`` at the referential radii ``R`` (mm)."""

    @abstractmethod
    def to_scene(self):
        """The scene-file form: a number or ``{a: ..., b: ...}``."""

    @property
    def is_zero(self) -> bool:
        return False

    def __repr__(self):
        return f"{type(self).__name__}({self.to_scene()!r})"


class ConstantEigenstrain(EigenstrainField):
    """``omega = value``."""

    def __init__(self, value: float = 0.0):
        self.value = check_number(value, "eigenstrain", hint="an eigenstrain is a number or {a: ..., b: ...}")

    def __call__(self, R):
        return np.full(np.shape(R), self.value)

    @property
    def is_zero(self):
        return self.value == 0.0

    def to_scene(self):
        return self.value


class LinearEigenstrain(EigenstrainField):
    """``omega = a + b R`` (R in mm; the paper's ``omega2 = -1.9 + 1.54 R``)."""

    def __init__(self, a: float, b: float):
        self.a = check_number(a, "eigenstrain a")
        self.b = check_number(b, "eigenstrain b", unit="per mm")

    def __call__(self, R):
        return self.a + self.b * np.asarray(R, dtype=float)

    @property
    def is_zero(self):
        return self.a == 0.0 and self.b == 0.0

    def to_scene(self):
        return {"a": self.a, "b": self.b}


def as_eigenstrain(value) -> EigenstrainField:
    """Accept a field, a number, or ``{a, b}``."""
    if isinstance(value, EigenstrainField):
        return value
    if isinstance(value, dict):
        unknown = sorted(str(k) for k in set(value) - {"a", "b"})
        if unknown:
            raise InvalidInputError(f"a linear eigenstrain takes only 'a' and 'b' (omega = a + b R); "
                                    f"got {unknown}")
        return LinearEigenstrain(value.get("a", 0.0), value.get("b", 0.0))
    return ConstantEigenstrain(value)
