"""Study `mars_parametric`: the paper's section III parametric analysis (Figs. 3-5, Table 1).

L/D against angle of attack for several flying altitudes (Fig. 3), vehicle lengths (Fig. 4) and
nose/leading-edge radii (Fig. 5), around one base shape, with the stagnation heating of each case
at the glide's entry speed.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field

from aga_studio.builtin.figures import pyplot, save_figure
from aga_studio.builtin.plugin_output import (
    PluginOutputError,
    call_plugin,
    check_coefficients,
    check_heating,
)
from aga_studio.builtin.problem import check_altitudes
from aga_studio.builtin.studies.aero_polar import polar_summary
from aga_studio.builtin.studies.common import condition_tables, flight_condition
from aga_studio.contracts import (
    AerodynamicsModel,
    AtmosphereModel,
    GasModel,
    GeometryModel,
    HeatingModel,
    Planet,
    Plugin,
    PluginParams,
    Study,
    StudyContext,
)
from aga_studio.errors import RunFailed
from aga_studio.physics.heating import W_PER_CM2

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

SERIES = {  # series name -> (varied parameter, figure title as in the paper)
    "altitude": ("altitude_m", "Fig. 3 Flying-altitude effect"),
    "length": ("length_m", "Fig. 4 Vehicle-length effect"),
    "nose_radius": ("nose_radius_m", "Fig. 5 Nose and leading-edge bluntness effect"),
}


class MarsParametricParams(PluginParams):
    altitude_m: float = Field(30000.0, ge=0, description="altitude of the length and r_n series")
    v_inf_m_s: float = Field(10000.0, gt=0, description="speed = sqrt(V_inf^2 + 2 mu / r)")
    altitudes_m: list[float] = Field(default_factory=lambda: [30000.0, 35000.0, 40000.0],
                                     min_length=2)
    lengths_m: list[float] = Field(default_factory=lambda: [15.0, 17.5, 20.0], min_length=2)
    nose_radii_m: list[float] = Field(default_factory=lambda: [0.1, 0.2, 0.3], min_length=2)
    alpha_min_deg: float = Field(0.0, ge=-90, le=90)
    alpha_max_deg: float = Field(20.0, ge=-90, le=90)
    alpha_step_deg: float = Field(1.0, gt=0, le=10)


class MarsParametricStudy(Study):
    Params = MarsParametricParams
    params: MarsParametricParams
    summary = "paper section III: L/D vs alpha for altitude, length and bluntness; Table 1 trends"
    tables = ("parametric_polar", "parametric_summary")
    needs = (GeometryModel, GasModel, AerodynamicsModel, HeatingModel)

    def check(self, models: Mapping[str, Plugin], planet: Planet,
              design: Mapping[str, Any] | None) -> None:
        atmosphere = models.get("atmosphere")
        if isinstance(atmosphere, AtmosphereModel):
            altitudes = [self.params.altitude_m, *self.params.altitudes_m]
            check_altitudes(atmosphere, planet, min(altitudes), max(altitudes),
                            "study.altitudes_m")

    def _cases(self) -> Iterator[tuple[str, dict[str, float], float]]:
        """(series, design variables changed from the geometry block, altitude) of each case."""
        p = self.params
        for h in p.altitudes_m:
            yield "altitude", {}, h
        for length in p.lengths_m:
            yield "length", {"length_m": length}, p.altitude_m
        for radius in p.nose_radii_m:
            yield "nose_radius", {"nose_radius_m": radius}, p.altitude_m

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        p = self.params
        geometry = context.load_model(GeometryModel)
        aero = context.load_model(AerodynamicsModel)
        heating = context.load_model(HeatingModel)
        material = context.material
        aero_label = f"aerodynamics plugin {context.model_name('aerodynamics')!r}"
        heating_label = f"heating plugin {context.model_name('heating')!r}"
        n = int(round((p.alpha_max_deg - p.alpha_min_deg) / p.alpha_step_deg))
        alpha_deg = p.alpha_min_deg + p.alpha_step_deg * np.arange(n + 1)
        polars, summaries = [], []
        for series, changes, altitude in self._cases():
            try:
                case_geometry = geometry.with_design(**changes)
            except ValueError as error:
                raise RunFailed(f"{series} case {changes}: {' '.join(str(error).split())}"
                                ) from None
            shape = case_geometry.build()
            params = case_geometry.params.model_dump()
            if not shape.feasible or shape.mesh is None:
                raise RunFailed(f"{series} case {changes or params} is infeasible: "
                                f"{shape.infeasible_reason}")
            condition = flight_condition(context, altitude, p.v_inf_m_s)
            flow = condition_tables(context, condition)
            alpha_rad = np.radians(alpha_deg)
            try:  # what the plugins return is checked where it is received
                coefficients = call_plugin(aero_label, aero.polar, shape.mesh, flow, alpha_rad,
                                           reference_area_m2=shape.reference_area_m2)
                check_coefficients(aero_label, coefficients, alpha_rad)
                stagnation = check_heating(heating_label, call_plugin(
                    heating_label, heating.stagnation, condition.density_kg_m3,
                    condition.speed_m_s, params["nose_radius_m"], material))
            except PluginOutputError as error:
                raise RunFailed(f"{series} case: {error}") from None
            case = {"series": series, "length_m": params["length_m"],
                    "nose_radius_m": params["nose_radius_m"], "altitude_m": altitude}
            polars.append(pd.DataFrame({**case, **coefficients.columns()}))
            summaries.append({**case, "speed_m_s": condition.speed_m_s,
                              "density_kg_m3": condition.density_kg_m3,
                              "q_stag_w_cm2": float(stagnation.q_total_w_m2) / W_PER_CM2,
                              "wall_temp_k": float(stagnation.wall_temperature_k),
                              **polar_summary(coefficients)})
        polar = pd.concat(polars, ignore_index=True)
        summary = pd.DataFrame(summaries)
        context.write_table("parametric_polar", polar)
        context.write_table("parametric_summary", summary)
        for series, (column, title) in SERIES.items():
            self._figure(polar[polar.series == series], column, title,
                         context.run_dir / f"parametric_{series}.png")

    @staticmethod
    def _figure(rows: pd.DataFrame, column: str, title: str, path) -> None:
        plt = pyplot()

        label = {"altitude_m": lambda v: f"h = {v / 1e3:g} km",
                 "length_m": lambda v: f"l = {v:g} m",
                 "nose_radius_m": lambda v: f"r_n = {100 * v:g} cm"}[column]
        fig, ax = plt.subplots(figsize=(6, 4.2))
        for value, case in rows.groupby(column):
            ax.plot(case.alpha_deg, case.l_over_d, "-", label=label(value))
        ax.set(xlabel="angle of attack α, deg", ylabel="L/D", title=title)
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        save_figure(fig, path)
