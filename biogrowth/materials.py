"""Named parameter sets a user can cite: each with its values and where they come from.

Only values traceable to a source are here: the paper (Kumar & Yavari, section "Numerical
examples", after Holzapfel et al. 2004's rabbit carotid data) and MODEL.md §9, which tabulates
them. ``RABBIT_CAROTID_MEDIA.elastic()`` is the HGO law of the media, ``.layer(growth_energy,
dissipation)`` a :class:`~biogrowth.artery.Layer` with the paper's radii; keyword arguments
change a value (``elastic(k2=0.084)``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .artery import Layer
from .constitutive import HGO

PAPER = ("Kumar & Yavari, nonlinear mechanics of arterial growth, section 'Numerical examples' "
         "(rabbit carotid, data of Holzapfel et al. 2004); tabulated in MODEL.md §9")


@dataclass(frozen=True)
class Material:
    """An elastic law's parameters (kPa, degrees) with the layer radii (mm) they were given for."""

    name: str
    parameters: dict
    radii: tuple
    source: str
    notes: str = ""
    law: type = field(default=HGO, repr=False)

    def elastic(self, **changes):
        """The elastic law with these parameters (``changes`` replace some of them)."""
        return self.law(**{**self.parameters, **changes})

    def layer(self, growth_energy, dissipation, *, radii=None, **changes) -> Layer:
        """A layer of this material between its radii (or ``radii``); other keyword arguments
        go to :class:`~biogrowth.artery.Layer` (``omega1``, ``omega2``, ``opening_angle``) or, if
        they are law parameters, to the law."""
        law = {k: v for k, v in changes.items() if k in self.parameters}
        rest = {k: v for k, v in changes.items() if k not in self.parameters}
        inner, outer = radii or self.radii
        return Layer(inner, outer, self.elastic(**law), growth_energy, dissipation, name=self.name, **rest)

    def __str__(self):
        values = ", ".join(f"{k} = {v}" for k, v in self.parameters.items())
        return (f"{self.name}: {self.law.__name__}({values}), radii {self.radii[0]}-{self.radii[1]} mm "
                f"[{self.source}]{'; ' + self.notes if self.notes else ''}")


RABBIT_CAROTID_MEDIA = Material(
    "media", {"mu": 3.0, "k1": 2.36, "k2": 0.84, "fiber_angles": (29.0, -29.0)}, (0.71, 0.97), PAPER,
    "the paper varies k2 (0.0084, 0.084, 0.84) and the fibre angle (0, 29, 60 degrees)")
RABBIT_CAROTID_ADVENTITIA = Material(
    "adventitia", {"mu": 0.3, "k1": 0.56, "k2": 0.71, "fiber_angles": (62.0, -62.0)}, (0.97, 1.10), PAPER,
    "k2 = 0.71 is Holzapfel et al. 2004's value (MODEL.md §9); the paper leaves it to vary")

#: every named set, by name
MATERIALS = {"rabbit-carotid-media": RABBIT_CAROTID_MEDIA, "rabbit-carotid-adventitia": RABBIT_CAROTID_ADVENTITIA}
