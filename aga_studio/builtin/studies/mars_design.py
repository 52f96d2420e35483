"""Study `mars_design`: the coupled evaluation of one design, or of a CSV of designs."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Annotated

import pandas as pd
from pydantic import Field, model_validator
from tqdm import tqdm

from aga_studio.builtin.evaluation import (
    DESIGN_VARIABLES,
    GEOMETRY_VARIABLES,
    AltitudeTableGrid,
    DesignEvaluator,
    Scenario,
)
from aga_studio.builtin.figures import save_figure
from aga_studio.contracts import PluginParams, Study, StudyContext
from aga_studio.errors import UserInputError
from aga_studio.store import read_user_text


class DesignParams(PluginParams):
    """The paper's design vector (section IV); the geometry plugin checks its own ranges."""

    length_m: float = Field(gt=0)
    width_m: float = Field(gt=0)
    theta_deg: float = Field(gt=0, lt=90)
    delta_deg: float = Field(gt=0, lt=90)
    m: float = Field(gt=0, le=1)
    n: float = Field(gt=0, le=1)
    nose_radius_m: float = Field(gt=0)
    altitude_m: float = Field(ge=0)


class EvaluationParams(PluginParams):
    """What every design evaluation needs besides the design (shared with mars_pareto)."""

    v_inf_minus_m_s: float = Field(gt=0, description="hyperbolic excess speed before the flyby")
    approach_angle_deg: float = Field(ge=0, le=180, description="angle between V_inf- and V_p")
    heliocentric_speed_m_s: float = Field(gt=0, description="planet's heliocentric speed V_p")
    vehicle_density_kg_m3: float = Field(80.0, gt=0, description="mass = volume x density")
    alpha_deg: list[Annotated[float, Field(ge=-30, le=60)]] = Field(
        default_factory=lambda: [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 13.0, 17.0, 22.0, 30.0],
        min_length=4, description="angles of the polar: dense where (L/D)max lies, up to the "
        "C_L that high altitudes need")
    table_altitude_step_m: float = Field(250.0, gt=0, description="gas-table node spacing")

    @model_validator(mode="after")
    def _increasing_angles(self) -> EvaluationParams:
        if any(b <= a for a, b in zip(self.alpha_deg, self.alpha_deg[1:], strict=False)):
            raise ValueError("alpha_deg must increase")
        return self


def read_designs_csv(path: Path) -> list[dict[str, float]]:
    """Designs from a CSV; errors name the file and line."""
    if not path.is_file():
        raise UserInputError(f"{path}: designs file not found")
    designs = []
    with io.StringIO(read_user_text(path, "designs file"), newline="") as handle:
        reader = csv.DictReader(line for line in handle if not line.startswith("#"))
        missing = [c for c in DESIGN_VARIABLES if c not in (reader.fieldnames or [])]
        if missing:
            raise UserInputError(f"{path}:1: missing columns {', '.join(missing)}; expected "
                                 f"{', '.join(DESIGN_VARIABLES)}")
        for number, row in enumerate(reader, start=2):
            design = {}
            for column in DESIGN_VARIABLES:
                try:
                    design[column] = float(row[column])
                except (TypeError, ValueError):
                    raise UserInputError(f"{path}:{number}: {column} is {row[column]!r}, "
                                         "expected a number") from None
            designs.append(design)
    if not designs:
        raise UserInputError(f"{path}: no designs")
    return designs


class MarsDesignParams(EvaluationParams):
    designs_csv: str | None = Field(None, description="CSV with one design per row (columns "
                                    "length_m ... altitude_m); else the design block")

    @model_validator(mode="after")
    def _readable_designs(self) -> MarsDesignParams:
        if self.designs_csv is not None:  # bad files are bad input: found before the run starts
            read_designs_csv(Path(self.designs_csv).expanduser())
        return self


def build_evaluator(context: StudyContext, params: EvaluationParams,
                    altitudes_m: list[float]) -> DesignEvaluator:
    """The evaluator of a run: models from the config, gas tables over the altitudes' span."""
    planet = context.planet
    scenario = Scenario(planet.mu_m3_s2, planet.radius_m, params.v_inf_minus_m_s,
                        params.approach_angle_deg, params.heliocentric_speed_m_s,
                        params.vehicle_density_kg_m3)
    bar = tqdm(desc="gas tables", unit="condition",
               disable=not context.validated.spec.run.progress, leave=False)

    def progress(done: int, total: int) -> None:
        bar.total = total
        bar.update(done - bar.n)

    grid = AltitudeTableGrid.build(
        context.load_model("gas"), context.atmosphere, scenario, min(altitudes_m),
        max(altitudes_m), params.table_altitude_step_m, context.cache_dir, progress=progress)
    bar.close()
    geometry = context.load_model("geometry")
    geometry_options = {k: v for k, v in geometry.params.model_dump().items()
                        if k not in GEOMETRY_VARIABLES}
    return DesignEvaluator(
        geometry_cls=type(geometry), geometry_options=geometry_options,
        aerodynamics=context.load_model("aerodynamics"), heating=context.load_model("heating"),
        dynamics=context.load_model("dynamics"), atmosphere=context.atmosphere,
        material=context.validated.spec.material, scenario=scenario, grid=grid,
        alpha_deg=params.alpha_deg)


class MarsDesignStudy(Study):
    Params = MarsDesignParams
    DesignParams = DesignParams
    summary = "coupled evaluation of designs: V_s+, bending, (L/D)max, stagnation heating, mass"
    tables = ("designs", "glide_history")

    def run(self, context: StudyContext) -> None:
        p = self.params
        if p.designs_csv is not None:
            designs = read_designs_csv(Path(p.designs_csv).expanduser())
        elif context.config.get("design"):
            designs = [DesignParams(**context.config["design"]).model_dump()]
        else:
            raise UserInputError("design: give a design block (design.length_m=...) or "
                                 "study.designs_csv=FILE")
        evaluator = build_evaluator(context, p, [d["altitude_m"] for d in designs])
        rows, histories = [], []
        progress = tqdm(total=len(designs), desc="designs", unit="design",
                        disable=not context.validated.spec.run.progress)
        for index, design in enumerate(designs):
            row, history = evaluator.evaluate(design, with_history=True)
            rows.append({"design_index": index, **row})
            if history is not None:
                histories.append(pd.DataFrame({
                    "design_index": index, "time_s": history.time_s,
                    "arc_angle_deg": history.arc_angle_deg, "speed_m_s": history.speed_m_s,
                    "cl": history.cl, "cd": history.cd, "q_stag_w_cm2": history.q_stag_w_cm2}))
            progress.update(1)
        progress.close()
        context.write_table("designs", pd.DataFrame(rows))
        history = (pd.concat(histories, ignore_index=True) if histories else pd.DataFrame(
            columns=["design_index", "time_s", "arc_angle_deg", "speed_m_s", "cl", "cd",
                     "q_stag_w_cm2"], dtype=float))
        context.write_table("glide_history", history)
        if histories:
            self._figure(history, context)

    @staticmethod
    def _figure(history: pd.DataFrame, context: StudyContext) -> None:
        import matplotlib.pyplot as plt

        fig, (ax_v, ax_cl, ax_q) = plt.subplots(1, 3, figsize=(13, 3.8))
        for index, rows in list(history.groupby("design_index"))[:8]:
            ax_v.plot(rows.arc_angle_deg, rows.speed_m_s / 1e3, label=f"design {index}")
            ax_cl.plot(rows.arc_angle_deg, -rows.cl)
            ax_q.plot(rows.arc_angle_deg, rows.q_stag_w_cm2)
        ax_v.set(xlabel="arc angle, deg", ylabel="speed, km/s", title="equilibrium glide")
        ax_cl.set(xlabel="arc angle, deg", ylabel="$-C_L$ (lift toward the planet)")
        ax_q.set(xlabel="arc angle, deg", ylabel="stagnation heating, W/cm²")
        ax_v.legend(fontsize=8)
        for ax in (ax_v, ax_cl, ax_q):
            ax.grid(alpha=0.3)
        fig.tight_layout()
        save_figure(fig, context.run_dir / "glide.png")
