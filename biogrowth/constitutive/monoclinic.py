"""A general monoclinic law from a user function of the invariants (MODEL.md §3-4)."""
from __future__ import annotations

from typing import Callable

import numpy as np

from ..errors import InvalidInputError, InvalidTypeError, short_repr

from .elastic import N_INVARIANTS, ElasticEnergy, check_fiber_angles

#: complex-step size: the derivative is exact to rounding for any h this small
COMPLEX_STEP = 1e-30
#: relative step of the central difference used for the Hessian (error ~ step^2 ~ 1e-10)
HESSIAN_STEP = 1e-5


class Invariants:
    """Read-only view of a ``(9, *points)`` array as ``I.I1 ... I.I9`` (also ``I[0] ... I[8]``)."""

    __slots__ = ("_a",)

    def __init__(self, array):
        self._a = array

    def __getitem__(self, k):
        return self._a[k]

    def __getattr__(self, name):
        if name.startswith("I") and name[1:].isdigit() and 1 <= int(name[1:]) <= N_INVARIANTS:
            return self._a[int(name[1:]) - 1]
        raise AttributeError(name)


class Monoclinic(ElasticEnergy):
    """Any monoclinic law ``W(I1, ..., I9)`` given as a Python function.

    ``energy(I)`` receives an :class:`Invariants` view (``I.I1`` ... ``I.I9``, each an array)
    and returns ``W``. Derivatives the user does not supply are computed:

    * ``gradient`` by the complex step ``Im W(I + i h e_k) / h`` (``h = 1e-30``): exact to
      rounding, so ``energy`` must be written with complex-safe operations (numpy ufuncs,
      no ``abs``/``max``/comparisons on the invariants);
    * ``hessian`` by central differences of that gradient with relative step ``1e-5``:
      relative error about ``1e-10``, which only affects Newton's convergence rate, never the
      solution.

    ``gradient(I)`` and ``hessian(I)``, when given, must return ``(9, *points)`` and
    ``(9, 9, *points)`` arrays.
    """

    law = "monoclinic"

    def __init__(self, energy: Callable, fiber_angles=(0.0, 0.0), gradient: Callable | None = None,
                 hessian: Callable | None = None, name: str = "monoclinic"):
        if not callable(energy):
            raise InvalidTypeError(f"Monoclinic needs a callable energy(I), e.g. lambda I: 1.5 * (I.I1 - 3); "
                                   f"got {short_repr(energy)}", key="energy")
        for key, f in (("gradient", gradient), ("hessian", hessian)):
            if f is not None and not callable(f):
                raise InvalidTypeError(f"Monoclinic {key} must be a callable or None; got {short_repr(f)}",
                                       key=key)
        if not isinstance(name, str):
            raise InvalidInputError(f"Monoclinic name must be a string; got {short_repr(name)}", key="name")
        self.fiber_angles = check_fiber_angles(fiber_angles)
        self.name = name
        self._energy, self._gradient, self._hessian = energy, gradient, hessian

    def energy(self, I):
        return np.real(self._energy(Invariants(np.asarray(I))))

    def gradient(self, I):
        if self._gradient is not None:
            return np.asarray(self._gradient(Invariants(np.asarray(I))), dtype=float)
        I = np.asarray(I, dtype=float)
        out = np.empty_like(I)
        for k in range(N_INVARIANTS):
            Ic = I.astype(complex)
            Ic[k] += 1j * COMPLEX_STEP
            out[k] = np.imag(self._energy(Invariants(Ic))) / COMPLEX_STEP
        return out

    def hessian(self, I):
        if self._hessian is not None:
            return np.asarray(self._hessian(Invariants(np.asarray(I))), dtype=float)
        I = np.asarray(I, dtype=float)
        H = np.empty((N_INVARIANTS,) + I.shape)
        for k in range(N_INVARIANTS):
            h = HESSIAN_STEP * np.maximum(1.0, np.abs(I[k]))
            Ip, Im = I.copy(), I.copy()
            Ip[k] += h
            Im[k] -= h
            H[:, k] = (self.gradient(Ip) - self.gradient(Im)) / (2 * h)
        return 0.5 * (H + np.swapaxes(H, 0, 1))

    def parameters(self):
        return {"name": self.name, "fiber_angles": list(self.fiber_angles)}

    def structure(self):
        # the functions are the law: two Monoclinic laws batch together only if they share them
        return super().structure() + (self._energy, self._gradient, self._hessian)
