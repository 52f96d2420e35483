"""The 3-D aerogravity-assist pass with bank-angle control: a heliocentric plane change.

The planar pass (aga_studio.trajectory.aga) flies its bank at 0 or pi; here the bank sigma is
free, so part of the lift turns the velocity out of the incoming hyperbola's plane, which tilts
the heliocentric orbit (Armellin et al.'s earlier 3-D AGA, the paper's ref. [10]). For one
vehicle, from the interface on the incoming hyperbola back to the interface, choose lambda(t) =
C_L / C_L,(L/D)max and the bank rate to

    maximize V_s+ subject to delta_i >= delta_i_required      (objective "v_s_plus"), or
    maximize delta_i subject to V_s+ >= V_s+_required          (objective "inclination")

    subject to  3-D point-mass dynamics (aga_studio.physics.point_mass.point_mass_rates)
                |d sigma / dt| <= bank rate limit     (sigma is a state, its rate the control)
                q_stag <= q_max, |C_L| <= C_L,max, aerodynamic load <= max_load_g (g0 units)
                h >= altitude floor
                entry: h = h_interface, lon = lat = 0, heading 0 (the incoming hyperbola lies in
                       the frame's equator), V = sqrt(V_inf-^2 + 2 mu / r), gamma free
                exit:  h = h_interface, climbing, V_inf+ > 0, 0 <= in-plane bending <= pi

States: altitude m, longitude rad, latitude rad, speed m/s, flight-path angle rad, heading rad
(from east toward north), bank rad; controls: lambda and the bank rate rad/s. lambda keeps its
sign (negative: upside down, lift toward the planet), so the planar solution is sigma = 0 with
the same lambda(t), and sigma in [-90, 90] deg with a signed lambda points the lift anywhere. A
sign change of lambda is a roll through 180 deg that the bank-rate limit does not see (the planar
refinement has the same idealization).

Heliocentric patching (the planar module's convention, aga_studio.physics.flyby, extended to
3-D). Planet frame P: the equator is the incoming hyperbola's plane, its z axis the incoming
angular momentum. Heliocentric frame H: x along V_p, z the normal of the planet's orbital plane,
in which V_inf- lies at the approach angle alpha from V_p. The rotation P -> H maps the incoming
asymptote s_in to u_in = (cos alpha, sin alpha, 0) and z_P to -z_H (a pass that turns toward
increasing longitude turns V_inf toward V_p: outgoing angle alpha - bending). With the outgoing
asymptote s_out written in the basis (s_in, z_P x s_in, z_P) as (a, b, c):

    V_s+ = (V_p + V_inf+ (a cos alpha + b sin alpha),  V_inf+ (a sin alpha - b cos alpha),
            -V_inf+ c)                                            in H

(planar: a = cos bending, b = sin bending, c = 0). The planet's position is taken normal to V_p
(a circular orbit, as the planar problem's alpha takes it), so the heliocentric orbit normal is
proportional to (-V_z, 0, V_x) and the inclination change from the incoming orbit (in the
planet's plane) is delta_i = atan2(-V_z, V_x): positive for lift turned toward the frame's north.

Asymptotes of the conic through a state (r, v): h = r x v, e = v x h / mu - r / |r|, p = h x e
(unit vectors of the perifocal frame, e = |e|): incoming s_in = e_hat / e + sqrt(1 - 1/e^2)
p_hat, outgoing s_out = -e_hat / e + sqrt(1 - 1/e^2) p_hat (the velocity directions at the
true anomalies -+acos(-1/e)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from aga_studio.physics.flyby import excess_speed_m_s
from aga_studio.physics.point_mass import point_mass_rates
from aga_studio.trajectory.aga import AgaFunctions, AgaModels, AgaScenario
from aga_studio.trajectory.ocp import OptimalControlProblem, TrajectoryGuess, TrajectorySolution

if TYPE_CHECKING:  # casadi (~0.2 s) is imported by the functions that build expressions
    import casadi as ca

STATE_NAMES = ("altitude_m", "lon_rad", "lat_rad", "speed_m_s", "gamma_rad", "psi_rad",
               "bank_rad")
CONTROL_NAMES = ("lambda", "bank_rate_rad_s")
OBJECTIVES = ("v_s_plus", "inclination")
#: standard gravity, the unit of the structural load (m/s^2)
G0_M_S2 = 9.80665
#: the bank's bound: with a signed lambda, [-90, 90] deg reaches every lift direction
BANK_LIMIT_RAD = 0.5 * math.pi


def cartesian_state(radius_m, lon_rad, lat_rad, speed_m_s, gamma_rad, psi_rad, ops=np):
    """(position (3,), velocity (3,)) in the planet frame of a spherical state (lists of three
    expressions, so that numpy and casadi take them alike)."""
    cl, sl, co, so = ops.cos(lat_rad), ops.sin(lat_rad), ops.cos(lon_rad), ops.sin(lon_rad)
    up = [cl * co, cl * so, sl]
    east = [-so, co, 0.0 * so]
    north = [-sl * co, -sl * so, cl]
    horizontal = speed_m_s * ops.cos(gamma_rad)
    vertical = speed_m_s * ops.sin(gamma_rad)
    cos_psi, sin_psi = ops.cos(psi_rad), ops.sin(psi_rad)
    velocity = [vertical * up[i] + horizontal * (cos_psi * east[i] + sin_psi * north[i])
                for i in range(3)]
    return [radius_m * u for u in up], velocity


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def asymptotes(position_m, velocity_m_s, mu_m3_s2, ops=np):
    """(s_in, s_out): unit vectors of the incoming and outgoing asymptotes (velocity directions
    far from the planet) of the hyperbola through a state (module docstring)."""
    momentum = _cross(position_m, velocity_m_s)
    r = ops.sqrt(_dot(position_m, position_m))
    v_cross_h = _cross(velocity_m_s, momentum)
    ecc = [v_cross_h[i] / mu_m3_s2 - position_m[i] / r for i in range(3)]
    e = ops.sqrt(_dot(ecc, ecc))
    h_norm = ops.sqrt(_dot(momentum, momentum))
    e_hat = [c / e for c in ecc]
    p_hat = _cross([c / h_norm for c in momentum], e_hat)
    k = ops.sqrt(1.0 - 1.0 / e**2)
    return ([e_hat[i] / e + k * p_hat[i] for i in range(3)],
            [-e_hat[i] / e + k * p_hat[i] for i in range(3)])


def heliocentric_velocity_after_m_s(planet_speed_m_s, v_inf_plus_m_s, approach_angle_rad,
                                    a, b, c):
    """V_s+ (3 components, frame H) of an outgoing asymptote with components (a, b, c) in the
    basis (s_in, z_P x s_in, z_P) (module docstring; numbers, arrays or casadi expressions)."""
    cos_a, sin_a = math.cos(approach_angle_rad), math.sin(approach_angle_rad)
    return (planet_speed_m_s + v_inf_plus_m_s * (a * cos_a + b * sin_a),
            v_inf_plus_m_s * (a * sin_a - b * cos_a), -v_inf_plus_m_s * c)


def inclination_change_rad(v_x, v_z, ops=np):
    """delta_i = atan2(-V_z, V_x) of the outgoing heliocentric velocity (module docstring)."""
    return ops.arctan2(-v_z, v_x)


@dataclass(frozen=True)
class PlaneChangeLimits:
    """The pass's limits: q_max (W/m^2; None: none), the aerodynamic load (g0; None: none),
    the bank rate (rad/s), the altitude floor (m)."""

    q_max_w_m2: float | None
    max_load_g: float | None
    max_bank_rate_rad_s: float
    min_altitude_m: float


class PlaneChangeFunctions:
    """The casadi functions of the 3-D pass: dynamics, path (q, (C_L / C_L,max)^2, load g) and
    outcome (V_s+, V_inf+, in-plane bending, total turn, delta_i) of the entry and exit states;
    the density, C_L, C_D and heating are the planar pass's own (AgaFunctions)."""

    def __init__(self, scenario: AgaScenario, models: AgaModels):
        import casadi as ca

        self.planar = planar = AgaFunctions(scenario, models)
        self.vehicle = v = models.vehicle
        x = ca.SX.sym("x", 7)
        u = ca.SX.sym("u", 2)
        altitude, lon, lat, speed, gamma, psi, bank = (x[i] for i in range(7))
        rho = planar.density(altitude)
        cl, cd = planar.coefficients(u[0], altitude)
        per_mass = 0.5 * rho * speed**2 * v.reference_area_m2 / v.mass_kg
        rates = point_mass_rates(scenario.planet_radius_m + altitude, lon, lat, speed, gamma, psi,
                                 per_mass * cl, per_mass * cd, bank, scenario.mu_m3_s2, ca)
        self.dynamics = ca.Function("plane_change_dynamics", [x, u],
                                    [ca.vertcat(*rates, u[1])])
        load_g = per_mass * ca.sqrt(cl**2 + cd**2) / G0_M_S2
        self.path = ca.Function("plane_change_path", [x, u], [ca.vertcat(
            planar.heating(ca.log(rho), speed), (cl / v.cl_max) ** 2, load_g)])

        x0 = ca.SX.sym("x0", 7)
        xf = ca.SX.sym("xf", 7)
        tf = ca.SX.sym("tf")
        mu = scenario.mu_m3_s2
        entry_position, entry_velocity = cartesian_state(
            scenario.planet_radius_m + x0[0], x0[1], x0[2], x0[3], x0[4], x0[5], ca)
        exit_position, exit_velocity = cartesian_state(
            scenario.planet_radius_m + xf[0], xf[1], xf[2], xf[3], xf[4], xf[5], ca)
        s_in, _ = asymptotes(entry_position, entry_velocity, mu, ca)
        _, s_out = asymptotes(exit_position, exit_velocity, mu, ca)
        z_p = [0.0, 0.0, 1.0]
        a, b, c = _dot(s_in, s_out), _dot(_cross(z_p, s_in), s_out), s_out[2]
        r_out = scenario.planet_radius_m + xf[0]
        v_inf_plus = excess_speed_m_s(r_out, xf[3], mu, ca)
        v_h = heliocentric_velocity_after_m_s(scenario.planet_speed_m_s, v_inf_plus,
                                              scenario.approach_angle_rad, a, b, c)
        v_s_plus = ca.sqrt(v_h[0] ** 2 + v_h[1] ** 2 + v_h[2] ** 2)
        delta_i = inclination_change_rad(v_h[0], v_h[2], ca)
        in_plane_bending = ca.atan2(b, a)
        turn = ca.acos(ca.fmin(ca.fmax(a, -1.0), 1.0))
        self.outcome = ca.Function("plane_change_outcome", [x0, xf, tf], [ca.vertcat(
            v_s_plus, v_inf_plus, in_plane_bending, turn, delta_i)])
        self.v_s_plus = ca.Function("v_s_plus", [x0, xf, tf], [v_s_plus])
        self.delta_i = ca.Function("delta_i", [x0, xf, tf], [delta_i])
        v_inf_sq = xf[3] ** 2 - 2.0 * mu / r_out
        self._boundary_parts = (in_plane_bending, v_inf_sq, delta_i, v_s_plus, x0, xf, tf)

    def boundary(self, objective: str) -> ca.Function:
        """(bending, V_inf+^2, and delta_i (objective v_s_plus) or V_s+ (inclination))."""
        import casadi as ca

        bending, v_inf_sq, delta_i, v_s_plus, x0, xf, tf = self._boundary_parts
        required = delta_i if objective == "v_s_plus" else v_s_plus
        return ca.Function("plane_change_boundary", [x0, xf, tf],
                           [ca.vertcat(bending, v_inf_sq, required)])

    def objective(self, objective: str) -> ca.Function:
        import casadi as ca

        _, _, delta_i, v_s_plus, x0, xf, tf = self._boundary_parts
        value = -v_s_plus if objective == "v_s_plus" else -delta_i
        return ca.Function(f"minus_{objective}", [x0, xf, tf], [value])


def plane_change_problem(scenario: AgaScenario, functions: PlaneChangeFunctions,
                         limits: PlaneChangeLimits, objective: str = "v_s_plus",
                         required: float = 0.0, max_entry_angle_deg: float = 30.0,
                         max_time_s: float = 4000.0) -> OptimalControlProblem:
    """The 3-D pass as an OCP. objective "v_s_plus": maximize V_s+ with delta_i >= required
    (rad); "inclination": maximize delta_i with V_s+ >= required (m/s)."""
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, found {objective!r}")
    for name, value in (("q_max_w_m2", limits.q_max_w_m2), ("max_load_g", limits.max_load_g)):
        if value is not None and not value > 0:
            raise ValueError(f"{name} must be > 0, found {value}")
    if not limits.max_bank_rate_rad_s > 0:
        raise ValueError(f"the bank rate limit must be > 0 rad/s, found "
                         f"{limits.max_bank_rate_rad_s}")
    vehicle = functions.vehicle
    lam_max = vehicle.cl_max / float(np.min(vehicle.cl_star))  # as the planar problem's
    h_i = scenario.interface_altitude_m
    v0 = scenario.entry_speed_m_s
    inf = np.inf
    entry_gamma = math.radians(max_entry_angle_deg)
    q_upper = inf if limits.q_max_w_m2 is None else float(limits.q_max_w_m2)
    load_upper = inf if limits.max_load_g is None else float(limits.max_load_g)
    rate = float(limits.max_bank_rate_rad_s)
    half_pi = 0.5 * math.pi
    # delta_i in rad (scale 0.1) or V_s+ in m/s (scale 1e4): the objective and the requirement
    required_scale, objective_scale = (0.1, 1.0e4) if objective == "v_s_plus" else (1.0e4, 0.1)
    return OptimalControlProblem(
        name=f"aga_plane_change_{objective}", state_names=STATE_NAMES,
        control_names=CONTROL_NAMES, dynamics=functions.dynamics,
        state_scale=np.array([1.0e4, 1.0, 0.1, 1.0e4, 0.1, 0.1, 1.0]),
        control_scale=np.array([1.0, rate]), time_scale_s=500.0,
        state_lower=np.array([limits.min_altitude_m, 0.0, -half_pi / 2, 500.0, -entry_gamma,
                              -half_pi, -BANK_LIMIT_RAD]),
        state_upper=np.array([h_i, math.pi, half_pi / 2, 2.0 * v0, entry_gamma, half_pi,
                              BANK_LIMIT_RAD]),
        control_lower=np.array([-lam_max, -rate]),
        control_upper=np.array([lam_max, rate]),
        initial_lower=np.array([h_i, 0.0, 0.0, v0, -entry_gamma, 0.0, -BANK_LIMIT_RAD]),
        initial_upper=np.array([h_i, 0.0, 0.0, v0, 0.0, 0.0, BANK_LIMIT_RAD]),
        final_lower=np.array([h_i, 0.0, -half_pi / 2, 0.0, 0.0, -half_pi, -BANK_LIMIT_RAD]),
        final_upper=np.array([h_i, math.pi, half_pi / 2, inf, entry_gamma, half_pi,
                              BANK_LIMIT_RAD]),
        final_time_bounds_s=(10.0, max_time_s),
        objective=functions.objective(objective), objective_scale=objective_scale,
        path=functions.path, path_names=("q_stag_w_m2", "cl_over_cl_max_sq", "load_g"),
        path_lower=np.zeros(3), path_upper=np.array([q_upper, 1.0, load_upper]),
        path_scale=np.array([q_upper if math.isfinite(q_upper) else 1000.0, 1.0,
                             load_upper if math.isfinite(load_upper) else 1.0]),
        boundary=functions.boundary(objective),
        boundary_names=("bending_rad", "v_inf_plus_sq_m2_s2",
                        "delta_i_rad" if objective == "v_s_plus" else "v_s_plus_m_s"),
        boundary_lower=np.array([0.0, 100.0**2, required]),
        boundary_upper=np.array([math.pi, inf, inf]),
        boundary_scale=np.array([1.0, 1.0e7, required_scale]),
    )



def lifted_guess(planar: TrajectorySolution | TrajectoryGuess) -> TrajectoryGuess:
    """A planar pass (states altitude, lon, speed, gamma; control lambda) as a 3-D one: in the
    entry plane (lat = heading = 0) at zero bank and bank rate."""
    x, n = planar.states, planar.states.shape[0]
    zero = np.zeros(n)
    states = np.column_stack([x[:, 0], x[:, 1], zero, x[:, 2], x[:, 3], zero, zero])
    return TrajectoryGuess(planar.time_s, states, np.column_stack([planar.controls[:, 0], zero]))


def as_guess(solution: TrajectorySolution) -> TrajectoryGuess:
    return TrajectoryGuess(solution.time_s, solution.states, solution.controls)


def outcome(functions: PlaneChangeFunctions, solution: TrajectorySolution) -> dict[str, float]:
    """V_s+, V_inf+, in-plane bending, total turn of V_inf and delta_i of a solution (from its
    entry and exit states)."""
    values = np.asarray(functions.outcome(solution.states[0], solution.states[-1],
                                          solution.final_time_s)).ravel()
    return {"v_s_plus_m_s": float(values[0]), "v_inf_plus_m_s": float(values[1]),
            "bending_in_plane_deg": math.degrees(values[2]),
            "turn_deg": math.degrees(values[3]), "delta_i_deg": math.degrees(values[4])}


def gravity_assist_plane_change(scenario: AgaScenario, periapsis_radii_m: np.ndarray,
                                clock_angles_rad: np.ndarray) -> dict[str, np.ndarray]:
    """The pure gravity assist's plane change: V_inf- turned by 2 asin(1/e) (periapsis radius
    r_p, no atmosphere) in the plane at the clock angle theta about V_inf- (theta = 0: the
    planar flyby toward V_p, theta = 90 deg: toward the frame's north), on the grid of both.
    Returns delta_i (rad), V_s+ (m/s), the periapsis radius and the clock angle, each (R, T)."""
    r_p, theta = np.meshgrid(np.asarray(periapsis_radii_m, dtype=float),
                             np.asarray(clock_angles_rad, dtype=float), indexing="ij")
    e = 1.0 + r_p * scenario.v_inf_minus_m_s**2 / scenario.mu_m3_s2
    bending = 2.0 * np.arcsin(1.0 / e)
    a, b, c = np.cos(bending), np.sin(bending) * np.cos(theta), np.sin(bending) * np.sin(theta)
    v_x, v_y, v_z = heliocentric_velocity_after_m_s(
        scenario.planet_speed_m_s, scenario.v_inf_minus_m_s, scenario.approach_angle_rad,
        a, b, c)
    return {"delta_i_rad": inclination_change_rad(v_x, v_z),
            "v_s_plus_m_s": np.sqrt(v_x**2 + v_y**2 + v_z**2),
            "periapsis_radius_m": r_p, "clock_angle_rad": theta}


def gravity_assist_trade(scenario: AgaScenario, inclination_changes_rad: np.ndarray,
                         periapsis_radii_m: np.ndarray, clock_angles_rad: np.ndarray
                         ) -> tuple[np.ndarray, float]:
    """The best V_s+ (m/s) of a pure gravity assist with delta_i >= each required value (nan
    where none of the grid reaches it), and the largest delta_i of the grid (rad)."""
    flyby = gravity_assist_plane_change(scenario, periapsis_radii_m, clock_angles_rad)
    delta_i, v_s = flyby["delta_i_rad"].ravel(), flyby["v_s_plus_m_s"].ravel()
    best = np.array([np.max(v_s[delta_i >= need]) if np.any(delta_i >= need) else np.nan
                     for need in np.asarray(inclination_changes_rad, dtype=float)])
    return best, float(np.max(delta_i))
