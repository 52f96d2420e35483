"""Study `pareto` (Mars preset `mars_pareto`): the coupled trajectory and shape optimization
(paper section IV).

Two objectives over the eight design variables: maximize V_s+ and minimize the stagnation heating
(minimized as -V_s+ and q). Each iteration's swarm or population is evaluated as one batch by the
worker processes; the optimizer state is checkpointed every iteration, so `run.resume=true`
continues a killed run and ends with exactly the front an uninterrupted run gives.
"""

from __future__ import annotations

import math
import shutil
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field, model_validator
from tqdm import tqdm

from aga_studio.builtin.atmosphere import resolve_data_path
from aga_studio.builtin.evaluation import (
    RESULT_COLUMNS,
    DesignEvaluator,
    EvaluationParams,
    build_evaluator,
    check_body_nose_radius,
)
from aga_studio.builtin.figures import pyplot, save_figure, three_views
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
from aga_studio.optim import metrics
from aga_studio.optim.state import BatchOptimizer, IterationInfo, load_state, save_state
from aga_studio.optim.state import run as run_population

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

OBJECTIVES = ("v_s_plus_m_s", "q_stag_w_cm2")  # maximized, minimized
#: the design variables the stagnation heating depends on (with rho(h), V0(h)): held by the polish
HEATING_VARIABLES = ("nose_radius_m", "altitude_m")


class PaperSolution(PluginParams):
    v_s_plus_m_s: float
    q_stag_w_cm2: float


class ParetoParams(EvaluationParams):
    bounds: dict[str, tuple[float, float]] = Field(
        description="bounds of every design variable of the geometry, and of altitude_m (paper "
        "IV); checked against the geometry's design problem before the run")
    iterations: int = Field(ge=1, le=100000, description="swarm iterations / generations")
    hypervolume_reference: PaperSolution = Field(
        description="reference point: the worst V_s+ and q that still count")
    reference_front_csv: str | None = Field(None, description="front for IGD+ (columns "
                                            "v_s_plus_m_s, q_stag_w_cm2; 'builtin:NAME' for a "
                                            "shipped one); null: no IGD+")
    paper: dict[str, PaperSolution] = Field(default_factory=dict, description="published points "
                                            "drawn on the figure (the Mars preset: Table 2)")
    polish_evaluations: int = Field(
        600, ge=0, le=100000, description="evaluations of the bounded local search (Powell) "
        "that polishes each of the front's two ends at their own nose radius and altitude, "
        "which fix the heating; 0: no polish")

    def reference_point(self) -> np.ndarray:
        """The hypervolume's reference point in the minimized objectives (-V_s+, q)."""
        return np.array([-self.hypervolume_reference.v_s_plus_m_s,
                         self.hypervolume_reference.q_stag_w_cm2])

    @model_validator(mode="after")
    def _reference_front_exists(self) -> ParetoParams:
        if self.reference_front_csv is not None and not resolve_data_path(
                self.reference_front_csv).is_file():
            raise ValueError(f"reference_front_csv: no file {self.reference_front_csv!r}")
        return self


def check_design_bounds(models: Mapping[str, Plugin], planet: Planet,
                        bounds: Mapping[str, tuple[float, float]], key: str) -> DesignProblem:
    """The design problem of the configured geometry, after checking that `bounds` names its
    variables and that the altitude bounds lie where the atmosphere serves them."""
    geometry, atmosphere = models.get("geometry"), models.get("atmosphere")
    if not isinstance(geometry, GeometryModel) or not isinstance(atmosphere, AtmosphereModel):
        raise ValueError("geometry: the study needs a geometry and an atmosphere model")
    problem = DesignProblem.of(geometry)
    lower, upper = problem.bounds(bounds, key)
    altitude = problem.variables.index("altitude_m")
    check_altitudes(atmosphere, planet, lower[altitude], upper[altitude], f"{key}.altitude_m")
    check_body_nose_radius(problem)
    return problem


def _objectives(rows: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    """(F (N, 2) minimized: -V_s+, q; violation (N,)) of evaluated rows."""
    F = np.array([[-r["v_s_plus_m_s"], r["q_stag_w_cm2"]] if r["feasible"] else [np.nan, np.nan]
                  for r in rows], dtype=float)
    violation = np.array([0.0 if r["feasible"] else max(float(r["violation"]), 1e-12)
                          for r in rows])
    return F, violation


class ParetoStudy(Study):
    Params = ParetoParams
    params: ParetoParams
    summary = "Pareto front of V_s+ against stagnation heating (paper Fig. 7, Table 2, Fig. 8)"
    tables = ("pareto", "selected", "history", "comparison", "population")
    needs = (GeometryModel, GasModel, AerodynamicsModel, HeatingModel, DynamicsModel,
             Optimizer)

    def check(self, models: Mapping[str, Plugin], planet: Planet,
              design: Mapping[str, Any] | None) -> None:
        check_design_bounds(models, planet, self.params.bounds, "study.bounds")

    def run(self, context: StudyContext) -> None:
        altitudes = self.params.bounds["altitude_m"]
        # one pool of worker processes for the whole run, gone on every way out
        with build_evaluator(context, self.params, list(altitudes)) as evaluator:
            self._optimize(context, evaluator)

    def _optimize(self, context: StudyContext, evaluator: DesignEvaluator) -> None:
        import pandas as pd

        p = self.params
        run = context.run_options
        problem = evaluator.problem
        lower, upper = problem.bounds(p.bounds)
        plugin = context.load_model(Optimizer)
        state_dir = context.run_dir / "optimizer_state"
        if not run.resume and state_dir.exists():
            shutil.rmtree(state_dir)  # a fresh run never continues an old state by accident
        state_dir.mkdir(parents=True, exist_ok=True)
        engine = plugin.create(lower, upper, 2, context.seed, state_dir)
        history_path = state_dir / "history.npz"
        population_path = state_dir / "population.npz"  # the last batch asked, for its rows
        # a resume keeps the history; rows ahead of the checkpoint (a kill between the saves)
        # are dropped when their iteration is redone, or at the end
        history = _load_history(history_path) if run.resume else []
        reference = p.reference_point()
        reference_front = _reference_front(p.reference_front_csv)

        def evaluate(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return design_objectives(evaluator, X, run.workers)

        bar = tqdm(total=p.iterations, desc="mars_pareto", unit="it", disable=not run.progress)

        def record(engine: BatchOptimizer, info: IterationInfo) -> None:
            """History and the batch's designs, saved before the driver's checkpoint."""
            _, front = engine.front()
            hv = metrics.hypervolume(front, reference) if len(front) else 0.0
            igd = (metrics.igd_plus(front, reference_front) if reference_front is not None
                   and len(front) else math.nan)
            history[:] = [h for h in history if h["iteration"] < info.iteration]
            history.append({"iteration": info.iteration, "evaluations": info.n_evaluations,
                            "feasible_fraction": info.feasible_fraction,
                            "front_size": len(front), "hypervolume": hv, "igd_plus": igd})
            _save_history(history_path, history)
            save_state(population_path, {"x": np.asarray(info.X, dtype=float)})
            bar.n = info.iteration
            bar.set_postfix(evals=info.n_evaluations, feasible=f"{info.feasible_fraction:.0%}",
                            hv=f"{hv:.4g}")
            bar.refresh()

        started = time.perf_counter()
        run_population(engine, evaluate, p.iterations, state_dir / "checkpoint.npz",
                       on_iteration=record)
        bar.close()
        history = [h for h in history if h["iteration"] <= engine.iteration]
        context.write_table("history", pd.DataFrame(history))
        population = self._write_population(context, evaluator, population_path)
        if not len(engine.front()[0]):
            reasons = population.infeasible_reason[~population.feasible.astype(bool)]
            common = reasons.value_counts()
            example = (f"; the final population's most common reason ({common.iloc[0]} of "
                       f"{len(population)}): {common.index[0]}") if len(common) else ""
            raise RunFailed(f"no feasible design in {engine.n_evaluations} evaluations{example}"
                            " (every row is in population.parquet)")
        polished, polish_evaluations = self._polish(context, evaluator, engine.front(),
                                                    state_dir / "polish.npz")
        self._write_front(context, evaluator, engine.front()[0], polished,
                          engine.n_evaluations + polish_evaluations,
                          time.perf_counter() - started)

    def _polish(self, context: StudyContext, evaluator: DesignEvaluator,
                front: tuple[np.ndarray, np.ndarray], path: Path) -> tuple[np.ndarray, int]:
        """The front's two ends, each improved by a bounded local search over the shape at its own
        nose radius and altitude (where the heating is fixed, so the polished design dominates its
        start), one search per worker process: (X (2, D), evaluations). Saved in `path`, so that
        a resumed run does not search again. Not the knee: one polished interior point stands
        out of the front toward the ideal point, so the knee pick would select it for that
        alone."""
        searches = polish_searches(evaluator, front, self.params.bounds,
                                   self.params.polish_evaluations)
        if not searches:
            return np.empty((0, front[0].shape[1])), 0
        starts = np.array([search.x0 for search in searches])
        if path.exists():
            saved = load_state(path)
            if np.array_equal(saved["start"], starts):
                return saved["x"], int(saved["evaluations"])
        polished, evaluations = run_polish(evaluator, searches, context.run_options.workers)
        save_state(path, {"start": starts, "x": polished, "evaluations": evaluations})
        return polished, evaluations

    @staticmethod
    def _write_population(context: StudyContext, evaluator: DesignEvaluator,
                          path: Path) -> pd.DataFrame:
        """The final iteration's designs, every one a row: feasible, or infeasible with the
        reason (a bad plugin result names the plugin and the field) and its violation."""
        import pandas as pd

        X = load_state(path)["x"] if path.exists() else np.empty((0, len(
            evaluator.problem.variables)))
        rows = evaluator.evaluate_many([evaluator.problem.point(list(x)) for x in X],
                                       workers=context.run_options.workers)
        population = pd.DataFrame(rows, columns=None if rows else [
            *evaluator.problem.variables, *RESULT_COLUMNS])
        context.write_table("population", population)
        return population

    def _write_front(self, context: StudyContext, evaluator: DesignEvaluator, archive: np.ndarray,
                     polished: np.ndarray, evaluations: int, elapsed: float) -> None:
        """The non-dominated designs of the optimizer's archive and the polished ones (column
        `source`), their selection, comparison with Table 2 and figures."""
        import pandas as pd

        p = self.params
        X = np.vstack([archive, polished])
        rows = evaluator.evaluate_many([evaluator.problem.point(x) for x in X],
                                       workers=context.run_options.workers)
        table = pd.DataFrame(rows).assign(source=["optimizer"] * len(archive)
                                          + ["polish"] * len(polished))
        F, _ = _objectives(rows)
        first_of_equals = np.zeros(len(F), dtype=bool)
        first_of_equals[metrics.unique_rows(F)] = True
        keep = metrics.nondominated_mask(F) & ~np.isnan(F).any(axis=1) & first_of_equals
        pareto = table[keep].sort_values("q_stag_w_cm2", ignore_index=True)
        context.write_table("pareto", pareto)
        knee = metrics.knee_point(np.column_stack([-pareto.v_s_plus_m_s, pareto.q_stag_w_cm2]))
        picks = {"max_velocity": int(pareto.v_s_plus_m_s.idxmax()), "intermediate": knee,
                 "min_heating": int(pareto.q_stag_w_cm2.idxmin())}
        selected = pd.concat([pareto.iloc[[i]].assign(label=label) for label, i in
                              picks.items()], ignore_index=True)
        selected.insert(0, "label", selected.pop("label"))
        context.write_table("selected", selected)
        context.write_table("comparison", _comparison(pareto, selected, p.paper))
        _front_figure(pareto, selected, p.paper, context.run_dir / "pareto_front.png",
                      evaluations, elapsed)
        meshes = []
        for _, row in selected.iterrows():
            shape = evaluator.shape({name: row[name] for name in evaluator.problem.variables})
            assert shape.mesh is not None  # a front design is feasible
            meshes.append((f"{row.label} (q = {row.q_stag_w_cm2:.0f} W/cm², V_s+ = "
                           f"{row.v_s_plus_m_s:.0f} m/s)", shape.mesh))
        three_views(meshes, context.run_dir / "shapes.png")


@dataclass(frozen=True)
class PolishSearch:
    """One local search of the polish: from design x0 over the variables `varied` (indices),
    the others held, within [lower, upper]."""

    x0: np.ndarray
    varied: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    max_evaluations: int


def design_objectives(evaluator: DesignEvaluator, X: np.ndarray,
                      workers: int) -> tuple[np.ndarray, np.ndarray]:
    """(F (N, 2) minimized: -V_s+, q; violation (N,)) of the design vectors X (N, D): what the
    study's optimizer is told."""
    return _objectives(evaluator.evaluate_many([evaluator.problem.point(x) for x in X],
                                               workers=workers))


def polish_searches(evaluator: DesignEvaluator, front: tuple[np.ndarray, np.ndarray],
                    bounds: Mapping[str, tuple[float, float]],
                    max_evaluations: int) -> list[PolishSearch]:
    """The local searches of the polish of a front (X, F): one from each of its two ends (one if
    they are the same design), over the variables that do not fix the heating; none when
    max_evaluations is 0 or every variable fixes the heating."""
    X, F = front
    problem = evaluator.problem
    varied = [i for i, name in enumerate(problem.variables) if name not in HEATING_VARIABLES]
    if max_evaluations == 0 or not varied:
        return []
    lower, upper = problem.bounds(bounds)
    starts = X[sorted({int(np.argmin(F[:, 0])), int(np.argmin(F[:, 1]))})]
    return [PolishSearch(x0, np.array(varied), lower, upper, max_evaluations) for x0 in starts]


def run_polish(evaluator: DesignEvaluator, searches: list[PolishSearch],
               workers: int) -> tuple[np.ndarray, int]:
    """(the polished designs (len(searches), D), evaluations): one search per worker process."""
    results = evaluator.run_tasks(polish_design, searches, workers)
    return np.array([x for x, _ in results]), sum(count for _, count in results)


def polish_design(evaluator: DesignEvaluator, search: PolishSearch) -> tuple[np.ndarray, int]:
    """(the design of highest V_s+ found, evaluations): Powell over the varied variables; an
    infeasible design scores its violation (> 0), worse than any feasible -V_s+ (< 0)."""
    from aga_studio.optim.local import bounded_powell

    def objective(values: np.ndarray) -> float:
        x = search.x0.copy()
        x[search.varied] = values
        row = evaluator.evaluate(evaluator.problem.point(list(x)))[0]
        return -float(row["v_s_plus_m_s"]) if row["feasible"] else float(row["violation"])

    result = bounded_powell(objective, search.x0[search.varied], search.lower[search.varied],
                            search.upper[search.varied], search.max_evaluations)
    x = search.x0.copy()
    x[search.varied] = result.x
    return x, result.evaluations


def _comparison(pareto: pd.DataFrame, selected: pd.DataFrame,
                paper: dict[str, PaperSolution]) -> pd.DataFrame:
    """Our selected solutions against Table 2 (soln1 = max velocity, soln3 = min heating), and
    the front's V_s+ at the heating of Table 2's solution 2. A point study.paper does not give
    (a planet without published points) leaves its ends' rows with a NaN paper value."""
    import pandas as pd

    rows = []
    pairs = (("max_velocity", "soln1"), ("min_heating", "soln3"))
    for label, soln in pairs:
        ours = selected[selected.label == label].iloc[0]
        for column in OBJECTIVES:
            value = float(ours[column])
            reference = float(getattr(paper[soln], column)) if soln in paper else math.nan
            rows.append({"label": label, "column": column, "value": value, "paper": reference,
                         "deviation": value - reference, "relative_deviation":
                         (value - reference) / reference})
    if "soln2" not in paper:
        return pd.DataFrame(rows)
    q = float(paper["soln2"].q_stag_w_cm2)
    front = pareto.sort_values("q_stag_w_cm2")
    inside = front.q_stag_w_cm2.min() <= q <= front.q_stag_w_cm2.max()
    value = float(np.interp(q, front.q_stag_w_cm2, front.v_s_plus_m_s)) if inside else math.nan
    reference = float(paper["soln2"].v_s_plus_m_s)
    rows.append({"label": "front_at_soln2_heating", "column": "v_s_plus_m_s", "value": value,
                 "paper": reference, "deviation": value - reference,
                 "relative_deviation": (value - reference) / reference})
    return pd.DataFrame(rows)


def _front_figure(pareto, selected, paper, path: Path, evaluations: int, elapsed: float) -> None:
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(7, 4.8))
    ax.plot(pareto.q_stag_w_cm2, pareto.v_s_plus_m_s, "o", ms=3.5, color="#1f77b4",
            label=f"Pareto front ({len(pareto)} designs)")
    for marker, (_, row) in zip("s^D", selected.iterrows(), strict=False):
        ax.plot(row.q_stag_w_cm2, row.v_s_plus_m_s, marker, ms=9, mfc="none", mew=2,
                label=row.label.replace("_", " "))
    if paper:
        ax.plot([s.q_stag_w_cm2 for s in paper.values()],
                [s.v_s_plus_m_s for s in paper.values()], "x", ms=9, color="black",
                label="paper, Table 2")
    ax.set(xlabel="stagnation heating rate q̇, W/cm²", ylabel="$V_s^+$, m/s",
           title=f"Fig. 7: V_s+ against heating ({evaluations} evaluations, {elapsed:.0f} s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


def _reference_front(path: str | None) -> np.ndarray | None:
    import pandas as pd

    if path is None:
        return None
    table = pd.read_csv(resolve_data_path(path), comment="#")
    return np.column_stack([-table.v_s_plus_m_s, table.q_stag_w_cm2])


HISTORY_COLUMNS = ("iteration", "evaluations", "feasible_fraction", "front_size", "hypervolume",
                   "igd_plus")


def _save_history(path: Path, history: list[dict]) -> None:
    save_state(path, {name: np.array([h[name] for h in history], dtype=float)
                      for name in HISTORY_COLUMNS})


def _load_history(path: Path) -> list[dict]:
    if not path.exists():
        return []
    arrays = load_state(path)
    count = len(arrays["iteration"])
    integers = ("iteration", "evaluations", "front_size")
    return [{name: (int(arrays[name][i]) if name in integers else float(arrays[name][i]))
             for name in HISTORY_COLUMNS} for i in range(count)]
