"""Geometry and material of the tube: :class:`Layer` and :class:`Artery` (MODEL.md §1)."""
from __future__ import annotations

import math

from .constitutive import (DissipationPotential, EigenstrainField, ElasticEnergy, GrowthEnergy,
                           as_eigenstrain)
from .errors import InvalidInputError


class Layer:
    """One wall layer ``inner_radius <= R <= outer_radius`` (mm) with one law of each kind."""

    def __init__(self, inner_radius: float, outer_radius: float, elastic: ElasticEnergy,
                 growth_energy: GrowthEnergy, dissipation: DissipationPotential,
                 omega1: EigenstrainField | float | dict = 0.0,
                 omega2: EigenstrainField | float | dict = 0.0, name: str = "layer"):
        a, b = float(inner_radius), float(outer_radius)
        if not (math.isfinite(a) and math.isfinite(b) and 0 < a < b):
            raise InvalidInputError(
                f"layer {name!r}: radii must be finite with 0 < inner_radius < outer_radius; got {a}, {b}")
        for key, value, kind in (("elastic", elastic, ElasticEnergy),
                                 ("growth_energy", growth_energy, GrowthEnergy),
                                 ("dissipation", dissipation, DissipationPotential)):
            if not isinstance(value, kind):
                raise InvalidInputError(f"layer {name!r}: {key} must be a {kind.__name__}; got {value!r}")
        self.inner_radius, self.outer_radius = a, b
        self.elastic, self.growth_energy, self.dissipation = elastic, growth_energy, dissipation
        self.omega1, self.omega2 = as_eigenstrain(omega1), as_eigenstrain(omega2)
        self.name = str(name)

    @property
    def thickness(self) -> float:
        return self.outer_radius - self.inner_radius

    def __repr__(self):
        return (f"Layer({self.name!r}, {self.inner_radius}..{self.outer_radius} mm, {self.elastic!r}, "
                f"{self.growth_energy!r}, {self.dissipation!r})")


class Artery:
    """Contiguous layers, inside out: each starts where the previous one ends."""

    def __init__(self, layers):
        layers = list(layers)
        if not layers:
            raise InvalidInputError("an artery needs at least one layer")
        for k, (inner, outer) in enumerate(zip(layers, layers[1:])):
            if not math.isclose(inner.outer_radius, outer.inner_radius, rel_tol=0, abs_tol=1e-12):
                raise InvalidInputError(
                    f"layers[{k + 1}] ({outer.name!r}) must start at {inner.outer_radius} mm where "
                    f"layers[{k}] ({inner.name!r}) ends; it starts at {outer.inner_radius} mm")
        names = [layer.name for layer in layers]
        if len(set(names)) != len(names):
            raise InvalidInputError(f"layer names must be unique; got {names}")
        self.layers = tuple(layers)

    @property
    def radii(self) -> list[float]:
        return [self.layers[0].inner_radius] + [layer.outer_radius for layer in self.layers]

    @property
    def inner_radius(self) -> float:
        return self.layers[0].inner_radius

    @property
    def outer_radius(self) -> float:
        return self.layers[-1].outer_radius

    def __len__(self):
        return len(self.layers)

    def __iter__(self):
        return iter(self.layers)

    def __repr__(self):
        return f"Artery({list(self.layers)!r})"
