"""The mars_refinement and shuttle_reentry studies: Table 3 and Betts' optimum as declared
references (`aga-studio check`), the independent verification, SLSQP against IPOPT, failures as
rows, and bad input refused before anything is written.

The studies run in this process through the Python API (conftest.run_study: the composition,
validation and runner of `aga-studio run`), and `check` and the refusals made before Hydra starts
through the CLI's own main (conftest.cli_in_process): none of these tests is about the
subprocess, each of which would cost 3-5 s of imports."""

import json

import pandas as pd
import pytest

from conftest import cli_in_process, run_study

#: slow: the full suite only (the README's test command), not the fast tier;
#: IPOPT refinements of Mars vehicles
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("cache")


@pytest.fixture(scope="module")
def refinement(tmp_path_factory, cache):
    """The default study: Table 2's three vehicles, IPOPT on 100 nodes, node doubling."""
    work = tmp_path_factory.mktemp("refinement")
    run_study("mars_refinement", "run.progress=false", f"run.cache_dir={cache}",
              run_dir=work / "run")
    return work / "run"


def test_default_refinement_passes_every_declared_reference(refinement):
    # Table 3 within 1 % (V_s+), 2 % (V_inf+), 3 deg (bending), 10 % (q_max); q_max at the
    # limit (+0.1 %) on the dense grid with the heating plugin; near-max L/D in the bulk; the
    # min-heating vehicle's limit binds before its lowest point; DOP853 segment errors < 1e-6;
    # node doubling < 0.05 % (studies/mars_refinement.yaml).
    result = cli_in_process("check", str(refinement), cwd=refinement.parent)
    assert result.returncode == 0, result.stdout + result.stderr
    assert " 0 failed" in result.stdout


def test_refinement_tables_and_figures(refinement):
    table = pd.read_parquet(refinement / "refinement.parquet")
    assert list(table.vehicle) == ["soln1", "soln2", "soln3"] and table.converged.all()
    # the paper: refinement raises every solution above the simplified model
    assert (table.v_s_plus_m_s > table.v_s_plus_simplified_m_s).all()
    assert (table.bending_deg > 0).all() and (table.bending_deg < 180).all()
    trajectory = pd.read_parquet(refinement / "trajectory.parquet")
    for column in ("time_s", "altitude_m", "lon_deg", "speed_m_s", "gamma_deg", "lambda", "cl",
                   "cd", "density_kg_m3", "q_conv_w_cm2", "q_rad_w_cm2", "q_total_w_cm2"):
        assert column in trajectory.columns
    first = trajectory.groupby("vehicle").first()
    assert (first.altitude_m == 100000.0).all()  # starts at the interface
    for name in ("refinement_altitude.png", "refinement_lambda.png", "refinement_speed.png",
                 "refinement_trajectory.png", "refinement_velocity_vectors.png"):
        assert (refinement / name).stat().st_size > 10000


def test_slsqp_and_ipopt_reach_the_same_mars_optimum(tmp_path, cache):
    # issue 12: V_s+ within 1 m/s on the same grid (SLSQP is dense: a coarse grid; 16 nodes
    # were too coarse for the min-heating vehicle: IPOPT's restoration failed there after a
    # last-bit change of the polar, while 24 converge in ~20 iterations, 0.0004 m/s apart)
    values = {}
    for solver in ("ipopt", "slsqp"):
        run_study("mars_refinement", "run.progress=false", f"run.cache_dir={cache}",
                  "study.vehicles=[soln3]", "study.node_doubling_check=false",
                  "trajectory.nodes=24", f"trajectory.solver={solver}",
                  run_dir=tmp_path / solver)
        row = pd.read_parquet(tmp_path / solver / "refinement.parquet").iloc[0]
        assert row.converged, row.message
        values[solver] = row.v_s_plus_m_s
    assert abs(values["ipopt"] - values["slsqp"]) < 1.0


def test_refines_the_selection_of_a_pareto_run(tmp_path, cache):
    # a mars_pareto run directory's selected.parquet (here written from the shipped vehicles,
    # with the labels mars_pareto gives them)
    from importlib import resources
    shipped = pd.read_csv(str(resources.files("aga_studio.data")
                              / "mars_refinement_vehicles.csv"), comment="#")
    pareto = tmp_path / "pareto"
    pareto.mkdir()
    selected = shipped.drop(columns="vehicle").assign(
        label=["max_velocity", "intermediate", "min_heating"])
    selected.to_parquet(pareto / "selected.parquet")
    run_study("mars_refinement", "run.progress=false", f"run.cache_dir={cache}",
              f"study.pareto_run={pareto}", "study.vehicles=[min_heating]",
              "study.node_doubling_check=false", "trajectory.nodes=40",
              run_dir=tmp_path / "run")
    row = pd.read_parquet(tmp_path / "run" / "refinement.parquet").iloc[0]
    assert row.vehicle == "min_heating" and row.converged
    assert row.q_limit_w_cm2 == pytest.approx(shipped.q_stag_w_cm2.iloc[2])
    # the same vehicle as soln3 of the default study: Table 3 within 1 %
    assert abs(row.v_s_plus_m_s / 28898.0 - 1.0) < 0.01


def test_an_unattainable_heating_limit_is_a_row_not_a_crash(tmp_path, cache):
    design = ["+design.length_m=20", "+design.width_m=10", "+design.theta_deg=4.1",
              "+design.delta_deg=6", "+design.m=0.54", "+design.n=0.9", "+design.nose_radius_m=0.3",
              "+design.altitude_m=40000"]
    run_study("mars_refinement", "run.progress=false", f"run.cache_dir={cache}", *design,
              "study.q_max_w_cm2=20", "study.node_doubling_check=false",
              run_dir=tmp_path / "run")
    row = pd.read_parquet(tmp_path / "run" / "refinement.parquet").iloc[0]
    assert row.vehicle == "design" and not row.converged and row.message


@pytest.mark.parametrize("override, key", [
    ("study.q_max_w_cm2=-5", "study.q_max_w_cm2"),
    ("trajectory.solver=snopt", "trajectory.solver"),
    ("trajectory.nodes=1", "trajectory.nodes"),
    ("study.pareto_run=.", "study"),
])
def test_bad_input_is_refused_before_anything_is_written(tmp_path, override, key):
    result = cli_in_process("run", "+study=mars_refinement", override, "hydra.run.dir=run",
                            cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in result.stderr
    assert not (tmp_path / "run").exists()


def test_shuttle_study_passes_bettss_references(tmp_path):
    run_study("shuttle_reentry", "run.progress=false", run_dir=tmp_path / "run")
    check = cli_in_process("check", "run", cwd=tmp_path)
    assert check.returncode == 0, check.stdout + check.stderr
    solution = pd.read_parquet(tmp_path / "run" / "solution.parquet")
    assert set(solution.case) == {"no heating limit", "q <= 70"}
    provenance = json.loads((tmp_path / "run" / "provenance.json").read_text())
    assert provenance["status"] == "complete"
