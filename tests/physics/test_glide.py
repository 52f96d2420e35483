"""Equilibrium-glide AGA (paper Eq. 1, section IV; docs/derivations.md §3).

References are analytic (the constant-L/D closed form of docs/derivations.md §3), independent
numerics (scipy solve_ivp on dV/dtheta of Eq. 1, brute-force exit searches) and flyby.py's pure
gravity assist. Scenario numbers: docs/derivations.md §1, §2, §4.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from aga_studio.physics.flyby import gravity_assist, heliocentric_speed_m_s
from aga_studio.physics.glide import (
    _GL8_INTEGRAL,
    _GL8_X,
    _bounded_max,
    _horner,
    constant_lift_to_drag_polar,
    equilibrium_glide,
    quadratic_polar,
)
from aga_studio.physics.heating import stagnation_heating

MU_MARS = 4.282837e13  # m^3/s^2, docs/derivations.md §2
R_MARS = 3396.2e3  # m
V_P = 23312.4  # m/s, derived from the paper's V_s- (docs/derivations.md §2)
ALPHA = math.radians(102.0)  # paper section IV
V_INF = 10000.0  # m/s
H = 30.0e3  # m, Table 2 Soln 1 altitude
RHO = 6.84e-3 * math.exp(-H / 10.77e3)  # mars_paper_fit (docs/derivations.md §4)
R = R_MARS + H
GR = MU_MARS / R  # g r
V0 = math.sqrt(V_INF**2 + 2 * GR)


def glide(polar, mass=20000.0, area=60.0, **kwargs):
    options = dict(mass_kg=mass, reference_area_m2=area, density_kg_m3=RHO, mu_m3_s2=MU_MARS,
                   planet_radius_m=R_MARS, altitude_m=H, v_inf_minus_m_s=V_INF,
                   planet_speed_m_s=V_P, approach_angle_rad=ALPHA, drag_polar=polar)
    options.update(kwargs)
    return equilibrium_glide(**options)


def closed_form_speed(theta_rad, lift_to_drag):
    """docs/derivations.md §3: V^2 - g r = (V0^2 - g r) exp(-2 theta / (L/D))."""
    return np.sqrt(GR + (V0**2 - GR) * np.exp(-2.0 * theta_rad / lift_to_drag))


def v_s_after(theta_rad, speed):
    v_inf_sq = np.maximum(speed**2 - 2 * GR, 0.0)
    v_inf = np.sqrt(v_inf_sq)
    e_in, e_out = 1 + R * V_INF**2 / MU_MARS, 1 + R * v_inf_sq / MU_MARS
    bending = np.arcsin(1 / e_in) + theta_rad + np.arcsin(1 / e_out)
    return heliocentric_speed_m_s(V_P, v_inf, ALPHA - bending), bending


@pytest.mark.parametrize("lift_to_drag", [2.33, 3.56, 8.0])
def test_constant_lift_to_drag_matches_closed_form(lift_to_drag):
    result = glide(constant_lift_to_drag_polar(lift_to_drag))
    hist = result.history
    expected = closed_form_speed(np.radians(hist.arc_angle_deg), lift_to_drag)
    # within 1e-6 relative at every history point, and at the exit
    np.testing.assert_allclose(hist.speed_m_s, expected, rtol=1e-6)
    assert result.exit_speed_m_s == pytest.approx(
        float(closed_form_speed(math.radians(result.atmospheric_bending_deg), lift_to_drag)),
        rel=1e-6)
    # time: dt = r dtheta / V, integrated analytically-equivalent by a fine trapezoid in theta
    theta = np.linspace(0.0, math.radians(result.atmospheric_bending_deg), 200001)
    t_ref = np.trapezoid(R / closed_form_speed(theta, lift_to_drag), theta)
    assert result.time_in_atmosphere_s == pytest.approx(t_ref, rel=1e-8)


@pytest.mark.parametrize("lift_to_drag", [2.33, 3.56, 8.0])
def test_optimal_exit_matches_brute_force(lift_to_drag):
    result = glide(constant_lift_to_drag_polar(lift_to_drag))
    # brute force over exit arc angles with the closed form (0.0002 deg steps up to escape)
    theta_end = 0.5 * lift_to_drag * math.log((V0**2 - GR) / GR)
    theta = np.linspace(0.0, theta_end, 2_000_001)
    v_s, bending = v_s_after(theta, closed_form_speed(theta, lift_to_drag))
    best = int(np.argmax(v_s))
    assert result.v_s_plus_m_s == pytest.approx(v_s[best], rel=1e-9)
    assert result.atmospheric_bending_deg == pytest.approx(math.degrees(theta[best]), abs=1e-3)
    assert result.bending_deg == pytest.approx(math.degrees(bending[best]), abs=1e-3)
    assert result.v_s_plus_m_s >= v_s[best] - 1e-6  # never worse than the grid's best


def test_quadratic_polar_matches_solve_ivp_and_brute_force():
    # Eq. 14 polar, (L/D)max = 1/(2 sqrt(p1 p3)) = 3.54
    p1, p2, p3 = 0.5, 0.0, 0.01
    result = glide((p1, p2, p3), cl_max=1.2)
    loading = 2 * 20000.0 / (RHO * 60.0 * R)

    def rhs(theta, y):  # Eq. 1 in the arc angle: dV/dtheta = -(r rho S C_D / 2m) V, dt = r/V
        v = y[0]
        cl = loading * (1 - GR / v**2)
        cd = (p1 * cl + p2) * cl + p3
        return [-R * RHO * 60.0 * cd * v / (2 * 20000.0), R / v]

    theta_exit = math.radians(result.atmospheric_bending_deg)
    sol = solve_ivp(rhs, (0.0, 4.0), [V0, 0.0], method="DOP853", rtol=1e-13, atol=1e-9,
                    dense_output=True)
    hist = result.history
    ref = sol.sol(np.radians(hist.arc_angle_deg))
    np.testing.assert_allclose(hist.speed_m_s, ref[0], rtol=1e-10)
    np.testing.assert_allclose(hist.time_s, ref[1], rtol=1e-9, atol=1e-9)
    # brute-force exit with the ODE's dense output (0.0003 deg steps)
    theta = np.linspace(0.0, 3.0, 200_001)
    speed = sol.sol(theta)[0]
    ok = speed**2 > 2 * GR
    v_s, _ = v_s_after(theta[ok], speed[ok])
    best = int(np.argmax(v_s))
    assert result.v_s_plus_m_s == pytest.approx(v_s[best], rel=1e-9)
    assert theta_exit == pytest.approx(theta[ok][best], abs=2e-5)
    # a quadratic polar given as a callable gives the same answer
    same = glide(quadratic_polar(p1, p2, p3), cl_max=1.2)
    assert same.v_s_plus_m_s == pytest.approx(result.v_s_plus_m_s, rel=1e-14)


def test_radial_equilibrium_and_sign_convention():
    result = glide((0.5, 0.0, 0.01), cl_max=1.2)
    hist = result.history
    g = MU_MARS / R**2
    # Eq. 1 radial: V^2/r = g - rho S C_L V^2 / (2 m)
    lhs = hist.speed_m_s**2 / R
    rhs = g - RHO * 60.0 * hist.cl * hist.speed_m_s**2 / (2 * 20000.0)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-12)
    assert np.all(hist.cl < 0)  # super-circular: lift toward the planet (paper: lambda < 0)
    assert np.all(np.diff(np.abs(hist.cl)) < 0)  # |C_L| falls with V, so the max is at entry
    assert result.cl_required_max == pytest.approx(-hist.cl[0], rel=1e-14)
    np.testing.assert_allclose(hist.cd, 0.5 * hist.cl**2 + 0.01, rtol=1e-14)
    assert hist.speed_m_s[0] == pytest.approx(V0, rel=1e-14)
    assert np.all(np.diff(hist.speed_m_s) < 0) and np.all(np.diff(hist.time_s) > 0)
    # outgoing hyperbola and the sum of the three bendings
    assert result.v_inf_plus_m_s == pytest.approx(
        math.sqrt(result.exit_speed_m_s**2 - 2 * GR), rel=1e-12)
    assert result.bending_deg == pytest.approx(
        result.incoming_half_deflection_deg + result.atmospheric_bending_deg
        + result.outgoing_half_deflection_deg, rel=1e-14)
    assert result.v_s_plus_m_s == pytest.approx(float(heliocentric_speed_m_s(
        V_P, result.v_inf_plus_m_s, ALPHA - math.radians(result.bending_deg))), rel=1e-14)
    assert result.feasible and result.infeasible_reason is None and result.violation == 0.0


def test_no_atmospheric_arc_is_the_gravity_assist():
    ga = gravity_assist(V_INF, ALPHA, V_P, R, MU_MARS)
    # Huge drag: any arc only loses, so the best exit is at entry (theta = 0): flyby.py's result.
    result = glide(constant_lift_to_drag_polar(0.01))
    assert result.atmospheric_bending_deg == 0.0
    assert result.v_s_plus_m_s == pytest.approx(float(ga.v_s_plus_m_s), rel=1e-12)
    assert result.v_inf_plus_m_s == pytest.approx(V_INF, rel=1e-12)
    assert math.radians(result.bending_deg) == pytest.approx(float(ga.bending_rad), rel=1e-12)
    assert result.v_s_minus_m_s == pytest.approx(float(ga.v_s_minus_m_s), rel=1e-14)
    assert result.time_in_atmosphere_s == 0.0
    # And the AGA with a useful L/D beats the gravity assist at the same periapsis
    assert glide(constant_lift_to_drag_polar(3.0)).v_s_plus_m_s > float(ga.v_s_plus_m_s) + 3000


def test_infeasible_when_required_cl_exceeds_limit():
    cl_entry = 2 * 20000.0 / (RHO * 60.0 * R) * (1 - GR / V0**2)
    result = glide((0.5, 0.0, 0.01), cl_max=0.8 * cl_entry)
    assert not result.feasible
    assert result.infeasible_reason == "cl_required_exceeds_limit"
    assert result.violation == pytest.approx(1 / 0.8 - 1, rel=1e-12)
    assert result.cl_required_max == pytest.approx(cl_entry, rel=1e-14)
    assert math.isnan(result.v_s_plus_m_s) and result.history is None
    assert glide((0.5, 0.0, 0.01), cl_max=1.001 * cl_entry).feasible


def test_heating_along_the_glide():
    def q_stag(rho, v):
        return stagnation_heating(rho, v, 0.10, emissivity=0.85, wall_cp_j_kg_k=795.0
                                  ).q_total_w_m2

    result = glide(constant_lift_to_drag_polar(3.56), heating=q_stag)
    q = result.history.q_stag_w_m2 / 1e4  # W/cm^2, as the paper states it
    assert q.shape == result.history.speed_m_s.shape
    # at entry: Table 2 Soln 1 stagnation heating (1998.3 W/cm^2, within 2 %)
    assert q[0] == pytest.approx(1998.3, rel=0.02)
    assert np.all(np.diff(q) < 0)


def test_table2_scale_with_paper_lift_to_drag():
    # Sanity, not acceptance: a constant (L/D)max = 3.56 (Table 2 Soln 1) is an upper bound of the
    # real polar's performance; Table 3's refined Soln 1 reaches 29 857 m/s at 78.89 deg.
    result = glide(constant_lift_to_drag_polar(3.56))
    assert result.v_s_plus_m_s == pytest.approx(29857.0, rel=0.01)
    assert result.bending_deg == pytest.approx(78.89, abs=3.0)


def test_bad_inputs():
    with pytest.raises(ValueError):
        glide((0.5, 0.0))
    with pytest.raises(ValueError):
        glide(lambda cl: cl * 0.0)  # C_D must stay positive
    with pytest.raises(ValueError):
        glide((0.5, 0.0, 0.01), mass=-1.0)
    with pytest.raises(ValueError):
        glide((0.5, 0.0, 0.01), cl_max=0.0)


def test_exit_search_interpolant_integrates_polynomials_to_degree_7_exactly():
    # the glide's exit search integrates the rates' interpolant at 8 Gauss-Legendre nodes: exact
    # for polynomials of degree <= 7 (analytic integrals), and at tau = 1 the 8-point rule itself
    for degree in range(8):
        coefficients = _GL8_X**degree @ _GL8_INTEGRAL  # power series in x = 2 tau - 1
        for tau in (0.0, 0.17, 0.5, 0.93, 1.0):
            x = 2.0 * tau - 1.0
            got = _horner(coefficients.tolist(), x) - _horner(coefficients.tolist(), -1.0)
            assert got == pytest.approx(tau ** (degree + 1) / (degree + 1), rel=1e-13, abs=1e-15)
    weights_on_0_1 = 0.5 * np.polynomial.legendre.leggauss(8)[1]
    np.testing.assert_allclose(_GL8_INTEGRAL.sum(axis=1), weights_on_0_1, rtol=0, atol=2e-15)


@pytest.mark.parametrize("peak", [0.0123, 0.5, 0.9876])
def test_the_exit_search_finds_the_maximum_within_its_tolerance(peak):
    """The exit search on a function whose maximum is known: x within xatol of it, or within
    what rounding lets any search resolve on so flat a top (f values 1 ulp apart are
    |x - peak| ~ sqrt(2 eps |f| / |f''|) apart, ~2e-8 here), and the value returned is f at the
    x returned; the bounds are never evaluated."""
    calls = []

    def f(x):
        calls.append(x)
        return 2.0 - (x - peak) ** 2 * (1.0 + x)

    x, value = _bounded_max(f, 0.0, 1.0, 1e-9)
    resolvable = math.sqrt(2.0 * np.finfo(float).eps * 2.0 / (2.0 * (1.0 + peak)))
    assert abs(x - peak) <= 1e-9 + 2.0 * resolvable
    assert value == f(x)
    assert 0.0 < min(calls) and max(calls) < 1.0
    assert len(calls) <= 20  # parabolic steps on a smooth top (golden-section alone: ~45)


def test_a_glide_imports_no_scipy_optimize():
    """Every worker that evaluates designs flies glides: the exit search is the module's own,
    so that none of them imports scipy.optimize (0.8 G instructions a process, measured) for
    it. A fresh interpreter, since this one has scipy.optimize loaded by other tests."""
    import subprocess
    import sys

    program = (
        "import math, sys\n"
        "from aga_studio.physics.glide import constant_lift_to_drag_polar, equilibrium_glide\n"
        f"result = equilibrium_glide(mass_kg=20000.0, reference_area_m2=60.0,"
        f" density_kg_m3={RHO!r}, mu_m3_s2={MU_MARS!r}, planet_radius_m={R_MARS!r},"
        f" altitude_m={H!r}, v_inf_minus_m_s={V_INF!r}, planet_speed_m_s={V_P!r},"
        f" approach_angle_rad={ALPHA!r}, drag_polar=constant_lift_to_drag_polar(3.56))\n"
        "print(math.isfinite(result.v_s_plus_m_s), 'scipy.optimize' in sys.modules)\n")
    result = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["True", "False"]
