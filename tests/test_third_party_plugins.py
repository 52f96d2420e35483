"""Third-party models in the coupled evaluation: two plugin distributions written only from the
README's plugin guide and aga_studio.contracts (tests/data/constant_ld_plugin: a constant-L/D
aerodynamics model that fills only the documented fields, and a NaN-returning variant of it;
tests/data/cone_plugin: a sharp cone with its own Params), installed with a real `pip install`
into a scratch environment and run through the real CLI there; and a shipped STL body
(tests/data/bodies/cone_6m_12deg.stl) through the built-in mesh_file geometry. And in trajectory
optimization: tests/data/point_mass_plugin (a parabolic drag polar and a power-law heating
correlation, the point-mass kinds) flown through the shuttle_reentry study."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import minimize_scalar

from conftest import REPO, cli_in_process, make_venv, pip_install, run_cli

#: slow: the full suite only (the README's test command), not the fast tier;
#: pip installs of plugin distributions into a scratch venv
pytestmark = pytest.mark.slow

DATA = REPO / "tests" / "data"
STL_CONE = DATA / "bodies" / "cone_6m_12deg.stl"  # the cone plugin's mesh at its default params
# a reduced mars_pareto (the small swarm of tests/test_pareto.py)
REDUCED_PARETO = ["+study=mars_pareto", "study.table_altitude_step_m=1000",
                  "study.alpha_deg=[0,3,6,10,16,30]", "optimizer=mopso", "optimizer.particles=12",
                  "optimizer.archive_size=30", "study.iterations=3", "run.progress=false",
                  "study.reference_front_csv=null", "study.polish_evaluations=60"]
CONE_BOUNDS = ["~study.bounds", "+study.bounds={length_m:[4,8],half_angle_deg:[8,16],"
               "nose_radius_m:[0.05,0.2],altitude_m:[30000,40000]}"]


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    root = tmp_path_factory.mktemp("third-party-env")
    python = make_venv(root / "venv")
    sources = []
    for name in ("constant_ld_plugin", "cone_plugin", "point_mass_plugin"):
        copy = root / name  # build artefacts never land in the checkout
        shutil.copytree(DATA / name, copy)
        sources.append(str(copy))
    pip_install(python, *sources)
    return python


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("gas-cache")


def run(env, workdir, cache, *args):
    return run_cli("run", *args, f"run.cache_dir={cache}", "run.progress=false", cwd=workdir,
                   python=str(env))


def closed_form_v_s_plus(config: dict, altitude_m: float, l_over_d: float, theta: float
                         ) -> tuple[float, float, float]:
    """(V_s+, V_inf+, total bending) of an equilibrium glide over the arc theta (rad) at constant
    L/D with patched conics, from the closed form V^2 - g r = (V0^2 - g r) e^(-2 theta/(L/D))
    (paper Eq. 1 integrated at constant altitude and L/D), V0^2 = V_inf-^2 + 2 mu/r, V_inf+^2 =
    V1^2 - 2 mu/r, half-deflections asin(1/e), e = 1 + r V_inf^2/mu, and the outgoing V_inf+ at
    the approach angle minus the bending from V_p (law of cosines). Written here, independently
    of aga_studio.physics."""
    mu, radius = config["planet"]["mu_m3_s2"], config["planet"]["radius_m"]
    study = config["study"]
    r = radius + altitude_m
    gr = mu / r
    v_inf_in = study["v_inf_minus_m_s"]
    v0_sq = v_inf_in**2 + 2.0 * gr
    v1_sq = gr + (v0_sq - gr) * math.exp(-2.0 * theta / l_over_d)
    v_inf_out = math.sqrt(max(v1_sq - 2.0 * gr, 0.0))

    def half(v):
        return math.asin(1.0 / (1.0 + r * v * v / mu))

    bending = half(v_inf_in) + theta + half(v_inf_out)
    vp = study["heliocentric_speed_m_s"]
    angle = math.radians(study["approach_angle_deg"]) - bending
    return (math.sqrt(vp**2 + v_inf_out**2 + 2.0 * vp * v_inf_out * math.cos(angle)), v_inf_out,
            bending)


def closed_form_best_v_s_plus(config: dict, altitude_m: float, l_over_d: float) -> float:
    """The glide leaves where V_s+ is largest: the maximum of the closed form over the arc angle,
    from theta = 0 to where V^2 = 2 mu / r (V_inf+ = 0); dense grid, then a bounded search."""
    mu, r = config["planet"]["mu_m3_s2"], config["planet"]["radius_m"] + altitude_m
    v0_sq = config["study"]["v_inf_minus_m_s"] ** 2 + 2.0 * mu / r
    theta_end = 0.5 * l_over_d * math.log((v0_sq - mu / r) / (mu / r))
    grid = np.linspace(0.0, theta_end, 20001)
    values = [closed_form_v_s_plus(config, altitude_m, l_over_d, t)[0] for t in grid]
    i = int(np.argmax(values))
    best = minimize_scalar(lambda t: -closed_form_v_s_plus(config, altitude_m, l_over_d, t)[0],
                           bounds=(grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]),
                           method="bounded", options={"xatol": 1e-12})
    return float(-best.fun)


def test_constant_lift_to_drag_glide_is_the_closed_form(env, workdir, cache):
    result = run(env, workdir, cache, "+study=mars_design", "+design.altitude_m=30000",
                 "aerodynamics=constant_ld",
                 "hydra.run.dir=run")
    assert result.returncode == 0, result.stderr
    config = json.loads((workdir / "run" / "provenance.json").read_text())["config"]
    assert config["aerodynamics"]["plugin"] == "constant_ld"
    row = pd.read_parquet(workdir / "run" / "designs.parquet").iloc[0]
    assert row.feasible
    l_over_d = config["aerodynamics"]["l_over_d"]
    assert row.l_over_d_max == pytest.approx(l_over_d, rel=1e-12)
    # V_s+ within 1e-6 relative of the closed-form glide (docs/derivations.md §3)
    assert row.v_s_plus_m_s == pytest.approx(
        closed_form_best_v_s_plus(config, row.altitude_m, l_over_d), rel=1e-6)
    # and at the run's own arc angle, every patched-conic quantity agrees
    v_s, v_inf_out, bending = closed_form_v_s_plus(config, row.altitude_m, l_over_d,
                                                   math.radians(row.atmospheric_bending_deg))
    assert row.v_s_plus_m_s == pytest.approx(v_s, rel=1e-9)
    assert row.v_inf_plus_m_s == pytest.approx(v_inf_out, rel=1e-9)
    assert row.bending_deg == pytest.approx(math.degrees(bending), abs=1e-9)


def test_constant_lift_to_drag_runs_a_reduced_mars_pareto(env, workdir, cache):
    result = run(env, workdir, cache, *REDUCED_PARETO, "aerodynamics=constant_ld",
                 "hydra.run.dir=run")
    assert result.returncode == 0, result.stderr
    pareto = pd.read_parquet(workdir / "run" / "pareto.parquet")
    assert len(pareto) > 0 and pareto.feasible.all()
    # every design flies the same L/D: the polar of this model does not depend on the shape
    assert np.allclose(pareto.l_over_d_max, 2.5, rtol=1e-12)


@pytest.fixture(scope="module")
def cone_design(env, cache, tmp_path_factory):
    """The cone plugin's default body in mars_design at 30 km: one run shared by the cone's own
    test and the comparison with the same body read from its STL file."""
    work = tmp_path_factory.mktemp("cone")
    design = run(env, work, cache, "+study=mars_design", "+design.altitude_m=30000",
                 "geometry=cone", "hydra.run.dir=one")
    assert design.returncode == 0, design.stderr
    return pd.read_parquet(work / "one" / "designs.parquet").iloc[0]


def test_cone_geometry_runs_mars_design_and_a_reduced_mars_pareto(env, workdir, cache,
                                                                  cone_design):
    row = cone_design
    # the design vector is the cone's own design variables and the altitude
    assert [c for c in ("length_m", "half_angle_deg", "nose_radius_m", "altitude_m", "width_m")
            if c in row.index] == ["length_m", "half_angle_deg", "nose_radius_m", "altitude_m"]
    assert row.feasible and row.v_s_plus_m_s > 0 and row.q_stag_w_cm2 > 0
    # mass from the cone's own volume: pi R^2 L / 3 of the 48-sided mesh (inscribed polygon,
    # area 48/(2 pi) sin(2 pi / 48) of the circle's), times 80 kg/m^3
    radius = 6.0 * math.tan(math.radians(12.0))
    volume = 48 / 2 * math.sin(2 * math.pi / 48) * radius**2 * 6.0 / 3.0
    assert row.mass_kg == pytest.approx(80.0 * volume, rel=1e-9)
    # the cone's own feasibility rule, as an infeasible row with its reason
    blunt = run(env, workdir, cache, "+study=mars_design", "+design.altitude_m=30000",
                "geometry=cone",
                "geometry.nose_radius_m=2.0", "hydra.run.dir=blunt")
    assert blunt.returncode == 1 and "nose_radius_m = 2.0: must be below the base radius" in \
        blunt.stderr and len(blunt.stderr.strip().splitlines()) == 1
    pareto = run(env, workdir, cache, *REDUCED_PARETO, "geometry=cone", *CONE_BOUNDS,
                 "hydra.run.dir=front")
    assert pareto.returncode == 0, pareto.stderr
    front = pd.read_parquet(workdir / "front" / "pareto.parquet")
    assert len(front) > 0 and front.feasible.all()
    assert front.length_m.between(4, 8).all() and front.half_angle_deg.between(8, 16).all()
    assert (workdir / "front" / "shapes.png").is_file()


def test_stl_body_in_mars_design_matches_the_same_body_from_its_plugin(env, workdir, cache,
                                                                      cone_design):
    stl = run(env, workdir, cache, "+study=mars_design", "+design.altitude_m=30000",
              "geometry=mesh_file",
              f"geometry.path={STL_CONE}", "geometry.nose_radius_m=0.1", "hydra.run.dir=stl")
    assert stl.returncode == 0, stl.stderr
    from_file = pd.read_parquet(workdir / "stl" / "designs.parquet").iloc[0]
    assert from_file.feasible and list(from_file.index[1:2]) == ["altitude_m"]
    from_plugin = cone_design
    # the same mesh (written with 10 significant digits), regions, nose radius and centreline
    # incidence: the same results up to the file's rounding
    for column in ("v_s_plus_m_s", "q_stag_w_cm2", "mass_kg", "l_over_d_max", "bending_deg"):
        assert from_file[column] == pytest.approx(from_plugin[column], rel=1e-6), column
    # the centreline incidence differs: the plugin states the cone's half-angle, the file body's
    # is read off its facet (inclination atan(R cos(pi/48) / L), 0.2 % less): heating ~ sin(i)^k
    assert from_file.q_centerline_w_cm2 == pytest.approx(from_plugin.q_centerline_w_cm2,
                                                         rel=3e-3)
    assert from_file.q_centerline_w_cm2 < from_plugin.q_centerline_w_cm2
    # a body without a nose radius cannot be heated: refused before the run (exit 2); mesh_file
    # is built in, so the CLI's own main in this process (conftest.cli_in_process) says it
    missing = cli_in_process("run", "+study=mars_design", "+design.altitude_m=30000",
                             "geometry=mesh_file", f"geometry.path={STL_CONE}",
                             f"run.cache_dir={cache}", "run.progress=false",
                             "hydra.run.dir=missing", cwd=workdir)
    assert missing.returncode == 2 and "geometry.nose_radius_m" in missing.stderr
    assert not (workdir / "missing").exists()


@pytest.mark.parametrize("angles", ["all", "one"])
def test_nan_plugin_is_a_one_line_exit_1_in_mars_design(env, workdir, cache, angles):
    result = run(env, workdir, cache, "+study=mars_design", "+design.altitude_m=30000",
                 "aerodynamics=nan_polar",
                 f"aerodynamics.angles={angles}", "hydra.run.dir=run")
    assert result.returncode == 1
    line = result.stderr.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line
    assert "aerodynamics plugin 'nan_polar': cd = nan at index (0,): must be finite" in line
    row = pd.read_parquet(workdir / "run" / "designs.parquet").iloc[0]  # its row is written
    assert not row.feasible and row.infeasible_reason.startswith("aerodynamics plugin 'nan_polar'")


@pytest.mark.parametrize("study", ["aero_polar", "mars_parametric"])
def test_nan_plugin_is_a_one_line_exit_1_in_polar_studies(env, workdir, cache, study):
    result = run(env, workdir, cache, f"+study={study}", "aerodynamics=nan_polar",
                 "hydra.run.dir=run")
    assert result.returncode == 1
    line = result.stderr.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line
    assert "aerodynamics plugin 'nan_polar': cd = nan at index (0,): must be finite" in line


def test_nan_plugin_gives_infeasible_rows_naming_it_in_mars_pareto(env, workdir, cache):
    # NaN for bodies above 60 m^2 of planform: part of the design space
    result = run(env, workdir, cache, *REDUCED_PARETO, "aerodynamics=nan_polar",
                 "aerodynamics.planform_above_m2=60", "hydra.run.dir=run")
    assert result.returncode == 0, result.stderr
    population = pd.read_parquet(workdir / "run" / "population.parquet")
    named = population.infeasible_reason.str.startswith("aerodynamics plugin 'nan_polar': cd")
    assert named.any() and not population.feasible[named].any()
    assert (population.violation[named] > 0).all()
    assert len(pd.read_parquet(workdir / "run" / "pareto.parquet")) > 0
    # NaN everywhere: no front at all, a one-line failure (exit 1) with the rows kept
    nothing = run(env, workdir, cache, *REDUCED_PARETO, "aerodynamics=nan_polar",
                  "hydra.run.dir=none")
    assert nothing.returncode == 1 and len(nothing.stderr.strip().splitlines()) == 1
    assert "no feasible design" in nothing.stderr and "nan_polar" in nothing.stderr
    assert len(pd.read_parquet(workdir / "none" / "population.parquet")) == 12


SHUTTLE_MODELS = ["+study=shuttle_reentry", "point_mass_aerodynamics=betts_parabolic",
                  "point_mass_heating=power_law_heating"]


def test_point_mass_plugins_fly_the_shuttle_to_bettss_optimum(env, workdir, cache):
    """Betts' shuttle models recast as a parabolic polar in radians and a power law in SI
    (tests/data/point_mass_plugin's configs): the same functions of alpha, rho and V, so the
    study must reach Betts' published optima with them, and `check` enforces all seven of
    the study's references (crossrange 0.05 deg, tf 1 %, heating limit, segment errors)."""
    result = run(env, workdir, cache, *SHUTTLE_MODELS, "hydra.run.dir=betts")
    assert result.returncode == 0, result.stderr
    check = run_cli("check", "betts", cwd=workdir, python=str(env))
    assert check.returncode == 0, check.stdout + check.stderr
    assert "7 passed, 0 failed" in check.stdout
    plugins = json.loads((workdir / "betts" / "provenance.json").read_text())["plugins"]
    assert plugins["point_mass_aerodynamics"]["distribution"] == "aga-studio-point-mass-models"
    assert plugins["point_mass_heating"]["name"] == "power_law_heating"
    # the tables hold the plugin's coefficients: its polar, evaluated here from its config
    config = json.loads((workdir / "betts" / "provenance.json").read_text())["config"]
    aero = config["point_mass_aerodynamics"]
    trajectory = pd.read_parquet(workdir / "betts" / "trajectory.parquet")
    cl = aero["cl_alpha_per_rad"] * (np.radians(trajectory.alpha_deg)
                                     - aero["alpha_zero_lift_rad"])
    assert np.allclose(trajectory.cl, cl, rtol=1e-12, atol=1e-14)
    assert np.allclose(trajectory.cd, aero["cd_min"] + aero["k"] * (cl - aero["cl_at_cd_min"]) ** 2,
                       rtol=1e-12)


def test_point_mass_plugin_parameters_change_the_optimum(env, workdir, cache):
    """Less induced drag (K 6 % below the shuttle's): a higher L/D at every lift, hence more
    crossrange than Betts' 34.1412 deg (the plugin is flown, not a copy of the built-in). Not
    much less: the optimum of a lighter-drag vehicle is less well defined; at K 10 % below,
    the 25-node start of the study's grid continuation leads to a worse local optimum (34.13 deg
    with a 1e-5 segment error; 37.83 deg from 40 or 50 nodes)."""
    result = run(env, workdir, cache, *SHUTTLE_MODELS, "point_mass_aerodynamics.k=0.68",
                 "study.heating_limits_btu_ft2_s=[null]", "hydra.run.dir=less_drag")
    assert result.returncode == 0, result.stderr
    row = pd.read_parquet(workdir / "less_drag" / "solution.parquet").iloc[0]
    assert row.converged and row.max_segment_error < 1e-6
    assert row.crossrange_deg > 34.1412 + 0.5


def test_a_bad_point_mass_plugin_output_is_a_one_line_exit_1(env, workdir, cache):
    """A negative least drag makes C_D < 0 near its minimum: refused on receipt, before any
    solve, naming the plugin and the field."""
    result = run(env, workdir, cache, *SHUTTLE_MODELS, "point_mass_aerodynamics.cd_min=-0.01",
                 "hydra.run.dir=bad")
    assert result.returncode == 1
    line = result.stderr.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line
    assert "point_mass_aerodynamics plugin 'betts_parabolic': C_D = -0.0" in line
    assert "must be > 0" in line
    assert not (workdir / "bad" / "solution.parquet").exists()


# Glide altitudes where the point-mass vehicle below needs 0.05 < C_L < 1 at entry (V_inf- 9 km/s,
# m/S 300 kg/m^2), inside each planet's default atmosphere table
POINT_MASS_GLIDE_ALTITUDE_M = {"venus": 90000.0, "earth": 60000.0, "mars": 40000.0,
                               "titan": 200000.0}


@pytest.mark.parametrize("planet", sorted(POINT_MASS_GLIDE_ALTITUDE_M))
def test_constant_lift_to_drag_point_mass_through_the_design_study_is_the_closed_form(
        env, workdir, cache, planet):
    """Issue 25: a constant-L/D plugin through the `design` study at each atmosphere planet
    (its own default atmosphere, gas and heating) equals the closed-form equilibrium glide
    written in this file, 1e-6 relative."""
    altitude = POINT_MASS_GLIDE_ALTITUDE_M[planet]
    result = run(env, workdir, cache, "+study=design", f"planet={planet}",
                 "study.v_inf_minus_m_s=9000", "study.approach_angle_deg=100",
                 "+point_mass_aerodynamics=constant_lift_to_drag", "study.mass_per_area_kg_m2=300",
                 "study.cl_max=1.0", "study.nose_radius_m=0.2", f"+design.altitude_m={altitude}",
                 "hydra.run.dir=run")
    assert result.returncode == 0, result.stderr
    config = json.loads((workdir / "run" / "provenance.json").read_text())["config"]
    l_over_d = config["point_mass_aerodynamics"]["l_over_d"]
    row = pd.read_parquet(workdir / "run" / "designs.parquet").iloc[0]
    assert row.feasible and 0.05 < row.cl_required_max < 1.0
    # the polar's L/D is the plugin's at every C_L > 0 (C_D = C_L / (L/D) sampled exactly)
    assert row.l_over_d_max == pytest.approx(l_over_d, rel=1e-12)
    assert row.v_s_plus_m_s == pytest.approx(
        closed_form_best_v_s_plus(config, altitude, l_over_d), rel=1e-6)
    v_s, v_inf_out, bending = closed_form_v_s_plus(config, altitude, l_over_d,
                                                   math.radians(row.atmospheric_bending_deg))
    assert row.v_s_plus_m_s == pytest.approx(v_s, rel=1e-9)
    assert row.v_inf_plus_m_s == pytest.approx(v_inf_out, rel=1e-9)
    assert row.bending_deg == pytest.approx(math.degrees(bending), abs=1e-9)
    # the stagnation heating at entry is the planet's heating plugin's, not zero
    assert row.q_stag_w_cm2 > 0.0
