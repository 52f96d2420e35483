"""Study `monte_carlo`: N dispersed cases of the flight study's pass (issue 24 item 2).

The vehicle, its plan and its models are the flight study's (study.refinement_run,
study.vehicle; aga_studio/builtin/studies/flight.py), flown under the configured guidance
(`guidance=NAME`, any plugin of the kind). Case i's truth is the flight study's perturbations
(study.density_scale, ...; none by default) and, on top, the draws of the dispersion set
`study.dispersions` (configs/dispersions, aga_studio.builtin.dispersions) from the random
streams of (seed, i) (aga_studio.physics.dispersions): the density profile, the entry
flight-path angle or periapsis, V_inf's magnitude and direction, C_L, C_D and mass scales, and
the navigated state's error. A case's row depends on (seed, i) only: not on the executor, the
worker count, nor the order in which cases finish.

Cases run on the run's executor (`executor=local|dask`, run.workers); each case is journaled
as it finishes (RUN_DIR/monte_carlo_state/cases.jsonl, a JSON line: its row and fan), and
`run.resume=true` flies only the cases the journal does not hold: a kill loses only the cases
in flight. A case whose worker died or timed out
is a row with outcome `failed` and the reason.

Outcomes: the flight's (exited, captured, impact, heating_exceeded for an exit above
flight.HEATING_MARGIN x the heating limit, invalid_command, ...) and `failed`. A case succeeds
when it `exited`.

Tables:
- `cases`: per case its draws (the dispersed inputs), the density factor at the equilibrium
  altitude (the nominal pass's lowest altitude), the flight summary and its outcome;
- `statistics`: per quantity (V_s+, bending, peak heating, peak g, heat load, minimum
  altitude; over the cases where it is finite) n, mean, sigma, P1, P5, P50, P95, P99, in the
  quantity's unit (its name); `success_rate` with its Wilson 95 % interval; `outcome_NAME`
  counts (`count`) and fractions (`mean`);
- `fan`: altitude and speed against time every study.fan_step_s of every case, case -1 the
  nominal (undispersed) flight.
Figures: histograms.png, v_s_plus_density.png, fan.png, success_margin.png.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import logging
import math
import shutil
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field, model_validator
from tqdm import tqdm

from aga_studio.builtin.dispersions import DispersionsSpec
from aga_studio.builtin.executors import raise_failure
from aga_studio.builtin.figures import pyplot, save_figure
from aga_studio.builtin.studies.flight import (
    TABLE_STEP_M,
    Dispersed,
    FlightCase,
    FlightParams,
    FlightStudy,
    fly_case,
)
from aga_studio.contracts import (
    Executor,
    Guidance,
    HeatingModel,
    ItemResult,
    PoolOptions,
    StudyContext,
)
from aga_studio.contracts.heating import Material
from aga_studio.physics.dispersions import (
    DispersionSet,
    NavigationError,
    periapsis_radius_m,
    sample_statistics,
    wilson_interval,
)

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

log = logging.getLogger("aga_studio")

#: RUN_DIR/monte_carlo_state/JOURNAL: a JSON line per finished case, its row and fan
JOURNAL = "cases.jsonl"
#: the statistics' quantities (cases columns)
QUANTITIES = ("v_s_plus_m_s", "bending_deg", "peak_q_w_cm2", "peak_g_load", "heat_load_j_m2",
              "min_altitude_m")
SUCCESS = "exited"
FAILED = "failed"
#: the heating margins (peak / limit) of the success-rate figure
MARGINS = np.linspace(1.0, 1.5, 51)


class MonteCarloParams(FlightParams):
    cases: int = Field(default=1000, gt=0, description="number of dispersed cases")
    dispersions: DispersionsSpec = Field(default=DispersionsSpec(), description="what is dispersed "
                                         "(configs/dispersions)")
    fan_step_s: float = Field(default=5.0, gt=0, description="time step of the fan table's samples")

    @model_validator(mode="after")
    def _no_perfect_knowledge(self) -> MonteCarloParams:
        if self.perfect_knowledge:
            raise ValueError("perfect_knowledge: not available in a Monte Carlo (one "
                             "refinement per case); run the flight study for it")
        return self


@dataclasses.dataclass(frozen=True)
class MonteCarloShared:
    """What every worker holds for the run (pickled once to each)."""

    case: FlightCase
    guidance: Guidance
    rate_hz: float
    heating: HeatingModel
    material: Material
    grid_m: np.ndarray  # the flown density table's altitudes (fly_case's grid)
    mean_density_kg_m3: np.ndarray  # the atmosphere plugin's density there
    params: MonteCarloParams
    dispersions: DispersionSet
    rotation_rate_rad_s: float
    seed: int
    equilibrium_altitude_m: float
    nominal_periapsis_radius_m: float


class MonteCarloStudy(FlightStudy):
    Params = MonteCarloParams
    params: MonteCarloParams
    summary = "N dispersed flights of a refined vehicle's pass under a guidance (seeded)"
    tables = ("cases", "statistics", "fan")  # type: ignore[assignment]

    def run(self, context: StudyContext) -> None:
        import pandas as pd

        p = self.params
        planned = self._planned(context)
        name, plan, evaluator, case = planned.name, planned.plan, planned.evaluator, planned.case
        guidance, rotation_rate = planned.guidance, planned.rotation_rate_rad_s
        grid = np.arange(0.0, case.scenario.interface_altitude_m + 10e3 + TABLE_STEP_M,
                         TABLE_STEP_M)  # fly_case's
        density = np.asarray(evaluator.atmosphere.state(grid).density_kg_m3, dtype=float)
        entry = case.nominal.states[0]
        scenario = case.scenario
        shared = MonteCarloShared(
            case=case, guidance=guidance, rate_hz=float(getattr(guidance.params, "rate_hz", 1.0)),
            heating=evaluator.heating, material=evaluator.material, grid_m=grid,
            mean_density_kg_m3=density, params=p, dispersions=p.dispersions.physics(),
            rotation_rate_rad_s=rotation_rate, seed=int(context.seed),
            equilibrium_altitude_m=float(plan["altitude_m"].min()),
            nominal_periapsis_radius_m=periapsis_radius_m(
                scenario.v_inf_minus_m_s, scenario.interface_radius_m, float(entry[3]),
                scenario.mu_m3_s2))
        nominal_row, nominal_fan = fly_one(shared, -1)
        log.info("%s nominal with %s: %s, V_s+ %.1f m/s", name, context.model_name("guidance"),
                 nominal_row["outcome"], nominal_row["v_s_plus_m_s"])
        rows, fans = self._fly_cases(context, shared)
        cases = pd.DataFrame(rows).sort_values("case", ignore_index=True)
        cases.insert(1, "vehicle", name)
        cases.insert(2, "guidance", context.model_name("guidance"))
        fan = pd.concat([nominal_fan, *fans], ignore_index=True).sort_values(
            ["case", "time_s"], ignore_index=True)
        statistics = case_statistics(cases)
        context.write_table("cases", cases)
        context.write_table("statistics", statistics)
        context.write_table("fan", fan)
        figures(cases, fan, nominal_row, context.run_dir)
        success = statistics[statistics.quantity == "success_rate"].iloc[0]
        log.info("%d cases: success %.1f %% (Wilson 95 %%: %.1f-%.1f %%)", len(cases),
                 100 * success["mean"], 100 * success["wilson_low"],
                 100 * success["wilson_high"])

    def _fly_cases(self, context: StudyContext, shared: MonteCarloShared
                   ) -> tuple[list[dict[str, Any]], list[pd.DataFrame]]:
        """Every case's row and fan, each case journaled as it finishes (module docstring)."""
        p, run = self.params, context.run_options
        state = context.run_dir / "monte_carlo_state"
        if not run.resume and state.exists():
            shutil.rmtree(state)  # a fresh run never continues an old one by accident
        state.mkdir(parents=True, exist_ok=True)
        journal = state / JOURNAL
        rows, fans = read_journal(journal)
        done = {int(r["case"]) for r in rows}
        todo = [i for i in range(p.cases) if i not in done]
        if done:
            log.info("resuming: %d of %d cases done", len(done), p.cases)
        workers = max(1, run.workers)
        bar = tqdm(total=p.cases, initial=len(done), desc="monte_carlo", unit="case",
                   disable=not run.progress)
        started = time.perf_counter()
        pool = context.load_model(Executor).open(shared, PoolOptions(workers, run.start_method))
        opened = time.perf_counter()
        try:
            with journal.open("a", encoding="utf-8") as out:
                def record(result: ItemResult) -> None:
                    failure = result.failure
                    if failure is not None and failure.kind == "raised":
                        return  # a bug: the run fails below, nothing to keep
                    index = todo[result.index]
                    if failure is not None:
                        where = f" in {failure.activity}" if failure.activity else ""
                        row, fan = ({"case": index, "outcome": FAILED,
                                     "reason": f"{failure.message}{where}"}, None)
                    else:
                        row, fan = result.value
                    out.write(json.dumps({"row": row, "fan": None if fan is None
                                          else fan.to_dict("list")}, default=_plain) + "\n")
                    out.flush()  # in the kernel's hands: a killed run keeps it
                    rows.append(row)
                    if fan is not None:
                        fans.append(fan)

                results = pool.map(fly_one, todo, progress=bar.update,
                                   timeout_s=run.evaluation_timeout_s, on_result=record)
        finally:
            pool.close()
            bar.close()
        for result in results:
            if result.failure is not None and result.failure.kind == "raised":
                raise_failure(result.failure)
        # the benchmark's figures (benchmarks/bench_monte_carlo.py)
        log.info("flew %d cases in %.2f s on %s with %d workers (the pool's start: %.2f s)",
                 len(todo), time.perf_counter() - opened, context.model_name("executor"),
                 workers, opened - started)
        return rows, fans


def _plain(value: Any) -> Any:
    """A numpy scalar as the Python number it holds (for the journal's JSON)."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot journal a {type(value).__name__}")


def read_journal(path: Path) -> tuple[list[dict[str, Any]], list[pd.DataFrame]]:
    """The rows and fans of the cases a journal holds, one JSON line per finished case. A line
    a kill cut short (no newline) is cut off the file, so that the run appends after the last
    whole case. Floats go through JSON as their shortest repr: exact."""
    import pandas as pd

    rows: list[dict[str, Any]] = []
    fans: list[pd.DataFrame] = []
    if not path.exists():
        return rows, fans
    whole = 0
    with path.open("rb") as source:
        for line in source:
            if not line.endswith(b"\n"):
                break
            record = json.loads(line)
            rows.append(record["row"])
            if record["fan"] is not None:
                fans.append(pd.DataFrame(record["fan"]))
            whole += len(line)
    if whole != path.stat().st_size:
        with path.open("r+b") as torn:
            torn.truncate(whole)
    return rows, fans


def dispersed_truth(shared: MonteCarloShared, index: int) -> tuple[dict[str, float], Dispersed,
                                                                   MonteCarloParams]:
    """Case `index`'s draws (its row's input columns), its Dispersed truth and its params (the
    lift scale: FlightParams.cl_scale); index -1: the nominal, nothing drawn."""
    p = shared.params
    scenario = shared.case.scenario
    if index < 0:
        return {}, Dispersed(), p
    draw = shared.dispersions.draw(shared.seed, index, shared.grid_m)
    factors = draw.density_factors
    density_factor = (None if factors is None
                      else functools.partial(np.interp, xp=shared.grid_m, fp=factors))
    periapsis = (None if draw.entry_periapsis_offset_m is None
                 else shared.nominal_periapsis_radius_m + draw.entry_periapsis_offset_m)
    v_inf = scenario.v_inf_minus_m_s + draw.v_inf_offset_m_s
    entry = shared.case.nominal.states[0]
    navigation = None
    if (draw.navigation_altitude_m, draw.navigation_speed_m_s,
            draw.navigation_gamma_rad) != (0.0, 0.0, 0.0):
        # the entry state the navigation starts from: the plan's angle, the dispersed speed
        speed = math.sqrt(v_inf ** 2 + 2 * scenario.mu_m3_s2 / scenario.interface_radius_m)
        navigation = NavigationError.at_entry((0.0, 0.0, 0.0, speed, float(entry[3])),
                                              draw.navigation_altitude_m,
                                              draw.navigation_speed_m_s,
                                              draw.navigation_gamma_rad)
    dispersed = Dispersed(
        density_factor=density_factor, cd_scale=draw.drag_scale, mass_scale=draw.mass_scale,
        v_inf_minus_m_s=v_inf if draw.v_inf_offset_m_s != 0.0 else None,
        approach_angle_rad=(scenario.approach_angle_rad + draw.v_inf_direction_offset_rad
                            if draw.v_inf_direction_offset_rad != 0.0 else None),
        entry_periapsis_radius_m=periapsis, entry_gamma_offset_rad=draw.entry_gamma_offset_rad,
        navigation=navigation)
    inputs = {
        "draw_entry_gamma_deg": math.degrees(draw.entry_gamma_offset_rad),
        "draw_entry_periapsis_m": (math.nan if draw.entry_periapsis_offset_m is None
                                     else draw.entry_periapsis_offset_m),
        "draw_v_inf_m_s": draw.v_inf_offset_m_s,
        "draw_v_inf_direction_deg": math.degrees(draw.v_inf_direction_offset_rad),
        "draw_lift_scale": draw.lift_scale, "draw_drag_scale": draw.drag_scale,
        "draw_mass_scale": draw.mass_scale,
        "draw_navigation_altitude_m": draw.navigation_altitude_m,
        "draw_navigation_speed_m_s": draw.navigation_speed_m_s,
        "draw_navigation_gamma_deg": math.degrees(draw.navigation_gamma_rad)}
    params = p.model_copy(update={"cl_scale": p.cl_scale * draw.lift_scale})
    return inputs, dispersed, params


def fly_one(shared: MonteCarloShared, index: int) -> tuple[dict[str, Any], pd.DataFrame]:
    """Case `index` (-1: the nominal): its row of `cases` and its rows of `fan`."""
    inputs, dispersed, params = dispersed_truth(shared, index)
    _, table, summary = fly_case(
        shared.case, shared.guidance, shared.rate_hz, shared.heating, shared.material,
        functools.partial(np.interp, xp=shared.grid_m, fp=shared.mean_density_kg_m3), params,
        shared.rotation_rate_rad_s, dispersed)
    h_eq = shared.equilibrium_altitude_m
    factor = 1.0 if dispersed.density_factor is None else float(dispersed.density_factor(h_eq))
    row = {"case": index, **inputs, "equilibrium_altitude_m": h_eq,
           "density_factor_at_equilibrium": factor, **summary}
    step = max(1, int(round(shared.params.fan_step_s * shared.rate_hz)))
    keep = np.unique(np.r_[np.arange(0, len(table), step), len(table) - 1])
    fan = table.iloc[keep][["time_s", "altitude_m", "speed_m_s"]].reset_index(drop=True)
    fan.insert(0, "case", index)
    return row, fan


def case_statistics(cases: pd.DataFrame) -> pd.DataFrame:
    """The statistics table of the cases (module docstring)."""
    import pandas as pd

    rows: list[dict[str, Any]] = []
    for quantity in QUANTITIES:
        values = cases[quantity] if quantity in cases else pd.Series(dtype=float)
        rows.append({"quantity": quantity, **sample_statistics(values)})
    total = len(cases)
    successes = int((cases["outcome"] == SUCCESS).sum())
    low, high = wilson_interval(successes, total)
    rows.append({"quantity": "success_rate", "n": float(total), "mean": successes / total,
                 "count": float(successes), "wilson_low": low, "wilson_high": high})
    for outcome, count in cases["outcome"].value_counts().sort_index().items():
        rows.append({"quantity": f"outcome_{outcome}", "n": float(total),
                     "mean": count / total, "count": float(count)})
    columns = ["quantity", "n", "mean", "sigma", "p1", "p5", "p50", "p95", "p99", "count",
               "wilson_low", "wilson_high"]
    return pd.DataFrame(rows).reindex(columns=columns)


def success_against_margin(cases: pd.DataFrame, margins=MARGINS) -> pd.DataFrame:
    """The fraction of cases that leave the atmosphere with a peak heating at most margin x the
    limit, with its Wilson 95 % interval, per margin."""
    import pandas as pd

    left = cases["outcome"].isin([SUCCESS, "heating_exceeded"]).to_numpy()
    ratio = cases["peak_q_over_limit"].to_numpy(dtype=float)
    rows = []
    for margin in margins:
        k = int(np.sum(left & (ratio <= margin)))
        low, high = wilson_interval(k, len(cases))
        rows.append({"margin": float(margin), "rate": k / len(cases), "low": low, "high": high})
    return pd.DataFrame(rows)


def figures(cases: pd.DataFrame, fan: pd.DataFrame, nominal: dict[str, Any],
            run_dir: Path) -> None:
    plt = pyplot()

    labels = {"v_s_plus_m_s": ("V$_s^+$, km/s", 1e-3), "bending_deg": ("bending, deg", 1.0),
              "peak_q_w_cm2": (r"peak $\dot q$, W/cm$^2$", 1.0),
              "peak_g_load": ("peak g-load", 1.0),
              "heat_load_j_m2": ("heat load, MJ/m$^2$", 1e-6),
              "min_altitude_m": ("minimum altitude, km", 1e-3)}
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5))
    for ax, quantity in zip(axes.ravel(), QUANTITIES, strict=True):
        label, factor = labels[quantity]
        values = cases[quantity].to_numpy(dtype=float) * factor
        values = values[np.isfinite(values)]
        if values.size:
            ax.hist(values, bins=max(10, int(np.sqrt(values.size))), color="C0", alpha=0.8)
        if math.isfinite(float(nominal[quantity])):
            ax.axvline(float(nominal[quantity]) * factor, color="k", ls="--", lw=1,
                       label="nominal")
        ax.set(xlabel=label, ylabel="cases")
        ax.grid(alpha=0.3)
    axes[0, 0].legend()
    fig.tight_layout()
    save_figure(fig, run_dir / "histograms.png")

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for outcome, group in cases.groupby("outcome"):
        ax.scatter(group["density_factor_at_equilibrium"], group["v_s_plus_m_s"] * 1e-3, s=8,
                   label=str(outcome))
    ax.set(xlabel=r"dispersed $\rho$ / mean $\rho$ at the equilibrium altitude "
           f"({cases['equilibrium_altitude_m'].iloc[0] * 1e-3:.1f} km)",
           ylabel="V$_s^+$, km/s")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, run_dir / "v_s_plus_density.png")

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for number, (_, group) in enumerate(fan[fan.case >= 0].groupby("case")):
        ax.plot(group.time_s, group.altitude_m * 1e-3, color="C0", lw=0.5, alpha=0.25,
                label="cases" if number == 0 else None)
    nominal_fan = fan[fan.case < 0]
    ax.plot(nominal_fan.time_s, nominal_fan.altitude_m * 1e-3, "k", lw=1.5, label="nominal")
    ax.set(xlabel="time, s", ylabel="altitude, km")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, run_dir / "fan.png")

    margin = success_against_margin(cases)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.fill_between(margin.margin, 100 * margin.low, 100 * margin.high, alpha=0.3,
                    label="Wilson 95 %")
    ax.plot(margin.margin, 100 * margin.rate, "C0", label="exited within the margin")
    ax.set(xlabel=r"heating margin (peak $\dot q$ / limit)", ylabel="success rate, %")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, run_dir / "success_margin.png")
