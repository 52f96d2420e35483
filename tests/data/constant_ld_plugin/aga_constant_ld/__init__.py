"""Aerodynamics with a constant lift-to-drag ratio: C_L = C_L0 + C_L,alpha alpha and
C_D = C_L / (L/D). It fills only the fields the contract requires (alpha_rad, cl, cd), ignores the
mesh, the gas tables and the flight condition, and so gives the equilibrium glide its closed form
V^2 - g r = (V0^2 - g r) exp(-2 theta / (L/D)).

NanPolar is the same model returning NaN (at every angle or at one), for designs whose planform
area exceeds a threshold: a plugin with a bug, to show how aga-studio receives it.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from aga_studio.contracts import (
    AeroCoefficients,
    AerodynamicsModel,
    FlightCondition,
    FlowTables,
    PanelMesh,
    PluginParams,
)


class ConstantLiftToDragParams(PluginParams):
    l_over_d: float = Field(gt=0, le=50, description="the constant L/D")
    cl_zero: float = Field(0.05, gt=0, description="C_L at alpha = 0 (> 0 keeps C_D > 0)")
    cl_per_rad: float = Field(2.0, gt=0, description="lift slope dC_L/dalpha, 1/rad")


class ConstantLiftToDrag(AerodynamicsModel):
    Params = ConstantLiftToDragParams
    summary = "constant L/D: C_L linear in alpha, C_D = C_L / (L/D)"

    def polar(self, mesh: PanelMesh, flow_tables: FlowTables, alpha_rad: np.ndarray,
              reference_area_m2: float | None = None,
              flight: FlightCondition | None = None) -> AeroCoefficients:
        p = self.params
        alpha = np.asarray(alpha_rad, dtype=float)
        cl = p.cl_zero + p.cl_per_rad * alpha
        return AeroCoefficients(alpha_rad=alpha, cl=cl, cd=cl / p.l_over_d)


class NanPolarParams(ConstantLiftToDragParams):
    angles: Literal["all", "one"] = Field("all", description="NaN at every angle or the first")
    planform_above_m2: float = Field(0.0, ge=0, description="NaN only for meshes whose planform "
                                     "area exceeds this (0: always)")


class NanPolar(ConstantLiftToDrag):
    Params = NanPolarParams
    summary = "a broken polar: NaN C_D for large bodies (a test fixture)"

    def polar(self, mesh: PanelMesh, flow_tables: FlowTables, alpha_rad: np.ndarray,
              reference_area_m2: float | None = None,
              flight: FlightCondition | None = None) -> AeroCoefficients:
        good = super().polar(mesh, flow_tables, alpha_rad, reference_area_m2, flight)
        if mesh.planform_area_m2 <= self.params.planform_above_m2:
            return good
        cd = np.array(good.cd, dtype=float)
        if self.params.angles == "all":
            cd[:] = np.nan
        else:
            cd[0] = np.nan
        return AeroCoefficients(alpha_rad=good.alpha_rad, cl=good.cl, cd=cd)
