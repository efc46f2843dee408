"""Calibration: known parameters come back from synthetic data; errors, sensitivities, bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest

from biogrowth.studies.calibration import Target, calibrate, model_values, observations, parse_targets, thickening
from biogrowth.errors import InvalidInputError
from biogrowth.studies import apply_parameters

BASE = "media-hgo-kg0.001"
FAST = {"run.nodes_per_layer": 8, "run.rtol": 1e-6}


def synthetic(truth, targets, base=BASE, overrides=FAST):
    """``targets`` with the values of the model at ``truth``."""
    tgs = parse_targets(targets)
    values = model_values(apply_parameters(apply_parameters(base, overrides), truth), tgs)
    return [Target(t.quantity, t.t, float(v), t.t_ref, t.sigma) for t, v in zip(tgs, values)]


def test_recovers_kappa_g_and_mu_from_synthetic_data():
    data = synthetic({"kappa_g": 3.0, "mu": 3.0},
                     [observations("thickness", [5.0, "steady"], [0, 0]), observations("g_inner", ["steady"], [0]),
                      thickening(0, t="steady", t_ref=5.0)])
    fit = calibrate(BASE, {"kappa_g": 1.0, "mu": (2.0, 0.5, 10.0)}, data, overrides=FAST)
    assert fit.success and fit.failures == 0
    assert fit.parameters["kappa_g"] == pytest.approx(3.0, rel=1e-6)
    assert fit.parameters["mu"] == pytest.approx(3.0, rel=1e-6)
    assert fit.log == {"kappa_g": True, "mu": True}
    assert fit.dof == 2 and np.all(np.abs(fit.residuals) < 1e-8)
    assert all(0 <= fit.standard_errors[k] < 1e-6 for k in fit.parameters)       # exact data: tiny errors
    assert 1 <= fit.condition_number < 1e6
    assert fit.sensitivities["t5.thickness"]["kappa_g"] == 0.0                    # no growth before onset
    assert fit.sensitivities["steady.thickness"]["kappa_g"] < 0                   # stiffer growth energy, less growth
    assert fit.scene["layers"][0]["growth_energy"]["kappa_g"] == fit.parameters["kappa_g"]
    assert "kappa_g" in fit.summary() and fit.to_dict()["parameters"]["mu"] == pytest.approx(3.0, rel=1e-6)


def test_recovers_kappa_g_from_a_short_time_stepped_run():
    fast = {"run.nodes_per_layer": 6, "run.rtol": 1e-6}
    data = synthetic({"kappa_g": 3.0}, [observations("g_inner", [10.25, 10.5], [0, 0]),
                                        observations("thickness", [10.5], [0])], overrides=fast)
    fit = calibrate(BASE, {"kappa_g": 1.0}, data, overrides=fast, jac="2-point")
    assert fit.parameters["kappa_g"] == pytest.approx(3.0, rel=1e-6)
    assert fit.dof == 2 and math.isfinite(fit.standard_errors["kappa_g"])
    assert set(fit.sensitivities) == {"t10.25.g_inner", "t10.5.g_inner", "t10.5.thickness"}


def test_noisy_data_give_standard_errors_that_cover_the_truth():
    exact = synthetic({"kappa_g": 3.0}, [observations("thickness", ["steady"], [0]),
                                         observations("g_inner", ["steady"], [0]),
                                         observations("g_outer", ["steady"], [0])])
    noise = np.array([1.0, -0.5, 0.7]) * 1e-4
    data = [Target(t.quantity, t.t, t.value * (1 + e), t.t_ref) for t, e in zip(exact, noise)]
    fit = calibrate(BASE, {"kappa_g": 1.0}, data, overrides=FAST)
    err = abs(fit.parameters["kappa_g"] - 3.0)
    assert 0 < fit.standard_errors["kappa_g"] and err < 5 * fit.standard_errors["kappa_g"]
    assert fit.relative_standard_errors["kappa_g"] == pytest.approx(fit.standard_errors["kappa_g"] /
                                                                     fit.parameters["kappa_g"])


def test_one_target_one_parameter_has_no_scaled_error():
    fit = calibrate(BASE, {"kappa_g": 1.0}, [thickening(1.20, t="steady", t_ref=5.0)], overrides=FAST)
    assert fit.dof == 0 and math.isnan(fit.standard_errors["kappa_g"])
    assert fit.model[0] == pytest.approx(1.20, rel=1e-9) and fit.parameters["kappa_g"] > 1.0


def test_bad_input_is_refused():
    with pytest.raises(InvalidInputError, match="did you mean 'kappa_g'"):
        calibrate(BASE, {"kapa_g": 1.0}, [thickening(1.2, "steady")])
    with pytest.raises(InvalidInputError, match="log space"):
        calibrate(BASE, {"kappa_g": (1.0, -1.0, 10.0)}, [thickening(1.2, "steady")], log=True)
    with pytest.raises(InvalidInputError, match="unknown quantity"):
        calibrate(BASE, {"kappa_g": 1.0}, [{"quantity": "volume", "t": 5, "value": 1}])
    with pytest.raises(InvalidInputError, match="2 times but 1 values"):
        parse_targets(observations("thickness", [5, 10], [1]))
    with pytest.raises(InvalidInputError, match="t_ref"):
        parse_targets({"quantity": "thickening", "t": 20, "value": 1.2})
