"""Residual stress and the opening angle (MODEL.md §12).

The input: an opening angle is exactly the constant eigenstrain ``omega2 = ln(1 - alpha/360)``,
refused with an ``omega2``, outside [0, 360) or non-finite, and written back to scenes.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import biogrowth as bg
from biogrowth.artery import Artery, Layer
from biogrowth.constitutive import HGO, QuadraticDissipation, QuadraticGrowthEnergy
from biogrowth.errors import InvalidInputError
from biogrowth.mechanics import Model
from biogrowth.scene import load_scene, scene_dict

RI, RM, RO = 0.71, 0.97, 1.10          # rabbit carotid radii (mm), MODEL.md §9


def media(**eigen):
    return Layer(RI, RM, HGO(3.0, 2.36, 0.84, (29.0, -29.0)), QuadraticGrowthEnergy(1.0, 0.0),
                 QuadraticDissipation(30.0), name="media", **eigen)


def adventitia(**eigen):
    return Layer(RM, RO, HGO(0.3, 0.56, 0.71, (62.0, -62.0)), QuadraticGrowthEnergy(1.0, 0.0),
                 QuadraticDissipation(30.0), name="adventitia", **eigen)


# ---------------------------------------------------------------------------------- the input
@pytest.mark.parametrize("alpha", [0.0, 1e-3, 45.0, 160.0, 200.0])
def test_opening_angle_is_the_constant_eigenstrain(alpha):
    """omega2 = -ln k with k = 2 pi / (2 pi - alpha) (MODEL.md §12), and the model built from the
    opening angle is the model built from that omega2, bit for bit."""
    layer = media(opening_angle=alpha)
    a = math.radians(alpha)
    assert layer.opening_angle == alpha
    assert layer.omega2.value == pytest.approx(-math.log(2 * math.pi / (2 * math.pi - a)), rel=1e-14, abs=1e-16)
    assert media(opening_angle=357.5).omega2.value == pytest.approx(math.log(2.5 / 360), rel=1e-14)
    by_omega = media(omega2=layer.omega2.value)
    g = np.linspace(1.0, 1.2, 16)
    fields = [Model(Artery([lay]), 16).fields(g, 0.8, 1.1, [lay.growth_energy], "g") for lay in (layer, by_omega)]
    for name in ("r", "P", "N", "sigma_rr", "p", "M", "P_y", "N_y", "F_y", "F_g"):
        np.testing.assert_array_equal(getattr(fields[0], name), getattr(fields[1], name))


@pytest.mark.parametrize("value, rule", [
    (-1.0, ">= 0 and < 360"), (360.0, ">= 0 and < 360"), (1e9, ">= 0 and < 360"),
    (float("nan"), "finite"), (float("inf"), "finite"), (True, "a number"), ("160", "a number"),
    (359.9, "at most 357.57"),
])
def test_bad_opening_angles_are_refused(value, rule):
    with pytest.raises(InvalidInputError, match="opening_angle") as err:
        media(opening_angle=value)
    assert rule in str(err.value)


@pytest.mark.parametrize("omega2", [0.0, 0.1, {"a": -1.9, "b": 1.54}])
def test_an_opening_angle_with_an_omega2_is_refused(omega2):
    with pytest.raises(InvalidInputError, match="give one of them") as err:
        media(opening_angle=160.0, omega2=omega2)
    assert err.value.key == "opening_angle"


def _scene(layers):
    return scene_dict("opened", Artery(layers), bg.Protocol([[0, 0.0], [1, 1.0]], {"stretch": 1.0}), 1.0, 1.0,
                      end_time=1.0)


def test_opening_angles_round_trip_through_scenes():
    """Layer -> scene -> Layer: the angle is written as ``opening_angle`` (no omega2 beside it)."""
    d = _scene([media(opening_angle=160.0), adventitia(omega2=0.05)])
    assert d["layers"][0]["opening_angle"] == 160.0 and "omega2" not in d["layers"][0]["eigenstrain"]
    assert "opening_angle" not in d["layers"][1]
    scene = load_scene(d)
    first, second = scene.artery.layers
    assert first.opening_angle == 160.0 and first.omega2.value == media(opening_angle=160.0).omega2.value
    assert second.opening_angle is None and second.omega2.value == 0.05
    assert scene.to_dict() == d


def test_scene_opening_angle_errors_name_the_key():
    d = _scene([media()])
    d["layers"][0]["opening_angle"] = 160.0
    d["layers"][0]["eigenstrain"]["omega2"] = 0.0
    with pytest.raises(InvalidInputError, match=r"^invalid scene: layers\.0\.opening_angle = 160.0 .*give one of them"):
        load_scene(d)
    del d["layers"][0]["eigenstrain"]["omega2"]
    d["layers"][0]["opening_angle"] = 400.0
    with pytest.raises(InvalidInputError, match=r"layers\.0\.opening_angle"):
        load_scene(d)
    d["layers"][0]["opening_angle"] = 160.0
    assert load_scene(d).artery.layers[0].opening_angle == 160.0
