"""Mesh file formats: LaWGS (read/write), STL ASCII and binary (read/write), VTK legacy (write).

LaWGS (Langley Wireframe Geometry Standard, NASA TM 85767) as HAB reads it::

    'title'
    'object name'
     NOBJ NLINE NPNT ISYML RX RY RZ TX TY TZ XS YS ZS ISYMG
     x y z x y z          <- the NLINE contours of NPNT points each, contour by contour, free format
     ...                     (written two points per record, an odd last point on its own record)

Each object is a structured grid: panel (i, j) joins points (i,j), (i,j+1), (i+1,j+1), (i+1,j) of
contours i and i+1. This module treats that order as counter-clockwise seen from outside; a body
read with negative enclosed volume is flipped as a whole. Transformation of an object's local
points to the global frame (TM 85767): p_global = S (R p_local + T) with R = R_z(RZ) R_y(RY) R_x(RX)
(angles in degrees) and S = diag(XS, YS, ZS). Symmetry flags: 0 none, 1 image in the x-z plane
(y -> -y), 2 image in the x-y plane (z -> -z), 3 image in the y-z plane (x -> -x); ISYML makes the
image of the local points before the transformation, ISYMG of the global points after it.

Errors in a file being read raise :class:`MeshFileError`, whose message is one line naming the file
and the line (``line 0``: the file itself, e.g. missing), what was found and what was expected.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .mesh import REGIONS, PanelMesh, regions_from_normals, triangle_geometry

PathLike = str | os.PathLike


class MeshFileError(ValueError):
    """Malformed or unreadable mesh file; ``str()`` is one line: file, line, found, expected."""

    def __init__(self, path: PathLike, line: int, found: str, expected: str, unit: str = "line"):
        self.path = str(path)
        self.line = int(line)
        self.found = _one_line(found)
        self.expected = _one_line(expected)
        super().__init__(
            f"{self.path}, {unit} {self.line}: found {self.found}; expected {self.expected}"
        )


def _one_line(text: str, limit: int = 80) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _read_text(path: PathLike) -> list[str]:
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            return fh.read().splitlines()
    except FileNotFoundError:
        raise MeshFileError(path, 0, "no such file", "an existing mesh file") from None
    except OSError as exc:
        raise MeshFileError(
            path, 0, f"unreadable file ({exc.strerror})", "a readable file"
        ) from None


# --------------------------------------------------------------------------------------------------
# Welding and assembly shared by the readers
# --------------------------------------------------------------------------------------------------
def weld(points: np.ndarray, rel_tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Merge points closer than rel_tol x (bounding-box diagonal); returns (unique points, index of
    each input point into them)."""
    if points.shape[0] == 0:
        return points.reshape(0, 3), np.zeros(0, dtype=np.int64)
    diag = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    tol = max(diag, 1e-300) * rel_tol
    key = np.round(points / tol).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    return points[first], inverse.reshape(-1)


def _assemble(
    points: np.ndarray,
    tris: np.ndarray,
    tri_region: np.ndarray,
    rel_tol: float,
) -> PanelMesh:
    """Weld, drop triangles collapsed by welding, orient outward, fill missing regions by rule.

    ``tri_region`` is -1 where no region is known; those panels get :func:`regions_from_normals`.
    """
    vertices, inverse = weld(points, rel_tol)
    faces = inverse[tris]
    keep = (
        (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    )
    faces, tri_region = faces[keep], tri_region[keep]
    normals, centroids, areas = triangle_geometry(vertices, faces)
    if float(np.dot(np.einsum("ij,ij->i", centroids, normals), areas)) < 0.0:
        faces = faces[:, ::-1].copy()  # inward-ordered file: flip the whole body
        normals = -normals
    region = tri_region.astype(np.int8)
    unknown = region < 0
    if np.any(unknown):
        region[unknown] = regions_from_normals(normals, centroids)[unknown]
    return PanelMesh(vertices, faces, region)


# --------------------------------------------------------------------------------------------------
# LaWGS
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class LawgsObject:
    """One LaWGS object: ``points`` (NLINE, NPNT, 3) in the object's local frame, m."""

    name: str
    points: np.ndarray
    isyml: int = 0
    rotation_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    isymg: int = 0

    def global_grids(self) -> list[np.ndarray]:
        """The object's grids in the global frame, with their symmetry images (point order of an
        image reversed so that it keeps the outward orientation)."""
        local = [np.asarray(self.points, dtype=np.float64)]
        if self.isyml:
            local.append(_mirror(local[0], self.isyml))
        rot = lawgs_rotation(*self.rotation_deg)
        scale = np.asarray(self.scale, dtype=np.float64)
        shift = np.asarray(self.translation, dtype=np.float64)
        grids = [scale * (g @ rot.T + shift) for g in local]
        if self.isymg:
            grids += [_mirror(g, self.isymg) for g in grids]
        return grids


def lawgs_rotation(rx_deg: float, ry_deg: float, rz_deg: float) -> np.ndarray:
    """LaWGS rotation matrix R = R_z(rz) R_y(ry) R_x(rx) (NASA TM 85767), angles in degrees."""
    phi, theta, psi = (math.radians(a) for a in (rx_deg, ry_deg, rz_deg))
    cf, sf, ct, st, cp, sp = (
        math.cos(phi),
        math.sin(phi),
        math.cos(theta),
        math.sin(theta),
        math.cos(psi),
        math.sin(psi),
    )
    return np.array(
        [
            [ct * cp, -sp * cf + st * cp * sf, sp * sf + st * cp * cf],
            [ct * sp, cp * cf + st * sp * sf, -cp * sf + st * sp * cf],
            [-st, ct * sf, ct * cf],
        ]
    )


def _mirror(grid: np.ndarray, flag: int) -> np.ndarray:
    out = grid[:, ::-1].copy()  # reversed point order keeps the panels outward after reflection
    out[..., {1: 1, 2: 2, 3: 0}[flag]] *= -1.0
    return out


def write_lawgs(path: PathLike, objects: Sequence[LawgsObject], title: str = "aga-studio") -> None:
    """Write LaWGS objects (two points per record, an odd last point of a contour alone)."""
    out = [f"'{_one_line(title)}'"]
    for number, obj in enumerate(objects, start=1):
        pts = np.asarray(obj.points, dtype=np.float64)
        if pts.ndim != 3 or pts.shape[2] != 3:
            raise ValueError(f"object {obj.name!r}: points must be (NLINE, NPNT, 3)")
        nline, npnt = pts.shape[:2]
        out.append(f"'{_one_line(obj.name)}'")
        r, t, s = obj.rotation_deg, obj.translation, obj.scale
        out.append(
            f" {number} {nline} {npnt} {obj.isyml} "
            + " ".join(f"{v:.10g}" for v in (*r, *t, *s))
            + f" {obj.isymg}"
        )
        for contour in pts:
            for j in range(0, npnt, 2):
                chunk = contour[j : j + 2].reshape(-1)
                out.append(" ".join(f"{v: .12e}" for v in chunk))
    Path(path).write_text("\n".join(out) + "\n", encoding="utf-8")


_QUOTED = re.compile(r"^\s*(['\"])(.*?)(\1)?\s*$")


def read_lawgs(path: PathLike) -> tuple[str, list[LawgsObject]]:
    """Parse a LaWGS file into (title, objects); MeshFileError on any malformation."""
    lines = _read_text(path)
    if not lines or not lines[0].strip():
        raise MeshFileError(
            path, 1, "an empty first line" if lines else "an empty file", "a title line"
        )
    title = lines[0].strip().strip("'\"").strip()
    objects: list[LawgsObject] = []
    i = 1
    n_lines = len(lines)
    while True:
        while i < n_lines and not lines[i].strip():
            i += 1
        if i >= n_lines:
            break
        name_match = _QUOTED.match(lines[i])
        if not name_match:
            hint = (
                f" (more points than NLINE x NPNT of object '{objects[-1].name}'?)"
                if objects
                else ""
            )
            raise MeshFileError(
                path, i + 1, repr(lines[i].strip()), f"a quoted object name line{hint}"
            )
        name = name_match.group(2).strip()
        i += 1
        if i >= n_lines:
            raise MeshFileError(
                path, i + 1, "end of file", f"the header line of object '{name}' (14 values)"
            )
        header = lines[i].split()
        if len(header) != 14:
            raise MeshFileError(
                path,
                i + 1,
                f"{len(header)} values {lines[i].strip()!r}",
                "14 header values NOBJ NLINE NPNT ISYML RX RY RZ TX TY TZ XS YS ZS ISYMG",
            )
        try:
            ints = [int(float(header[k])) for k in (0, 1, 2, 3, 13)]
            reals = [float(v) for v in header[4:13]]
        except ValueError:
            raise MeshFileError(
                path, i + 1, f"non-numeric header {lines[i].strip()!r}", "14 numeric header values"
            ) from None
        _, nline, npnt, isyml, isymg = ints
        if nline < 1 or npnt < 1:
            raise MeshFileError(path, i + 1, f"NLINE={nline} NPNT={npnt}", "NLINE >= 1, NPNT >= 1")
        for flag_name, flag in (("ISYML", isyml), ("ISYMG", isymg)):
            if flag not in (0, 1, 2, 3):
                raise MeshFileError(path, i + 1, f"{flag_name}={flag}", f"{flag_name} in 0..3")
        if not all(math.isfinite(v) for v in reals):
            raise MeshFileError(path, i + 1, "non-finite header value", "finite RX..ZS")
        i += 1
        need = 3 * nline * npnt
        values: list[float] = []
        while len(values) < need:
            if i >= n_lines:
                raise MeshFileError(
                    path,
                    i + 1,
                    f"end of file after {len(values) // 3} of {need // 3} points",
                    f"{nline} x {npnt} points for object '{name}'",
                )
            text = lines[i]
            if _QUOTED.match(text):
                raise MeshFileError(
                    path,
                    i + 1,
                    f"object name line {text.strip()!r} after "
                    f"{len(values) // 3} of {need // 3} points",
                    f"{nline} x {npnt} points for object '{name}'",
                )
            tokens = text.split()
            try:
                row = [float(tok.replace("D", "E").replace("d", "e")) for tok in tokens]
            except ValueError:
                bad = next(t for t in tokens if not _is_number(t))
                raise MeshFileError(
                    path, i + 1, f"non-numeric value {bad!r}", "x y z coordinates"
                ) from None
            if not all(math.isfinite(v) for v in row):
                raise MeshFileError(path, i + 1, "a non-finite coordinate", "finite x y z")
            values.extend(row)
            if len(values) > need:
                raise MeshFileError(
                    path,
                    i + 1,
                    f"{len(values) - need} value(s) beyond the last point",
                    f"exactly {nline} x {npnt} points (x y z each) for object '{name}'",
                )
            i += 1
        pts = np.asarray(values, dtype=np.float64).reshape(nline, npnt, 3)
        objects.append(
            LawgsObject(
                name=name,
                points=pts,
                isyml=isyml,
                rotation_deg=(reals[0], reals[1], reals[2]),
                translation=(reals[3], reals[4], reals[5]),
                scale=(reals[6], reals[7], reals[8]),
                isymg=isymg,
            )
        )
    if not objects:
        raise MeshFileError(path, n_lines + 1, "end of file", "at least one LaWGS object")
    return title, objects


def _is_number(token: str) -> bool:
    try:
        float(token.replace("D", "E").replace("d", "e"))
    except ValueError:
        return False
    return True


def lawgs_to_mesh(
    objects: Sequence[LawgsObject],
    region_map: Mapping[str, str] | None = None,
    rel_tol: float = 1e-9,
) -> PanelMesh:
    """Triangulate LaWGS objects into one welded PanelMesh.

    Region of an object's panels: ``region_map[name]`` if given, else the object's name when it is a
    region name (case-insensitive, e.g. an object called 'upper'), else the normal rule of
    :func:`aga_studio.physics.mesh.regions_from_normals`.
    """
    lookup = {k.strip().lower(): v for k, v in (region_map or {}).items()}
    all_pts, all_tris, all_reg = [], [], []
    offset = 0
    for obj in objects:
        key = obj.name.strip().lower()
        region_name = lookup.get(key, key if key in REGIONS else None)
        code = -1 if region_name is None else REGIONS.index(region_name.strip().lower())
        for grid in obj.global_grids():
            nline, npnt = grid.shape[:2]
            if nline < 2 or npnt < 2:
                continue
            idx = np.arange(nline * npnt).reshape(nline, npnt) + offset
            a, b = idx[:-1, :-1], idx[:-1, 1:]
            c, d = idx[1:, 1:], idx[1:, :-1]
            tris = np.concatenate(
                [np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)]
            )
            all_pts.append(grid.reshape(-1, 3))
            all_tris.append(tris)
            all_reg.append(np.full(tris.shape[0], code, dtype=np.int64))
            offset += nline * npnt
    if not all_tris:
        raise ValueError("LaWGS objects contain no panels (every object needs NLINE, NPNT >= 2)")
    return _assemble(
        np.concatenate(all_pts), np.concatenate(all_tris), np.concatenate(all_reg), rel_tol
    )


def import_lawgs(
    path: PathLike, region_map: Mapping[str, str] | None = None, rel_tol: float = 1e-9
) -> PanelMesh:
    """Read a LaWGS file (symmetry, rotation, translation and scale applied) into a PanelMesh."""
    _, objects = read_lawgs(path)
    try:
        return lawgs_to_mesh(objects, region_map, rel_tol)
    except ValueError as exc:
        if isinstance(exc, MeshFileError):
            raise
        raise MeshFileError(path, 0, str(exc), "objects with at least 2 x 2 points") from None


def mesh_lawgs_objects(mesh: PanelMesh) -> list[LawgsObject]:
    """Any triangle mesh as LaWGS, one object per region present.

    Each triangle (a, b, c) becomes the contours (a, a), (a, b), (c, c) of a 2-point-wide object:
    the panel between (a, b) and (c, c) is the triangle and the panels joining consecutive triangles
    have zero area (readers drop them). Prefer structured grids where they exist (e.g.
    :meth:`aga_studio.physics.waverider.WaveriderShape.lawgs_objects`).
    """
    objects = []
    for code, name in enumerate(REGIONS):
        tri = mesh.faces[mesh.region == code]
        if tri.shape[0] == 0:
            continue
        v = mesh.vertices
        a, b, c = v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]]
        lines = np.stack([np.stack([a, a], 1), np.stack([a, b], 1), np.stack([c, c], 1)], 1)
        objects.append(LawgsObject(name, lines.reshape(-1, 2, 3)))
    return objects


# --------------------------------------------------------------------------------------------------
# STL
# --------------------------------------------------------------------------------------------------
_STL_RECORD = np.dtype([("normal", "<f4", (3,)), ("v", "<f4", (3, 3)), ("attr", "<u2")])


def write_stl(path: PathLike, mesh: PanelMesh, binary: bool = False, name: str = "aga") -> None:
    """Write STL. ASCII: one ``solid <region>`` per region present. Binary: the attribute word of
    each triangle holds its region code + 1 (0 means untagged)."""
    v = mesh.vertices
    if binary:
        rec = np.zeros(mesh.n_panels, dtype=_STL_RECORD)
        rec["normal"] = mesh.normals
        rec["v"] = v[mesh.faces]
        rec["attr"] = mesh.region.astype(np.uint16) + 1
        header = f"aga-studio binary STL {name}; attribute = region code + 1".encode()[:80]
        with open(path, "wb") as fh:
            fh.write(header.ljust(80, b" "))
            fh.write(np.uint32(mesh.n_panels).tobytes())
            fh.write(rec.tobytes())
        return
    out = []
    for code, region in enumerate(REGIONS):
        sel = np.flatnonzero(mesh.region == code)
        if sel.size == 0:
            continue
        out.append(f"solid {region}")
        tri = v[mesh.faces[sel]]
        nrm = mesh.normals[sel]
        for k in range(sel.size):  # text output: one formatted block per facet
            out.append(" facet normal {: .9e} {: .9e} {: .9e}".format(*nrm[k]))
            out.append("  outer loop")
            for p in tri[k]:
                out.append("   vertex {: .12e} {: .12e} {: .12e}".format(*p))
            out.append("  endloop")
            out.append(" endfacet")
        out.append(f"endsolid {region}")
    Path(path).write_text("\n".join(out) + "\n", encoding="utf-8")


def import_stl(path: PathLike, rel_tol: float = 1e-9) -> PanelMesh:
    """Read an ASCII or binary STL into a welded, outward PanelMesh.

    Regions: ASCII solids named after a region, binary attribute words 1..5 (as written by
    :func:`write_stl`), otherwise the normal rule. Facet normals in the file are ignored
    (recomputed from the vertex order).
    """
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise MeshFileError(path, 0, "no such file", "an existing STL file") from None
    except OSError as exc:
        raise MeshFileError(
            path, 0, f"unreadable file ({exc.strerror})", "a readable file"
        ) from None
    if _looks_binary(raw):
        return _import_stl_binary(path, raw, rel_tol)
    return _import_stl_ascii(path, raw, rel_tol)


def _looks_binary(raw: bytes) -> bool:
    """Binary if the size matches its triangle count (some binary headers start with 'solid'),
    ASCII if it starts with 'solid' or is text, else binary (then reported as truncated)."""
    if len(raw) >= 84:
        count = int(np.frombuffer(raw, dtype="<u4", count=1, offset=80)[0])
        if 84 + 50 * count == len(raw):
            return True
    if raw.lstrip()[:5].lower() == b"solid":
        return False
    sample = raw[:512]
    printable = sum(32 <= ch < 127 or ch in (9, 10, 13) for ch in sample)
    return len(raw) >= 84 and printable < 0.95 * max(len(sample), 1)


def _import_stl_binary(path: PathLike, raw: bytes, rel_tol: float) -> PanelMesh:
    if len(raw) < 84:
        raise MeshFileError(
            path,
            0,
            f"{len(raw)} bytes and no 'solid' header",
            "an ASCII STL or a binary STL of at least 84 bytes",
            unit="byte",
        )
    count = int(np.frombuffer(raw, dtype="<u4", count=1, offset=80)[0])
    expected = 84 + 50 * count
    if len(raw) != expected:
        record = min(count, max((len(raw) - 84) // 50 + 1, 1))
        raise MeshFileError(
            path,
            record,
            f"{len(raw)} bytes for {count} triangles (truncated at triangle {record})",
            f"84 + 50 x {count} = {expected} bytes",
            unit="record",
        )
    if count == 0:
        raise MeshFileError(path, 1, "0 triangles", "at least one triangle", unit="record")
    rec = np.frombuffer(raw, dtype=_STL_RECORD, count=count, offset=84)
    pts = rec["v"].astype(np.float64).reshape(-1, 3)
    finite = np.isfinite(pts).all(axis=1).reshape(-1, 3).all(axis=1)
    if not finite.all():
        k = int(np.flatnonzero(~finite)[0]) + 1
        raise MeshFileError(
            path, k, "a non-finite vertex coordinate", "finite x y z", unit="record"
        )
    attr = rec["attr"].astype(np.int64)
    region = np.where((attr >= 1) & (attr <= len(REGIONS)), attr - 1, -1)
    if np.any(region < 0):
        region[:] = -1  # attributes are not region tags (e.g. colours): use the rule everywhere
    tris = np.arange(3 * count).reshape(count, 3)
    return _assemble(pts, tris, region, rel_tol)


def _import_stl_ascii(path: PathLike, raw: bytes, rel_tol: float) -> PanelMesh:
    lines = raw.decode("utf-8", errors="replace").splitlines()
    pts: list[list[float]] = []
    regions: list[int] = []
    code = -1
    state = "solid"  # what the parser expects next: solid, facet, loop, vertex, endloop, endfacet
    n_vertex = 0
    for number, text in enumerate(lines, start=1):
        tok = text.split()
        if not tok:
            continue
        word = tok[0].lower()
        if state == "solid":
            if word != "solid":
                raise MeshFileError(path, number, repr(text.strip()), "'solid <name>'")
            name = tok[1].lower() if len(tok) > 1 else ""
            code = REGIONS.index(name) if name in REGIONS else -1
            state = "facet"
        elif state == "facet":
            if word == "endsolid":
                state = "solid"
            elif word == "facet":
                state = "loop"
            else:
                raise MeshFileError(
                    path, number, repr(text.strip()), "'facet normal nx ny nz' or 'endsolid'"
                )
        elif state == "loop":
            if word != "outer":
                raise MeshFileError(path, number, repr(text.strip()), "'outer loop'")
            state, n_vertex = "vertex", 0
        elif state == "vertex":
            if word == "endloop":
                raise MeshFileError(
                    path,
                    number,
                    f"'endloop' after {n_vertex} vertices",
                    "3 vertices per facet (triangles only)",
                )
            if word != "vertex" or len(tok) != 4:
                raise MeshFileError(path, number, repr(text.strip()), "'vertex x y z'")
            try:
                xyz = [float(t) for t in tok[1:]]
            except ValueError:
                raise MeshFileError(
                    path,
                    number,
                    f"non-numeric vertex {text.strip()!r}",
                    "'vertex x y z' with numbers",
                ) from None
            if not all(math.isfinite(c) for c in xyz):
                raise MeshFileError(path, number, "a non-finite coordinate", "finite x y z")
            pts.append(xyz)
            n_vertex += 1
            if n_vertex == 3:
                state = "endloop"
        elif state == "endloop":
            if word != "endloop":
                raise MeshFileError(
                    path, number, f"{text.strip()!r} after 3 vertices", "'endloop' (triangles only)"
                )
            state = "endfacet"
        elif state == "endfacet":
            if word != "endfacet":
                raise MeshFileError(path, number, repr(text.strip()), "'endfacet'")
            regions.append(code)
            state = "facet"
    if state != "solid":
        raise MeshFileError(
            path,
            len(lines) + 1,
            "end of file inside a solid",
            "'endfacet' / 'endsolid' (file truncated?)",
        )
    if not regions:
        raise MeshFileError(path, len(lines) + 1, "no facets", "at least one facet")
    points = np.asarray(pts, dtype=np.float64)
    tris = np.arange(points.shape[0]).reshape(-1, 3)
    return _assemble(points, tris, np.asarray(regions, dtype=np.int64), rel_tol)


# --------------------------------------------------------------------------------------------------
# VTK legacy (ParaView)
# --------------------------------------------------------------------------------------------------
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


# --------------------------------------------------------------------------------------------------
# Dispatch
# --------------------------------------------------------------------------------------------------
LAWGS_SUFFIXES = (".wgs", ".lawgs", ".lwgs")


def import_mesh(
    path: PathLike, region_map: Mapping[str, str] | None = None, rel_tol: float = 1e-9
) -> PanelMesh:
    """Read a LaWGS (.wgs, .lawgs, .lwgs) or STL (.stl) body into a PanelMesh."""
    suffix = Path(path).suffix.lower()
    if suffix in LAWGS_SUFFIXES:
        return import_lawgs(path, region_map, rel_tol)
    if suffix == ".stl":
        return import_stl(path, rel_tol)
    raise MeshFileError(
        path,
        0,
        f"file extension {suffix or '(none)'!r}",
        f"one of {', '.join(LAWGS_SUFFIXES)}, .stl",
    )
