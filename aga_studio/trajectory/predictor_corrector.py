"""A numerical predictor-corrector guidance for the AGA pass (issue 23 item 2).

What it follows. The structure of the numerical predictor-corrector aerocapture and skip-entry
guidances: each guidance cycle, predict the rest of the pass to the exit by integrating the
onboard model from the navigated state under a parameterized control profile, and correct the
profile's few parameters by a Newton-type step on the predicted objective, one step per cycle,
warm-started from the last cycle's parameters (Lu, Cerimele, Tigges & Matz, "Optimal aerocapture
guidance", JGCD 38(4), 2015: FNPAG, its two-phase profile with a switching time corrected once
per cycle; Brunner & Lu, "Skip entry trajectory planning and guidance", JGCD 31(5), 2008: the
prediction to the end of the flight each cycle). The onboard density estimate is theirs too (Lu
et al. 2015, section IV.C): measured drag over the model's drag at the navigated state, low-pass
filtered (aga_studio.trajectory.tracking.DensityEstimate), its ratio scaling the model's density
in the prediction. No code of theirs is used.

Why the profile is a feedback law, not an open-loop lambda(t). For aerocapture the vehicle flies
lift up, which is stable in altitude, and a prediction under a fixed bank profile is well
conditioned. The AGA pass is flown inverted (lambda < 0, lift toward the planet), where the
altitude is unstable (e-folding in ~20 s, docs/studies/flight.md): a prediction under a fixed
lambda over the remaining ~400 s amplifies any difference by e^20, and V_s+ keeps growing toward
the lambda where the pass no longer exits (measured: with a constant lambda after the heating arc
the best pass sat on that edge, 370 m/s below the refined optimum). So the profile here is a
feedback law of a few parameters and the prediction integrates the model under that law:

  dive (until the heating reaches DIVE_END_HEATING of the limit, the altitude h_hold, the
      bottom of the plunge, gamma >= 0, or the heating's peak above DIVE_PEAK_HEATING of the
      limit): lambda ramping linearly from 0 at the entry, lambda_1
      at DIVE_RAMP_S after it (the refined plans pull down ever harder as the air thickens),
      zero lift where the air is too thin to steer;
  hold (V > V_2): descend to the altitude h_hold and hold it (a flight-path angle commanded in
      proportion to the altitude error at the rate k_hold, reached by an inner loop at the rate
      k_gamma, which gives the lift: L = V gamma_dot + g cos gamma - V^2 cos gamma / R);
  exit (V <= V_2): lambda_3 fading linearly to zero EXIT_FADE_M above h_hold (the plans of
      mars_refinement hold an inverted lambda near -0.7 as they start to climb and let it fade
      on the way out), blended in from the hold's command over EXIT_BLEND_M_S below V_2.
Where a phase ends is tested once per prediction step (and once per guidance cycle in flight),
so an abrupt switch makes J a staircase in the parameter that times it, and a switch between
two ending tests with different timing makes it jump: the blend below V_2 and the dive's end at
the heating's peak keep J continuous where the corrector works (what was measured before and
after: EXIT_BLEND_M_S, _dive_over, docs/studies/flight.md).
In every phase a heating guard overrides the command where it would fly deeper: the lambda that
drives ln q toward the limit's at the rate k_path (d ln q/dt from the slopes of the onboard
heating in ln rho and V, of ln rho in h, and the speed rate with the drag at the lambda that
holds the present flight-path angle), the less negative of the two flown. So the refined plan's
shape (plunge, ride the heating limit down to a glide altitude, glide inverted near (L/D)max,
climb out) is the family, and the heating limit is held by the law, not by a penalty.

The corrector: J = V_s+ at the predicted exit (or -(bending - target)^2 scaled to m/s with a
target bending), minus HEATING_PENALTY_M_S per unit of predicted peak heating over the limit; a
prediction that does not exit (impact, capture, the time limit) has J = -inf. Each cycle one
parameter, in turn among those of the phases still ahead: J at p and p +- delta (one batch of
three predictions), the vertex of the parabola through them as the step, within a trust region;
beside a side that does not exit the step only moves away from it; the step is taken only if
its own prediction (a fourth) is no worse than the best of the three, else that best point (a
trust region's acceptance test). At the first cycle, the best point of a coarse grid, then
initial_iterations such steps; the same again, over the phases still ahead, in a cycle where
the profile and both neighbours stop exiting or the predicted J falls by more than the
guidance's RESTART_DROP_M_S (aga_studio.builtin.guidance) below the last cycle's.

Prediction: classical RK4 of the planar point-mass equations (aga_studio.physics.point_mass, the
one definition, compiled by numba) at a step of whole guidance periods (PREDICTION_STEP_S at 1
Hz), the law evaluated once per step and its C_L held over it as the flight holds it between
cycles (so that the prediction is the flight's own, to ~0.1 m/s in V_inf+ over a whole pass,
tests/test_guidance.py); the exit located by linear interpolation across the interface. The
onboard tables are the guidance's model (aga_studio.trajectory.tracking.PassModel) resampled
(density and C_L* on its own altitude nodes, C_D over (|lambda|, altitude) more coarsely) and
the onboard heating sampled over (ln rho, V); all uniform, interpolated linearly and clamped,
as PassModel's.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np

from aga_studio.physics.compiled import compile_cached
from aga_studio.physics.flyby import heliocentric_speed_after_m_s, planar_bending_rad
from aga_studio.physics.point_mass import point_mass_rates
from aga_studio.trajectory.tracking import TABLE_ALTITUDE_STEP_M, PassModel

#: the prediction's RK4 step (s) at a 1 Hz guidance: the command held over it, as the flight holds
#: it between cycles (at other rates the whole number of guidance periods nearest to it)
PREDICTION_STEP_S = 1.0
#: where the largest lift is below this fraction of the gravity-less-centrifugal balance the law
#: flies zero lift: its command would saturate and buy drag, not a change of path
LOW_AUTHORITY = 0.1
#: the dive's lambda ramps from 0 at the entry, reaching lambda_1 this long after it (s); the
#: family (a slope lambda_1 / DIVE_RAMP_S) is the same for any value, which only scales the
#: corrector's step and start grid in lambda_1 (the refined plans reach the heating limit at
#: 70-85 s, at lambda -1.2 to -2)
DIVE_RAMP_S = 60.0
#: the exit's lambda fades to zero this far above h_hold (m). Measured on soln1 (the best of the
#: family from the refined plan's state at 250 s, against the plan's own continuation): a fade
#: over 24, 36, 50, 77 km and none gave 3.4, 1.2, 1.2, 4.0 and 13 m/s less
EXIT_FADE_M = 40e3
#: the dive ends where the heating reaches this fraction of the limit (or the hold altitude, or
#: the bottom of the plunge, or the heating's peak above DIVE_PEAK_HEATING: _dive_over)
DIVE_END_HEATING = 0.98
DIVE_PEAK_HEATING = 0.95
#: the hold blends into the exit as the speed falls from V_2 to V_2 - EXIT_BLEND_M_S, so that
#: the command (and so J) is continuous in V_2: a switch at V_2 tested once per prediction step
#: made J a staircase in V_2 (measured: J constant over the ~8 m/s lost in one step, and the
#: corrector's parabola through three steps of it ran V_2 up and down by tens of m/s)
EXIT_BLEND_M_S = 50.0
#: the onboard C_D table, resampled from the model's (a finer one costs seconds of reset in
#: Python calls; C_D is smooth in both, the linear interpolation's error below 1e-3 relative)
DRAG_LAMBDA_STEP = 0.05
DRAG_ALTITUDE_STEP_M = 1000.0
#: the onboard heating table: ln rho every HEATING_LOG_DENSITY_STEP, V every HEATING_SPEED_STEP
HEATING_LOG_DENSITY_STEP = 0.05
HEATING_SPEED_STEP_M_S = 25.0
#: J's penalty per unit of predicted peak heating over the limit (m/s): 1 % over costs 100 m/s
HEATING_PENALTY_M_S = 1.0e4
#: the bending target's objective: (bending error, deg)^2 times this (m/s per deg^2)
BENDING_WEIGHT_M_S_DEG2 = 100.0

# Layout of the constants array of the compiled kernels.
(_MU, _RADIUS, _INTERFACE_RADIUS, _FLOOR_RADIUS, _AREA_PER_MASS, _LOG_Q_LIMIT, _LOG_RATIO,
 _LAM_LOW, _LAM_HIGH, _CL_MAX, _K_PATH, _K_GAMMA, _STEP, _TIME_LIMIT, _H0, _DH, _DRAG_DH,
 _DRAG_DLAM, _LOG_RHO0, _DLOG_RHO, _V0, _DV, _K_HOLD) = range(23)
_N_CONSTANTS = 23
# Columns of a prediction's result row.
_STATUS, _R_OUT, _LON_OUT, _V_OUT, _GAMMA_OUT, _PEAK_Q_RATIO, _TIME_OUT = range(7)
_N_RESULT = 7
_EXITED, _NOT_EXITED = 1.0, 0.0

_rates_of_state = numba.njit(point_mass_rates)


def _cell1(values, start, step, x):
    """(value, slope) of the linear interpolation on a uniform grid; clamped at its ends (the
    slope of the end cell)."""
    n = values.size - 1
    u = (x - start) / step
    i = min(max(int(math.floor(u)), 0), n - 1)
    slope = (values[i + 1] - values[i]) / step
    u = min(max(u - i, 0.0), 1.0)
    return values[i] + u * (values[i + 1] - values[i]), slope


_cell1_compiled = numba.njit(_cell1)


def _cell2(values, x0, dx, y0, dy, x, y):
    """(value, d/dx, d/dy) of the bilinear interpolation on a uniform grid, clamped at its
    edges (the slopes of the edge cell)."""
    nx, ny = values.shape[0] - 1, values.shape[1] - 1
    u = (x - x0) / dx
    v = (y - y0) / dy
    i = min(max(int(math.floor(u)), 0), nx - 1)
    j = min(max(int(math.floor(v)), 0), ny - 1)
    u = min(max(u - i, 0.0), 1.0)
    v = min(max(v - j, 0.0), 1.0)
    a, b = values[i, j], values[i, j + 1]
    c, d = values[i + 1, j], values[i + 1, j + 1]
    low, high = a + v * (b - a), c + v * (d - c)
    return (low + u * (high - low), (high - low) / dx,
            ((b - a) * (1.0 - u) + (d - c) * u) / dy)


_cell2_compiled = numba.njit(_cell2)


def _law(x, t, params, c, log_rho, cl_star, drag, log_q, out):
    """The profile's lambda at x = (R, lon, V, gamma) under params (h_hold, V_2, lambda_3,
    lambda_1, diving) (module docstring); out: lambda, the predicted heating over its limit,
    the drag and the lift accelerations (m/s^2)."""
    radius, speed, gamma = x[0], x[2], x[3]
    h = radius - c[_RADIUS]
    ln_rho, dln_rho_dh = _cell1_compiled(log_rho, c[_H0], c[_DH], h)
    ln_rho += c[_LOG_RATIO]
    cls = _cell1_compiled(cl_star, c[_H0], c[_DH], h)[0]
    per_mass = 0.5 * math.exp(ln_rho) * speed * speed * c[_AREA_PER_MASS]
    g = c[_MU] / (radius * radius)
    ln_q, dq_drho, dq_dv = _cell2_compiled(log_q, c[_LOG_RHO0], c[_DLOG_RHO], c[_V0], c[_DV],
                                           ln_rho, speed)
    # lift for a flight-path angle reached at the rate k_gamma: L = V gamma_dot + g cos - V^2 cos/R
    lift_scale = per_mass * cls
    balance = g * math.cos(gamma) - speed * speed * math.cos(gamma) / radius
    lam = c[_LAM_LOW]
    if lift_scale > 0.0:
        # descend to h_hold and hold it: a flight-path angle toward the altitude, reached by
        # the inner loop
        gamma_hold = math.asin(max(-0.5, min(0.5, -c[_K_HOLD] * (h - params[0]) / speed)))
        lam_hold = (speed * c[_K_GAMMA] * (gamma_hold - gamma) + balance) / lift_scale
        # the exit at lambda_3, fading linearly with the climb above h_hold; blended in from
        # the hold's as the speed falls from V_2 to V_2 - EXIT_BLEND_M_S
        lam_exit = params[2] * min(max(1.0 - (h - params[0]) / EXIT_FADE_M, 0.0), 1.0)
        to_exit = min(max((params[1] - speed) / EXIT_BLEND_M_S, 0.0), 1.0)
        lam = lam_hold + to_exit * (lam_exit - lam_hold)
        if params[4] > 0.0:  # the dive at lambda_1
            lam = params[3] * t / DIVE_RAMP_S
        if dq_drho > 0.0 and dln_rho_dh < 0.0:
            # the heating guard: d ln q/dt = dq_drho dln_rho_dh hdot + dq_dv Vdot
            # = -k_path (ln q - ln q_limit), never deeper than that; Vdot with the drag at the
            # lambda that holds the present flight-path angle (on the heating arc gamma turns
            # slowly, so that is the arc's lambda; with C_D*'s drag, 1/2.5 of the drag at
            # |lambda| ~2, the guard held the heating 2-4 % under the limit)
            lam_turn = min(max(balance / lift_scale, c[_LAM_LOW]), c[_LAM_HIGH])
            speed_rate = -per_mass * _cell2_compiled(
                drag, 0.0, c[_DRAG_DLAM], c[_H0], c[_DRAG_DH], abs(lam_turn), h)[0] \
                - g * math.sin(gamma)
            h_rate = ((-c[_K_PATH] * (ln_q - c[_LOG_Q_LIMIT]) - dq_dv * speed_rate)
                      / (dq_drho * dln_rho_dh))
            gamma_q = math.asin(max(-0.5, min(0.5, h_rate / speed)))
            lam = max(lam, (speed * c[_K_GAMMA] * (gamma_q - gamma) + balance) / lift_scale)
    lam = min(max(lam, c[_LAM_LOW]), c[_LAM_HIGH])
    if cls > 0.0 and abs(lam) * cls > c[_CL_MAX]:
        lam = math.copysign(c[_CL_MAX] / cls, lam)
    if per_mass * c[_CL_MAX] < LOW_AUTHORITY * abs(balance):
        lam = 0.0  # too thin to steer: fly the least drag
    out[0] = lam
    out[1] = math.exp(ln_q - c[_LOG_Q_LIMIT])
    out[2] = per_mass * _cell2_compiled(drag, 0.0, c[_DRAG_DLAM], c[_H0], c[_DRAG_DH],
                                        abs(lam), h)[0]
    out[3] = lift_scale * lam
    # d ln q/dt under this command: the density's rate along the descent, the speed's loss to
    # the drag and gravity
    out[4] = (dq_drho * dln_rho_dh * speed * math.sin(gamma)
              + dq_dv * (-out[2] - g * math.sin(gamma)))


_law_compiled = numba.njit(_law)


def _dive_over(x, params, heating, heating_rate, c):
    """Whether the dive of params ends at x = (R, lon, V, gamma) with the heating at this
    fraction of its limit and rising at heating_rate (d ln q/dt, 1/s): near the limit, at
    h_hold, at the bottom of the plunge (gamma >= 0: a dive too shallow to reach either would
    otherwise fly on into a skip-out, a cliff in J), or at the heating's peak if that is above
    DIVE_PEAK_HEATING. The last makes J continuous where the optimal dives end: a plunge whose
    heating peaks just under DIVE_END_HEATING ends at its peak, as one peaking just over it ends
    at the crossing, at nearly the same time (with gamma >= 0 alone it flew on several seconds
    to the bottom of the plunge: soln1 lost 9.9 and 10.7 m/s at two entries 2e-4 and 3e-4 deg
    off the nominal, its heating peaking at 0.977 of the limit). Not at any peak: a plunge whose
    heating stalls at 0.93 (soln3 0.03 deg steeper) then ended far above the limit, 84 m/s
    lost; the stall test's own edge, DIVE_PEAK_HEATING, lies away from the optimal dives."""
    return (heating >= DIVE_END_HEATING or x[0] - c[_RADIUS] <= params[0]
            or (heating_rate <= 0.0 and heating >= DIVE_PEAK_HEATING) or x[3] >= 0.0)


_dive_over_compiled = numba.njit(_dive_over)


def _held_rates(x, cl, c, log_rho, cl_star, drag, out):
    """d(R, lon, V, gamma)/dt with the lift coefficient cl held (as the flight holds it between
    guidance cycles): C_D at lambda = cl / C_L*(h) at the present altitude, as the flight's."""
    radius, speed = x[0], x[2]
    h = radius - c[_RADIUS]
    ln_rho = _cell1_compiled(log_rho, c[_H0], c[_DH], h)[0] + c[_LOG_RATIO]
    cls = _cell1_compiled(cl_star, c[_H0], c[_DH], h)[0]
    per_mass = 0.5 * math.exp(ln_rho) * speed * speed * c[_AREA_PER_MASS]
    lam = cl / cls if cls > 0.0 else 0.0
    drag_acc = per_mass * _cell2_compiled(drag, 0.0, c[_DRAG_DLAM], c[_H0], c[_DRAG_DH],
                                          abs(lam), h)[0]
    d = _rates_of_state(x[0], x[1], 0.0, x[2], x[3], 0.0, per_mass * cl, drag_acc, 0.0,
                        c[_MU], np)
    out[0], out[1], out[2], out[3] = d[0], d[1], d[3], d[4]


_held_rates_compiled = numba.njit(_held_rates)


def _predict(state, time_s, params, c, log_rho, cl_star, drag, log_q, results):
    """Predict from state (R, lon, V, gamma) at time_s under each row (h_hold, V_2, lambda_3,
    lambda_1, diving) of params; results row: (exited, exit R, lon, V, gamma, peak heating /
    limit, exit time). The law is evaluated once per step and its C_L held over the step (the
    flight's zero-order hold at the guidance cycle); a row's dive ends (diving 0) where the
    prediction's does."""
    k = np.empty((4, 4))
    y = np.empty(4)
    x = np.empty(4)
    new = np.empty(4)
    law = np.empty(5)
    p = np.empty(5)
    h = c[_STEP]
    for row in range(params.shape[0]):
        for i in range(4):
            x[i] = state[i]
        for i in range(5):
            p[i] = params[row, i]
        t = time_s
        peak = 0.0
        status = _NOT_EXITED
        while t < c[_TIME_LIMIT]:
            _law_compiled(x, t, p, c, log_rho, cl_star, drag, log_q, law)
            if p[4] > 0.0 and _dive_over_compiled(x, p, law[1], law[4], c):
                p[4] = 0.0  # the dive is over: this step already flies the next phase
                _law_compiled(x, t, p, c, log_rho, cl_star, drag, log_q, law)
            peak = max(peak, law[1])
            cl = law[0] * _cell1_compiled(cl_star, c[_H0], c[_DH], x[0] - c[_RADIUS])[0]
            _held_rates_compiled(x, cl, c, log_rho, cl_star, drag, k[0])
            for i in range(4):
                y[i] = x[i] + 0.5 * h * k[0, i]
            _held_rates_compiled(y, cl, c, log_rho, cl_star, drag, k[1])
            for i in range(4):
                y[i] = x[i] + 0.5 * h * k[1, i]
            _held_rates_compiled(y, cl, c, log_rho, cl_star, drag, k[2])
            for i in range(4):
                y[i] = x[i] + h * k[2, i]
            _held_rates_compiled(y, cl, c, log_rho, cl_star, drag, k[3])
            for i in range(4):
                new[i] = x[i] + h / 6.0 * (k[0, i] + 2.0 * (k[1, i] + k[2, i]) + k[3, i])
            if new[0] <= c[_FLOOR_RADIUS] or not math.isfinite(new[0]):
                break
            if x[0] < c[_INTERFACE_RADIUS] <= new[0]:
                w = (c[_INTERFACE_RADIUS] - x[0]) / (new[0] - x[0])
                for i in range(4):
                    results[row, 1 + i] = x[i] + w * (new[i] - x[i])
                results[row, _TIME_OUT] = t + w * h
                status = _EXITED
                break
            for i in range(4):
                x[i] = new[i]
            t += h
        results[row, _STATUS] = status
        results[row, _PEAK_Q_RATIO] = peak


_f8 = numba.float64
_f8_1d = numba.types.Array(_f8, 1, "C")
_f8_2d = numba.types.Array(_f8, 2, "C")
_predict_compiled = compile_cached(
    numba.void(_f8_1d, _f8, _f8_2d, _f8_1d, _f8_1d, _f8_1d, _f8_2d, _f8_2d, _f8_2d),
    _predict)


def _command(state, time_s, params, c, log_rho, cl_star, drag, log_q, out):
    _law_compiled(state, time_s, params, c, log_rho, cl_star, drag, log_q, out)


_command_compiled = compile_cached(
    numba.void(_f8_1d, _f8, _f8_1d, _f8_1d, _f8_1d, _f8_1d, _f8_2d, _f8_2d, _f8_1d),
    _command)


@dataclass(frozen=True)
class PassGoal:
    """What the corrector maximizes: the flyby (planet mu m^3/s^2, the planet's heliocentric
    speed m/s, the approach angle rad between V_inf- and V_p), the entry state it is measured
    from (lon rad, R m, V m/s, gamma rad: the interface crossing) and optionally a target
    bending (rad; None: maximize V_s+)."""

    mu_m3_s2: float
    planet_speed_m_s: float
    approach_angle_rad: float
    entry: tuple[float, float, float, float]
    target_bending_rad: float | None = None

    def objective(self, results: np.ndarray) -> np.ndarray:
        """J (m/s) of prediction rows (module docstring); -inf where the pass does not exit
        on a hyperbola."""
        lon_in, r_in, v_in, gamma_in = self.entry
        r, lon, v, gamma = (results[:, i] for i in (_R_OUT, _LON_OUT, _V_OUT, _GAMMA_OUT))
        with np.errstate(invalid="ignore", divide="ignore"):  # the rows that did not exit
            v_inf_sq = v * v - 2.0 * self.mu_m3_s2 / r
            ok = (results[:, _STATUS] == _EXITED) & (v_inf_sq > 0.0)
            bending = planar_bending_rad(lon_in, r_in, v_in, gamma_in, lon, r, v, gamma,
                                         self.mu_m3_s2)
            if self.target_bending_rad is None:
                value = heliocentric_speed_after_m_s(self.planet_speed_m_s,
                                                     np.sqrt(np.maximum(v_inf_sq, 0.0)),
                                                     self.approach_angle_rad, bending)
            else:
                value = -BENDING_WEIGHT_M_S_DEG2 * np.degrees(
                    bending - self.target_bending_rad) ** 2
        value = value - HEATING_PENALTY_M_S * np.maximum(results[:, _PEAK_Q_RATIO] - 1.0, 0.0)
        return np.where(ok, value, -np.inf)


@dataclass(frozen=True)
class CorrectorSettings:
    """k_path, k_gamma, k_hold: the law's rates (1/s) of its heating guard (ln q to the
    limit's), of its inner flight-path-angle loop and of its altitude hold; deltas: the
    parameters' finite-difference steps (h_hold m, V_2 m/s, lambda_3, lambda_1), the trust
    region a multiple max_step of them; heating_margin: the law holds the heating at this times
    the limit; step_s: the prediction's step (prediction_step_s of the guidance rate)."""

    k_path: float = 0.1
    k_gamma: float = 0.3
    deltas: tuple[float, float, float, float] = (100.0, 20.0, 0.02, 0.02)
    max_step: float = 3.0
    heating_margin: float = 1.0
    floor_altitude_m: float = 0.0
    time_limit_s: float = 3000.0
    k_hold: float = 0.03
    step_s: float = PREDICTION_STEP_S


class PassPredictor:
    """The onboard model as the compiled kernels take it, and the corrector (module
    docstring). heat_rate_w_m2: the onboard stagnation heating over (density kg/m^3, speed m/s)
    arrays; top_altitude_m: the model's top; entry_speed_m_s bounds the heating table."""

    def __init__(self, model: PassModel, heat_rate_w_m2: Callable[[np.ndarray, np.ndarray],
                                                                    np.ndarray],
                 heat_rate_limit_w_m2: float, mu_m3_s2: float, planet_radius_m: float,
                 interface_altitude_m: float, cl_max: float, entry_speed_m_s: float,
                 settings: CorrectorSettings):
        if not (heat_rate_limit_w_m2 > 0 and math.isfinite(heat_rate_limit_w_m2)):
            raise ValueError(f"the predictor-corrector needs a finite positive heating limit, "
                             f"got {heat_rate_limit_w_m2} W/m^2")
        self.settings = settings
        top = interface_altitude_m + 10e3
        h = np.arange(0.0, top + TABLE_ALTITUDE_STEP_M, TABLE_ALTITUDE_STEP_M)
        self.log_rho = np.array([model.log_density(float(v)) for v in h])
        self.cl_star = np.array([model.cl_star(float(v)) for v in h])
        lam = np.arange(0.0, max(map(abs, model.lambda_bounds)) + DRAG_LAMBDA_STEP,
                        DRAG_LAMBDA_STEP)
        h_drag = np.arange(0.0, top + DRAG_ALTITUDE_STEP_M, DRAG_ALTITUDE_STEP_M)
        self.drag = np.array([[model.drag_coefficient(float(a), float(b)) for b in h_drag]
                              for a in lam])
        # heating over ln rho from 1/100 of the model's thinnest to 10 x its densest (the
        # estimated ratio moves the density), V from 0.3 to 1.05 x the entry speed
        log_rho_grid = np.arange(self.log_rho.min() - math.log(100.0),
                                 self.log_rho.max() + math.log(10.0), HEATING_LOG_DENSITY_STEP)
        v_grid = np.arange(0.3 * entry_speed_m_s, 1.05 * entry_speed_m_s, HEATING_SPEED_STEP_M_S)
        rr, vv = np.meshgrid(np.exp(log_rho_grid), v_grid, indexing="ij")
        q = np.asarray(heat_rate_w_m2(rr.ravel(), vv.ravel()), dtype=float).reshape(rr.shape)
        self.log_q = np.ascontiguousarray(np.log(np.maximum(q, 1e-30)))
        c = np.zeros(_N_CONSTANTS)
        c[_MU], c[_RADIUS] = mu_m3_s2, planet_radius_m
        c[_INTERFACE_RADIUS] = planet_radius_m + interface_altitude_m
        c[_FLOOR_RADIUS] = planet_radius_m + settings.floor_altitude_m
        c[_AREA_PER_MASS] = model.area_per_mass_m2_kg
        c[_LOG_Q_LIMIT] = math.log(heat_rate_limit_w_m2 * settings.heating_margin)
        c[_LAM_LOW], c[_LAM_HIGH] = model.lambda_bounds
        c[_CL_MAX] = cl_max
        c[_K_PATH], c[_K_GAMMA], c[_K_HOLD] = settings.k_path, settings.k_gamma, settings.k_hold
        c[_STEP], c[_TIME_LIMIT] = settings.step_s, settings.time_limit_s
        c[_H0], c[_DH], c[_DRAG_DH] = 0.0, TABLE_ALTITUDE_STEP_M, DRAG_ALTITUDE_STEP_M
        c[_DRAG_DLAM] = DRAG_LAMBDA_STEP
        c[_LOG_RHO0], c[_DLOG_RHO] = float(log_rho_grid[0]), HEATING_LOG_DENSITY_STEP
        c[_V0], c[_DV] = float(v_grid[0]), HEATING_SPEED_STEP_M_S
        self.constants = c

    def set_density_ratio(self, ratio: float) -> None:
        self.constants[_LOG_RATIO] = math.log(ratio)

    def predict(self, state: np.ndarray, time_s: float, params: np.ndarray) -> np.ndarray:
        """Prediction rows (see _predict) of each (h_hold, V_2, lambda_3, lambda_1, diving) row
        of params from the planar state (R, lon, V, gamma) at time_s."""
        params = np.ascontiguousarray(params, dtype=float)
        results = np.zeros((params.shape[0], _N_RESULT))
        _predict_compiled(np.ascontiguousarray(state, dtype=float), float(time_s), params,
                          self.constants, self.log_rho, self.cl_star, self.drag, self.log_q,
                          results)
        return results

    def command(self, state: np.ndarray, time_s: float,
                params: np.ndarray) -> tuple[float, float, float]:
        """(lambda, predicted heating over its limit, its rate d ln q/dt 1/s) of the profile
        at the planar state (R, lon, V, gamma) under params (h_hold, V_2, lambda_3, lambda_1,
        diving)."""
        out = np.empty(5)
        _command_compiled(np.ascontiguousarray(state, dtype=float), float(time_s),
                          np.ascontiguousarray(params, dtype=float), self.constants,
                          self.log_rho, self.cl_star, self.drag, self.log_q, out)
        return float(out[0]), float(out[1]), float(out[4])

    def dive_over(self, state: np.ndarray, params: np.ndarray, heating: float,
                  heating_rate: float) -> bool:
        """Whether the dive of params (h_hold, V_2, lambda_3, lambda_1, diving) ends at the
        planar state (R, lon, V, gamma) with the heating at this fraction of the limit, rising
        at heating_rate (d ln q/dt 1/s; as the prediction ends it)."""
        return bool(_dive_over(state, params, heating, heating_rate, self.constants))

    def correct(self, state: np.ndarray, time_s: float, params: np.ndarray, goal: PassGoal,
                iterations: int = 1, first: int = 0) -> tuple[np.ndarray, float]:
        """params (h_hold, V_2, lambda_3, lambda_1, diving) after `iterations` corrector steps
        (module docstring), each along one parameter in turn from `first`, and the predicted J
        at the last evaluated centre. Only the parameters of the phases still ahead move."""
        p = np.array(params, dtype=float)
        deltas = np.asarray(self.settings.deltas, dtype=float)
        value = -math.inf
        for n in range(iterations):
            free = free_parameters(state, p)
            i = free[(first + n) % len(free)]
            trial = np.repeat(p[None, :], 3, axis=0)
            trial[1, i] -= deltas[i]
            trial[2, i] += deltas[i]
            j = goal.objective(self.predict(state, time_s, trial))
            value = float(j[0])
            step = parabola_step(j[1], j[0], j[2], self.settings.max_step)
            if step == 0.0:
                continue
            # a trust region's acceptance test: the step's own prediction (one more per cycle),
            # kept only if it is no worse than the best of the three points it came from, else
            # that best point. A parabola through three samples of a J with kinks (the peak
            # heating's penalty switches between prediction steps) can step to worse; taken
            # unchecked, such steps made V_s+ wander by several m/s with the entry (measured,
            # soln3 over 18 entries up to 3e-2 deg off: -2.3 to -5.5 m/s under the refined
            # before this test and the dive's peak test, -1.7 to -4.1 with both)
            moved = p.copy()
            moved[i] += deltas[i] * step
            j_moved = float(goal.objective(self.predict(state, time_s, moved[None, :]))[0])
            best = int(np.argmax(j))
            if j_moved >= j[best]:
                p, value = moved, j_moved
            elif best > 0:
                p, value = trial[best].copy(), float(j[best])
        return p, value


def prediction_step_s(rate_hz: float) -> float:
    """The prediction's step at a guidance rate: the whole number of guidance periods (at least
    one) nearest to PREDICTION_STEP_S."""
    period = 1.0 / rate_hz
    return period * max(1, round(PREDICTION_STEP_S / period))


def free_parameters(state: np.ndarray, params: np.ndarray) -> tuple[int, ...]:
    """The indices of the parameters (h_hold, V_2, lambda_3, lambda_1) of the phases still
    ahead at the planar state (R, lon, V, gamma): all while diving, then those of the hold and
    the exit, then lambda_3."""
    return (0, 1, 2, 3) if params[4] > 0 else (0, 1, 2) if state[2] > params[1] else (2,)


def parabola_step(minus: float, centre: float, plus: float, max_step: float) -> float:
    """The step (in units of the finite-difference delta) to the vertex of the parabola through
    J(-1), J(0), J(+1), within +-max_step; toward the better side by max_step where the
    parabola is not concave; beside a side that does not exit (J = -inf), away from it if the
    other side is better, else no step (the centre keeps one delta from the edge)."""
    finite = [math.isfinite(v) for v in (minus, centre, plus)]
    if not any(finite):
        return 0.0
    if not all(finite):
        if finite[0] and not finite[2]:
            return -max_step if not finite[1] or minus >= centre else 0.0
        if finite[2] and not finite[0]:
            return max_step if not finite[1] or plus >= centre else 0.0
        if not finite[1]:  # both sides exit, the centre does not: a fold, take the better side
            return max_step if plus >= minus else -max_step
        return 0.0
    curvature = plus - 2.0 * centre + minus
    if curvature >= 0.0:
        return max_step if plus > minus else -max_step if minus > plus else 0.0
    return min(max(-(plus - minus) / (2.0 * curvature), -max_step), max_step)
