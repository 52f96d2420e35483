"""The one definition of the point-mass equations (paper Eq. 2, Vinh's form) and the hyperbola
geometry of a pass, against analytic results."""

import math

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from aga_studio.physics.flyby import (
    excess_speed_m_s,
    gravity_assist,
    planar_bending_rad,
    true_anomaly_rad,
)
from aga_studio.physics.point_mass import planar_rates, point_mass_rates

MU, RADIUS = 4.282837e13, 3396200.0  # Mars


def _vacuum(t, x):
    r, lon, lat, v, gamma, psi = x
    return point_mass_rates(r, lon, lat, v, gamma, psi, 0.0, 0.0, 0.0, MU)


def test_vacuum_flight_conserves_energy_and_angular_momentum():
    # Without aerodynamics the equations must be Kepler's: specific energy V^2/2 - mu/r and
    # angular momentum r V cos(gamma) constant (to the integrator's tolerance, 1e-10 rel.)
    x0 = [RADIUS + 100e3, 0.1, 0.3, 5200.0, math.radians(-8.0), math.radians(40.0)]
    sol = solve_ivp(_vacuum, (0.0, 2000.0), x0, method="DOP853", rtol=1e-12, atol=1e-9)
    r, v, gamma = sol.y[0], sol.y[3], sol.y[4]
    energy = 0.5 * v**2 - MU / r
    momentum = r * v * np.cos(gamma)
    assert np.max(np.abs(energy / energy[0] - 1.0)) < 1e-9
    assert np.max(np.abs(momentum / momentum[0] - 1.0)) < 1e-9


def test_vacuum_great_circle_stays_in_its_plane():
    # A pass that starts heading north-east must follow a great circle: the unit position
    # vectors stay orthogonal to the initial orbit normal (1e-9).
    x0 = [RADIUS + 200e3, 0.0, 0.0, 3600.0, 0.0, math.radians(30.0)]
    sol = solve_ivp(_vacuum, (0.0, 3000.0), x0, method="DOP853", rtol=1e-12, atol=1e-9)
    lon, lat = sol.y[1], sol.y[2]
    position = np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
    east, north = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    velocity_dir = math.cos(math.radians(30.0)) * east + math.sin(math.radians(30.0)) * north
    normal = np.cross(position[:, 0], velocity_dir)
    assert np.max(np.abs(normal @ position)) < 1e-9


def test_planar_form_is_the_3d_form_at_zero_latitude_and_heading():
    args = (RADIUS + 40e3, 0.5, 7000.0, math.radians(-2.0))
    lift, drag = -12.0, 4.0
    planar = planar_rates(*args, lift, drag, MU)
    full = point_mass_rates(args[0], args[1], 0.0, args[2], args[3], 0.0, lift, drag, 0.0, MU)
    np.testing.assert_allclose(planar, [full[0], full[1], full[3], full[4]], rtol=0, atol=0)
    assert full[2] == 0.0 and full[5] == 0.0


def test_casadi_and_numpy_evaluate_the_same_equations():
    x = ca.SX.sym("x", 6)
    u = ca.SX.sym("u", 3)
    f = ca.Function("f", [x, u], [ca.vertcat(*point_mass_rates(
        x[0], x[1], x[2], x[3], x[4], x[5], u[0], u[1], u[2], MU, ca))])
    state = np.array([RADIUS + 35e3, 0.2, 0.1, 8000.0, -0.03, 0.4])
    control = np.array([-15.0, 5.0, 0.3])
    numeric = point_mass_rates(*state, *control, MU)
    np.testing.assert_allclose(np.asarray(f(state, control)).ravel(), numeric, rtol=1e-15)


def test_bending_of_a_pass_without_atmosphere_is_the_gravity_assist():
    # Entry and exit at the same radius on one hyperbola: the asymptote-to-asymptote turn must
    # be 2 asin(1/e) (aga_studio.physics.flyby.gravity_assist), whatever the interface radius.
    v_inf, r_p = 10000.0, RADIUS + 30e3
    reference = gravity_assist(v_inf, math.radians(102.0), 23312.4, r_p, MU)
    e = float(reference.eccentricity)
    for r_interface in (RADIUS + 100e3, RADIUS + 400e3):
        p = r_p * (1.0 + e)
        f = math.acos((p / r_interface - 1.0) / e)
        v = math.sqrt(v_inf**2 + 2.0 * MU / r_interface)
        gamma = math.atan2(e * math.sin(f), 1.0 + e * math.cos(f))
        f_in, e_in = true_anomaly_rad(r_interface, v, -gamma, MU)
        assert math.isclose(e_in, e, rel_tol=1e-12) and math.isclose(f_in, -f, rel_tol=1e-10)
        bending = planar_bending_rad(0.0, r_interface, v, -gamma, 2.0 * f, r_interface, v, gamma,
                                     MU)
        assert math.isclose(bending, float(reference.bending_rad), rel_tol=1e-12)
        assert math.isclose(float(excess_speed_m_s(r_interface, v, MU)), v_inf, rel_tol=1e-12)
