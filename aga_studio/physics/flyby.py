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
