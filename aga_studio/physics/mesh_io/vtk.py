"""VTK legacy POLYDATA (ParaView): write, with regions and any cell scalars as cell data."""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..mesh import PanelMesh
from .common import PathLike, _one_line


def write_vtk(
    path: PathLike,
    mesh: PanelMesh,
    cell_scalars: Mapping[str, np.ndarray] | None = None,
    title: str = "aga-studio panel mesh",
) -> None:
    """Write a VTK legacy ASCII POLYDATA file with cell data: ``region`` (code into REGIONS),
    ``sweep_deg``, ``running_length_m``, ``area_m2``, the outward normals, and any extra (F,) cell
    scalars (e.g. ``cp``)."""
    extra = dict(cell_scalars or {})
    for key, arr in extra.items():
        if np.asarray(arr).shape != (mesh.n_panels,):
            raise ValueError(f"cell scalar {key!r} must have shape ({mesh.n_panels},)")
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", key):
            raise ValueError(f"cell scalar name {key!r} must be a plain identifier")
    out = ["# vtk DataFile Version 3.0", _one_line(title, 250), "ASCII", "DATASET POLYDATA"]
    out.append(f"POINTS {mesh.n_vertices} double")
    out.extend(" ".join(f"{c:.12g}" for c in p) for p in mesh.vertices)
    out.append(f"POLYGONS {mesh.n_panels} {4 * mesh.n_panels}")
    out.extend(f"3 {a} {b} {c}" for a, b, c in mesh.faces)
    out.append(f"CELL_DATA {mesh.n_panels}")
    out.append("SCALARS region int 1")
    out.append("LOOKUP_TABLE default")
    out.extend(str(int(r)) for r in mesh.region)
    scalars = {
        "sweep_deg": mesh.sweep_deg,
        "running_length_m": mesh.running_length_m,
        "area_m2": mesh.areas,
        **extra,
    }
    for key, arr in scalars.items():
        out.append(f"SCALARS {key} double 1")
        out.append("LOOKUP_TABLE default")
        out.extend(f"{float(val):.10g}" for val in np.asarray(arr, dtype=np.float64))
    out.append("NORMALS normals double")
    out.extend(" ".join(f"{c:.10g}" for c in nrm) for nrm in mesh.normals)
    Path(path).write_text("\n".join(out) + "\n", encoding="utf-8")


