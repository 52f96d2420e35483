"""Study `flight`: fly one refined vehicle's AGA pass closed loop (issue 23 item 3).

The vehicle and its plan come from a refinement: `study.refinement_run=DIR` (the
refinement.parquet and trajectory.parquet of a finished refinement run, `study.vehicle=NAME`
choosing one), or, without it, the refinement is computed in this run first with the
refinement study's keys (its tables and figures land here too). The vehicle's models are
rebuilt from the configured plugins exactly as the refinement built them
(aga_studio.builtin.refinement.vehicle_models), and the pass is flown forward
(aga_studio.physics.flight.fly) under the configured guidance (`guidance=open_loop|tracking`,
`guidance.rate_hz`) from the plan's entry state.

Rotation (`study.rotation=true`, the planet key rotation_rate_rad_s): the plan, refined over the
non-rotating planet, is flown over the rotating one with the navigated state planet-relative, so
the guidance meets the rotation as one more perturbation (not checked against a plan refined in
the rotating frame, which the refinement cannot make yet).

The flown vehicle (the "truth"): the refinement's own models of the vehicle, its C_D over
(|C_L|, altitude) and its C_L*(h), and the atmosphere plugin's density, perturbed by
- study.density_scale: rho x scale at all altitudes;
- study.density_bump {low_m, high_m, factor}: rho x factor between low_m and high_m (the edges
  linear in ln rho over BUMP_EDGE_M, the same in the flight and in the perfect-knowledge plan);
- study.entry_gamma_offset_deg: the entry flight-path angle off the plan's;
- study.cl_scale: the vehicle's C_L at a commanded attitude is cl_scale times the model's (its
  C_D is the model's at that attitude: the drag polar C_D(C_L / cl_scale)).
The guidance knows none of these: it has the nominal models and its own measurements.

Perfect knowledge (`study.perfect_knowledge=true`): the refinement solved again with the same
perturbations in its models (a scaled and bumped density table, the fixed perturbed entry angle,
the scaled lift), from the nominal plan as guess: the best any guidance can do in that case.

Heating: the heating plugin itself (stagnation q, convective + radiative) at every guidance row
from the true density and the flown speed; the heat load is its trapezoidal time integral over
the rows (the rows are 1 / rate_hz apart). Outcomes: aga_studio.physics.flight's (exited,
captured, impact, invalid_command, ...), plus `heating_exceeded` for a pass that exits with a
peak heating above HEATING_MARGIN times the limit.

Tables: `flight` (per guidance row) and `flight_summary` (one row). Figure: flight.png (altitude,
lambda, speed, heating against time, the plan overlaid).
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from aga_studio.builtin.evaluation import DesignEvaluator, build_evaluator
from aga_studio.builtin.figures import pyplot, save_figure
from aga_studio.builtin.refinement import polar_altitudes, vehicle_models
from aga_studio.builtin.studies.refinement import (
    RefinementParams,
    RefinementStudy,
)
from aga_studio.builtin.trajectory import checked_solution
from aga_studio.contracts import (
    AerodynamicsModel,
    DynamicsModel,
    GasModel,
    GeometryModel,
    Guidance,
    GuidanceSetup,
    HeatingModel,
    Study,
    StudyContext,
    TrajectoryOptimizer,
)
from aga_studio.errors import UserInputError
from aga_studio.physics.flyby import heliocentric_speed_m_s, planar_bending_rad
from aga_studio.physics.heating import W_PER_CM2
from aga_studio.trajectory.aga import AgaFunctions, AgaModels, AgaScenario, aga_problem
from aga_studio.trajectory.ocp import TrajectoryGuess, TrajectorySolution
from aga_studio.trajectory.smooth import SmoothTable
from aga_studio.trajectory.tracking import PassModel

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

log = logging.getLogger("aga_studio")

#: width (m) of the density bump's edges, linear in ln rho
BUMP_EDGE_M = 500.0
#: an exited pass whose peak heating is above this times the limit is `heating_exceeded`
HEATING_MARGIN = 1.05
#: spacing (m) of the flown density table
TABLE_STEP_M = 50.0


class DensityBump(BaseModel):
    model_config = ConfigDict(extra="forbid")
    low_m: float = Field(ge=0)
    high_m: float = Field(gt=0)
    factor: float = Field(gt=0)

    @model_validator(mode="after")
    def _ordered(self) -> DensityBump:
        if not self.high_m > self.low_m + 2 * BUMP_EDGE_M:
            raise ValueError(f"density_bump: high_m ({self.high_m:g}) must exceed low_m "
                             f"({self.low_m:g}) by more than twice the edge width "
                             f"{BUMP_EDGE_M:g} m")
        return self


class FlightParams(RefinementParams):
    node_doubling_check: bool = Field(False, description="of the refinement run in-process")
    refinement_run: str | None = Field(None, description="a refinement run directory; null: run "
                                       "the refinement first, in this run")
    vehicle: str | None = Field(None, description="the vehicle to fly (of the refinement; "
                                "required when it holds several)")
    density_scale: float = Field(1.0, gt=0, description="true density / model density")
    density_bump: DensityBump | None = Field(None, description="a density factor over an "
                                             "altitude band")
    entry_gamma_offset_deg: float = Field(0.0, description="entry flight-path angle off plan")
    cl_scale: float = Field(1.0, gt=0, description="true C_L / model C_L at an attitude")
    perfect_knowledge: bool = Field(False, description="also solve the refinement knowing the "
                                    "perturbations (the bound on any guidance)")
    rotation: bool = Field(False, description="fly over the rotating planet (planet key "
                                  "rotation_rate_rad_s); the plan assumes none")
    floor_altitude_m: float = Field(0.0, ge=0, description="impact altitude")
    time_limit_s: float = Field(3000.0, gt=0, description="longest flight")

    @model_validator(mode="after")
    def _readable_run(self) -> FlightParams:
        if self.refinement_run is not None:
            run = Path(self.refinement_run).expanduser()
            for name in RefinementStudy.tables:
                if not (run / f"{name}.parquet").is_file():
                    raise ValueError(f"refinement_run: {run / (name + '.parquet')} not found "
                                     "(a refinement run directory holds refinement.parquet "
                                     "and trajectory.parquet)")
        return self


def density_factor(altitude_m, scale: float, bump: DensityBump | None):
    """True density over model density at the altitudes (module docstring)."""
    h = np.asarray(altitude_m, dtype=float)
    log_factor = np.full(h.shape, math.log(scale))
    if bump is not None:
        rise = np.clip((h - bump.low_m) / BUMP_EDGE_M, 0.0, 1.0)
        fall = np.clip((bump.high_m - h) / BUMP_EDGE_M, 0.0, 1.0)
        log_factor += math.log(bump.factor) * np.minimum(rise, fall)
    return np.exp(log_factor)


@dataclasses.dataclass(frozen=True)
class FlightCase:
    """Everything one flight needs, built from a refinement's vehicle."""

    scenario: AgaScenario
    models: AgaModels
    functions: AgaFunctions
    nominal: TrajectorySolution
    q_limit_w_m2: float
    nose_radius_m: float
    lambda_bounds: tuple[float, float]

    @functools.cached_property
    def pass_model(self) -> PassModel:
        """The guidance's model of the pass: one object per case, so that a guidance that
        derives gains from it (tracking) derives them once for many flights (a Monte Carlo)."""
        return PassModel.of(self.functions, self.models.vehicle, self.lambda_bounds,
                            self.scenario.interface_altitude_m + 10e3)


@dataclasses.dataclass(frozen=True)
class Dispersed:
    """One Monte Carlo case's truth beyond FlightParams' perturbations (the defaults: none).
    density_factor(altitudes) multiplies the true density; cd_scale the C_D at the flown
    attitude; mass_scale the mass; v_inf_minus_m_s and approach_angle_rad replace the
    scenario's; entry_periapsis_radius_m aims the entry at a vacuum periapsis instead of the
    plan's flight-path angle, entry_gamma_offset_rad adds to that angle (with
    p.entry_gamma_offset_deg); navigation(time_s, state) is the state the guidance is given
    (default: the true one)."""

    density_factor: Callable[[Any], Any] | None = None  # altitudes (m) -> factors
    cd_scale: float = 1.0
    mass_scale: float = 1.0
    v_inf_minus_m_s: float | None = None
    approach_angle_rad: float | None = None
    entry_periapsis_radius_m: float | None = None
    entry_gamma_offset_rad: float = 0.0
    navigation: Callable[[float, np.ndarray], np.ndarray] | None = None


def _nominal(rows: pd.DataFrame, interpolation: str) -> TrajectorySolution:
    states = np.column_stack([rows["altitude_m"], np.radians(rows["lon_deg"]),
                              rows["speed_m_s"], np.radians(rows["gamma_deg"])])
    time = rows["time_s"].to_numpy(dtype=float)
    return TrajectorySolution("aga_refinement", "refinement_run", interpolation, time, states,
                              rows["lambda"].to_numpy(dtype=float)[:, None], float(time[-1]),
                              math.nan, True, "", 0, 0.0, 0.0, 0.0)


@dataclasses.dataclass(frozen=True)
class _Planned:
    """A refined vehicle ready to fly: its refinement row and plan (trajectory rows by time),
    its models and flight case, the guidance and trajectory plugins, the planet's rotation."""

    name: str
    row: pd.Series
    plan: pd.DataFrame
    evaluator: DesignEvaluator
    case: FlightCase
    guidance: Guidance
    optimizer: TrajectoryOptimizer
    rotation_rate_rad_s: float


class FlightStudy(Study):
    Params = FlightParams
    params: FlightParams
    summary = "fly a refined vehicle's pass under a guidance through a perturbed atmosphere"
    tables = ("flight", "flight_summary")
    takes_design = False
    needs = (GeometryModel, GasModel, AerodynamicsModel, HeatingModel, DynamicsModel,
             TrajectoryOptimizer, Guidance)

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        p = self.params
        planned = self._planned(context)
        name, row, case, evaluator = planned.name, planned.row, planned.case, planned.evaluator
        guidance, optimizer, rotation_rate = (planned.guidance, planned.optimizer,
                                              planned.rotation_rate_rad_s)
        rate_hz = float(getattr(guidance.params, "rate_hz", 1.0))
        flown, flight_table, summary = fly_case(
            case, guidance, rate_hz, evaluator.heating, evaluator.material,
            lambda h: evaluator.atmosphere.state(h).density_kg_m3, p, rotation_rate)
        summary = {"vehicle": name, "guidance": context.model_name("guidance"), **summary,
                   "v_s_plus_refined_m_s": float(row["v_s_plus_m_s"])}
        summary["v_s_plus_change_from_refined_m_s"] = (summary["v_s_plus_m_s"]
                                                       - summary["v_s_plus_refined_m_s"])
        if p.perfect_knowledge:
            best = perfect_knowledge(case, optimizer, context.model_name("trajectory"), p)
            summary.update(best)
            summary["v_s_plus_over_perfect_knowledge"] = (
                summary["v_s_plus_m_s"] / best["v_s_plus_perfect_knowledge_m_s"])
        log.info("%s flown with %s: %s, V_s+ %.1f m/s (refined %.1f m/s)", name,
                 summary["guidance"], summary["outcome"], summary["v_s_plus_m_s"],
                 summary["v_s_plus_refined_m_s"])
        context.write_table("flight", flight_table.assign(vehicle=name))
        context.write_table("flight_summary", pd.DataFrame([summary]))
        figure(flight_table, planned.plan, case.q_limit_w_m2 / W_PER_CM2,
               context.run_dir / "flight.png")

    def _planned(self, context: StudyContext) -> _Planned:
        """The chosen vehicle of the refinement, its plan and models, ready to fly."""
        rotation_rate = self._rotation_rate(context)
        refinement, trajectories = self._refinement(context)
        row = self._vehicle_row(refinement)
        name = str(row["vehicle"])
        if not bool(row.get("converged", False)):
            raise UserInputError(f"study.vehicle: the refinement of {name} did not converge "
                                 f"({row.get('message', '')}): no plan to fly")
        guidance = context.load_model(Guidance)
        optimizer = context.load_model(TrajectoryOptimizer)
        # the plan's control interpolation: the configured trajectory plugin's (the refinement
        # run's own configuration is not read back)
        interpolation = str(getattr(optimizer.params, "control_interpolation", "linear"))
        plan = trajectories[trajectories["vehicle"].astype(str) == name].sort_values("time_s")
        evaluator, case = self._case(context, row, plan, interpolation)
        return _Planned(name, row, plan, evaluator, case, guidance, optimizer, rotation_rate)

    def _rotation_rate(self, context: StudyContext) -> float:
        if not self.params.rotation:
            return 0.0
        rate = float(context.planet.rotation_rate_rad_s)
        if rate == 0.0:
            raise UserInputError(f"study.rotation: planet {context.planet.name!r} has no rotation "
                                 "data (planet.rotation_rate_rad_s is 0); give its rate or set "
                                 "study.rotation=false")
        return rate

    def _refinement(self, context: StudyContext) -> tuple[pd.DataFrame, pd.DataFrame]:
        import pandas as pd

        p = self.params
        if p.refinement_run is not None:
            source = Path(p.refinement_run).expanduser()
        else:  # the refinement first, in this run directory (as the temperatures study does)
            source = context.run_dir
            if not all((source / f"{t}.parquet").is_file() for t in RefinementStudy.tables):
                fields = {k: getattr(p, k) for k in RefinementParams.model_fields}
                if p.vehicle is not None:
                    fields["vehicles"] = [p.vehicle]
                RefinementStudy(RefinementParams(**fields)).run(context)
        return (pd.read_parquet(source / "refinement.parquet"),
                pd.read_parquet(source / "trajectory.parquet"))

    def _vehicle_row(self, refinement: pd.DataFrame) -> pd.Series:
        names = [str(v) for v in refinement["vehicle"]]
        choice = self.params.vehicle
        if choice is None:
            if len(names) != 1:
                raise UserInputError(f"study.vehicle: the refinement holds {', '.join(names)}; "
                                     "choose one with study.vehicle=NAME")
            choice = names[0]
        if choice not in names:
            raise UserInputError(f"study.vehicle: unknown {choice}; available: "
                                 f"{', '.join(names)}")
        return refinement.iloc[names.index(choice)]

    def _case(self, context: StudyContext, row: pd.Series, rows: pd.DataFrame,
              interpolation: str):
        p = self.params
        planet = context.planet
        scenario = AgaScenario(planet.mu_m3_s2, planet.radius_m,
                               planet.atmosphere_interface_altitude_m, p.v_inf_minus_m_s,
                               p.heliocentric_speed_m_s, math.radians(p.approach_angle_deg))
        low = p.min_altitude_m - 5000.0
        high = scenario.interface_altitude_m
        evaluator = build_evaluator(context, p.model_copy(
            update={"table_altitude_step_m": p.polar_altitude_step_m}), [low, high])
        design = {k: float(row[k]) for k in evaluator.problem.variables}
        models, summary = vehicle_models(evaluator, design, scenario,
                                         polar_altitudes(low, high, p.polar_altitude_step_m),
                                         p.min_altitude_m)
        limit = float(row["q_limit_w_cm2"]) * W_PER_CM2
        if not limit > 0:  # the refinement's q_max_w_cm2=none
            raise UserInputError(f"study.vehicle: the refinement of {row['vehicle']} has no "
                                 "heating limit; the flight study flies heating-limited plans")
        problem, functions = aga_problem(scenario, models, limit, p.min_altitude_m)
        case = FlightCase(scenario, models, functions, _nominal(rows, interpolation), limit,
                          float(summary["body_nose_radius_m"]),
                          (float(problem.control_lower[0]), float(problem.control_upper[0])))
        return evaluator, case


def fly_case(case: FlightCase, guidance: Guidance, rate_hz: float, heating, material,
             true_density, p: FlightParams, rotation_rate_rad_s: float = 0.0,
             dispersed: Dispersed = Dispersed()):
    """Fly the case's vehicle under the guidance through the perturbed truth (module
    docstring; `dispersed`: a Monte Carlo case's). true_density: altitude (m) array -> the
    atmosphere plugin's kg/m^3. Returns (the FlightResult, the flight table, the summary
    row)."""
    import pandas as pd

    from aga_studio.physics.flight import (
        DensityTable,
        FlightPlanet,
        FlightVehicle,
        fly,
        hyperbolic_entry_state,
    )

    scenario, nominal = case.scenario, case.nominal
    d = dispersed
    if d.v_inf_minus_m_s is not None:
        scenario = dataclasses.replace(scenario, v_inf_minus_m_s=d.v_inf_minus_m_s)
    if d.approach_angle_rad is not None:
        scenario = dataclasses.replace(scenario, approach_angle_rad=d.approach_angle_rad)
    radius = scenario.planet_radius_m
    top = scenario.interface_altitude_m + 10e3
    model = case.pass_model
    cl_max = float(case.models.vehicle.cl_max)
    onboard_heating = case.functions.heating

    def heat_rate_w_m2(density, speed):  # the refinement's heating model, W/m^2
        q = onboard_heating.map(np.size(density))(np.log(density), speed)
        return np.asarray(q).ravel()

    guidance.reset(GuidanceSetup(nominal, model.cl_star, cl_max, rate_hz, radius, model=model,
                                 scenario=scenario, heat_rate_w_m2=heat_rate_w_m2,
                                 heat_rate_limit_w_m2=case.q_limit_w_m2))
    grid = np.arange(0.0, top + TABLE_STEP_M, TABLE_STEP_M)

    # the truth: density table with the perturbations; C_D at the commanded attitude
    factor = density_factor(grid, p.density_scale, p.density_bump)
    if d.density_factor is not None:
        factor = factor * d.density_factor(grid)
    truth = DensityTable(grid, np.asarray(true_density(grid), dtype=float) * factor)
    scale = p.cl_scale

    def true_cd(abs_cl: float, altitude_m: float) -> float:
        return d.cd_scale * model.drag_coefficient(abs_cl / (scale * model.cl_star(altitude_m)),
                                                   altitude_m)

    vehicle = FlightVehicle(case.models.vehicle.mass_kg * d.mass_scale,
                            case.models.vehicle.reference_area_m2,
                            true_cd, cl_max=cl_max * max(1.0, scale),
                            drag_depends_on_altitude=True)
    ratios: list[float] = []

    def flown_guidance(time_s, state, sensed):
        navigated = state if d.navigation is None else d.navigation(time_s, state)
        cl, bank = guidance.command(time_s, navigated, sensed)
        ratios.append(float(getattr(guidance, "density_ratio", math.nan)))
        return scale * float(cl), float(bank)

    planet = FlightPlanet(scenario.mu_m3_s2, radius, rotation_rate_rad_s)
    entry = nominal.states[0]
    try:
        if d.entry_periapsis_radius_m is not None:
            entry_state = hyperbolic_entry_state(
                scenario.v_inf_minus_m_s, planet, scenario.interface_altitude_m,
                periapsis_radius_m=d.entry_periapsis_radius_m, lon_rad=float(entry[1]))
        else:
            entry_state = hyperbolic_entry_state(
                scenario.v_inf_minus_m_s, planet, scenario.interface_altitude_m,
                flight_path_angle_rad=float(entry[3]) + math.radians(p.entry_gamma_offset_deg)
                + d.entry_gamma_offset_rad, lon_rad=float(entry[1]))
    except ValueError as error:
        raise UserInputError(f"study.entry_gamma_offset_deg: {error}") from None
    result = fly(entry_state, flown_guidance, planet=planet, vehicle=vehicle, atmosphere=truth,
                 interface_altitude_m=scenario.interface_altitude_m, rate_hz=rate_hz,
                 floor_altitude_m=p.floor_altitude_m, time_limit_s=p.time_limit_s)

    altitude = result.state[:, 0] - radius
    speed = result.state[:, 3]
    q = np.asarray(heating.stagnation(result.density_kg_m3, speed, case.nose_radius_m,
                                      material).q_total_w_m2, dtype=float)
    heat_load = np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1])
                                                 * np.diff(result.time_s))])
    ratio = np.array(ratios + [ratios[-1] if ratios else math.nan])[:altitude.size]
    if ratio.size < altitude.size:
        ratio = np.pad(ratio, (0, altitude.size - ratio.size), constant_values=math.nan)
    estimated = np.array([model.density(h) for h in altitude]) * ratio
    commanded = result.lift_coefficient / scale
    table = pd.DataFrame({
        "time_s": result.time_s, "altitude_m": altitude,
        "lon_deg": np.degrees(result.state[:, 1]), "speed_m_s": speed,
        "gamma_deg": np.degrees(result.state[:, 4]), "cl_commanded": commanded,
        "cl_flown": result.lift_coefficient,
        "lambda": commanded / np.array([model.cl_star(h) for h in altitude]),
        "bank_deg": np.degrees(result.bank_rad), "density_kg_m3": result.density_kg_m3,
        "density_estimated_kg_m3": estimated, "q_total_w_cm2": q / W_PER_CM2,
        "g_load": result.g_load, "heat_load_j_m2": heat_load})

    outcome, reason = result.outcome, result.reason
    peak_q = float(np.max(q))
    v_s_plus = bending = v_inf_plus = math.nan
    if outcome == "exited":
        entry_inertial = _inertial(entry_state, 0.0, rotation_rate_rad_s)
        exit_inertial = _inertial(result.state[-1], float(result.time_s[-1]),
                                  rotation_rate_rad_s)
        lon_in, r_in, v_in, gamma_in = entry_inertial
        lon_out, r_out, v_out, gamma_out = exit_inertial
        bending = float(planar_bending_rad(lon_in, r_in, v_in, gamma_in, lon_out, r_out, v_out,
                                           gamma_out, scenario.mu_m3_s2))
        v_inf_plus = result.v_inf_plus_m_s
        v_s_plus = float(heliocentric_speed_m_s(scenario.planet_speed_m_s, v_inf_plus,
                                                scenario.approach_angle_rad - bending))
        if peak_q > HEATING_MARGIN * case.q_limit_w_m2:
            outcome = "heating_exceeded"
            reason = (f"exited with a peak heating {peak_q / W_PER_CM2:.1f} W/cm^2 above "
                      f"{HEATING_MARGIN:g} x the limit {case.q_limit_w_m2 / W_PER_CM2:.1f} W/cm^2")
    summary = {
        "outcome": outcome, "reason": reason, "rate_hz": rate_hz,
        "density_scale": p.density_scale,
        "density_bump_factor": p.density_bump.factor if p.density_bump else 1.0,
        "density_bump_low_m": p.density_bump.low_m if p.density_bump else math.nan,
        "density_bump_high_m": p.density_bump.high_m if p.density_bump else math.nan,
        "entry_gamma_offset_deg": p.entry_gamma_offset_deg, "cl_scale": p.cl_scale,
        "v_s_plus_m_s": v_s_plus, "v_inf_plus_m_s": v_inf_plus,
        "bending_deg": math.degrees(bending), "q_limit_w_cm2": case.q_limit_w_m2 / W_PER_CM2,
        "peak_q_w_cm2": peak_q / W_PER_CM2, "peak_q_over_limit": peak_q / case.q_limit_w_m2,
        "peak_g_load": result.peak_g_load, "heat_load_j_m2": float(heat_load[-1]),
        "min_altitude_m": result.min_altitude_m, "flight_time_s": float(result.time_s[-1])}
    return result, table, summary


def _inertial(state, time_s: float, rotation_rate_rad_s: float):
    """(longitude rad, radius m, speed m/s, flight-path angle rad) in the inertial frame of a
    planar (equatorial, eastward) planet-relative state: the arguments of planar_bending_rad."""
    from aga_studio.physics.flight import inertial_velocity_local

    up, east, _ = inertial_velocity_local(state, rotation_rate_rad_s)
    return (float(state[1]) + rotation_rate_rad_s * time_s, float(state[0]),
            math.hypot(up, east), math.atan2(up, east))


def perfect_knowledge(case: FlightCase, optimizer: TrajectoryOptimizer, plugin_name: str,
                      p: FlightParams) -> dict[str, Any]:
    """The refinement solved with the flight's perturbations in its models (module docstring),
    from the nominal plan: its V_s+ and whether it converged."""
    scenario, models = case.scenario, case.models
    table = models.log_density
    (h_grid,) = table.grids
    log_density = SmoothTable((h_grid,), np.asarray(table.values) + np.log(
        density_factor(h_grid, p.density_scale, p.density_bump)))
    vehicle = models.vehicle
    s = p.cl_scale
    vehicle = dataclasses.replace(vehicle, cl_star=vehicle.cl_star * s,
                                  cl_max=vehicle.cl_max * s, cl_grid=vehicle.cl_grid * s)
    perturbed = AgaModels(log_density, models.log_heating, vehicle)
    problem, _ = aga_problem(scenario, perturbed, case.q_limit_w_m2, p.min_altitude_m)
    if p.entry_gamma_offset_deg != 0.0:
        gamma = float(case.nominal.states[0, 3]) + math.radians(p.entry_gamma_offset_deg)
        lower, upper = problem.initial_lower.copy(), problem.initial_upper.copy()
        lower[3] = upper[3] = gamma
        problem = dataclasses.replace(problem, initial_lower=lower, initial_upper=upper)
    nominal = case.nominal
    solution = checked_solution(plugin_name, problem, optimizer.solve(
        problem, TrajectoryGuess(nominal.time_s, nominal.states, nominal.controls)))
    outcome = RefinementStudy._outcome(scenario, solution)
    return {"v_s_plus_perfect_knowledge_m_s": outcome["v_s_plus_m_s"]
            if solution.converged else math.nan,
            "perfect_knowledge_converged": bool(solution.converged),
            "perfect_knowledge_message": solution.message}


def figure(flight: pd.DataFrame, plan: pd.DataFrame, q_limit_w_cm2: float, path: Path) -> None:
    """Altitude, lambda, speed and stagnation heating against time, flown and planned."""
    plt = pyplot()

    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for ax, (column, factor, label) in zip(axes.ravel(), (
            ("altitude_m", 1e-3, "altitude, km"), ("lambda", 1.0, r"$\lambda$"),
            ("speed_m_s", 1e-3, "speed, km/s"), ("q_total_w_cm2", 1.0, r"$\dot q$, W/cm$^2$")),
            strict=True):
        ax.plot(flight.time_s, flight[column] * factor, label="flown")
        ax.plot(plan.time_s, plan[column] * factor, "k--", lw=1, label="plan")
        ax.set(ylabel=label)
        ax.grid(alpha=0.3)
    axes[1, 1].axhline(q_limit_w_cm2, color="r", lw=0.8, ls=":", label="limit")
    axes[0, 0].legend()
    axes[1, 1].legend()
    for ax in axes[1]:
        ax.set(xlabel="time, s")
    fig.tight_layout()
    save_figure(fig, path)
