"""One typed contract per plugin kind: the single place that says what a plugin must provide.

A plugin is a class registered under the entry-point group ``aga_studio.<kind>``. It declares a
pydantic model ``Params`` for its own parameters (extra keys forbidden) and is constructed with one
validated instance of it: ``PluginClass(params)``. Everything is SI inside: lengths in m, speeds in
m/s, angles in rad, temperatures in K, pressures in Pa, densities in kg/m^3, heat fluxes in W/m^2
(tables and reports may add W/cm^2 columns, named so).

The contracts of kinds whose models arrive with later work (geometry, gas, aerodynamics, heating,
dynamics, optimizer) already fix their inputs and outputs here so that plugins can be written
against them.
"""

from __future__ import annotations

import typing
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, ClassVar, Protocol

import numpy as np
import pandas as pd
from pydantic import BaseModel, ConfigDict, ValidationInfo, field_validator

from aga_studio.optim.state import Optimizer as BatchOptimizer
from aga_studio.physics.aerodynamics import AeroCoefficients
from aga_studio.physics.atmosphere import AtmosphereState
from aga_studio.physics.gas.tables import FlowTables
from aga_studio.physics.glide import GlideResult
from aga_studio.physics.heating import HeatingResult
from aga_studio.physics.mesh import PanelMesh
from aga_studio.trajectory.ocp import (
    OptimalControlProblem,
    ProgressCallback,
    TrajectoryGuess,
    TrajectorySolution,
)


def _admits_bool(annotation: Any) -> bool:
    """True if a field's annotation lets a bool through (bool, Any, or a type holding one), or
    holds a model, which checks its own fields."""
    if annotation is bool or annotation is Any:
        return True
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return True
    return any(_admits_bool(arg) for arg in typing.get_args(annotation))


def _holds_bool(value: Any) -> bool:
    if isinstance(value, bool):
        return True
    if isinstance(value, (list, tuple)):
        return any(_holds_bool(item) for item in value)
    if isinstance(value, Mapping):
        return any(_holds_bool(item) for item in value.values())
    return False


def reject_bools_for_numbers(model: type[BaseModel], value: Any, info: ValidationInfo) -> Any:
    """`true` is not a number: a bool given to a field (or a list field) that takes no bool is
    an error, not 1.0. Nested models check their own fields."""
    field = model.model_fields.get(info.field_name or "")
    if field is not None and _holds_bool(value) and not _admits_bool(field.annotation):
        raise ValueError(f"expected a number, found {value!r} (a bool)")
    return value


class PluginParams(BaseModel):
    """Base of every plugin's parameter model: unknown keys are errors, values are checked.

    Every float is finite (inf and nan are refused) unless its field says otherwise with
    ``Field(allow_inf_nan=True)``; a bool is refused where a number is expected."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _no_bools_for_numbers(cls, value: Any, info: ValidationInfo) -> Any:
        return reject_bools_for_numbers(cls, value, info)


class Plugin(ABC):  # noqa: B024 (abstract through each kind's contract)
    """Common base: a plugin holds its validated parameters and nothing global."""

    Params: ClassVar[type[PluginParams]] = PluginParams
    #: a one-line description shown by ``aga-studio plugins``
    summary: ClassVar[str] = ""

    def __init__(self, params: PluginParams):
        if not isinstance(params, self.Params):
            raise TypeError(f"{type(self).__name__} needs {self.Params.__name__}, got {params!r}")
        self.params = params


class AtmosphereModel(Plugin):
    """Freestream state of a planet's atmosphere as a function of altitude."""

    @property
    @abstractmethod
    def composition_mole_fraction(self) -> Mapping[str, float]:
        """Species mole fractions of the freestream gas, normalized to sum to 1."""

    @property
    @abstractmethod
    def gas_constant_j_kg_k(self) -> float:
        """Specific gas constant R of the mixture, J/(kg K); p = rho R T holds for every state."""

    @abstractmethod
    def state(self, altitude_m: np.ndarray) -> AtmosphereState:
        """Density (kg/m^3), pressure (Pa) and temperature (K), arrays of altitude_m's shape.

        Altitudes (m above the planet's reference radius) outside the model's range raise
        ValueError naming the altitude and the range.
        """


class Shape(Protocol):
    """A built vehicle: feasibility first, then the mesh and derived quantities."""

    feasible: bool
    infeasible_reason: str  # "" when feasible
    violation: float  # >= 0; 0 when feasible; a smooth measure an optimizer can constrain
    volume_m3: float
    planform_area_m2: float


class GeometryModel(Plugin):
    """A vehicle shape from its parameters (its Params are the design variables)."""

    @abstractmethod
    def build(self) -> Shape:
        """Build the shape. An invalid parameter combination is a result (feasible=False with a
        reason and a violation), never an exception."""


class GasModel(Plugin):
    """Post-shock and expansion gas states, tabulated per flight condition."""

    @abstractmethod
    def tables(self, speed_m_s: float, density_kg_m3: float, temperature_k: float,
               composition_mole_fraction: Mapping[str, float],
               cache_dir: Path | None = None) -> FlowTables:
        """Tables for one freestream (built once, then from the memory or disk cache in
        cache_dir): C_p, shock angle and edge state over deflection (rad) to detachment,
        Prandtl-Meyer expansion, normal-shock and stagnation values; vectorized lookups over
        arrays of any shape (see aga_studio.physics.gas.tables.FlowTables)."""


class AerodynamicsModel(Plugin):
    """Force coefficients of a region-tagged panel mesh."""

    @abstractmethod
    def polar(self, mesh: PanelMesh, flow_tables: FlowTables, alpha_rad: np.ndarray,
              reference_area_m2: float | None = None) -> AeroCoefficients:
        """Coefficients at each angle of attack (alpha_rad shape (A,), body axes x downstream,
        z up, alpha > 0 nose up): arrays (A,) of C_L, C_D, C_m, L/D and their pressure and
        friction parts, on reference_area_m2 (default: the mesh's planform area)."""


class Material(Protocol):
    """Wall material: what radiative-equilibrium wall temperatures need."""

    specific_heat_j_kg_k: float  # c_p in h_w = c_p T_w
    max_temperature_k: float
    emissivity: float


class HeatingModel(Plugin):
    """Heat fluxes (W/cm^2, as the paper's correlations give them) and radiative-equilibrium
    wall temperatures (K), each returned as a HeatingResult (aga_studio.physics.heating) with
    q_conv_w_cm2, q_rad_w_cm2, q_total_w_cm2, wall_temperature_k and margin_k = T_max - T_w,
    arrays broadcast from the inputs."""

    @abstractmethod
    def stagnation(self, density_kg_m3, speed_m_s, nose_radius_m: float,
                   material: Material) -> HeatingResult:
        """Stagnation point of a nose of radius nose_radius_m (m): convective + radiative."""

    @abstractmethod
    def leading_edge(self, density_kg_m3, speed_m_s, radius_m: float, sweep_rad, x_m,
                     angle_of_attack_rad: float, material: Material) -> HeatingResult:
        """Leading edge of radius radius_m as swept cylinder plus flat plate; sweep_rad and the
        running length x_m (m) are arrays along the edge."""

    @abstractmethod
    def centerline(self, density_kg_m3, speed_m_s, x_m, incidence_rad,
                   material: Material) -> HeatingResult:
        """Laminar flat-plate heating along the ventral centerline at distances x_m (m > 0)."""


class DynamicsModel(Plugin):
    """The atmospheric pass of a flyby for a vehicle with a given drag polar."""

    @abstractmethod
    def fly(self, *, drag_polar: Callable[[np.ndarray], np.ndarray], cl_max: float,
            mass_kg: float, reference_area_m2: float, altitude_m: float, density_kg_m3: float,
            mu_m3_s2: float, planet_radius_m: float, v_inf_minus_m_s: float,
            planet_speed_m_s: float, approach_angle_rad: float,
            heating: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None) -> GlideResult:
        """Fly the pass (drag_polar: C_D of |C_L|, vectorized; heating: W/cm^2 of density and
        speed). Returns v_s_plus_m_s, bending_deg, atmospheric_bending_deg, v_inf_plus_m_s,
        time_in_atmosphere_s, cl_required_max and a history (time_s, arc_angle_deg, speed_m_s,
        cl, cd, q_stag_w_cm2). An unflyable design is a result with feasible False, its reason
        and a violation, never an exception."""


class Optimizer(Plugin):
    """Batch multi-objective optimizer: ask a generation, evaluate it as one batch, tell."""

    #: file names the engine keeps in its state directory (checkpoint, optuna storage)
    state_files: ClassVar[tuple[str, ...]] = ()

    @abstractmethod
    def create(self, lower: np.ndarray, upper: np.ndarray, n_objectives: int, seed: int,
               state_dir: Path) -> BatchOptimizer:
        """An engine that minimizes n_objectives within bounds lower/upper (D,): ask() -> X
        (N, D); tell(X, F (N, K), violation (N,), 0 = feasible); front() -> the feasible
        non-dominated (X, F); state_dict()/load_state() (numpy arrays and JSON) for a
        checkpoint each iteration, so that a killed run resumes bit for bit. A seed and the
        parameters give a bit-identical front."""


class StudyContext(Protocol):
    """What the runner hands a study: its validated configuration and the run's services."""

    run_dir: Path
    seed: int
    config: Mapping[str, Any]  # the resolved, validated configuration as plain data
    planet: Any  # the validated planet
    atmosphere: AtmosphereModel
    cache_dir: Path  # where expensive physics (gas tables) is cached by content hash

    def load_model(self, kind: str) -> Plugin:
        """The plugin the configuration selects for a model kind, with its validated params."""

    def write_table(self, name: str, table: pd.DataFrame,
                    units: Mapping[str, str] | None = None) -> Path:
        """Write RUN_DIR/<name>.parquet atomically with units and provenance."""


class Study(Plugin):
    """A study: reads its Params (the ``study`` block of the config) and writes result tables."""

    #: names of the tables this study writes (RUN_DIR/<name>.parquet)
    tables: ClassVar[tuple[str, ...]] = ()

    @abstractmethod
    def run(self, context: StudyContext) -> None:
        """Compute and write every table through context.write_table."""


class TrajectoryOptimizer(Plugin):
    """Optimal control of one trajectory (aga_studio.trajectory.ocp): a direct method with its
    NLP or convex solver. Different from Optimizer, the population optimizers of design vectors.
    """

    @abstractmethod
    def solve(self, problem: OptimalControlProblem, guess: TrajectoryGuess,
              progress: ProgressCallback | None = None) -> TrajectorySolution:
        """Solve `problem` from `guess`; progress(iteration, objective, violation) after every
        solver iteration. Returns the solution on the method's N+1 nodes: time_s (N+1,) s from
        0 to final_time_s, states (N+1, problem.n_states) and controls (N+1, problem.n_controls)
        in the problem's physical units, objective (the problem's J, minimized), converged,
        message (the solver's reason), iterations, wall_time_s, max_defect and
        max_path_violation (scaled). A solver that fails returns converged=False with its
        reason, never raises. The runner checks every array for shape and finiteness."""

    def iteration_history(self) -> Mapping[str, np.ndarray] | None:
        """Per-iteration figures of the last solve, as equal-length 1-D columns with the unit
        in each name (e.g. SCvx: cost, virtual-control norm, trust weight, defect, time_*_s), or
        None for a method that keeps none. Studies write them as <plugin>_history.parquet."""
        return None


#: the contract class of each plugin kind; the entry-point group is "aga_studio.<kind>"
KIND_CONTRACTS: dict[str, type[Plugin]] = {
    "geometry": GeometryModel,
    "gas": GasModel,
    "aerodynamics": AerodynamicsModel,
    "heating": HeatingModel,
    "dynamics": DynamicsModel,
    "optimizer": Optimizer,
    "trajectory": TrajectoryOptimizer,
    "atmosphere": AtmosphereModel,
    "study": Study,
}
