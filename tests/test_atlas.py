"""The `atlas` study through the real CLI: closed-form equilibrium glide, columns, refusal."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml
from scipy.optimize import minimize_scalar

from aga_studio.builtin.studies.atlas import load_atlas_planet
from aga_studio.composition import compose_config
from aga_studio.registry import load_plugin
from aga_studio.spec import PlanetSpec
from tests.conftest import cli_in_process, run_study

PLANETS_DIR = Path(__file__).resolve().parents[1] / "configs" / "planet"
ATMOSPHERE_PLANETS = ["venus", "earth", "mars", "titan"]
LIFT_TO_DRAG = 4.0
GRID = ["study.v_inf_minus_m_s=[9000.0]", "study.approach_angle_deg=[100.0]",
        "study.altitudes_m=[50000.0]", f"study.lift_to_drag={LIFT_TO_DRAG}",
        "study.ballistic_coefficient_kg_m2=300.0", "study.nose_radius_m=0.2"]
# the refinement at one grid point (Mars), on 30 nodes (the trajectory config: 100)
REFINE = ["study.refine_points=[{planet: mars, v_inf_minus_m_s: 9000.0, approach_angle_deg: "
          "100.0}]", "+trajectory=multiple_shooting", "trajectory.nodes=30"]
# Sutton-Graves-type constants the planets' configs name (AMAT, configs/heating/tauber_sutton.yaml)
# and the paper's Eq. 7 for Mars, which names none: (C, velocity exponent) for SI in, W/cm^2 out.
CONVECTIVE = {"venus": (1.8960e-8, 3.0), "earth": (1.7623e-8, 3.0), "mars": (1.35e-8, 3.04),
              "titan": (1.7407e-8, 3.0)}


def closed_form_glide(mu, radius, altitude, v_inf, planet_speed, approach_rad, lift_to_drag):
    """Constant-L/D equilibrium glide at r = R + h, derived here from Eq. 1: with
    C_D = C_L/(L/D), m dV/dt = -D = -L/(L/D) and L = m (V^2/r - g), dtheta/dt = V/r give
    d(V^2)/dtheta = -2 (V^2 - g r)/(L/D), so V^2 - g r = (V0^2 - g r) exp(-2 theta/(L/D)),
    V0^2 = V_inf^2 + 2 mu/r. The exit theta maximizes |V_p + V_inf+| with V_inf+^2 = V^2 - 2 mu/r
    and bending asin(1/e-) + theta + asin(1/e+). Returns (V_s+, bending rad, V_inf+)."""
    r = radius + altitude
    gr = mu / r
    excess0 = v_inf**2 + gr
    theta_max = 0.5 * lift_to_drag * math.log(excess0 / gr)  # where V_inf+ = 0

    def state(theta):
        v_inf_plus = math.sqrt(max(gr + excess0 * math.exp(-2 * theta / lift_to_drag) - 2 * gr,
                                   0.0))
        bending = (math.asin(1 / (1 + r * v_inf**2 / mu)) + theta
                   + math.asin(1 / (1 + r * v_inf_plus**2 / mu)))
        v_s = math.sqrt(planet_speed**2 + v_inf_plus**2
                        + 2 * planet_speed * v_inf_plus * math.cos(approach_rad - bending))
        return v_s, bending, v_inf_plus

    thetas = np.linspace(0.0, theta_max, 20001)
    best = int(np.argmax([state(t)[0] for t in thetas]))
    lo, hi = thetas[max(best - 1, 0)], thetas[min(best + 1, thetas.size - 1)]
    search = minimize_scalar(lambda t: -state(t)[0], bounds=(lo, hi), method="bounded",
                             options={"xatol": 1e-13})
    return state(float(search.x))


@pytest.fixture(scope="module")
def atlas_run(tmp_path_factory) -> Path:
    run_dir = tmp_path_factory.mktemp("atlas")
    # in this process through the Python API (conftest.run_study: the runner of `aga-studio run`)
    run_study("atlas", "run.progress=false", f"study.planets=[{','.join(ATMOSPHERE_PLANETS)}]",
              *GRID, run_dir=run_dir)
    return run_dir


@pytest.mark.slow  # >= 3 s measured (fast tier, this 2-core machine, 2026-12-21)
@pytest.mark.parametrize("name", ATMOSPHERE_PLANETS)
def test_constant_lift_to_drag_matches_closed_form(atlas_run: Path, name: str) -> None:
    planet = yaml.safe_load((PLANETS_DIR / f"{name}.yaml").read_text())
    row = pd.read_parquet(atlas_run / "atlas.parquet").set_index("planet").loc[name]
    # float(): YAML 1.1 reads 3.24859e14 (no dot) as a string
    mu, radius, vp = (float(planet[key]) for key in ("mu_m3_s2", "radius_m",
                                                     "heliocentric_speed_m_s"))
    v_s, bending, v_inf_plus = closed_form_glide(mu, radius, 50000.0, 9000.0, vp,
                                                 math.radians(100.0), LIFT_TO_DRAG)
    # 1e-6 relative (issue 25): the glide's quadrature and exit search against the closed form
    assert row.v_s_plus_m_s == pytest.approx(v_s, rel=1e-6)
    assert row.v_inf_plus_m_s == pytest.approx(v_inf_plus, rel=1e-6)
    assert math.radians(row.bending_deg) == pytest.approx(bending, rel=1e-6)
    # pure gravity assist at the interface periapsis: bending 2 asin(1/e), |V_inf| kept
    r_p = radius + float(planet["atmosphere_interface_altitude_m"])
    ga_bending = 2 * math.asin(1 / (1 + r_p * 9000.0**2 / mu))
    ga_v_s = math.sqrt(vp**2 + 9000.0**2 + 2 * vp * 9000.0 * math.cos(math.radians(100.0)
                                                                        - ga_bending))
    assert row.gravity_assist_v_s_plus_m_s == pytest.approx(ga_v_s, rel=1e-12)
    assert row.delta_v_s_plus_m_s == pytest.approx(v_s - ga_v_s, rel=1e-5)
    # peaks at entry (constant density, falling speed): C (rho/r_n)^0.5 V0^n; the lift carries
    # m (V0^2/r - g), so the load is that times sqrt(1 + (L/D)^-2) over g0
    r = radius + 50000.0
    v0 = math.sqrt(9000.0**2 + 2 * mu / r)
    coefficient, exponent = CONVECTIVE[name]
    assert row.q_stag_peak_w_cm2 == pytest.approx(
        coefficient * math.sqrt(row.density_kg_m3 / 0.2) * v0**exponent, rel=1e-12)
    assert row.g_load_peak_g0 == pytest.approx(
        (v0**2 / r - mu / r**2) * math.sqrt(1 + LIFT_TO_DRAG**-2) / 9.80665, rel=1e-12)
    assert (atlas_run / f"atlas_{name}.png").stat().st_size > 0


def test_table_columns_and_units(atlas_run: Path) -> None:
    schema = pq.read_schema(atlas_run / "atlas.parquet")
    units = {field.name: field.metadata[b"unit"].decode() for field in schema}
    assert units == {
        "planet": "", "v_inf_minus_m_s": "m/s", "approach_angle_deg": "deg",
        "planet_speed_m_s": "m/s", "v_s_minus_m_s": "m/s",
        "gravity_assist_periapsis_altitude_m": "m", "gravity_assist_bending_deg": "deg",
        "gravity_assist_v_s_plus_m_s": "m/s", "altitude_m": "m", "density_kg_m3": "kg/m^3",
        "v_s_plus_m_s": "m/s", "delta_v_s_plus_m_s": "m/s", "bending_deg": "deg",
        "atmospheric_bending_deg": "deg", "v_inf_plus_m_s": "m/s", "entry_speed_m_s": "m/s",
        "exit_speed_m_s": "m/s", "time_in_atmosphere_s": "s", "q_stag_peak_w_cm2": "W/cm^2",
        "g_load_peak_g0": "g0", "trim_density_kg_m3": "kg/m^3", "heating_model": ""}
    table = pd.read_parquet(atlas_run / "atlas.parquet")
    assert table.planet.tolist() == ATMOSPHERE_PLANETS  # one grid point per planet


def test_planet_without_atmosphere_is_refused(tmp_path: Path) -> None:
    done = cli_in_process("run", "+study=atlas", f"hydra.run.dir={tmp_path / 'run'}",
                          "study.planets=[mars,jupiter]", *GRID, cwd=tmp_path)
    assert done.returncode == 2, done.stderr[-2000:]
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert "study.planets" in lines[0] and "jupiter" in lines[0] and "has_atmosphere" in lines[0]
    assert not (tmp_path / "run" / "atlas.parquet").exists()


@pytest.mark.parametrize("name", [*ATMOSPHERE_PLANETS, "jupiter"])
def test_planet_reader_equals_the_composed_planet(name: str) -> None:
    """The atlas reads planet files itself (builtin may not import composition): what it reads
    must be what `planet=NAME` composes and PlanetSpec validates, atmosphere included."""
    config = compose_config([f"planet={name}"])
    composed = PlanetSpec.model_validate(config["planet"])
    if not composed.has_atmosphere:
        with pytest.raises(ValueError, match="study.planets: jupiter has no atmosphere"):
            load_atlas_planet(name)
        return
    planet = load_atlas_planet(name)
    for field in ("name", "mu_m3_s2", "radius_m", "rotation_rate_rad_s", "j2", "has_atmosphere",
                  "atmosphere_interface_altitude_m", "convective_heating", "radiative_heating",
                  "heliocentric_speed_m_s"):
        assert getattr(planet.spec, field) == getattr(composed, field), field
    reference = load_plugin("atmosphere", config["atmosphere"]["plugin"], **{
        key: value for key, value in config["atmosphere"].items() if key != "plugin"})
    assert type(planet.atmosphere) is type(reference)
    assert planet.atmosphere.params == reference.params
    altitudes = np.array([0.0, 30000.0, 70000.0])
    np.testing.assert_array_equal(planet.atmosphere.state(altitudes).density_kg_m3,
                                  reference.state(altitudes).density_kg_m3)


@pytest.fixture(scope="module")
def refined_run(tmp_path_factory) -> Path:
    run_dir = tmp_path_factory.mktemp("atlas_refined")
    run_study("atlas", "run.progress=false", "study.planets=[mars]", *GRID, *REFINE,
              run_dir=run_dir)
    return run_dir


@pytest.mark.slow  # a trajectory optimization (~10 s of CPU)
def test_refinement_at_a_grid_point_beats_its_glide(refined_run: Path) -> None:
    """study.refine_points: the atlas's vehicle (constant L/D 4, m/(C_D S) = 300 kg/m^2) flown by
    the trajectory optimizer at Mars, V_inf- 9 km/s, 100 deg, beside its glide estimate."""
    refined = pd.read_parquet(refined_run / "atlas_refinement.parquet")
    assert len(refined) == 1
    row = refined.iloc[0]
    glide = pd.read_parquet(refined_run / "atlas.parquet").set_index("planet").loc["mars"]
    assert row.converged, row.message
    assert row.v_s_plus_glide_m_s == glide.v_s_plus_m_s  # the atlas row beside it
    # m/S = beta C_L,trim / (L/D): at C_L,trim = 0.5 its m/(C_D S) is the atlas's
    assert row.mass_per_area_kg_m2 == pytest.approx(300.0 * 0.5 / LIFT_TO_DRAG, rel=1e-12)
    # the guess: the closed-form glide at the trim altitude (1e-6 relative, as above)
    planet = yaml.safe_load((PLANETS_DIR / "mars.yaml").read_text())
    mu, radius, vp = (float(planet[key]) for key in ("mu_m3_s2", "radius_m",
                                                     "heliocentric_speed_m_s"))
    v_s_trim, _, _ = closed_form_glide(mu, radius, row.trim_altitude_m, 9000.0, vp,
                                       math.radians(100.0), LIFT_TO_DRAG)
    assert row.v_s_plus_trim_glide_m_s == pytest.approx(v_s_trim, rel=1e-6)
    # the limit is that glide's entry heating by the heating plugin (the paper's Eq. 7 at
    # Mars): hot wall, q_cold (1 - h_w / H), under the cold-wall value by the wall's enthalpy,
    # a few % of H = V0^2 / 2 at 9.9 km/s (measured 4.2 %)
    density = load_atlas_planet("mars").atmosphere.state(
        np.array([row.trim_altitude_m])).density_kg_m3[0]
    v0 = math.sqrt(9000.0**2 + 2 * mu / (radius + row.trim_altitude_m))
    coefficient, exponent = CONVECTIVE["mars"]
    cold_wall = coefficient * math.sqrt(density / 0.2) * v0**exponent
    assert 0.9 * cold_wall < row.q_limit_w_cm2 < cold_wall
    # the optimum over trajectories is at least its guess, the glide flown as a whole pass,
    # within the 30-node discretization (measured: +1.5 m/s, 5e-5; the tolerance 1e-5)
    assert row.v_s_plus_m_s >= row.v_s_plus_trim_glide_m_s * (1.0 - 1e-5)
    assert row.gain_over_glide == pytest.approx(row.v_s_plus_m_s / glide.v_s_plus_m_s - 1.0,
                                                rel=1e-12)
    assert row.max_segment_error < 1e-4  # re-integration of the 30-node solution (2.6e-5)


@pytest.mark.parametrize(("override", "fragment"), [
    ("study.refine_points=[{planet: mars, v_inf_minus_m_s: 9500.0, approach_angle_deg: 100.0}]",
     "refine_points.0.v_inf_minus_m_s: 9500.0 is not on the grid"),
    ("study.refine_points=[{planet: mars, v_inf_minus_m_s: 9000.0, approach_angle_deg: 100.0}]",
     "study.refine_points: the refinement needs a trajectory optimizer")])
def test_refine_points_off_the_grid_or_without_an_optimizer_are_refused(override, fragment):
    """Composed and checked in-process (what `run` does before it starts): one line naming the
    key."""
    from aga_studio.api import compose
    from aga_studio.errors import UserInputError

    with pytest.raises(UserInputError) as error:
        compose("atlas", ["study.planets=[mars]", *GRID, override])
    message = str(error.value)
    assert fragment in message and "\n" not in message, message
