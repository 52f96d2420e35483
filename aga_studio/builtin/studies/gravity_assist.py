"""Study `gravity_assist`: a patched-conic flyby with no atmosphere (the paper's GA column)."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from aga_studio.contracts import PluginParams, Study, StudyContext
from aga_studio.physics.flyby import gravity_assist


class GravityAssistParams(PluginParams):
    v_inf_minus_m_s: float = Field(gt=0, description="hyperbolic excess speed before the flyby")
    approach_angle_deg: float = Field(ge=0, le=180, description="angle between V_inf- and V_p")
    heliocentric_speed_m_s: float = Field(gt=0, description="planet's heliocentric speed V_p")
    periapsis_altitude_m: float = Field(ge=0, description="periapsis altitude above the radius")


class GravityAssistStudy(Study):
    Params = GravityAssistParams
    params: GravityAssistParams
    summary = "patched-conic gravity assist without atmosphere: bending and V_s+"
    tables = ("flyby",)
    needs_atmosphere = False

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        p = self.params
        planet = context.planet
        result = gravity_assist(
            v_inf_minus_m_s=p.v_inf_minus_m_s,
            approach_angle_rad=np.radians(p.approach_angle_deg),
            planet_speed_m_s=p.heliocentric_speed_m_s,
            periapsis_radius_m=planet.radius_m + p.periapsis_altitude_m,
            mu_m3_s2=planet.mu_m3_s2,
        )
        table = pd.DataFrame({
            "v_inf_minus_m_s": [float(result.v_inf_minus_m_s)],
            "approach_angle_deg": [p.approach_angle_deg],
            "planet_speed_m_s": [p.heliocentric_speed_m_s],
            "v_s_minus_m_s": [float(result.v_s_minus_m_s)],
            "periapsis_altitude_m": [p.periapsis_altitude_m],
            "eccentricity": [float(result.eccentricity)],
            "bending_deg": [float(np.degrees(result.bending_rad))],
            "v_inf_plus_m_s": [float(result.v_inf_plus_m_s)],
            "v_s_plus_m_s": [float(result.v_s_plus_m_s)],
        })
        context.write_table("flyby", table)
