"""Study `temperatures` (Mars preset `mars_temperatures`): wall temperatures along the refined
trajectories (paper section V, Figs. 14-17, methods of section II.D), with the surface
temperature field at chosen times.

Where the trajectories come from (one of, in this order):

- `study.trajectory_file=FILE` (Parquet or CSV, any dynamics plugin's table; see
  aga_studio.builtin.thermal for its columns) for the vehicle of the `design` block, or of
  `study.mesh_file=FILE` (LaWGS/STL, with `study.nose_radius_m`);
- `study.refinement_run=DIR`: the refinement.parquet and trajectory.parquet of a finished
  mars_refinement run (nothing is recomputed but the vehicles' polars, from the gas-table cache);
- neither: the study runs the refinement itself first, with the same keys as mars_refinement
  (its tables and figures land in this run directory too), so that one command gives everything.
  A killed run resumes after the refinement if its tables were written (rerun into the same
  hydra.run.dir).

Tables: temperature_history (long format: vehicle, node, time, region, station, q conv/rad/total,
T_w, margin to material.max_temperature_k), temperature_peaks (per vehicle and region: peak T_w,
where, when, time above T_max, heat load), temperature_leading_edge_profile (peak-over-time T_w
along the leading edge, station 0 = stagnation point) and, for refined vehicles,
temperature_checks (the acceptance quantities: consistency with the refinement's q_max and with
the simplified model's wall_temp_k, where the peak sits, centerline/leading-edge ratio).
Figures: temperature_leading_edge_<vehicle>.png and temperature_centerline_<vehicle>.png (Figs.
14-17); surface/<vehicle>/temperature_t<sec>.vtk and .png (cell data wall_temp_k, q_total_w_cm2,
incidence_deg, method).
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import Field, model_validator

from aga_studio.builtin.evaluation import build_evaluator
from aga_studio.builtin.studies.refinement import (
    RefinementParams,
    RefinementStudy,
)
from aga_studio.builtin.thermal import (
    HISTORY_UNITS,
    PEAK_UNITS,
    VehicleThermal,
    check_trajectory_columns,
    field_file_stem,
    history_frame,
    leading_edge_profile,
    peak_rows,
    polar_span_m,
    surface_views,
    temperature_maps,
)
from aga_studio.contracts import (
    AerodynamicsModel,
    DynamicsModel,
    GasModel,
    GeometryModel,
    HeatingModel,
    Study,
    StudyContext,
    TrajectoryOptimizer,
)
from aga_studio.errors import UserInputError
from aga_studio.physics import thermal
from aga_studio.physics.heating import W_PER_CM2
from aga_studio.physics.mesh_io import MeshFileError, import_mesh, write_vtk
from aga_studio.store import atomic_path

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

#: the peak-heating arc: nodes whose stagnation q is within 1 % of its maximum
PEAK_ARC_FRACTION = 0.99
log = logging.getLogger("aga_studio")

REFINEMENT_COLUMNS = ("vehicle", "altitude_m", "converged", "q_limit_w_cm2", "q_max_w_cm2",
                      "time_heating_limit_active_s")


def _read_table(path: Path, key: str) -> pd.DataFrame:
    import pandas as pd

    if not path.is_file():
        raise ValueError(f"{key}: {path} not found")
    try:
        if path.suffix.lower() == ".csv":
            return pd.read_csv(path, comment="#")
        return pd.read_parquet(path)
    except Exception as error:  # noqa: BLE001 (any reader failure is a bad file)
        raise ValueError(f"{key}: {path}: cannot read ({' '.join(str(error).split())[:120]})"
                         ) from None


def _read_mesh(path: Path):
    try:
        return import_mesh(path)
    except MeshFileError as error:
        raise ValueError(f"mesh_file: {error}") from None
    except OSError as error:
        raise ValueError(f"mesh_file: {path}: cannot read ({error.strerror})") from None


def _one_vehicle(frame: pd.DataFrame, path: Path, vehicles: list[str] | None) -> pd.DataFrame:
    """The rows of one vehicle of a trajectory table with a `vehicle` column (chosen by
    study.vehicles when it holds several, as a mars_refinement trajectory.parquet does)."""
    if "vehicle" not in frame.columns:
        return frame
    names = list(dict.fromkeys(frame["vehicle"].astype(str)))
    if vehicles is not None and len(vehicles) == 1 and vehicles[0] in names:
        return frame[frame["vehicle"].astype(str) == vehicles[0]]
    if len(names) > 1 or vehicles is not None and vehicles != names:
        raise ValueError(f"vehicles: trajectory_file {path} holds vehicles {', '.join(names)}; "
                         "choose one with study.vehicles=[NAME]")
    return frame


class TemperaturesParams(RefinementParams):
    node_doubling_check: bool = Field(False, description="of the refinement run in-process")
    refinement_run: str | None = Field(None, description="a mars_refinement run directory; null: "
                                       "run the refinement first, in this run")
    trajectory_file: str | None = Field(None, description="a trajectory table (Parquet/CSV) of "
                                        "the design block's vehicle (or mesh_file's) instead")
    altitude_m: float | None = Field(None, ge=0, description="the altitude of a trajectory_file "
                                     "without an altitude_m column (the equilibrium glide)")
    mesh_file: str | None = Field(None, description="LaWGS/STL vehicle of a trajectory_file")
    nose_radius_m: float | None = Field(None, gt=0, description="nose and leading-edge radius of "
                                        "a mesh_file vehicle")
    figure_vehicles: list[str] | Literal["all"] = Field(
        default_factory=lambda: ["soln1", "soln3"], description="vehicles of Figs. 14-17 "
        "(missing ones are skipped), or all")
    field_times_s: list[float] | None = Field(None, description="times of the surface fields "
                                              "(nearest node); null: the peak-heating node")
    leading_edge_stations: int = Field(50, ge=2, description="stations along the leading edge")
    centerline_stations: int = Field(50, ge=2, description="stations along the centerline")

    @model_validator(mode="after")
    def _readable_inputs(self) -> TemperaturesParams:
        """Bad files are bad input: found before anything runs or is written."""
        if self.trajectory_file is not None:
            path = Path(self.trajectory_file).expanduser()
            frame = _read_table(path, "trajectory_file")
            try:
                check_trajectory_columns(list(frame.columns), f"trajectory_file: {path}",
                                         self.altitude_m is not None)
            except UserInputError as error:
                raise ValueError(str(error)) from None
            _one_vehicle(frame, path, self.vehicles)
            if self.mesh_file is not None:
                if self.nose_radius_m is None:
                    raise ValueError("nose_radius_m: required with mesh_file")
                mesh = _read_mesh(Path(self.mesh_file).expanduser())
                try:
                    thermal.leading_edge_stations(mesh, 2)
                    thermal.centerline_stations(mesh, 2)
                except thermal.MissingRegionError as error:
                    raise ValueError(f"mesh_file: {self.mesh_file}: {error}") from None
        elif self.mesh_file is not None:
            raise ValueError("mesh_file: needs trajectory_file (the trajectory it flies)")
        elif self.refinement_run is not None:
            run = Path(self.refinement_run).expanduser()
            refinement = _read_table(run / "refinement.parquet", "refinement_run")
            missing = [c for c in REFINEMENT_COLUMNS if c not in refinement.columns]
            if missing:
                raise ValueError(f"refinement_run: {run / 'refinement.parquet'} misses column(s)"
                                 f" {', '.join(missing)}")
            trajectory = _read_table(run / "trajectory.parquet", "refinement_run")
            try:
                check_trajectory_columns(list(trajectory.columns),
                                         f"refinement_run: {run / 'trajectory.parquet'}", False)
            except UserInputError as error:
                raise ValueError(str(error)) from None
            if "vehicle" not in trajectory.columns:
                raise ValueError(f"refinement_run: {run / 'trajectory.parquet'} misses column "
                                 "vehicle")
        if self.field_times_s is not None and any(t < 0 for t in self.field_times_s):
            raise ValueError("field_times_s: times must be >= 0 s")
        return self


class TemperaturesStudy(Study):
    Params = TemperaturesParams
    params: TemperaturesParams
    takes_design = True
    summary = "wall temperatures along refined trajectories and surface fields (paper V, " \
              "Figs. 14-17)"
    tables = ("temperature_history", "temperature_peaks", "temperature_leading_edge_profile",
              "temperature_checks")
    needs = (GeometryModel, GasModel, AerodynamicsModel, HeatingModel, DynamicsModel,
             TrajectoryOptimizer)

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        p = self.params
        planet = context.planet
        if p.trajectory_file is not None:
            self._run_trajectory_file(context)
            return
        if p.refinement_run is not None:
            source = Path(p.refinement_run).expanduser()
        else:  # the refinement first, in this run directory
            source = context.run_dir
            finished = all((source / f"{name}.parquet").is_file()
                           for name in RefinementStudy.tables)
            if finished:  # a killed run of this configuration (the runner checked its hash)
                log.info("%s: reusing the refinement tables of the interrupted run", source)
            else:
                fields = {k: getattr(p, k) for k in RefinementParams.model_fields}
                RefinementStudy(RefinementParams(**fields)).run(context)
        refinement = pd.read_parquet(source / "refinement.parquet")
        trajectories = pd.read_parquet(source / "trajectory.parquet")
        if p.vehicles is not None:
            unknown = sorted(set(p.vehicles) - set(refinement["vehicle"]))
            if unknown:
                raise UserInputError(f"study.vehicles: unknown {', '.join(unknown)}; available: "
                                     f"{', '.join(refinement['vehicle'])}")
            refinement = refinement[refinement["vehicle"].isin(p.vehicles)]
        refinement = refinement[refinement["converged"].astype(bool)]
        if refinement.empty:
            raise UserInputError(f"{source / 'refinement.parquet'}: no converged vehicle to "
                                 "compute temperatures for")
        low = p.min_altitude_m - 5000.0
        high = planet.atmosphere_interface_altitude_m  # the gas tables stop at the interface
        evaluator = build_evaluator(context, p.model_copy(
            update={"table_altitude_step_m": p.polar_altitude_step_m}), [low, high])
        results = []
        for _, row in refinement.iterrows():
            vehicle = str(row["vehicle"])
            trajectory = trajectories[trajectories["vehicle"] == vehicle].sort_values("time_s")
            design = {k: float(row[k]) for k in evaluator.problem.variables}
            model = VehicleThermal.from_design(evaluator, design, **self._station_counts())
            history, h = model.history(trajectory, source=f"{source / 'trajectory.parquet'}")
            results.append((vehicle, model, history, h, trajectory, row, design))
        self._check_field_times([r[2] for r in results])

        histories, peaks, profiles, checks = [], [], [], []
        for vehicle, model, history, h, trajectory, row, design in results:
            speed = trajectory["speed_m_s"].to_numpy(dtype=float)
            histories.append(history_frame(vehicle, history, h, speed, model.max_temperature_k))
            for peak in peak_rows(vehicle, history, h, speed, model.max_temperature_k):
                peaks.append({**peak, "q_limit_w_cm2": float(row["q_limit_w_cm2"])})
            profile = leading_edge_profile(vehicle, history)
            profiles.append(profile)
            checks.append(self._checks(vehicle, model, history, h, speed, row, design, profile,
                                       planet.atmosphere_interface_altitude_m))
        self._write(context, histories, peaks, profiles, pd.DataFrame(checks))
        self._figures(context, [(r[0], r[1], r[2]) for r in results])

    def _station_counts(self) -> dict:
        return {"leading_edge_stations": self.params.leading_edge_stations,
                "centerline_stations": self.params.centerline_stations}

    def _check_field_times(self, histories: list[thermal.ThermalHistory]) -> None:
        if self.params.field_times_s is None:
            return
        end = min(float(h.time_s[-1]) for h in histories)
        late = [t for t in self.params.field_times_s if t > end]
        if late:
            raise UserInputError(f"study.field_times_s: {late} beyond the end of a trajectory "
                                 f"({end:.1f} s); allowed 0..{end:.1f} s")

    def _run_trajectory_file(self, context: StudyContext) -> None:
        p = self.params
        assert p.trajectory_file is not None  # the caller's condition
        path = Path(p.trajectory_file).expanduser()
        trajectory = _one_vehicle(_read_table(path, "trajectory_file"), path,
                                  p.vehicles).sort_values("time_s")
        if "altitude_m" in trajectory:
            h = trajectory["altitude_m"].to_numpy(dtype=float)
        elif p.altitude_m is not None:
            h = np.array([float(p.altitude_m)])
        else:
            raise UserInputError(f"{path}: no altitude_m column; give study.altitude_m=H")
        evaluator = build_evaluator(context, p.model_copy(
            update={"table_altitude_step_m": p.polar_altitude_step_m}),
            polar_span_m(h, p.polar_altitude_step_m))
        if p.mesh_file is not None:
            from aga_studio.builtin.geometry import ImportedShape

            shape = ImportedShape(_read_mesh(Path(p.mesh_file).expanduser()))
            if p.nose_radius_m is None:
                raise UserInputError("study.nose_radius_m: a mesh_file body needs its nose "
                                     "radius (m) for the stagnation heating")
            model = VehicleThermal(evaluator, shape, p.nose_radius_m, **self._station_counts())
            vehicle = Path(p.mesh_file).stem
        elif context.config.get("design"):
            model = VehicleThermal.from_design(evaluator, context.config["design"],
                                               **self._station_counts())
            vehicle = "design"
        else:
            raise UserInputError("design: a trajectory_file needs its vehicle: a design block "
                                 "(design.length_m=...) or study.mesh_file=FILE")
        history, altitude = model.history(trajectory, p.altitude_m, source=str(path))
        self._check_field_times([history])
        speed = trajectory["speed_m_s"].to_numpy(dtype=float)
        peaks = peak_rows(vehicle, history, altitude, speed, model.max_temperature_k)
        self._write(context, [history_frame(vehicle, history, altitude, speed,
                                            model.max_temperature_k)],
                    peaks, [leading_edge_profile(vehicle, history)], None)
        self._figures(context, [(vehicle, model, history)])

    @staticmethod
    def _checks(vehicle: str, model: VehicleThermal, history: thermal.ThermalHistory,
                h: np.ndarray, speed: np.ndarray, row: pd.Series, design: dict,
                profile: pd.DataFrame, interface_m: float) -> dict:
        """The acceptance quantities of one refined vehicle."""
        import pandas as pd

        t_stag = np.asarray(history.stagnation.wall_temperature_k)
        q_stag = np.asarray(history.stagnation.q_total_w_m2) / W_PER_CM2  # as the rows
        peak = int(np.argmax(t_stag))
        lowest = float(np.min(h))
        # where the heating limit binds, the stagnation point sits at its peak over an arc (q
        # within 1 % of its maximum, T_w within ~0.25 %): the arc is where the peak occurs
        arc = np.flatnonzero(q_stag >= PEAK_ARC_FRACTION * np.max(q_stag))
        # the node where the refinement's heating constraint became active
        active_time = float(row["time_heating_limit_active_s"])
        active = int(np.argmin(np.abs(history.time_s - active_time))) \
            if math.isfinite(active_time) else None
        q_error = (float(q_stag[active] / float(row["q_max_w_cm2"]) - 1.0) if active is not None
                   else math.nan)
        # the simplified model's equilibrium glide of the same vehicle, through the same API
        simplified, glide = model.evaluator.evaluate(design, with_history=True)
        glide_error = math.nan
        if glide is not None:
            glide_table = pd.DataFrame({"time_s": glide.time_s, "speed_m_s": glide.speed_m_s,
                                        "cl": glide.cl})
            glide_history, _ = model.history(glide_table, altitude_m=design["altitude_m"],
                                             source="glide_history")
            glide_error = float(glide_history.stagnation.wall_temperature_k[0]
                                - simplified["wall_temp_k"])
        edge_peak = float(np.max(history.leading_edge.wall_temperature_k))
        center_peak = float(np.max(history.centerline.wall_temperature_k))
        steps = np.diff(profile["peak_wall_temp_k"].to_numpy())
        return {
            "vehicle": vehicle, "q_limit_w_cm2": float(row["q_limit_w_cm2"]),
            "refinement_q_max_w_cm2": float(row["q_max_w_cm2"]),
            "active_node_time_s": float(history.time_s[active]) if active is not None
            else math.nan,
            "stagnation_q_at_active_node_w_cm2": float(q_stag[active]) if active is not None
            else math.nan,
            "stagnation_q_rel_error_at_active_node": q_error,
            "glide_entry_wall_temp_k": float(simplified["wall_temp_k"]),
            "glide_entry_wall_temp_error_k": glide_error,
            "stagnation_peak_wall_temp_k": float(t_stag[peak]),
            "peak_altitude_m": float(h[peak]), "min_altitude_m": lowest,
            "peak_altitude_fraction_of_range": float((h[peak] - lowest) / (interface_m - lowest)),
            "peak_arc_start_s": float(history.time_s[arc[0]]),
            "peak_arc_end_s": float(history.time_s[arc[-1]]),
            "peak_arc_min_altitude_m": float(np.min(h[arc])),
            "peak_arc_altitude_fraction_of_range": float(
                (np.min(h[arc]) - lowest) / (interface_m - lowest)),
            "peak_speed_m_s": float(speed[peak]), "entry_speed_m_s": float(speed[0]),
            "peak_speed_fraction_of_entry": float(speed[peak] / speed[0]),
            "leading_edge_peak_wall_temp_k": edge_peak,
            "centerline_peak_wall_temp_k": center_peak,
            "centerline_to_leading_edge_ratio": center_peak / edge_peak,
            "centerline_to_stagnation_ratio": center_peak / float(t_stag[peak]),
            "leading_edge_falling": float(np.all(steps < 0.0)),
            "leading_edge_tip_to_stagnation_ratio": float(
                profile["peak_wall_temp_k"].iloc[-1] / profile["peak_wall_temp_k"].iloc[0])}

    @staticmethod
    def _write(context: StudyContext, histories, peaks, profiles, checks) -> None:
        import pandas as pd

        context.write_table("temperature_history", pd.concat(histories, ignore_index=True),
                            HISTORY_UNITS)
        context.write_table("temperature_peaks", pd.DataFrame(peaks), PEAK_UNITS)
        context.write_table("temperature_leading_edge_profile",
                            pd.concat(profiles, ignore_index=True))
        # a trajectory of one's own has no refinement to check against: the table is empty
        context.write_table("temperature_checks",
                            checks if checks is not None else pd.DataFrame(
                                {"vehicle": pd.Series(dtype=str)}),
                            {"stagnation_q_rel_error_at_active_node": "1"}
                            if checks is not None else None)

    def _figures(self, context: StudyContext, results) -> None:
        p = self.params
        wanted = None if p.figure_vehicles == "all" else set(p.figure_vehicles)
        absent = sorted((wanted or set()) - {vehicle for vehicle, _, _ in results})
        if absent and len(results) > 1:
            log.warning("study.figure_vehicles: no temperatures for %s (computed: %s)",
                        ", ".join(absent), ", ".join(v for v, _, _ in results))
        for vehicle, model, history in results:
            if wanted is None or vehicle in wanted or len(results) == 1:
                temperature_maps(vehicle, history, model.max_temperature_k, context.run_dir)
            self._surface_fields(context, vehicle, model, history)

    def _surface_fields(self, context: StudyContext, vehicle: str, model: VehicleThermal,
                        history: thermal.ThermalHistory) -> None:
        times = self.params.field_times_s
        nodes = ([int(np.argmax(history.stagnation.q_total_w_m2))] if times is None else
                 sorted({int(np.argmin(np.abs(history.time_s - t))) for t in times}))
        directory = context.run_dir / "surface" / vehicle
        directory.mkdir(parents=True, exist_ok=True)
        for node in nodes:
            t = float(history.time_s[node])
            state = (float(history.density_kg_m3[node]), float(history.speed_m_s[node]),
                     float(history.angle_of_attack_rad[node]))
            field = model.surface(*state)
            stem = field_file_stem(t)
            with atomic_path(directory / f"{stem}.vtk") as temporary:
                write_vtk(temporary, model.mesh, {
                    "wall_temp_k": field.wall_temperature_k,
                    "q_total_w_cm2": field.q_total_w_m2 / W_PER_CM2,
                    "incidence_deg": np.degrees(field.incidence_rad),
                    "method": field.method.astype(float)},
                    title=f"aga-studio {vehicle} wall temperature at t = {t:.1f} s (method: "
                          f"{', '.join(f'{i}={m}' for i, m in enumerate(thermal.METHODS))})")
            surface_views(model.mesh, field, model.max_temperature_k,
                          f"{vehicle}: wall temperature at t = {t:.1f} s (node {node}, "
                          f"alpha {math.degrees(state[2]):.1f} deg)", directory / f"{stem}.png")
