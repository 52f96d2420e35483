"""Compiled (numba) panel kernel of :func:`~aga_studio.physics.aerodynamics.panel_aerodynamics`:
the same method, formulas and resampled lookup as the numpy path of panel.py (whose module
docstring is the specification, and which is this kernel's oracle in the tests), fused into a
few passes over a block of panels per angle. Every option of PanelMethodOptions is supported.

What it computes: for each angle, the body-axis sums / q_inf of the pressure part (F_x, F_z, M_y)
and of the friction part: the quantities the numpy path hands to ``_coefficients``. They differ
from the numpy path's only by the order of the additions and a few roundings (x^(1/4) is taken
as sqrt(sqrt(x)), and 1/cos theta inside the friction's square root).

How: the panels are taken in blocks of BLOCK_PANELS. A block's per-panel constants (area-weighted
normal components and moment arm, friction weights with 0.664 / sqrt(Re_x) folded in, the
region's method, wall temperature and leeward override) are derived from the mesh arrays into a
small scratch buffer that stays in L1 cache while every angle sweeps the block, so the cost per
panel-angle does not grow with the mesh, and a new mesh needs no separate setup step (the
evaluator computes one polar per design, each on a new mesh). Per angle, a block is swept in
five short loops (incidence and lookup interval; the table gathers; each panel's pressure rule
and the pressure sums; the Chapman-Rubesin factor; the friction sums): only the gathers stay
scalar, the other loops are branch-free and vectorize (1.6x the single fused loop, whose
data-dependent branches also mispredicted on real designs). The lookup's per-interval arrays are
the numpy path's too, interleaved (IncidenceLookup.intervals: one cache line per gather, 7 %).

Compilation: one explicit signature, compiled when this module is first imported (about 1.3 s)
and cached on disk (aga_studio.physics.compiled). :func:`warm_up` runs it once (importing this
module compiles or loads it): call it in a parent process before it forks workers. Importing
numba alone takes about 0.25 s, so panel.py imports this module only when the compiled path is
asked for.
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

from ..compiled import compile_cached
from ..gas.tables import FlowTables
from ..mesh import LEADING_EDGE, NOSE, PanelMesh
from .lookup import incidence_lookup

#: Panels per block: the block's 13 constants and 6 per-angle values per panel take 38 KiB, inside
#: a 48 KiB L1 data cache.
BLOCK_PANELS = 256

#: Pressure rule of a panel facing the flow (panel.py's method codes).
_NEWTONIAN, _TANGENT_WEDGE, _BASE = range(3)
_NOSE_CODE, _LEADING_EDGE_CODE = NOSE, LEADING_EDGE
#: How the Chapman-Rubesin power (T_ref / T_w)^(1 - omega) is evaluated per panel-angle.
_POWER_GENERAL, _POWER_QUARTER, _POWER_HALF, _POWER_ONE = range(4)
#: Columns of the sums polar_sums returns, each / q_inf, body axes (N/Pa = m^2; M_y in m^3).
SUM_COLUMNS = ("fx_pressure", "fz_pressure", "my_pressure", "fx_friction", "fz_friction",
               "my_friction")

_f8_1d = numba.types.Array(numba.float64, 1, "C", readonly=True)
_f8_2d = numba.types.Array(numba.float64, 2, "C", readonly=True)
_i1_1d = numba.types.Array(numba.int8, 1, "C", readonly=True)
_SIGNATURE = numba.void(
    _f8_2d, _f8_2d, _f8_1d, _i1_1d, _f8_1d,  # mesh: normals, centroids, areas, region, run
    _f8_1d, _f8_1d,  # cos alpha, sin alpha
    _i1_1d, _f8_1d, _f8_1d,  # per region: method, 1 / T_wall, freestream Chapman factor
    _f8_2d, numba.float64, numba.float64, numba.int64,  # lookup: (intervals, 4), s0, 1/ds, n
    numba.float64, numba.float64, numba.float64, numba.float64,  # cp_max, cp_base, T_inf, q/p
    numba.float64, numba.float64, numba.int64,  # 0.664 sqrt(mu/(rho V)), 1 - omega, power code
    numba.float64, numba.float64, numba.float64, numba.float64,  # r_ref x, z; x_front; min run
    numba.boolean, numba.boolean, numba.boolean, numba.boolean,  # friction, leeward Newtonian,
    # Chapman-Rubesin edge form, nose / leading-edge running length from the nose
    numba.types.Array(numba.float64, 2, "C"),  # out (A, 6)
)


def _polar_sums(normals, centroids, areas, region, run_mesh, cos_a, sin_a,
                region_method, region_inv_wall, region_chapman_fs,
                intervals, s0, inv_ds, n_intervals,
                cp_max, cp_base, t_inf, q_over_p, kf_scale, power, power_code,
                x_ref, z_ref, x_front, min_run,
                friction, leeward_newtonian, chapman_edge, edge_from_nose, out):
    n_panels = areas.shape[0]
    n_angles = cos_a.shape[0]
    out[:, :] = 0.0
    # block scratch: one row per per-panel constant
    nx = np.empty(BLOCK_PANELS)
    nz = np.empty(BLOCK_PANELS)
    wx = np.empty(BLOCK_PANELS)  # n_x A
    wz = np.empty(BLOCK_PANELS)  # n_z A
    wm = np.empty(BLOCK_PANELS)  # (d x n)_y A
    newton = np.empty(BLOCK_PANELS, dtype=np.bool_)  # Newtonian where the panel faces the flow
    lee_fixed = np.empty(BLOCK_PANELS, dtype=np.bool_)  # wake / shadow: fixed cp, T_e = T_inf
    lee_cp = np.empty(BLOCK_PANELS)
    wall = np.empty(BLOCK_PANELS)  # 1 / T_w (edge form) or the freestream Chapman factor
    ka = np.empty(BLOCK_PANELS)  # k_f A
    kadz = np.empty(BLOCK_PANELS)
    kadx = np.empty(BLOCK_PANELS)
    kanx = np.empty(BLOCK_PANELS)
    kanz = np.empty(BLOCK_PANELS)
    kam = np.empty(BLOCK_PANELS)
    # per angle: s = sin(theta), lookup interval and fraction, C_p, T_e, Chapman factor
    s_of = np.empty(BLOCK_PANELS)
    interval = np.empty(BLOCK_PANELS, dtype=np.int32)
    frac = np.empty(BLOCK_PANELS)
    cp_of = np.empty(BLOCK_PANELS)
    te_of = np.full(BLOCK_PANELS, t_inf)  # stays T_inf without friction (no gathers)
    chapman = np.empty(BLOCK_PANELS)
    # per region: Newtonian where facing the flow; fixed leeward C_p (wake or Newtonian
    # shadow, T_e = T_inf there) and its value; running length from the nose; friction's wall
    # factor
    region_newton = np.empty(region_method.size, dtype=np.bool_)
    region_fixed = np.empty(region_method.size, dtype=np.bool_)
    region_lee_cp = np.empty(region_method.size)
    region_from_nose = np.empty(region_method.size, dtype=np.bool_)
    for r in range(region_method.size):
        region_newton[r] = region_method[r] != _TANGENT_WEDGE
        region_fixed[r] = region_method[r] == _BASE or leeward_newtonian
        region_lee_cp[r] = cp_base if region_method[r] == _BASE else 0.0
        region_from_nose[r] = edge_from_nose and (r == _NOSE_CODE or r == _LEADING_EDGE_CODE)
    region_wall = region_inv_wall if chapman_edge else region_chapman_fs
    for start in range(0, n_panels, BLOCK_PANELS):
        nb = min(BLOCK_PANELS, n_panels - start)
        # the block's constants (some 5 ns per panel, the fixed cost of a call: about half an
        # angle of a polar with friction)
        for j in range(nb):
            p = start + j
            area = areas[p]
            n_x = normals[p, 0]
            n_z = normals[p, 2]
            arm = (centroids[p, 2] - z_ref) * n_x - (centroids[p, 0] - x_ref) * n_z
            nx[j] = n_x
            nz[j] = n_z
            wx[j] = n_x * area
            wz[j] = n_z * area
            wm[j] = arm * area
            reg = region[p]
            newton[j] = region_newton[reg]
            lee_fixed[j] = region_fixed[reg]
            lee_cp[j] = region_lee_cp[reg]
        if friction:
            for j in range(nb):
                p = start + j
                reg = region[p]
                x_c = centroids[p, 0]
                run = run_mesh[p]
                run = max(run, x_c - x_front) if region_from_nose[reg] else run
                k_a = kf_scale / math.sqrt(max(run, min_run)) * areas[p]
                dx = x_c - x_ref
                dz = centroids[p, 2] - z_ref
                n_x = normals[p, 0]
                n_z = normals[p, 2]
                ka[j] = k_a
                kadz[j] = k_a * dz
                kadx[j] = k_a * dx
                kanx[j] = k_a * n_x
                kanz[j] = k_a * n_z
                kam[j] = k_a * (dz * n_x - dx * n_z)
                wall[j] = region_wall[reg]
        for a in range(n_angles):
            ca = cos_a[a]
            sa = sin_a[a]
            # (1) s = sin(theta) and the lookup interval of every panel
            for j in range(nb):
                s = -ca * nx[j] - sa * nz[j]
                s = min(max(s, -1.0), 1.0)
                x = (s - s0) * inv_ds
                i = min(max(int(x), 0), n_intervals - 1)
                s_of[j] = s
                interval[j] = i
                frac[j] = x - i
            # (2) the table gathers, alone in their loop: the other loops then vectorize
            if friction:
                for j in range(nb):
                    i = interval[j]
                    cp_of[j] = intervals[i, 1] * frac[j] + intervals[i, 0]
                    te_of[j] = intervals[i, 3] * frac[j] + intervals[i, 2]
            else:
                for j in range(nb):
                    i = interval[j]
                    cp_of[j] = intervals[i, 1] * frac[j] + intervals[i, 0]
            # (3) each panel's rule (T_e = T_inf where a fixed leeward C_p holds), the pressure sums
            px = 0.0
            pz = 0.0
            pm = 0.0
            for j in range(nb):
                s = s_of[j]
                cp_table = cp_of[j]
                windward = s > 0.0
                cp_windward = cp_max * s * s if newton[j] else cp_table
                cp_leeward = lee_cp[j] if lee_fixed[j] else cp_table
                cp = cp_windward if windward else cp_leeward
                px += cp * wx[j]
                pz += cp * wz[j]
                pm += cp * wm[j]
                # stores after the loads: their order lets this loop vectorize
                cp_of[j] = cp
                te_of[j] = t_inf if lee_fixed[j] and not windward else te_of[j]
            out[a, 0] -= px
            out[a, 1] -= pz
            out[a, 2] -= pm
            if not friction:
                continue
            # (4) the Chapman-Rubesin factor C = (T_e / T_w)^(1 - omega), one loop per form
            if not chapman_edge:
                for j in range(nb):
                    chapman[j] = wall[j]
            elif power_code == _POWER_QUARTER:  # the default omega = 0.75
                for j in range(nb):
                    chapman[j] = math.sqrt(math.sqrt(te_of[j] * wall[j]))
            elif power_code == _POWER_HALF:
                for j in range(nb):
                    chapman[j] = math.sqrt(te_of[j] * wall[j])
            elif power_code == _POWER_ONE:
                for j in range(nb):
                    chapman[j] = 1.0
            else:
                for j in range(nb):
                    chapman[j] = (te_of[j] * wall[j]) ** power
            # (5) the friction sums: C_f / (k_f cos theta) = sqrt(C p_e/p_inf) / cos theta
            g0 = 0.0
            g1 = 0.0
            g2 = 0.0
            h0 = 0.0
            h1 = 0.0
            h2 = 0.0
            for j in range(nb):
                s = s_of[j]
                pe = max(cp_of[j] * q_over_p + 1.0, 0.0)
                cos2 = 1.0 - s * s
                u = math.sqrt(chapman[j] * pe / cos2) if cos2 > 1e-24 else 0.0
                v = u * s
                g0 += u * ka[j]
                g1 += u * kadz[j]
                g2 += u * kadx[j]
                h0 += v * kanx[j]
                h1 += v * kanz[j]
                h2 += v * kam[j]
            # friction force along t = V_hat + s n (|t| = cos theta), body axes
            out[a, 3] += g0 * ca + h0
            out[a, 4] += g0 * sa + h1
            out[a, 5] += g1 * ca - g2 * sa + h2


# fastmath "reassoc" only: it lets the sums over a block's panels vectorize (their order of
# additions changes, some 1e-14 relative); no FMA contraction (it moved the friction sums by
# 3e-12) and no assumptions about NaN or infinity (a bad table must still show downstream).
_polar_sums_compiled = compile_cached(_SIGNATURE, _polar_sums, fastmath={"reassoc"})


def _power_code(power: float) -> int:
    if power == 0.25:
        return _POWER_QUARTER
    if power == 0.5:
        return _POWER_HALF
    if power == 0.0:
        return _POWER_ONE
    return _POWER_GENERAL


def polar_sums(mesh: PanelMesh, tables: FlowTables, alpha: np.ndarray, options,
               method_of_region: np.ndarray, wall_of_region: np.ndarray,
               moment_reference_m: tuple[float, float, float]) -> np.ndarray:
    """(A, 6) body-axis sums / q_inf (SUM_COLUMNS) at the angles ``alpha`` (rad, (A,)) as the
    numpy path of panel.py computes them, for validated PanelMethodOptions ``options``, each
    region's method code and wall temperature (K, REGIONS order)."""
    fs = tables.freestream
    lookup = incidence_lookup(tables)
    power = 1.0 - options.omega
    out = np.empty((alpha.size, len(SUM_COLUMNS)))
    x_front = float(mesh.vertices[:, 0].min()) if mesh.n_vertices else 0.0
    _polar_sums_compiled(
        np.ascontiguousarray(mesh.normals, dtype=np.float64),
        np.ascontiguousarray(mesh.centroids, dtype=np.float64),
        np.ascontiguousarray(mesh.areas, dtype=np.float64),
        np.ascontiguousarray(mesh.region, dtype=np.int8),
        np.ascontiguousarray(mesh.running_length_m, dtype=np.float64),
        np.cos(alpha), np.sin(alpha),
        np.asarray(method_of_region, dtype=np.int8), 1.0 / wall_of_region,
        np.power(fs.t / wall_of_region, power),  # C' of the "freestream" form, per region
        lookup.intervals, lookup.s0, lookup.inv_ds, lookup.n_intervals,
        tables.cp_max, (options.base_pressure_ratio - 1.0) * fs.p / fs.q, fs.t, fs.q / fs.p,
        0.664 * math.sqrt(fs.mu / (fs.rho * fs.velocity)), power, _power_code(power),
        moment_reference_m[0], moment_reference_m[2], x_front, options.min_running_length_m,
        options.friction, options.leeward_method == "newtonian",
        options.chapman_rubesin == "edge", options.edge_running_length == "from_nose", out)
    return out


def warm_up() -> float:
    """Run the compiled kernel once on one panel (it is compiled, or loaded from numba's cache,
    when this module is imported); returns the seconds this call took. Call it before forking
    workers so that they inherit the machine code; a spawned worker loads it from the cache on
    its first polar (or calls this in its initializer)."""
    t0 = time.perf_counter()
    one = np.ones(1)
    normal = np.array([[-1.0, 0.0, 0.0]])
    codes = np.zeros(5, dtype=np.int8)
    out = np.empty((1, len(SUM_COLUMNS)))
    _polar_sums_compiled(normal, normal, one, np.zeros(1, dtype=np.int8), one, one, 0.0 * one,
                         codes, np.ones(5), np.ones(5), np.ones((1, 4)), -1.0, 1.0, 1,
                         2.0, 0.0, 1.0, 1.0, 1.0, 0.25, _POWER_QUARTER, 0.0, 0.0, 0.0, 1e-3,
                         True, False, True, True, out)
    return time.perf_counter() - t0
