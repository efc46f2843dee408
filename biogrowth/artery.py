"""Geometry and material of the tube: :class:`Layer` and :class:`Artery` (MODEL.md §1)."""
from __future__ import annotations

import math

import numpy as np

from .constitutive import (DissipationPotential, EigenstrainField, ElasticEnergy, GrowthEnergy,
                           as_eigenstrain)
from .errors import InvalidInputError, check_items, check_number, short_repr

#: the most layers an artery may have
MAX_LAYERS = 20
#: the longest layer name accepted
MAX_NAME = 100
#: radii accepted (mm)
RADIUS_RANGE = (1e-6, 1e6)
#: the thinnest layer accepted, relative to its outer radius (its nodes must stay distinct)
MIN_RELATIVE_THICKNESS = 1e-6
#: the largest |omega| of an eigenstrain field over a layer (a logarithmic strain)
MAX_EIGENSTRAIN = 5.0


def check_name(name, key, commas: bool = False) -> str:
    """A layer (or, with ``commas``, a scene) name: 1 to ``MAX_NAME`` printable characters.

    Layer names head CSV columns, so they may not hold commas.
    """
    if not isinstance(name, str):
        raise InvalidInputError(f"{key} must be a string; got {short_repr(name)}", key="name")
    if not name or len(name) > MAX_NAME or not name.isprintable() or ("," in name and not commas):
        rule = "printable characters" if commas else "printable characters without commas (it heads CSV columns)"
        raise InvalidInputError(f"{key} must be 1 to {MAX_NAME} {rule}; got {short_repr(name)}", key="name")
    return name


def opening_angle_eigenstrain(alpha) -> float:
    """The constant circumferential eigenstrain of an opening angle ``alpha`` (degrees; MODEL.md §12):
    the stress-free sector closed into a ring by ``theta = k Theta``, ``k = 2 pi / (2 pi - alpha)``,
    is ``omega2 = -ln k = ln(1 - alpha / 360)``."""
    return math.log1p(-alpha / 360.0)


#: the largest opening angle accepted (degrees): its eigenstrain is ``-MAX_EIGENSTRAIN``
MAX_OPENING_ANGLE = 360.0 * -math.expm1(-MAX_EIGENSTRAIN)


class Layer:
    """One wall layer ``inner_radius <= R <= outer_radius`` (mm) with one law of each kind.

    ``opening_angle`` (degrees, ``0 <= alpha < 360``) describes residual stress the way it is
    measured: the layer's stress-free state is a sector of angle ``360 - alpha`` whose radii are
    ``inner_radius``, ``outer_radius``, closed into the ring (MODEL.md §12). It is exactly the
    constant eigenstrain ``omega2 = ln(1 - alpha / 360)`` (:func:`opening_angle_eigenstrain`), so a
    layer takes either an opening angle or an ``omega2``, not both.
    """

    def __init__(self, inner_radius: float, outer_radius: float, elastic: ElasticEnergy,
                 growth_energy: GrowthEnergy, dissipation: DissipationPotential,
                 omega1: EigenstrainField | float | dict = 0.0,
                 omega2: EigenstrainField | float | dict | None = None, name: str = "layer",
                 opening_angle: float | None = None):
        name = check_name(name, "layer name")
        lo, hi = RADIUS_RANGE
        a = check_number(inner_radius, "inner_radius", gt=0, unit="mm")
        b = check_number(outer_radius, "outer_radius", gt=0, unit="mm")
        if not a < b:
            raise InvalidInputError(
                f"layer {name!r}: outer_radius = {b:g} mm must exceed inner_radius = {a:g} mm "
                "(radii increase outwards)", key="outer_radius")
        for key, r in (("inner_radius", a), ("outer_radius", b)):
            if not lo <= r <= hi:
                raise InvalidInputError(f"layer {name!r}: {key} = {r:g} mm is outside [{lo:g}, {hi:g}] mm "
                                        "(radii are in mm: an artery is 0.01 to 30 mm)", key=key)
        if b - a < MIN_RELATIVE_THICKNESS * b:
            raise InvalidInputError(
                f"layer {name!r}: outer_radius - inner_radius = {b - a:.3g} mm is thinner than "
                f"{MIN_RELATIVE_THICKNESS:g} x outer_radius = {b:g} mm; make the layer thicker or merge it "
                "with its neighbour", key="outer_radius")
        for key, value, kind in (("elastic", elastic, ElasticEnergy),
                                 ("growth_energy", growth_energy, GrowthEnergy),
                                 ("dissipation", dissipation, DissipationPotential)):
            if not isinstance(value, kind):
                raise InvalidInputError(f"layer {name!r}: {key} must be a {kind.__name__}; got {short_repr(value)}",
                                        key=key)
        self.inner_radius, self.outer_radius = a, b
        self.elastic, self.growth_energy, self.dissipation = elastic, growth_energy, dissipation
        try:
            self.omega1 = as_eigenstrain(omega1)
        except InvalidInputError as err:
            raise InvalidInputError(f"eigenstrain.omega1: {err}", key="eigenstrain.omega1") from None
        self.opening_angle = None
        if opening_angle is not None:
            if omega2 is not None:
                raise InvalidInputError(
                    f"layer {name!r}: opening_angle = {short_repr(opening_angle)} and eigenstrain.omega2 = "
                    f"{short_repr(omega2)} both give the circumferential eigenstrain; give one of them "
                    "(an opening angle alpha is omega2 = ln(1 - alpha/360))", key="opening_angle")
            self.opening_angle = check_number(
                opening_angle, "opening_angle", ge=0, lt=360, unit="degrees",
                hint="the angle of the stress-free sector's gap: 0 for a stress-free ring")
            if self.opening_angle > MAX_OPENING_ANGLE:
                raise InvalidInputError(
                    f"layer {name!r}: opening_angle = {self.opening_angle:g} degrees closes a sector of "
                    f"{360 - self.opening_angle:.3g} degrees into a ring; at most {MAX_OPENING_ANGLE:.2f} "
                    f"degrees (a hoop eigenstrain of -{MAX_EIGENSTRAIN:g}) is accepted", key="opening_angle")
            omega2 = opening_angle_eigenstrain(self.opening_angle)
        try:
            self.omega2 = as_eigenstrain(0.0 if omega2 is None else omega2)
        except InvalidInputError as err:
            raise InvalidInputError(f"eigenstrain.omega2: {err}", key="eigenstrain.omega2") from None
        self.name = name
        R = np.linspace(a, b, 9)                     # linear fields peak at the ends; a user's field near them
        for key, field in (("omega1", self.omega1), ("omega2", self.omega2)):
            values = np.asarray(field(R), dtype=float)
            worst = int(np.argmax(np.where(np.isfinite(values), np.abs(values), np.inf)))
            if not (np.all(np.isfinite(values)) and abs(values[worst]) <= MAX_EIGENSTRAIN):
                raise InvalidInputError(
                    f"layer {name!r}: eigenstrain.{key} reaches {values[worst]:.4g} at R = {R[worst]:.4g} mm; "
                    f"eigenstrains are logarithmic strains, |{key}| <= {MAX_EIGENSTRAIN:g} (a stretch of "
                    f"e^{MAX_EIGENSTRAIN:g}) over the layer", key=f"eigenstrain.{key}")

    @property
    def thickness(self) -> float:
        return self.outer_radius - self.inner_radius

    def __repr__(self):
        return (f"Layer({self.name!r}, {self.inner_radius}..{self.outer_radius} mm, {self.elastic!r}, "
                f"{self.growth_energy!r}, {self.dissipation!r})")


class Artery:
    """Contiguous layers, inside out: each starts where the previous one ends."""

    def __init__(self, layers):
        layers = check_items(layers, "layers", most=MAX_LAYERS, what="a list of Layer objects, inside out",
                             noun="layers")
        if not layers:
            raise InvalidInputError("an artery needs at least one layer")
        for k, layer in enumerate(layers):
            if not isinstance(layer, Layer):
                raise InvalidInputError(f"layers[{k}] must be a Layer; got {short_repr(layer)}")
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
