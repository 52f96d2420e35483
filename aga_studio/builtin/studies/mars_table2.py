"""Study `mars_table2`: the paper's Table 2 solutions, completed.

Table 2 prints l, w, r_n and h of its three Pareto-selected vehicles but not theta, delta, m, n.
For each solution this study searches theta, delta, m, n within the design bounds for the largest
V_s+ (differential evolution, seeded), as the optimizer would have, and compares V_s+, bending,
(L/D)_max and the stagnation heating with the paper.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd
from pydantic import Field
from scipy.optimize import differential_evolution
from tqdm import tqdm

from aga_studio.builtin.evaluation import EvaluationParams, build_evaluator
from aga_studio.builtin.problem import DesignProblem, check_altitudes
from aga_studio.contracts import (
    AtmosphereModel,
    GeometryModel,
    Planet,
    Plugin,
    PluginParams,
    Study,
    StudyContext,
)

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
    population: int = Field(10, ge=4, le=100, description="population per variable")
    generations: int = Field(25, ge=1, le=1000)


class MarsTable2Study(Study):
    Params = MarsTable2Params
    params: MarsTable2Params
    summary = "Table 2: theta, delta, m, n that maximize V_s+ for the printed l, w, r_n, h"
    tables = ("table2",)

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
        p = self.params
        evaluator = build_evaluator(context, p, [s.altitude_m for s in p.solutions])
        bounds = [p.bounds[name] for name in SHAPE_VARIABLES]
        rows = []
        for solution in tqdm(p.solutions, desc="Table 2 solutions",
                             disable=not context.run_options.progress):
            fixed = {"length_m": solution.length_m, "width_m": solution.width_m,
                     "nose_radius_m": solution.nose_radius_m, "altitude_m": solution.altitude_m}

            evaluations: list[int] = []

            def objective(x, fixed=fixed, evaluations=evaluations):  # x: (4, N), vectorized
                designs = [{**fixed, **dict(zip(SHAPE_VARIABLES, column, strict=True))}
                           for column in np.asarray(x).T]
                evaluations.append(len(designs))
                results = evaluator.evaluate_many(designs, workers=context.run_options.workers)
                # infeasible designs rank below every feasible one, by their violation
                return np.array([-r["v_s_plus_m_s"] if r["feasible"] else 1e6 * (1 + r[
                    "violation"]) for r in results])

            best = differential_evolution(objective, bounds, popsize=p.population,
                                          maxiter=p.generations, seed=context.seed, tol=1e-8,
                                          polish=False, vectorized=True, updating="deferred")
            design = {**fixed, **dict(zip(SHAPE_VARIABLES, best.x, strict=True))}
            row = evaluator.evaluate(design)[0]
            rows.append({"label": solution.label, **row,
                         "evaluations": int(sum(evaluations)),
                         "paper_v_s_plus_m_s": solution.paper_v_s_plus_m_s,
                         "paper_bending_deg": solution.paper_bending_deg,
                         "paper_l_over_d_max": solution.paper_l_over_d_max,
                         "paper_q_stag_w_cm2": solution.paper_q_stag_w_cm2})
        table = pd.DataFrame(rows)
        for name in ("v_s_plus_m_s", "bending_deg", "l_over_d_max", "q_stag_w_cm2"):
            table[f"deviation_{name}"] = table[name] - table[f"paper_{name}"]
        context.write_table("table2", table)
