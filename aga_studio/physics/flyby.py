"""Patched-conic gravity assist in the plane of the flyby (no atmosphere).

Conventions (docs/derivations.md §2, derived from the paper's
Tables 2-3): the approach angle alpha is the angle between the incoming hyperbolic excess velocity
V_inf- and the planet's heliocentric velocity V_p; a bending delta turns V_inf toward V_p, so the
outgoing angle is alpha - delta. Heliocentric speed V_s = |V_p + V_inf|.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def hyperbola_eccentricity(v_inf_m_s, periapsis_radius_m, mu_m3_s2):
    """Eccentricity e = 1 + r_p V_inf^2 / mu of a flyby hyperbola."""
    v_inf = np.asarray(v_inf_m_s, dtype=float)
    return 1.0 + np.asarray(periapsis_radius_m, dtype=float) * v_inf**2 / mu_m3_s2


def half_deflection_rad(v_inf_m_s, periapsis_radius_m, mu_m3_s2):
    """Half of the turn angle of a hyperbola, asin(1/e), in rad."""
    return np.arcsin(1.0 / hyperbola_eccentricity(v_inf_m_s, periapsis_radius_m, mu_m3_s2))


def heliocentric_speed_m_s(planet_speed_m_s, v_inf_m_s, angle_rad):
    """|V_p + V_inf| for an angle between the two vectors (law of cosines)."""
    vp = np.asarray(planet_speed_m_s, dtype=float)
    v = np.asarray(v_inf_m_s, dtype=float)
    return np.sqrt(vp**2 + v**2 + 2.0 * vp * v * np.cos(angle_rad))


@dataclass(frozen=True)
class FlybyResult:
    """Outcome of a planar patched-conic flyby; every field broadcasts like the inputs."""

    v_inf_minus_m_s: np.ndarray
    v_s_minus_m_s: np.ndarray
    periapsis_radius_m: np.ndarray
    eccentricity: np.ndarray
    bending_rad: np.ndarray
    v_inf_plus_m_s: np.ndarray
    v_s_plus_m_s: np.ndarray


def gravity_assist(
    v_inf_minus_m_s, approach_angle_rad, planet_speed_m_s, periapsis_radius_m, mu_m3_s2
) -> FlybyResult:
    """Unpowered flyby: V_inf is conserved in magnitude and turned by 2 asin(1/e)."""
    v_inf = np.asarray(v_inf_minus_m_s, dtype=float)
    r_p = np.asarray(periapsis_radius_m, dtype=float)
    e = hyperbola_eccentricity(v_inf, r_p, mu_m3_s2)
    bending = 2.0 * np.arcsin(1.0 / e)
    return FlybyResult(
        v_inf_minus_m_s=v_inf,
        v_s_minus_m_s=heliocentric_speed_m_s(planet_speed_m_s, v_inf, approach_angle_rad),
        periapsis_radius_m=r_p,
        eccentricity=e,
        bending_rad=bending,
        v_inf_plus_m_s=v_inf,
        v_s_plus_m_s=heliocentric_speed_m_s(
            planet_speed_m_s, v_inf, np.asarray(approach_angle_rad) - bending
        ),
    )


def periapsis_speed_m_s(v_inf_m_s, radius_m, mu_m3_s2):
    """Speed on a hyperbola at radius r: V = sqrt(V_inf^2 + 2 mu / r) (vis-viva)."""
    return np.sqrt(np.asarray(v_inf_m_s, dtype=float) ** 2 + 2.0 * mu_m3_s2 / np.asarray(
        radius_m, dtype=float))


# --- Hyperbolas through an arbitrary state (the atmosphere interface), for the refined pass. ---
# These take an `ops` namespace (numpy, or casadi for exact derivatives in the optimizers), like
# aga_studio.physics.point_mass.


def true_anomaly_rad(radius_m, speed_m_s, gamma_rad, mu_m3_s2, ops=np):
    """(true anomaly f, eccentricity e) of the conic through a state (r, V, flight-path angle):
    e cos f = r V^2 cos^2(gamma) / mu - 1 and e sin f = r V^2 sin(gamma) cos(gamma) / mu."""
    k = radius_m * speed_m_s**2 / mu_m3_s2
    e_cos = k * ops.cos(gamma_rad) ** 2 - 1.0
    e_sin = k * ops.sin(gamma_rad) * ops.cos(gamma_rad)
    return ops.arctan2(e_sin, e_cos), ops.sqrt(e_cos**2 + e_sin**2)


def excess_speed_m_s(radius_m, speed_m_s, mu_m3_s2, ops=np):
    """V_inf = sqrt(V^2 - 2 mu / r) of the hyperbola through a state (vis-viva)."""
    return ops.sqrt(speed_m_s**2 - 2.0 * mu_m3_s2 / radius_m)


def planar_bending_rad(entry_lon_rad, entry_radius_m, entry_speed_m_s, entry_gamma_rad,
                       exit_lon_rad, exit_radius_m, exit_speed_m_s, exit_gamma_rad, mu_m3_s2,
                       ops=np):
    """Angle from the incoming to the outgoing asymptote of a planar pass that enters the
    atmosphere at one state and leaves it at another (motion toward increasing longitude).

    The velocity direction at longitude lon is lon + pi/2 - gamma; on a hyperbola it tends to
    omega - f_inf + pi before the pass and omega + f_inf after it (omega = lon - f, f_inf =
    acos(-1/e)). So bending = (exit_lon - entry_lon) + (f_inf+ - f_exit) + (f_inf- + f_entry) - pi,
    which for a pass without atmosphere (one conic) is 2 asin(1/e), the gravity assist.
    """
    f_in, e_in = true_anomaly_rad(entry_radius_m, entry_speed_m_s, entry_gamma_rad, mu_m3_s2, ops)
    f_out, e_out = true_anomaly_rad(exit_radius_m, exit_speed_m_s, exit_gamma_rad, mu_m3_s2, ops)
    f_inf_in = ops.arccos(-1.0 / e_in)
    f_inf_out = ops.arccos(-1.0 / e_out)
    return (exit_lon_rad - entry_lon_rad) + (f_inf_out - f_out) + (f_inf_in + f_in) - np.pi


def heliocentric_speed_after_m_s(planet_speed_m_s, v_inf_plus_m_s, approach_angle_rad,
                                 bending_rad, ops=np):
    """V_s+ = |V_p + V_inf+| with the outgoing angle alpha - bending (this module's convention),
    written with `ops` (heliocentric_speed_m_s is the numpy form)."""
    return ops.sqrt(planet_speed_m_s**2 + v_inf_plus_m_s**2 + 2.0 * planet_speed_m_s
                    * v_inf_plus_m_s * ops.cos(approach_angle_rad - bending_rad))
