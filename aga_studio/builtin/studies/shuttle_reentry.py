"""Study `shuttle_reentry`: Betts' Space Shuttle maximum-crossrange reentry, the validation of
the trajectory optimizers on a published optimum (aga_studio.trajectory.shuttle).

Each heating limit of `heating_limits_btu_ft2_s` (null: none) is one case. The models are
plugins: the density from the configured atmosphere (Betts' exponential by default, in SI), in
its closed form if it gives one (AtmosphereModel.density_expression), else through a smooth
table, C_L(alpha) and C_D(alpha) from the point_mass_aerodynamics plugin
(shuttle_polynomial: Betts' polynomials), the heating q(rho, V, alpha) from the
point_mass_heating plugin (betts_heating); the vehicle's mass, reference area and boundary
conditions are the study's parameters, Betts' values in SI by default.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated

import numpy as np
from pydantic import Field
from tqdm import tqdm

from aga_studio.builtin.figures import pyplot, save_figure
from aga_studio.builtin.plugin_output import (
    PluginOutputError,
    check_point_mass_aerodynamics,
    check_point_mass_heating,
)
from aga_studio.builtin.trajectory import (
    checked_solution,
    density_model,
    labelled_history,
    write_iteration_history,
)
from aga_studio.contracts import (
    PluginParams,
    PointMassAerodynamics,
    PointMassHeating,
    Study,
    StudyContext,
    TrajectoryOptimizer,
)
from aga_studio.errors import RunFailed
from aga_studio.trajectory.shuttle import (
    BTU_FT2_S,
    AerodynamicsFunction,
    HeatingFunction,
    ShuttleData,
    shuttle_functions,
    shuttle_problem,
    straight_line_guess,
)

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

_BETTS = ShuttleData()


class ShuttleReentryParams(PluginParams):
    heating_limits_btu_ft2_s: list[Annotated[float, Field(gt=0)] | None] = Field(
        default_factory=lambda: [None, 70.0], min_length=1,
        description="one case per limit on the heating rate, BTU/ft^2/s; null: no limit")
    mass_kg: float = Field(_BETTS.mass_kg, gt=0)
    reference_area_m2: float = Field(_BETTS.reference_area_m2, gt=0, description="the area of "
                                     "the point_mass_aerodynamics plugin's coefficients")
    initial_altitude_m: float = Field(_BETTS.initial_altitude_m, gt=0)
    initial_speed_m_s: float = Field(_BETTS.initial_speed_m_s, gt=0)
    initial_gamma_deg: float = Field(math.degrees(_BETTS.initial_gamma_rad), gt=-90, lt=90)
    final_altitude_m: float = Field(_BETTS.final_altitude_m, gt=0)
    final_speed_m_s: float = Field(_BETTS.final_speed_m_s, gt=0)
    final_gamma_deg: float = Field(math.degrees(_BETTS.final_gamma_rad), gt=-90, lt=90)
    guess_final_time_s: float = Field(2000.0, gt=0, description="straight-line guess duration")


def case_name(limit: float | None) -> str:
    return "no heating limit" if limit is None else f"q <= {limit:g}"


class ShuttleReentryStudy(Study):
    Params = ShuttleReentryParams
    params: ShuttleReentryParams
    summary = "Betts' shuttle maximum-crossrange reentry (validation of trajectory optimizers)"
    tables = ("solution", "trajectory")
    needs = (TrajectoryOptimizer, PointMassAerodynamics, PointMassHeating)

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        from aga_studio.trajectory.verify import verify

        p = self.params
        planet = context.planet
        data = ShuttleData(
            mu_m3_s2=planet.mu_m3_s2, planet_radius_m=planet.radius_m, mass_kg=p.mass_kg,
            reference_area_m2=p.reference_area_m2, initial_altitude_m=p.initial_altitude_m,
            initial_speed_m_s=p.initial_speed_m_s,
            initial_gamma_rad=math.radians(p.initial_gamma_deg),
            final_altitude_m=p.final_altitude_m, final_speed_m_s=p.final_speed_m_s,
            final_gamma_rad=math.radians(p.final_gamma_deg))
        altitudes = np.arange(0.0, p.initial_altitude_m + 20000.0, 250.0)
        try:
            density = density_model(f"atmosphere plugin {context.model_name('atmosphere')!r}",
                                    context.atmosphere, altitudes)
        except PluginOutputError as error:
            raise RunFailed(str(error)) from None
        aerodynamics, heating = _vehicle_models(context, data, altitudes,
                                                context.atmosphere.state(altitudes).density_kg_m3)
        optimizer = context.load_model(TrajectoryOptimizer)
        name = context.model_name("trajectory")
        outputs = shuttle_functions(data, density, aerodynamics, heating)["outputs"]
        guess = straight_line_guess(data, p.guess_final_time_s)
        rows, trajectories, histories = [], [], []
        for limit in p.heating_limits_btu_ft2_s:
            case = case_name(limit)
            problem = shuttle_problem(data, limit, density, aerodynamics, heating)
            bar = tqdm(desc=f"shuttle, {case}", unit="iteration",
                       disable=not context.run_options.progress)

            def progress(iteration, objective, violation, bar=bar):
                bar.update(1)
                bar.set_postfix_str(f"crossrange {math.degrees(-objective):.4f} deg")

            solution = checked_solution(name, problem, optimizer.solve(problem, guess, progress))
            bar.close()
            histories.append(labelled_history(optimizer, "case", case))
            check = verify(problem, solution)
            values = np.asarray(outputs.map(solution.time_s.size)(solution.states.T,
                                                                  solution.controls.T)).T
            x, u = solution.states, solution.controls
            rows.append({
                "case": case, "heating_limit_btu_ft2_s": math.nan if limit is None else limit,
                "crossrange_deg": math.degrees(x[-1, 2]), "final_time_s": solution.final_time_s,
                "final_longitude_deg": math.degrees(x[-1, 1]),
                "peak_heating_btu_ft2_s": float(np.max(check.dense_path)) / BTU_FT2_S
                if check.dense_path.size else float(np.max(values[:, 3])) / BTU_FT2_S,
                "converged": solution.converged, "message": solution.message,
                "trajectory_plugin": name, "solver": solution.solver,
                "iterations": solution.iterations, "wall_time_s": solution.wall_time_s,
                "nodes": solution.time_s.size, "max_defect": solution.max_defect,
                "max_segment_error": check.max_segment_error,
                "max_path_excess": check.max_path_excess})
            trajectories.append(pd.DataFrame({
                "case": case, "time_s": solution.time_s,
                "altitude_m": x[:, 0] - data.planet_radius_m,
                "longitude_deg": np.degrees(x[:, 1]), "latitude_deg": np.degrees(x[:, 2]),
                "speed_m_s": x[:, 3], "gamma_deg": np.degrees(x[:, 4]),
                "heading_deg": np.degrees(x[:, 5]), "alpha_deg": np.degrees(u[:, 0]),
                "bank_deg": np.degrees(u[:, 1]), "density_kg_m3": values[:, 0],
                "cl": values[:, 1], "cd": values[:, 2],
                "heating_btu_ft2_s": values[:, 3] / BTU_FT2_S}))
        context.write_table("solution", pd.DataFrame(rows))
        trajectory = pd.concat(trajectories, ignore_index=True)
        context.write_table("trajectory", trajectory)
        _figure(trajectory, context)
        write_iteration_history(context, name, histories, "case")


def _vehicle_models(context: StudyContext, data: ShuttleData, altitudes_m: np.ndarray,
                    density_kg_m3: np.ndarray) -> tuple[AerodynamicsFunction, HeatingFunction]:
    """The point-mass aerodynamics and heating plugins' functions, checked on receipt over the
    problem's bounds: the angle of attack across its bounds, the densities of the altitudes the
    pass may reach, speeds up to twice the entry speed."""
    bounds = shuttle_problem(data)
    alpha = np.linspace(bounds.control_lower[0], bounds.control_upper[0], 181)
    aero = context.load_model(PointMassAerodynamics)
    heat = context.load_model(PointMassHeating)
    reached = (altitudes_m >= data.final_altitude_m - 1000.0) & \
        (altitudes_m <= data.initial_altitude_m + 1000.0)
    rho, speed, angle = (a.ravel() for a in np.meshgrid(
        density_kg_m3[reached][::8], np.linspace(0.1, 2.0, 8) * data.initial_speed_m_s,
        alpha[::10], indexing="ij"))
    try:
        check_point_mass_aerodynamics(
            f"point_mass_aerodynamics plugin {context.model_name('point_mass_aerodynamics')!r}",
            aero, alpha)
        check_point_mass_heating(
            f"point_mass_heating plugin {context.model_name('point_mass_heating')!r}", heat,
            rho, speed, angle)
    except PluginOutputError as error:
        raise RunFailed(str(error)) from None
    return aero.coefficients, heat.heat_flux_w_m2


def _figure(trajectory: pd.DataFrame, context: StudyContext) -> None:
    plt = pyplot()

    panels = (("altitude_m", 1e-3, "altitude, km"), ("speed_m_s", 1e-3, "speed, km/s"),
              ("latitude_deg", 1.0, "crossrange (latitude), deg"),
              ("alpha_deg", 1.0, "angle of attack, deg"), ("bank_deg", 1.0, "bank, deg"),
              ("heating_btu_ft2_s", 1.0, "heating, BTU/ft²/s"))
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5))
    for ax, (column, factor, label) in zip(axes.ravel(), panels, strict=True):
        for case, rows in trajectory.groupby("case", sort=False):
            ax.plot(rows.time_s, rows[column] * factor, label=case)
        ax.set(xlabel="time, s", ylabel=label)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Space Shuttle maximum-crossrange reentry (Betts, section 6.1)")
    fig.tight_layout()
    save_figure(fig, context.run_dir / "shuttle_reentry.png")
