"""Tracking a refined AGA pass: time-varying LQR (neighbouring-optimal feedback) around it.

The plan is a refinement's solution (aga_studio.trajectory.aga: states altitude, longitude,
speed, flight-path angle; control lambda = C_L / C_L*(h)). The gains come from the same dynamics
the refinement optimized (its casadi function, built from the one point_mass_rates), linearized
along the plan by casadi's exact Jacobians, so a new vehicle needs no hand tuning:

1. The plan flown densely: every multiple-shooting segment is re-integrated from its node
   (fixed RK4, the plan's own control interpolation) and sampled at the guidance cycles
   t_k = k / rate_hz. Integrating the whole pass from the entry instead would not reproduce the
   plan: the inverted pass is unstable in altitude and amplifies the transcription's defects.
2. The discrete linearization of one guidance cycle under the flight's zero-order hold
   (aga_studio.physics.flight: lambda held over the cycle, `substeps` RK4 steps):
   dx_{k+1} = A_k dx_k + B_k dlambda_k, A_k and B_k the Jacobians of the cycle's flow.
3. The finite-horizon discrete Riccati recursion backward from the plan's exit
   (Bryson & Ho, *Applied Optimal Control*, 1975, sections 5.2 and 6.3; the time-varying LQR
   that neighbouring-optimal feedback reduces to for a quadratic cost about the nominal):
       K_k = (R + B_k' P_{k+1} B_k)^-1 B_k' P_{k+1} A_k
       P_k = Q + A_k' P_{k+1} (A_k - B_k K_k),   P_N = Q,
   on the states that drive the dynamics (altitude, speed, flight-path angle: the longitude
   enters no rate), with Bryson's rule for the weights: Q = diag(1 / tolerance^2), R the same
   for lambda (the tolerances are the guidance's parameters, not the vehicle's).

The command is lambda_k = lambda_nominal(t_k) - K_k (x - x_nominal(t_k)).

The onboard density estimate (as aerocapture predictor-correctors form it, e.g. Lu, Cerimele,
Tigges & Matz, "Optimal aerocapture guidance", JGCD 38(4), 2015, section IV.C): the ratio of the
measured drag acceleration to the model's at the navigated state, low-pass filtered. The tracking
law replaces the navigated altitude by the density altitude, where the model atmosphere has the
estimated density: in a denser atmosphere the vehicle then flies higher, at the planned density,
so that its planned heating and aerodynamic forces, not its planned geometric altitude, are kept.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from aga_studio.trajectory.aga import AgaFunctions, AgaVehicle
from aga_studio.trajectory.ocp import TrajectorySolution

if TYPE_CHECKING:  # casadi (~0.2 s) is imported by the functions that build expressions
    import casadi as ca

#: the states the feedback acts on: altitude, speed, flight-path angle (indices of the plan's)
FEEDBACK_STATES = (0, 2, 3)
#: the onboard model's tables (PassModel.of): altitude and lambda spacing
TABLE_ALTITUDE_STEP_M = 50.0
TABLE_LAMBDA_STEP = 0.01
TABLE_DRAG_ALTITUDE_STEP_M = 250.0


@dataclass(frozen=True)
class PassModel:
    """The model of the planned pass a guidance predicts with (the refinement's own).

    dynamics: casadi Function (x (4,), u (1,)) -> dx/dt of aga_studio.trajectory.aga;
    log_density: altitude (m) -> ln(rho / (kg/m^3)); drag_coefficient: (lambda, altitude m) -> C_D;
    area_per_mass_m2_kg: S / m; lambda_bounds: the refinement's control bounds; cl_star:
    altitude (m) -> C_L at (L/D)max, the scale of lambda."""

    dynamics: ca.Function
    log_density: Callable[[float], float]
    drag_coefficient: Callable[[float, float], float]
    area_per_mass_m2_kg: float
    lambda_bounds: tuple[float, float]
    cl_star: Callable[[float], float]

    def density(self, altitude_m: float) -> float:
        return math.exp(self.log_density(altitude_m))

    @classmethod
    def of(cls, functions: AgaFunctions, vehicle: AgaVehicle, lambda_bounds: tuple[float, float],
           top_altitude_m: float) -> PassModel:
        """The refinement's casadi models sampled once onto uniform tables (UniformTable):
        density (ln rho every TABLE_ALTITUDE_STEP_M), C_L* on the same grid, C_D over (|lambda|
        every TABLE_LAMBDA_STEP, altitude every TABLE_DRAG_ALTITUDE_STEP_M); C_D is even in
        lambda (the refinement's |C_L|)."""
        h = np.arange(0.0, top_altitude_m + TABLE_ALTITUDE_STEP_M, TABLE_ALTITUDE_STEP_M)
        n = h.size
        log_rho = UniformTable((0.0,), (TABLE_ALTITUDE_STEP_M,),
                               np.log(np.asarray(functions.density.map(n)(h)).ravel()))
        cl_star = UniformTable((0.0,), (TABLE_ALTITUDE_STEP_M,), np.asarray(
            functions.coefficients.map(n)(np.ones(n), h)[0]).ravel())
        lam = np.arange(0.0, max(map(abs, lambda_bounds)) + TABLE_LAMBDA_STEP, TABLE_LAMBDA_STEP)
        h_drag = np.arange(0.0, top_altitude_m + TABLE_DRAG_ALTITUDE_STEP_M,
                           TABLE_DRAG_ALTITUDE_STEP_M)
        lam_grid, h_grid = np.meshgrid(lam, h_drag, indexing="ij")
        cd = np.asarray(functions.coefficients.map(lam_grid.size)(
            lam_grid.ravel(), h_grid.ravel())[1]).reshape(lam_grid.shape)
        drag = UniformTable((0.0, 0.0), (TABLE_LAMBDA_STEP, TABLE_DRAG_ALTITUDE_STEP_M), cd)
        return cls(functions.dynamics, log_rho,
                   lambda lam_value, a: drag(abs(lam_value), a),
                   vehicle.reference_area_m2 / vehicle.mass_kg, lambda_bounds, cl_star)


@dataclass(frozen=True)
class TrackingPlan:
    """The plan at the guidance cycles: time_s (K,), states (K, 4) and lambda (K,) at t_k,
    gains (K, 3) on (altitude, speed, flight-path angle); after the last row the last lambda
    is held without feedback."""

    time_s: np.ndarray
    states: np.ndarray
    lam: np.ndarray
    gains: np.ndarray

    def row(self, time_s: float) -> int:
        """The cycle row at time_s (the last one after the plan's end)."""
        return int(min(max(round(time_s / self.time_s[1]) if self.time_s.size > 1 else 0, 0),
                       self.time_s.size - 1))


def _rk4_function(dynamics: ca.Function, substeps: int, name: str) -> ca.Function:
    """(x, lambda at start, lambda at end, duration) -> x after `substeps` RK4 steps with lambda
    linear in time between its two values (equal values: the zero-order hold)."""
    import casadi as ca

    x = ca.SX.sym("x", 4)
    lam_a, lam_b, duration = ca.SX.sym("lam_a"), ca.SX.sym("lam_b"), ca.SX.sym("duration")
    h = duration / substeps
    xs = x
    for step in range(substeps):
        la = lam_a + (lam_b - lam_a) * step / substeps
        lm = lam_a + (lam_b - lam_a) * (step + 0.5) / substeps
        lb = lam_a + (lam_b - lam_a) * (step + 1.0) / substeps
        k1 = dynamics(xs, la)
        k2 = dynamics(xs + 0.5 * h * k1, lm)
        k3 = dynamics(xs + 0.5 * h * k2, lm)
        k4 = dynamics(xs + h * k3, lb)
        xs = xs + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return ca.Function(name, [x, lam_a, lam_b, duration], [xs])


def plan_at_cycles(dynamics: ca.Function, plan: TrajectorySolution, rate_hz: float,
                   max_step_s: float = 0.1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t_k, x(t_k), lambda_k) of the plan at the cycles t_k = k / rate_hz up to its final time:
    each segment re-integrated from its node (step 1 of the module docstring); lambda_k the
    plan's at the cycle's middle, the value to hold over it."""
    step = _rk4_function(dynamics, 1, "plan_step")
    times = np.arange(0.0, plan.final_time_s + 1e-9, 1.0 / rate_hz)
    states = np.empty((times.size, 4))
    nodes = plan.time_s
    for k, t in enumerate(times):
        j = int(np.clip(np.searchsorted(nodes, t, side="right") - 1, 0, nodes.size - 2))
        x, start = plan.states[j].astype(float), float(nodes[j])
        count = int(math.ceil((t - start) / max_step_s - 1e-9))
        h = (t - start) / count if count else 0.0
        for i in range(count):
            a, b = start + i * h, start + (i + 1) * h
            x = np.asarray(step(x, plan.control_at(a)[0], plan.control_at(b)[0], h)).ravel()
        states[k] = x
    # held over a cycle, the plan's lambda at the cycle's middle (its mean to second order)
    lam = np.array([plan.control_at(min(t + 0.5 / rate_hz, plan.final_time_s))[0]
                    for t in times])
    return times, states, lam


def tracking_plan(model: PassModel, plan: TrajectorySolution, rate_hz: float,
                  tolerances: tuple[float, float, float], lambda_tolerance: float,
                  substeps: int = 10) -> TrackingPlan:
    """The plan at the cycles with its LQR gains (steps 1-3 of the module docstring).
    tolerances: Bryson's (altitude m, speed m/s, flight-path angle rad); lambda_tolerance the
    control's."""
    import casadi as ca

    times, states, lam = plan_at_cycles(model.dynamics, plan, rate_hz)
    cycle = _rk4_function(model.dynamics, substeps, "cycle")
    x, u = ca.SX.sym("x", 4), ca.SX.sym("u")
    end = cycle(x, u, u, 1.0 / rate_hz)
    jacobians = ca.Function("cycle_jacobians", [x, u],
                            [ca.jacobian(end, x), ca.jacobian(end, u)])
    n = times.size
    a_all, b_all = jacobians.map(n)(states.T, lam[None, :])
    a_all, b_all = np.asarray(a_all), np.asarray(b_all)  # (4, 4n) and (4, n)
    index = list(FEEDBACK_STATES)
    a = np.stack([a_all[:, 4 * k:4 * k + 4][np.ix_(index, index)] for k in range(n - 1)])
    b = b_all[index, :n - 1].T
    gains = np.zeros((n, len(index)))  # the last row is the exit: no cycle after it
    gains[:-1] = lqr_gains(a, b, np.diag(1.0 / np.asarray(tolerances, dtype=float) ** 2),
                           1.0 / lambda_tolerance**2)
    return TrackingPlan(times, states, lam, gains)


def lqr_gains(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: float) -> np.ndarray:
    """The gains K_k (n, m) of x_{k+1} = A_k x_k + B_k u_k (a (n, m, m), b (n, m), one
    control) minimizing sum x'Qx + r u^2 with the terminal weight Q: the backward Riccati
    recursion of the module docstring (step 3)."""
    p = q.copy()
    gains = np.zeros(b.shape)
    for k in range(b.shape[0] - 1, -1, -1):
        pb = p @ b[k]
        gain = (pb @ a[k]) / (r + b[k] @ pb)
        gains[k] = gain
        p = q + a[k].T @ p @ (a[k] - np.outer(b[k], gain))
        p = 0.5 * (p + p.T)  # symmetric to round-off
    return gains


class UniformTable:
    """Samples on a uniform grid of one or two dimensions, interpolated linearly (bilinearly)
    and clamped at the grid's edges, evaluated in plain Python floats: a guidance cycle calls
    its model tables a dozen times, where a casadi or numpy call's overhead (10-50 us) would
    cost more than the flight itself.

    starts, steps: the first node and the spacing of each dimension; values: shaped like the
    grid (n,) or (n, m)."""

    def __init__(self, starts: tuple[float, ...], steps: tuple[float, ...], values):
        self.values = np.asarray(values, dtype=float)
        if self.values.ndim != len(starts) or len(steps) != len(starts) or \
                self.values.ndim not in (1, 2) or min(self.values.shape) < 2:
            raise ValueError("a uniform table needs 1 or 2 dimensions of at least 2 nodes")
        self._x0, self._y0 = float(starts[0]), float(starts[-1])
        self._dx, self._dy = float(steps[0]), float(steps[-1])
        self._nx, self._ny = self.values.shape[0] - 1, self.values.shape[-1] - 1
        self._rows = self.values.tolist()

    def __call__(self, x: float, y: float = 0.0) -> float:
        u = (x - self._x0) / self._dx
        if u <= 0.0:
            i, u = 0, 0.0
        elif u >= self._nx:
            i, u = self._nx - 1, 1.0
        else:
            i = int(u)
            u -= i
        rows = self._rows
        if self.values.ndim == 1:
            return rows[i] * (1.0 - u) + rows[i + 1] * u
        v = (y - self._y0) / self._dy
        if v <= 0.0:
            j, v = 0, 0.0
        elif v >= self._ny:
            j, v = self._ny - 1, 1.0
        else:
            j = int(v)
            v -= j
        low, high = rows[i], rows[i + 1]
        return ((low[j] * (1.0 - v) + low[j + 1] * v) * (1.0 - u)
                + (high[j] * (1.0 - v) + high[j + 1] * v) * u)


class DensityEstimate:
    """The onboard density ratio rho_true / rho_model: measured drag over the model's drag at
    the navigated state and the last command, filtered, ratio <- ratio + gain (measured - ratio),
    updated only where the drag is measurable (above min_drag_m_s2; above the sensible
    atmosphere the ratio keeps its last value, 1 at the start)."""

    def __init__(self, model: PassModel, gain: float, min_drag_m_s2: float = 0.05):
        if not 0.0 <= gain <= 1.0:
            raise ValueError(f"density filter gain must be in [0, 1], got {gain}")
        self.model, self.gain, self.min_drag_m_s2 = model, gain, min_drag_m_s2
        self.ratio = 1.0

    def reset(self) -> None:
        self.ratio = 1.0

    def update(self, altitude_m: float, speed_m_s: float, lam: float,
               measured_drag_m_s2: float) -> float:
        """The filtered ratio after this measurement."""
        if self.gain > 0.0 and measured_drag_m_s2 > self.min_drag_m_s2:
            model_drag = (0.5 * self.model.density(altitude_m) * speed_m_s**2
                          * self.model.area_per_mass_m2_kg
                          * self.model.drag_coefficient(lam, altitude_m))
            self.ratio += self.gain * (measured_drag_m_s2 / model_drag - self.ratio)
        return self.ratio


def density_altitude(model: PassModel, altitude_m: float, ratio: float,
                     iterations: int = 3) -> float:
    """The altitude where the model atmosphere's density is `ratio` times its density at
    altitude_m (Newton on ln rho, its slope a 10 m central difference; to 0.1 m)."""
    if ratio == 1.0:
        return altitude_m
    log_density = model.log_density
    target = log_density(altitude_m) + math.log(ratio)
    h = altitude_m
    for _ in range(iterations):
        slope = (log_density(h + 5.0) - log_density(h - 5.0)) / 10.0
        if slope >= 0.0:
            break
        step = (log_density(h) - target) / slope
        h -= step
        if abs(step) < 0.1:
            break
    return h
