"""Compiled (numba) panel geometry of :mod:`aga_studio.physics.mesh`: the triangles' normals,
centroids and areas (:func:`~aga_studio.physics.mesh.triangle_geometry`: one pass, the same
formulas in the same order as the numpy code it replaced, which tests/physics/
waverider_reference.py keeps; the two agree bit for bit; 6x faster on the default waverider
mesh), and a mesh's integral quantities in one pass (PanelMesh.volume_m3 and the areas)."""

from __future__ import annotations

import math

import numba

from .compiled import compile_cached

_SIGNATURE = numba.void(
    numba.types.Array(numba.float64, 2, "C", readonly=True),  # vertices (V, 3)
    numba.types.Array(numba.intp, 2, "C", readonly=True),  # faces (F, 3)
    numba.types.Array(numba.float64, 2, "C"),  # out: unit normals (F, 3)
    numba.types.Array(numba.float64, 2, "C"),  # out: centroids (F, 3)
    numba.types.Array(numba.float64, 1, "C"),  # out: areas (F,)
)


def _triangle_geometry(vertices, faces, normals, centroids, areas):
    third = 1.0 / 3.0
    for k in range(faces.shape[0]):
        a, b, c = faces[k, 0], faces[k, 1], faces[k, 2]
        p0x, p0y, p0z = vertices[a, 0], vertices[a, 1], vertices[a, 2]
        p1x, p1y, p1z = vertices[b, 0], vertices[b, 1], vertices[b, 2]
        p2x, p2y, p2z = vertices[c, 0], vertices[c, 1], vertices[c, 2]
        centroids[k, 0] = (p0x + p1x + p2x) * third
        centroids[k, 1] = (p0y + p1y + p2y) * third
        centroids[k, 2] = (p0z + p1z + p2z) * third
        ax, ay, az = p1x - p0x, p1y - p0y, p1z - p0z
        bx, by, bz = p2x - p0x, p2y - p0y, p2z - p0z
        cx = ay * bz - az * by
        cy = az * bx - ax * bz
        cz = ax * by - ay * bx
        # |cross|^2 summed (x + z) + y: the order of the einsum the reference uses
        twice_area = math.sqrt(cx * cx + cz * cz + cy * cy)
        safe = twice_area if twice_area > 0.0 else 1.0  # zero area: a zero normal, not NaN
        normals[k, 0] = cx / safe
        normals[k, 1] = cy / safe
        normals[k, 2] = cz / safe
        areas[k] = 0.5 * twice_area


triangle_geometry_compiled = compile_cached(_SIGNATURE, _triangle_geometry)

_INTEGRALS_SIGNATURE = numba.void(
    numba.types.Array(numba.float64, 2, "C", readonly=True),  # centroids (F, 3)
    numba.types.Array(numba.float64, 2, "C", readonly=True),  # unit normals (F, 3)
    numba.types.Array(numba.float64, 1, "C", readonly=True),  # areas (F,)
    numba.types.Array(numba.int8, 1, "C", readonly=True),  # region codes (F,)
    numba.int64,  # the base's region code
    numba.types.Array(numba.float64, 1, "C"),  # out: volume, surface, base, planform areas
)


def _mesh_integrals(centroids, normals, areas, region, base_code, out):
    """Sums in blocks of 1024 panels, the blocks then summed: an error nearer numpy's pairwise
    sums than one running sum over 10^4 panels."""
    volume = surface = base = planform = 0.0
    n = areas.shape[0]
    for start in range(0, n, 1024):
        v = s = b = p = 0.0
        for k in range(start, min(start + 1024, n)):
            area = areas[k]
            flux = (centroids[k, 0] * normals[k, 0] + centroids[k, 2] * normals[k, 2]
                    + centroids[k, 1] * normals[k, 1])
            v += flux * area
            s += area
            b += area if region[k] == base_code else 0.0
            p += abs(normals[k, 2] * area)
        volume += v
        surface += s
        base += b
        planform += p
    out[0] = volume / 3.0
    out[1] = surface
    out[2] = base
    out[3] = 0.5 * planform


mesh_integrals_compiled = compile_cached(_INTEGRALS_SIGNATURE, _mesh_integrals)
