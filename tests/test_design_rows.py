"""Every design outcome is a row : feasible, or infeasible with a reason that
names the field and value and a violation measure; a single infeasible design writes its row and
exits 1; bounds outside what the models serve are refused before anything runs (exit 2).

The refusals are made before Hydra starts: they run through the CLI's own main in this process
(conftest.cli_in_process), the same line and status without a subprocess's imports; the rows
come from the study run in this process (conftest.run_study); the exit 1 is a CLI subprocess."""

from __future__ import annotations

import pandas as pd
import pytest

from conftest import cli_in_process, run_cli, run_study

HEADER = "length_m,width_m,theta_deg,delta_deg,m,n,nose_radius_m,altitude_m\n"
GOOD = "20,4.15,5,6,0.5,0.7,0.1,30000\n"


def one_line(result) -> str:
    line = result.stderr.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line, result.stderr
    return line


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_bad_rows_of_a_designs_csv_are_rows_and_the_good_ones_survive(workdir):
    designs = workdir / "designs.csv"
    designs.write_text(HEADER + GOOD
                       + "20,4.15,5,6,0.5,0.7,0.1,150000\n"   # above the atmosphere (100 km)
                       + "20,4.15,5,6,0.5,0.7,0,30000\n"       # a sharp nose: no stagnation point
                       + "20,4.15,5,6,1.5,0.7,0.1,30000\n"     # m outside the geometry's domain
                       + "20,4.15,5,6,0.5,0.7,50,30000\n")     # bluntness larger than the body
    run_study("mars_design", f"study.designs_csv={designs}", f"run.cache_dir={workdir / 'cache'}",
              "run.progress=false", run_dir=workdir / "run")
    rows = pd.read_parquet(workdir / "run" / "designs.parquet")
    assert list(rows.feasible) == [True, False, False, False, False]
    reasons = list(rows.infeasible_reason)
    assert reasons[1].startswith("altitude_m = 150000.0: outside the altitudes")
    assert reasons[2].startswith("nose_radius_m = 0.0: the stagnation heating needs a blunt")
    assert reasons[3].startswith("m = 1.5: Input should be less than or equal to 1")
    assert reasons[4].startswith("nose_radius_m = 50: exceeds half the sharp body's centreline")
    assert (rows.violation[1:] > 0).all() and rows.violation[0] == 0
    # the violation measures the distance: m = 1.5 is 0.5 beyond its limit of 1
    assert rows.violation[3] == 1.5


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_a_single_infeasible_design_writes_its_row_and_exits_1(workdir):
    crossing = ["+design.theta_deg=4", "+design.delta_deg=20", "+design.m=0.1",
                "+design.n=0.9", "+design.altitude_m=30000"]
    result = run_cli("run", "+study=mars_design", *crossing, f"run.cache_dir={workdir / 'c'}",
                     "run.progress=false", "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 1
    assert "the design is infeasible: concave lower surface crosses" in one_line(result)
    row = pd.read_parquet(workdir / "run" / "designs.parquet").iloc[0]
    assert not row.feasible and row.violation > 0 and row.theta_deg == 4.0


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_altitudes_outside_the_atmosphere_are_refused_up_front(workdir):
    cases = [
        (["+study=mars_pareto", "study.bounds.altitude_m=[30000,200000]"],
         "study.bounds.altitude_m: altitudes 30000..200000 m are outside the atmosphere"),
        (["+study=mars_design", "+design.altitude_m=150000"],
         "design.altitude_m: altitudes 150000..150000 m are outside the atmosphere"),
        (["+study=aero_polar", "study.altitude_m=500000"],
         "study.altitude_m: altitudes 500000..500000 m are outside the atmosphere"),
        (["+study=mars_table2", "study.solutions.0.altitude_m=120000"],
         "study.solutions[0].altitude_m: altitudes 120000..120000 m are outside"),
    ]
    for index, (overrides, message) in enumerate(cases):
        result = cli_in_process("run", *overrides, f"hydra.run.dir=run{index}", cwd=workdir)
        assert result.returncode == 2, (overrides, result.stderr)
        assert message in one_line(result)
        assert not (workdir / f"run{index}").exists()


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_bounds_are_checked_against_the_design_problem(workdir):
    cases = [
        (["+study=mars_pareto", "~study.bounds.theta_deg"],
         "study.bounds: must name exactly the design variables length_m, width_m, theta_deg"),
        (["+study=mars_table2", "~study.bounds.theta_deg"],
         "study.bounds: must name exactly theta_deg, delta_deg, m, n"),
        (["+study=mars_pareto", "study.bounds.width_m=[10,4]"],
         "study.bounds.width_m: [10.0, 4.0] must be finite with lower < upper"),
        (["+study=mars_design", "+design.length_m=-1", "+design.altitude_m=30000"],
         "design.length_m = -1.0: Input should be greater than 0"),
        (["+study=mars_design", "+design.half_angle_deg=5", "+design.altitude_m=30000"],
         "design.half_angle_deg: not a design variable of geometry PowerLawWaverider"),
    ]
    for index, (overrides, message) in enumerate(cases):
        result = cli_in_process("run", *overrides, f"hydra.run.dir=run{index}", cwd=workdir)
        assert result.returncode == 2, (overrides, result.stderr)
        assert message in one_line(result)
        assert not (workdir / f"run{index}").exists()
