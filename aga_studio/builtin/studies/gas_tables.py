"""Study `gas_tables`: shock and stagnation tables of one flight condition, against perfect gas."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field, model_validator

from aga_studio.builtin.figures import pyplot, save_figure
from aga_studio.builtin.gas import PerfectGasParams, PerfectGasPlugin
from aga_studio.builtin.problem import check_altitudes
from aga_studio.contracts import (
    AtmosphereModel,
    GasModel,
    Planet,
    Plugin,
    PluginParams,
    Study,
    StudyContext,
)

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd


class GasTablesParams(PluginParams):
    speed_m_s: float = Field(gt=0, description="freestream speed")
    altitude_m: float | None = Field(None, ge=0, description="condition from the atmosphere")
    density_kg_m3: float | None = Field(None, gt=0, description="explicit freestream density")
    temperature_k: float | None = Field(None, gt=0, description="explicit freestream temperature")
    deflection_step_deg: float = Field(0.5, gt=0, le=5, description="oblique-shock table step")
    perfect_gas_gamma: float | None = Field(1.29, gt=1, le=5 / 3,
                                            description="perfect-gas comparison; null: none")

    @model_validator(mode="after")
    def _one_condition(self) -> GasTablesParams:
        explicit = (self.density_kg_m3 is not None, self.temperature_k is not None)
        if self.altitude_m is None and not all(explicit):
            raise ValueError("give altitude_m, or both density_kg_m3 and temperature_k")
        if self.altitude_m is not None and any(explicit):
            raise ValueError("give altitude_m or density_kg_m3 and temperature_k, not both")
        return self


def _normal_row(name: str, tables) -> dict:
    shock, stagnation = tables.normal_shock, tables.stagnation
    return {"model": name, "speed_m_s": tables.freestream.velocity,
            "rho1_kg_m3": tables.freestream.rho, "t1_k": tables.freestream.t,
            "p1_pa": tables.freestream.p, "mach1": tables.freestream.mach,
            "t2_k": shock.t2, "p2_pa": shock.p2, "rho2_kg_m3": shock.rho2,
            "rho2_over_rho1": shock.rho_ratio, "u2_m_s": shock.u2, "mu2_pa_s": shock.mu2,
            "cp_normal_shock": shock.cp_normal, "cp_max": stagnation.cp_max,
            "p0_pa": stagnation.p0, "t0_k": stagnation.t0,
            "detachment_deg": float(np.degrees(tables.theta_max))}


def _oblique_rows(name: str, tables, step_deg: float) -> pd.DataFrame:
    import pandas as pd

    limit = float(np.degrees(tables.theta_max))
    deflection = np.append(np.arange(0.0, limit, step_deg), limit)
    # the last point is detachment itself (clipped: the degree round trip may overshoot it)
    edge = tables.edge_state(np.minimum(np.radians(deflection), tables.theta_max))
    return pd.DataFrame({"model": name, "deflection_deg": deflection,
                         "beta_deg": np.degrees(edge.beta), "cp": edge.cp, "t_edge_k": edge.t_e,
                         "p_edge_pa": edge.p_e, "rho_edge_kg_m3": edge.rho_e,
                         "mu_edge_pa_s": edge.mu_e, "u_edge_m_s": edge.u_e,
                         "detached": edge.detached})


class GasTablesStudy(Study):
    Params = GasTablesParams
    params: GasTablesParams
    summary = "normal/oblique shock and stagnation tables of one flight condition"
    tables = ("normal_shock", "oblique_shock")
    needs = (GasModel,)

    def check(self, models: Mapping[str, Plugin], planet: Planet,
              design: Mapping[str, Any] | None) -> None:
        atmosphere, altitude = models.get("atmosphere"), self.params.altitude_m
        if altitude is not None and isinstance(atmosphere, AtmosphereModel):
            check_altitudes(atmosphere, planet, altitude, altitude, "study.altitude_m")

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        p = self.params
        atmosphere = context.atmosphere
        if p.altitude_m is not None:
            state = atmosphere.state(np.array([p.altitude_m]))
            density, temperature = float(state.density_kg_m3[0]), float(state.temperature_k[0])
        else:  # the Params' check: a state is given when no altitude is
            assert p.density_kg_m3 is not None and p.temperature_k is not None
            density, temperature = p.density_kg_m3, p.temperature_k
        composition = atmosphere.composition_mole_fraction
        gas = context.load_model(GasModel)
        models = {context.config["gas"]["plugin"]: gas}
        if p.perfect_gas_gamma is not None and "perfect_gas" not in models:
            models["perfect_gas"] = PerfectGasPlugin(PerfectGasParams(
                gamma=p.perfect_gas_gamma, gas_constant_j_kg_k=None))
        built = {name: model.tables(p.speed_m_s, density, temperature, composition,
                                    context.cache_dir) for name, model in models.items()}
        normal = pd.DataFrame([_normal_row(name, t) for name, t in built.items()])
        oblique = pd.concat([_oblique_rows(name, t, p.deflection_step_deg)
                             for name, t in built.items()], ignore_index=True)
        context.write_table("normal_shock", normal)
        context.write_table("oblique_shock", oblique)
        self._figure(oblique, normal, context)

    def _figure(self, oblique: pd.DataFrame, normal: pd.DataFrame, context: StudyContext) -> None:
        plt = pyplot()

        fig, (ax_cp, ax_beta) = plt.subplots(1, 2, figsize=(11, 4.2))
        for name, rows in oblique.groupby("model", sort=False):
            ax_cp.plot(rows.deflection_deg, rows.cp, label=name)
            ax_beta.plot(rows.deflection_deg, rows.beta_deg, label=name)
        row = normal.iloc[0]
        ax_cp.set(xlabel="deflection θ, deg", ylabel="tangent-wedge $C_p$",
                  title=f"V = {row.speed_m_s:.0f} m/s, ρ = {row.rho1_kg_m3:.3g} kg/m³, "
                        f"T = {row.t1_k:.0f} K")
        ax_beta.set(xlabel="deflection θ, deg", ylabel="shock angle β, deg",
                    title="oblique shock to detachment")
        for ax in (ax_cp, ax_beta):
            ax.grid(alpha=0.3)
            ax.legend()
        fig.tight_layout()
        save_figure(fig, context.run_dir / "gas_tables.png")
