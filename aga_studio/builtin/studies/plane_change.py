"""Study `plane_change` (Mars preset `mars_plane_change`): the 3-D aerogravity assist with bank
control, trading heliocentric speed for a heliocentric plane change (issue 26; the paper's ref.
[10]).

For each vehicle (as the `refinement` study takes them: Table 2's, a design block, a pareto run's
selection or a point-mass vehicle), the planar refinement is solved first (the paper's pass,
aga_studio.trajectory.aga); its solution, lifted into 3-D, starts the 3-D pass at delta_i = 0
(aga_studio.trajectory.plane_change), which must reproduce it. The largest delta_i of the pass
(maximize delta_i, V_s+ >= study.v_s_plus_required_m_s) is solved next from there, and then each
required delta_i of the sweep in ascending order, each from the previous point's solution
(continuation); a required delta_i above the largest is a row saying so, not a solve. The pure
gravity assist's own plane change (its turn 2 asin(1/e) at a periapsis at or above the
interface, in a plane at any clock angle about V_inf-) is tabulated beside it. Every 3-D
solution is re-integrated segment by segment (aga_studio.trajectory.verify) and its heating
evaluated with the heating plugin on the dense grid of the re-integration.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field, field_validator

from aga_studio.builtin.figures import pyplot, save_figure
from aga_studio.builtin.studies.refinement import (
    RefinementParams,
    RefinementStudy,
    _Flight,
    _iteration_bar,
    _Start,
)
from aga_studio.builtin.trajectory import checked_solution
from aga_studio.contracts import Planet, Plugin, StudyContext, TrajectoryOptimizer
from aga_studio.physics.heating import W_PER_CM2
from aga_studio.trajectory.aga import AgaScenario, aga_problem
from aga_studio.trajectory.ocp import TrajectorySolution
from aga_studio.trajectory.plane_change import (
    PlaneChangeFunctions,
    PlaneChangeLimits,
    as_guess,
    gravity_assist_trade,
    lifted_guess,
    outcome,
    plane_change_problem,
)

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

#: periapsis radii of the pure gravity assist, interface radii (at or above the interface: no
#: atmosphere), and its clock angles about V_inf-
FLYBY_RADII = np.linspace(1.0, 6.0, 101)
FLYBY_CLOCK_DEG = np.linspace(0.0, 180.0, 1801)
#: a required delta_i above the largest one by more than this is beyond the pass (rad; the
#: solver's tolerance on the scaled boundary constraint is ~1e-8 x 0.1 rad)
BEYOND_TOLERANCE_RAD = 1e-6


class PlaneChangeParams(RefinementParams):
    inclination_changes_deg: list[float] = Field(
        default_factory=lambda: [2.0, 4.0, 6.0], description="the required heliocentric "
        "inclination changes of the sweep, deg (delta_i = 0 is always solved first)")
    max_load_g: float | None = Field(None, gt=0, description="limit of the aerodynamic load "
                                     "sqrt(L^2 + D^2) / (m g0), g0 = 9.80665 m/s^2; null: none")
    max_bank_rate_deg_s: float = Field(10.0, gt=0, description="bank-rate limit, deg/s")
    v_s_plus_required_m_s: float | None = Field(
        None, gt=0, description="the V_s+ the largest-delta_i solve must keep, m/s; null: any "
        "(only V_inf+ > 0)")

    @field_validator("inclination_changes_deg")
    @classmethod
    def _sweep(cls, values: list[float]) -> list[float]:
        if not values or any(not 0.0 <= v < 90.0 for v in values):
            raise ValueError(f"found {values}; expected a non-empty list of values in [0, 90) "
                             "deg")
        return sorted(values)


class PlaneChangeStudy(RefinementStudy):
    Params = PlaneChangeParams  # type: ignore[assignment]
    params: PlaneChangeParams
    summary = ("3-D AGA with bank control: the V_s+ - delta_i trade of a heliocentric plane "
               "change (issue 26, the paper's ref. [10])")
    tables = ("plane_change", "trajectory")

    def check(self, models: Mapping[str, Plugin], planet: Planet,
              design: Mapping[str, Any] | None) -> None:
        if self.params.node_doubling_check:
            raise ValueError("study.node_doubling_check: not available in plane_change (set "
                             "false); the 3-D passes are checked by re-integration")
        super().check(models, planet, design)

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        scenario, starts, flight = self._scenario_and_starts(context)
        optimizer = context.load_model(TrajectoryOptimizer)
        name = context.model_name("trajectory")
        rows, trajectories = [], []
        for start in starts:
            vehicle_rows, vehicle_trajectories = self._sweep(context, optimizer, name, scenario,
                                                             start, flight)
            rows += vehicle_rows
            trajectories += vehicle_trajectories
            rows += self._gravity_assist_rows(start.name, scenario)
        table = pd.DataFrame(rows)
        context.write_table("plane_change", table)
        trajectory = (pd.concat(trajectories, ignore_index=True) if trajectories
                      else pd.DataFrame({"vehicle": pd.Series(dtype=str)}))
        context.write_table("trajectory", trajectory)
        if trajectories:
            figures(table, trajectory, scenario, context.run_dir)

    def _sweep(self, context: StudyContext, optimizer: TrajectoryOptimizer, plugin_name: str,
               scenario: AgaScenario, start: _Start, flight: _Flight
               ) -> tuple[list[dict], list[pd.DataFrame]]:
        p = self.params
        base = {"vehicle": start.name, "trajectory_plugin": plugin_name,
                "q_limit_w_cm2": math.nan if start.limit is None else start.limit / W_PER_CM2,
                "max_load_g": math.nan if p.max_load_g is None else p.max_load_g}
        sweep = [0.0, *(d for d in p.inclination_changes_deg if d > 0.0)]

        def unsolved(reason: str) -> list[dict]:
            return [{**base, "pass": "aga_3d", "objective": "v_s_plus",
                     "delta_i_required_deg": d, "converged": False, "feasible": False,
                     "message": reason} for d in sweep]

        if start.failure is not None:
            return unsolved(start.failure), []
        assert start.models is not None and start.guess is not None and start.summary
        nose = start.summary["body_nose_radius_m"]
        try:
            planar_problem, _ = aga_problem(scenario, start.models, start.limit,
                                            p.min_altitude_m)
        except ValueError as error:
            return unsolved(str(error)), []
        with _iteration_bar(context.run_options.progress,
                            f"planar refinement of {start.name}") as progress:
            planar = checked_solution(plugin_name, planar_problem,
                                      optimizer.solve(planar_problem, start.guess, progress))
        planar_row = {**base, "pass": "planar_refinement", "objective": "v_s_plus",
                      "delta_i_required_deg": 0.0, **self._solver_columns(planar)}
        if not planar.converged:
            return [planar_row, *unsolved("the planar refinement did not converge: "
                                          f"{planar.message}")], []
        planar_outcome = self._outcome(scenario, planar)
        planar_row.update(v_s_plus_m_s=planar_outcome["v_s_plus_m_s"],
                          v_inf_plus_m_s=planar_outcome["v_inf_plus_m_s"],
                          bending_in_plane_deg=planar_outcome["bending_deg"],
                          delta_i_deg=0.0, feasible=True,
                          final_time_s=planar.final_time_s)
        functions = PlaneChangeFunctions(scenario, start.models)
        limits = PlaneChangeLimits(start.limit, p.max_load_g,
                                   math.radians(p.max_bank_rate_deg_s), p.min_altitude_m)
        rows, trajectories = [planar_row], []

        def solve(objective: str, required: float, guess, label: str):
            problem = plane_change_problem(scenario, functions, limits, objective, required)
            with _iteration_bar(context.run_options.progress,
                                f"{start.name}: {label}") as progress:
                solution = checked_solution(plugin_name, problem,
                                            optimizer.solve(problem, guess, progress))
            return problem, solution

        def record(pass_: str, objective: str, required_deg: float, problem,
                   solution: TrajectorySolution) -> dict:
            row = {**base, "pass": pass_, "objective": objective,
                   "delta_i_required_deg": required_deg, **self._solver_columns(solution)}
            if not solution.converged:
                row.update(feasible=False)
                return row
            row.update(outcome(functions, solution), feasible=True,
                       **self._checks(problem, solution, flight, nose))
            trajectories.append(self._trajectory_3d(start.name, pass_, required_deg,
                                                    functions, solution, flight, nose))
            return row

        problem, level = solve("v_s_plus", 0.0, lifted_guess(planar), "3-D pass at delta_i = 0")
        rows.append(record("aga_3d", "v_s_plus", 0.0, problem, level))
        if not level.converged:
            return [*rows, *unsolved("the 3-D pass at delta_i = 0 did not converge")[1:]], \
                trajectories
        need = 0.0 if p.v_s_plus_required_m_s is None else p.v_s_plus_required_m_s
        problem, widest = solve("inclination", need, as_guess(level), "largest delta_i")
        widest_row = record("max_inclination", "inclination", math.nan, problem, widest)
        widest_row["v_s_plus_required_m_s"] = need
        largest = math.radians(widest_row["delta_i_deg"]) if widest.converged else math.inf
        previous = level
        for required_deg in sweep[1:]:
            required = math.radians(required_deg)
            if required > largest + BEYOND_TOLERANCE_RAD:
                rows.append({**base, "pass": "aga_3d", "objective": "v_s_plus",
                             "delta_i_required_deg": required_deg, "converged": False,
                             "feasible": False, "message": (
                                 f"beyond the pass: its largest delta_i is "
                                 f"{math.degrees(largest):.4f} deg (the max-delta_i solve"
                                 + ("" if p.v_s_plus_required_m_s is None else
                                    f" at V_s+ >= {need:g} m/s") + ")")})
                continue
            problem, solution = solve("v_s_plus", required, as_guess(previous),
                                      f"delta_i >= {required_deg:g} deg")
            rows.append(record("aga_3d", "v_s_plus", required_deg, problem, solution))
            if solution.converged:
                previous = solution
        rows.append(widest_row)
        return rows, trajectories

    @staticmethod
    def _solver_columns(solution: TrajectorySolution) -> dict:
        return {"solver": solution.solver, "converged": solution.converged,
                "message": solution.message, "iterations": solution.iterations,
                "wall_time_s": solution.wall_time_s, "nodes": solution.time_s.size,
                "max_defect": solution.max_defect}

    @staticmethod
    def _checks(problem, solution: TrajectorySolution, flight: _Flight, nose_radius_m: float
                ) -> dict:
        """The re-integration (segment errors, path excess on the dense grid), and the peaks of
        the heating plugin (dense grid) and of the load."""
        from aga_studio.trajectory.verify import verify

        check = verify(problem, solution)
        dense = check.dense_states
        rho = flight.atmosphere.state(dense[:, 0]).density_kg_m3
        q = np.asarray(flight.heating.stagnation(rho, dense[:, 3], nose_radius_m,
                                                 flight.material).q_total_w_m2)
        bank = np.degrees(solution.states[:, 6])
        return {"max_segment_error": check.max_segment_error,
                "max_path_excess": check.max_path_excess,
                "q_peak_w_cm2": float(np.max(q)) / W_PER_CM2,
                "load_peak_g": float(np.max(check.dense_path[:, 2])),
                "min_altitude_m": float(np.min(dense[:, 0])),
                "bank_min_deg": float(np.min(bank)), "bank_max_deg": float(np.max(bank)),
                "final_time_s": solution.final_time_s}

    @staticmethod
    def _trajectory_3d(vehicle: str, pass_: str, required_deg: float,
                       functions: PlaneChangeFunctions, solution: TrajectorySolution,
                       flight: _Flight, nose_radius_m: float) -> pd.DataFrame:
        import pandas as pd

        x, u = solution.states, solution.controls
        n = solution.time_s.size
        path = np.asarray(functions.path.map(n)(x.T, u.T)).T
        rho = flight.atmosphere.state(x[:, 0]).density_kg_m3
        heat = flight.heating.stagnation(rho, x[:, 3], nose_radius_m, flight.material)
        return pd.DataFrame({
            "vehicle": vehicle, "pass": pass_, "delta_i_required_deg": required_deg,
            "node": np.arange(n), "time_s": solution.time_s, "altitude_m": x[:, 0],
            "lon_deg": np.degrees(x[:, 1]), "lat_deg": np.degrees(x[:, 2]),
            "speed_m_s": x[:, 3], "gamma_deg": np.degrees(x[:, 4]),
            "psi_deg": np.degrees(x[:, 5]), "bank_deg": np.degrees(x[:, 6]),
            "lambda": u[:, 0], "bank_rate_deg_s": np.degrees(u[:, 1]),
            "density_kg_m3": rho, "q_total_w_cm2": np.asarray(heat.q_total_w_m2) / W_PER_CM2,
            "load_g": path[:, 2]})

    def _gravity_assist_rows(self, vehicle: str, scenario: AgaScenario) -> list[dict]:
        """The pure gravity assist at each required delta_i (its best V_s+ over periapsis and
        clock angle), and its largest delta_i."""
        sweep = [0.0, *(d for d in self.params.inclination_changes_deg if d > 0.0)]
        best, largest = gravity_assist_trade(scenario, np.radians(sweep),
                                             FLYBY_RADII * scenario.interface_radius_m,
                                             np.radians(FLYBY_CLOCK_DEG))
        rows = [{"vehicle": vehicle, "pass": "gravity_assist", "objective": "v_s_plus",
                 "delta_i_required_deg": d, "v_s_plus_m_s": v, "converged": True,
                 "feasible": bool(np.isfinite(v)),
                 "message": "" if np.isfinite(v) else
                 f"beyond the pure gravity assist: its largest delta_i is "
                 f"{math.degrees(largest):.4f} deg"} for d, v in zip(sweep, best, strict=True)]
        rows.append({"vehicle": vehicle, "pass": "gravity_assist_max_inclination",
                     "objective": "inclination", "delta_i_required_deg": math.nan,
                     "delta_i_deg": math.degrees(largest), "converged": True, "feasible": True,
                     "message": ""})
        return rows


def figures(table: pd.DataFrame, trajectory: pd.DataFrame, scenario: AgaScenario,
            run_dir: Path) -> None:
    """The trade curve, the bank and lambda histories, the 3-D pass with the planet to scale."""
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for vehicle, rows in table.groupby("vehicle", sort=False):
        aga = rows[(rows["pass"].isin(["aga_3d", "max_inclination"])) & rows.converged]
        aga = aga.sort_values("delta_i_deg")
        line, = ax.plot(aga.delta_i_deg, aga.v_s_plus_m_s / 1e3, "o-", label=f"{vehicle} AGA")
        flyby = rows[(rows["pass"] == "gravity_assist") & rows.feasible.astype(bool)]
        ax.plot(flyby.delta_i_required_deg, flyby.v_s_plus_m_s / 1e3, "s--",
                color=line.get_color(), alpha=0.6, label=f"{vehicle} pure gravity assist")
    ax.set(xlabel=r"heliocentric inclination change $\Delta i$, deg",
           ylabel=r"$V_s^+$, km/s", title="speed against plane change")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, run_dir / "plane_change_trade.png")

    fig, (ax_bank, ax_lambda) = plt.subplots(2, 1, figsize=(7.0, 6.5), sharex=True)
    for (vehicle, pass_, required), rows in trajectory.groupby(
            ["vehicle", "pass", "delta_i_required_deg"], sort=False, dropna=False):
        label = (f"{vehicle} max delta_i" if pass_ == "max_inclination"
                 else f"{vehicle} delta_i >= {required:g} deg")
        ax_bank.plot(rows.time_s, rows.bank_deg, label=label)
        ax_lambda.plot(rows.time_s, rows["lambda"], label=label)
    ax_bank.set(ylabel="bank, deg")
    ax_lambda.set(xlabel="time, s", ylabel=r"$\lambda = C_L / C_{L,(L/D)max}$")
    for axis in (ax_bank, ax_lambda):
        axis.grid(alpha=0.3)
    ax_bank.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, run_dir / "plane_change_controls.png")

    fig = plt.figure(figsize=(7.0, 6.5))
    ax3 = fig.add_subplot(projection="3d")
    radius_km = scenario.planet_radius_m / 1e3
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 60), np.linspace(0, np.pi, 30))
    ax3.plot_surface(radius_km * np.cos(u) * np.sin(v), radius_km * np.sin(u) * np.sin(v),
                     radius_km * np.cos(v), color="#c1440e", alpha=0.35, linewidth=0)
    for (vehicle, pass_, required), rows in trajectory.groupby(
            ["vehicle", "pass", "delta_i_required_deg"], sort=False, dropna=False):
        r = radius_km + rows.altitude_m / 1e3
        lat, lon = np.radians(rows.lat_deg), np.radians(rows.lon_deg)
        label = (f"{vehicle} max delta_i" if pass_ == "max_inclination"
                 else f"{vehicle} delta_i >= {required:g} deg")
        ax3.plot(r * np.cos(lat) * np.cos(lon), r * np.cos(lat) * np.sin(lon), r * np.sin(lat),
                 label=label)
    ax3.set(xlabel="x, km", ylabel="y, km", zlabel="z, km",
            title="3-D pass (planet to scale; z: north of the incoming plane)")
    ax3.set_box_aspect((1, 1, 1))
    extent = 1.1 * radius_km
    ax3.set(xlim=(-extent, extent), ylim=(-extent, extent), zlim=(-extent, extent))
    ax3.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, run_dir / "plane_change_pass.png")
