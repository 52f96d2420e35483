"""What every mesh reader shares: the one-line MeshFileError, reading text files, welding, and
assembly into a checked, outward PanelMesh.

A body read from a file must be a closed surface the panel method and the volume can trust:
finite coordinates, no degenerate (zero-area) facet, watertight (every edge shared by exactly two
facets) and consistently oriented (each shared edge traversed once in each direction). trimesh
(a well-kept mesh library) answers the last two; the facet a failure is found at is named.
"""

from __future__ import annotations

import os

import numpy as np

from ..mesh import PanelMesh, regions_from_normals, triangle_geometry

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


