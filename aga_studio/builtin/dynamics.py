"""Dynamics plugin: the paper's simplified equilibrium-glide AGA model (section IV, Eq. 1)."""

from __future__ import annotations

from pydantic import Field

from aga_studio.contracts import DynamicsModel, PluginParams
from aga_studio.physics.glide import GlideResult, equilibrium_glide


class EquilibriumGlideParams(PluginParams):
    n_panels: int = Field(256, ge=16, le=100000,
                          description="Gauss-Legendre panels of the glide quadrature")


class EquilibriumGlide(DynamicsModel):
    Params = EquilibriumGlideParams
    params: EquilibriumGlideParams
    summary = "equilibrium glide at constant altitude between two hyperbolic arcs (paper IV)"

    def fly(self, *, drag_polar, cl_max, mass_kg, reference_area_m2, altitude_m, density_kg_m3,
            mu_m3_s2, planet_radius_m, v_inf_minus_m_s, planet_speed_m_s, approach_angle_rad,
            heating=None) -> GlideResult:
        return equilibrium_glide(
            mass_kg=mass_kg, reference_area_m2=reference_area_m2, density_kg_m3=density_kg_m3,
            mu_m3_s2=mu_m3_s2, planet_radius_m=planet_radius_m, altitude_m=altitude_m,
            v_inf_minus_m_s=v_inf_minus_m_s, planet_speed_m_s=planet_speed_m_s,
            approach_angle_rad=approach_angle_rad, drag_polar=drag_polar, cl_max=cl_max,
            heating=heating, n_panels=self.params.n_panels)
