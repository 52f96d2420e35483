"""Study `refinement` (Mars preset `mars_refinement`): optimal guidance of the atmospheric
pass (paper section V, Table 3, Figs. 9-13).

For each vehicle (Table 2's three as the default mars_pareto run selects them, shipped with the
package; or the `selected.parquet` of a mars_pareto run; or the `design` block), the
equilibrium-glide approximation is dropped: the trajectory optimizer maximizes V_s+ from the
atmosphere interface back to it, with the stagnation heating limited to the vehicle's heating on
the Pareto front (aga_studio.trajectory.aga). Every solution is verified independently of its
transcription (aga_studio.trajectory.verify; the heating also with the heating plugin itself
along the re-integrated segments), and optionally re-solved on twice the nodes.
"""

from __future__ import annotations

import csv
import logging
import math
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

import numpy as np
from pydantic import Field, model_validator
from tqdm import tqdm

from aga_studio.builtin.evaluation import DesignEvaluator, EvaluationParams, build_evaluator
from aga_studio.builtin.executors import raise_failure
from aga_studio.builtin.figures import pyplot, save_figure
from aga_studio.builtin.plugin_output import PluginOutputError
from aga_studio.builtin.problem import DesignProblem
from aga_studio.builtin.refinement import (
    PointMassVehicle,
    point_mass_glide_altitude_m,
    point_mass_polar,
    point_mass_vehicle_models,
    polar_altitudes,
    vehicle_models,
)
from aga_studio.builtin.trajectory import (
    checked_solution,
    labelled_history,
    write_iteration_history,
)
from aga_studio.contracts import (
    AerodynamicsModel,
    AtmosphereModel,
    DynamicsModel,
    Executor,
    GasModel,
    GeometryModel,
    HeatingModel,
    Material,
    Planet,
    Plugin,
    PointMassAerodynamics,
    PoolOptions,
    Study,
    StudyContext,
    TrajectoryOptimizer,
)
from aga_studio.errors import RunFailed, UserInputError
from aga_studio.physics.aerodynamics import MonotoneCubic
from aga_studio.physics.flyby import (
    excess_speed_m_s,
    heliocentric_speed_m_s,
    planar_bending_rad,
    true_anomaly_rad,
)
from aga_studio.physics.heating import W_PER_CM2
from aga_studio.store import check_csv_header, read_user_text
from aga_studio.trajectory.aga import AgaModels, AgaScenario, aga_problem, glide_guess
from aga_studio.trajectory.ocp import ProgressCallback, TrajectoryGuess, TrajectorySolution

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

log = logging.getLogger("aga_studio")

BUILTIN_PREFIX = "builtin:"
#: the refinement given no vehicle
NO_VEHICLE = ("study.vehicles_csv: no vehicle to refine; give one as +design.NAME=VALUE, "
              "study.vehicles_csv=FILE or study.pareto_run=DIR")

#: the study keys of a point-mass vehicle, and what each gives
POINT_MASS_NEEDS = {
    "mass_per_area_kg_m2": "its mass per reference area m/S (kg/m^2 > 0), e.g. "
                           "study.mass_per_area_kg_m2=300",
    "cl_max": "its |C_L| bound (> 0), e.g. study.cl_max=0.8",
    "nose_radius_m": "the nose radius of its stagnation heating (m > 0), e.g. "
                     "study.nose_radius_m=0.5"}
#: the same of a waverider design, which has them of its own
WAVERIDER_HAS = {
    "mass_per_area_kg_m2": "a design's mass is its volume x study.vehicle_density_kg_m3",
    "cl_max": "a design's is the largest C_L of its polar",
    "nose_radius_m": "a design's is its geometry's"}

#: half-width of Fig. 12's planetocentric panel, planet radii (the hyperbolas are drawn to it)
PLANE_EXTENT_RADII = 3.0

#: columns of a vehicles CSV that are not design variables
NOT_DESIGN_COLUMNS = ("vehicle", "q_stag_w_cm2", "v_s_plus_m_s")


class RefinementParams(EvaluationParams):
    vehicles_csv: str | None = Field(None, description="CSV of vehicles: a `vehicle` name, the "
                                     "design vector and the heating limit q_stag_w_cm2 "
                                     "(builtin: a file shipped with aga-studio; the Mars preset: "
                                     "Table 2's)")
    pareto_run: str | None = Field(None, description="a mars_pareto run directory: refine the "
                                   "vehicles of its selected.parquet instead")
    vehicles: list[str] | None = Field(None, description="refine only these vehicles")
    q_max_w_cm2: Annotated[float, Field(gt=0)] | Literal["none"] | None = Field(
        None, description="stagnation heating limit of a design given by the design block or of "
        "a point-mass vehicle, W/cm^2; none: no limit; null: a design's own glide heating (a "
        "point-mass vehicle has none: give a limit or none)")
    mass_per_area_kg_m2: float | None = Field(None, gt=0, description="m/S of a point-mass "
                                              "vehicle (+point_mass_aerodynamics=...)")
    cl_max: float | None = Field(None, gt=0, description="|C_L| bound of a point-mass vehicle")
    nose_radius_m: float | None = Field(None, gt=0, description="nose radius of a point-mass "
                                        "vehicle's stagnation heating (the heating model's)")
    min_altitude_m: float = Field(15000.0, gt=0, description="lowest altitude the pass may fly")
    polar_altitude_step_m: float = Field(5000.0, gt=0, description="spacing of the altitude "
                                         "nodes of the vehicle's polar (gas tables at each)")
    node_doubling_check: bool = Field(True, description="re-solve on twice the nodes and report "
                                      "the change of V_s+ (discretization check)")

    @model_validator(mode="after")
    def _readable_vehicles(self) -> RefinementParams:
        if self.pareto_run is not None:
            path = Path(self.pareto_run).expanduser() / "selected.parquet"
            if not path.is_file():
                raise ValueError(f"pareto_run: {path} not found (a pareto run directory "
                                 "holds selected.parquet)")
        elif self.vehicles_csv is not None:
            read_vehicles_csv(self.vehicles_csv)
        return self


@dataclass(frozen=True)
class Vehicle:
    name: str
    design: dict[str, float]
    q_max_w_m2: float | None  # None: the design's own simplified-model heating


@dataclass(frozen=True)
class _Start:
    """A vehicle's refinement as it starts: its row so far, its heating limit (W/m^2; None: no
    limit), and its models, summary and initial guess, or why there are none."""

    name: str
    row: dict
    limit: float | None
    models: AgaModels | None = None
    summary: dict | None = None
    guess: TrajectoryGuess | None = None
    failure: str | None = None


@dataclass(frozen=True)
class _Flight:
    """The models a refined trajectory is checked and tabulated with."""

    atmosphere: AtmosphereModel
    heating: HeatingModel
    material: Material


def _limit_w_m2(q_max_w_cm2: float | str | None) -> float | None:
    """study.q_max_w_cm2 (W/cm^2, as the paper states limits) in W/m^2; none or null: None."""
    return None if q_max_w_cm2 is None or q_max_w_cm2 == "none" else float(q_max_w_cm2) * W_PER_CM2


def _csv_path(name: str) -> Path:
    if name.startswith(BUILTIN_PREFIX):
        return Path(str(resources.files("aga_studio.data") / name[len(BUILTIN_PREFIX):]))
    return Path(name).expanduser()


def read_vehicles_csv(name: str) -> list[Vehicle]:
    import pandas as pd

    path = _csv_path(name)
    if not path.is_file():
        raise ValueError(f"vehicles_csv: {path} " + ("is a directory; expected a CSV file"
                                                    if path.is_dir() else "not found"))
    header_line, header = next(((number, row) for number, row in enumerate(
        csv.reader(read_user_text(path, "vehicles file").splitlines()), start=1)
        if row and not row[0].startswith("#")), (1, []))
    # pandas renames a repeated column (length_m.1) instead of refusing it
    check_csv_header(path, header_line, [cell.strip() for cell in header], None, ())
    try:
        frame = pd.read_csv(path, comment="#")
    except (ValueError, UnicodeDecodeError) as error:
        raise ValueError(f"vehicles_csv: {path}: {error}") from None
    missing = [c for c in ("vehicle", "altitude_m", "q_stag_w_cm2") if c not in frame.columns]
    if missing:
        raise ValueError(f"vehicles_csv: {path}: missing columns {', '.join(missing)}")
    vehicles = []
    for number, row in enumerate(frame.itertuples(index=False), start=1):
        values = row._asdict()
        try:
            design = {k: float(v) for k, v in values.items() if k not in NOT_DESIGN_COLUMNS}
            limit = float(values["q_stag_w_cm2"])
        except (TypeError, ValueError):
            raise ValueError(f"vehicles_csv: {path}: row {number} has a non-number") from None
        if not all(math.isfinite(v) for v in (*design.values(), limit)) or limit <= 0:
            raise ValueError(f"vehicles_csv: {path}: row {number} needs finite values and "
                             "q_stag_w_cm2 > 0")
        vehicles.append(Vehicle(str(values["vehicle"]), design, limit * W_PER_CM2))
    if not vehicles:
        raise ValueError(f"vehicles_csv: {path}: no vehicles")
    return vehicles


def _pareto_vehicles(run_dir: str, variables: tuple[str, ...]) -> list[Vehicle]:
    import pandas as pd

    frame = pd.read_parquet(Path(run_dir).expanduser() / "selected.parquet")
    return [Vehicle(str(row["label"]), {k: float(row[k]) for k in variables},
                    float(row["q_stag_w_cm2"]) * W_PER_CM2) for _, row in frame.iterrows()]


class RefinementStudy(Study):
    Params = RefinementParams
    params: RefinementParams
    summary = "optimal control of the AGA pass for chosen vehicles (paper V, Table 3)"
    tables = ("refinement", "trajectory")
    takes_design = True
    needs = (GeometryModel, GasModel, AerodynamicsModel, HeatingModel, DynamicsModel,
             TrajectoryOptimizer)
    #: a configured point_mass_aerodynamics plugin is the vehicle (geometry, gas and
    #: aerodynamics then stay unused: no mesh, no gas tables)
    optional_needs = (PointMassAerodynamics,)

    def check(self, models: Mapping[str, Plugin], planet: Planet,
              design: Mapping[str, Any] | None) -> None:
        p = self.params
        if "point_mass_aerodynamics" in models:
            self._check_point_mass(models, design)
            return
        for key, instead in WAVERIDER_HAS.items():
            if getattr(p, key) is not None:
                raise ValueError(f"study.{key}: only for a point-mass vehicle "
                                 f"(+point_mass_aerodynamics=OPTION); {instead}")
        geometry = models.get("geometry")
        if not isinstance(geometry, GeometryModel):
            raise ValueError("geometry: the refinement study needs a geometry model")
        problem = DesignProblem.of(geometry)
        if design:
            problem.complete(design)
        elif p.pareto_run is None:
            if p.vehicles_csv is None:
                raise ValueError(NO_VEHICLE)
            for vehicle in read_vehicles_csv(p.vehicles_csv):
                problem.complete(vehicle.design, key=f"vehicles_csv ({vehicle.name})")

    def _check_point_mass(self, models: Mapping[str, Plugin],
                          design: Mapping[str, Any] | None) -> None:
        p = self.params
        if design:
            raise ValueError("design: the vehicle is the point_mass_aerodynamics plugin's; a "
                             "point-mass vehicle takes no design block")
        for key in ("vehicles_csv", "pareto_run"):
            if getattr(p, key) is not None:
                raise ValueError(f"study.{key}: the vehicle is the point_mass_aerodynamics "
                                 f"plugin's; set study.{key}=null")
        if "point_mass_heating" in models:
            raise ValueError("point_mass_heating: the refinement does not take a point-mass "
                             "heating model (its q depends on alpha, the refinement's heating "
                             "on density and speed only); its stagnation heating is the heating "
                             "model's at study.nose_radius_m")
        for key, meaning in POINT_MASS_NEEDS.items():
            if getattr(p, key) is None:
                raise ValueError(f"study.{key}: a point-mass vehicle needs {meaning}")
        if p.q_max_w_cm2 is None:
            raise ValueError("study.q_max_w_cm2: a point-mass vehicle has no glide heating of "
                             "its own to be limited to; give the limit in W/cm^2 or none")
        aerodynamics = models["point_mass_aerodynamics"]
        assert isinstance(aerodynamics, PointMassAerodynamics)  # the kind's contract
        # ValueError: study.cl_max
        point_mass_polar(PointMassVehicle.of_params(aerodynamics, self.params))

    def _scenario_and_starts(self, context: StudyContext
                             ) -> tuple[AgaScenario, list[_Start], _Flight]:
        """The pass's scenario, each vehicle's start (the point-mass vehicle's, or every
        waverider's from its glide) and the models a flown pass is judged with."""
        p = self.params
        planet = context.planet
        scenario = AgaScenario(planet.mu_m3_s2, planet.radius_m,
                               planet.atmosphere_interface_altitude_m, p.v_inf_minus_m_s,
                               p.heliocentric_speed_m_s, math.radians(p.approach_angle_deg))
        if context.config.get("point_mass_aerodynamics") is not None:
            starts = [self._point_mass_start(context, scenario)]
            heating = context.load_model(HeatingModel)
        else:
            evaluator = self._evaluator(context, scenario)
            starts = [self._waverider_start(evaluator, scenario, vehicle)
                      for vehicle in self._waverider_vehicles(context)]
            heating = evaluator.heating
        return scenario, starts, _Flight(context.atmosphere, heating, context.material)

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        scenario, starts, flight = self._scenario_and_starts(context)
        name = context.model_name("trajectory")
        rows, trajectories, histories = [], [], []
        for row, trajectory, history in self._refine_all(context, name, scenario, flight,
                                                         starts):
            rows.append(row)
            if history is not None:
                histories.append(history)
            if trajectory is not None:
                trajectories.append(trajectory)
        refinement = pd.DataFrame(rows)
        context.write_table("refinement", refinement)
        trajectory = (pd.concat(trajectories, ignore_index=True) if trajectories
                      else pd.DataFrame({"vehicle": pd.Series(dtype=str)}))
        context.write_table("trajectory", trajectory)
        if trajectories:
            figures(refinement, trajectory, scenario, context.run_dir)
        write_iteration_history(context, name, histories, "vehicle")

    def _refine_all(self, context: StudyContext, plugin_name: str, scenario: AgaScenario,
                    flight: _Flight, starts: list[_Start]
                    ) -> list[tuple[dict, pd.DataFrame | None, pd.DataFrame | None]]:
        """Every vehicle refined on the run's executor (one vehicle an item, at most
        run.workers at once): its row, trajectory and iteration history, in the vehicles'
        order. A vehicle's result depends on its start only, not on the executor or the
        worker count."""
        run = context.run_options
        workers = max(1, min(run.workers, len(starts)))
        # one solve's iteration bar where it runs in this process; parallel bars would interleave
        refiner = _Refiner(self, context.load_model(TrajectoryOptimizer), plugin_name, scenario,
                           flight, show_iterations=run.progress and workers == 1)
        items = [(start, f"{number} of {len(starts)}")
                 for number, start in enumerate(starts, start=1)]
        bar = tqdm(total=len(items), desc="refinement", unit="vehicle",
                   disable=not run.progress or workers == 1)
        started = time.perf_counter()
        pool = context.load_model(Executor).open(refiner, PoolOptions(workers, run.start_method))
        try:
            results = pool.map(refine_vehicle, items, progress=bar.update)
        finally:
            pool.close()
            bar.close()
        log.info("refined %d vehicles in %.1f s on %s with %d workers", len(items),
                 time.perf_counter() - started, context.model_name("executor"), workers)
        outcomes = []
        for (start, _), result in zip(items, results, strict=True):
            failure = result.failure
            if failure is not None and failure.kind == "raised":
                raise_failure(failure)  # a bug: the run fails
            if failure is not None:  # its worker died: this vehicle only
                where = f" in {failure.activity}" if failure.activity else ""
                outcomes.append(({**start.row, "trajectory_plugin": plugin_name,
                                  "converged": False,
                                  "message": f"{failure.message}{where}"}, None, None))
            else:
                outcomes.append(result.value)
        return outcomes

    def _waverider_vehicles(self, context: StudyContext) -> list[Vehicle]:
        p = self.params
        problem = DesignProblem.of(context.load_model(GeometryModel))
        if context.config.get("design"):
            vehicles = [Vehicle("design", problem.complete(context.config["design"]),
                                _limit_w_m2(p.q_max_w_cm2))]
        elif p.pareto_run is not None:
            vehicles = _pareto_vehicles(p.pareto_run, problem.variables)
        elif p.vehicles_csv is not None:
            vehicles = read_vehicles_csv(p.vehicles_csv)
        else:  # a study that runs the refinement inside it (temperatures) has not checked it
            raise UserInputError(NO_VEHICLE)
        if p.vehicles is not None:
            unknown = sorted(set(p.vehicles) - {v.name for v in vehicles})
            if unknown:
                raise UserInputError(f"study.vehicles: unknown {', '.join(unknown)}; available: "
                                     f"{', '.join(v.name for v in vehicles)}")
            vehicles = [v for v in vehicles if v.name in p.vehicles]
        return vehicles

    def _evaluator(self, context: StudyContext, scenario: AgaScenario) -> DesignEvaluator:
        """The simplified model of waverider designs, its gas tables from below the lowest
        altitude to the interface (where they stop)."""
        p = self.params
        return build_evaluator(context, p.model_copy(
            update={"table_altitude_step_m": p.polar_altitude_step_m}),
            [p.min_altitude_m - 5000.0, scenario.interface_altitude_m])

    def _waverider_start(self, evaluator: DesignEvaluator, scenario: AgaScenario,
                         vehicle: Vehicle) -> _Start:
        p = self.params
        simplified, history = evaluator.evaluate(vehicle.design, with_history=True)
        own = simplified["q_stag_w_cm2"] * W_PER_CM2 if p.q_max_w_cm2 != "none" else None
        limit = vehicle.q_max_w_m2 if vehicle.q_max_w_m2 is not None else own
        row: dict = {"vehicle": vehicle.name, **vehicle.design,
                     "q_limit_w_cm2": math.nan if limit is None else limit / W_PER_CM2,
                     "v_s_plus_simplified_m_s": simplified["v_s_plus_m_s"],
                     "bending_simplified_deg": simplified["bending_deg"]}
        if history is None or not simplified["feasible"]:
            return _Start(vehicle.name, row, limit, failure="no equilibrium glide to start "
                          f"from: {simplified['infeasible_reason']}")
        low = p.min_altitude_m - 5000.0
        try:
            models, summary = vehicle_models(
                evaluator, vehicle.design, scenario,
                polar_altitudes(low, scenario.interface_altitude_m, p.polar_altitude_step_m),
                p.min_altitude_m)
        except ValueError as error:
            return _Start(vehicle.name, row, limit, failure=str(error))
        guess = glide_guess(scenario, models.vehicle, vehicle.design["altitude_m"],
                            history.time_s, np.radians(history.arc_angle_deg),
                            history.speed_m_s, history.cl)
        return _Start(vehicle.name, row, limit, models, summary, guess)

    def _point_mass_start(self, context: StudyContext, scenario: AgaScenario) -> _Start:
        """The point-mass vehicle of the configuration, started from its equilibrium glide
        (the dynamics plugin's) at the altitude where its entry needs C_L at (L/D)max."""
        p = self.params
        kind = "point_mass_aerodynamics"
        label = f"{kind} plugin {context.model_name(kind)!r}"
        vehicle = PointMassVehicle.of_params(
            context.load_model(PointMassAerodynamics), self.params)
        limit = _limit_w_m2(p.q_max_w_cm2)
        try:
            models, summary = point_mass_vehicle_models(
                vehicle, context.atmosphere, context.load_model(HeatingModel), context.material,
                scenario, p.min_altitude_m, label)
        except PluginOutputError as error:
            raise RunFailed(str(error)) from None
        name = context.model_name(kind)
        row: dict = {"vehicle": name, "mass_per_area_kg_m2": vehicle.mass_per_area_kg_m2,
                     "q_limit_w_cm2": math.nan if limit is None else limit / W_PER_CM2}
        v = models.vehicle
        altitude = point_mass_glide_altitude_m(models, scenario, p.min_altitude_m)
        rho = float(context.atmosphere.state(np.array([altitude])).density_kg_m3[0])
        dynamics = context.load_model(DynamicsModel)
        glide = dynamics.fly(
            drag_polar=MonotoneCubic(v.cl_grid, v.drag[:, 0]), cl_max=v.cl_max,
            mass_kg=v.mass_kg, reference_area_m2=v.reference_area_m2, altitude_m=altitude,
            density_kg_m3=rho, mu_m3_s2=scenario.mu_m3_s2,
            planet_radius_m=scenario.planet_radius_m, v_inf_minus_m_s=scenario.v_inf_minus_m_s,
            planet_speed_m_s=scenario.planet_speed_m_s,
            approach_angle_rad=scenario.approach_angle_rad)
        row.update(glide_altitude_m=altitude, v_s_plus_simplified_m_s=glide.v_s_plus_m_s,
                   bending_simplified_deg=glide.bending_deg)
        if not glide.feasible or glide.history is None:
            return _Start(name, row, limit, failure="no equilibrium glide to start from: "
                          f"{glide.infeasible_reason}")
        h = glide.history
        guess = glide_guess(scenario, v, altitude, h.time_s, np.radians(h.arc_angle_deg),
                            h.speed_m_s, h.cl)
        return _Start(name, row, limit, models, summary, guess)

    def _refine(self, optimizer: TrajectoryOptimizer, plugin_name: str, scenario: AgaScenario,
                start: _Start, flight: _Flight, place: str, show_iterations: bool
                ) -> tuple[dict, pd.DataFrame | None]:
        from aga_studio.trajectory.verify import verify

        p = self.params
        row = {**start.row, "trajectory_plugin": plugin_name}
        limit = start.limit
        if start.failure is not None:
            row.update(converged=False, message=start.failure)
            return row, None
        assert start.models is not None and start.summary is not None and start.guess
        summary = start.summary
        try:
            problem, functions = aga_problem(scenario, start.models, limit, p.min_altitude_m)
        except ValueError as error:
            row.update(converged=False, message=str(error))
            return row, None
        with _iteration_bar(show_iterations, f"refining {start.name} ({place})") as progress:
            solution = checked_solution(plugin_name, problem,
                                        optimizer.solve(problem, start.guess, progress))
        row.update(summary, **self._outcome(scenario, solution), solver=solution.solver,
                   converged=solution.converged, message=solution.message,
                   iterations=solution.iterations, wall_time_s=solution.wall_time_s,
                   nodes=solution.time_s.size, max_defect=solution.max_defect)
        if not solution.converged:
            return row, None
        check = verify(problem, solution)
        # the heating plugin itself (not its spline) on the dense grid of the re-integration
        h_dense = check.dense_states[:, 0]
        rho_dense = flight.atmosphere.state(h_dense).density_kg_m3
        q_dense = np.asarray(flight.heating.stagnation(
            rho_dense, check.dense_states[:, 2], summary["body_nose_radius_m"],
            flight.material).q_total_w_m2)
        trajectory = self._trajectory(start.name, flight, functions, solution,
                                      summary["body_nose_radius_m"])
        q_nodes = trajectory["q_total_w_cm2"].to_numpy() * W_PER_CM2
        altitude = trajectory["altitude_m"].to_numpy()
        active = np.flatnonzero(q_nodes >= 0.999 * limit) if limit is not None \
            else np.zeros(0, dtype=int)
        lowest = int(np.argmin(altitude))
        bulk = altitude < 60000.0
        row.update(
            max_segment_error=check.max_segment_error,
            max_path_excess=check.max_path_excess,
            q_max_w_cm2=float(np.max(q_dense)) / W_PER_CM2,
            q_max_over_limit=float(np.max(q_dense)) / limit if limit is not None else math.nan,
            min_altitude_m=float(altitude[lowest]),
            time_of_min_altitude_s=float(trajectory["time_s"].iloc[lowest]),
            time_heating_limit_active_s=float(trajectory["time_s"].iloc[active[0]])
            if active.size else math.nan,
            heating_limit_before_lowest_point=float(active.size > 0 and active[0] < lowest)
            if limit is not None else math.nan,
            lambda_bulk_median=float(np.median(trajectory["lambda"].to_numpy()[bulk]))
            if bulk.any() else math.nan,
            l_over_d_fraction_bulk_median=float(np.median(
                trajectory["l_over_d_fraction_of_max"].to_numpy()[bulk]))
            if bulk.any() else math.nan)
        nodes = getattr(optimizer.params, "nodes", None)
        if p.node_doubling_check and isinstance(nodes, int):
            finer = type(optimizer)(optimizer.params.model_copy(update={"nodes": 2 * nodes}))
            # from the coarse solution, as a mesh refinement starts (the glide guess cost IPOPT
            # some 100 s per vehicle on 202 nodes): the check is of where the finer grid's optimum
            # lies, not of how the solver gets there
            coarse = TrajectoryGuess(solution.time_s, solution.states, solution.controls)
            with _iteration_bar(show_iterations, f"node-doubling check {start.name} ({place}, "
                                f"{2 * nodes} nodes)") as progress:
                doubled = checked_solution(plugin_name, problem,
                                           finer.solve(problem, coarse, progress))
            v_doubled = self._outcome(scenario, doubled)["v_s_plus_m_s"]
            row.update(v_s_plus_doubled_nodes_m_s=v_doubled,
                       node_doubling_change=abs(v_doubled / row["v_s_plus_m_s"] - 1.0))
        return row, trajectory

    @staticmethod
    def _outcome(scenario: AgaScenario, solution: TrajectorySolution) -> dict:
        """Table 3's quantities recomputed from the entry and exit states by the patched-conic
        code (not taken from the optimizer's objective)."""
        entry, exit_ = solution.states[0], solution.states[-1]
        r_in = scenario.planet_radius_m + entry[0]
        r_out = scenario.planet_radius_m + exit_[0]
        bending = float(planar_bending_rad(entry[1], r_in, entry[2], entry[3], exit_[1], r_out,
                                           exit_[2], exit_[3], scenario.mu_m3_s2))
        with np.errstate(invalid="ignore"):
            v_inf_plus = float(excess_speed_m_s(r_out, exit_[2], scenario.mu_m3_s2))
        return {
            "v_inf_minus_m_s": scenario.v_inf_minus_m_s,
            "v_s_minus_m_s": float(heliocentric_speed_m_s(
                scenario.planet_speed_m_s, scenario.v_inf_minus_m_s,
                scenario.approach_angle_rad)),
            "v_inf_plus_m_s": v_inf_plus,
            "v_s_plus_m_s": float(heliocentric_speed_m_s(
                scenario.planet_speed_m_s, v_inf_plus, scenario.approach_angle_rad - bending)),
            "bending_deg": math.degrees(bending),
            "atmospheric_arc_deg": math.degrees(exit_[1] - entry[1]),
            "entry_flight_path_angle_deg": math.degrees(entry[3]),
            "exit_flight_path_angle_deg": math.degrees(exit_[3]),
            "time_in_atmosphere_s": solution.final_time_s}

    @staticmethod
    def _trajectory(vehicle: str, flight: _Flight, functions,
                    solution: TrajectorySolution, nose_radius_m: float) -> pd.DataFrame:
        import pandas as pd

        x, lam = solution.states, solution.controls[:, 0]
        n = solution.time_s.size
        cl, cd = (np.asarray(v).ravel() for v in functions.coefficients.map(n)(lam, x[:, 0]))
        # (L/D)max at each node's altitude: lambda = 1 there by definition of lambda
        cl_best, cd_best = (np.asarray(v).ravel()
                            for v in functions.coefficients.map(n)(np.ones(n), x[:, 0]))
        rho = flight.atmosphere.state(x[:, 0]).density_kg_m3
        heat = flight.heating.stagnation(rho, x[:, 2], nose_radius_m, flight.material)
        return pd.DataFrame({
            "vehicle": vehicle, "node": np.arange(n), "time_s": solution.time_s,
            "altitude_m": x[:, 0], "lon_deg": np.degrees(x[:, 1]), "speed_m_s": x[:, 2],
            "gamma_deg": np.degrees(x[:, 3]), "lambda": lam, "cl": cl, "cd": cd,
            "l_over_d": np.abs(cl) / cd,
            "l_over_d_fraction_of_max": (np.abs(cl) / cd) / (cl_best / cd_best),
            "density_kg_m3": rho, "q_conv_w_cm2": np.asarray(heat.q_conv_w_m2) / W_PER_CM2,
            "q_rad_w_cm2": np.asarray(heat.q_rad_w_m2) / W_PER_CM2,
            "q_total_w_cm2": np.asarray(heat.q_total_w_m2) / W_PER_CM2,
            "wall_temp_k": np.asarray(heat.wall_temperature_k)})


@dataclass(frozen=True)
class _Refiner:
    """What every worker of a refinement holds (pickled to a cluster's workers)."""

    study: RefinementStudy
    optimizer: TrajectoryOptimizer
    plugin_name: str
    scenario: AgaScenario
    flight: _Flight
    show_iterations: bool


def refine_vehicle(refiner: _Refiner, item: tuple[_Start, str]
                   ) -> tuple[dict, pd.DataFrame | None, pd.DataFrame | None]:
    """One vehicle (item: its start and its place, "2 of 3"): its row, its trajectory (None
    if it did not converge) and the optimizer's iteration history of its solve."""
    start, place = item
    row, trajectory = refiner.study._refine(refiner.optimizer, refiner.plugin_name,
                                            refiner.scenario, start, refiner.flight, place,
                                            refiner.show_iterations)
    history = (labelled_history(refiner.optimizer, "vehicle", start.name)
               if "iterations" in row else None)  # the optimizer ran for this vehicle
    return row, trajectory, history


@contextmanager
def _iteration_bar(show: bool, description: str) -> Iterator[ProgressCallback]:
    """A progress bar of one trajectory solve (shown if `show`), and the callback
    that advances it: one step per solver iteration, with V_s+ (the objective is -V_s+) and the
    constraint violation of the iterate."""
    bar = tqdm(desc=description, unit="iteration", disable=not show)

    def progress(iteration: int, objective: float, violation: float) -> None:
        bar.update(1)
        bar.set_postfix_str(f"V_s+ {-objective:.1f} m/s, violation {violation:.1e}",
                            refresh=False)

    try:
        yield progress
    finally:
        bar.close()


def hyperbola_arcs(rows: pd.DataFrame, scenario: AgaScenario, radius_m: float,
                   points: int = 200) -> dict[str, np.ndarray]:
    """The incoming hyperbola from radius_m to the entry state and the outgoing one from the
    exit state to radius_m, as (points, 2) planetocentric x, y in m (the frame of the stored
    longitudes): the conics through the first and last rows of one vehicle's trajectory
    (physics.flyby.true_anomaly_rad; no atmosphere outside the interface)."""
    arcs = {}
    for part, row in (("incoming", rows.iloc[0]), ("outgoing", rows.iloc[-1])):
        r = scenario.planet_radius_m + float(row.altitude_m)
        speed, gamma = float(row.speed_m_s), math.radians(float(row.gamma_deg))
        f, e = true_anomaly_rad(r, speed, gamma, scenario.mu_m3_s2)
        semi_latus_m = (r * speed * math.cos(gamma)) ** 2 / scenario.mu_m3_s2
        # the true anomaly where the conic reaches radius_m: on the side the state is on
        f_far = math.acos(float(np.clip((semi_latus_m / radius_m - 1.0) / e, -1.0, 1.0)))
        anomaly = (np.linspace(-f_far, float(f), points) if part == "incoming"
                   else np.linspace(float(f), f_far, points))
        radius = semi_latus_m / (1.0 + e * np.cos(anomaly))
        angle = math.radians(float(row.lon_deg)) - float(f) + anomaly
        arcs[part] = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
    return arcs


def figures(refinement: pd.DataFrame, trajectory: pd.DataFrame, scenario: AgaScenario,
            run_dir: Path) -> dict[str, dict[str, np.ndarray]]:
    """Figs. 9-13 of the paper from the stored tables; returns the hyperbolas Fig. 12 draws
    (hyperbola_arcs of each vehicle)."""
    plt = pyplot()

    groups = list(trajectory.groupby("vehicle", sort=False))
    for column, factor, label, name in (
            ("altitude_m", 1e-3, "altitude, km", "refinement_altitude.png"),
            ("lambda", 1.0, r"$\lambda = C_L / C_{L,(L/D)max}$", "refinement_lambda.png"),
            ("speed_m_s", 1e-3, "speed, km/s", "refinement_speed.png")):
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        for vehicle, rows in groups:
            ax.plot(rows.time_s, rows[column] * factor, label=vehicle)
        ax.set(xlabel="time, s", ylabel=label)
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        save_figure(fig, run_dir / name)

    # Fig. 12: the planetocentric trajectory, planet to scale: the incoming hyperbola to the
    # interface, the atmospheric arc, the outgoing hyperbola; and the altitude along the pass
    fig, (ax_plane, ax_profile) = plt.subplots(1, 2, figsize=(12, 5.5))
    radius_km = scenario.planet_radius_m / 1e3
    interface_km = radius_km + scenario.interface_altitude_m / 1e3
    extent_km = PLANE_EXTENT_RADII * radius_km
    ax_plane.add_patch(plt.Circle((0, 0), radius_km, color="#c1440e", alpha=0.8))
    ax_plane.add_patch(plt.Circle((0, 0), interface_km, fill=False, ls=":", color="0.4"))
    arcs = {}
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for color, (vehicle, rows) in zip(colors, groups, strict=False):
        r = radius_km + rows.altitude_m / 1e3
        lon = np.radians(rows.lon_deg)
        arcs[vehicle] = hyperbola_arcs(rows, scenario, np.hypot(extent_km, extent_km) * 1e3)
        for part in ("incoming", "outgoing"):
            xy = arcs[vehicle][part] / 1e3
            ax_plane.plot(xy[:, 0], xy[:, 1], color=color, ls="--", lw=1.0)
        ax_plane.plot(r * np.cos(lon), r * np.sin(lon), color=color, lw=2.0,
                      label=f"{vehicle} (dashed: hyperbolas)")
        ax_profile.plot(rows.lon_deg, rows.altitude_m / 1e3, color=color, label=vehicle)
    ax_plane.set(xlim=(-extent_km, extent_km), ylim=(-extent_km, extent_km), xlabel="x, km",
                 ylabel="y, km", title="planetocentric trajectory (planet to scale, interface "
                 "dotted)")
    ax_plane.set_aspect("equal")
    ax_plane.legend(fontsize=8)
    ax_profile.set(xlabel="longitude travelled, deg", ylabel="altitude, km",
                   title="altitude along the atmospheric pass")
    ax_profile.grid(alpha=0.3)
    ax_profile.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, run_dir / "refinement_trajectory.png")

    # Fig. 13: velocity vectors V_p, V_inf-, V_inf+, V_s-, V_s+ (heliocentric, km/s)
    fig, ax = plt.subplots(figsize=(6.5, 6.0))
    vp = np.array([scenario.planet_speed_m_s, 0.0]) / 1e3
    alpha = scenario.approach_angle_rad
    v_in = scenario.v_inf_minus_m_s / 1e3 * np.array([math.cos(alpha), math.sin(alpha)])

    def arrow(start, vector, color, label, ls="-"):
        ax.annotate("", xy=start + vector, xytext=start,
                    arrowprops={"arrowstyle": "->", "color": color, "lw": 1.6, "ls": ls})
        ax.plot([], [], color=color, ls=ls, label=label)

    arrow(np.zeros(2), vp, "k", "$V_p$")
    arrow(vp, v_in, "0.5", r"$V_\infty^-$")
    arrow(np.zeros(2), vp + v_in, "0.5", "$V_s^-$", ls="--")
    for color, (_, row) in zip(colors, refinement.iterrows(), strict=False):
        if not row.get("converged", False):
            continue
        angle = alpha - math.radians(row["bending_deg"])
        v_out = row["v_inf_plus_m_s"] / 1e3 * np.array([math.cos(angle), math.sin(angle)])
        arrow(vp, v_out, color, rf"$V_\infty^+$ {row['vehicle']}")
        arrow(np.zeros(2), vp + v_out, color, f"$V_s^+$ {row['vehicle']}", ls="--")
    tips = [vp, vp + v_in] + [vp + row["v_inf_plus_m_s"] / 1e3 * np.array(
        [math.cos(alpha - math.radians(row["bending_deg"])),
         math.sin(alpha - math.radians(row["bending_deg"]))])
        for _, row in refinement.iterrows() if row.get("converged", False)]
    points = np.vstack([np.zeros(2), *tips])
    margin = 2.0
    ax.set(xlim=(points[:, 0].min() - margin, points[:, 0].max() + margin),
           ylim=(points[:, 1].min() - margin, points[:, 1].max() + margin))
    ax.set_aspect("equal")
    ax.set(xlabel="along $V_p$, km/s", ylabel="normal to $V_p$, km/s",
           title="velocity vectors (heliocentric)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, run_dir / "refinement_velocity_vectors.png", crop=True)  # equal aspect
    return arcs
