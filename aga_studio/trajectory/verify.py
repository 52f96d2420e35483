"""Verification of a trajectory solution independently of its transcription.

Each shooting segment is re-integrated from its node with scipy's DOP853 (rtol 1e-10) under the
solution's control and must reach the next node; the path constraints are evaluated on a dense
grid between the nodes along those re-integrations.

Why segment by segment: a single open-loop re-integration of the whole pass is not a valid check.
Inverted flight at equilibrium is unstable in altitude (a small altitude error changes the density,
hence the lift, in the direction that grows the error, with an e-folding time of ~20 s on the Mars
pass), so any round-off grows by ~1e9 over a 400-600 s pass and says nothing about the solution.
Segments are short enough that this growth is negligible, and together they cover the whole pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from aga_studio.trajectory.ocp import OptimalControlProblem, TrajectorySolution


@dataclass(frozen=True)
class Verification:
    """max_segment_error: the largest |x_end - x_next| / state_scale over segments and states;
    max_path_excess: the largest relative excess of a path constraint over its finite bound on
    the dense grid, (g - g_upper) / |g_upper| (<= 0 when it holds); dense_time_s / dense_path:
    that grid and the constraint values on it."""

    max_segment_error: float
    segment_errors: np.ndarray
    max_path_excess: float
    dense_time_s: np.ndarray
    dense_states: np.ndarray
    dense_path: np.ndarray


def verify(problem: OptimalControlProblem, solution: TrajectorySolution,
           points_per_segment: int = 10, rtol: float = 1e-10) -> Verification:
    scale = np.asarray(problem.state_scale, dtype=float)
    t, states = solution.time_s, solution.states
    errors = np.zeros(t.size - 1)
    dense_t, dense_x, dense_u = [], [], []
    for k in range(t.size - 1):
        def rate(time, x, k=k):
            u = _control(solution, k, time)
            return np.asarray(problem.dynamics(x, u)).ravel()

        result = solve_ivp(rate, (t[k], t[k + 1]), states[k], method="DOP853", rtol=rtol,
                           atol=1e-12 * scale, dense_output=True)
        end = result.y[:, -1]
        errors[k] = float(np.max(np.abs(end - states[k + 1]) / scale))
        grid = np.linspace(t[k], t[k + 1], points_per_segment + 1)[:-1]
        dense_t.append(grid)
        dense_x.append(result.sol(grid).T)
        dense_u.append(np.array([_control(solution, k, time) for time in grid]))
    dense_t.append(t[-1:])
    dense_x.append(states[-1:])
    dense_u.append(solution.controls[-1:])
    time_grid = np.concatenate(dense_t)
    x_grid = np.vstack(dense_x)
    u_grid = np.vstack(dense_u)
    if problem.path is not None and problem.n_path:
        values = np.asarray(problem.path.map(time_grid.size)(x_grid.T, u_grid.T)).T
        upper = np.asarray(problem.path_upper, dtype=float)
        finite = np.isfinite(upper)
        excess = (values[:, finite] - upper[finite]) / np.maximum(np.abs(upper[finite]), 1e-300)
        max_excess = float(np.max(excess)) if excess.size else -np.inf
    else:
        values = np.zeros((time_grid.size, 0))
        max_excess = -np.inf
    return Verification(float(np.max(errors)), errors, max_excess, time_grid, x_grid, values)


def _control(solution: TrajectorySolution, segment: int, time: float) -> np.ndarray:
    """The control on segment `segment` at time (constant: the segment's value; linear: the
    interpolation between its two nodes)."""
    if solution.control_interpolation == "constant":
        return solution.controls[segment]
    t0, t1 = solution.time_s[segment], solution.time_s[segment + 1]
    s = (time - t0) / (t1 - t0)
    return solution.controls[segment] + s * (solution.controls[segment + 1]
                                             - solution.controls[segment])
