"""Designs of a study: which variants to run -- a grid, Latin-hypercube samples, or a list as given."""
from __future__ import annotations

import itertools
import math

import numpy as np

from ..errors import InvalidInputError, short_repr
from .parameters import plain


def expand_grid(grid: dict) -> list[dict]:
    """Every combination of a grid ``{name: [values]}``; the first name varies slowest."""
    if not isinstance(grid, dict):
        raise InvalidInputError(f"a grid is a mapping name -> list of values; got {short_repr(grid)}")
    axes = []
    for name, values in grid.items():
        if isinstance(values, np.ndarray):
            values = values.tolist()
        if not isinstance(values, (list, tuple)):
            values = [values]
        if not values:
            raise InvalidInputError(f"grid axis {name!r} has no values")
        axes.append([plain(v) for v in values])
    return [dict(zip(grid, combo)) for combo in itertools.product(*axes)]


def latin_hypercube(bounds: dict, n: int, seed=None, *, log=()) -> list[dict]:
    """``n`` Latin-hypercube samples of ``bounds`` ``{name: (lo, hi)}`` (scipy.stats.qmc).

    Each name in ``log`` (or every name when ``log=True``) is sampled uniformly in log space
    (``0 < lo``). The same ``seed`` gives the same samples.
    """
    from scipy.stats import qmc

    if not isinstance(bounds, dict) or not bounds:
        raise InvalidInputError("latin_hypercube needs bounds {name: (lo, hi), ...}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise InvalidInputError(f"latin_hypercube needs n >= 1 samples; got {short_repr(n)}")
    names = list(bounds)
    in_log = set(names) if log is True else set(log or ())
    lo, hi = [], []
    for name in names:
        try:
            a, b = (float(x) for x in bounds[name])
        except (TypeError, ValueError):
            raise InvalidInputError(f"bounds of {name!r} must be (lo, hi); got {short_repr(bounds[name])}") from None
        if not (math.isfinite(a) and math.isfinite(b) and a < b):
            raise InvalidInputError(f"bounds of {name!r} must be finite with lo < hi; got ({a:g}, {b:g})")
        if name in in_log:
            if a <= 0:
                raise InvalidInputError(f"{name!r} is sampled in log space, so its lower bound must be > 0; "
                                        f"got {a:g}")
            a, b = math.log(a), math.log(b)
        lo.append(a)
        hi.append(b)
    try:
        sampler = qmc.LatinHypercube(d=len(names), rng=seed)
    except TypeError:                                   # scipy < 1.15
        sampler = qmc.LatinHypercube(d=len(names), seed=seed)
    points = qmc.scale(sampler.random(int(n)), lo, hi)
    return [{name: float(math.exp(x) if name in in_log else x) for name, x in zip(names, row)} for row in points]


def variants(grid_or_samples) -> list[dict]:
    """The variants of a grid ``{name: [values]}`` (:func:`expand_grid`) or a list ``[{name: value}, ...]``."""
    if isinstance(grid_or_samples, dict):
        return expand_grid(grid_or_samples)
    if isinstance(grid_or_samples, (list, tuple)):
        out = []
        for k, sample in enumerate(grid_or_samples):
            if not isinstance(sample, dict):
                raise InvalidInputError(f"sample {k} must be a mapping name -> value; got {short_repr(sample)}")
            out.append({name: plain(v) for name, v in sample.items()})
        return out
    raise InvalidInputError("grid_or_samples is a grid {name: [values]} or a list of {name: value}; got "
                            f"{short_repr(grid_or_samples)}")
