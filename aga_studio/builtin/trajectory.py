"""Trajectory-optimization plugins, and the check of what any of them returns."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import Field

from aga_studio.builtin.figures import pyplot, save_figure
from aga_studio.builtin.plugin_output import has_density_expression
from aga_studio.contracts import AtmosphereModel, PluginParams, StudyContext, TrajectoryOptimizer
from aga_studio.trajectory.continuation import grid_sequence, solve_with_continuation
from aga_studio.trajectory.ocp import (
    OptimalControlProblem,
    ProgressCallback,
    TrajectoryGuess,
    TrajectorySolution,
)
from aga_studio.trajectory.shuttle import DensityFunction
from aga_studio.trajectory.smooth import SmoothTable, exp_of_spline

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

# Each optimizer's module is imported by its plugin's solve(): scipy for one, cvxpy for the
# other (~0.5 s), which neither a listing nor a run of the other should pay.


class GridParams(PluginParams):
    """The multiple-shooting grid, shared by every optimizer of it."""

    nodes: int = Field(100, ge=2, le=5000, description="shooting segments N (N+1 nodes)")
    substeps: int = Field(4, ge=1, le=64, description="fixed RK4 steps per segment")
    control_interpolation: Literal["constant", "linear"] = Field(
        "linear", description="controls piecewise constant per segment or linear between nodes")
    control_smoothing: float = Field(
        1e-6, ge=0, le=1, description="weight of a penalty on scaled control steps, relative "
        "to the scaled objective; keeps the NLP regular where controls have no effect")
    initial_nodes: int = Field(0, ge=0, le=5000, description="grid continuation: solve first "
                               "on this many nodes, then on twice as many and so on up to "
                               "`nodes`, each grid started from the last one's solution (0: the "
                               "full grid from the guess)")

    def grids(self) -> list[int]:
        return grid_sequence(self.initial_nodes, self.nodes)


class MultipleShootingParams(GridParams):
    solver: Literal["ipopt", "slsqp"] = Field("ipopt", description="NLP solver: IPOPT (CasADi) "
                                              "or scipy's SLSQP (the paper's SQP family)")
    max_iterations: int = Field(1000, ge=1, le=1000000, description="per grid")
    tolerance: float = Field(1e-8, gt=0, lt=1, description="NLP convergence tolerance")


class MultipleShootingOptimizer(TrajectoryOptimizer):
    Params = MultipleShootingParams
    params: MultipleShootingParams
    summary = "direct multiple shooting (RK4 segments, free final time) with IPOPT or SLSQP"

    def solve(self, problem: OptimalControlProblem, guess: TrajectoryGuess,
              progress: ProgressCallback | None = None) -> TrajectorySolution:
        from aga_studio.trajectory.multiple_shooting import MultipleShooting

        p = self.params

        def solve_on(nodes: int, start: TrajectoryGuess) -> TrajectorySolution:
            transcription = MultipleShooting(problem, nodes=nodes, substeps=p.substeps,
                                             control_interpolation=p.control_interpolation,
                                             control_smoothing=p.control_smoothing)
            return transcription.solve(start, solver=p.solver, max_iterations=p.max_iterations,
                                       tolerance=p.tolerance, progress=progress)

        return solve_with_continuation(solve_on, p.grids(), guess)


class ScvxParams(GridParams):
    conic_solver: Literal["CLARABEL", "ECOS", "SCS"] = Field(
        "CLARABEL", description="cvxpy solver of the convex subproblems (ECOS needs the ecos "
        "package)")
    max_iterations: int = Field(2000, ge=1, le=1000000, description="SCvx iterations per grid")
    virtual_weight: float = Field(100.0, gt=0, description="initial exact-penalty weight of "
                                  "the virtual controls and buffers (scaled problem)")
    trust_weight: float = Field(1.0, gt=0, description="initial weight of the quadratic step "
                                "penalty (the penalized trust region)")
    curvature: Literal["lagrangian", "none"] = Field(
        "lagrangian", description="step metric: blockwise-PSD Lagrangian Hessian (SQP-like) or "
        "none (plain linearized SCvx, first order)")


class ScvxOptimizer(TrajectoryOptimizer):
    Params = ScvxParams
    params: ScvxParams
    summary = ("successive convexification (penalized trust region, virtual controls, cvxpy "
               "subproblem built once) on the multiple-shooting grid")

    def __init__(self, params: ScvxParams):
        super().__init__(params)
        self._history: dict[str, np.ndarray] | None = None

    def solve(self, problem: OptimalControlProblem, guess: TrajectoryGuess,
              progress: ProgressCallback | None = None) -> TrajectorySolution:
        from aga_studio.trajectory.scvx import ScvxSettings, SuccessiveConvexification

        p = self.params
        settings = ScvxSettings(max_iterations=p.max_iterations, conic_solver=p.conic_solver,
                                virtual_weight=p.virtual_weight, trust_weight=p.trust_weight,
                                curvature=p.curvature)
        histories: list[dict[str, np.ndarray]] = []
        # a finer grid starts with the virtual-control weight the coarser one ended with
        virtual_weight = [p.virtual_weight]

        def solve_on(nodes: int, start: TrajectoryGuess) -> TrajectorySolution:
            method = SuccessiveConvexification(problem, nodes=nodes, substeps=p.substeps,
                                               control_interpolation=p.control_interpolation,
                                               control_smoothing=p.control_smoothing,
                                               settings=settings)
            result = method.solve(start, virtual_weight=virtual_weight[0], progress=progress)
            virtual_weight[0] = result.final_virtual_weight
            columns = result.history.as_columns()
            done = sum(h["iteration"].size for h in histories)
            histories.append({**columns, "iteration": columns["iteration"] + done,
                              "nodes": np.full(columns["iteration"].size, nodes)})
            return result.solution

        solution = solve_with_continuation(solve_on, p.grids(), guess)
        self._history = {name: np.concatenate([h[name] for h in histories])
                         for name in histories[0]}
        return solution

    def iteration_history(self) -> Mapping[str, np.ndarray] | None:
        return self._history


def density_model(plugin: str, atmosphere: AtmosphereModel, altitudes_m: np.ndarray
                  ) -> DensityFunction:
    """The atmosphere's density for a trajectory problem: its closed form when it has one
    (checked on receipt at altitudes_m), else the cubic B-spline of log rho through its
    samples at altitudes_m (an evenly spaced grid reaching past the altitudes flown)."""
    if has_density_expression(plugin, atmosphere, altitudes_m):
        return atmosphere.density_expression
    table = SmoothTable((altitudes_m,), np.log(atmosphere.state(altitudes_m).density_kg_m3))
    return exp_of_spline(table, "log_density")


def labelled_history(optimizer: TrajectoryOptimizer, label: str, value: str
                     ) -> pd.DataFrame | None:
    """The optimizer's history of its last solve as a table with a label column (e.g. the
    case or the vehicle), or None; checked like a solution (equal-length 1-D columns)."""
    import pandas as pd

    history = optimizer.iteration_history()
    if history is None:
        return None
    columns = {name: np.asarray(column) for name, column in history.items()}
    lengths = {column.shape for column in columns.values()}
    if len(lengths) > 1 or any(len(shape) != 1 for shape in lengths):
        raise TrajectoryPluginError(f"trajectory plugin {type(optimizer).__name__} returned an "
                                    f"iteration history with column shapes {sorted(lengths)}")
    return pd.DataFrame({label: value, **columns})


def write_iteration_history(context: StudyContext, plugin_name: str,
                            histories: list[pd.DataFrame | None], label: str) -> None:
    """<plugin>_history.parquet and its convergence plot, when the plugin keeps a history."""
    import pandas as pd

    frames = [frame for frame in histories if frame is not None and len(frame)]
    if not frames:
        return
    table = pd.concat(frames, ignore_index=True)
    context.write_table(f"{plugin_name}_history", table)
    _convergence_figure(table, label, context.run_dir / f"{plugin_name}_convergence.png")


def _convergence_figure(table: pd.DataFrame, label: str, path) -> None:
    plt = pyplot()

    panels = [(c, t) for c, t in (("cost", "scaled objective"), ("defect", "max scaled defect"),
                                  ("virtual_norm", "max virtual control / buffer"),
                                  ("trust_weight", "trust-region penalty weight"))
              if c in table.columns]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6), squeeze=False)
    for ax, (column, title) in zip(axes[0], panels, strict=True):
        for name, rows in table.groupby(label, sort=False):
            values = rows[column].to_numpy(dtype=float)
            if column != "cost":
                values = np.maximum(np.abs(values), 1e-16)
            ax.plot(rows["iteration"], values, label=str(name))
        if column != "cost":
            ax.set_yscale("log")
        ax.set(xlabel="iteration", title=title)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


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
