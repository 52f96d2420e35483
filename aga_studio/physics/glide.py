"""Equilibrium-glide aerogravity assist (the paper's simplified model: Eq. 1 and section IV).

The vehicle follows the incoming hyperbola to its periapsis at r = R + h (no atmosphere above h),
then flies a circular arc at constant r and density, and leaves on the outgoing hyperbola.

Along the arc (Eq. 1, lift positive away from the planet):
    radial:      V^2/r = g - rho S C_L V^2 / (2 m)    =>  C_L = 2 m (g - V^2/r) / (rho S V^2)
    tangential:  dV/dt = -rho S C_D V^2 / (2 m),  dtheta/dt = V/r,  g = mu/r^2.
Above circular speed C_L < 0: the lift points toward the planet and the vehicle flies upside down.
The drag polar is a property of the vehicle, so it is evaluated at |C_L| (the inverted vehicle
produces its own positive lift, pointed at the planet).

Integration. C_L depends on V only, so the tangential equation is separable. With
sigma = ln((V0^2 - g r) / (V^2 - g r)) as the independent variable it becomes exactly
    dtheta/dsigma = |C_L| / (2 C_D) = (L/D)/2,   dt/dsigma = (r/V) dtheta/dsigma,
    V^2(sigma) = g r + (V0^2 - g r) e^-sigma,
so theta and t are quadratures of smooth functions of sigma (composite Gauss-Legendre, vectorized;
a constant L/D gives the closed form V^2 - g r = (V0^2 - g r) exp(-2 theta / (L/D)) exactly).
sigma runs from 0 (entry, V = V0) to ln(e-) (V^2 = 2 mu / r, V_inf+ = 0), e- = 1 + r V_inf-^2/mu:
any exit on that range leaves on a hyperbola.

Exit. At every point the outgoing hyperbola has V_inf+^2 = V^2 - 2 mu/r and half-deflection
asin(1/e+), e+ = 1 + r V_inf+^2/mu. Total bending = asin(1/e-) + theta + asin(1/e+); the turn is
toward V_p (outgoing angle alpha - bending, flyby.py's convention) and the exit maximizes
V_s+ = |V_p + V_inf+|: the best grid point, refined by Brent's bounded search on the quadrature.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from aga_studio.physics.domain import ModelDomainError
from aga_studio.physics.flyby import half_deflection_rad, heliocentric_speed_m_s

# Gauss-Legendre nodes on [0, 1] for the per-panel quadrature (4 points: exact to degree 7).
_GL_X, _GL_W = np.polynomial.legendre.leggauss(4)
_GL_X = 0.5 * (_GL_X + 1.0)
_GL_W = 0.5 * _GL_W
# ... and the 8 nodes on [0, 1] of the exit search's interpolant (_GL8_INTEGRAL integrates it)
_GL8_X = 0.5 * (np.polynomial.legendre.leggauss(8)[0] + 1.0)


def _gauss_legendre_integrals(n: int) -> np.ndarray:
    """(n, n + 1): with f_k the values of f at the n Gauss-Legendre nodes on [0, 1], f @ this
    gives the power-series coefficients in x = 2 tau - 1 (in [-1, 1]) of the integral from 0 to
    tau of f's interpolating polynomial. The interpolant's Legendre coefficients come from the
    rule's discrete orthogonality (exact to degree 2n - 1), so nothing ill-conditioned is
    inverted; the Legendre series is then rewritten as a power series on [-1, 1]."""
    legendre = np.polynomial.legendre
    x, w = legendre.leggauss(n)
    # a_j = (2j + 1)/2 sum_k w_k P_j(x_k) f_k
    to_series = legendre.legvander(x, n - 1) * (w * 0.5)[:, None] * (2 * np.arange(n) + 1)
    # the integral in tau from 0 (x = -1): d tau = dx / 2
    integrate = np.array([legendre.legint(row, lbnd=-1, scl=0.5) for row in np.eye(n)])
    to_power = np.zeros((n + 1, n + 1))
    for degree in range(n + 1):  # row: P_degree as a power series (leg2poly trims zeros)
        to_power[degree, : degree + 1] = legendre.leg2poly(np.eye(n + 1)[degree])
    return to_series @ integrate @ to_power


_GL8_INTEGRAL = _gauss_legendre_integrals(8)


#: the golden-section fraction (3 - sqrt 5) / 2 of Brent's search
_GOLDEN_FRACTION = (3.0 - math.sqrt(5.0)) / 2.0
_SQRT_EPS = math.sqrt(np.finfo(float).eps)


def _bounded_max(f: Callable[[float], float], lo: float, hi: float,
                 xatol: float) -> tuple[float, float]:
    """(x, f(x)) at the maximum of f on (lo, hi), f unimodal there: Brent's method (Brent 1973,
    "Algorithms for Minimization without Derivatives", ch. 5: parabolic steps through the best
    three points where they stay inside the bracket and shrink, golden-section steps otherwise),
    x to sqrt(eps) |x| + xatol / 3. The bounds are never evaluated. Scalar Python on purpose:
    the ~12 calls of f cost less than scipy's minimize_scalar's own overhead per glide, and
    importing scipy.optimize costs 0.8 G instructions in every worker process."""
    a, b = lo, hi
    x = w = v = a + _GOLDEN_FRACTION * (b - a)
    fx = fw = fv = -f(x)  # minimized
    step = previous_step = 0.0
    while True:
        middle = 0.5 * (a + b)
        tol = _SQRT_EPS * abs(x) + xatol / 3.0
        if abs(x - middle) <= 2.0 * tol - 0.5 * (b - a):
            return x, -fx
        parabolic = False
        if abs(previous_step) > tol:  # the parabola through x, w and v
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            # trusted if it moves less than half the step before last and stays inside
            if abs(p) < abs(0.5 * q * previous_step) and q * (a - x) < p < q * (b - x):
                previous_step, step = step, p / q
                parabolic = True
                if (x + step) - a < 2.0 * tol or b - (x + step) < 2.0 * tol:
                    step = tol if x < middle else -tol
        if not parabolic:  # golden section into the larger part
            previous_step = (b - x) if x < middle else (a - x)
            step = _GOLDEN_FRACTION * previous_step
        u = x + (step if abs(step) >= tol else math.copysign(tol, step))
        fu = -f(u)
        if fu <= fx:
            if u < x:
                b = x
            else:
                a = x
            v, fv, w, fw, x, fx = w, fw, x, fx, u, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v in (x, w):
                v, fv = u, fu


def _horner(coefficients: list[float], x: float) -> float:
    """A power series at one point, in float arithmetic (no numpy per-call overhead)."""
    value = 0.0
    for coefficient in reversed(coefficients):
        value = value * x + coefficient
    return value

DragPolar = Callable[[np.ndarray], np.ndarray]


def quadratic_polar(p1: float, p2: float, p3: float) -> DragPolar:
    """Paper Eq. 14: C_D = p1 C_L^2 + p2 C_L + p3 (C_L >= 0 in the vehicle's own sense)."""

    def polar(cl):
        return (p1 * cl + p2) * cl + p3

    return polar


def constant_lift_to_drag_polar(lift_to_drag: float) -> DragPolar:
    """C_D = C_L / (L/D): the polar of the closed-form test case."""

    def polar(cl):
        return cl / lift_to_drag

    return polar


@dataclass(frozen=True)
class GlideHistory:
    """The arc from entry to the chosen exit; arrays of one length (entry first, exit last).

    cl is signed as in Eq. 1 (negative: lift toward the planet); cd is the polar at |cl|.
    q_stag_w_m2 is the heating callable's value (W/m^2), None without one.
    """

    time_s: np.ndarray
    arc_angle_deg: np.ndarray
    speed_m_s: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    q_stag_w_m2: np.ndarray | None


@dataclass(frozen=True)
class GlideResult:
    """Outcome of one equilibrium-glide AGA. Speeds m/s, angles deg, time s.

    bending_deg = incoming_half_deflection_deg + atmospheric_bending_deg
    + outgoing_half_deflection_deg. cl_required_max is the largest |C_L| the arc needs (at entry,
    since |C_L| falls with V). When infeasible, the trajectory fields are NaN, history is None,
    infeasible_reason names the cause and violation > 0 measures it (relative C_L excess).
    """

    v_s_plus_m_s: float
    v_s_minus_m_s: float
    bending_deg: float
    atmospheric_bending_deg: float
    incoming_half_deflection_deg: float
    outgoing_half_deflection_deg: float
    v_inf_plus_m_s: float
    entry_speed_m_s: float
    exit_speed_m_s: float
    time_in_atmosphere_s: float
    cl_required_max: float
    feasible: bool
    infeasible_reason: str | None
    violation: float
    history: GlideHistory | None


def _as_polar(drag_polar) -> DragPolar:
    if callable(drag_polar):
        return drag_polar
    coefficients = tuple(float(p) for p in drag_polar)
    if len(coefficients) != 3:
        raise ValueError("a drag polar is a callable C_D(|C_L|) or the Eq. 14 triple (p1, p2, p3)")
    return quadratic_polar(*coefficients)


def equilibrium_glide(
    *,
    mass_kg: float,
    reference_area_m2: float,
    density_kg_m3: float,
    mu_m3_s2: float,
    planet_radius_m: float,
    altitude_m: float,
    v_inf_minus_m_s: float,
    planet_speed_m_s: float,
    approach_angle_rad: float,
    drag_polar: DragPolar | Sequence[float],
    cl_max: float = math.inf,
    heating: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    n_panels: int = 256,
) -> GlideResult:
    """Fly one equilibrium glide and pick the exit that maximizes V_s+.

    drag_polar: a vectorized callable C_D(|C_L|) or the Eq. 14 coefficients (p1, p2, p3);
    cl_max: the attainable |C_L| of the polar. heating(density_kg_m3, speed_m_s) -> W/m^2
    (vectorized over speed) is evaluated along the history. n_panels sets the quadrature grid
    (more are used automatically when the arc is long, so the exit search resolves < 0.6 deg).
    """
    if mass_kg <= 0 or reference_area_m2 <= 0 or density_kg_m3 <= 0 or v_inf_minus_m_s <= 0:
        raise ValueError("mass, reference area, density and V_inf- must be positive")
    if not cl_max > 0:
        raise ValueError("cl_max, the attainable |C_L|, must be positive")
    polar = _as_polar(drag_polar)
    r = planet_radius_m + altitude_m
    gr = mu_m3_s2 / r  # g r = circular speed squared
    v0_sq = v_inf_minus_m_s**2 + 2.0 * gr
    loading = 2.0 * mass_kg / (density_kg_m3 * reference_area_m2 * r)  # |C_L| = loading(1 - gr/V^2)
    delta_in = float(half_deflection_rad(v_inf_minus_m_s, r, mu_m3_s2))
    v_s_minus = float(heliocentric_speed_m_s(planet_speed_m_s, v_inf_minus_m_s, approach_angle_rad))

    cl_entry = loading * (1.0 - gr / v0_sq)
    if cl_entry > cl_max:
        nan = math.nan
        return GlideResult(nan, v_s_minus, nan, nan, math.degrees(delta_in), nan, nan,
                           math.sqrt(v0_sq), nan, nan, cl_entry, False,
                           "cl_required_exceeds_limit", cl_entry / cl_max - 1.0, None)

    excess0 = v0_sq - gr  # V^2 - g r at entry
    sigma_max = math.log(excess0 / gr)  # = ln(e-): where V^2 = 2 g r

    def speed_sq(sigma):
        return gr + excess0 * np.exp(-sigma)

    def rates(sigma):
        """(dtheta/dsigma, dt/dsigma, |C_L|, C_D) at sigma."""
        u = speed_sq(sigma)
        cl = loading * (1.0 - gr / u)
        cd = polar(cl)
        with np.errstate(divide="ignore", invalid="ignore"):  # a bad polar is reported below
            dtheta = 0.5 * cl / cd
        return dtheta, dtheta * r / np.sqrt(u), cl, cd

    def quadrature(edges):
        """Cumulative theta and t at the edges (composite 4-point Gauss-Legendre)."""
        width = np.diff(edges)
        nodes = edges[:-1, None] + width[:, None] * _GL_X
        dtheta, dt, _, cd = rates(nodes)
        if np.any(~(cd > 0.0)):
            raise ModelDomainError("the drag polar gives C_D <= 0 on the flown |C_L| range: "
                                   "the glide needs C_D > 0")
        theta = np.concatenate(([0.0], np.cumsum(width * (dtheta @ _GL_W))))
        time = np.concatenate(([0.0], np.cumsum(width * (dt @ _GL_W))))
        return theta, time

    def v_s_plus(sigma, theta):
        v_inf_sq = np.maximum(speed_sq(sigma) - 2.0 * gr, 0.0)
        v_inf = np.sqrt(v_inf_sq)
        bending = delta_in + theta + half_deflection_rad(v_inf, r, mu_m3_s2)
        return heliocentric_speed_m_s(planet_speed_m_s, v_inf, approach_angle_rad - bending)

    edges = np.linspace(0.0, sigma_max, n_panels + 1)
    theta, time = quadrature(edges)
    # A long arc (high L/D) needs a finer grid for the exit search: aim at <= 0.01 rad per panel.
    needed = int(min(math.ceil(theta[-1] / 0.01), 20000))
    if needed > n_panels:
        edges = np.linspace(0.0, sigma_max, needed + 1)
        theta, time = quadrature(edges)
    v_s = v_s_plus(edges, theta)
    best = int(np.argmax(v_s))

    # Refine between the neighbouring grid points. There theta and t are integrals of the
    # interpolating polynomials of their rates at 8 Gauss-Legendre nodes (one vectorized call of
    # the polar; at the interval's end exactly the 8-point Gauss-Legendre rule), so that the
    # search itself is scalar arithmetic.
    lo = edges[max(best - 1, 0)]
    hi = edges[min(best + 1, edges.size - 1)]
    width = hi - lo
    dtheta_nodes, dt_nodes, _, _ = rates(lo + width * _GL8_X)
    theta_coefficients = width * (dtheta_nodes @ _GL8_INTEGRAL)
    time_coefficients = width * (dt_nodes @ _GL8_INTEGRAL)
    theta_lo = theta[max(best - 1, 0)]

    theta_series = theta_coefficients.tolist()
    theta_series_lo = _horner(theta_series, -1.0)  # subtracted: theta_at(lo) is theta_lo exactly

    def theta_at(sigma: float) -> float:
        return theta_lo + (_horner(theta_series, 2.0 * (sigma - lo) / width - 1.0)
                           - theta_series_lo)

    def v_s_exit(sigma: float) -> float:
        """v_s_plus at one sigma, in float arithmetic: the search calls it a dozen times, and
        numpy's per-call overhead on scalars was most of the glide's time."""
        v_inf = math.sqrt(max(gr + excess0 * math.exp(-sigma) - 2.0 * gr, 0.0))
        e_out = 1.0 + r * v_inf**2 / mu_m3_s2
        bending = delta_in + theta_at(sigma) + math.asin(1.0 / e_out)
        return math.sqrt(planet_speed_m_s**2 + v_inf**2 + 2.0 * planet_speed_m_s * v_inf
                         * math.cos(approach_angle_rad - bending))

    sigma_exit, v_s_searched = _bounded_max(v_s_exit, lo, hi, 1e-10 * max(sigma_max, 1.0))
    # The search never evaluates the bounds themselves: keep a grid point if it is better.
    if v_s[best] >= v_s_searched:
        sigma_exit = float(edges[best])
    theta_exit = theta_at(sigma_exit)
    time_series = time_coefficients.tolist()
    time_exit = time[max(best - 1, 0)] + (
        _horner(time_series, 2.0 * (sigma_exit - lo) / width - 1.0) - _horner(time_series, -1.0))

    u_exit = float(speed_sq(sigma_exit))
    v_inf_plus = math.sqrt(max(u_exit - 2.0 * gr, 0.0))
    delta_out = float(half_deflection_rad(v_inf_plus, r, mu_m3_s2))
    bending = delta_in + theta_exit + delta_out
    v_s_best = float(heliocentric_speed_m_s(planet_speed_m_s, v_inf_plus,
                                            approach_angle_rad - bending))

    # History: grid points before the exit, then the exit itself.
    keep = edges < sigma_exit
    sigma_hist = np.append(edges[keep], sigma_exit)
    _, _, cl_abs, cd = rates(sigma_hist)
    speed = np.sqrt(speed_sq(sigma_hist))
    history = GlideHistory(
        time_s=np.append(time[keep], time_exit),
        arc_angle_deg=np.degrees(np.append(theta[keep], theta_exit)),
        speed_m_s=speed,
        cl=-cl_abs,  # super-circular arc: lift toward the planet
        cd=cd,
        q_stag_w_m2=None if heating is None else np.asarray(
            heating(np.full(speed.shape, density_kg_m3), speed)),
    )
    return GlideResult(
        v_s_plus_m_s=v_s_best,
        v_s_minus_m_s=v_s_minus,
        bending_deg=math.degrees(bending),
        atmospheric_bending_deg=math.degrees(theta_exit),
        incoming_half_deflection_deg=math.degrees(delta_in),
        outgoing_half_deflection_deg=math.degrees(delta_out),
        v_inf_plus_m_s=v_inf_plus,
        entry_speed_m_s=math.sqrt(v0_sq),
        exit_speed_m_s=math.sqrt(u_exit),
        time_in_atmosphere_s=float(time_exit),
        cl_required_max=float(cl_entry),
        feasible=True,
        infeasible_reason=None,
        violation=0.0,
        history=history,
    )
