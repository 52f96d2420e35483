"""Betts' Space Shuttle maximum-crossrange reentry, the classic validation of entry optimal control.

J. T. Betts, *Practical Methods for Optimal Control and Estimation Using Nonlinear Programming*,
2nd ed., SIAM 2010, section 6.1 (also a regression test of Dymos). The published data are in US
customary units; here everything is converted to SI once (exact conversion factors) and the
problem is solved in SI:

    Earth:      mu = 0.14076539e17 ft^3/s^2, R = 20 902 900 ft, no rotation
    atmosphere: rho = 0.002378 exp(-h / 23 800 ft) slug/ft^3
    vehicle:    weight 203 000 lb (mass 92 079 kg), S = 2690 ft^2
    aero:       C_L = -0.20704 + 0.029244 a,  C_D = 0.07854 - 0.61592e-2 a + 0.621408e-3 a^2
                (a: angle of attack in degrees)
    heating:    q = (1.0672181 - 0.19213774e-1 a + 0.21286289e-3 a^2 - 0.10117249e-5 a^3)
                    * 17 700 sqrt(rho) (1e-4 V)^3.07  BTU/ft^2/s  (rho slug/ft^3, V ft/s)
    start:      h = 260 000 ft, V = 25 600 ft/s, gamma = -1 deg, heading east, lat = lon = 0
    end:        h = 80 000 ft, V = 2 500 ft/s, gamma = -5 deg
    objective:  maximize the final latitude (the crossrange)

Published optimum: 34.1412 deg at tf = 2008.6 s without a heating limit, 30.6255 deg at
tf = 2198.7 s with q <= 70 BTU/ft^2/s.

Controls are the angle of attack and the bank angle (rad). Heading is from east toward north
(aga_studio.physics.point_mass): Betts' heading from north of 90 deg is 0 here, and a positive
bank turns north.

The vehicle's models are functions of an `ops` namespace (numpy or casadi, as in
aga_studio.physics.point_mass): `aerodynamics(alpha_rad, ops) -> (C_L, C_D)` and
`heating(density_kg_m3, speed_m_s, alpha_rad, ops) -> W/m^2`, so that the optimizer's symbolic
graph and a numeric check evaluate one definition. Betts' polynomials are the defaults here; the
shuttle_reentry study takes them from its point_mass_aerodynamics and point_mass_heating plugins
(shuttle_polynomial and betts_heating are these functions with their coefficients as params).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from aga_studio.physics.point_mass import point_mass_rates
from aga_studio.trajectory.ocp import OptimalControlProblem, TrajectoryGuess

if TYPE_CHECKING:  # casadi (~0.2 s) is imported by the functions that build expressions
    import casadi as ca

FT = 0.3048  # m
SLUG_FT3 = 515.378818  # kg/m^3 in one slug/ft^3
LB = 0.45359237  # kg
BTU_FT2_S = 11356.5267  # W/m^2 in one BTU/(ft^2 s)

STATE_NAMES = ("radius_m", "lon_rad", "lat_rad", "speed_m_s", "gamma_rad", "psi_rad")
CONTROL_NAMES = ("alpha_rad", "bank_rad")


@dataclass(frozen=True)
class ShuttleData:
    """Betts' shuttle data in SI (defaults: the published values converted): the planet, the
    closed-form atmosphere, the vehicle's mass and reference area, the boundary conditions."""

    mu_m3_s2: float = 0.14076539e17 * FT**3
    planet_radius_m: float = 20902900.0 * FT
    surface_density_kg_m3: float = 0.002378 * SLUG_FT3
    scale_height_m: float = 23800.0 * FT
    mass_kg: float = 203000.0 * LB
    reference_area_m2: float = 2690.0 * FT**2
    initial_altitude_m: float = 260000.0 * FT
    initial_speed_m_s: float = 25600.0 * FT
    initial_gamma_rad: float = math.radians(-1.0)
    final_altitude_m: float = 80000.0 * FT
    final_speed_m_s: float = 2500.0 * FT
    final_gamma_rad: float = math.radians(-5.0)


def density_kg_m3(data: ShuttleData, altitude_m, ops=np):
    return data.surface_density_kg_m3 * ops.exp(-altitude_m / data.scale_height_m)


#: Betts' published model coefficients (ascending powers of the angle of attack in degrees)
BETTS_LIFT = (-0.20704, 0.029244)
BETTS_DRAG = (0.07854, -0.61592e-2, 0.621408e-3)
BETTS_HEATING_ALPHA = (1.0672181, -0.19213774e-1, 0.21286289e-3, -0.10117249e-5)
BETTS_HEATING_COEFFICIENT_BTU_FT2_S = 17700.0  # at rho = 1 slug/ft^3 and V = 1e4 ft/s
BETTS_HEATING_EXPONENT = 3.07

#: (altitude_m, ops) -> density, kg/m^3
DensityFunction = Callable[[Any, Any], Any]
#: (alpha_rad, ops) -> (C_L, C_D), dimensionless on the vehicle's reference area
AerodynamicsFunction = Callable[[Any, Any], tuple[Any, Any]]
#: (density_kg_m3, speed_m_s, alpha_rad, ops) -> heat flux, W/m^2
HeatingFunction = Callable[[Any, Any, Any, Any], Any]


def polynomial(coefficients: Sequence[float], x):
    """sum c_i x^i (Horner); numbers, arrays or casadi expressions."""
    value = 0.0 * x + coefficients[-1]
    for c in reversed(coefficients[:-1]):
        value = value * x + c
    return value


def polynomial_aerodynamics(alpha_rad, lift: Sequence[float] = BETTS_LIFT,
                            drag: Sequence[float] = BETTS_DRAG):
    """(C_L, C_D), each a polynomial of the angle of attack in degrees (Betts' by default)."""
    a = alpha_rad * (180.0 / math.pi)
    return polynomial(lift, a), polynomial(drag, a)


def betts_aerodynamics(alpha_rad, ops=np):
    """Betts' C_L(alpha), C_D(alpha) (polynomials need no ops; the argument keeps the signature
    of every aerodynamics function)."""
    return polynomial_aerodynamics(alpha_rad)


def polynomial_heating_w_m2(density_kg_m3, speed_m_s, alpha_rad, ops=np,
                            alpha_polynomial: Sequence[float] = BETTS_HEATING_ALPHA,
                            coefficient_btu_ft2_s: float = BETTS_HEATING_COEFFICIENT_BTU_FT2_S,
                            exponent: float = BETTS_HEATING_EXPONENT):
    """Betts' correlation q = c(alpha_deg) coefficient sqrt(rho) (1e-4 V)^exponent in its US
    units (rho slug/ft^3, V ft/s, q BTU/ft^2/s), with SI inputs and output (W/m^2)."""
    q_alpha = polynomial(alpha_polynomial, alpha_rad * (180.0 / math.pi))
    q_r = (coefficient_btu_ft2_s * ops.sqrt(density_kg_m3 / SLUG_FT3)
           * (1e-4 * speed_m_s / FT) ** exponent)
    return q_alpha * q_r * BTU_FT2_S


def betts_heating_w_m2(density_kg_m3, speed_m_s, alpha_rad, ops=np):
    """Betts' heating correlation with the published coefficients, W/m^2 (SI inputs)."""
    return polynomial_heating_w_m2(density_kg_m3, speed_m_s, alpha_rad, ops)


def shuttle_functions(data: ShuttleData = ShuttleData(),
                      density: DensityFunction | None = None,
                      aerodynamics: AerodynamicsFunction = betts_aerodynamics,
                      heating: HeatingFunction = betts_heating_w_m2) -> dict[str, ca.Function]:
    """casadi Functions of (x, u): "dynamics" (dx/dt), "heating" (W/m^2) and "outputs"
    (density kg/m^3, C_L, C_D, heating W/m^2). density: the atmosphere's rho (kg/m^3) of the
    altitude (m), e.g. an atmosphere plugin's closed form or a spline through its samples
    (smooth.exp_of_spline); None: Betts' exponential with data's constants. aerodynamics,
    heating: the vehicle's models. All three are evaluated here with ops=casadi."""
    import casadi as ca

    x = ca.SX.sym("x", 6)
    u = ca.SX.sym("u", 2)
    radius, lon, lat, speed, gamma, psi = (x[i] for i in range(6))
    alpha, bank = u[0], u[1]
    altitude = radius - data.planet_radius_m
    rho = density_kg_m3(data, altitude, ca) if density is None else density(altitude, ca)
    cl, cd = aerodynamics(alpha, ca)
    pressure_area = 0.5 * rho * speed**2 * data.reference_area_m2 / data.mass_kg
    rates = point_mass_rates(radius, lon, lat, speed, gamma, psi, pressure_area * cl,
                             pressure_area * cd, bank, data.mu_m3_s2, ca)
    q = heating(rho, speed, alpha, ca)
    return {"dynamics": ca.Function("shuttle_dynamics", [x, u], [ca.vertcat(*rates)]),
            "heating": ca.Function("shuttle_heating", [x, u], [q]),
            "outputs": ca.Function("shuttle_outputs", [x, u], [ca.vertcat(rho, cl, cd, q)])}


def shuttle_problem(data: ShuttleData = ShuttleData(),
                    heating_limit_btu_ft2_s: float | None = None,
                    density: DensityFunction | None = None,
                    aerodynamics: AerodynamicsFunction = betts_aerodynamics,
                    heating: HeatingFunction = betts_heating_w_m2) -> OptimalControlProblem:
    """Betts' problem in SI, with the heating limit (BTU/ft^2/s, None: no limit) as the path
    constraint; density, aerodynamics and heating as for shuttle_functions."""
    import casadi as ca

    if heating_limit_btu_ft2_s is not None and not heating_limit_btu_ft2_s > 0:
        raise ValueError(f"the heating limit must be > 0 BTU/ft^2/s, found "
                         f"{heating_limit_btu_ft2_s}")
    functions = shuttle_functions(data, density, aerodynamics, heating)
    x0 = ca.SX.sym("x0", 6)
    xf = ca.SX.sym("xf", 6)
    tf = ca.SX.sym("tf")
    objective = ca.Function("crossrange", [x0, xf, tf], [-xf[2]])
    r0 = data.planet_radius_m + data.initial_altitude_m
    rf = data.planet_radius_m + data.final_altitude_m
    initial = np.array([r0, 0.0, 0.0, data.initial_speed_m_s, data.initial_gamma_rad, 0.0])
    inf = np.inf
    limit = inf if heating_limit_btu_ft2_s is None else heating_limit_btu_ft2_s * BTU_FT2_S
    return OptimalControlProblem(
        name="shuttle_reentry",
        state_names=STATE_NAMES, control_names=CONTROL_NAMES, dynamics=functions["dynamics"],
        state_scale=np.array([data.planet_radius_m, 1.0, 1.0, data.initial_speed_m_s, 0.1, 1.0]),
        control_scale=np.array([1.0, 1.0]), time_scale_s=1000.0,
        state_lower=np.array([rf - 1.0, -math.pi, -math.radians(89.0), 1.0,
                              math.radians(-89.0), -math.pi]),
        state_upper=np.array([r0 + 1.0, math.pi, math.radians(89.0), 2 * data.initial_speed_m_s,
                              math.radians(89.0), math.pi]),
        control_lower=np.radians([-90.0, -89.0]), control_upper=np.radians([90.0, 89.0]),
        initial_lower=initial, initial_upper=initial,
        final_lower=np.array([rf, -inf, -inf, data.final_speed_m_s, data.final_gamma_rad, -inf]),
        final_upper=np.array([rf, inf, inf, data.final_speed_m_s, data.final_gamma_rad, inf]),
        final_time_bounds_s=(500.0, 4000.0),
        objective=objective, objective_scale=1.0,
        path=functions["heating"], path_names=("heating_w_m2",), path_lower=np.array([0.0]),
        path_upper=np.array([limit]), path_scale=np.array([70.0 * BTU_FT2_S]),
    )


def straight_line_guess(data: ShuttleData = ShuttleData(), final_time_s: float = 2000.0,
                        points: int = 50) -> TrajectoryGuess:
    """A straight line between the boundary states, 17 deg angle of attack, 70 deg bank
    (final longitude and latitude guessed as 80 and 30 deg)."""
    s = np.linspace(0.0, 1.0, points)
    r0 = data.planet_radius_m + data.initial_altitude_m
    rf = data.planet_radius_m + data.final_altitude_m
    start = np.array([r0, 0.0, 0.0, data.initial_speed_m_s, data.initial_gamma_rad, 0.0])
    end = np.array([rf, math.radians(80.0), math.radians(30.0), data.final_speed_m_s,
                    data.final_gamma_rad, math.radians(-60.0)])
    states = start + s[:, None] * (end - start)
    controls = np.tile(np.radians([17.0, 70.0]), (points, 1))
    return TrajectoryGuess(s * final_time_s, states, controls)
