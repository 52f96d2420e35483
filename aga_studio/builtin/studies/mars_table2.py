"""Study `mars_table2`: the paper's Table 2 solutions, completed.

Table 2 prints l, w, r_n and h of its three Pareto-selected vehicles but not theta, delta, m, n.
For each solution this study searches theta, delta, m, n within the design bounds for the largest
V_s+ with the configured optimizer (the particle swarm by default, one objective, seeded; through
the same driver as mars_pareto, checkpointed per solution), as the paper's optimizer would have,
and compares V_s+, bending, (L/D)_max and the stagnation heating with the paper.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Mapping
from typing import Any

import numpy as np
from pydantic import Field
from tqdm import tqdm

from aga_studio.builtin.evaluation import DesignEvaluator, EvaluationParams, build_evaluator
from aga_studio.builtin.problem import DesignProblem, check_altitudes
from aga_studio.contracts import (
    AerodynamicsModel,
    AtmosphereModel,
    DynamicsModel,
    GasModel,
    GeometryModel,
    HeatingModel,
    Optimizer,
    Planet,
    Plugin,
    PluginParams,
    Study,
    StudyContext,
)
from aga_studio.errors import RunFailed
from aga_studio.optim.state import run as run_population

SHAPE_VARIABLES = ("theta_deg", "delta_deg", "m", "n")


class Table2Solution(PluginParams):
    label: str
    length_m: float = Field(gt=0)
    width_m: float = Field(gt=0)
    nose_radius_m: float = Field(gt=0)
    altitude_m: float = Field(ge=0)
    paper_v_s_plus_m_s: float
    paper_bending_deg: float
    paper_l_over_d_max: float
    paper_q_stag_w_cm2: float


class MarsTable2Params(EvaluationParams):
    solutions: list[Table2Solution] = Field(min_length=1)
    bounds: dict[str, tuple[float, float]] = Field(
        description="search bounds of theta_deg, delta_deg, m, n (paper section IV)")
    iterations: int = Field(20, ge=1, le=10000, description="iterations of the optimizer "
                            "(its batch size is the optimizer's: optimizer.particles, ...)")


class MarsTable2Study(Study):
    Params = MarsTable2Params
    params: MarsTable2Params
    summary = "Table 2: theta, delta, m, n that maximize V_s+ for the printed l, w, r_n, h"
    tables = ("table2",)
    needs = (GeometryModel, GasModel, AerodynamicsModel, HeatingModel, DynamicsModel,
             Optimizer)

    def check(self, models: Mapping[str, Plugin], planet: Planet,
              design: Mapping[str, Any] | None) -> None:
        """The searched variables are exactly SHAPE_VARIABLES, design variables of the geometry
        (the others are each solution's); each solution is a point of the design problem."""
        p = self.params
        geometry, atmosphere = models.get("geometry"), models.get("atmosphere")
        if not isinstance(geometry, GeometryModel) or not isinstance(atmosphere,
                                                                     AtmosphereModel):
            raise ValueError("geometry: mars_table2 needs a geometry and an atmosphere model")
        problem = DesignProblem.of(geometry)
        fixed = ("length_m", "width_m", "nose_radius_m")
        needed = [name for name in (*SHAPE_VARIABLES, *fixed) if name not in problem.variables]
        if needed:
            raise ValueError(f"geometry: mars_table2 varies {', '.join(needed)}, which are not "
                             f"design variables of {type(geometry).__name__} (its design "
                             f"variables: {', '.join(problem.variables)})")
        if sorted(p.bounds) != sorted(SHAPE_VARIABLES):
            raise ValueError(f"study.bounds: must name exactly {', '.join(SHAPE_VARIABLES)} "
                             f"(found {', '.join(sorted(p.bounds)) or 'none'})")
        for name, (low, high) in p.bounds.items():
            if not (math.isfinite(low) and math.isfinite(high) and low < high):
                raise ValueError(f"study.bounds.{name}: [{low}, {high}] must be finite with "
                                 "lower < upper")
        for index, solution in enumerate(p.solutions):
            check_altitudes(atmosphere, planet, solution.altitude_m, solution.altitude_m,
                            f"study.solutions[{index}].altitude_m")

    def run(self, context: StudyContext) -> None:
        # one pool of worker processes for the whole run, gone on every way out
        with build_evaluator(context, self.params,
                             [s.altitude_m for s in self.params.solutions]) as evaluator:
            self._optimize(context, evaluator)

    def _optimize(self, context: StudyContext, evaluator: DesignEvaluator) -> None:
        import pandas as pd

        p = self.params
        lower = np.array([p.bounds[name][0] for name in SHAPE_VARIABLES])
        upper = np.array([p.bounds[name][1] for name in SHAPE_VARIABLES])
        plugin = context.load_model(Optimizer)
        state_root = context.run_dir / "optimizer_state"
        if not context.run_options.resume and state_root.exists():
            shutil.rmtree(state_root)  # a fresh run never continues an old state by accident
        rows = []
        for solution in tqdm(p.solutions, desc="Table 2 solutions",
                             disable=not context.run_options.progress):
            fixed = {"length_m": solution.length_m, "width_m": solution.width_m,
                     "nose_radius_m": solution.nose_radius_m, "altitude_m": solution.altitude_m}

            def evaluate(X: np.ndarray, fixed: dict[str, float] = fixed
                         ) -> tuple[np.ndarray, np.ndarray]:
                designs = [{**fixed, **dict(zip(SHAPE_VARIABLES, map(float, x), strict=True))}
                           for x in X]
                results = evaluator.evaluate_many(designs, workers=context.run_options.workers)
                # one objective, -V_s+; infeasible designs are ranked by their violation
                F = np.array([[-r["v_s_plus_m_s"] if r["feasible"] else math.nan]
                              for r in results])
                violation = np.array([0.0 if r["feasible"] else max(float(r["violation"]), 1e-12)
                                      for r in results])
                return F, violation

            state_dir = state_root / solution.label
            state_dir.mkdir(parents=True, exist_ok=True)
            engine = plugin.create(lower, upper, 1, context.seed, state_dir)
            run_population(engine, evaluate, p.iterations, state_dir / "checkpoint.npz")
            X, F = engine.front()
            if not len(X):
                raise RunFailed(f"{solution.label}: no feasible design in "
                                f"{engine.n_evaluations} evaluations")
            best = X[int(np.argmin(F[:, 0]))]
            design = {**fixed, **dict(zip(SHAPE_VARIABLES, map(float, best), strict=True))}
            row = evaluator.evaluate(design)[0]
            rows.append({"label": solution.label, **row,
                         "evaluations": int(engine.n_evaluations),
                         "paper_v_s_plus_m_s": solution.paper_v_s_plus_m_s,
                         "paper_bending_deg": solution.paper_bending_deg,
                         "paper_l_over_d_max": solution.paper_l_over_d_max,
                         "paper_q_stag_w_cm2": solution.paper_q_stag_w_cm2})
        table = pd.DataFrame(rows)
        for name in ("v_s_plus_m_s", "bending_deg", "l_over_d_max", "q_stag_w_cm2"):
            table[f"deviation_{name}"] = table[name] - table[f"paper_{name}"]
        context.write_table("table2", table)
