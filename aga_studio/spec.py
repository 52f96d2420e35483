"""The validated form of a composed configuration: checked once, before anything runs."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from aga_studio.contracts import Plugin, PluginParams
from aga_studio.errors import UserInputError
from aga_studio.registry import format_validation_error, plugin_class, plugin_names, validate_params

#: config groups whose option selects a plugin by its registered name (`plugin: NAME`)
MODEL_GROUPS = ("atmosphere", "geometry", "gas", "aerodynamics", "heating", "dynamics", "optimizer",
                "trajectory")


class StrictModel(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PlanetSpec(StrictModel):
    name: str
    mu_m3_s2: float = Field(gt=0, description="gravitational parameter")
    radius_m: float = Field(gt=0, description="reference radius for altitudes")
    atmosphere_interface_altitude_m: float = Field(gt=0, description="top of the atmosphere")
    heliocentric_speed_m_s: float = Field(gt=0, description="default V_p for flyby studies")


class MaterialSpec(StrictModel):
    name: str
    specific_heat_j_kg_k: float = Field(gt=0, description="c_p, used for h_w = c_p T_w")
    max_temperature_k: float = Field(gt=0, description="maximum service temperature")
    emissivity: float = Field(gt=0, le=1, description="total hemispherical emissivity")


class RunOptions(StrictModel):
    cache_dir: str | None = Field(None, description="gas-table cache; null: user cache dir")
    workers: int = Field(1, ge=1, description="worker processes for batch evaluations")
    progress: bool = Field(True, description="show progress bars on long work")
    resume: bool = Field(False, description="continue the killed run in hydra.run.dir from its "
                         "checkpoint (same configuration)")


class Reference(StrictModel):
    """What a study's results must reproduce: a value within a tolerance, or a trend.

    A value reference selects exactly one row (``where``) and compares ``column`` with ``value``
    within ``abs_tol`` or ``rel_tol``. A trend reference selects rows, orders them by ``along``
    and requires ``column`` to be strictly ``increasing`` or ``decreasing``.
    """

    quantity: str
    table: str
    column: str
    value: float | None = None
    abs_tol: float | None = Field(None, gt=0)
    rel_tol: float | None = Field(None, gt=0)
    trend: Literal["increasing", "decreasing"] | None = None
    along: str | None = Field(None, description="column that orders the rows of a trend")
    where: dict[str, Any] = Field(default_factory=dict, description="row selector column: value")
    source: str

    @model_validator(mode="after")
    def _value_or_trend(self) -> Reference:
        if self.trend is None:
            if self.value is None or (self.abs_tol is None) == (self.rel_tol is None):
                raise ValueError("a value reference needs value and exactly one of abs_tol "
                                 "and rel_tol")
        elif self.along is None or self.value is not None:
            raise ValueError("a trend reference needs along (and no value)")
        return self


class StudyHeader(BaseModel):
    """The keys every study block has; the rest are the study's own parameters."""

    model_config = ConfigDict(extra="allow", frozen=True)
    name: str
    runner: str


class RootSpec(StrictModel):
    seed: int = Field(ge=0)
    run: RunOptions
    planet: PlanetSpec
    material: MaterialSpec
    study: StudyHeader
    references: list[Reference] = Field(default_factory=list)
    design: dict[str, Any] | None = Field(None, description="design vector of a design study")
    atmosphere: dict[str, Any]
    geometry: dict[str, Any] | None = None
    gas: dict[str, Any] | None = None
    aerodynamics: dict[str, Any] | None = None
    heating: dict[str, Any] | None = None
    dynamics: dict[str, Any] | None = None
    optimizer: dict[str, Any] | None = None
    trajectory: dict[str, Any] | None = None


@dataclass(frozen=True)
class ModelChoice:
    kind: str
    name: str
    cls: type[Plugin]
    params: PluginParams

    def instantiate(self) -> Plugin:
        return self.cls(self.params)


@dataclass(frozen=True)
class ValidatedRun:
    config: dict[str, Any]  # resolved configuration as plain data
    spec: RootSpec
    study: ModelChoice
    models: Mapping[str, ModelChoice]


def _refuse_targets(node: Any, path: str) -> None:
    """`_target_` would let a config call any importable Python; plugins are chosen by name."""
    if isinstance(node, Mapping):
        for key, value in node.items():
            here = f"{path}.{key}" if path else str(key)
            if key == "_target_":
                raise UserInputError(f"{here}: '_target_' instantiation is not allowed (found "
                                     f"{value!r}); select a model by registered name with "
                                     "'plugin: NAME'")
            _refuse_targets(value, here)
    elif isinstance(node, list):
        for index, value in enumerate(node):
            _refuse_targets(value, f"{path}[{index}]")


def _model_choice(kind: str, block: Mapping[str, Any]) -> ModelChoice:
    if not isinstance(block, Mapping) or "plugin" not in block:
        allowed = ", ".join(plugin_names(kind)) or "none installed"
        raise UserInputError(f"{kind}.plugin: required key is missing (available: {allowed})")
    name = block["plugin"]
    if not isinstance(name, str):
        raise UserInputError(f"{kind}.plugin: expected a plugin name, found {name!r}")
    cls = plugin_class(kind, name, key=f"{kind}.plugin")
    params = {k: v for k, v in block.items() if k != "plugin"}
    return ModelChoice(kind, name, cls, validate_params(cls, params, key=kind))


def validate_config(config: Mapping[str, Any]) -> ValidatedRun:
    """Validate a resolved configuration and resolve every plugin it selects."""
    config = dict(config)
    config.pop("hydra", None)
    _refuse_targets(config, "")
    if config.get("study") is None:
        raise UserInputError("study: no study selected; add +study=NAME")
    try:
        spec = RootSpec.model_validate(config)
    except ValidationError as error:
        raise UserInputError(format_validation_error(error, "", RootSpec)) from None
    study_cls = plugin_class("study", spec.study.runner, key="study.runner")
    study_params = {k: v for k, v in config["study"].items() if k not in ("name", "runner")}
    study = ModelChoice("study", spec.study.runner, study_cls,
                        validate_params(study_cls, study_params, key="study"))
    design_model = getattr(study_cls, "DesignParams", None)
    if spec.design is not None:
        if design_model is None:
            raise UserInputError(f"design: study runner {spec.study.runner!r} takes no design "
                                 "block")
        try:
            design_model.model_validate(spec.design)
        except ValidationError as error:
            raise UserInputError(format_validation_error(error, "design", design_model)) from None
    models = {kind: _model_choice(kind, config[kind])
              for kind in MODEL_GROUPS if config.get(kind) is not None}
    return ValidatedRun(config, spec, study, models)
