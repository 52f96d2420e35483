"""Trajectory-optimization plugins, and the check of what any of them returns."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from aga_studio.contracts import PluginParams, TrajectoryOptimizer
from aga_studio.trajectory.multiple_shooting import MultipleShooting
from aga_studio.trajectory.ocp import (
    OptimalControlProblem,
    ProgressCallback,
    TrajectoryGuess,
    TrajectorySolution,
)


class MultipleShootingParams(PluginParams):
    nodes: int = Field(100, ge=2, le=5000, description="shooting segments N (N+1 nodes)")
    substeps: int = Field(4, ge=1, le=64, description="fixed RK4 steps per segment")
    control_interpolation: Literal["constant", "linear"] = Field(
        "linear", description="controls piecewise constant per segment or linear between nodes")
    solver: Literal["ipopt", "slsqp"] = Field("ipopt", description="NLP solver: IPOPT (CasADi) "
                                              "or scipy's SLSQP (the paper's SQP family)")
    max_iterations: int = Field(1000, ge=1, le=1000000)
    tolerance: float = Field(1e-8, gt=0, lt=1, description="NLP convergence tolerance")
    control_smoothing: float = Field(
        1e-6, ge=0, le=1, description="weight of a penalty on scaled control steps, relative "
        "to the scaled objective; keeps the NLP regular where controls have no effect")


class MultipleShootingOptimizer(TrajectoryOptimizer):
    Params = MultipleShootingParams
    summary = "direct multiple shooting (RK4 segments, free final time) with IPOPT or SLSQP"

    def solve(self, problem: OptimalControlProblem, guess: TrajectoryGuess,
              progress: ProgressCallback | None = None) -> TrajectorySolution:
        p = self.params
        transcription = MultipleShooting(problem, nodes=p.nodes, substeps=p.substeps,
                                         control_interpolation=p.control_interpolation,
                                         control_smoothing=p.control_smoothing)
        return transcription.solve(guess, solver=p.solver, max_iterations=p.max_iterations,
                                   tolerance=p.tolerance, progress=progress)


class TrajectoryPluginError(RuntimeError):
    """A trajectory plugin returned something the contract does not allow."""


def checked_solution(plugin_name: str, problem: OptimalControlProblem,
                     solution: object) -> TrajectorySolution:
    """The solution if it is what the contract promises; else TrajectoryPluginError naming the
    plugin and the field."""
    def fail(field: str, found: str) -> TrajectoryPluginError:
        return TrajectoryPluginError(f"trajectory plugin {plugin_name!r} returned {field} "
                                     f"{found}")

    if not isinstance(solution, TrajectorySolution):
        raise fail("a", f"{type(solution).__name__}, not a TrajectorySolution")
    t = np.asarray(solution.time_s)
    if t.ndim != 1 or t.size < 2:
        raise fail("time_s", f"of shape {t.shape}, expected (N+1,) with N >= 1")
    for field, width in (("states", problem.n_states), ("controls", problem.n_controls)):
        value = np.asarray(getattr(solution, field))
        if value.shape != (t.size, width):
            raise fail(field, f"of shape {value.shape}, expected {(t.size, width)}")
    if solution.converged:  # a failed solve may carry whatever the solver stopped at
        for field in ("time_s", "states", "controls"):
            if not np.all(np.isfinite(np.asarray(getattr(solution, field)))):
                raise fail(field, "with non-finite values")
        if not np.all(np.diff(t) > 0):
            raise fail("time_s", "not increasing")
    return solution
