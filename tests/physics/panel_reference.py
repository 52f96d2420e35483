"""The reference of the panel method's tests and benchmark: a straightforward per-panel, per-angle
Python loop of the same method (same resampled lookup, same formulas, scalar arithmetic). It is the
oracle the vectorized aga_studio.physics.aerodynamics.panel_aerodynamics is checked against, not a
product path. Slow."""

from __future__ import annotations

import math

import numpy as np

from aga_studio.physics.aerodynamics import (
    AeroCoefficients,
    PanelMethodOptions,
    incidence_lookup,
    running_length,
)
from aga_studio.physics.aerodynamics.panel import (
    _alpha_array,
    _coefficients,
    _reference_geometry,
)
from aga_studio.physics.gas.tables import FlowTables
from aga_studio.physics.mesh import PanelMesh


def _scalar_lookup(lookup):
    """(C_p, T_e) of one float s = sin(theta), the same interpolation as IncidenceLookup."""
    cp0, cps = lookup.cp0.tolist(), lookup.cp_slope.tolist()
    te0, tes = lookup.te0.tolist(), lookup.te_slope.tolist()

    def at(s: float) -> tuple[float, float]:
        x = (s - lookup.s0) * lookup.inv_ds
        i = min(max(int(x), 0), lookup.n_intervals - 1)
        f = x - i
        return cp0[i] + cps[i] * f, te0[i] + tes[i] * f

    return at


def panel_aerodynamics_loop(
    mesh: PanelMesh,
    tables: FlowTables,
    alpha_rad,
    options: PanelMethodOptions | None = None,
    *,
    reference_area_m2: float | None = None,
    reference_length_m: float | None = None,
    moment_reference_m: tuple[float, float, float] | None = None,
) -> AeroCoefficients:
    """Straightforward per-panel, per-angle Python loop of the same method (same lookup, same
    formulas, scalar arithmetic): the reference for tests and the benchmark. Slow."""
    options = options or PanelMethodOptions()
    options.validate()
    alpha = _alpha_array(alpha_rad)
    s_ref, c_ref, r_ref = _reference_geometry(
        mesh, reference_area_m2, reference_length_m, moment_reference_m
    )
    methods = options.region_methods()
    walls = options.region_wall_temperatures()
    lookup = _scalar_lookup(incidence_lookup(tables))
    fs = tables.freestream
    cp_max = tables.cp_max
    cp_base = (options.base_pressure_ratio - 1.0) * fs.p / fs.q
    normals = mesh.normals.tolist()
    centroids = mesh.centroids.tolist()
    areas = mesh.areas.tolist()
    regions = mesh.region.tolist()
    runs = running_length(mesh, options).tolist()
    out = {k: np.zeros(alpha.shape) for k in ("cxp", "czp", "myp", "cxf", "czf", "myf")}
    for ia, a in enumerate(alpha.tolist()):
        v = (math.cos(a), 0.0, math.sin(a))
        sums = [0.0] * 6
        for f in range(len(areas)):
            n = normals[f]
            area = areas[f]
            reg = regions[f]
            method = methods[reg]
            s = -(v[0] * n[0] + v[1] * n[1] + v[2] * n[2])
            s = min(max(s, -1.0), 1.0)
            if s > 0.0:
                cp, te = lookup(s)
                if method != "tangent_wedge":
                    cp = cp_max * s * s
            elif method == "base":
                cp, te = cp_base, fs.t
            elif options.leeward_method == "newtonian":
                cp, te = 0.0, fs.t
            else:
                cp, te = lookup(s)
            d = [centroids[f][i] - r_ref[i] for i in range(3)]
            fx, fz = -cp * area * n[0], -cp * area * n[2]
            sums[0] += fx
            sums[1] += fz
            sums[2] += d[2] * fx - d[0] * fz
            if not options.friction:
                continue
            # friction direction -(V x n) x n
            vxn = (v[1] * n[2] - v[2] * n[1], v[2] * n[0] - v[0] * n[2], v[0] * n[1] - v[1] * n[0])
            t = (
                -(vxn[1] * n[2] - vxn[2] * n[1]),
                -(vxn[2] * n[0] - vxn[0] * n[2]),
                -(vxn[0] * n[1] - vxn[1] * n[0]),
            )
            t_norm = math.sqrt(t[0] ** 2 + t[1] ** 2 + t[2] ** 2)
            if t_norm <= 1e-12:
                continue
            x = runs[f]
            re_x = fs.rho * fs.velocity * x / fs.mu
            t_ref = te if options.chapman_rubesin == "edge" else fs.t
            chapman = (walls[reg] / t_ref) ** (options.omega - 1.0) if t_ref > 0.0 else 0.0
            p_ratio = max(1.0 + cp * fs.q / fs.p, 0.0)
            cf = 0.664 * math.sqrt(chapman * p_ratio) / math.sqrt(re_x)
            ffx, ffz = cf * area * t[0] / t_norm, cf * area * t[2] / t_norm
            sums[3] += ffx
            sums[4] += ffz
            sums[5] += d[2] * ffx - d[0] * ffz
        for key, value in zip(out, sums, strict=True):
            out[key][ia] = value
    return _coefficients(alpha, (out["cxp"], out["czp"], out["myp"]),
                         (out["cxf"], out["czf"], out["myf"]), s_ref, c_ref, r_ref)

