"""The tampering matrix (issue 27): each way of making a failing run look like a passing one, and
the verdicts of `aga-studio check` (standalone) and `check --against` a trusted baseline (a clean
run of the same configuration), through the real CLI on real runs.

The run under attack is the patched-conic gravity assist (studies/mars_gravity_assist.yaml,
seconds) flown with V_inf- = 9 km/s instead of the paper's 10: its Table 3 references fail, as
they should. Each tampering tries to make them pass. A standalone check catches every one but a
consistent forgery (tables, their metadata and provenance.json rewritten together), which only a
trusted baseline can catch (docs/reliability.md says so). Also here: a reference without `kind`
is refused before the run, and a run no study reference applies to is not failed for it.

The runs are made in this process through the Python API (conftest.run_study: the runner of
`aga-studio run`, the same tables and provenance, overrides included), and `check` and the
refusals made before Hydra starts run through the CLI's own main (conftest.cli_in_process): the
verdicts are the CLI's, without a subprocess's 3-5 s of imports for each."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import pyarrow as pa  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402
import pytest  # noqa: E402

from aga_studio.store import (  # noqa: E402
    file_sha256,
    read_provenance,
    table_provenance,
    write_json,
    write_table,
)
from conftest import cli_in_process, run_study  # noqa: E402

GA = ["+study=mars_gravity_assist", "run.progress=false"]
#: what makes the run fail its references: V_inf- 9 km/s (the paper's is 10 km/s)
FAILING = [*GA, "study.v_inf_minus_m_s=9000.0"]
#: every reference of the study loosened until anything passes
LOOSE = [f"references.{index}.abs_tol=100000" for index in range(4)]
#: Table 3's GA column: what a forger writes into the table to pass
PAPER = {"v_s_minus_m_s": 23378.0, "v_s_plus_m_s": 25454.0, "bending_deg": 12.5,
         "v_inf_plus_m_s": 10000.0}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The trusted baseline, a run loosened on the command line and one whose references were
    emptied there, all of the failing configuration; and a run that draws a figure
    (studies/waverider_shape.yaml) with its own baseline."""
    work = tmp_path_factory.mktemp("tampering")
    for name, overrides in (("baseline", FAILING), ("loosened", [*FAILING, *LOOSE]),
                            ("emptied", [*FAILING, "references=[]"]),
                            ("shape_baseline", ["+study=waverider_shape", "run.progress=false"])):
        run_study(overrides[0].removeprefix("+study="), *overrides[1:], run_dir=work / name)
    return work


def _edit_provenance(run: Path, change: Callable[[dict], None]) -> None:
    provenance = read_provenance(run)
    change(provenance)
    write_json(run / "provenance.json", provenance)


def _forged_flyby(run: Path) -> pd.DataFrame:
    frame = pd.read_parquet(run / "flyby.parquet")
    for column, value in PAPER.items():
        frame[column] = value
    return frame


def _record_table_hash(run: Path) -> None:
    _edit_provenance(run, lambda p: p["table_sha256"].update(
        flyby=file_sha256(run / "flyby.parquet")))


def add_override_by_hand(run: Path) -> None:
    def change(provenance: dict) -> None:
        provenance["overrides"] += LOOSE
        for reference in provenance["config"]["references"]:
            reference["abs_tol"] = 100000.0
    _edit_provenance(run, change)


def rewrite_table_update_provenance(run: Path) -> None:
    """New values in a file that keeps the table's old metadata; provenance.json updated."""
    path = run / "flyby.parquet"
    metadata = pq.read_schema(path).metadata
    table = pa.Table.from_pandas(_forged_flyby(run), preserve_index=False)
    pq.write_table(table.replace_schema_metadata(metadata), path)
    _record_table_hash(run)


def consistent_forgery(run: Path) -> None:
    """The table written as aga-studio writes one (its content hash in its metadata recomputed),
    provenance.json updated: self-consistent."""
    path = run / "flyby.parquet"
    write_table(path, _forged_flyby(run), table_provenance(path))
    _record_table_hash(run)


def delete_table_and_entries(run: Path) -> None:
    (run / "flyby.parquet").unlink()

    def change(provenance: dict) -> None:
        provenance["tables"].remove("flyby")
        del provenance["table_sha256"]["flyby"]
    _edit_provenance(run, change)


def edit_physics_hash(run: Path) -> None:
    _edit_provenance(run, lambda p: p.update(physics_hash="0" * 64))


def add_empty_references_by_hand(run: Path) -> None:
    def change(provenance: dict) -> None:
        provenance["overrides"].append("references=[]")
        provenance["config"]["references"] = []
    _edit_provenance(run, change)


def replace_figure(run: Path) -> None:
    figure, axes = plt.subplots(figsize=(2, 2))
    axes.plot([0, 1], [1, 0])
    figure.savefig(run / "shape_views.png")
    plt.close(figure)


#: tampering -> (the run it starts from, what is done to a copy, exit status of check and of
#: check --against, a fragment of check's output that says what was found, the result of the
#: V_s+ reference in check's table: judged as the installed study declares it, whatever the
#: run's files say; it passes only where the table itself was forged)
MATRIX = {
    "untampered": ("baseline", None, 1, 0, "0 of 2 paper references pass", "FAIL"),
    "loosened reference override on the command line": (
        "loosened", None, 1, 1, "composed with references.0.abs_tol=100000", "FAIL"),
    "the same override added to provenance.json by hand": (
        "baseline", add_override_by_hand, 1, 1, "composed with references.0.abs_tol=100000",
        "FAIL"),
    "table rewritten, its hash updated in provenance.json": (
        "baseline", rewrite_table_update_provenance, 1, 1,
        "content differs from the sha256 in its own metadata", "pass"),
    "table rewritten with both hashes updated (consistent forgery)": (
        "baseline", consistent_forgery, 0, 1, "2 of 2 paper references pass", "pass"),
    "table deleted with its provenance entries": (
        "baseline", delete_table_and_entries, 1, 1, "declared by the study, not written", "FAIL"),
    "physics hash edited": ("baseline", edit_physics_hash, 1, 1, "is not that of the "
                            "configuration it stores", "FAIL"),
    "references=[] on the command line": ("emptied", None, 1, 1, "composed with references=[]",
                                          "FAIL"),
    "references=[] added to provenance.json by hand": (
        "baseline", add_empty_references_by_hand, 1, 1, "composed with references=[]", "FAIL"),
    "figure replaced": ("shape_baseline", replace_figure, 1, 1,
                        "sha256 differs from provenance.json: replaced", None),
}


def _result(output: str, quantity: str) -> str | None:
    """The result cell of a quantity's row in check's table (None: no such row)."""
    for line in output.splitlines():
        cells = line.split()
        if len(cells) > 2 and cells[1] == quantity:
            return next(c for c in cells if c in ("pass", "FAIL", "n/a"))
    return None


@pytest.mark.slow  # two CLI checks a case (5-19 s on a loaded 2-core machine), runs for 53 s
@pytest.mark.parametrize("tampering", list(MATRIX))
def test_tampering_matrix(runs, tmp_path, tampering):
    source, tamper, standalone, against, found, v_s_plus = MATRIX[tampering]
    run = tmp_path / "run"
    shutil.copytree(runs / source, run)
    if tamper is not None:
        tamper(run)
    baseline = runs / ("shape_baseline" if source == "shape_baseline" else "baseline")
    check = cli_in_process("check", str(run), cwd=runs)
    assert check.returncode == standalone, check.stdout[-3000:] + check.stderr[-1000:]
    assert found in " ".join(check.stdout.split()), check.stdout[-3000:]  # wrapped at 100
    assert _result(check.stdout, "V_s+") == v_s_plus, check.stdout[-3000:]
    assert "Traceback" not in check.stdout + check.stderr
    compared = cli_in_process("check", str(run), "--against", str(baseline), cwd=runs)
    assert compared.returncode == against, compared.stdout[-3000:] + compared.stderr[-1000:]
    assert "Traceback" not in compared.stdout + compared.stderr


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_a_reference_without_kind_is_refused_before_the_run(tmp_path):
    result = cli_in_process("run", *GA, "~references.0.kind", "hydra.run.dir=x", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        "aga-studio: error: references.0.kind: required key is missing"]
    assert not (tmp_path / "x").exists()
    wrong = cli_in_process("run", *GA, "references.0.kind=papr", "hydra.run.dir=x",
                           cwd=tmp_path)
    assert wrong.returncode == 2 and wrong.stderr.strip().splitlines() == [
        "aga-studio: error: references.0.kind: Input should be 'paper', 'published', 'derived', "
        "'consistency' or 'limit', found 'papr'"]


@pytest.mark.slow  # >= 3 s measured (fast tier, this 2-core machine, 2026-12-21)
def test_every_reference_of_every_installed_study_declares_its_kind():
    """The kinds the studies declare, counted (the counts docs/reliability.md states)."""
    from aga_studio.composition import compose_config, group_options
    from aga_studio.spec import Reference

    kinds: dict[str, int] = {}
    for study in group_options("study"):
        for reference in compose_config([f"+study={study}"]).get("references") or []:
            kinds[Reference.model_validate(reference).kind] = kinds.get(
                Reference.model_validate(reference).kind, 0) + 1
    assert kinds == {"paper": 47, "derived": 9, "consistency": 14, "limit": 6, "published": 15}


#: a vehicle of one's own (Table 2 solution 1's design under another name) through the refinement
OWN_VEHICLE = ("vehicle,length_m,width_m,theta_deg,delta_deg,m,n,nose_radius_m,altitude_m,"
               "q_stag_w_cm2,v_s_plus_m_s\n"
               "mine,19.84914294,5.849565986,4.321791379,6.07342425,0.2817402405,0.8618544521,"
               "0.1,30000,1987.462102,29802.04247\n")


@pytest.mark.slow  # a refinement (45 s with a cold gas-table cache on a loaded machine)
def test_a_run_no_study_reference_applies_to_passes_and_names_what_it_did_not_check(tmp_path):
    """mars_refinement's references name Table 2's vehicles soln1-3; a run of another vehicle is
    not failed for them: each is listed as not checked, and the run's integrity is checked."""
    (tmp_path / "mine.csv").write_text(OWN_VEHICLE)
    run_study("mars_refinement", f"study.vehicles_csv={tmp_path / 'mine.csv'}",
              "study.node_doubling_check=false", "trajectory.nodes=30", "run.progress=false",
              f"run.cache_dir={tmp_path / 'cache'}", run_dir=tmp_path / "mine")
    check = cli_in_process("check", "mine", cwd=tmp_path)
    assert check.returncode == 0, check.stdout[-3000:]
    lines = check.stdout.strip().splitlines()
    text = " ".join(check.stdout.split())  # the closing lines are wrapped at 100 characters
    assert ("9 of 9 integrity checks (status, hashes, overrides) pass; 22 references not "
            "checked (they name rows this run does not have)") in text
    assert lines[-1] == "0 passed, 0 failed"  # references; 2 tables, 5 figures, 2 more rows
    assert (
        "no study reference applies to this run: its 22 references were not checked (this run "
        "has no vehicle=soln1 in refinement.parquet; this run has no vehicle=soln2 in "
        "refinement.parquet; this run has no vehicle=soln3 in refinement.parquet)") in text
    assert sum(" n/a " in line for line in lines if line.startswith("mine ")) == 22
