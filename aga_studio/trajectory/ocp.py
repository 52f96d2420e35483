"""Optimal control problems in Bolza-free (Mayer) form, and their solutions.

A problem is the data a direct method needs and nothing about how it is transcribed:

    minimize    J(x(0), x(tf), tf)
    subject to  dx/dt = f(x, u)                       (the dynamics, physical units)
                x_lower <= x(t) <= x_upper,  u_lower <= u(t) <= u_upper
                g_lower <= g(x(t), u(t)) <= g_upper   (path constraints)
                b_lower <= b(x(0), x(tf), tf) <= b_upper  (boundary constraints)
                x(0) in [x0_lower, x0_upper], x(tf) in [xf_lower, xf_upper], tf in [tf_lo, tf_hi]

f, g, b and J are casadi Functions, so transcriptions get exact derivatives and the verification
evaluates the very same functions numerically. Each state, control, constraint and the time carry
a scale (a characteristic magnitude): transcriptions work on x / scale, so that every variable of
the NLP is O(1) (entry problems do not converge unscaled).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # casadi's types only (its import is ~0.2 s)
    import casadi as ca


@dataclass(frozen=True)
class OptimalControlProblem:
    name: str
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    dynamics: ca.Function  # (x (nx,), u (nu,)) -> dx/dt (nx,)
    state_scale: np.ndarray
    control_scale: np.ndarray
    time_scale_s: float
    state_lower: np.ndarray
    state_upper: np.ndarray
    control_lower: np.ndarray
    control_upper: np.ndarray
    initial_lower: np.ndarray
    initial_upper: np.ndarray
    final_lower: np.ndarray
    final_upper: np.ndarray
    final_time_bounds_s: tuple[float, float]
    objective: ca.Function  # (x0, xf, tf) -> scalar, minimized
    objective_scale: float = 1.0
    path: ca.Function | None = None  # (x, u) -> (ng,)
    path_names: tuple[str, ...] = ()
    path_lower: np.ndarray = field(default_factory=lambda: np.zeros(0))
    path_upper: np.ndarray = field(default_factory=lambda: np.zeros(0))
    path_scale: np.ndarray = field(default_factory=lambda: np.ones(0))
    boundary: ca.Function | None = None  # (x0, xf, tf) -> (nb,)
    boundary_names: tuple[str, ...] = ()
    boundary_lower: np.ndarray = field(default_factory=lambda: np.zeros(0))
    boundary_upper: np.ndarray = field(default_factory=lambda: np.zeros(0))
    boundary_scale: np.ndarray = field(default_factory=lambda: np.ones(0))

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def n_controls(self) -> int:
        return len(self.control_names)

    @property
    def n_path(self) -> int:
        return len(self.path_names)


@dataclass(frozen=True)
class TrajectoryGuess:
    """An initial guess: states (K, nx) and controls (K, nu) at times time_s (K,), K >= 2,
    interpolated linearly onto a transcription's nodes."""

    time_s: np.ndarray
    states: np.ndarray
    controls: np.ndarray


@dataclass(frozen=True)
class TrajectorySolution:
    """A solved (or failed) problem on the transcription's nodes.

    time_s (N+1,), states (N+1, nx) and controls (N+1, nu) in physical units; with piecewise
    constant controls, controls[k] holds on [t_k, t_k+1) and the last row repeats the last
    interval's value. max_defect is the largest scaled continuity defect of the transcription,
    max_path_violation the largest scaled path-constraint excess at the nodes (0 when satisfied).
    constraint_multipliers and bound_multipliers: the solver's multipliers of the scaled NLP's
    constraints and variable bounds where it gives them (IPOPT), None otherwise: with the states,
    a warm start for a neighbouring problem on the same grid (MultipleShooting.solve).
    """

    problem_name: str
    solver: str
    control_interpolation: str
    time_s: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    final_time_s: float
    objective: float
    converged: bool
    message: str
    iterations: int
    wall_time_s: float
    max_defect: float
    max_path_violation: float
    constraint_multipliers: np.ndarray | None = None
    bound_multipliers: np.ndarray | None = None

    def control_at(self, t: float) -> np.ndarray:
        """The control the solution applies at time t (s)."""
        if self.control_interpolation == "linear":
            return np.array([np.interp(t, self.time_s, column) for column in self.controls.T])
        index = int(np.clip(np.searchsorted(self.time_s, t, side="right") - 1, 0,
                            self.time_s.size - 2))
        return self.controls[index]


#: progress(iteration, objective, constraint violation) after every solver iteration
ProgressCallback = Callable[[int, float, float], None]
