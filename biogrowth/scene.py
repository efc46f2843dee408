"""Scenes: the file schema of INTERFACE.md as pydantic models, ``load_scene`` and ``run_scene``."""
from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Union

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .artery import Artery, Layer
from .errors import InvalidInputError
from .registry import build_law, law_to_scene, suggest
from .protocol import Protocol
from .simulation import METHODS, Simulation

Number = float
Series = Union[Number, list[tuple[Number, Number]]]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class LinearFieldModel(_Strict):
    a: float = 0.0
    b: float = 0.0


class EigenstrainModel(_Strict):
    omega1: Union[float, LinearFieldModel] = 0.0
    omega2: Union[float, LinearFieldModel] = 0.0


class LayerModel(_Strict):
    name: str
    inner_radius: float = Field(gt=0, description="mm")
    outer_radius: float = Field(gt=0, description="mm")
    elastic: dict = Field(description="an elastic law: {law: hgo | neo-hookean | ..., parameters}")
    growth_energy: dict = Field(description="a growth energy: {law: quadratic, kappa_g, kappa_hat}")
    dissipation: dict = Field(description="a dissipation potential: {law: quadratic, K}")
    eigenstrain: EigenstrainModel = EigenstrainModel()

    @model_validator(mode="after")
    def _radii(self):
        if not self.inner_radius < self.outer_radius:
            raise ValueError("inner_radius must be less than outer_radius")
        return self

    def build(self, where: str):
        def field(v):
            return v.model_dump() if isinstance(v, LinearFieldModel) else v
        laws = {kind: build_law(kind, getattr(self, kind), f"{where}.{kind}")
                for kind in ("elastic", "growth_energy", "dissipation")}
        try:
            return Layer(self.inner_radius, self.outer_radius, laws["elastic"], laws["growth_energy"],
                         laws["dissipation"], field(self.eigenstrain.omega1), field(self.eigenstrain.omega2),
                         self.name)
        except InvalidInputError as err:
            raise InvalidInputError(f"{where}: {err}") from None


class AxialModel(_Strict):
    stretch: Series | None = None
    force_control_from: float | None = None
    force: Series | None = None
    closed_end_force: Series | None = None


class LoadingModel(_Strict):
    pressure: Series
    axial: AxialModel = AxialModel(stretch=1.0)


class GrowthModel(_Strict):
    homeostatic_time: float = Field(ge=0)
    onset_time: float = Field(ge=0)


class RunModel(_Strict):
    end_time: float = Field(gt=0)
    output_times: list[float] = []
    steady_state: bool = False
    rtol: float = Field(1e-8, ge=1e-14, lt=1)
    nodes_per_layer: Union[int, list[int]] = 16
    method: str = "Radau"

    @field_validator("method")
    @classmethod
    def _method(cls, v):
        if v not in METHODS:
            raise ValueError(f"method must be one of {sorted(METHODS)}")
        return v


class SceneModel(_Strict):
    name: str
    layers: list[LayerModel] = Field(min_length=1)
    loading: LoadingModel
    growth: GrowthModel
    run: RunModel

    @model_validator(mode="after")
    def _times(self):
        g, r = self.growth, self.run
        if not g.homeostatic_time <= g.onset_time <= r.end_time:
            raise ValueError("times must satisfy homeostatic_time <= onset_time <= end_time")
        if any(not 0 <= t <= r.end_time for t in r.output_times):
            raise ValueError("output_times must lie in [0, end_time]")
        return self


class Scene:
    """A validated scene: the :class:`Artery`, the :class:`Protocol` and the run settings."""

    def __init__(self, model: SceneModel):
        self.model = model
        self.name = model.name
        self.artery = Artery([layer.build(f"layers.{k}") for k, layer in enumerate(model.layers)])
        axial = {k: v for k, v in model.loading.axial.model_dump().items() if v is not None}
        self.protocol = Protocol(model.loading.pressure, axial)
        self.run = model.run
        self.growth = model.growth

    @classmethod
    def from_objects(cls, name, artery: Artery, protocol: Protocol, *, homeostatic_time, onset_time,
                     **run) -> "Scene":
        """The scene of objects built in code (``run`` takes the keys of the ``run`` section)."""
        return load_scene(scene_dict(name, artery, protocol, homeostatic_time, onset_time, **run))

    def to_dict(self) -> dict:
        """The scene mapping that rebuilds this scene (the round trip of ``load_scene``)."""
        return scene_dict(self.name, self.artery, self.protocol, self.growth.homeostatic_time,
                          self.growth.onset_time, **self.run.model_dump())

    def simulation(self) -> Simulation:
        return Simulation(self.artery, self.protocol, homeostatic_time=self.growth.homeostatic_time,
                          onset_time=self.growth.onset_time, nodes_per_layer=self.run.nodes_per_layer,
                          rtol=self.run.rtol, method=self.run.method, output_times=self.run.output_times)


def scene_dict(name, artery: Artery, protocol: Protocol, homeostatic_time, onset_time, **run) -> dict:
    """Write objects as a scene mapping (INTERFACE.md schema)."""
    layers = [{
        "name": layer.name, "inner_radius": layer.inner_radius, "outer_radius": layer.outer_radius,
        "elastic": law_to_scene(layer.elastic), "growth_energy": law_to_scene(layer.growth_energy),
        "dissipation": law_to_scene(layer.dissipation),
        "eigenstrain": {"omega1": layer.omega1.to_scene(), "omega2": layer.omega2.to_scene()},
    } for layer in artery]
    return {"name": name, "layers": layers, "loading": protocol.to_scene(),
            "growth": {"homeostatic_time": float(homeostatic_time), "onset_time": float(onset_time)},
            "run": RunModel(**run).model_dump()}


def builtin_scenes() -> list[str]:
    """Names of the scenes shipped in ``biogrowth/scenes``."""
    return sorted(p.name[:-5] for p in resources.files("biogrowth.scenes").iterdir() if p.name.endswith(".yaml"))


def _read(source) -> dict:
    if isinstance(source, dict):
        return source
    path = Path(source)
    if not path.exists() and str(source) in builtin_scenes():
        text = resources.files("biogrowth.scenes").joinpath(f"{source}.yaml").read_text()
    elif path.exists():
        text = path.read_text()
    else:
        raise InvalidInputError(f"scene {str(source)!r} is neither a file nor a built-in scene "
                                f"(built-in: {', '.join(builtin_scenes())})")
    try:
        data = json.loads(text) if path.suffix == ".json" else yaml.safe_load(text)
    except (yaml.YAMLError, json.JSONDecodeError) as err:
        raise InvalidInputError(f"scene {str(source)!r} is not valid YAML/JSON: {err}") from None
    if not isinstance(data, dict):
        raise InvalidInputError(f"scene {str(source)!r} must be a mapping at the top level")
    return data


def load_scene(source) -> Scene:
    """Validate a scene (a dict, a path, or a built-in name) and build its objects."""
    data = _read(source)
    try:
        model = SceneModel.model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        key = ".".join(str(p) for p in first["loc"]) or "(scene)"
        hint = suggest(first["loc"][-1], _KEYS) if first["type"] == "extra_forbidden" else ""
        raise InvalidInputError(f"invalid scene: {key}: {first['msg']}{hint}") from None
    return Scene(model)


#: every key of the scene schema, for near-miss suggestions
_KEYS = sorted({name for m in (SceneModel, LayerModel, LoadingModel, AxialModel, GrowthModel, RunModel,
                               EigenstrainModel, LinearFieldModel) for name in m.model_fields})


def _summary_row(state, artery, t=None) -> dict:
    g, hoop = state["g"], state["sigma_tt"]
    row = {} if t is None else {"t": float(t)}
    row.update({k: float(state[k]) for k in ("p_i", "r_i", "r_o", "lam", "N", "thickness")})
    row.update(g_inner=float(g[0]), g_outer=float(g[-1]), hoop_inner=float(hoop[0]), hoop_outer=float(hoop[-1]))
    return row


def summarize(scene: Scene, sim: Simulation, history, steady=None) -> dict:
    """The ``summary.json`` structure of INTERFACE.md."""
    slices = sim.model.grid.slices
    outputs = []
    for t in scene.run.output_times:
        k = int(np.flatnonzero(history.t == t)[-1])
        state = history.state(k)
        row = _summary_row(state, scene.artery, t)
        row["layers"] = {layer.name: {"thickness": state.layer_thickness[layer.name],
                                      "g_inner": float(state["g"][s.start]),
                                      "g_outer": float(state["g"][s.stop - 1])}
                         for layer, s in zip(scene.artery, slices)}
        outputs.append(row)
    out = {"scene": scene.name, "outputs": outputs}
    if steady is not None:
        row = _summary_row(steady, scene.artery)
        row["layers"] = {layer.name: {"thickness": steady.layer_thickness[layer.name],
                                      "g_inner": float(steady["g"][s.start]),
                                      "g_outer": float(steady["g"][s.stop - 1])}
                         for layer, s in zip(scene.artery, slices)}
        out["steady_state"] = row
    out["solver"] = {"method": sim.method, "nodes_per_layer": list(sim.model.nodes_per_layer),
                     "rtol": sim.rtol, "steps": sim.steps, "wall_s": sim.wall_time}
    return out


def run_scene(scene) -> dict:
    """Run a scene (dict, path or built-in name) and return the ``summary.json`` structure."""
    return execute(scene)[0]


def execute(scene, progress=None):
    """Run a scene; returns ``(summary, history, simulation, scene)``.

    ``progress(sim)``, if given, is called after every accepted step.
    """
    sc = scene if isinstance(scene, Scene) else load_scene(scene)
    sim = sc.simulation()
    for _ in sim.iterate(sc.run.end_time):
        if progress is not None:
            progress(sim)
    history = sim.run(sc.run.end_time)
    steady = sim.steady_state() if sc.run.steady_state else None
    return summarize(sc, sim, history, steady), history, sim, sc
