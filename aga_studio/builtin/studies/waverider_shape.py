"""Study `waverider_shape`: one vehicle, its mesh files, derived quantities and three views."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from aga_studio.builtin.figures import three_views
from aga_studio.contracts import GeometryModel, PluginParams, Study, StudyContext
from aga_studio.physics.mesh_io import mesh_lawgs_objects, write_lawgs, write_stl, write_vtk
from aga_studio.store import atomic_path

MeshFormat = Literal["lawgs", "stl", "stl_ascii", "vtk"]


class WaveriderShapeParams(PluginParams):
    vehicle_density_kg_m3: float = Field(80.0, gt=0, description="mass = volume x density "
                                         "(paper section IV)")
    mesh_formats: list[MeshFormat] = Field(
        default_factory=lambda: list[MeshFormat](["lawgs", "stl", "vtk"]),
        description="mesh files: shape.wgs, shape.stl (binary, regions in its attribute words),"
        " shape_ascii.stl (one solid, no regions), shape.vtk")


class WaveriderShapeStudy(Study):
    Params = WaveriderShapeParams
    params: WaveriderShapeParams
    summary = "one vehicle: mesh files (LaWGS/STL/VTK), volume, areas, mass and three views"
    tables = ("shape",)
    needs = (GeometryModel,)

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        geometry = context.load_model(GeometryModel)
        shape = geometry.build()
        design = dict(context.config["geometry"])
        design.pop("plugin")
        row = {**{k: v for k, v in design.items() if isinstance(v, (int, float))},
               "feasible": bool(shape.feasible),
               "infeasible_reason": shape.infeasible_reason,
               "violation": float(shape.violation)}
        if shape.feasible:
            mesh = shape.mesh
            assert mesh is not None  # a feasible shape has its mesh
            row.update(volume_m3=shape.volume_m3,
                       mass_kg=shape.volume_m3 * self.params.vehicle_density_kg_m3,
                       planform_area_m2=shape.planform_area_m2,
                       wetted_area_m2=shape.wetted_area_m2, base_area_m2=shape.base_area_m2,
                       n_panels=mesh.n_panels)
            self._write_meshes(context, shape)
            three_views([(context.config["study"]["name"], mesh)],
                        context.run_dir / "shape_views.png")
        else:
            row.update(volume_m3=float("nan"), mass_kg=float("nan"),
                       planform_area_m2=float("nan"), wetted_area_m2=float("nan"),
                       base_area_m2=float("nan"), n_panels=0)
        context.write_table("shape", pd.DataFrame([row]))

    def _write_meshes(self, context: StudyContext, shape) -> None:
        writers = {
            "lawgs": ("shape.wgs", lambda path: write_lawgs(
                path, shape.lawgs_objects() or mesh_lawgs_objects(shape.mesh))),
            "stl": ("shape.stl", lambda path: write_stl(path, shape.mesh, binary=True)),
            "stl_ascii": ("shape_ascii.stl",
                          lambda path: write_stl(path, shape.mesh, binary=False)),
            "vtk": ("shape.vtk", lambda path: write_vtk(path, shape.mesh)),
        }
        for kind in self.params.mesh_formats:
            name, write = writers[kind]
            with atomic_path(context.run_dir / name) as temporary:
                write(temporary)
