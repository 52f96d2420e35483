"""The paper pipeline (+study=paper) through the real CLI: the quick profile against the shipped
baseline (this project's CI regression check), a rerun that recomputes nothing, the report in a
real headless Chromium, `check --against` failing precisely for each kind of difference, the
JUnit file against the common JUnit XML schema, and a failing stage followed by a rerun that
continues from it.

The pipeline runs are CLI subprocesses; `check`, `report` and the refusals made before Hydra
starts run through the CLI's own main in this process (conftest.cli_in_process: the same output
and status without a subprocess's 3-5 s of imports each)."""

from __future__ import annotations

import re
import shutil
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from browser import Browser, chromium_path
from junit_schema import junit_schema, validate_junit

from aga_studio.store import file_sha256, read_provenance, table_provenance, write_json, write_table
from conftest import cli_in_process, run_cli

#: slow: the full suite only (the README's test command), not the fast tier;
#: the quick paper profile, run twice (minutes)
pytestmark = pytest.mark.slow

BASELINE = Path(__file__).resolve().parent / "baselines" / "paper_quick"
QUICK = ["+study=paper", "study.profile=quick"]
STAGES = ("gravity_assist", "parametric", "table2", "pareto", "refinement", "temperatures")
#: the stages before the refinement, which the failed-stage test leaves untouched
BEFORE_REFINEMENT = STAGES[:STAGES.index("refinement")]


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """One quick-profile run (its own gas-table cache, cold) and its wall time."""
    work = tmp_path_factory.mktemp("paper")
    started = time.perf_counter()
    result = run_cli("run", *QUICK, "hydra.run.dir=quick", f"run.cache_dir={work / 'cache'}",
                     cwd=work, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    return work, work / "quick", time.perf_counter() - started, result


def _copy(run: Path, where: Path) -> Path:
    target = where / run.name
    # with the figures: check verifies their hashes
    shutil.copytree(run, target, ignore=shutil.ignore_patterns("report.*", ".*"))
    return target


def _rewrite(stage_dir: Path, table: str, frame: pd.DataFrame) -> None:
    """Replace a table as a run would have written it (its recorded sha256 updated), so that
    check --against sees the content change and not a broken file."""
    path = stage_dir / f"{table}.parquet"
    write_table(path, frame, table_provenance(path))
    provenance = read_provenance(stage_dir)
    provenance["table_sha256"][table] = file_sha256(path)
    write_json(stage_dir / "provenance.json", provenance)


def test_every_stage_runs_in_its_own_directory_with_its_provenance(quick):
    _, run, seconds, result = quick
    provenance = read_provenance(run)
    assert provenance["status"] == "complete" and provenance["pipeline"] is True
    assert provenance["profile"] == "quick"
    for stage in STAGES:
        stage_provenance = read_provenance(run / stage)
        assert stage_provenance["status"] == "complete"
        assert provenance["stages"][stage]["physics_hash"] == stage_provenance["physics_hash"]
        # one gas-table cache for every stage
        assert stage_provenance["config"]["run"]["cache_dir"] == provenance["cache_dir"]
    # the refinement refined the picks of this run's pareto stage
    refined = pd.read_parquet(run / "refinement" / "refinement.parquet")
    selected = pd.read_parquet(run / "pareto" / "selected.parquet")
    assert set(refined.vehicle) <= set(selected.label)
    assert "stage temperatures: skipped" in result.stdout or \
        provenance["stages"].get("temperatures", {}).get("status") == "complete"
    print(f"quick profile: {seconds:.1f} s")


def test_quick_profile_agrees_with_the_shipped_baseline(quick, tmp_path):
    """This project's regression check: a change that moves any number of the quick profile
    beyond its tolerance (relative 1e-9, or the one its study declares) fails here. Regenerate
    the baseline with tests/baselines/regenerate.py when a change does so on purpose."""
    work, run, _, _ = quick
    junit = tmp_path / "check.xml"
    result = cli_in_process("check", str(run), "--against", str(BASELINE), "--junit", str(junit),
                            cwd=work)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-2000:]
    assert "regressed" in result.stdout
    _assert_junit_structure(junit, run)


def test_a_second_run_on_this_machine_is_bit_identical(quick, tmp_path):
    """The cross-machine tolerances the studies declare (studies/mars_pareto.yaml,
    mars_refinement.yaml, mars_temperatures.yaml) are for another CPU's BLAS kernels; on one
    machine the quick profile is deterministic to the last bit: a second, independent run
    (every stage recomputed, the same gas-table cache) agrees with the first with
    `check --against --exact`, wall times excepted. A one-ulp change then fails --exact and
    passes the tolerant comparison, so the exact mode is not vacuous."""
    work, run, _, _ = quick
    second = run_cli("run", *QUICK, f"hydra.run.dir={tmp_path / 'again'}",
                     f"run.cache_dir={work / 'cache'}", cwd=work, timeout=600)
    assert second.returncode == 0, second.stderr[-3000:]
    exact = cli_in_process("check", str(tmp_path / "again"), "--against", str(run), "--exact",
                           cwd=work)
    assert exact.returncode == 0, exact.stdout[-3000:]
    copy = _copy(run, tmp_path / "nudged")
    selected = pd.read_parquet(copy / "pareto" / "selected.parquet")
    selected.loc[0, "width_m"] = np.nextafter(selected.loc[0, "width_m"], np.inf)
    _rewrite(copy / "pareto", "selected", selected)
    nudged = cli_in_process("check", str(copy), "--against", str(run), "--exact", cwd=work)
    assert nudged.returncode == 1
    assert "FAIL pareto/selected.width_m: row 0: " in nudged.stdout
    assert cli_in_process("check", str(copy), "--against", str(run), cwd=work).returncode == 0


def _assert_junit_structure(path: Path, run: Path) -> None:
    """The common JUnit XML schema (tests/data/junit.xsd, with the counts and messages XSD
    cannot check), and one test case per reference, per compared column, per table and figure
    (their hashes) and two per stage (its overrides and its physics hash), each in the suite of
    its kind."""
    root = validate_junit(path)
    references = sum(len(_stage_references(run / stage)) for stage in STAGES)
    tables = [p for stage in STAGES for p in (run / stage).glob("*.parquet")]
    columns = sum(len(pd.read_parquet(p).columns) for p in tables)
    figures = sum(len(read_provenance(run / stage)["figure_sha256"]) for stage in STAGES)
    integrity = len(tables) + figures + 2 * len(STAGES)
    assert int(root.get("tests")) == references + columns + integrity
    suites = {suite.get("name").partition(".")[0] for suite in root.iter("testsuite")}
    assert suites == {"paper", "derived", "consistency", "limit", "integrity", "against"}


def _stage_references(stage_dir: Path) -> list:
    from aga_studio.check import installed_references

    return installed_references(read_provenance(stage_dir), stage_dir)


def test_rerun_recomputes_nothing_and_takes_seconds(quick):
    work, run, first, _ = quick
    tables = sorted(run.glob("*/*.parquet"))
    before = {p: p.stat().st_mtime_ns for p in tables}
    started = time.perf_counter()
    result = run_cli("run", *QUICK, "hydra.run.dir=quick", f"run.cache_dir={work / 'cache'}",
                     cwd=work)
    seconds = time.perf_counter() - started
    assert result.returncode == 0, result.stderr[-2000:]
    for stage in STAGES:
        assert f"stage {stage}: up to date" in result.stdout
    assert {p: p.stat().st_mtime_ns for p in tables} == before
    # a rerun only reads: well under the first run's time, which computed everything (a ratio,
    # not seconds, so that a loaded machine slows both alike; the absolute figure is measured by
    # benchmarks/bench_paper.py)
    assert seconds < 0.5 * first, f"rerun took {seconds:.1f} s (first run {first:.1f} s)"


def test_report_is_rebuilt_from_the_stored_tables(quick):
    work, run, _, _ = quick
    (run / "report.md").unlink()
    (run / "report.html").unlink()
    result = cli_in_process("report", str(run), cwd=work)
    assert result.returncode == 0, result.stderr
    text = (run / "report.md").read_text()
    summary = re.search(r"Summary: (\d+) of (\d+) paper references pass", text)
    assert summary and int(summary.group(2)) > 0
    assert "| V_s+ | paper | 25454 |" in text  # Table 3 GA: the paper's number, its kind
    assert "## Provenance" in text and read_provenance(run)["physics_hash"] in text
    # one naming: the mapping stated once, the refinement's rows in this run's vehicle names
    # (its figures' legends), the kind beside each reference value
    assert text.count("Vehicle names: ") == 1 and "min_heating = the paper's soln 3" in text
    refinement = text[text.index("(refinement)"):text.index("(temperatures)")]
    assert "| V_s+ min_heating | paper | 28898 |" in refinement
    assert not re.search(r"^\| [^|]*soln ?\d", refinement, re.M)
    assert "| quantity | reference kind | reference | reproduced |" in text
    page = (run / "report.html").read_text()
    assert "http://" not in page and "https://" not in page and "<script" not in page


@pytest.mark.skipif(chromium_path() is None, reason="no chromium on this machine: apt-get "
                    "install chromium (.ci/run installs it, so CI always runs this test)")
def test_report_html_in_a_real_headless_chromium(quick, tmp_path):
    _, run, _, _ = quick
    figures = sorted(run.glob("*/*.png"))
    assert len(figures) >= 8
    with Browser(chromium_path()) as browser:
        browser.open((run / "report.html").as_uri())
        loaded = browser.evaluate("Array.from(document.querySelectorAll('img.figure')).map("
                                  "i => [i.alt, i.complete && i.naturalWidth > 0])")
        summary = browser.evaluate("document.querySelector('#summary .count').textContent")
        shot = browser.screenshot("#summary", tmp_path / "summary.png")
        assert browser.console_errors() == []
    assert sorted(alt for alt, _ in loaded) == sorted(p.stem for p in figures)
    assert all(ok for _, ok in loaded), loaded
    assert re.fullmatch(r"\d+ of \d+ paper references pass", summary.strip())
    from matplotlib.image import imread

    pixels = imread(shot)[..., :3]
    assert pixels.shape[0] > 50 and pixels.shape[1] > 200
    # non-blank: text and table lines, not one flat colour
    assert pixels.std() > 0.05 and len(np.unique(pixels.reshape(-1, 3), axis=0)) > 20


def test_check_against_itself_passes_and_a_perturbed_table_fails_precisely(quick, tmp_path):
    work, run, _, _ = quick
    copy = _copy(run, tmp_path)
    same_junit = tmp_path / "same.xml"
    same = cli_in_process("check", str(copy), "--against", str(run), "--junit", str(same_junit),
                          cwd=work)
    assert same.returncode == 0, same.stdout[-2000:]
    same_cases = validate_junit(same_junit).get("tests")
    pareto = pd.read_parquet(copy / "pareto" / "pareto.parquet")
    original = float(pareto.loc[2, "v_s_plus_m_s"])
    pareto.loc[2, "v_s_plus_m_s"] = original * (1 + 1e-5)  # beyond pareto.*: relative 1e-6
    _rewrite(copy / "pareto", "pareto", pareto)
    junit = tmp_path / "check.xml"
    result = cli_in_process("check", str(copy), "--against", str(run), "--junit", str(junit),
                            cwd=work)
    assert result.returncode == 1
    line = next(x for x in result.stdout.splitlines() if x.startswith("FAIL"))
    assert line.startswith("FAIL pareto/pareto.v_s_plus_m_s: row 2: ")
    assert f"{original * (1 + 1e-5):.17g} vs baseline {original:.17g}" in line
    # the JUnit file: valid, one failure, on that column's case, with the same message
    root = validate_junit(junit)
    assert (root.get("tests"), root.get("failures")) == (same_cases, "1")
    case = next(c for c in root.iter("testcase") if c.find("failure") is not None)
    assert (case.get("classname"), case.get("name")) == ("against.pareto.pareto",
                                                         "v_s_plus_m_s")
    assert case.find("failure").get("message") == line.removeprefix("FAIL ")


def test_check_against_fails_for_a_missing_column_and_an_added_row(quick, tmp_path):
    work, run, _, _ = quick
    copy = _copy(run, tmp_path)
    flyby = pd.read_parquet(copy / "gravity_assist" / "flyby.parquet")
    _rewrite(copy / "gravity_assist", "flyby", flyby.drop(columns=["bending_deg"]))
    table2 = pd.read_parquet(copy / "table2" / "table2.parquet")
    _rewrite(copy / "table2", "table2", pd.concat([table2, table2.iloc[[0]]],
                                                  ignore_index=True))
    result = cli_in_process("check", str(copy), "--against", str(run), cwd=work)
    assert result.returncode == 1
    assert ("FAIL gravity_assist/flyby: column 'bending_deg' is missing (the baseline has it)"
            in result.stdout)
    assert f"FAIL table2/table2: {len(table2) + 1} rows, baseline {len(table2)}; first extra " \
           f"row {len(table2)}: label='soln1'" in result.stdout


def test_check_against_fails_for_an_incomplete_run(quick, tmp_path):
    work, run, _, _ = quick
    copy = _copy(run, tmp_path)
    provenance = read_provenance(copy / "pareto")
    write_json(copy / "pareto" / "provenance.json", {**provenance, "status": "running"})
    junit = tmp_path / "check.xml"
    result = cli_in_process("check", str(copy), "--against", str(run), "--junit", str(junit),
                            cwd=work)
    assert result.returncode == 1
    assert (f"FAIL run {copy / 'pareto'} is incomplete (status: running, killed before it "
            "finished)") in result.stdout
    failures = [f.get("message") for f in validate_junit(junit).iter("failure")]
    assert any("incomplete (status: running" in m for m in failures)


def test_unknown_stage_or_profile_is_one_line_and_exit_2(tmp_path):
    result = cli_in_process("run", *QUICK, "study.stages=[gravity_assist,nope]",
                            "hydra.run.dir=x", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        "aga-studio: error: study: stages: unknown nope; available: gravity_assist, "
        "parametric, table2, pareto, refinement, temperatures"]
    profile = cli_in_process("run", "+study=paper", "study.profile=fast", "hydra.run.dir=y",
                             cwd=tmp_path)
    assert profile.returncode == 2 and profile.stderr.strip().splitlines() == [
        "aga-studio: error: study.profile: Input should be 'full' or 'quick', found 'fast'"]
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()  # nothing written


def test_a_failed_stage_stops_the_run_and_the_rerun_continues_from_it(quick, tmp_path):
    """In a copy of the quick run, the refinement stage is given a vehicle the pareto stage did
    not select: the stage fails while it runs (its own provenance says so), the run stops naming
    it, the finished stages are kept; the original command (the input fixed) then runs only
    that stage."""
    work, run, _, _ = quick
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    cache = f"run.cache_dir={work / 'cache'}"
    bad = ("study.stage_list.4.quick=['study.node_doubling_check=false','study.vehicles=[nope]',"
           "'trajectory.nodes=30']")
    kept = {p: p.stat().st_mtime_ns for p in copy.glob("*/*.parquet")
            if p.parent.name in BEFORE_REFINEMENT}
    first = run_cli("run", *QUICK, bad, f"hydra.run.dir={copy}", cache, cwd=work)
    assert first.returncode == 1
    lines = first.stderr.strip().splitlines()
    assert lines[-1] == (
        "aga-studio: run failed: stage refinement (mars_refinement) failed: study.vehicles: "
        "unknown nope; available: max_velocity, intermediate, min_heating; the stages before "
        "it are kept, and the same command continues from this stage")
    assert read_provenance(copy)["status"] == "failed"
    assert read_provenance(copy / "refinement")["status"] == "failed"
    for stage in BEFORE_REFINEMENT:
        assert f"stage {stage}: up to date" in first.stdout
    assert {p: p.stat().st_mtime_ns for p in kept} == kept

    second = run_cli("run", *QUICK, f"hydra.run.dir={copy}", cache, cwd=work)
    assert second.returncode == 0, second.stderr[-2000:]
    for stage in BEFORE_REFINEMENT:
        assert f"stage {stage}: up to date" in second.stdout
    assert "stage refinement: ran" in second.stdout
    assert "stage temperatures: ran" in second.stdout  # its input changed
    assert {p: p.stat().st_mtime_ns for p in kept} == kept
    assert read_provenance(copy)["status"] == "complete"
    assert read_provenance(copy / "refinement")["status"] == "complete"


def test_tolerances_most_specific_pattern_wins_and_nan_equals_nan():
    from aga_studio.compare import DEFAULT_TOLERANCE, compare_column, tolerance_for
    from aga_studio.spec import validate_tolerances

    declared = validate_tolerances({"pareto.*": {"rel_tol": 1e-6},
                                    "pareto.q_stag_w_cm2": {"abs_tol": 0.5},
                                    "refinement.wall_time_s": {"ignore": True}})
    assert (tolerance_for(declared, "pareto", "v_s_plus_m_s").rel_tol,
            tolerance_for(declared, "pareto", "v_s_plus_m_s").abs_tol) == (1e-6, 0.0)
    assert (tolerance_for(declared, "pareto", "q_stag_w_cm2").rel_tol,
            tolerance_for(declared, "pareto", "q_stag_w_cm2").abs_tol) == (1e-9, 0.5)
    assert tolerance_for(declared, "table2", "v_s_plus_m_s") == DEFAULT_TOLERANCE
    assert DEFAULT_TOLERANCE.rel_tol == 1e-9 and DEFAULT_TOLERANCE.abs_tol == 0.0
    assert tolerance_for(declared, "refinement", "wall_time_s").ignore
    base = pd.Series([1000.0, np.nan, 0.0])
    assert compare_column(pd.Series([1000.0 * (1 + 5e-10), np.nan, 0.0]), base,
                          DEFAULT_TOLERANCE) == ""
    problem = compare_column(pd.Series([1000.0, 1.0, 0.0]), base, DEFAULT_TOLERANCE)
    assert problem.startswith("row 1: 1 vs baseline nan") and "1 of 3 rows differ" in problem
    labels = compare_column(pd.Series(["a", "b"]), pd.Series(["a", "c"]), DEFAULT_TOLERANCE)
    assert labels == "row 1: 'b' vs baseline 'c'; 1 of 2 rows differ"


def test_a_stage_adds_its_tolerances_to_its_studys_own(tmp_path):
    """A stage's configuration (recorded in its provenance, which check --against reads) holds
    the tolerances its study declares and the stage's, the stage's where both name a pattern;
    a stage tolerance of a table its study does not write stops the pipeline before it runs,
    also for a stage that reads an earlier stage's files (validated only when it runs)."""
    from aga_studio.composition import compose_config
    from aga_studio.errors import UserInputError
    from aga_studio.pipeline import compose_stages
    from aga_studio.spec import validate_config

    def stages(*overrides: str) -> dict:
        run = validate_config(compose_config([*QUICK, *overrides]))
        return {stage.name: stage for stage in compose_stages(run.study.params, tmp_path, [])}

    refinement = ("+study.stage_list.4.tolerances={refinement.wall_time_s:{rel_tol:0.5},"
                  "trajectory.*:{abs_tol:1e-3}}")
    composed = stages(refinement)
    declared = composed["refinement"].config["tolerances"]
    assert {k: declared[k] for k in ("refinement.wall_time_s", "trajectory.*")} == {
        "refinement.wall_time_s": {"rel_tol": 0.5, "abs_tol": 0.0, "ignore": False},
        "trajectory.*": {"rel_tol": 1e-9, "abs_tol": 1e-3, "ignore": False}}
    # the study's own (studies/mars_refinement.yaml), kept where the stage names no pattern
    assert declared["refinement.max_defect"] == {"rel_tol": 0.0, "abs_tol": 1e-8}
    # the study's own (studies/mars_pareto.yaml), untouched where the stage declares none
    assert composed["pareto"].config["tolerances"]["*.bending_deg"] == {"rel_tol": 1e-6}
    assert "tolerances" not in composed["gravity_assist"].config
    with pytest.raises(UserInputError) as error:
        stages("+study.stage_list.4.tolerances={refinment.wall_time_s:{ignore:true}}")
    assert str(error.value) == (
        "stage 'refinement' (mars_refinement): tolerances.refinment.wall_time_s: study "
        "'mars_refinement' writes no table 'refinment'; its tables: refinement, trajectory")


def _sample_report(path: Path) -> str:
    """A report of every kind of case write_junit writes: passed, failed and skipped references,
    compared columns that agree and differ (one message with a terminal colour code, which XML
    1.0 cannot hold), and a provenance difference."""
    from aga_studio.check import CheckRow
    from aga_studio.compare import CompareRow, Comparison
    from aga_studio.junit import write_junit

    references = [CheckRow("gravity_assist", "V_s+", "25454", "25450", "-4", "±10", True, "T3",
                           "paper"),
                  CheckRow("pareto", "V_s+ end", "29808", "29100", "-708", "±1%", False, "T2",
                           "paper"),
                  CheckRow("pareto", "q end", "1998", "2300", "+302", "±5%", False, "T2",
                           "derived")]
    baseline = [references[0], references[1],
                CheckRow("pareto", "q end", "1998", "1990", "-8", "±5%", True, "T2", "derived")]
    comparison = Comparison(
        [CompareRow("pareto", "pareto", "v_s_plus_m_s", True, "pareto/pareto.v_s_plus_m_s: "
                    "13 rows, within rel 1e-09"),
         CompareRow("pareto", "pareto", "bending_deg", False, "pareto/pareto.bending_deg: row 0: "
                    "2 vs baseline 1 (relative 1, tolerance rel 1e-09); solver said \x1b[31m")],
        ["seed: 0 vs baseline 1"])
    write_junit(path, references, comparison, baseline)
    return path.read_text(encoding="utf-8")


#: (what is wrong, the valid report's text -> a report with that fault)
MALFORMED = {
    "a test case without classname": lambda t: t.replace(' classname="against.pareto.pareto"',
                                                         "", 1),
    "a count that is not a number": lambda t: t.replace(' tests="5"', ' tests="five"', 1),
    "a negative time": lambda t: t.replace('time="0"', 'time="-1"', 1),
    "a misspelt attribute": lambda t: t.replace(' failures="1"', ' failure="1"', 1),
    "a failure outside a test case": lambda t: t.replace(
        "</testsuite>", '<failure message="m">m</failure></testsuite>', 1),
    "an element the format does not have": lambda t: t.replace(
        "</testcase>", "<result>pass</result></testcase>", 1),
    "properties after the test cases": lambda t: t.replace(
        "</testsuite>", '<properties><property name="a" value="b" /></properties></testsuite>',
        1),
    "skipped and failed at once": lambda t: t.replace(
        "<failure ", '<skipped message="s" /><failure ', 1),
    "a timestamp that is not ISO 8601": lambda t: t.replace(
        '<testsuite name="paper.gravity_assist"',
        '<testsuite name="paper.gravity_assist" timestamp="yesterday"', 1),
}


def test_the_junit_writer_agrees_with_the_schema_and_the_schema_refuses_malformed_reports(
        tmp_path):
    """The validator bites: write_junit's report of every kind of case is valid, and each fault
    a JUnit reader trips over (one at a time, in that valid report) is refused by the schema;
    a control character (XML 1.0 has none) makes a file that does not parse at all."""
    import xmlschema

    text = _sample_report(tmp_path / "check.xml")
    root = validate_junit(tmp_path / "check.xml")
    assert (root.get("tests"), root.get("failures"), root.get("skipped")) == ("5", "2", "1")
    message = next(f.get("message") for f in root.iter("failure") if "bending" in f.get(
        "message"))
    assert message.endswith("solver said \\x1b[31m")  # escaped, not dropped
    schema = junit_schema()
    for fault, mutate in MALFORMED.items():
        broken = mutate(text)
        assert broken != text, f"{fault}: the mutation found nothing to change"
        assert not schema.is_valid(broken), f"the schema accepts {fault}"
        with pytest.raises(xmlschema.XMLSchemaValidationError):
            schema.validate(broken)
    with pytest.raises(ET.ParseError):
        ET.fromstring(text.replace("solver said \\x1b", "solver said \x1b"))
    # what XSD cannot say, validate_junit checks: counts and messages
    (tmp_path / "miscounted.xml").write_text(text.replace(' tests="5"', ' tests="6"', 1))
    with pytest.raises(AssertionError, match="testsuites: counts"):
        validate_junit(tmp_path / "miscounted.xml")
    (tmp_path / "silent.xml").write_text(re.sub(r'<failure message="[^"]*"', "<failure", text,
                                                count=1))
    with pytest.raises(AssertionError, match="a failure without a message"):
        validate_junit(tmp_path / "silent.xml")
