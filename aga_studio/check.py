"""Reproducibility check: a finished run's tables against the references its study declares.

Nothing the run wrote is trusted on its own word:

- the references come from the installed study definition, composed again from the run's
  overrides with every override of `references` or `tolerances` left out; a run composed with
  such an override is a failed row (the only ones accepted are the vehicle renames the installed
  pipeline itself makes for a stage, see `reference_renames`);
- the physics hash is recomputed from the configuration provenance.json stores, and must equal
  the one stored there and the one of the installed study composed from the run's overrides;
- every table's file sha256 is recomputed and compared with provenance.json, its content sha256
  with the one in its own Parquet schema metadata, and the provenance embedded in each table with
  provenance.json; a table the study declares and the run lacks is a failed row;
- every figure's sha256 is recomputed and compared with provenance.json.

Each reference says what kind of evidence it is (spec.REFERENCE_KINDS); the integrity rows are of
kind "integrity". A reference whose row selector names a value the table does not hold at all (a
vehicle this run did not fly) does not apply to the run: it is listed as not checked, neither
passed nor failed. What a standalone check cannot detect is a consistent forgery (tables,
metadata and provenance.json rewritten together): `check --against` a trusted baseline can
(docs/reliability.md).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import ValidationError

from aga_studio.composition import compose_config
from aga_studio.errors import UserInputError
from aga_studio.provenance import physics_hash
from aga_studio.registry import format_validation_error, plugin_class
from aga_studio.rundir import is_locked
from aga_studio.spec import REFERENCE_KINDS, Reference
from aga_studio.store import (
    PROVENANCE_FILE,
    figure_hashes,
    file_sha256,
    job_dirs,
    read_content_sha256,
    read_provenance,
    read_table,
    stored_content_sha256,
    table_provenance,
)

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

#: the kind of the rows that verify the run itself (status, hashes, overrides), not a result
INTEGRITY = "integrity"
#: how each kind is named in summaries (a derived reference is never called the paper's)
KIND_LABELS = {"paper": "paper references", "published": "published references",
               "derived": "derived references (from the paper's own numbers: not independent)",
               "consistency": "consistency checks", "limit": "limit checks",
               INTEGRITY: "integrity checks (status, hashes, overrides)"}
#: provenance items each table's embedded provenance must agree with provenance.json on
EMBEDDED_KEYS = ("study", "config", "physics_hash", "overrides", "seed")
#: top-level configuration blocks that judge a run: an override of either is refused
JUDGING_KEYS = ("references", "tolerances")


@dataclass(frozen=True)
class CheckRow:
    run: str
    quantity: str
    reference: str
    value: str
    deviation: str
    tolerance: str
    passed: bool
    note: str  # the reference's source, or why it could not be checked
    kind: str = INTEGRITY  # a reference's kind (spec.REFERENCE_KINDS) or INTEGRITY
    applies: bool = True   # False: a reference naming rows this run does not have (not checked)

    @property
    def failed(self) -> bool:
        return self.applies and not self.passed

    @property
    def result(self) -> str:
        return "n/a" if not self.applies else "pass" if self.passed else "FAIL"


def _rows(frame: pd.DataFrame, where: dict[str, Any]) -> tuple[pd.DataFrame | None, str]:
    rows = frame
    for column, wanted in where.items():
        if column not in rows.columns:
            return None, f"no column {column!r} to select rows"
        rows = rows[rows[column] == wanted]
    return rows, ""


def _absent_selector(frame: pd.DataFrame, where: dict[str, Any]) -> str:
    """'column=value' of a selector value no row of a non-empty table holds ('' if none): the
    reference is about something this run did not compute (a vehicle it did not fly)."""
    if frame.empty:
        return ""  # a study writes rows for what it ran: an empty table is a failure
    for column, wanted in where.items():
        if column in frame.columns and not (frame[column] == wanted).any():
            return f"{column}={wanted}"
    return ""


def _check_value(ref: dict, rows: pd.DataFrame) -> tuple[str, str, bool, str]:
    if len(rows) != 1:
        return "nan", "", False, f"{len(rows)} rows match {ref.get('where') or 'the table'}, " \
                                 "expected 1"
    value = float(rows[ref["column"]].iloc[0])
    limit = ref["abs_tol"] if ref.get("abs_tol") is not None else ref["rel_tol"] * abs(
        ref["value"])
    passed = math.isfinite(value) and abs(value - ref["value"]) <= limit
    return f"{value:.6g}", f"{value - ref['value']:+.4g}", passed, ref["source"]


def _check_trend(ref: dict, rows: pd.DataFrame) -> tuple[str, str, bool, str]:
    if ref["along"] not in rows.columns:
        return "", "", False, f"no column {ref['along']!r} to order the rows"
    ordered = rows.sort_values(ref["along"])
    values = ordered[ref["column"]].to_numpy(dtype=float)
    steps = np.diff(values)
    passed = len(values) >= 2 and bool(np.all(steps > 0) if ref["trend"] == "increasing"
                                       else np.all(steps < 0))
    shown = " -> ".join(f"{v:.4g}" for v in values)
    return shown, "", passed, ref["source"] if len(values) >= 2 else "fewer than 2 rows"


def _failed(run: str, quantity: str, note: str, value: str = "") -> CheckRow:
    return CheckRow(run, quantity, "", value, "", "", False, note)


def _passed(run: str, quantity: str, value: str, note: str) -> CheckRow:
    return CheckRow(run, quantity, "", value, "", "", True, note)


def _override_key(override: str) -> str:
    return override.partition("=")[0].lstrip("+~").strip()


def judging_overrides(overrides: Iterable[str]) -> list[str]:
    """The overrides that change how a run is judged: any key path through `references` or
    `tolerances` (`references.0.abs_tol=...`, `references=[]`, `~tolerances`,
    `study.stage_list.4.tolerances=...`, ...)."""
    return [o for o in overrides
            if any(part.split("[")[0] in JUDGING_KEYS for part in _override_key(o).split("."))]


def reference_renames(config: dict[str, Any], rename: dict[str, str]) -> list[str]:
    """Overrides that rename the `where.vehicle` of a study's references (by list index), as a
    pipeline stage's `rename_vehicles` asks (aga_studio.pipeline)."""
    out = []
    for index, ref in enumerate(config.get("references") or []):
        vehicle = (ref.get("where") or {}).get("vehicle")
        if vehicle in rename:
            out.append(f"references.{index}.where.vehicle={rename[vehicle]}")
    return out


def _installed_rename(run_dir: Path | None) -> dict[str, str]:
    """The `rename_vehicles` of the stage run_dir is, as the installed pipeline study declares it
    (not as the run recorded it); {} for a run that is no pipeline stage."""
    if run_dir is None or not (run_dir.parent / PROVENANCE_FILE).is_file():
        return {}
    try:
        parent = read_provenance(run_dir.parent)
    except UserInputError:
        return {}
    if not (isinstance(parent, dict) and parent.get("pipeline") and parent.get("study")):
        return {}
    return dict(_pipeline_renames(str(parent["study"])).get(run_dir.name, {}))


@functools.cache
def _pipeline_renames(study: str) -> dict[str, dict[str, str]]:
    """Each stage's `rename_vehicles` in the installed pipeline study (composed once a process:
    a pipeline's check asks for each stage)."""
    pipeline = compose_config([f"+study={study}"])
    return {stage.get("name"): dict(stage.get("rename_vehicles") or {})
            for stage in (pipeline.get("study") or {}).get("stage_list") or []}


@dataclass(frozen=True)
class StudyDefinition:
    """What the installed study says of a run: its references and tables, and the rows that
    say whether the run's configuration is the installed study's."""

    references: list[dict[str, Any]]
    tables: tuple[str, ...]
    rows: list[CheckRow]


def study_definition(provenance: dict[str, Any], run_dir: Path | None = None) \
        -> StudyDefinition:
    """The installed study composed from the run's overrides without any override of references
    or tolerances (UserInputError if that is not possible), and integrity rows: the physics hash
    recomputed from the stored configuration against the stored one and the composed one, and
    one row for the overrides that judge the run."""
    run = run_dir.name if run_dir is not None else str(provenance.get("study"))
    overrides = provenance.get("overrides")
    if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
        raise UserInputError("provenance.json: no overrides to compose the study from")
    judging = judging_overrides(overrides)
    config = compose_config([o for o in overrides if o not in judging])
    allowed = reference_renames(config, _installed_rename(run_dir))
    if allowed:
        config = compose_config([*(o for o in overrides if o not in judging), *allowed])
    refused = [o for o in judging if o not in allowed]
    rows = [_failed(run, "overrides of references and tolerances", "composed with "
                    f"{' '.join(refused)}: check takes the references from the installed study, "
                    "and a run judged by loosened references or tolerances is no result",
                    f"{len(refused)} override(s)") if refused else
            _passed(run, "overrides of references and tolerances",
                    f"{len(allowed)} vehicle renames" if allowed else "none",
                    "the installed study's references apply")]
    stored = provenance.get("config")
    recomputed = physics_hash(stored) if isinstance(stored, dict) else None
    composed = physics_hash(config)
    if recomputed is None:
        rows.append(_failed(run, "physics hash", "provenance.json holds no configuration"))
    elif recomputed != provenance.get("physics_hash"):
        rows.append(_failed(run, "physics hash", "the hash provenance.json states "
                            f"({str(provenance.get('physics_hash'))[:12]}) is not that of the "
                            f"configuration it stores ({recomputed[:12]}): edited",
                            recomputed[:12]))
    elif recomputed != composed:
        rows.append(_failed(run, "physics hash", f"the installed study "
                            f"{provenance.get('study')!r} composed with the run's overrides is "
                            f"not the configuration of this run ({composed[:12]} vs "
                            f"{recomputed[:12]}); the run comes from another version or was "
                            "edited", recomputed[:12]))
    else:
        rows.append(_passed(run, "physics hash", recomputed[:12], "recomputed from the stored "
                            "configuration; the installed study's"))
    try:
        references = [Reference.model_validate(ref).model_dump()
                      for ref in config.get("references") or []]
    except ValidationError as error:
        raise UserInputError(format_validation_error(error, "references")) from None
    runner = str((config.get("study") or {}).get("runner"))
    tables = tuple(getattr(plugin_class("study", runner, key="study.runner"), "tables", ()))
    return StudyDefinition(references, tables, rows)


def installed_references(provenance: dict[str, Any], run_dir: Path | None = None) \
        -> list[dict[str, Any]]:
    """The references of the run's study as the installed study definition declares them."""
    return study_definition(provenance, run_dir).references


def _table_row(run_dir: Path, provenance: dict[str, Any], name: str) -> CheckRow:
    run = run_dir.name
    path = run_dir / f"{name}.parquet"
    recorded = (provenance.get("table_sha256") or {}).get(name)
    quantity = f"table {path.name}"
    if name not in provenance.get("tables", []):
        return _failed(run, quantity, "declared by the study, not written by the run (or its "
                       "entry was removed from provenance.json)")
    if not path.is_file():
        return _failed(run, quantity, "missing")
    if recorded is None:
        return _failed(run, quantity, "no sha256 recorded in provenance.json")
    try:
        digest, content = file_sha256(path), read_content_sha256(path)
        stored_content, embedded = stored_content_sha256(path), table_provenance(path)
    except (OSError, ValueError, UserInputError) as error:
        return _failed(run, quantity, f"unreadable ({' '.join(str(error).split())[:80]})")
    value = digest[:12]
    if digest != recorded:
        return _failed(run, quantity, "sha256 mismatch: the file differs from the one "
                       "provenance.json records (edited, truncated or replaced)", value)
    if stored_content is None:
        return _failed(run, quantity, "no content sha256 in its metadata (written by an older "
                       "aga-studio, or stripped)", value)
    if content != stored_content:
        return _failed(run, quantity, "content differs from the sha256 in its own metadata: "
                       "rewritten", value)
    differing = [key for key in EMBEDDED_KEYS if embedded.get(key) != provenance.get(key)]
    if differing:
        return _failed(run, quantity, f"provenance.json differs from the provenance the table "
                       f"was written with ({', '.join(differing)}): edited", value)
    return _passed(run, quantity, value, "sha256 as in provenance.json and its metadata")


def _figure_rows(run_dir: Path, provenance: dict[str, Any]) -> list[CheckRow]:
    run = run_dir.name
    present = figure_hashes(run_dir)
    recorded = provenance.get("figure_sha256")
    if not isinstance(recorded, dict):
        return [_failed(run, "figures", "no figure hashes in provenance.json (written by an "
                        f"older aga-studio): {', '.join(present)} cannot be verified")] \
            if present else []
    rows = []
    for name in sorted(set(recorded) | set(present)):
        quantity = f"figure {name}"
        if name not in recorded:
            rows.append(_failed(run, quantity, "not written by the run (no sha256 recorded)",
                                present[name][:12]))
        elif name not in present:
            rows.append(_failed(run, quantity, "missing"))
        elif present[name] != recorded[name]:
            rows.append(_failed(run, quantity, "sha256 differs from provenance.json: replaced "
                                "or edited", present[name][:12]))
        else:
            rows.append(_passed(run, quantity, present[name][:12], "sha256 as in "
                                "provenance.json"))
    return rows


def _reference_row(run_dir: Path, provenance: dict[str, Any], ref: dict[str, Any]) -> CheckRow:
    run = run_dir.name
    if ref.get("trend"):
        reference, tolerance = f"{ref['trend']} in {ref['along']}", "strict"
    else:
        reference = f"{ref['value']:.6g}"
        tolerance = (f"±{ref['abs_tol']:g}" if ref.get("abs_tol") is not None
                     else f"±{100 * ref['rel_tol']:g}%")

    def row(value: str, deviation: str, passed: bool, note: str,
            applies: bool = True) -> CheckRow:
        return CheckRow(run, ref["quantity"], reference, value, deviation, tolerance, passed,
                        note, ref["kind"], applies)

    path = run_dir / f"{ref['table']}.parquet"
    if not path.is_file():
        return row("", "", False, f"missing table {path.name}")
    if ref["table"] not in provenance.get("tables", []):
        return row("", "", False, f"table {path.name} was not written by this run")
    try:  # a table that failed verification is still shown (its integrity row says why)
        frame = read_table(path)
    except (OSError, ValueError):
        return row("", "", False, f"{path.name} is unreadable")
    where = ref.get("where") or {}
    absent = _absent_selector(frame, where)
    if absent:
        return row("", "", False, f"not checked: this run has no {absent} in {path.name}",
                   applies=False)
    rows, problem = _rows(frame, where)
    if rows is None:
        return row("", "", False, problem)
    if ref["column"] not in frame.columns:
        return row("", "", False, f"no column {ref['column']!r} in {path.name}")
    check = _check_trend if ref.get("trend") else _check_value
    return row(*check(ref, rows))


def check_run(run_dir: Path) -> list[CheckRow]:
    run_dir = Path(run_dir)
    provenance = read_provenance(run_dir)
    run = run_dir.name
    if not isinstance(provenance, dict):
        return [_failed(run, "provenance", f"{PROVENANCE_FILE} is not a JSON object")]
    if provenance.get("pipeline"):  # a pipeline (aga_studio.pipeline): its stages' references
        return check_pipeline(run_dir, provenance)
    status = provenance.get("status")
    if status == "failed":
        return [_failed(run, "run status", f"failed: {provenance.get('reason', '?')}",
                        "failed")]
    if status != "complete":
        state = ("still running" if is_locked(run_dir) else
                 "killed or crashed before it finished (no process holds it); rerun it")
        return [_failed(run, "run status", f"{status}: {state}", str(status))]
    try:
        definition = study_definition(provenance, run_dir)
    except UserInputError as error:
        definition = StudyDefinition([], (), [_failed(run, "study definition", str(error))])
    names = list(dict.fromkeys([*definition.tables, *provenance.get("tables", [])]))
    if not isinstance(provenance.get("table_sha256"), dict):
        rows = [_failed(run, "tables", "no table hashes in provenance.json (written by an "
                        "older aga-studio); the tables cannot be verified")]
    else:
        rows = [_table_row(run_dir, provenance, name) for name in names]
    rows += _figure_rows(run_dir, provenance)
    rows += definition.rows
    rows += [_reference_row(run_dir, provenance, ref) for ref in definition.references]
    return rows


def check_pipeline(run_dir: Path, provenance: dict[str, Any]) -> list[CheckRow]:
    """Every stage's references (rows named by stage); a failed or unfinished pipeline, a stage
    its configuration selects without a run, and an override of references or tolerances are
    failed rows."""
    rows = []
    if provenance.get("status") != "complete":
        rows.append(_failed(run_dir.name, "run status", f"{provenance.get('status')}: "
                            f"{provenance.get('reason', 'the pipeline did not finish')}"))
    judging = judging_overrides(provenance.get("overrides") or [])
    if judging:
        rows.append(_failed(run_dir.name, "overrides of references and tolerances",
                            f"composed with {' '.join(judging)}: the stages are judged by their "
                            "installed studies' references", f"{len(judging)} override(s)"))
    stored = provenance.get("config")
    config: dict[str, Any] = stored if isinstance(stored, dict) else {}
    if physics_hash(config) != provenance.get("physics_hash"):
        rows.append(_failed(run_dir.name, "physics hash", "the hash provenance.json states is "
                            "not that of the configuration it stores: edited"))
    study = config.get("study") or {}
    selected = study.get("stages")
    records = provenance.get("stages") or {}
    for spec in study.get("stage_list") or []:
        name = spec.get("name")
        if (selected is not None and name not in selected) or name in records:
            continue
        if not spec.get("optional"):
            rows.append(_failed(name, "run status", "selected by the pipeline's configuration, "
                                "no record of it in provenance.json"))
    for name, record in records.items():
        if record.get("status") == "skipped":
            continue
        stage_dir = run_dir / record.get("dir", name)
        if not (stage_dir / PROVENANCE_FILE).is_file():
            rows.append(_failed(name, "run status", f"{stage_dir}: no {PROVENANCE_FILE}"))
            continue
        rows += check_run(stage_dir)
    return rows


def check_path(path: Path) -> list[CheckRow]:
    """Check a run directory, or every job of a multirun directory."""
    path = Path(path)
    if not path.is_dir():
        raise UserInputError(f"{path}: no such run directory")
    if (path / PROVENANCE_FILE).is_file():
        return check_run(path)
    jobs = job_dirs(path)
    if not jobs:
        raise UserInputError(f"{path}: neither a run directory ({PROVENANCE_FILE}) nor a multirun "
                             "directory with job runs")
    return [row for job in jobs for row in check_run(job)]


def counts(rows: Iterable[CheckRow]) -> dict[str, tuple[int, int]]:
    """(passed, checked) of each kind present, in the order of KIND_LABELS; rows that do not
    apply are not counted."""
    rows = list(rows)
    out = {}
    for kind in KIND_LABELS:
        checked = [row for row in rows if row.kind == kind and row.applies]
        if checked:
            out[kind] = (sum(row.passed for row in checked), len(checked))
    return out


def summary(rows: Iterable[CheckRow], leave_out: tuple[str, ...] = ()) -> str:
    """One line: 'P of N paper references pass; ...', each kind apart (but those left out),
    then what was not checked."""
    rows = list(rows)
    parts = [f"{good} of {total} {KIND_LABELS[kind]} pass"
             for kind, (good, total) in counts(rows).items() if kind not in leave_out]
    skipped = [row for row in rows if not row.applies]
    if skipped:
        parts.append(f"{len(skipped)} references not checked (they name rows this run does not "
                     "have)")
    return "; ".join(parts) if parts else "nothing to check"


def paper_count(rows: Iterable[CheckRow]) -> tuple[int, int]:
    return counts(rows).get("paper", (0, 0))


def format_rows(rows: list[CheckRow], max_width: int | None = None) -> str:
    """The check as a text table; with max_width (a terminal), the widest columns are cut to
    fit (a cut cell ends in '...'; the report holds every cell whole)."""
    header = ("run", "quantity", "kind", "reference", "value", "deviation", "tolerance",
              "result", "source")
    body = [(r.run, r.quantity, r.kind, r.reference, r.value, r.deviation, r.tolerance, r.result,
             r.note) for r in rows]
    widths = [max(len(line[i]) for line in [header, *body]) for i in range(len(header))]
    while max_width and sum(widths) + 2 * (len(widths) - 1) > max_width and max(widths) > 12:
        widths[widths.index(max(widths))] -= 1  # narrow the widest column, one step at a time
    lines = ["  ".join((cell if len(cell) <= width else cell[:width - 3] + "...").ljust(width)
                       for cell, width in zip(line, widths, strict=True))
             .rstrip() for line in [header, *body]]
    lines.insert(1, "  ".join("-" * width for width in widths))
    return "\n".join(lines)


def check_verdict(rows: list[CheckRow]) -> tuple[str, int]:
    """The closing lines of a standalone check and its exit status: 1 if a row fails; 0 when
    every row that applies passes, saying so when no reference applied (and naming them)."""
    failed = sum(row.failed for row in rows)
    lines = [summary(rows)]
    references = [row for row in rows if row.kind in REFERENCE_KINDS]
    if not references:
        lines.append("the study declares no references: only the run's status, hashes and "
                     "overrides were checked")
    elif not any(row.applies for row in references):
        reasons = dict.fromkeys(row.note.removeprefix("not checked: ") for row in references)
        lines.append(f"no study reference applies to this run: its {len(references)} "
                     f"references were not checked ({'; '.join(reasons)})")
    # passed: the references that pass; failed: every row that fails, integrity rows included
    passed = sum(row.passed and row.applies for row in references)
    lines.append(f"{passed} passed, {failed} failed")
    return "\n".join(lines), 1 if failed else 0
