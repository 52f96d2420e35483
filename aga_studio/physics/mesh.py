"""Region-tagged triangle panel mesh of a closed body, with the derived arrays panel methods need.

Frame (shared by all of aga_studio.physics): x downstream from the nose (freestream along +x at zero
angle of attack), y spanwise, z up. SI units: metres, square metres, cubic metres.

A :class:`PanelMesh` is immutable. Its derived arrays (outward unit normals, centroids, areas) are
computed once on construction; volume and areas are cached on first use.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

#: Region names; ``PanelMesh.region`` holds the index into this tuple (int8).
REGIONS: tuple[str, ...] = ("nose", "leading_edge", "lower", "upper", "base")
NOSE, LEADING_EDGE, LOWER, UPPER, BASE = range(len(REGIONS))


def region_code(name: str) -> int:
    """Index of a region name in :data:`REGIONS` (case-insensitive); ValueError if unknown."""
    key = name.strip().lower()
    if key not in REGIONS:
        raise ValueError(f"unknown region {name!r}; expected one of {', '.join(REGIONS)}")
    return REGIONS.index(key)


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def triangle_geometry(
    vertices: np.ndarray, faces: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit normals (right-hand rule on the vertex order), centroids and areas of triangles.

    A zero-area triangle gets a zero normal rather than NaN. Computed in float64, in one compiled
    pass (aga_studio.physics.mesh_kernel; numba is imported on the first call).
    """
    from .mesh_kernel import triangle_geometry_compiled

    vertices = np.ascontiguousarray(vertices, dtype=np.float64)
    faces = np.ascontiguousarray(faces, dtype=np.intp)
    n_faces = faces.shape[0]
    normals, centroids, areas = np.empty((n_faces, 3)), np.empty((n_faces, 3)), np.empty(n_faces)
    if n_faces:
        triangle_geometry_compiled(vertices, faces, normals, centroids, areas)
    return normals, centroids, areas


def regions_from_normals(
    normals: np.ndarray,
    centroids: np.ndarray,
    *,
    tilt_deg: float = 45.0,
    side_deg: float = 45.0,
    base_deg: float = 10.0,
    nose_fraction: float = 0.02,
) -> np.ndarray:
    """Region codes for an imported body from each panel's outward normal (rule documented here).

    - ``base``: the normal is within ``base_deg`` of +x (a panel facing straight downstream);
    - ``nose`` / ``leading_edge``: panels tilted at least ``tilt_deg`` to the flow (local incidence
      asin(-n_x) >= tilt_deg, the "highly tilted panels" the paper computes with modified
      Newtonian theory), and non-leeward panels facing sideways (|n_z| < sin(side_deg), n_x <= 0:
      the rounded edge of a highly swept wing); those whose centroid is within ``nose_fraction`` of
      the body length from its most upstream point are ``nose``, the others ``leading_edge``;
    - otherwise ``lower`` if n_z < 0, else ``upper``.
    """
    nx, nz = normals[:, 0], normals[:, 2]
    x = centroids[:, 0]
    length = float(np.ptp(x)) if x.size else 0.0
    code = np.where(nz < 0.0, LOWER, UPPER).astype(np.int8)
    tilted = (-nx >= np.sin(np.radians(tilt_deg))) | (
        (np.abs(nz) < np.sin(np.radians(side_deg))) & (nx <= 0.0)
    )
    near_front = x <= (x.min() if x.size else 0.0) + nose_fraction * length
    code[tilted] = LEADING_EDGE
    code[tilted & near_front] = NOSE
    code[nx >= np.cos(np.radians(base_deg))] = BASE
    return code


def sweep_from_normals(normals: np.ndarray, region: np.ndarray) -> np.ndarray:
    """Sweep estimate for imported bodies, degrees: acos(-n_x) on nose/leading-edge panels, else 0.

    On a swept cylinder the most windward panel has -n_x = cos(Lambda), so this is exact on the
    stagnation line and an overestimate away from it.
    """
    lam = np.degrees(np.arccos(np.clip(-normals[:, 0], 0.0, 1.0)))
    return np.where((region == NOSE) | (region == LEADING_EDGE), lam, 0.0)


def running_length_from_front(
    centroids: np.ndarray, vertices: np.ndarray, n_bins: int = 64
) -> np.ndarray:
    """Running length for imported bodies: x of the centroid minus the most upstream vertex x in the
    same spanwise (y) bin; >= 0 and finite."""
    if centroids.shape[0] == 0:
        return np.zeros(0)
    y_lo, y_hi = float(vertices[:, 1].min()), float(vertices[:, 1].max())
    span = max(y_hi - y_lo, 1e-300)
    edges = np.linspace(y_lo, y_lo + span, n_bins + 1)
    vbin = np.clip(np.searchsorted(edges, vertices[:, 1], side="right") - 1, 0, n_bins - 1)
    x_front = np.full(n_bins, np.inf)
    np.minimum.at(x_front, vbin, vertices[:, 0])
    # bins without vertices take the global front
    x_front[~np.isfinite(x_front)] = vertices[:, 0].min()
    cbin = np.clip(np.searchsorted(edges, centroids[:, 1], side="right") - 1, 0, n_bins - 1)
    return np.maximum(centroids[:, 0] - x_front[cbin], 0.0)


@dataclass(frozen=True, eq=False)
class WatertightReport:
    """Closure diagnostics of a triangle mesh."""

    boundary_edges: int  # undirected edges used by one face only
    nonmanifold_edges: int  # undirected edges used by three or more faces
    misoriented_edges: int  # edges whose two faces traverse them in the same direction
    closure: float  # |sum(n A)| / sum(A); 0 for a closed surface

    @property
    def watertight(self) -> bool:
        return (
            self.boundary_edges == 0
            and self.nonmanifold_edges == 0
            and self.misoriented_edges == 0
            and self.closure < 1e-9
        )


@dataclass(frozen=True, eq=False)
class PanelMesh:
    """Closed triangle mesh with outward orientation and per-panel tags.

    Fields
    ------
    vertices : (V, 3) float64, m.
    faces : (F, 3) int64 vertex indices; counter-clockwise seen from outside (right-hand rule gives
        the outward normal).
    region : (F,) int8 index into :data:`REGIONS`. Default: :func:`regions_from_normals`.
    sweep_deg : (F,) leading-edge sweep angle Lambda, degrees: the angle between the leading edge
        and the plane normal to the freestream (sin Lambda = component of the unit leading-edge
        tangent along +x). Meaningful on ``leading_edge`` panels only; 0 on all other panels (the
        nose is a stagnation region). Never NaN. Default: :func:`sweep_from_normals`.
    running_length_m : (F,) distance along +x from the leading edge (or nose) at the panel's
        spanwise station to its centroid, m, >= 0 (used for flat-plate heating and skin friction).
        Default: :func:`running_length_from_front`.

    Derived on construction: normals (F, 3) unit outward, centroids (F, 3) m, areas (F,) m^2.
    """

    vertices: np.ndarray
    faces: np.ndarray
    # None (the default) derives the tags on construction; afterwards each is an array
    region: np.ndarray = None  # type: ignore[assignment]
    sweep_deg: np.ndarray = None  # type: ignore[assignment]
    running_length_m: np.ndarray = None  # type: ignore[assignment]
    normals: np.ndarray = field(init=False, repr=False)
    centroids: np.ndarray = field(init=False, repr=False)
    areas: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        v = np.ascontiguousarray(self.vertices, dtype=np.float64)
        f = np.ascontiguousarray(self.faces, dtype=np.int64)
        if v.ndim != 2 or v.shape[1] != 3:
            raise ValueError(f"vertices must have shape (V, 3), got {v.shape}")
        if f.ndim != 2 or f.shape[1] != 3:
            raise ValueError(f"faces must have shape (F, 3), got {f.shape}")
        if not np.all(np.isfinite(v)):
            raise ValueError("vertices contain non-finite coordinates")
        if f.size and (f.min() < 0 or f.max() >= v.shape[0]):
            raise ValueError("faces reference vertices out of range")
        normals, centroids, areas = triangle_geometry(v, f)
        n_f = f.shape[0]
        region = (
            regions_from_normals(normals, centroids)
            if self.region is None
            else np.asarray(self.region, dtype=np.int8).copy()
        )
        if region.shape != (n_f,) or (n_f and (region.min() < 0 or region.max() >= len(REGIONS))):
            raise ValueError(f"region must be (F,) codes in 0..{len(REGIONS) - 1}")
        sweep = (
            sweep_from_normals(normals, region)
            if self.sweep_deg is None
            else np.asarray(self.sweep_deg, dtype=np.float64).copy()
        )
        run = (
            running_length_from_front(centroids, v)
            if self.running_length_m is None
            else np.asarray(self.running_length_m, dtype=np.float64).copy()
        )
        for name, arr in (("sweep_deg", sweep), ("running_length_m", run)):
            if arr.shape != (n_f,) or not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} must be a finite (F,) array")
        arrays: tuple[tuple[str, np.ndarray], ...] = (
            ("vertices", v),
            ("faces", f),
            ("region", region),
            ("sweep_deg", sweep),
            ("running_length_m", run),
            ("normals", normals),
            ("centroids", centroids),
            ("areas", areas),
        )
        for name, arr in arrays:
            object.__setattr__(self, name, _readonly(arr))

    @classmethod
    def _from_trusted(
        cls,
        vertices: np.ndarray,
        faces: np.ndarray,
        region: np.ndarray,
        sweep_deg: np.ndarray,
        running_length_m: np.ndarray,
        normals: np.ndarray,
        centroids: np.ndarray,
        areas: np.ndarray,
    ) -> PanelMesh:
        """Construct from arrays a generator has already built consistently (skips validation and
        the recomputation of normals/centroids/areas; for hot paths inside aga_studio.physics)."""
        self = object.__new__(cls)
        for name, arr in (
            ("vertices", vertices),
            ("faces", faces),
            ("region", region),
            ("sweep_deg", sweep_deg),
            ("running_length_m", running_length_m),
            ("normals", normals),
            ("centroids", centroids),
            ("areas", areas),
        ):
            object.__setattr__(self, name, _readonly(arr))
        return self

    # --- sizes -----------------------------------------------------------------------------------
    @property
    def n_panels(self) -> int:
        return int(self.faces.shape[0])

    @property
    def n_vertices(self) -> int:
        return int(self.vertices.shape[0])

    def mask(self, name: str) -> np.ndarray:
        """Boolean (F,) mask of the panels of one region."""
        return np.asarray(self.region == region_code(name))

    def region_counts(self) -> dict[str, int]:
        counts = np.bincount(self.region, minlength=len(REGIONS))
        return {name: int(c) for name, c in zip(REGIONS, counts, strict=True)}

    # --- integral quantities ---------------------------------------------------------------------
    @cached_property
    def _integrals(self) -> tuple[float, float, float, float]:
        """(volume, surface, base and planform areas), in one compiled pass over the panels."""
        from .mesh_kernel import mesh_integrals_compiled

        out = np.zeros(4)
        if self.n_panels:
            floats = (np.ascontiguousarray(a, dtype=np.float64)
                      for a in (self.centroids, self.normals, self.areas))
            mesh_integrals_compiled(*floats, np.ascontiguousarray(self.region, dtype=np.int8),
                                    BASE, out)
        return float(out[0]), float(out[1]), float(out[2]), float(out[3])

    @property
    def volume_m3(self) -> float:
        """Enclosed volume by the divergence theorem: V = (1/3) sum (c . n) A over the panels
        (exact for a closed triangulated surface; equals (1/6) sum p0 . (p1 x p2))."""
        return self._integrals[0]

    @property
    def surface_area_m2(self) -> float:
        return self._integrals[1]

    @property
    def base_area_m2(self) -> float:
        return self._integrals[2]

    @property
    def wetted_area_m2(self) -> float:
        """All panels except the base."""
        return self._integrals[1] - self._integrals[2]

    @property
    def planform_area_m2(self) -> float:
        """Area of the body's projection on the x-y plane: (1/2) sum |n_z| A.

        Exact for bodies that every vertical line crosses at most twice (waveriders and most
        lifting bodies), since the upward- and downward-facing panels then each cover the shadow
        once.
        """
        return self._integrals[3]

    # --- closure checks --------------------------------------------------------------------------
    def watertight_report(self) -> WatertightReport:
        """Edge-sharing and closure diagnostics (not computed on construction: sorts all edges)."""
        f = self.faces
        directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
        lo = directed.min(axis=1)
        hi = directed.max(axis=1)
        key = lo * np.int64(self.n_vertices) + hi
        forward = (directed[:, 0] == lo).astype(np.int64)
        order = np.argsort(key, kind="stable")
        key_s = key[order]
        _, start, counts = np.unique(key_s, return_index=True, return_counts=True)
        # the two faces sharing an edge must traverse it in opposite directions
        fwd_sum = np.add.reduceat(forward[order], start) if start.size else np.zeros(0, np.int64)
        pairs = counts == 2
        vec = (self.normals * self.areas[:, None]).sum(axis=0)
        total = float(self.areas.sum())
        return WatertightReport(
            boundary_edges=int(np.count_nonzero(counts == 1)),
            nonmanifold_edges=int(np.count_nonzero(counts > 2)),
            misoriented_edges=int(np.count_nonzero(pairs & (fwd_sum != 1))),
            closure=float(np.linalg.norm(vec) / total) if total > 0 else 0.0,
        )

    def is_watertight(self) -> bool:
        """Every edge shared by exactly two faces with opposite orientation, and sum(n A) ~ 0."""
        return self.watertight_report().watertight

    def with_tags(
        self,
        region: np.ndarray | None = None,
        sweep_deg: np.ndarray | None = None,
        running_length_m: np.ndarray | None = None,
    ) -> PanelMesh:
        """Copy with some per-panel tags replaced (geometry unchanged)."""
        return PanelMesh(
            self.vertices,
            self.faces,
            self.region if region is None else region,
            self.sweep_deg if sweep_deg is None else sweep_deg,
            self.running_length_m if running_length_m is None else running_length_m,
        )
