"""Point-mass equations of motion over a spherical, non-rotating planet (paper Eq. 2).

The standard entry equations (Vinh, Busemann & Culp, *Hypersonic and Planetary Entry Flight
Mechanics*, 1980), with inverse-square gravity g = mu / R^2:

    dR/dt     = V sin(gamma)
    dlon/dt   = V cos(gamma) cos(psi) / (R cos(lat))
    dlat/dt   = V cos(gamma) sin(psi) / R
    dV/dt     = -D/m - g sin(gamma)
    dgamma/dt = [L cos(sigma)/m - g cos(gamma) + V^2 cos(gamma)/R] / V
    dpsi/dt   = [L sin(sigma) / (m cos(gamma)) - V^2 cos(gamma) cos(psi) tan(lat) / R] / V

Conventions: R is the distance from the planet's centre (m); lon (the paper's vartheta) and lat
(its varphi) in rad; V the planet-relative speed (m/s); gamma the flight-path angle, positive
climbing; psi the heading measured from local east toward north (psi = 0 flies east, so the
planar case is a motion in longitude); sigma the bank angle, the angle between the lift vector and
the vertical plane holding the velocity, positive turning toward north. L and D are the lift and
drag forces per unit mass here (m/s^2: the accelerations), so the vehicle mass never enters.

The paper's printed Eq. 2 has two typesetting errors, corrected above: its fifth line is the
gamma equation, and drag decelerates (dV/dt = -D/m - g sin gamma).

Planar form (lat = psi = 0, sigma in {0, pi}): the signed lift acceleration L (negative = lift
toward the planet, the vehicle flying upside down) replaces L cos(sigma); it is the same function
with those arguments, not a second copy.

Every function is written with the operators of the `ops` argument, a namespace with sin, cos,
tan: numpy for numbers and arrays, casadi for symbolic expressions with exact derivatives. The
optimizers and the independent re-integration therefore use one definition.
"""

from __future__ import annotations

import numpy as np


def point_mass_rates(radius_m, lon_rad, lat_rad, speed_m_s, gamma_rad, psi_rad,
                     lift_m_s2, drag_m_s2, bank_rad, mu_m3_s2, ops=np):
    """Time derivatives (dR, dlon, dlat, dV, dgamma, dpsi) of the 3-D point-mass state."""
    sin, cos, tan = ops.sin, ops.cos, ops.tan
    g = mu_m3_s2 / radius_m**2
    cos_gamma = cos(gamma_rad)
    d_radius = speed_m_s * ops.sin(gamma_rad)
    d_lon = speed_m_s * cos_gamma * cos(psi_rad) / (radius_m * cos(lat_rad))
    d_lat = speed_m_s * cos_gamma * sin(psi_rad) / radius_m
    d_speed = -drag_m_s2 - g * sin(gamma_rad)
    d_gamma = (lift_m_s2 * cos(bank_rad) - g * cos_gamma
               + speed_m_s**2 * cos_gamma / radius_m) / speed_m_s
    d_psi = (lift_m_s2 * sin(bank_rad) / cos_gamma
             - speed_m_s**2 * cos_gamma * cos(psi_rad) * tan(lat_rad) / radius_m) / speed_m_s
    return d_radius, d_lon, d_lat, d_speed, d_gamma, d_psi


def planar_rates(radius_m, lon_rad, speed_m_s, gamma_rad, signed_lift_m_s2, drag_m_s2,
                 mu_m3_s2, ops=np):
    """(dR, dlon, dV, dgamma) of the planar motion: point_mass_rates at lat = psi = sigma = 0
    with a signed lift (negative toward the planet)."""
    d_radius, d_lon, _, d_speed, d_gamma, _ = point_mass_rates(
        radius_m, lon_rad, 0.0, speed_m_s, gamma_rad, 0.0, signed_lift_m_s2, drag_m_s2, 0.0,
        mu_m3_s2, ops)
    return d_radius, d_lon, d_speed, d_gamma
