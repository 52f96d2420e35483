"""The refined aerogravity-assist pass as an optimal control problem (paper section V).

For one vehicle, from the atmosphere interface on the incoming hyperbola back to the interface
climbing out, choose lambda(t) = C_L / C_L,(L/D)max (negative: the vehicle flies upside down,
lift toward the planet; bank fixed at 0 or pi, the planar form of Eq. 2) to

    maximize    V_s+ = |V_p + V_inf+|            (outgoing angle alpha - bending)
    subject to  planar point-mass dynamics (aga_studio.physics.point_mass.planar_rates)
                q_stag(rho(h), V) <= q_max       (the vehicle's heating on the Pareto front;
                                                  none: no heating limit)
                |C_L| <= C_L,max                 (the largest C_L of the vehicle's polar)
                0 <= bending <= 180 deg, 0 <= atmospheric arc <= 180 deg
                entry: h = h_interface, V = sqrt(V_inf-^2 + 2 mu / r), flight-path angle free
                exit:  h = h_interface, climbing, V_inf+ > 0

Without the two bending bounds IPOPT can converge to a spurious optimum with V_inf+ -> 0 and more
than 300 deg of bending.

States (altitude m, longitude rad, speed m/s, flight-path angle rad); control lambda. The
vehicle's models enter as smooth (C^2) tables built by the caller from its plugins: log density
over altitude, C_D over (|C_L|, altitude) through the aerodynamics plugin's polar points, and the
log of the stagnation heating over (log density, speed) from the heating plugin (its radiative
correlation is a piecewise-linear table in V; the cubic B-spline through fine samples is the C^1
model a derivative-based solver needs, and the verification checks the plugin itself).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aga_studio.physics.flyby import (
    excess_speed_m_s,
    heliocentric_speed_after_m_s,
    periapsis_speed_m_s,
    planar_bending_rad,
)
from aga_studio.physics.point_mass import planar_rates
from aga_studio.trajectory.ocp import OptimalControlProblem, TrajectoryGuess
from aga_studio.trajectory.smooth import SmoothTable, smooth_abs

STATE_NAMES = ("altitude_m", "lon_rad", "speed_m_s", "gamma_rad")
CONTROL_NAMES = ("lambda",)
#: |lambda| below this is rounded off (smooth_abs): the inverted vehicle's C_D(|C_L|) has a cusp
#: at zero lift, and Newton steps across a cusp fail (IPOPT wanders without converging)
LAMBDA_ROUNDING = 0.1


@dataclass(frozen=True)
class AgaScenario:
    mu_m3_s2: float
    planet_radius_m: float
    interface_altitude_m: float
    v_inf_minus_m_s: float
    planet_speed_m_s: float
    approach_angle_rad: float

    @property
    def interface_radius_m(self) -> float:
        return self.planet_radius_m + self.interface_altitude_m

    @property
    def entry_speed_m_s(self) -> float:
        return float(periapsis_speed_m_s(self.v_inf_minus_m_s, self.interface_radius_m,
                                         self.mu_m3_s2))


@dataclass(frozen=True)
class AgaVehicle:
    """The vehicle as the trajectory sees it.

    cl_star (J,): C_L at (L/D)max at each of polar_altitudes_m (J,), so that lambda =
    C_L / C_L,(L/D)max is relative to the polar at the altitude flown (friction, hence the best
    C_L, changes with altitude); cl_max: the largest C_L of the polar (|lambda| <= cl_max /
    max(cl_star)). drag: C_D on the grid (cl_grid (I,) from 0 to cl_max, polar_altitudes_m),
    shape (I, J). Altitudes outside the grid use its end values.
    """

    mass_kg: float
    reference_area_m2: float
    cl_star: np.ndarray
    cl_max: float
    cl_grid: np.ndarray
    polar_altitudes_m: np.ndarray
    drag: np.ndarray


@dataclass(frozen=True)
class AgaModels:
    """log_density: log rho (kg/m^3) over altitude (m); log_heating: log q (W/m^2) over
    (log rho, V m/s); the vehicle."""

    log_density: SmoothTable
    log_heating: SmoothTable
    vehicle: AgaVehicle


class AgaFunctions:
    """The casadi functions of the pass: density, C_D, heating, dynamics."""

    def __init__(self, scenario: AgaScenario, models: AgaModels):
        import casadi as ca

        v = models.vehicle
        density_spline = models.log_density.spline("log_density")
        heating_spline = models.log_heating.spline("log_heating")
        drag_table = SmoothTable((np.asarray(v.cl_grid), np.asarray(v.polar_altitudes_m)),
                                 np.asarray(v.drag))
        drag_spline = drag_table.spline("drag")
        cl_star_table = SmoothTable((np.asarray(v.polar_altitudes_m),), np.asarray(v.cl_star))
        cl_star_spline = cl_star_table.spline("cl_star")
        h = ca.SX.sym("h")
        lam = ca.SX.sym("lam")
        speed = ca.SX.sym("v")
        log_rho = ca.SX.sym("log_rho")
        rho = ca.exp(density_spline(models.log_density.clamp(0, h)))
        self.density = ca.Function("density", [h], [rho])
        cl_star = cl_star_spline(cl_star_table.clamp(0, h))
        cl = lam * cl_star
        # the vehicle's own lift is |C_L| (inverted flight points it at the planet)
        cl_abs = smooth_abs(cl, LAMBDA_ROUNDING * cl_star)
        cd = drag_spline(ca.vertcat(drag_table.clamp(0, cl_abs), drag_table.clamp(1, h)))
        self.coefficients = ca.Function("coefficients", [lam, h], [cl, cd])
        q = ca.exp(heating_spline(ca.vertcat(models.log_heating.clamp(0, log_rho),
                                             models.log_heating.clamp(1, speed))))
        self.heating = ca.Function("heating", [log_rho, speed], [q])

        x = ca.SX.sym("x", 4)
        u = ca.SX.sym("u", 1)
        altitude, lon, speed_x, gamma = (x[i] for i in range(4))
        rho_x = self.density(altitude)
        cl_x, cd_x = self.coefficients(u[0], altitude)
        per_mass = 0.5 * rho_x * speed_x**2 * v.reference_area_m2 / v.mass_kg
        rates = planar_rates(scenario.planet_radius_m + altitude, lon, speed_x, gamma,
                             per_mass * cl_x, per_mass * cd_x, scenario.mu_m3_s2, ca)
        self.dynamics = ca.Function("aga_dynamics", [x, u], [ca.vertcat(*rates)])
        self.path = ca.Function("aga_path", [x, u], [ca.vertcat(
            self.heating(ca.log(rho_x), speed_x), (cl_x / v.cl_max) ** 2)])
        self.lift_path = ca.Function("aga_lift_path", [x, u], [(cl_x / v.cl_max) ** 2])

        x0 = ca.SX.sym("x0", 4)
        xf = ca.SX.sym("xf", 4)
        tf = ca.SX.sym("tf")
        r_in = scenario.planet_radius_m + x0[0]
        r_out = scenario.planet_radius_m + xf[0]
        bending = planar_bending_rad(x0[1], r_in, x0[2], x0[3], xf[1], r_out, xf[2], xf[3],
                                     scenario.mu_m3_s2, ca)
        v_inf_sq = xf[2] ** 2 - 2.0 * scenario.mu_m3_s2 / r_out
        v_inf_plus = excess_speed_m_s(r_out, xf[2], scenario.mu_m3_s2, ca)
        v_s_plus = heliocentric_speed_after_m_s(scenario.planet_speed_m_s, v_inf_plus,
                                                scenario.approach_angle_rad, bending, ca)
        self.v_s_plus = ca.Function("v_s_plus", [x0, xf, tf], [v_s_plus])
        self.minus_v_s_plus = ca.Function("minus_v_s_plus", [x0, xf, tf], [-v_s_plus])
        self.boundary = ca.Function("aga_boundary", [x0, xf, tf],
                                    [ca.vertcat(bending, v_inf_sq)])


def aga_problem(scenario: AgaScenario, models: AgaModels, q_max_w_m2: float | None,
                min_altitude_m: float = 10000.0, max_entry_angle_deg: float = 30.0,
                max_time_s: float = 4000.0) -> tuple[OptimalControlProblem, AgaFunctions]:
    """The pass as an OCP; q_max_w_m2 None: no heating limit (no heating path constraint)."""
    if q_max_w_m2 is not None and not q_max_w_m2 > 0:
        raise ValueError(f"q_max must be > 0 W/m^2, found {q_max_w_m2}")
    fn = AgaFunctions(scenario, models)
    v = models.vehicle
    h_i = scenario.interface_altitude_m
    v0 = scenario.entry_speed_m_s
    inf = np.inf
    lam_max = v.cl_max / float(np.min(v.cl_star))  # |C_L| <= cl_max is a path constraint
    entry_gamma = math.radians(max_entry_angle_deg)
    path_names: tuple[str, ...]
    if q_max_w_m2 is None:
        path, path_names, path_upper = fn.lift_path, ("cl_over_cl_max_sq",), np.array([1.0])
    else:
        path, path_names = fn.path, ("q_stag_w_m2", "cl_over_cl_max_sq")
        path_upper = np.array([float(q_max_w_m2), 1.0])
    problem = OptimalControlProblem(
        name="aga_refinement", state_names=STATE_NAMES, control_names=CONTROL_NAMES,
        dynamics=fn.dynamics,
        state_scale=np.array([1.0e4, 1.0, 1.0e4, 0.1]), control_scale=np.array([1.0]),
        time_scale_s=500.0,
        state_lower=np.array([min_altitude_m, 0.0, 500.0, -entry_gamma]),
        state_upper=np.array([h_i, math.pi, 2.0 * v0, entry_gamma]),
        control_lower=np.array([-lam_max]), control_upper=np.array([lam_max]),
        initial_lower=np.array([h_i, 0.0, v0, -entry_gamma]),
        initial_upper=np.array([h_i, 0.0, v0, 0.0]),
        final_lower=np.array([h_i, 0.0, 0.0, 0.0]),
        final_upper=np.array([h_i, math.pi, inf, entry_gamma]),
        final_time_bounds_s=(10.0, max_time_s),
        objective=fn.minus_v_s_plus, objective_scale=1.0e4,
        path=path, path_names=path_names, path_lower=np.zeros(path_upper.size),
        path_upper=path_upper, path_scale=path_upper,
        boundary=fn.boundary, boundary_names=("bending_rad", "v_inf_plus_sq_m2_s2"),
        boundary_lower=np.array([0.0, 100.0**2]), boundary_upper=np.array([math.pi, inf]),
        boundary_scale=np.array([1.0, 1.0e7]),
    )
    return problem, fn


def hyperbola_arc(v_inf_m_s: float, periapsis_radius_m: float, radius_m: float, mu_m3_s2: float,
                  points: int = 40):
    """The arc of a hyperbola from periapsis out to radius_m: (time s, radius m, true anomaly
    rad, speed m/s, flight-path angle rad), time from periapsis (Kepler's hyperbolic equation)."""
    a = mu_m3_s2 / v_inf_m_s**2
    e = 1.0 + periapsis_radius_m / a
    f_end = math.acos((a * (e**2 - 1.0) / radius_m - 1.0) / e)
    f = np.linspace(0.0, f_end, points)
    big_f = 2.0 * np.arctanh(np.sqrt((e - 1.0) / (e + 1.0)) * np.tan(0.5 * f))
    time = math.sqrt(a**3 / mu_m3_s2) * (e * np.sinh(big_f) - big_f)
    r = a * (e**2 - 1.0) / (1.0 + e * np.cos(f))
    speed = np.sqrt(v_inf_m_s**2 + 2.0 * mu_m3_s2 / r)
    gamma = np.arctan2(e * np.sin(f), 1.0 + e * np.cos(f))
    return time, r, f, speed, gamma


def glide_guess(scenario: AgaScenario, vehicle: AgaVehicle, glide_altitude_m: float,
                glide_time_s: np.ndarray, glide_arc_rad: np.ndarray, glide_speed_m_s: np.ndarray,
                glide_cl: np.ndarray) -> TrajectoryGuess:
    """The equilibrium glide of the simplified model as a full pass: the incoming hyperbola
    from the interface down to its periapsis at the glide altitude, the constant-altitude arc
    (time, arc angle, speed, signed C_L of the glide history), and the outgoing hyperbola of the
    exit speed back up to the interface. lambda follows the glide's C_L on the arc and holds its
    end values on the hyperbolas."""
    r_p = scenario.planet_radius_m + glide_altitude_m
    r_i = scenario.interface_radius_m
    t_in, r_in, f_in, v_in, g_in = hyperbola_arc(scenario.v_inf_minus_m_s, r_p, r_i,
                                                 scenario.mu_m3_s2)
    t_in, r_in, f_in, v_in, g_in = (t_in[-1] - t_in[::-1], r_in[::-1], f_in[-1] - f_in[::-1],
                                    v_in[::-1], -g_in[::-1])
    v_exit = float(glide_speed_m_s[-1])
    v_inf_out = math.sqrt(max(v_exit**2 - 2.0 * scenario.mu_m3_s2 / r_p, 100.0**2))
    t_out, r_out, f_out, v_out, g_out = hyperbola_arc(v_inf_out, r_p, r_i, scenario.mu_m3_s2)
    arc_t = t_in[-1] + np.asarray(glide_time_s, dtype=float)
    arc_lon = f_in[-1] + np.asarray(glide_arc_rad, dtype=float)
    time = np.concatenate([t_in, arc_t[1:], arc_t[-1] + t_out[1:]])
    altitude = np.concatenate([r_in, np.full(arc_t.size - 1, r_p), r_out[1:]]) \
        - scenario.planet_radius_m
    lon = np.concatenate([f_in, arc_lon[1:], arc_lon[-1] + f_out[1:]])
    speed = np.concatenate([v_in, np.asarray(glide_speed_m_s)[1:], v_out[1:]])
    gamma = np.concatenate([g_in, np.zeros(arc_t.size - 1), g_out[1:]])
    cl_star = float(np.interp(glide_altitude_m, vehicle.polar_altitudes_m, vehicle.cl_star))
    lam_arc = np.asarray(glide_cl, dtype=float) / cl_star
    lam = np.concatenate([np.full(t_in.size, lam_arc[0]), lam_arc[1:],
                          np.full(t_out.size - 1, lam_arc[-1])])
    states = np.column_stack([altitude, lon, speed, gamma])
    return TrajectoryGuess(time, states, lam[:, None])
