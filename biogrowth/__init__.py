"""biogrowth: nonlinear mechanics of arterial growth (Kumar & Yavari).

A thick-walled, incompressible, fibre-reinforced tube with eigenstrains and isotropic bulk
growth ``F_g = g I``, driven by a growth law from the Lagrange-d'Alembert principle.
The equations solved are those of ``MODEL.md``; see ``docs/formulation.md``.

The names below are imported when first used (``bg.Simulation`` imports the solver, with numpy
and scipy): ``import biogrowth`` itself costs nothing, so that the command line has its signal
handlers in place before the heavy imports (a Ctrl-C then is one line, not a traceback).
"""
from importlib import import_module

__version__ = "0.1.0"

#: every public name, by the module that defines it
_EXPORTS = {
    ".artery": ["Artery", "Layer"],
    ".constitutive": ["ConstantEigenstrain", "DissipationPotential", "EigenstrainField", "ElasticEnergy",
                      "ElasticSum", "GrowthEnergy", "HGO", "LinearEigenstrain", "Monoclinic", "NeoHookean",
                      "QuadraticDissipation", "QuadraticGrowthEnergy", "Schedule"],
    ".errors": ["BiogrowthError", "GrowthRunawayError", "InvalidInputError", "NoEquilibriumError", "SolverError"],
    ".history": ["History", "State"],
    ".protocol": ["Protocol"],
    ".registry": ["register_law"],
    ".residual": ["ResidualStress", "Sector", "opening_angle", "residual_stress"],
    ".scene": ["Scene", "load_scene", "run_scene"],
    ".simulation": ["METHODS", "Simulation"],
    ".linear_stability": ["Stability", "stability"],
    ".studies": ["CalibrationResult", "SweepResult", "calibrate", "latin_hypercube", "sweep"],
}
_MODULE_OF = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = list(_MODULE_OF)


def __getattr__(name):
    if name in _MODULE_OF:
        value = getattr(import_module(_MODULE_OF[name], __name__), name)
    else:                                           # a submodule: bg.scene, bg.mechanics, ...
        try:
            value = import_module(f".{name}", __name__)
        except ModuleNotFoundError as err:
            if err.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    globals()[name] = value                         # imported once
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
