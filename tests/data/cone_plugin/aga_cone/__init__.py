"""A circular cone, apex at the origin, axis along +x (the contracts' body frame), closed by a
flat base. Its design variables are its length, half-angle and the nose radius the heating uses
(the mesh itself is sharp)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydantic import Field

from aga_studio.contracts import GeometryModel, PanelMesh, PluginParams


class ConeParams(PluginParams):
    length_m: float = Field(gt=0, description="apex to base")
    half_angle_deg: float = Field(gt=0, lt=45, description="cone half-angle")
    nose_radius_m: float = Field(gt=0, description="nose radius for the heating")
    n_around: int = Field(48, ge=8, le=512, description="panels around the axis")


@dataclass(frozen=True)
class ConeShape:
    feasible: bool
    infeasible_reason: str
    violation: float
    mesh: PanelMesh | None
    length_m: float
    nose_radius_m: float
    half_angle_rad: float
    volume_m3: float = 0.0
    planform_area_m2: float = 0.0
    wetted_area_m2: float = 0.0
    base_area_m2: float = 0.0
    reference_area_m2: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def centerline_incidence_rad(self) -> float:
        return self.half_angle_rad  # the ventral generator is inclined by the half-angle

    def lawgs_objects(self) -> list:
        return []  # aga-studio writes LaWGS files from the mesh's triangles


def cone_mesh(length_m: float, base_radius_m: float, n_around: int) -> PanelMesh:
    phi = np.linspace(0.0, 2.0 * math.pi, n_around, endpoint=False)
    rim = np.column_stack([np.full(n_around, length_m), base_radius_m * np.cos(phi),
                           base_radius_m * np.sin(phi)])
    vertices = np.vstack([[0.0, 0.0, 0.0], rim, [length_m, 0.0, 0.0]])
    i = np.arange(n_around) + 1
    j = np.roll(i, -1)
    apex, centre = 0, n_around + 1
    side = np.column_stack([np.full(n_around, apex), j, i])  # outward: radially and upstream
    base = np.column_stack([np.full(n_around, centre), i, j])  # outward: +x
    return PanelMesh(vertices, np.vstack([side, base]))


class ConeGeometry(GeometryModel):
    Params = ConeParams
    summary = "sharp circular cone with a flat base (a test fixture)"
    design_variables = ("length_m", "half_angle_deg", "nose_radius_m")

    def build(self) -> ConeShape:
        p = self.params
        half_angle = math.radians(p.half_angle_deg)
        radius = p.length_m * math.tan(half_angle)
        common = dict(length_m=p.length_m, nose_radius_m=p.nose_radius_m,
                      half_angle_rad=half_angle)
        if p.nose_radius_m >= radius:
            return ConeShape(False, f"nose_radius_m = {p.nose_radius_m}: must be below the base "
                             f"radius {radius:.4g} m", (p.nose_radius_m - radius) / radius + 1e-6,
                             None, **common)
        mesh = cone_mesh(p.length_m, radius, p.n_around)
        return ConeShape(True, "", 0.0, mesh, volume_m3=mesh.volume_m3,
                         planform_area_m2=mesh.planform_area_m2,
                         wetted_area_m2=mesh.wetted_area_m2, base_area_m2=mesh.base_area_m2,
                         reference_area_m2=mesh.planform_area_m2, **common)
