"""`aga-studio check --against` on a standalone study that declares its tolerances
(studies/mars_pareto.yaml: the glide-exit columns and the front's tables, relative 1e-6),
through the real CLI: two runs
of the same seed with another worker count agree; a column moved within its declared tolerance
passes and beyond it fails naming table, column, row, both values and the tolerance, while the
default (relative 1e-9) holds everywhere else; the baseline's recorded tolerances apply, not the
run's; a baseline with a bad tolerance block is a one-line error, exit 2.

The two runs are made in this process through the Python API (conftest.run_study: the runner of
`aga-studio run`) and `check` runs through the CLI's own main (conftest.cli_in_process): the
verdicts are the CLI's, without a subprocess's 3-5 s of imports for each."""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd
import pytest
from junit_schema import validate_junit

from aga_studio.store import file_sha256, read_provenance, table_provenance, write_json, write_table
from conftest import cli_in_process, run_study

#: slow: the full suite only (the README's test command), not the fast tier;
#: two reduced pareto runs
pytestmark = pytest.mark.slow

#: the paper pipeline's quick settings of the pareto stage (studies/paper.yaml)
PARETO = ["+study=mars_pareto", "optimizer=mopso", "study.iterations=6", "optimizer.particles=12",
          "optimizer.archive_size=30", "study.table_altitude_step_m=1000.0",
          "study.alpha_deg=[0.0,3.0,6.0,10.0,16.0,30.0]", "run.progress=false",
          "study.polish_evaluations=60"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The baseline (run.workers=2, the study's) and a run of the same seed on one worker."""
    work = tmp_path_factory.mktemp("against")
    cache = f"run.cache_dir={work / 'cache'}"
    for name, workers in (("baseline", 2), ("run", 1)):
        run_study("mars_pareto", *PARETO[1:], cache, f"run.workers={workers}",
                  run_dir=work / name)
    return work, work / "run", work / "baseline"


def _copy(run: Path, where: Path) -> Path:
    target = where / run.name
    shutil.copytree(run, target, ignore=shutil.ignore_patterns(".*"))  # figures are verified too
    return target


def _set(run: Path, table: str, column: str, row: int, value: float) -> None:
    """One value of a table replaced as a run would have written it (its sha256 recorded)."""
    path = run / f"{table}.parquet"
    frame = pd.read_parquet(path)
    frame.loc[row, column] = value
    write_table(path, frame, table_provenance(path))
    provenance = read_provenance(run)
    provenance["table_sha256"][table] = file_sha256(path)
    write_json(run / "provenance.json", provenance)


def _baseline_value(baseline: Path, table: str, column: str, row: int) -> float:
    return float(pd.read_parquet(baseline / f"{table}.parquet").loc[row, column])


def test_the_same_seed_on_another_worker_count_agrees_within_the_declared_tolerances(runs,
                                                                                    tmp_path):
    work, run, baseline = runs
    declared = read_provenance(baseline)["config"]["tolerances"]
    assert declared["*.bending_deg"] == {"rel_tol": 1e-6}  # recorded in the run's provenance
    junit = tmp_path / "check.xml"
    result = cli_in_process("check", str(run), "--against", str(baseline), "--junit",
                            str(junit), cwd=work)
    assert result.returncode == 0, result.stdout[-3000:]
    assert "FAIL" not in result.stdout and "declared tolerances" not in result.stdout
    columns = sum(len(pd.read_parquet(p).columns) for p in baseline.glob("*.parquet"))
    root = validate_junit(junit)
    cases = {(c.get("classname"), c.get("name")): c for c in root.iter("testcase")}
    assert len([k for k in cases if k[0].startswith("against.")]) == columns
    # the baseline's tables are bit-identical to a rerun on its own worker count: the
    # tolerance is needed for the BLAS, not for the optimizer (the seed fixes it)
    same = cli_in_process("check", str(baseline), "--against", str(baseline), cwd=work)
    assert same.returncode == 0, same.stdout[-2000:]


def test_a_declared_column_fails_beyond_its_tolerance_and_the_default_holds_elsewhere(
        runs, tmp_path):
    work, run, baseline = runs
    bending = _baseline_value(baseline, "pareto", "bending_deg", 0)
    heating = _baseline_value(baseline, "pareto", "q_stag_w_cm2", 0)
    sampled = _baseline_value(baseline, "population", "q_stag_w_cm2", 0)
    within = _copy(run, tmp_path / "within")
    _set(within, "pareto", "bending_deg", 0, bending * (1 + 5e-7))  # declared: rel 1e-6
    _set(within, "pareto", "q_stag_w_cm2", 0, heating * (1 + 5e-7))  # pareto.*: rel 1e-6
    passed = cli_in_process("check", str(within), "--against", str(baseline), cwd=work)
    assert passed.returncode == 0, passed.stdout[-2000:]

    beyond = _copy(run, tmp_path / "beyond")
    _set(beyond, "pareto", "bending_deg", 0, bending * (1 + 5e-6))
    _set(beyond, "population", "q_stag_w_cm2", 0, sampled * (1 + 5e-7))  # undeclared: 1e-9
    junit = tmp_path / "check.xml"
    failed = cli_in_process("check", str(beyond), "--against", str(baseline), "--junit",
                            str(junit), cwd=work)
    assert failed.returncode == 1
    lines = [line for line in failed.stdout.splitlines() if line.startswith("FAIL")]
    rows = len(pd.read_parquet(baseline / "pareto.parquet"))
    sampled_rows = len(pd.read_parquet(baseline / "population.parquet"))
    assert lines == [
        f"FAIL population.q_stag_w_cm2: row 0: {sampled * (1 + 5e-7):.17g} vs baseline "
        f"{sampled:.17g} (relative 5e-07, tolerance rel 1e-09); 1 of {sampled_rows} rows "
        "differ",
        f"FAIL pareto.bending_deg: row 0: {bending * (1 + 5e-6):.17g} vs baseline "
        f"{bending:.17g} (relative 5e-06, tolerance rel 1e-06); 1 of {rows} rows differ"]
    messages = {f.get("message") for f in validate_junit(junit).iter("failure")}
    assert messages == {line.removeprefix("FAIL ") for line in lines}


def test_the_baselines_tolerances_apply_not_the_runs(runs, tmp_path):
    """A run that declares itself lenient is still held to the baseline's tolerances; the
    difference is listed."""
    work, run, baseline = runs
    lenient = _copy(run, tmp_path / "lenient")
    bending = _baseline_value(baseline, "pareto", "bending_deg", 0)
    _set(lenient, "pareto", "bending_deg", 0, bending * (1 + 5e-6))
    provenance = read_provenance(lenient)
    provenance["config"]["tolerances"] = {"*.*": {"ignore": True}}
    write_json(lenient / "provenance.json", provenance)
    result = cli_in_process("check", str(lenient), "--against", str(baseline), cwd=work)
    assert result.returncode == 1
    assert any(line.startswith("FAIL pareto.bending_deg: row 0: ")
               for line in result.stdout.splitlines())
    assert ("provenance differs: declared tolerances: {'*.*': {'ignore': True}} vs baseline "
            "{'*.atmospheric_bending_deg': {'rel_tol': 1e-06}, ") in result.stdout


@pytest.mark.parametrize(("block", "expected"), [
    ({"*.bending_deg": {"rel_tol": -1.0}},
     "tolerances.*.bending_deg.rel_tol: Input should be greater than or equal to 0, found -1.0"),
    ({"*.bending_deg": {"rel": 1e-6}},
     "tolerances.*.bending_deg.rel: unknown key (did you mean 'rel_tol'?); allowed keys: rel_tol, "
     "abs_tol, ignore"),
    ({"bending_deg": {"rel_tol": 1e-6}},
     "tolerances.bending_deg: a key is TABLE.COLUMN (fnmatch wildcards * and ? allowed, e.g. "
     "refinement.wall_time_s or *.wall_time_s), found 'bending_deg'"),
])
def test_a_baseline_with_a_bad_tolerance_block_is_one_line_and_exit_2(runs, tmp_path, block,
                                                                      expected):
    work, run, baseline = runs
    bad = _copy(baseline, tmp_path / "bad")
    provenance = read_provenance(bad)
    provenance["config"]["tolerances"] = block
    write_json(bad / "provenance.json", provenance)
    junit = tmp_path / "check.xml"
    result = cli_in_process("check", str(run), "--against", str(bad), "--junit", str(junit),
                            cwd=work)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"aga-studio: error: {bad / 'provenance.json'}: {expected}"]
    assert "Traceback" not in result.stdout and not junit.exists()  # nothing half-written
