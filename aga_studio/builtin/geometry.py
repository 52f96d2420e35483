"""Geometry plugins: the paper's power-law waverider, and any body read from a mesh file."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field

from aga_studio.contracts import GeometryModel, PluginParams
from aga_studio.errors import UserInputError
from aga_studio.physics import waverider
from aga_studio.physics.mesh import LOWER, REGIONS, PanelMesh
from aga_studio.physics.mesh_io import MeshFileError, import_mesh, mesh_lawgs_objects


class PowerLawWaveriderParams(PluginParams):
    length_m: float = Field(gt=0, description="l, nose to base")
    width_m: float = Field(gt=0, description="w, base span")
    theta_deg: float = Field(gt=0, lt=90, description="centerline wedge angle")
    delta_deg: float = Field(gt=0, lt=90, description="leading-edge inclination")
    m: float = Field(gt=0, le=1, description="lower-surface power-law exponent")
    n: float = Field(gt=0, le=1, description="planform power-law exponent")
    nose_radius_m: float = Field(ge=0, description="nose and leading-edge bluntness radius")
    resolution: int = Field(1, ge=1, le=8, description="multiplies every default panel count")


class PowerLawWaverider(GeometryModel):
    """Starkey-Lewis power-law waverider with bluntness inserted (paper Eq. 3, section II.B)."""

    Params = PowerLawWaveriderParams
    params: PowerLawWaveriderParams
    summary = "Starkey-Lewis power-law waverider with blunted nose and leading edge (paper Eq. 3)"
    design_variables = ("length_m", "width_m", "theta_deg", "delta_deg", "m", "n",
                        "nose_radius_m")

    def build(self) -> waverider.WaveriderShape:
        p = self.params
        k = p.resolution
        return waverider.build_waverider(
            p.length_m, p.width_m, p.theta_deg, p.delta_deg, p.m, p.n, p.nose_radius_m,
            n_stream=k * waverider.DEFAULT_N_STREAM, n_span=k * waverider.DEFAULT_N_SPAN,
            n_rim=k * waverider.DEFAULT_N_RIM, n_nose=k * waverider.DEFAULT_N_NOSE)


@dataclass(frozen=True)
class ImportedShape:
    """A body read from a file: always feasible; derived quantities from its closed mesh."""

    mesh: PanelMesh
    nose_radius_m: float = math.nan  # a parameter of the body (the file does not say)
    feasible: bool = True
    infeasible_reason: str = ""
    violation: float = 0.0

    @property
    def volume_m3(self) -> float:
        return self.mesh.volume_m3

    @property
    def planform_area_m2(self) -> float:
        return self.mesh.planform_area_m2

    @property
    def wetted_area_m2(self) -> float:
        return self.mesh.wetted_area_m2

    @property
    def base_area_m2(self) -> float:
        return self.mesh.base_area_m2

    @property
    def reference_area_m2(self) -> float:
        return self.mesh.planform_area_m2

    @property
    def length_m(self) -> float:
        return float(np.ptp(self.mesh.vertices[:, 0]))

    @property
    def centerline_incidence_rad(self) -> float:
        """Inclination to the x axis of the lower-surface panel nearest the ventral centerline
        at mid-length (sin theta = -n_x of its outward normal); NaN without lower panels."""
        lower = np.flatnonzero(self.mesh.region == LOWER)
        if lower.size == 0:
            return math.nan
        x_mid = float(self.mesh.vertices[:, 0].min()) + 0.5 * self.length_m
        centroids = self.mesh.centroids[lower]
        nearest = lower[int(np.argmin((centroids[:, 0] - x_mid) ** 2 + centroids[:, 1] ** 2))]
        return math.asin(min(max(-float(self.mesh.normals[nearest, 0]), -1.0), 1.0))

    def lawgs_objects(self) -> list:
        return mesh_lawgs_objects(self.mesh)


class MeshFileParams(PluginParams):
    path: str = Field(description="LaWGS (.wgs/.lawgs/.lwgs) or STL (.stl) file")
    region_map: dict[str, Literal[REGIONS]] | None = Field(  # type: ignore[valid-type]
        None, description="LaWGS object name -> region; unnamed objects and STL bodies are "
        "tagged by the normal-direction rule")
    nose_radius_m: float | None = Field(
        None, gt=0, description="nose and leading-edge radius for the heating correlations, m; "
        "required by the coupled evaluation (mars_design, mars_pareto)")


class MeshFileGeometry(GeometryModel):
    """Any closed body from a LaWGS or STL file, as HAB reads them."""

    Params = MeshFileParams
    params: MeshFileParams
    summary = "body read from a LaWGS or STL file (regions from object names or normals)"

    def __init__(self, params: MeshFileParams):
        super().__init__(params)
        path = Path(params.path).expanduser()
        try:
            self._mesh = import_mesh(path, params.region_map)
        except MeshFileError as error:
            raise UserInputError(str(error)) from None
        except OSError as error:
            raise UserInputError(f"{path}: cannot read mesh file ({error.strerror})") from None

    def build(self) -> ImportedShape:
        radius = self.params.nose_radius_m
        return ImportedShape(self._mesh, math.nan if radius is None else radius)
