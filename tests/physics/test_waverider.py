"""Tests of the power-law waverider geometry (paper section II.B, Eq. 3) and its panel mesh.

Reference numbers come from the paper (aerogravity_assist_paper.md section II.B: planform area
S_p = w l / (n + 1), Eq. 3) (tolerances: 0.5 % on planform area, volume by
quadrature and refinement); they are copied here, nothing is read from the shared folder.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy import integrate
from scipy.spatial import cKDTree

from aga_studio.physics.mesh import REGIONS, PanelMesh
from aga_studio.physics.waverider import (
    DEFAULT_N_NOSE,
    DEFAULT_N_RIM,
    DEFAULT_N_SPAN,
    DEFAULT_N_STREAM,
    build_waverider,
)

# Paper's design space (section IV; docs/derivations.md §1): l 15-20 m, w 4-10 m, theta 4-6 deg,
# delta 6-20 deg, m 0.1-0.9, n 0.1-0.9, r_n 0.10-0.30 m (derived from Table 2, §1).
SHARP_SHAPES = [
    # (l, w, theta, delta, m, n)
    (
        20.0,
        4.1509,
        6.0,
        4.0,
        0.5,
        0.5,
    ),  # convex (delta < theta); l, w of the paper's Table 2 Soln 1
    (15.0, 10.0, 4.0, 20.0, 0.9, 0.9),  # concave, feasible
    (20.0, 4.0, 6.0, 6.0, 0.1, 0.1),  # flat lower edge exponents, nearly rectangular planform
    (18.0, 6.0, 5.0, 12.0, 0.7, 0.3),  # concave, mid-range
]


def _paper_volume_quadrature(length, w, theta_deg, delta_deg, m, n):
    """Independent check: integral of (z_l - z_u) dy dx over the planform, with Eq. 3 written as the
    paper prints it (z measured downward, so z_l >= z_u), A = w/(2 l^n), B = A / tan^n(delta)."""
    tt, td = math.tan(math.radians(theta_deg)), math.tan(math.radians(delta_deg))
    a = 0.5 * w / length**n
    b = a / td**n

    def thickness(y, x):
        z_u = (y / b) ** (1.0 / n)
        z_l = x * tt - (2.0 * y * length**n / (w * x ** (n - m))) ** (1.0 / m) * (tt - td)
        return z_l - z_u

    half, _ = integrate.dblquad(
        thickness, 0.0, length, lambda x: 0.0, lambda x: a * x**n, epsabs=0.0, epsrel=1e-9
    )
    return 2.0 * half  # symmetric in y


@pytest.mark.parametrize("shape", SHARP_SHAPES)
def test_planform_area_matches_analytic(shape):
    s = build_waverider(*shape, nose_radius_m=0.0)
    assert s.feasible
    length, w, *_, n = shape
    s_p = w * length / (n + 1.0)  # paper section II.B
    assert s.reference_area_m2 == pytest.approx(s_p, rel=1e-12)
    # mesh planform within 0.5 % of S_p for sharp shapes
    assert abs(s.planform_area_m2 / s_p - 1.0) < 0.005
    assert abs(s.mesh.planform_area_m2 - s.planform_area_m2) == 0.0


@pytest.mark.parametrize("shape", SHARP_SHAPES)
def test_volume_matches_independent_quadrature(shape):
    s = build_waverider(*shape, nose_radius_m=0.0)
    v_ref = _paper_volume_quadrature(*shape)
    assert v_ref > 0.0
    # divergence-theorem volume within 0.5 % of the quadrature of Eq. 3
    assert abs(s.volume_m3 / v_ref - 1.0) < 0.005
    # and the mass uses the paper's 80 kg/m^3 (section IV) by default
    assert s.mass_kg == pytest.approx(80.0 * s.volume_m3, rel=1e-12)


def _design_grid():
    corners = itertools.product(
        (15.0, 20.0), (4.0, 10.0), (4.0, 6.0), (6.0, 20.0), (0.1, 0.9), (0.1, 0.9), (0.1, 0.3)
    )
    extra = [(17.5, 7.0, 5.0, 13.0, 0.5, 0.5, 0.2), (20.0, 4.0, 4.0, 20.0, 0.9, 0.5, 0.0)]
    return list(corners) + extra


def test_default_resolution_converged():
    """Issue 3 item 4: doubling the default resolution changes volume, wetted and planform area by
    less than 0.5 % (checked over the corners of the paper's design space)."""
    fine = dict(
        n_stream=2 * DEFAULT_N_STREAM,
        n_span=2 * DEFAULT_N_SPAN,
        n_rim=2 * DEFAULT_N_RIM,
        n_nose=2 * DEFAULT_N_NOSE,
    )
    worst = dict.fromkeys(("volume_m3", "wetted_area_m2", "planform_area_m2"), 0.0)
    n_feasible = 0
    for params in _design_grid():
        coarse = build_waverider(*params)
        if not coarse.feasible:
            continue
        n_feasible += 1
        ref = build_waverider(*params, **fine)
        for key in worst:
            worst[key] = max(worst[key], abs(getattr(coarse, key) / getattr(ref, key) - 1.0))
    assert n_feasible > 100  # most corners are feasible; the test must not pass vacuously
    for key, err in worst.items():
        assert err < 0.005, f"{key} changes by {100 * err:.3f} % on refinement"


@pytest.mark.parametrize(
    "shape",
    [
        (20.0, 4.0, 6.0, 4.0, 0.5, 0.5, 0.0),
        (20.0, 4.0, 6.0, 4.0, 0.5, 0.5, 0.2),
        (15.0, 10.0, 4.0, 20.0, 0.9, 0.9, 0.3),
        (20.0, 4.0, 6.0, 6.0, 0.1, 0.1, 0.1),
    ],
)
def test_mesh_is_watertight_with_outward_normals(shape):
    s = build_waverider(*shape)
    mesh = s.mesh
    rep = mesh.watertight_report()
    assert rep.boundary_edges == 0 and rep.nonmanifold_edges == 0  # every edge in two faces
    assert rep.misoriented_edges == 0  # consistent orientation across every edge
    assert rep.closure < 1e-12  # sum n A = 0 for a closed surface (round-off level)
    assert mesh.is_watertight()
    assert s.volume_m3 > 0.0  # consistent and positive signed volume: normals point outward
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-12)
    assert np.all(mesh.areas > 0.0)
    # Outward, region by region: the upper surface faces up, the lower down, the base aft,
    # the nose upstream and the side-facing part of the leading edge away from the symmetry plane
    # (near its top and bottom the edge follows the surfaces, which slope either way).
    n, c = mesh.normals, mesh.centroids
    assert np.all(n[mesh.mask("upper"), 2] > 0.0)
    assert np.all(n[mesh.mask("lower"), 2] < 0.0)
    assert np.all(n[mesh.mask("base"), 0] > 0.99)
    assert np.all(n[mesh.mask("nose"), 0] < 0.0)
    le = mesh.mask("leading_edge") & (np.abs(n[:, 2]) < 0.7)
    assert np.count_nonzero(le) > 0 or s.nose_radius_m == 0.0
    assert np.all(np.sign(c[le, 1]) * n[le, 1] > 0.0)
    for arr in (mesh.vertices, mesh.normals, mesh.centroids, mesh.areas, mesh.sweep_deg):
        assert np.all(np.isfinite(arr))


def test_region_tags_present_and_sensible():
    length, w, th, de, m, n, rn = 20.0, 4.0, 6.0, 4.0, 0.5, 0.5, 0.2
    s = build_waverider(length, w, th, de, m, n, rn)
    mesh = s.mesh
    counts = mesh.region_counts()
    assert set(counts) == set(REGIONS)
    assert all(counts[r] > 0 for r in REGIONS)
    c = mesh.centroids
    # nose: the spherical cap of radius r_n ahead of the tip
    nose = mesh.mask("nose")
    assert np.all(c[nose, 0] <= 0.0)
    assert np.all(np.linalg.norm(c[nose], axis=1) <= rn * (1 + 1e-9))
    # leading edge: within r_n of the sharp leading edge y = A x^n, z = -x tan(delta) (z up)
    a = 0.5 * w / length**n
    xs = length * np.linspace(0.0, 1.0, 20001) ** 2
    edge = np.column_stack([xs, a * xs**n, -xs * math.tan(math.radians(de))])
    edge = np.vstack([edge, edge * [1, -1, 1]])
    dist, _ = cKDTree(edge).query(c[mesh.mask("leading_edge")])
    assert np.all(dist <= rn * 1.02)  # 2 %: chord of the faceted circle and sampling of the edge
    # base: the plane x = l
    assert np.allclose(c[mesh.mask("base"), 0], length, atol=1e-12)
    # upper/lower: over the sharp planform
    for name in ("upper", "lower"):
        sel = mesh.mask(name)
        assert np.all(np.abs(c[sel, 1]) <= a * np.maximum(c[sel, 0], 0.0) ** n + 1e-12)

    sharp = build_waverider(length, w, th, de, m, n, 0.0).mesh.region_counts()
    assert sharp["nose"] == 0 and sharp["leading_edge"] == 0
    assert sharp["upper"] > 0 and sharp["lower"] > 0 and sharp["base"] > 0


def test_sweep_and_running_length():
    length, w, th, de, m, n, rn = 20.0, 4.0, 6.0, 4.0, 0.5, 0.5, 0.2
    mesh = build_waverider(length, w, th, de, m, n, rn).mesh
    le = mesh.mask("leading_edge")
    assert np.all(mesh.sweep_deg[~le] == 0.0)  # documented: 0 where not meaningful
    # sin(Lambda) = t_x / |t| with the edge tangent t = (1, dy_p/dx, -tan(delta)) (definition in
    # mesh.PanelMesh); compare away from the nose, where dy_p/dx varies slowly: 1 deg.
    a = 0.5 * w / length**n
    x = mesh.centroids[le, 0]
    far = x > 1.0
    slope = n * a * x[far] ** (n - 1.0)
    expected = np.degrees(
        np.arcsin(1.0 / np.sqrt(1.0 + slope**2 + math.tan(math.radians(de)) ** 2))
    )
    assert np.max(np.abs(mesh.sweep_deg[le][far] - expected)) < 1.0
    assert np.all((mesh.sweep_deg[le] > 0.0) & (mesh.sweep_deg[le] < 90.0))
    # running length: from the leading edge along +x, >= 0, never more than the local x + r_n
    run, c = mesh.running_length_m, mesh.centroids
    assert np.all(np.isfinite(run)) and np.all(run >= 0.0)
    assert np.all(run <= np.maximum(c[:, 0], 0.0) + 1e-12)
    centre = mesh.mask("lower") & (np.abs(c[:, 1]) < 0.01 * w)
    x_le = (np.abs(c[centre, 1]) / a) ** (1.0 / n)
    assert np.allclose(run[centre], c[centre, 0] - x_le, atol=1e-12)
    assert np.all(run[mesh.mask("nose")] == 0.0)


def test_volume_grows_with_nose_radius():
    """Bluntness by insertion (paper II.B): volume increases with r_n, by at least the 2 r_n S_p of
    the split surfaces moved apart over the planform plus the inserted leading-edge half-discs."""
    length, w, th, de, m, n = 20.0, 4.0, 6.0, 4.0, 0.5, 0.5
    radii = [0.0, 0.1, 0.2, 0.3]
    shapes = [build_waverider(length, w, th, de, m, n, r) for r in radii]
    vols = [s.volume_m3 for s in shapes]
    assert all(b > a for a, b in zip(vols, vols[1:], strict=False))
    s_p = shapes[0].planform_area_m2
    a = 0.5 * w / length**n
    xs = np.linspace(1e-9, length, 200001)
    edge_len = np.trapezoid(np.sqrt(1.0 + (n * a * xs ** (n - 1.0)) ** 2), xs)  # planform arc
    for r, v in zip(radii[1:], vols[1:], strict=True):
        inserted = 2.0 * r * s_p + 0.5 * math.pi * r**2 * 2.0 * edge_len
        # 0.5 %: the faceted half-discs are inscribed in the circle, and the nose cap is not counted
        assert v - vols[0] == pytest.approx(inserted, rel=0.005)
    # wetted and planform areas also grow with r_n
    assert all(
        b.wetted_area_m2 > a.wetted_area_m2 for a, b in zip(shapes, shapes[1:], strict=False)
    )
    assert all(
        b.planform_area_m2 > a.planform_area_m2 for a, b in zip(shapes, shapes[1:], strict=False)
    )


def test_bluntness_beyond_the_body_thickness_is_infeasible():
    """r_n above half the sharp body's centreline base thickness l tan(theta) / 2 is refused (r_n =
    50 m on a 4 m wide body used to be 'feasible' with 4e5 m^3); the limit is the sharp body's
    own geometry: thickness x f(0) = x tan(theta) at the centreline (module docstring)."""
    length, theta = 20.0, 5.0
    limit = 0.5 * length * math.tan(math.radians(theta))  # 0.875 m
    assert build_waverider(length, 4.0, theta, 6.0, 0.5, 0.7, 0.99 * limit).feasible
    shape = build_waverider(length, 4.0, theta, 6.0, 0.5, 0.7, 50.0)
    assert not shape.feasible and shape.mesh is None
    assert shape.infeasible_reason.startswith("nose_radius_m = 50: exceeds half the sharp body")
    assert shape.violation == pytest.approx(50.0 / limit - 1.0)
    # the paper's bounds (r_n <= 0.3 m, l >= 15 m, theta >= 4 deg) stay inside the limit
    assert 0.3 < 0.5 * 15.0 * math.tan(math.radians(4.0))


def test_infeasible_concave_shape_rejected_with_reason_and_violation():
    # theta 4, delta 20 (concave), m 0.1, n 0.9: tan(d)/n - (tan(d) - tan(t))/m = -2.5 < 0, so the
    # lower surface crosses the upper one at the planform boundary (paper II.B slope constraint).
    s = build_waverider(20.0, 4.0, 4.0, 20.0, 0.1, 0.9, 0.1)
    assert not s.feasible
    assert s.mesh is None
    assert "slope condition" in s.infeasible_reason
    assert s.violation > 0.0 and math.isfinite(s.violation)
    assert s.slope_margin < 0.0
    assert s.volume_m3 == 0.0 and s.mass_kg == 0.0
    # violation is a usable constraint: it shrinks toward the feasibility boundary ...
    worse = build_waverider(20.0, 4.0, 4.0, 20.0, 0.05, 0.9, 0.1)
    milder = build_waverider(20.0, 4.0, 4.0, 12.0, 0.1, 0.9, 0.1)
    assert worse.violation > s.violation > milder.violation > 0.0
    # ... and is zero on the feasible side (m = n gives tan(theta)/n > 0)
    ok = build_waverider(20.0, 4.0, 4.0, 20.0, 0.9, 0.9, 0.1)
    assert ok.feasible and ok.violation == 0.0 and ok.infeasible_reason == ""
    # convex shapes (delta < theta) are always valid
    for m, n in itertools.product((0.1, 0.5, 0.9), repeat=2):
        assert build_waverider(20.0, 4.0, 6.0, 5.0, m, n, 0.1).feasible


@pytest.mark.parametrize(
    "params, fragment",
    [
        ((20.0, 4.0, 0.0, 10.0, 0.5, 0.5, 0.1), "theta_deg"),
        ((20.0, 4.0, 6.0, -1.0, 0.5, 0.5, 0.1), "delta_deg"),
        ((20.0, 4.0, 6.0, 10.0, 0.0, 0.5, 0.1), "m ="),
        ((20.0, 4.0, 6.0, 10.0, 0.5, 1.5, 0.1), "n ="),
        ((20.0, 4.0, float("nan"), 10.0, 0.5, 0.5, 0.1), "non-finite"),
        ((20.0, float("inf"), 6.0, 10.0, 0.5, 0.5, 0.1), "non-finite"),
    ],
)
def test_degenerate_parameters_are_results_not_exceptions(params, fragment):
    s = build_waverider(*params)
    assert not s.feasible and s.mesh is None
    assert fragment in s.infeasible_reason
    assert s.violation > 0.0 and math.isfinite(s.violation)


@pytest.mark.parametrize("name, index", [("length_m", 0), ("width_m", 1), ("nose_radius_m", 6)])
def test_non_physical_inputs_raise_value_error_naming_the_parameter(name, index):
    params = [20.0, 4.0, 6.0, 10.0, 0.5, 0.5, 0.1]
    params[index] = -1.0
    with pytest.raises(ValueError, match=name):
        build_waverider(*params)


def test_random_designs_never_give_nans():
    rng = np.random.default_rng(3)
    lo = np.array([15.0, 4.0, 4.0, 6.0, 0.1, 0.1, 0.10])
    hi = np.array([20.0, 10.0, 6.0, 20.0, 0.9, 0.9, 0.30])
    n_feasible = n_infeasible = 0
    for p in lo + (hi - lo) * rng.random((40, 7)):
        s = build_waverider(*p)
        assert math.isfinite(s.violation) and s.violation >= 0.0
        if s.feasible:
            n_feasible += 1
            mesh = s.mesh
            assert isinstance(mesh, PanelMesh)
            for arr in (
                mesh.vertices,
                mesh.normals,
                mesh.areas,
                mesh.sweep_deg,
                mesh.running_length_m,
            ):
                assert np.all(np.isfinite(arr))
            assert s.volume_m3 > 0.0 and mesh.is_watertight()
        else:
            n_infeasible += 1
            assert s.infeasible_reason and s.violation > 0.0
    assert n_feasible > 0 and n_infeasible > 0  # the sample exercises both outcomes
