"""Python entry points for what the studies do, without the CLI.

    from aga_studio.api import compose, design_evaluator
    run = compose("mars_design", ["+design.altitude_m=30000"])      # validated configuration
    evaluator = design_evaluator(run, altitudes_m=(30000.0, 40000.0))
    row, history = evaluator.evaluate({"length_m": 20.0, ..., "altitude_m": 30000.0})
    rows = evaluator.evaluate_many(designs, workers=2)   # one pool, reused by later calls
    evaluator.close()                                 # (or: with design_evaluator(...) as ...)

    from aga_studio.api import thermal_history                       # wall temperatures
    frame = thermal_history(run, glide_history, design, altitude_m=design["altitude_m"])
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from aga_studio.builtin.evaluation import DesignEvaluator, EvaluationParams, build_evaluator
from aga_studio.builtin.thermal import VehicleThermal, check_trajectory_columns, polar_span_m
from aga_studio.composition import preflight
from aga_studio.errors import UserInputError
from aga_studio.runner import RunContext
from aga_studio.spec import ValidatedRun

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd


def compose(study: str, overrides: Sequence[str] = ()) -> ValidatedRun:
    """The validated configuration of `+study=NAME` with Hydra overrides (UserInputError if bad)."""
    (run,) = preflight([f"+study={study}", *overrides], multirun=False).runs
    return run


def design_evaluator(run: ValidatedRun, altitudes_m: Sequence[float]) -> DesignEvaluator:
    """The coupled evaluator of a design study's configuration, with gas tables over the span of
    `altitudes_m` (built once, then from the disk cache; compose with run.cache_dir=DIR to
    choose where)."""
    params = run.study.params
    if not isinstance(params, EvaluationParams):
        raise UserInputError(f"study {run.spec.study.name!r} evaluates no designs (its runner "
                             f"is {run.study.name!r})")
    return build_evaluator(RunContext(Path.cwd(), run, {}), params, list(altitudes_m))


#: altitude spacing of the polars that give the angle of attack (as mars_refinement samples them)
THERMAL_POLAR_STEP_M = 5000.0


def thermal_history(run: ValidatedRun, trajectory: pd.DataFrame, design: Mapping[str, float], *,
                    altitude_m: float | None = None, vehicle: str = "vehicle",
                    leading_edge_stations: int = 50, centerline_stations: int = 50
                    ) -> pd.DataFrame:
    """Wall temperatures along any trajectory table, in the long format of the mars_temperatures
    study's temperature_history.parquet (vehicle, node, time_s, region in stagnation /
    leading_edge / centerline, station_m, q_conv/q_rad/q_total_w_cm2, wall_temp_k, margin_k).

    trajectory: columns time_s, speed_m_s, altitude_m (or pass altitude_m for a table flown at one
    altitude, as the equilibrium glide's glide_history) and cl or angle_of_attack_deg, e.g. a
    mars_refinement trajectory.parquet (one vehicle's rows) or a mars_design glide_history.
    design: the waverider design vector (length_m ... nose_radius_m). The models (heating plugin,
    material, aerodynamics for the angle of attack) are those of `run`, a configuration composed
    with compose(); the polars come at 5 km altitude nodes from the gas-table cache.
    Missing columns raise UserInputError naming them."""
    check_trajectory_columns(list(trajectory.columns), "trajectory", altitude_m is not None)
    step = getattr(run.study.params, "polar_altitude_step_m", THERMAL_POLAR_STEP_M)
    if not isinstance(run.study.params, EvaluationParams):
        raise UserInputError(f"study {run.spec.study.name!r} evaluates no designs (its runner "
                             f"is {run.study.name!r})")
    params = run.study.params.model_copy(update={"table_altitude_step_m": step})
    if "altitude_m" in trajectory:
        altitudes = trajectory["altitude_m"].to_numpy(dtype=float)
    else:
        assert altitude_m is not None  # check_trajectory_columns asked for one
        altitudes = np.array([float(altitude_m)])
    evaluator = build_evaluator(RunContext(Path.cwd(), run, {}), params,
                                polar_span_m(altitudes, step))
    model = VehicleThermal.from_design(evaluator, design,
                                       leading_edge_stations=leading_edge_stations,
                                       centerline_stations=centerline_stations)
    return model.history_frame(trajectory, vehicle, altitude_m)
