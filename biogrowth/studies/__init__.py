"""Studies of many runs of one scene: sweeps, calibration (and, built on the same names, continuation).

One concept per module:

* :mod:`~biogrowth.studies.parameters` -- a scene value by name (dotted path, short name, derived);
* :mod:`~biogrowth.studies.designs` -- which variants: a grid, Latin-hypercube samples, a list;
* :mod:`~biogrowth.studies.tasks` -- what one task runs: variants of one shape as one batch;
* :mod:`~biogrowth.studies.executors` -- where tasks run: processes, threads, here, Dask;
* :mod:`~biogrowth.studies.results` -- the table of a sweep and its files;
* :mod:`~biogrowth.studies.sweeps` -- :func:`sweep`, which puts them together (and sensitivities);
* :mod:`~biogrowth.studies.calibration` -- :func:`calibrate`, fitting named parameters to data.
"""
from .calibration import CalibrationResult, calibrate, observations, thickening
from .designs import expand_grid, latin_hypercube
from .parameters import apply_parameters, base_dict, resolve_parameter
from .results import SweepResult
from .sweeps import sweep

__all__ = ["sweep", "latin_hypercube", "expand_grid", "SweepResult", "apply_parameters", "base_dict",
           "resolve_parameter", "calibrate", "CalibrationResult", "observations", "thickening"]
