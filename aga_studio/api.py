"""Python entry points for what the studies do, without the CLI.

    from aga_studio.api import compose, design_evaluator
    run = compose("mars_design", ["atmosphere=mars_paper_fit"])      # validated configuration
    evaluator = design_evaluator(run, altitudes_m=(30000.0, 40000.0))
    row, history = evaluator.evaluate({"length_m": 20.0, ..., "altitude_m": 30000.0})
    rows = evaluator.evaluate_many(designs, workers=2)
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from aga_studio.builtin.evaluation import DesignEvaluator, EvaluationParams, build_evaluator
from aga_studio.composition import preflight
from aga_studio.errors import UserInputError
from aga_studio.runner import RunContext
from aga_studio.spec import ValidatedRun


def compose(study: str, overrides: Sequence[str] = ()) -> ValidatedRun:
    """The validated configuration of `+study=NAME` with Hydra overrides (UserInputError if bad)."""
    (run,) = preflight([f"+study={study}", *overrides], multirun=False)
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
