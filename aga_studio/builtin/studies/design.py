"""Study `design` (Mars preset `mars_design`): the coupled evaluation of one design, or of a
CSV of designs.

The design is a point of the design problem (aga_studio.builtin.problem): the geometry's design
variables (those not given keep the geometry block's values) and the altitude. Every design is a
row of `designs`; one design that is infeasible still writes its row, then the run fails with its
reason (exit 1).

A point-mass vehicle (+point_mass_aerodynamics=OPTION with study.mass_per_area_kg_m2,
study.cl_max and study.nose_radius_m, as the refinement takes one) is flown instead of a
waverider: its design is its glide altitude alone (+design.altitude_m=VALUE), its polar the
plugin's C_D(C_L) from 0 to cl_max (aga_studio.builtin.refinement.point_mass_polar), its
stagnation heating the heating plugin's at its nose radius; no mesh, no gas tables.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field
from tqdm import tqdm

from aga_studio.builtin.evaluation import (
    EvaluationParams,
    build_evaluator,
    check_body_nose_radius,
)
from aga_studio.builtin.figures import pyplot, save_figure
from aga_studio.builtin.plugin_output import (
    PluginOutputError,
    call_plugin,
    check_atmosphere,
    check_glide,
    check_heating,
)
from aga_studio.builtin.problem import DesignOutOfDomain, DesignProblem, check_altitudes
from aga_studio.builtin.refinement import PointMassVehicle, point_mass_polar
from aga_studio.builtin.studies.refinement import POINT_MASS_NEEDS, WAVERIDER_HAS
from aga_studio.contracts import (
    AerodynamicsModel,
    AtmosphereModel,
    DynamicsModel,
    GasModel,
    GeometryModel,
    HeatingModel,
    Planet,
    Plugin,
    PointMassAerodynamics,
    Study,
    StudyContext,
)
from aga_studio.errors import RunFailed, UserInputError
from aga_studio.physics.aerodynamics import MonotoneCubic
from aga_studio.physics.heating import W_PER_CM2
from aga_studio.store import check_csv_header, read_user_text

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd


def read_designs_csv(path: Path, problem: DesignProblem) -> list[dict[str, float]]:
    """Designs from a CSV with a column per design variable; errors name the file and line."""
    designs = []
    text = read_user_text(path, "designs file")
    lines = text.splitlines(keepends=True)
    comments = next((k for k, line in enumerate(lines) if not line.startswith("#")), len(lines))
    with io.StringIO(text, newline="") as handle:
        reader = csv.DictReader(line for line in handle if not line.startswith("#"))
        check_csv_header(path, comments + 1, reader.fieldnames or [], problem.variables,
                         problem.variables)
        for number, row in enumerate(reader, start=comments + 2):
            design = {}
            for column in problem.variables:
                try:
                    design[column] = float(row[column])
                except (TypeError, ValueError):
                    raise UserInputError(f"{path}:{number}: {column} is {row[column]!r}, "
                                         "expected a number") from None
            designs.append(design)
    if not designs:
        raise UserInputError(f"{path}: no designs")
    return designs


class DesignParams(EvaluationParams):
    designs_csv: str | None = Field(None, description="CSV with one design per row (a column "
                                    "per design variable); else the design block")
    # a point-mass vehicle (+point_mass_aerodynamics=OPTION): the refinement's three numbers
    mass_per_area_kg_m2: float | None = Field(None, gt=0, description="m/S of a point-mass "
                                              "vehicle (+point_mass_aerodynamics=...)")
    cl_max: float | None = Field(None, gt=0, description="|C_L| bound of a point-mass vehicle")
    nose_radius_m: float | None = Field(None, gt=0, description="nose radius of a point-mass "
                                        "vehicle's stagnation heating (the heating model's)")


class DesignStudy(Study):
    Params = DesignParams
    params: DesignParams
    summary = "coupled evaluation of designs: V_s+, bending, (L/D)max, stagnation heating, mass"
    tables = ("designs", "glide_history")
    takes_design = True
    needs = (GeometryModel, GasModel, AerodynamicsModel, HeatingModel, DynamicsModel)
    #: a configured point_mass_aerodynamics plugin is the vehicle (geometry, gas and
    #: aerodynamics then stay unused)
    optional_needs = (PointMassAerodynamics,)

    def check(self, models: Mapping[str, Plugin], planet: Planet,
              design: Mapping[str, Any] | None) -> None:
        if "point_mass_aerodynamics" in models:
            self._check_point_mass(models, planet, design)
            return
        for key, instead in WAVERIDER_HAS.items():
            if getattr(self.params, key) is not None:
                raise ValueError(f"study.{key}: only for a point-mass vehicle "
                                 f"(+point_mass_aerodynamics=OPTION); {instead}")
        geometry, atmosphere = models.get("geometry"), models.get("atmosphere")
        if not isinstance(geometry, GeometryModel) or not isinstance(atmosphere,
                                                                     AtmosphereModel):
            raise ValueError("geometry: the design study needs a geometry and an atmosphere model")
        problem = DesignProblem.of(geometry)
        check_body_nose_radius(problem)
        if self.params.designs_csv is not None:  # bad files are found before the run starts
            read_designs_csv(Path(self.params.designs_csv).expanduser(), problem)
            return
        if not design:
            raise ValueError("design: give a design (+design.altitude_m=VALUE and any of the "
                             f"geometry's design variables {', '.join(problem.variables)} as "
                             "+design.NAME=VALUE) or study.designs_csv=FILE")
        point = problem.complete(design)
        try:
            problem.shape_model(point)
        except DesignOutOfDomain as error:
            raise ValueError(f"design.{error}") from None
        check_altitudes(atmosphere, planet, point["altitude_m"], point["altitude_m"],
                        "design.altitude_m")

    def _check_point_mass(self, models: Mapping[str, Plugin], planet: Planet,
                          design: Mapping[str, Any] | None) -> None:
        p = self.params
        if p.designs_csv is not None:
            raise ValueError("study.designs_csv: the vehicle is the point_mass_aerodynamics "
                             "plugin's; set study.designs_csv=null and give +design.altitude_m")
        for key, meaning in POINT_MASS_NEEDS.items():
            if getattr(p, key) is None:
                raise ValueError(f"study.{key}: a point-mass vehicle needs {meaning}")
        others = sorted(set(design or {}) - {"altitude_m"})
        if others or not design:
            raise ValueError("design: a point-mass vehicle's design is its glide altitude alone "
                             f"(+design.altitude_m=VALUE); found {', '.join(others) or 'none'}")
        atmosphere = models.get("atmosphere")
        assert isinstance(atmosphere, AtmosphereModel)  # the study needs one (needs_atmosphere)
        altitude = float(design["altitude_m"])
        check_altitudes(atmosphere, planet, altitude, altitude, "design.altitude_m")
        aerodynamics = models["point_mass_aerodynamics"]
        assert isinstance(aerodynamics, PointMassAerodynamics)  # the kind's contract
        # ValueError: study.cl_max
        point_mass_polar(PointMassVehicle.of_params(aerodynamics, self.params))

    def _point_mass_row(self, context: StudyContext) -> tuple[dict[str, Any], Any]:
        """The point-mass vehicle's equilibrium glide at design.altitude_m (reference area
        1 m^2, mass m/S, as the refinement flies it), with its stagnation heating at entry."""
        p = self.params
        kind = "point_mass_aerodynamics"
        vehicle = PointMassVehicle.of_params(
            context.load_model(PointMassAerodynamics), self.params)
        try:
            cl, cd = point_mass_polar(vehicle, f"{kind} plugin {context.model_name(kind)!r}")
        except PluginOutputError as error:
            raise RunFailed(str(error)) from None
        planet = context.planet
        altitude = float(context.config["design"]["altitude_m"])
        label = f"atmosphere plugin {context.model_name('atmosphere')!r}"
        state = check_atmosphere(label, call_plugin(
            label, context.atmosphere.state, np.array([altitude])), altitude)
        rho = float(state.density_kg_m3[0])
        speed = math.sqrt(p.v_inf_minus_m_s**2 + 2.0 * planet.mu_m3_s2
                          / (planet.radius_m + altitude))
        heating = context.load_model(HeatingModel)
        label = f"heating plugin {context.model_name('heating')!r}"

        def stagnation(density: Any, speed_m_s: Any) -> Any:
            shape = np.broadcast_shapes(np.shape(density), np.shape(speed_m_s))
            return check_heating(label, call_plugin(label, heating.stagnation, density,
                                                    speed_m_s, vehicle.nose_radius_m,
                                                    context.material), shape)

        entry = stagnation(rho, speed)
        lifting = cl > 0.0
        row: dict[str, Any] = {
            "altitude_m": altitude, "mass_per_area_kg_m2": vehicle.mass_per_area_kg_m2,
            "cl_max": vehicle.cl_max, "nose_radius_m": vehicle.nose_radius_m,
            "mass_kg": vehicle.mass_per_area_kg_m2, "reference_area_m2": 1.0,
            "l_over_d_max": float(np.max(cl[lifting] / cd[lifting])),
            "q_stag_w_cm2": float(entry.q_total_w_m2) / W_PER_CM2,
            "q_conv_w_cm2": float(entry.q_conv_w_m2) / W_PER_CM2,
            "q_rad_w_cm2": float(entry.q_rad_w_m2) / W_PER_CM2,
            "wall_temp_k": float(entry.wall_temperature_k)}
        label = f"dynamics plugin {context.model_name('dynamics')!r}"
        glide = check_glide(label, call_plugin(
            label, context.load_model(DynamicsModel).fly, drag_polar=MonotoneCubic(cl, cd),
            cl_max=vehicle.cl_max, mass_kg=vehicle.mass_per_area_kg_m2, reference_area_m2=1.0,
            altitude_m=altitude, density_kg_m3=rho, mu_m3_s2=planet.mu_m3_s2,
            planet_radius_m=planet.radius_m, v_inf_minus_m_s=p.v_inf_minus_m_s,
            planet_speed_m_s=p.heliocentric_speed_m_s,
            approach_angle_rad=math.radians(p.approach_angle_deg),
            heating=lambda density, speed_m_s: stagnation(density, speed_m_s).q_total_w_m2))
        row["cl_required_max"] = glide.cl_required_max
        if not glide.feasible:
            row.update(feasible=False, infeasible_reason=glide.infeasible_reason or "unflyable",
                       violation=glide.violation)
            return row, None
        row.update(v_s_plus_m_s=glide.v_s_plus_m_s, bending_deg=glide.bending_deg,
                   atmospheric_bending_deg=glide.atmospheric_bending_deg,
                   v_inf_plus_m_s=glide.v_inf_plus_m_s,
                   time_in_atmosphere_s=glide.time_in_atmosphere_s, feasible=True,
                   infeasible_reason="", violation=0.0)
        return row, glide.history

    def run(self, context: StudyContext) -> None:
        p = self.params
        if context.config.get("point_mass_aerodynamics") is not None:
            evaluated = [self._point_mass_row(context)]
            self._write(context, evaluated)
            return
        geometry = context.load_model(GeometryModel)
        problem = DesignProblem.of(geometry)
        if p.designs_csv is not None:
            designs = read_designs_csv(Path(p.designs_csv).expanduser(), problem)
        else:
            designs = [problem.complete(context.config.get("design") or {})]
        progress = tqdm(total=len(designs), desc="designs", unit="design",
                        disable=not context.run_options.progress)
        # on the executor: a design that hangs or whose worker dies is a row that says so
        with build_evaluator(context, p, [d["altitude_m"] for d in designs]) as evaluator:
            evaluated = evaluator.evaluate_with_histories(designs, context.run_options.workers,
                                                          progress=progress.update)
        progress.close()
        self._write(context, evaluated)

    def _write(self, context: StudyContext, evaluated: list[tuple[dict[str, Any], Any]]) -> None:
        """The designs and glide_history tables and the figure; a single design that is
        infeasible fails the run after its row is written."""
        import pandas as pd

        rows, histories = [], []
        for index, (row, history) in enumerate(evaluated):
            rows.append({"design_index": index, **row})
            if history is not None:
                histories.append(pd.DataFrame({
                    "design_index": index, "time_s": history.time_s,
                    "arc_angle_deg": history.arc_angle_deg, "speed_m_s": history.speed_m_s,
                    "cl": history.cl, "cd": history.cd,
                    "q_stag_w_cm2": None if history.q_stag_w_m2 is None
                    else history.q_stag_w_m2 / W_PER_CM2}))
        context.write_table("designs", pd.DataFrame(rows))
        history_table = (pd.concat(histories, ignore_index=True) if histories else pd.DataFrame(
            columns=["design_index", "time_s", "arc_angle_deg", "speed_m_s", "cl", "cd",
                     "q_stag_w_cm2"], dtype=float))
        context.write_table("glide_history", history_table)
        if histories:
            self._figure(history_table, context)
        if self.params.designs_csv is None and not rows[0]["feasible"]:
            raise RunFailed(f"the design is infeasible: {rows[0]['infeasible_reason']} (its row "
                            "is in designs.parquet)")

    @staticmethod
    def _figure(history: pd.DataFrame, context: StudyContext) -> None:
        plt = pyplot()

        fig, (ax_v, ax_cl, ax_q) = plt.subplots(1, 3, figsize=(13, 3.8))
        for index, rows in list(history.groupby("design_index"))[:8]:
            ax_v.plot(rows.arc_angle_deg, rows.speed_m_s / 1e3, label=f"design {index}")
            ax_cl.plot(rows.arc_angle_deg, -rows.cl)
            ax_q.plot(rows.arc_angle_deg, rows.q_stag_w_cm2)
        ax_v.set(xlabel="arc angle, deg", ylabel="speed, km/s", title="equilibrium glide")
        ax_cl.set(xlabel="arc angle, deg", ylabel="$-C_L$ (lift toward the planet)")
        ax_q.set(xlabel="arc angle, deg", ylabel="stagnation heating, W/cm²")
        ax_v.legend(fontsize=8)
        for ax in (ax_v, ax_cl, ax_q):
            ax.grid(alpha=0.3)
        fig.tight_layout()
        save_figure(fig, context.run_dir / "glide.png")
