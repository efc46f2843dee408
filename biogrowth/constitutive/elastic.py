"""The elastic-energy contract (MODEL.md §3-4).

An elastic energy is a function of the nine invariants ``I = (I1, ..., I9)`` of the elastic
right Cauchy-Green tensor (MODEL.md §3). Everything the solver needs from a law is its value,
its gradient ``W_i = dW/dI_i`` and its Hessian ``W_ij``; the chain rule to stress, driving force
and tangent lives once, in :mod:`biogrowth.kinematics` and :mod:`biogrowth.mechanics`.

Arrays: ``I`` has shape ``(9, *points)``; ``gradient`` returns ``(9, *points)`` and ``hessian``
``(9, 9, *points)``. Row ``k`` is invariant ``I_{k+1}``.
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..errors import InvalidInputError, check_number, plain, short_repr

from .batch import Batchable

N_INVARIANTS = 9


def check_fiber_angles(angles, key="fiber_angles") -> tuple[float, float]:
    """Two finite angles in [-90, 90] degrees (from the circumferential direction)."""
    rule = f"{key} must be two angles in [-90, 90] degrees (e.g. [29, -29])"
    angles = plain(angles)
    if isinstance(angles, (str, bytes, dict)) or not hasattr(angles, "__len__") or len(angles) != 2:
        raise InvalidInputError(f"{rule}; got {short_repr(angles)}", key=key)
    out = tuple(check_number(a, key) for a in angles)
    if not all(-90.0 <= a <= 90.0 for a in out):
        raise InvalidInputError(f"{rule}; got {list(out)}", key=key)
    return out


class ElasticEnergy(Batchable, ABC):
    """Strain energy per unit grown volume, ``W_e(I1, ..., I9)`` (MODEL.md §4).

    Subclasses implement :meth:`energy`, :meth:`gradient` and :meth:`hessian`, and set
    ``fiber_angles`` (degrees, from the circumferential direction) when they use I4..I9.
    """

    #: the two fibre angles ``(gamma1, gamma2)`` in degrees, or ``None`` for an isotropic law
    fiber_angles: tuple[float, float] | None = None
    #: scene-file name of the law (see :mod:`biogrowth.scene`)
    law: str = ""

    @abstractmethod
    def energy(self, I: np.ndarray) -> np.ndarray:
        """``W_e`` at each point."""

    @abstractmethod
    def gradient(self, I: np.ndarray) -> np.ndarray:
        """``W_i = dW_e/dI_i``, shape ``(9, *points)``."""

    @abstractmethod
    def hessian(self, I: np.ndarray) -> np.ndarray:
        """``W_ij = d2W_e/dI_i dI_j``, shape ``(9, 9, *points)``."""

    def derivatives(self, I, second: bool = True):
        """``(W, W_i, W_ij)`` in one call (``W_ij`` is None unless ``second``); override to share work."""
        return self.energy(I), self.gradient(I), self.hessian(I) if second else None

    @abstractmethod
    def parameters(self) -> dict:
        """The constructor arguments, as a scene file writes them."""

    @property
    def invariants_used(self) -> tuple[int, ...]:
        """Rows ``k`` (invariant ``I_{k+1}``) the energy depends on; derivatives elsewhere are zero
        and the solver skips them. Override to declare fewer (the contract test checks it)."""
        return tuple(range(N_INVARIANTS))

    @property
    def uses_fibers(self) -> bool:
        """True when the law depends on I4..I9 (so the fibre invariants must be computed)."""
        return self.fiber_angles is not None

    @property
    def families_alike(self) -> bool:
        """True when the energy is unchanged if the two fibre families swap (``I4 <-> I6``,
        ``I5 <-> I7``): with mirror fibres (``gamma2 = -gamma1``) the law is then orthotropic and
        ``sigma_tz`` vanishes (MODEL.md §4), so the solver does not compute it. True for an
        isotropic law; a fibre law that has it says so (HGO), and the contract test checks the swap."""
        return not self.uses_fibers

    def __add__(self, other: ElasticEnergy) -> ElasticEnergy:
        return ElasticSum([self, other])

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.parameters().items())
        return f"{type(self).__name__}({args})"


class ElasticSum(ElasticEnergy):
    """A sum of elastic energies: values and derivatives add (felupe-style composition)."""

    law = "sum"

    def __init__(self, terms):
        flat = []
        for term in terms:
            if not isinstance(term, ElasticEnergy):
                raise InvalidInputError(f"an elastic sum adds ElasticEnergy terms; got {short_repr(term)}",
                                        key="terms")
            flat.extend(term.terms if isinstance(term, ElasticSum) else [term])
        angles = {t.fiber_angles for t in flat if t.fiber_angles is not None}
        if len(angles) > 1:
            raise InvalidInputError(
                f"elastic terms of one layer must share their fibre angles; got {sorted(angles)}")
        if not flat:
            raise InvalidInputError("an elastic sum needs at least one term", key="terms")
        self.terms = tuple(flat)
        self.fiber_angles = angles.pop() if angles else None

    @property
    def invariants_used(self):
        return tuple(sorted(set().union(*(t.invariants_used for t in self.terms))))

    @property
    def families_alike(self):
        return all(t.families_alike for t in self.terms)

    def energy(self, I):
        return sum(t.energy(I) for t in self.terms)

    def gradient(self, I):
        return sum(t.gradient(I) for t in self.terms)

    def hessian(self, I):
        return sum(t.hessian(I) for t in self.terms)

    def parameters(self):
        return {"terms": [dict(law=t.law, **t.parameters()) for t in self.terms]}

    def structure(self):
        return (type(self),) + tuple(t.structure() for t in self.terms)


def zeros_gradient(I: np.ndarray) -> np.ndarray:
    """A zero gradient shaped like ``I``."""
    return np.zeros_like(I, dtype=float)


def zeros_hessian(I: np.ndarray) -> np.ndarray:
    """A zero Hessian for invariants shaped like ``I``."""
    return np.zeros((N_INVARIANTS,) + I.shape, dtype=float)
