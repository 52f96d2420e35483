"""Starkey-Lewis power-law waverider (paper section II.B, Eq. 3) with nose and leading-edge
bluntness inserted between the split upper and lower surfaces, as a closed region-tagged panel mesh.

Geometry (paper Eq. 3; Starkey & Lewis, J. Spacecraft Rockets 36(4), 1999). The paper measures z
downward from the upper surface's centreline; this module uses z up (the frame of
:mod:`aga_studio.physics.mesh`), so the paper's z values appear with a minus sign:

    planform        y_p(x) = A x^n,                       A = w / (2 l^n)
    upper surface   z_u(y) = (|y| / B)^(1/n),             B = A / tan^n(delta)
    lower surface   z_l(x, y) = x tan(theta)
                                - (2 |y| l^n / (w x^(n-m)))^(1/m) (tan(theta) - tan(delta))

With eta = |y| / y_p(x) both surfaces are self-similar in x:
    z_u = x tan(delta) eta^(1/n),   z_l = x [tan(theta) (1 - eta^(1/m)) + tan(delta) eta^(1/m)],
so they meet on the leading edge (eta = 1) at z = x tan(delta), and the thickness is x f(eta) with
    f(eta) = tan(theta) (1 - eta^(1/m)) + tan(delta) (eta^(1/m) - eta^(1/n)).
delta < theta gives a convex lower surface (always valid); delta > theta a concave one, valid only
if f >= 0 over the span. Near the edge f ~ (1 - eta) s with the slope margin
    s = tan(delta) / n - (tan(delta) - tan(theta)) / m,
which is the paper's "constraint on the slopes of the two surfaces at the planform boundary".

Bluntness by insertion (paper II.B): the upper surface is moved up by r_n, the lower surface down by
r_n, and a half-disc of radius r_n is inserted between them along the leading edge, in the vertical
plane that contains the planform's outward normal there (a circular-section leading edge of radius
r_n). At the tip the half-discs are closed by a sphere of radius r_n centred on the tip, swept from
facing upstream to the first leading-edge station (the nose). Nothing is carved away, so the volume
grows with r_n. The base is the plane x = l (the last half-discs are projected onto it). A radius
above half the sharp body's centreline base thickness, r_n > l tan(theta) / 2, is infeasible: the
inserted bluntness would then be most of the body.

Frame: nose tip of the sharp body at the origin, x downstream to the base at x = l, y spanwise,
z up, freestream along +x at zero angle of attack. The blunted nose extends upstream to x = -r_n.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .mesh import BASE, LEADING_EDGE, LOWER, NOSE, UPPER, PanelMesh, triangle_geometry

#: Vehicle density of the paper (section IV; docs/derivations.md §1), kg/m^3.
DEFAULT_DENSITY_KG_M3 = 80.0

#: Default resolution. Doubling each of these changes volume, wetted and planform area by < 0.5 %
#: over the paper's design space (tests/physics/test_waverider.py, test_default_resolution_...).
DEFAULT_N_STREAM = 64  # streamwise station intervals
DEFAULT_N_SPAN = 32  # spanwise intervals across the full upper (and lower) surface; even
DEFAULT_N_RIM = 6  # intervals per quarter circle of the blunted leading edge
DEFAULT_N_NOSE = 6  # azimuthal intervals of the spherical nose cap, per side

_PENALTY_OUT_OF_DOMAIN = 1.0  # violation offset for parameters outside their domain
_PENALTY_NON_FINITE = 1.0e6  # violation for NaN / inf parameters


@dataclass(frozen=True, eq=False)
class WaveriderShape:
    """Result of :func:`build_waverider`. All lengths m, areas m^2, volume m^3, angles deg.

    ``feasible`` False means the parameters give no valid body: ``mesh`` is None, the derived
    numbers are 0.0, ``infeasible_reason`` says why and ``violation`` (> 0, dimensionless) says by
    how much; an optimizer can use ``violation`` as a constraint (feasible <=> violation == 0).
    For a concave lower surface it is max(0, -min f) + max(0, -s) (see the module docstring): the
    deepest penetration of the lower surface through the upper one divided by x (the penetration
    depth at the base over l), plus the slope-condition deficit at the planform boundary. For a
    parameter outside its domain it is 1 + the distance to the domain (1e6 for NaN / inf).
    """

    feasible: bool
    infeasible_reason: str
    violation: float
    mesh: PanelMesh | None
    # inputs
    length_m: float
    width_m: float
    theta_deg: float
    delta_deg: float
    m: float
    n: float
    nose_radius_m: float
    density_kg_m3: float
    # Eq. 3 coefficients (coeff_b is inf for delta = 0, the flat-topped limit)
    coeff_a: float = 0.0
    coeff_b: float = 0.0
    concave: bool = False
    slope_margin: float = 0.0  # s above; >= 0 is the paper's slope condition
    min_thickness_slope: float = 0.0  # min over the span of f(eta) = thickness / x
    # derived from the mesh (0.0 when infeasible)
    reference_area_m2: float = 0.0  # paper's S_p = w l / (n + 1) of the sharp body
    volume_m3: float = 0.0
    mass_kg: float = 0.0
    planform_area_m2: float = 0.0
    wetted_area_m2: float = 0.0
    base_area_m2: float = 0.0
    #: Structured right-half (y >= 0) grids per region, (n_lines, n_points, 3), for LaWGS export
    #: with y-symmetry; ordered so that LaWGS panels (i,j),(i,j+1),(i+1,j+1),(i+1,j) face outward.
    patches: tuple[tuple[str, np.ndarray], ...] = field(default=(), repr=False)

    @property
    def centerline_incidence_rad(self) -> float:
        """The ventral centerline's wedge angle theta, rad."""
        return math.radians(self.theta_deg)

    def lawgs_objects(self):
        """LaWGS objects (right half, ISYML = 1) named by region, for mesh_io.write_lawgs."""
        from .mesh_io import LawgsObject

        return [LawgsObject(name, pts, isyml=1) for name, pts in self.patches]


def crossing_measure(
    theta_deg: float, delta_deg: float, m: float, n: float, n_samples: int = 1025
) -> tuple[float, float]:
    """(min over eta in [0, 1) of f(eta), slope margin s) of the sharp body (module docstring)."""
    tt, td = math.tan(math.radians(theta_deg)), math.tan(math.radians(delta_deg))
    eta = np.linspace(0.0, 1.0, n_samples)[:-1]
    em = eta ** (1.0 / m)
    f = tt * (1.0 - em) + td * (em - eta ** (1.0 / n))
    slope = td / n - (td - tt) / m
    return float(f.min()), float(slope)


def _check_positive(name: str, value: float, allow_zero: bool = False) -> None:
    # Only clearly non-physical values raise; everything else becomes an infeasible result.
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    if math.isfinite(value) and (value < 0 or (value == 0 and not allow_zero)):
        raise ValueError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {value!r}")


def _check_count(name: str, value: int, minimum: int, even: bool = False) -> int:
    if isinstance(value, bool) or int(value) != value or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if even and value % 2:
        raise ValueError(f"{name} must be even, got {value!r}")
    return int(value)


def _domain_violation(theta: float, delta: float, m: float, n: float) -> tuple[str, float]:
    """Reason and violation for parameters outside the shape's domain ("" and 0 if inside)."""
    if not 0.0 < theta < 90.0:
        dist = math.radians(-theta if theta <= 0 else theta - 90.0)
        return f"theta_deg = {theta:g} outside (0, 90): no centreline wedge", 1.0 + dist
    if not 0.0 <= delta < 90.0:
        dist = math.radians(-delta if delta < 0 else delta - 90.0)
        return f"delta_deg = {delta:g} outside [0, 90): no leading-edge inclination", 1.0 + dist
    if not m > 0.0:
        return f"m = {m:g} must be > 0", 1.0 - m
    if not 0.0 < n <= 1.0:
        dist = -n if n <= 0 else n - 1.0
        return f"n = {n:g} outside (0, 1]: the planform would not be convex", 1.0 + dist
    return "", 0.0


def _infeasible(reason: str, violation: float, **inputs) -> WaveriderShape:
    return WaveriderShape(
        feasible=False, infeasible_reason=reason, violation=float(violation), mesh=None, **inputs
    )


def build_waverider(
    length_m: float,
    width_m: float,
    theta_deg: float,
    delta_deg: float,
    m: float,
    n: float,
    nose_radius_m: float = 0.0,
    *,
    n_stream: int = DEFAULT_N_STREAM,
    n_span: int = DEFAULT_N_SPAN,
    n_rim: int = DEFAULT_N_RIM,
    n_nose: int = DEFAULT_N_NOSE,
    density_kg_m3: float = DEFAULT_DENSITY_KG_M3,
) -> WaveriderShape:
    """Build the paper's power-law waverider; see the module docstring for the geometry and frame.

    Parameters: length l, width w (m), centreline wedge angle theta and leading-edge inclination
    delta (deg), power-law exponents m (lower surface) and n (planform, 0 < n <= 1), nose and
    leading-edge bluntness radius r_n (m, 0 = sharp). Resolution: ``n_stream`` streamwise station
    intervals, ``n_span`` (even) spanwise intervals, ``n_rim`` intervals per quarter of the blunted
    edge, ``n_nose`` azimuthal intervals of the nose cap. ``density_kg_m3`` gives ``mass_kg``.

    Never raises for a geometrically invalid or degenerate design (returns feasible=False with a
    reason); raises ValueError only for non-physical inputs: non-numeric values, length or width
    <= 0, negative r_n or density, or an invalid resolution.
    """
    for name, value in (("length_m", length_m), ("width_m", width_m)):
        _check_positive(name, value)
    _check_positive("nose_radius_m", nose_radius_m, allow_zero=True)
    _check_positive("density_kg_m3", density_kg_m3, allow_zero=True)
    for name, value in (("theta_deg", theta_deg), ("delta_deg", delta_deg), ("m", m), ("n", n)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ValueError(f"{name} must be a real number, got {value!r}")
    n_stream = _check_count("n_stream", n_stream, 2)
    n_span = _check_count("n_span", n_span, 2, even=True)
    n_rim = _check_count("n_rim", n_rim, 1)
    n_nose = _check_count("n_nose", n_nose, 1)

    inputs = dict(
        length_m=float(length_m),
        width_m=float(width_m),
        theta_deg=float(theta_deg),
        delta_deg=float(delta_deg),
        m=float(m),
        n=float(n),
        nose_radius_m=float(nose_radius_m),
        density_kg_m3=float(density_kg_m3),
    )
    bad = [k for k, v in inputs.items() if not math.isfinite(v)]
    if bad:
        return _infeasible(
            f"non-finite parameter(s): {', '.join(bad)}", _PENALTY_NON_FINITE, **inputs
        )
    lo, wi, th, de = inputs["length_m"], inputs["width_m"], inputs["theta_deg"], inputs["delta_deg"]
    mm, nn, rn = inputs["m"], inputs["n"], inputs["nose_radius_m"]
    reason, violation = _domain_violation(th, de, mm, nn)
    if reason:
        return _infeasible(reason, violation, **inputs)

    tan_t, tan_d = math.tan(math.radians(th)), math.tan(math.radians(de))
    coeff_a = 0.5 * wi / lo**nn
    coeff_b = coeff_a / tan_d**nn if tan_d > 0 else math.inf
    f_min, slope = crossing_measure(th, de, mm, nn)
    common = dict(
        coeff_a=coeff_a,
        coeff_b=coeff_b,
        concave=de > th,
        slope_margin=slope,
        min_thickness_slope=f_min,
        reference_area_m2=wi * lo / (nn + 1.0),
        **inputs,
    )
    violation = max(0.0, -f_min) + max(0.0, -slope)
    if violation > 0.0:
        if slope < 0.0:
            reason = (
                f"concave lower surface crosses the upper surface: slope condition "
                f"tan(delta)/n >= (tan(delta) - tan(theta))/m violated at the planform boundary "
                f"(margin {slope:.4g})"
            )
        else:
            reason = (
                f"concave lower surface crosses the upper surface inside the span "
                f"(min thickness/x = {f_min:.4g})"
            )
        return WaveriderShape(
            feasible=False, infeasible_reason=reason, violation=violation, mesh=None, **common
        )

    # The bluntness is inserted, not carved (module docstring): a radius beyond half the sharp
    # body's centreline base thickness l tan(theta) would make the body mostly bluntness (r_n = 50
    # m on a 4 m wide vehicle gave 4e5 m^3); such a design is refused, measured relative to it.
    thickness_limit = 0.5 * lo * tan_t
    if rn > thickness_limit:
        return WaveriderShape(
            feasible=False,
            infeasible_reason=(
                f"nose_radius_m = {rn:g}: exceeds half the sharp body's centreline base "
                f"thickness, l tan(theta) / 2 = {thickness_limit:.4g} m"
            ),
            violation=rn / thickness_limit - 1.0,
            mesh=None,
            **common,
        )
    mesh, patches = _waverider_mesh(
        lo, wi, tan_t, tan_d, mm, nn, rn, coeff_a, n_stream, n_span, n_rim, n_nose
    )
    volume = mesh.volume_m3
    if not (volume > 0.0 and math.isfinite(volume)):
        return WaveriderShape(
            feasible=False,
            infeasible_reason=f"degenerate body: mesh volume {volume:.3g} m^3",
            violation=_PENALTY_OUT_OF_DOMAIN,
            mesh=None,
            **common,
        )
    return WaveriderShape(
        feasible=True,
        infeasible_reason="",
        violation=0.0,
        mesh=mesh,
        volume_m3=volume,
        mass_kg=volume * inputs["density_kg_m3"],
        planform_area_m2=mesh.planform_area_m2,
        wetted_area_m2=mesh.wetted_area_m2,
        base_area_m2=mesh.base_area_m2,
        patches=patches,
        **common,
    )


def _waverider_mesh(
    length: float,
    width: float,
    tan_t: float,
    tan_d: float,
    m: float,
    n: float,
    rn: float,
    coeff_a: float,
    n_stream: int,
    n_span: int,
    n_rim: int,
    n_nose: int,
) -> tuple[PanelMesh, tuple[tuple[str, np.ndarray], ...]]:
    """Structured loop-by-station grid -> welded triangle mesh (vectorized, no per-panel loop).

    Each station carries one closed loop of K points: the top half-profile T[0..P-1] from the left
    tip over the left rim quarter, the upper surface (eta = -1..1) and the right rim quarter to the
    right tip, then the bottom half-profile B[P-2..1] back (T[0] = B[0], T[P-1] = B[P-1] are the
    tips). T[j] and B[j] share x and y, which makes the base a strip of vertical quads.
    """
    blunt = rn > 0.0
    q = n_rim if blunt else 0
    s = n_span
    p = 2 * q + s + 1
    k = 2 * p - 2
    n_cap = n_nose + 1 if blunt else 1  # stations whose leading-edge centre is the tip (x = 0)
    ns = n_cap + n_stream

    # Streamwise stations x = l u^2: clustered near the nose, where y_p ~ x^n varies fastest.
    u = np.arange(1, n_stream + 1) / n_stream
    x = length * u**2
    yp = coeff_a * x**n
    dyp = n * coeff_a * x ** (n - 1.0)  # planform slope dy_p/dx (finite: x > 0)
    zle = -x * tan_d
    # Spanwise eta = sin(pi/2 v), v uniform: clustered toward the edges, where eta^(1/n) is steep.
    eta = np.sin(0.5 * np.pi * np.linspace(-1.0, 1.0, s + 1))
    eta[0], eta[s // 2], eta[-1] = -1.0, 0.0, 1.0
    ae = np.abs(eta)
    em, en = ae ** (1.0 / m), ae ** (1.0 / n)

    top = np.empty((ns, p, 3))
    bot = np.empty((ns, p, 3))
    # upper / lower surfaces on the regular stations, split apart by +-r_n
    xs = x[:, None]
    sl = slice(q, q + s + 1)
    top[n_cap:, sl, 0] = xs
    top[n_cap:, sl, 1] = yp[:, None] * eta
    top[n_cap:, sl, 2] = -xs * tan_d * en + rn
    bot[n_cap:, sl, 0] = xs
    bot[n_cap:, sl, 1] = top[n_cap:, sl, 1]
    bot[n_cap:, sl, 2] = -xs * (tan_t * (1.0 - em) + tan_d * em) - rn

    if not blunt:
        top[0] = 0.0  # sharp tip
        bot[0] = 0.0
    else:
        # Leading-edge half-discs: centre c on the edge, outward planform normal nu, angle phi.
        phi = 0.5 * np.pi * np.arange(q + 1) / q
        cphi, sphi = rn * np.cos(phi), rn * np.sin(phi)
        cphi[q], sphi[q] = 0.0, rn  # exact top point, shared with the split surface
        hyp = np.sqrt(1.0 + dyp**2)
        nux, nuy = -dyp / hyp, 1.0 / hyp
        # base station: project the half-disc onto x = l (intersection of the edge tube with it)
        nux[-1], nuy[-1] = 0.0, hyp[-1]
        rim_x = x[:, None] + nux[:, None] * cphi
        rim_y = yp[:, None] + nuy[:, None] * cphi
        right = slice(p - 1, p - 2 - q if p - 2 - q >= 0 else None, -1)  # T[P-1-q], q = 0..Q
        for arr, sign in ((top, 1.0), (bot, -1.0)):
            arr[n_cap:, : q + 1, 0] = rim_x
            arr[n_cap:, : q + 1, 1] = -rim_y
            arr[n_cap:, : q + 1, 2] = zle[:, None] + sign * sphi
            arr[n_cap:, right, 0] = rim_x
            arr[n_cap:, right, 1] = rim_y
            arr[n_cap:, right, 2] = zle[:, None] + sign * sphi
        # Spherical nose cap: half-discs centred on the tip, azimuth psi from upstream (psi = 0)
        # to the first station's edge normal, then translated along the edge to that station.
        psi = math.atan2(1.0, dyp[0]) * np.arange(n_nose + 1) / n_nose
        cx = -np.cos(psi)[:, None] * cphi
        cy = np.sin(psi)[:, None] * cphi
        for arr, sign in ((top, 1.0), (bot, -1.0)):
            arr[:n_cap, sl] = (0.0, 0.0, sign * rn)
            arr[:n_cap, : q + 1, 0] = cx
            arr[:n_cap, : q + 1, 1] = -cy
            arr[:n_cap, : q + 1, 2] = sign * sphi
            arr[:n_cap, right, 0] = cx
            arr[:n_cap, right, 1] = cy
            arr[:n_cap, right, 2] = sign * sphi

    loop = np.concatenate([top, bot[:, p - 2 : 0 : -1]], axis=1)  # (ns, K, 3)
    loop.flags.writeable = False  # the LaWGS patches below are views of it

    # Vertex ids on the grid; coincident grid points share one id (no tolerance search needed).
    ids = np.arange(ns * k).reshape(ns, k)
    if not blunt:
        ids[0, :] = ids[0, 0]
    else:
        pole_top, pole_bot = ids[0, q], ids[0, 2 * p - 2 - q]
        ids[:n_cap, q : q + s + 1] = pole_top
        ids[:n_cap, 2 * p - 2 - q - s : 2 * p - 1 - q] = pole_bot
        # at psi = 0 the right half-disc is the left one
        jj = np.arange(q)
        ids[0, p - 1 - jj] = ids[0, jj]
        jj = np.arange(1, q)
        ids[0, p - 1 + jj] = ids[0, 2 * p - 2 - jj]

    # Tube quads between consecutive stations, split into two triangles each.
    kk = np.arange(k)
    k1 = (kk + 1) % k
    a = ids[:-1, kk]
    b = ids[:-1, k1]
    c = ids[1:, k1]
    d = ids[1:, kk]
    tri = np.stack(
        [np.stack([a, c, b], axis=-1), np.stack([a, d, c], axis=-1)], axis=2
    )  # (ns-1, K, 2, 3); (a, c, b) is outward: the loop runs clockwise seen from downstream

    # Region of each loop edge: rim quarters, upper surface, lower surface.
    edge_cls = np.full(k, LEADING_EDGE, dtype=np.int8)
    edge_cls[q : q + s] = UPPER
    edge_cls[p - 1 + q : p - 1 + q + s] = LOWER
    reg = np.broadcast_to(edge_cls, (ns - 1, k)).copy()
    if blunt:
        rim = edge_cls == LEADING_EDGE
        reg[:n_nose, rim] = NOSE

    # Leading-edge sweep at each station: sin(Lambda) = t_x / |t|, t = (1, dy_p/dx, -tan(delta)).
    lam = np.degrees(np.arcsin(1.0 / np.sqrt(1.0 + dyp**2 + tan_d**2)))
    lam_st = np.concatenate([np.full(n_cap, lam[0]), lam])
    lam_strip = 0.5 * (lam_st[:-1] + lam_st[1:])
    sweep = np.where(reg == LEADING_EDGE, lam_strip[:, None], 0.0)

    # Base: vertical quads T[j], T[j+1], B[j+1], B[j] at the last station.
    jt = np.arange(p - 1)
    last = ids[-1]
    t0, t1 = last[jt], last[jt + 1]
    b0, b1 = last[(2 * p - 2 - jt) % k], last[(2 * p - 3 - jt) % k]
    base = np.concatenate([np.stack([t0, b1, t1], -1), np.stack([t0, b0, b1], -1)])

    faces = np.concatenate([tri.reshape(-1, 3), base])
    region = np.concatenate([np.repeat(reg.reshape(-1), 2), np.full(base.shape[0], BASE, np.int8)])
    sweep_f = np.concatenate([np.repeat(sweep.reshape(-1), 2), np.zeros(base.shape[0])])
    keep = (
        (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    )
    faces, region, sweep_f = faces[keep], region[keep], sweep_f[keep]

    # Compress to the referenced vertices.
    used = np.zeros(ns * k, dtype=bool)
    used[faces.reshape(-1)] = True
    new_id = np.cumsum(used) - 1
    vertices = loop.reshape(-1, 3)[used]
    faces = new_id[faces]

    normals, cen, areas = triangle_geometry(vertices, faces)
    # Running length from the (sharp) leading edge at the centroid's span station.
    ay = np.minimum(np.abs(cen[:, 1]), 0.5 * width)
    x_le = (ay / coeff_a) ** (1.0 / n)
    run = np.maximum(cen[:, 0] - x_le, 0.0)

    mesh = PanelMesh._from_trusted(vertices, faces, region, sweep_f, run, normals, cen, areas)

    # Right-half structured patches for LaWGS; points run against the loop direction so that panels
    # (i,j),(i,j+1),(i+1,j+1),(i+1,j) are counter-clockwise seen from outside.
    jc = q + s // 2
    first = n_nose if blunt else 0  # upper/lower start on the last tip station (collapsed)
    patches = [
        ("upper", loop[first:, jc : q + s + 1]),
        ("lower", loop[first:, p - 1 + q : 2 * p - 1 - jc]),
    ]
    if blunt:
        patches.append(("leading_edge", loop[n_nose:, q + s : p + q]))
        patches.append(("nose", loop[: n_nose + 1, q + s : p + q]))
    top_half = loop[-1, jc:p]
    bot_half = np.concatenate([loop[-1, 2 * p - 2 - jc : p - 1 : -1], loop[-1, p - 1 : p]])
    patches.append(("base", np.stack([top_half, bot_half])))
    # views: no copy on the hot path
    return mesh, tuple((name, arr[:, ::-1]) for name, arr in patches)
