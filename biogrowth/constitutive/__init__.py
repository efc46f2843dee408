"""Constitutive laws: pure functions of invariants, growth and rates (numpy only)."""
from .batch import Batchable, expand, stack
from .dissipation import DissipationPotential, QuadraticDissipation
from .eigenstrain import ConstantEigenstrain, EigenstrainField, LinearEigenstrain, as_eigenstrain
from .elastic import N_INVARIANTS, ElasticEnergy, ElasticSum
from .growth import GrowthEnergy, QuadraticGrowthEnergy, Schedule
from .hgo import HGO
from .monoclinic import Invariants, Monoclinic
from .neohookean import NeoHookean

__all__ = [
    "N_INVARIANTS", "ElasticEnergy", "ElasticSum", "NeoHookean", "HGO", "Monoclinic", "Invariants",
    "GrowthEnergy", "QuadraticGrowthEnergy", "Schedule", "DissipationPotential",
    "QuadraticDissipation", "EigenstrainField", "ConstantEigenstrain", "LinearEigenstrain",
    "as_eigenstrain", "Batchable", "stack", "expand",
]
