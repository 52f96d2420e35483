"""The validated form of a composed configuration: checked once, before anything runs."""

from __future__ import annotations

import fnmatch
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    TypeAdapter,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from aga_studio.contracts import Plugin, PluginParams
from aga_studio.errors import UserInputError
from aga_studio.params import reject_bools_for_numbers
from aga_studio.registry import (
    MODEL_GROUPS,
    format_validation_error,
    plugin_class,
    plugin_names,
    validate_params,
)
from aga_studio.tolerances import ColumnTolerance, Tolerances

SPEED_OF_LIGHT_M_S = 299_792_458.0
#: bounds on a planet beyond which a value is a typo, not a body: the Sun's radius is 7e8 m,
#: its gravitational parameter 1.3e20 m^3/s^2
MAX_PLANET_RADIUS_M = 1e9
MAX_MU_M3_S2 = 1e21


def _numbers(node: Any, path: str) -> Any:
    """(key path, last key, number) of every number in a configuration, lists included."""
    if isinstance(node, Mapping):
        for key, value in node.items():
            yield from _numbers(value, f"{path}.{key}" if path else str(key))
    elif isinstance(node, (list, tuple)):
        for index, value in enumerate(node):
            yield from _numbers(value, f"{path}.{index}")
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield path, node


def _last_name(path: str) -> str:
    """The last non-index key of a path: study.bounds.altitude_m.1 -> altitude_m."""
    return next(part for part in reversed(path.split(".")) if not part.isdigit())


def refuse_absurd_magnitudes(config: Mapping[str, Any], planet_radius_m: float) -> None:
    """Values no physics can mean, by the unit their key states: a speed (``*_m_s``) at or
    above the speed of light, an altitude (``*altitude_m``, ``*altitudes_m``) below the
    planet's centre."""
    for path, value in _numbers(config, ""):
        name = _last_name(path)
        if name.endswith("_m_s") and abs(value) >= SPEED_OF_LIGHT_M_S:
            raise UserInputError(f"{path}: found {value:g} m/s; allowed: below the speed of "
                                 f"light ({SPEED_OF_LIGHT_M_S:.0f} m/s)")
        if name.endswith(("altitude_m", "altitudes_m")) and value <= -planet_radius_m:
            raise UserInputError(f"{path}: found {value:g} m; allowed: above -{planet_radius_m:g}"
                                 " m (the planet's centre)")


class StrictModel(BaseModel):
    """Unknown keys are errors, floats are finite, bools are no numbers (as in PluginParams)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _no_bools_for_numbers(cls, value: Any, info: ValidationInfo) -> Any:
        return reject_bools_for_numbers(cls, value, info)


#: |sidereal rotation rate| beyond which a value is a typo: a body spinning at its breakup rate
#: sqrt(mu / R^3) is 1e-3 rad/s for the fastest planets
MAX_ROTATION_RATE_RAD_S = 1e-2


class PlanetSpec(StrictModel):
    name: str
    mu_m3_s2: float = Field(gt=0, le=MAX_MU_M3_S2, description="gravitational parameter")
    radius_m: float = Field(gt=0, le=MAX_PLANET_RADIUS_M,
                            description="reference radius for altitudes")
    rotation_rate_rad_s: float = Field(
        0.0, ge=-MAX_ROTATION_RATE_RAD_S, le=MAX_ROTATION_RATE_RAD_S,
        description="sidereal rotation rate about the pole; negative: retrograde (Venus, "
        "Uranus); 0: not rotating")
    j2: float = Field(0.0, ge=-0.1, le=0.1, description="second zonal harmonic of gravity, "
                      "normalized to radius_m; 0: a point mass")
    has_atmosphere: bool = Field(True, description="false: a gravity-assist-only body; studies "
                                 "that fly through an atmosphere refuse it")
    atmosphere_interface_altitude_m: float = Field(gt=0, description="top of the atmosphere "
                                                   "(without one: the periapsis floor)")
    convective_heating: str | None = Field(None, description="the heating plugin's convective "
                                           "correlation for this planet's gas (configs/heating "
                                           "reads it); none: the paper's Eq. 7")
    radiative_heating: str | None = Field(None, description="the heating plugin's radiative "
                                          "correlation for this planet's gas, or 'none' (not "
                                          "modelled); unset: the paper's Earth-air constants")
    heliocentric_speed_m_s: float = Field(gt=0, description="default V_p for flyby studies")


class MaterialSpec(StrictModel):
    name: str
    specific_heat_j_kg_k: float = Field(gt=0, description="c_p, used for h_w = c_p T_w")
    max_temperature_k: float = Field(gt=0, description="maximum service temperature")
    emissivity: float = Field(gt=0, le=1, description="total hemispherical emissivity")


class RunOptions(StrictModel):
    cache_dir: str | None = Field(None, description="gas-table cache; null: user cache dir")
    force_workers: bool = Field(False, description="allow more workers than CPUs available")
    workers: int = Field(1, ge=1, description="worker processes for batch evaluations (at most "
                         "the CPUs available to the run, unless force_workers)")
    progress: bool = Field(True, description="show progress bars on long work")
    resume: bool = Field(False, description="continue the killed run in hydra.run.dir from its "
                         "checkpoint (same configuration)")
    start_method: Literal["fork", "spawn", "forkserver"] = Field(
        "fork", description="multiprocessing start method of the worker processes (fork: fast "
        "on Linux; spawn: fresh interpreters, the portable choice)")
    evaluation_timeout_s: float = Field(
        600.0, gt=0, description="seconds one design evaluation may take in the executor before "
        "its worker is killed and the design is an infeasible row saying so")

    @field_validator("workers")
    @classmethod
    def _within_the_cpus(cls, workers: int, info: ValidationInfo) -> int:
        available = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (
            os.cpu_count() or 1)
        if workers > available and not info.data.get("force_workers", False):
            raise ValueError(f"{workers} workers on {available} CPUs available to this process "
                             "(os.sched_getaffinity); allowed: at most "
                             f"{available}, or more with run.force_workers=true")
        return workers


#: what a reference compares with, counted apart by `check`, the report and the JUnit file:
#: paper (a number or statement of the paper), published (another source, cited), derived
#: (computed from the paper's own numbers: agrees by construction, not an independent check),
#: consistency (two parts of aga-studio agree), limit (a constraint the run imposed holds)
REFERENCE_KINDS = ("paper", "published", "derived", "consistency", "limit")
ReferenceKind = Literal["paper", "published", "derived", "consistency", "limit"]


class Reference(StrictModel):
    """What a study's results must reproduce: a value within a tolerance, or a trend.

    Every reference says what kind of evidence it is (``kind``, see REFERENCE_KINDS).

    A value reference selects exactly one row (``where``) and compares ``column`` with ``value``
    within ``abs_tol`` or ``rel_tol``. A trend reference selects rows, orders them by ``along``
    and requires ``column`` to be strictly ``increasing`` or ``decreasing``.
    """

    quantity: str
    kind: ReferenceKind = Field(description="paper, published, derived, consistency or limit")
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
    tolerances: Tolerances = Field(default_factory=dict, description="check --against: how far "
                                   "each TABLE.COLUMN may move against a baseline run")
    design: dict[str, Any] | None = Field(None, description="design vector of a design study")
    atmosphere: dict[str, Any] | None = None  # none: a planet without one (has_atmosphere)
    geometry: dict[str, Any] | None = None
    gas: dict[str, Any] | None = None
    aerodynamics: dict[str, Any] | None = None
    heating: dict[str, Any] | None = None
    dynamics: dict[str, Any] | None = None
    optimizer: dict[str, Any] | None = None
    trajectory: dict[str, Any] | None = None
    point_mass_aerodynamics: dict[str, Any] | None = None
    point_mass_heating: dict[str, Any] | None = None
    executor: dict[str, Any] | None = None
    guidance: dict[str, Any] | None = None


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


def _refuse_missing(node: Any, path: str) -> None:
    """`???` is OmegaConf's mandatory value that nobody set: say which key needs one."""
    if isinstance(node, Mapping):
        for key, value in node.items():
            _refuse_missing(value, f"{path}.{key}" if path else str(key))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            _refuse_missing(value, f"{path}[{index}]")
    elif node == "???":
        raise UserInputError(f"{path}: required value is not set; add {path}=VALUE")


_TOLERANCES: TypeAdapter[dict[str, ColumnTolerance]] = TypeAdapter(Tolerances)


def validate_tolerances(block: Any, key: str = "tolerances") -> dict[str, ColumnTolerance]:
    """A `tolerances:` block (a study's, or one read back from a run's provenance)."""
    try:
        return _TOLERANCES.validate_python({} if block is None else block)
    except ValidationError as error:
        raise UserInputError(format_validation_error(error, key, Tolerances)) from None


def check_tolerances(config: Mapping[str, Any]) -> None:
    """The `tolerances:` block of a composed configuration, before the rest of it can be
    validated (a pipeline stage that reads files of an earlier stage)."""
    validate_tolerances(config.get("tolerances"))
    study = config.get("study") or {}
    study_cls = plugin_class("study", str(study.get("runner")), key="study.runner")
    check_tolerance_tables(config.get("tolerances") or {}, study_cls, str(study.get("name")))


def check_tolerance_tables(tolerances: Mapping[str, Any], study_cls: type[Plugin],
                           study: str) -> None:
    """Each TABLE.COLUMN pattern of a `tolerances:` block names a table the study writes (a
    misspelt table would leave its columns at the default silently); a pipeline writes no
    tables: its stages' studies, or the stages, declare them."""
    from aga_studio.contracts import Pipeline  # loaded with study_cls (contracts.study: pandas)

    if tolerances and issubclass(study_cls, Pipeline):
        raise UserInputError(f"tolerances: study {study!r} is a pipeline and writes no tables; "
                             "declare them in its stages' studies or on a stage "
                             "(study.stage_list.N.tolerances)")
    tables = getattr(study_cls, "tables", ())
    for pattern in tolerances:
        table = pattern.partition(".")[0]
        if tables and not any(fnmatch.fnmatchcase(name, table) for name in tables):
            raise UserInputError(f"tolerances.{pattern}: study {study!r} writes no table "
                                 f"{table!r}; its tables: {', '.join(tables)}")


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


def refuse_missing_atmosphere(spec: RootSpec, study_cls: type[Plugin]) -> None:
    """A study that flies through an atmosphere at a planet that has none (a gravity-assist-only
    body, `planet.has_atmosphere: false`), or with no atmosphere selected."""
    if not getattr(study_cls, "needs_atmosphere", True):
        return
    planet, study = spec.planet.name, spec.study.name
    if not spec.planet.has_atmosphere:
        raise UserInputError(f"planet.has_atmosphere: planet {planet!r} has no atmosphere "
                             f"(gravity-assist only); study {study!r} needs one; allowed: a "
                             "planet with an atmosphere, or a study without one (e.g. "
                             "+study=gravity_assist)")
    if not spec.atmosphere:
        raise UserInputError(f"atmosphere: study {study!r} needs an atmosphere and none is "
                             f"selected at planet {planet!r}; add atmosphere=OPTION")


def validate_config(config: Mapping[str, Any]) -> ValidatedRun:
    """Validate a resolved configuration and resolve every plugin it selects."""
    from aga_studio.contracts import Study, kind_of  # loaded with the study's class below

    config = dict(config)
    config.pop("hydra", None)
    _refuse_targets(config, "")
    _refuse_missing(config, "")
    if config.get("study") is None:
        raise UserInputError("study: no study selected; add +study=NAME")
    try:
        spec = RootSpec.model_validate(config)
    except ValidationError as error:
        raise UserInputError(format_validation_error(error, "", RootSpec)) from None
    refuse_absurd_magnitudes(config, spec.planet.radius_m)
    study_cls = plugin_class("study", spec.study.runner, key="study.runner")
    study_params = {k: v for k, v in config["study"].items() if k not in ("name", "runner")}
    study = ModelChoice("study", spec.study.runner, study_cls,
                        validate_params(study_cls, study_params, key="study"))
    check_tolerance_tables(config.get("tolerances") or {}, study_cls, spec.study.name)
    if spec.design is not None and not (issubclass(study_cls, Study) and study_cls.takes_design):
        # the design's values are checked against the geometry by the study (Study.check)
        raise UserInputError(f"design: study runner {spec.study.runner!r} takes no design block")
    refuse_missing_atmosphere(spec, study_cls)
    no_atmosphere = not spec.planet.has_atmosphere or not spec.atmosphere  # (atmosphere=none)
    models = {kind: _model_choice(kind, config[kind])
              for kind in MODEL_GROUPS if config.get(kind) is not None
              and not (kind == "atmosphere" and no_atmosphere)}
    needs = study_cls.needs if issubclass(study_cls, Study) else ()
    for contract in needs:  # the kinds the study loads, configured before anything runs
        kind = kind_of(contract)
        if kind not in models:
            available = ", ".join(plugin_names(kind)) or "none installed"
            raise UserInputError(f"{kind}: study {spec.study.name!r} needs a {kind} model; add "
                                 f"+{kind}=OPTION (plugins: {available})")
    return ValidatedRun(config, spec, study, models)
