"""One law for many scene variants: parameters as arrays, one numpy call for every variant.

A law names in ``batch_parameters`` the numeric attributes that may differ between the
variants of one batch (``mu``, ``k1``, ``k2`` of :class:`HGO`, ...). Everything else -- the
class, the other parameters, the switches in :meth:`Batchable.structure` such as "has fibres"
-- must be equal. :func:`stack` returns one law whose batch parameters hold one value per
variant; :func:`expand` repeats them to the points of one call, variant-major (all points of
variant 0, then of variant 1, ...), and the law's formulas broadcast over them unchanged.
"""
from __future__ import annotations

import copy

import numpy as np

from ..errors import InvalidInputError


class Batchable:
    """What a law needs to be evaluated for many variants at once (see the module docstring)."""

    #: numeric attributes that may differ between the variants of one batch
    batch_parameters: tuple[str, ...] = ()
    #: number of variants whose parameters this law holds (set by :func:`stack`)
    variants: int = 1

    def structure(self) -> tuple:
        """Everything that must be equal for two laws to be stacked: the class and the parameters
        outside :attr:`batch_parameters` (override to add switches such as ``k1 > 0``)."""
        rest = {k: v for k, v in self.parameters().items() if k not in self.batch_parameters}
        return (type(self), repr(sorted(rest.items())))


def stack(laws):
    """One law holding the parameters of every law in ``laws`` (one per variant, equal structure)."""
    laws = list(laws)
    first = laws[0]
    if len(laws) == 1:
        return first
    other = next((k for k, law in enumerate(laws) if law.structure() != first.structure()), None)
    if other is not None:
        free = ", ".join(first.batch_parameters) or "none"
        raise InvalidInputError(
            f"laws of different structure cannot be batched: variant {other} has {laws[other]!r}, variant 0 "
            f"{first!r}; variants may differ only in the batch parameters of a law ({free}), and not in a "
            f"switch such as k1 > 0 (fibres) or kappa_hat > 0 (gradient term)")
    out = copy.copy(first)
    if hasattr(first, "terms"):                     # a sum: stack term by term
        out.terms = tuple(stack(t) for t in zip(*(law.terms for law in laws)))
    else:
        for name in first.batch_parameters:           # scalars (V,); per-component columns (m, 1) -> (m, V)
            setattr(out, name, np.concatenate([np.atleast_1d(np.asarray(getattr(law, name), dtype=float))
                                               for law in laws], axis=-1))
    out.variants = len(laws)
    out._expanded = {}
    return out


def expand(law, reps: int):
    """``law`` with each variant's parameters repeated ``reps`` times (the points of one variant
    in a call); a law of one variant is returned as it is."""
    if law.variants == 1:
        return law
    cache = law._expanded
    if reps not in cache:
        out = copy.copy(law)
        if hasattr(law, "terms"):
            out.terms = tuple(expand(t, reps) for t in law.terms)
        else:
            for name in law.batch_parameters:
                setattr(out, name, np.repeat(getattr(law, name), reps, axis=-1))
        out._expanded = {}
        cache[reps] = out
    return cache[reps]
