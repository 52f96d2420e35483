"""Study `aero_polar`: the polar of one body at one flight condition, (L/D)_max, Eq. 14 fit."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field, model_validator

from aga_studio.builtin.aerodynamics import HabAerodynamics
from aga_studio.builtin.figures import pyplot, save_figure
from aga_studio.builtin.plugin_output import (
    PluginOutputError,
    call_plugin,
    check_coefficients,
    check_shape,
)
from aga_studio.builtin.problem import check_altitudes
from aga_studio.builtin.studies.common import condition_tables, flight_condition
from aga_studio.contracts import (
    AerodynamicsModel,
    AtmosphereModel,
    GasModel,
    GeometryModel,
    Planet,
    Plugin,
    PluginParams,
    Study,
    StudyContext,
)
from aga_studio.errors import RunFailed
from aga_studio.physics.aerodynamics import (
    fit_drag_polar,
    lifting,
    max_lift_to_drag,
    surface_state,
)
from aga_studio.physics.mesh_io import write_vtk
from aga_studio.store import atomic_path

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd


class AeroPolarParams(PluginParams):
    altitude_m: float = Field(ge=0, description="flight altitude")
    v_inf_m_s: float | None = Field(10000.0, gt=0, description="speed = sqrt(V_inf^2 + 2 mu/r)")
    speed_m_s: float | None = Field(None, gt=0, description="explicit speed instead of V_inf")
    alpha_min_deg: float = Field(0.0, ge=-180, le=180)
    alpha_max_deg: float = Field(20.0, ge=-180, le=180)
    alpha_step_deg: float = Field(1.0, gt=0, le=30)
    cp_vtk_alpha_deg: float | None = Field(None, ge=-180, le=180,
                                           description="write the panel C_p at this angle")

    @model_validator(mode="after")
    def _checks(self) -> AeroPolarParams:
        if self.alpha_max_deg <= self.alpha_min_deg:
            raise ValueError("alpha_max_deg must exceed alpha_min_deg")
        if (self.v_inf_m_s is None) == (self.speed_m_s is None):
            raise ValueError("give exactly one of v_inf_m_s and speed_m_s")
        return self

    def alpha_deg(self) -> np.ndarray:
        n = int(round((self.alpha_max_deg - self.alpha_min_deg) / self.alpha_step_deg))
        return self.alpha_min_deg + self.alpha_step_deg * np.arange(n + 1)


def polar_summary(coefficients) -> dict:
    """(L/D)_max, its angle, and the Eq. 14 fit over the positive-lift points of a polar."""
    best = max_lift_to_drag(coefficients.alpha_rad, coefficients.l_over_d)
    lift = lifting(coefficients.cl, coefficients.cd)
    fit = fit_drag_polar(coefficients.cl[lift], coefficients.cd[lift])
    return {"l_over_d_max": best.l_over_d, "alpha_l_over_d_max_deg": float(np.degrees(
        best.alpha_rad)), "l_over_d_max_interior": best.interior, "polar_p1": fit.p1,
        "polar_p2": fit.p2, "polar_p3": fit.p3, "polar_fit_rms": fit.rms_residual,
        "cl_max": float(np.max(coefficients.cl))}


class AeroPolarStudy(Study):
    Params = AeroPolarParams
    params: AeroPolarParams
    summary = "polar (C_L, C_D, C_m, L/D) of one body, (L/D)_max and the Eq. 14 drag polar"
    tables = ("polar", "polar_summary")
    needs = (GeometryModel, GasModel, AerodynamicsModel)

    def check(self, models: Mapping[str, Plugin], planet: Planet,
              design: Mapping[str, Any] | None) -> None:
        atmosphere = models.get("atmosphere")
        if isinstance(atmosphere, AtmosphereModel):
            check_altitudes(atmosphere, planet, self.params.altitude_m, self.params.altitude_m,
                            "study.altitude_m")
        if self.params.cp_vtk_alpha_deg is not None and not isinstance(
                models.get("aerodynamics"), HabAerodynamics):
            raise ValueError("study.cp_vtk_alpha_deg: the surface C_p comes from the panel "
                             "method of the hab aerodynamics plugin; set it to null")

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        p = self.params
        geometry = context.load_model(GeometryModel)
        label = f"geometry plugin {context.model_name('geometry')!r}"
        try:
            shape = check_shape(label, call_plugin(label, geometry.build))
        except PluginOutputError as error:
            raise RunFailed(str(error)) from None
        if not shape.feasible:
            raise RunFailed(f"geometry is infeasible: {shape.infeasible_reason}")
        assert shape.mesh is not None
        condition = flight_condition(context, p.altitude_m, p.v_inf_m_s, p.speed_m_s)
        flow = condition_tables(context, condition)
        aero = context.load_model(AerodynamicsModel)
        alpha_rad = np.radians(p.alpha_deg())
        label = f"aerodynamics plugin {context.model_name('aerodynamics')!r}"
        try:
            coefficients = call_plugin(label, aero.polar, shape.mesh, flow, alpha_rad,
                                       reference_area_m2=shape.reference_area_m2)
            check_coefficients(label, coefficients, alpha_rad)
        except PluginOutputError as error:
            raise RunFailed(str(error)) from None
        polar = pd.DataFrame(coefficients.columns())
        summary = {"altitude_m": condition.altitude_m, "speed_m_s": condition.speed_m_s,
                   "density_kg_m3": condition.density_kg_m3,
                   "temperature_k": condition.temperature_k, "cp_max": flow.cp_max,
                   "reference_area_m2": shape.reference_area_m2,
                   "n_panels": shape.mesh.n_panels, **polar_summary(coefficients)}
        context.write_table("polar", polar)
        context.write_table("polar_summary", pd.DataFrame([summary]))
        if p.cp_vtk_alpha_deg is not None:
            assert isinstance(aero, HabAerodynamics)  # Study.check refuses other models
            _, cp, _ = surface_state(shape.mesh, flow, np.radians([p.cp_vtk_alpha_deg]),
                                     aero.options)
            with atomic_path(context.run_dir / "shape_cp.vtk") as temporary:
                write_vtk(temporary, shape.mesh, {"cp": cp[0]})
        self._figure(polar, summary, context)

    def _figure(self, polar: pd.DataFrame, summary: dict, context: StudyContext) -> None:
        plt = pyplot()

        fig, (ax_ld, ax_polar) = plt.subplots(1, 2, figsize=(11, 4.2))
        ax_ld.plot(polar.alpha_deg, polar.l_over_d, "o-", ms=3)
        ax_ld.axvline(summary["alpha_l_over_d_max_deg"], color="grey", lw=0.8, ls="--")
        ax_ld.set(xlabel="angle of attack α, deg", ylabel="L/D",
                  title=f"(L/D)max = {summary['l_over_d_max']:.3f} at "
                        f"{summary['alpha_l_over_d_max_deg']:.2f}°, h = "
                        f"{summary['altitude_m'] / 1e3:.1f} km")
        cl = np.linspace(polar.cl.min(), polar.cl.max(), 100)
        ax_polar.plot(polar.cd, polar.cl, "o", ms=3, label="panel method")
        ax_polar.plot(summary["polar_p1"] * cl**2 + summary["polar_p2"] * cl
                      + summary["polar_p3"], cl, "-", label="Eq. 14 fit")
        ax_polar.set(xlabel="$C_D$", ylabel="$C_L$", title="drag polar")
        ax_polar.legend()
        for ax in (ax_ld, ax_polar):
            ax.grid(alpha=0.3)
        fig.tight_layout()
        save_figure(fig, context.run_dir / "polar.png")
