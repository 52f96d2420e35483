"""Issue 25: `pareto`- and `refinement`-style runs at Venus and Titan (studies/venus_pareto.yaml,
venus_refinement.yaml, titan_pareto.yaml, titan_refinement.yaml) with their planet's own
atmosphere, gas and heating, through the real CLI, reduced (a 12-particle swarm for 3 iterations
and a 60-evaluation polish, about 160 designs; one vehicle refined on 30 nodes).

No published Venus or Titan waverider front or refinement was found (docs/studies/destinations.md
says what was searched), so every check here is a consistency check, each written here from the
planet's config: the front's ends are its own extremes, the aerogravity assist bends more and
gives more V_s+ than the pure gravity assist at the interface periapsis, drag only takes energy
(V_inf+ < V_inf-), and the refinement, an optimum over trajectories, does better than the same
vehicle's equilibrium glide and holds the heating limit it was given (the presets' references,
through `aga_studio.check`). The full runs' numbers are in docs/studies/destinations.md.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest
import yaml

from aga_studio.check import check_run
from tests.conftest import run_study

#: slow: four CLI runs with CEA gas tables of two new compositions (about 1.5 min)
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
REDUCED_PARETO = ["study.alpha_deg=[0,3,6,10,16,30]", "optimizer=mopso", "optimizer.particles=12",
                  "optimizer.archive_size=30", "study.iterations=3",
                  "study.polish_evaluations=60", "run.workers=1", "run.progress=false"]
REDUCED_REFINEMENT = ["study.vehicles=[max_velocity]", "trajectory.nodes=30",
                      "study.node_doubling_check=false", "run.progress=false"]
#: the gas tables' altitude spacing, coarse (CEA tables are most of these runs' time): the
#: fronts' band at its ends (Venus 95-100 km) or 3 altitudes (Titan 240-290 km), the
#: refinement's polar from min_altitude_m - 5 km to its interface at 4 (Venus) or 5 altitudes
TABLE_STEP_M = {"venus": 5000.0, "titan": 25000.0}
POLAR_STEP_M = {"venus": 15000.0, "titan": 100000.0}
#: what each planet's config chooses (configs/planet/NAME.yaml, configs/atmosphere)
MODELS = {"venus": ("builtin:venus_gram_mean_profile.csv", "venus_co2_n2", "mars"),
          "titan": ("builtin:titan_gram_mean_profile.csv", "titan_n2_ch4", "none")}


def _planet(name: str) -> dict:
    config = yaml.safe_load((ROOT / "configs" / "planet" / f"{name}.yaml").read_text())
    return {key: float(config[key]) for key in ("mu_m3_s2", "radius_m", "heliocentric_speed_m_s",
                                                "atmosphere_interface_altitude_m")}


def _study(name: str) -> dict:
    return yaml.safe_load((ROOT / "studies" / f"{name}.yaml").read_text())["study"]


def gravity_assist(planet: dict, v_inf: float, approach_deg: float) -> tuple[float, float]:
    """(bending rad, V_s+) of the pure gravity assist at the interface periapsis, written here:
    bending 2 asin(1/e), e = 1 + r_p V_inf^2 / mu, |V_inf| kept, V_s+ by the law of cosines."""
    r_p = planet["radius_m"] + planet["atmosphere_interface_altitude_m"]
    bending = 2.0 * math.asin(1.0 / (1.0 + r_p * v_inf**2 / planet["mu_m3_s2"]))
    vp = planet["heliocentric_speed_m_s"]
    return bending, math.sqrt(vp**2 + v_inf**2 + 2.0 * vp * v_inf
                              * math.cos(math.radians(approach_deg) - bending))


@pytest.fixture(scope="module", params=["venus", "titan"])
def runs(request, tmp_path_factory) -> tuple[str, Path, Path]:
    name = request.param
    root = tmp_path_factory.mktemp(name)
    cache = f"run.cache_dir={root / 'cache'}"
    pareto = root / "pareto"
    # in this process through the Python API (conftest.run_study: the runner of `aga-studio
    # run`, its tables; no CLI start)
    run_study(f"{name}_pareto", cache, f"study.table_altitude_step_m={TABLE_STEP_M[name]}",
              *REDUCED_PARETO, run_dir=pareto)
    refinement = root / "refinement"
    run_study(f"{name}_refinement", cache, f"study.pareto_run={pareto}",
              f"study.polar_altitude_step_m={POLAR_STEP_M[name]}", *REDUCED_REFINEMENT,
              run_dir=refinement)
    return name, pareto, refinement


def test_runs_fly_their_planets_own_atmosphere_gas_and_heating(runs) -> None:
    name, pareto, refinement = runs
    profile, convective, radiative = MODELS[name]
    for run_dir in (pareto, refinement):
        config = json.loads((run_dir / "provenance.json").read_text())["config"]
        assert config["planet"]["name"] == name
        assert config["atmosphere"]["profile_csv"] == profile
        assert config["gas"]["plugin"] == "cea_equilibrium"
        assert (config["heating"]["convective"], config["heating"]["radiative"]) == (
            convective, radiative)
    front = pd.read_parquet(pareto / "pareto.parquet")
    assert len(front) >= 2 and front.feasible.all()
    if name == "titan":  # CN radiation not modelled: said by a radiative heating of 0
        assert (front.q_rad_w_cm2 == 0.0).all()
    else:  # Tauber-Sutton CO2 radiation at Venus's entry speeds (~14.3 km/s)
        assert (front.q_rad_w_cm2 > 0.0).all()


def test_front_is_consistent_and_beats_the_gravity_assist(runs) -> None:
    name, pareto, _ = runs
    front = pd.read_parquet(pareto / "pareto.parquet").sort_values("q_stag_w_cm2")
    comparison = pd.read_parquet(pareto / "comparison.parquet").set_index(["label", "column"])
    # the ends are the front's extremes, and along the front more heating buys more V_s+
    assert comparison.loc[("max_velocity", "v_s_plus_m_s"), "value"] == front.v_s_plus_m_s.max()
    assert comparison.loc[("min_heating", "q_stag_w_cm2"), "value"] == front.q_stag_w_cm2.min()
    assert front.v_s_plus_m_s.is_monotonic_increasing
    assert comparison.paper.isna().all()  # no published points at this planet
    study = _study(f"{name}_pareto")
    v_inf, approach = study["v_inf_minus_m_s"], study["approach_angle_deg"]
    bending, v_s_plus = gravity_assist(_planet(name), v_inf, approach)
    # drag only takes energy; the lift bends past the gravity assist and V_s+ gains by it
    assert (front.v_inf_plus_m_s < v_inf).all()
    assert (front.bending_deg > math.degrees(bending)).all()
    assert front.v_s_plus_m_s.max() > v_s_plus
    rows = check_run(pareto)
    assert not [row for row in rows if row.failed], [row for row in rows if row.failed]


def test_refinement_beats_the_glide_of_the_same_vehicle_and_holds_its_limit(runs) -> None:
    name, pareto, refinement = runs
    row = pd.read_parquet(refinement / "refinement.parquet").set_index("vehicle").loc[
        "max_velocity"]
    end = pd.read_parquet(pareto / "selected.parquet").set_index("label").loc["max_velocity"]
    assert row.converged, row.message
    # the same vehicle: the front's max-V_s+ end, its heating the limit
    assert row.length_m == end.length_m and row.q_limit_w_cm2 == end.q_stag_w_cm2
    # the optimum over trajectories does better than the equilibrium glide (Mars, Table 3
    # against Table 2: +0.2 to +0.9 %); measured here +0.15 % (Venus), +1.9 % (Titan)
    assert row.v_s_plus_m_s > row.v_s_plus_simplified_m_s
    study = _study(f"{name}_refinement")
    bending, v_s_plus = gravity_assist(_planet(name), study["v_inf_minus_m_s"],
                                       study["approach_angle_deg"])
    assert row.v_inf_plus_m_s < study["v_inf_minus_m_s"]
    assert math.radians(row.bending_deg) > bending and row.v_s_plus_m_s > v_s_plus
    # on 30 nodes (the presets: 100) the re-integration agrees to 1e-5 (measured 2e-6)
    assert row.max_segment_error < 1e-5
    # the presets' references that apply at 30 nodes: the limit (dense grid, heating plugin)
    checked = [r for r in check_run(refinement) if "segment" not in r.quantity]
    assert any(r.kind == "limit" and r.applies for r in checked)
    assert not [r for r in checked if r.failed], [r for r in checked if r.failed]
