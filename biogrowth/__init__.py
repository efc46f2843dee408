"""biogrowth: nonlinear mechanics of arterial growth (Kumar & Yavari).

A thick-walled, incompressible, fibre-reinforced tube with eigenstrains and isotropic bulk
growth ``F_g = g I``, driven by a growth law from the Lagrange-d'Alembert principle.
The equations solved are those of ``MODEL.md``; see ``docs/formulation.md``.
"""
from .artery import Artery, Layer
from .constitutive import (ConstantEigenstrain, DissipationPotential, EigenstrainField, ElasticEnergy,
                           ElasticSum, GrowthEnergy, HGO, LinearEigenstrain, Monoclinic, NeoHookean,
                           QuadraticDissipation, QuadraticGrowthEnergy, Schedule)
from .errors import BiogrowthError, GrowthRunawayError, InvalidInputError, NoEquilibriumError, SolverError
from .history import History, State
from .protocol import Protocol
from .registry import register_law
from .residual import ResidualStress, Sector, opening_angle, residual_stress
from .scene import Scene, load_scene, run_scene
from .simulation import METHODS, Simulation
from .studies import CalibrationResult, SweepResult, calibrate, latin_hypercube, sweep

__version__ = "0.1.0"

__all__ = [
    "Artery", "Layer", "ElasticEnergy", "ElasticSum", "NeoHookean", "HGO", "Monoclinic",
    "GrowthEnergy", "QuadraticGrowthEnergy", "Schedule", "DissipationPotential",
    "QuadraticDissipation", "EigenstrainField", "ConstantEigenstrain", "LinearEigenstrain",
    "Protocol", "Simulation", "Scene", "register_law", "METHODS", "History", "State", "load_scene", "run_scene",
    "BiogrowthError", "InvalidInputError", "NoEquilibriumError", "SolverError", "GrowthRunawayError",
    "sweep", "latin_hypercube", "SweepResult", "calibrate", "CalibrationResult",
    "opening_angle", "residual_stress", "ResidualStress", "Sector",
]
