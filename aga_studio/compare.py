"""Regression check: every table of a run against the same table of a baseline run.

Two runs of the same study (a pipeline: stage by stage) must have the same tables, each with the
same columns of the same types and the same number of rows; numeric columns agree within a
tolerance, other columns exactly. Each compared column is one result row; a difference names the
table, the column, the first differing row and both values. Both runs must be complete and their
tables as written (the sha256 in provenance.json). Provenance differences (versions, git commit,
the physics hashes recomputed from both stored configurations, overrides, declared tolerances)
are listed, not failed (`check --against` fails the run's own integrity rows, see
aga_studio.check).

The tolerance of a column is the one the baseline's configuration declares (its `tolerances:`
block as recorded in its provenance.json: the study's own, for a pipeline stage with the stage's,
see studies/paper.yaml), else relative 1e-9. The baseline is the reviewed contract: its tables
are the values a run must reproduce and its tolerances how closely; the run under test has no
say in how leniently it is compared, and the comparison needs neither the study installed nor
its configuration to compose today.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow.parquet as pq

from aga_studio.errors import UserInputError
from aga_studio.provenance import physics_hash
from aga_studio.rundir import is_locked
from aga_studio.spec import validate_tolerances
from aga_studio.store import PROVENANCE_FILE, file_sha256, read_provenance
from aga_studio.tolerances import ColumnTolerance

if TYPE_CHECKING:  # pandas (~0.5 s) is imported by the functions that build tables
    import pandas as pd

#: the tolerance of a column nobody declares one for: relative 1e-9
DEFAULT_TOLERANCE = ColumnTolerance.model_validate({})
#: provenance keys whose differences are listed
PROVENANCE_KEYS = ("aga_studio_version", "git_commit", "overrides", "seed", "profile")


@dataclass(frozen=True)
class CompareRow:
    stage: str   # "" for a single run
    table: str
    column: str  # "" for a row about the whole table or run
    passed: bool
    message: str


def _location(stage: str, table: str) -> str:
    return f"{stage}/{table}" if stage else table


def _status_problem(run_dir: Path, provenance: dict[str, Any], what: str) -> str:
    status = provenance.get("status")
    if status == "complete":
        return ""
    if status == "failed":
        return f"{what} {run_dir} failed: {provenance.get('reason', '?')}"
    state = "still running" if is_locked(run_dir) else "killed before it finished"
    return f"{what} {run_dir} is incomplete (status: {status}, {state})"


def _integrity_problem(run_dir: Path, provenance: dict[str, Any], table: str) -> str:
    path = run_dir / f"{table}.parquet"
    if table not in provenance.get("tables", []):
        return f"{path}: not written by the run"
    if not path.is_file():
        return f"{path}: missing"
    recorded = (provenance.get("table_sha256") or {}).get(table)
    if recorded is None:
        return f"{path}: no sha256 recorded in provenance.json"
    if file_sha256(path) != recorded:
        return f"{path}: content differs from what the run wrote (sha256 mismatch)"
    return ""


def tolerance_for(tolerances: Mapping[str, ColumnTolerance], table: str, column: str) \
        -> ColumnTolerance:
    """The tolerance of `table.column`: the most specific matching pattern (fnmatch on
    "TABLE.COLUMN", e.g. "pareto.*"), else the default (relative 1e-9)."""
    key = f"{table}.{column}"
    matches = [pattern for pattern in tolerances if fnmatch.fnmatchcase(key, pattern)]
    if not matches:
        return DEFAULT_TOLERANCE
    return tolerances[max(matches, key=lambda p: (len(p) - p.count("*") - p.count("?"), len(p)))]


def declared_tolerances(run_dir: Path, provenance: dict[str, Any]) -> dict[str, ColumnTolerance]:
    """The `tolerances:` block a run's configuration declares, as its provenance.json records it
    (validated again: UserInputError naming the file and the key)."""
    block = (provenance.get("config") or {}).get("tolerances")
    return validate_tolerances(block, key=f"{run_dir / PROVENANCE_FILE}: tolerances")


def exact_tolerances(declared: Mapping[str, ColumnTolerance]) -> dict[str, ColumnTolerance]:
    """check --against --exact: every numeric column bit for bit (a rerun on the same machine),
    except the columns the study declares machine-dependent (ignore: wall times)."""
    return {"*.*": ColumnTolerance(rel_tol=0.0, abs_tol=0.0, ignore=False),
            **{pattern: tolerance for pattern, tolerance in declared.items() if tolerance.ignore}}


def _fmt(value: Any) -> str:
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.17g}"
    return repr(value)


def _numeric(series: pd.Series) -> bool:
    import pandas as pd

    return pd.api.types.is_numeric_dtype(series) and not pd.api.types.is_bool_dtype(series)


def compare_column(ours: pd.Series, base: pd.Series, tolerance: ColumnTolerance) -> str:
    """'' when the columns agree; else which rows differ, the first with both values."""
    if _numeric(ours) and _numeric(base):
        a = ours.to_numpy(dtype=float)
        b = base.to_numpy(dtype=float)
        both_nan = np.isnan(a) & np.isnan(b)
        limit = np.maximum(tolerance.abs_tol, tolerance.rel_tol * np.abs(b))
        with np.errstate(invalid="ignore"):
            bad = ~both_nan & ~(np.abs(a - b) <= limit)
        if not bad.any():
            return ""
        rows = np.flatnonzero(bad)
        first = int(rows[0])
        with np.errstate(invalid="ignore", divide="ignore"):
            relative = np.abs(a[first] - b[first]) / np.abs(b[first])
        return (f"row {first}: {_fmt(a[first])} vs baseline {_fmt(b[first])} (relative "
                f"{relative:.3g}, tolerance {tolerance}); {rows.size} of {a.size} rows differ")
    differ = [i for i, (x, y) in enumerate(zip(ours.tolist(), base.tolist(), strict=True))
              if not (x == y or (_is_nan(x) and _is_nan(y)))]
    if not differ:
        return ""
    first = differ[0]
    return (f"row {first}: {_fmt(ours.iloc[first])} vs baseline {_fmt(base.iloc[first])}; "
            f"{len(differ)} of {len(ours)} rows differ")


def _is_nan(value: Any) -> bool:
    return isinstance(value, float) and value != value


def compare_table(stage: str, table: str, ours: Path, base: Path,
                  tolerances: Mapping[str, ColumnTolerance]) -> list[CompareRow]:
    import pandas as pd

    where = _location(stage, table)
    a, b = pd.read_parquet(ours), pd.read_parquet(base)
    schema_a, schema_b = pq.read_schema(ours), pq.read_schema(base)
    rows = []
    for column in b.columns:
        if column not in a.columns:
            rows.append(CompareRow(stage, table, column, False, f"{where}: column {column!r} "
                                   "is missing (the baseline has it)"))
    for column in a.columns:
        if column not in b.columns:
            rows.append(CompareRow(stage, table, column, False, f"{where}: column {column!r} "
                                   "is not in the baseline"))
    if len(a) != len(b):
        extra = (f"; first extra row {len(b)}: " + ", ".join(
            f"{c}={_fmt(v)}" for c, v in list(a.iloc[len(b)].items())[:4])) if len(a) > len(b) \
            else ""
        rows.append(CompareRow(stage, table, "", False, f"{where}: {len(a)} rows, baseline "
                               f"{len(b)}{extra}"))
        return rows
    for column in b.columns:
        if column not in a.columns:
            continue
        type_a, type_b = schema_a.field(column).type, schema_b.field(column).type
        if type_a != type_b:
            rows.append(CompareRow(stage, table, column, False, f"{where}.{column}: type "
                                   f"{type_a}, baseline {type_b}"))
            continue
        tolerance = tolerance_for(tolerances, table, column)
        problem = "" if tolerance.ignore else compare_column(a[column], b[column], tolerance)
        rows.append(CompareRow(stage, table, column, not problem,
                               f"{where}.{column}: {problem}" if problem else
                               f"{where}.{column}: {len(a)} rows, "
                               f"{'values ' if tolerance.ignore else 'within '}{tolerance}"))
    return rows


def provenance_differences(ours: dict[str, Any], base: dict[str, Any], stage: str = "") \
        -> list[str]:
    """Lines naming each provenance item that differs (listed, not failed)."""
    prefix = f"{stage}: " if stage else ""
    lines = [f"{prefix}{key}: {_short(ours.get(key))} vs baseline {_short(base.get(key))}"
             for key in PROVENANCE_KEYS if ours.get(key) != base.get(key)]
    hashes = [_recomputed_physics_hash(p) for p in (ours, base)]
    if hashes[0] != hashes[1]:  # recomputed: the stored hash is the editable file's word
        lines.append(f"{prefix}physics hash (recomputed from the stored configuration): "
                     f"{hashes[0]} vs baseline {hashes[1]}")
    declared_a = (ours.get("config") or {}).get("tolerances") or {}
    declared_b = (base.get("config") or {}).get("tolerances") or {}
    if declared_a != declared_b:
        lines.append(f"{prefix}declared tolerances: {_short(declared_a)} vs baseline "
                     f"{_short(declared_b)} (the baseline's apply)")
    va, vb = ours.get("versions") or {}, base.get("versions") or {}
    lines += [f"{prefix}version of {name}: {va.get(name)} vs baseline {vb.get(name)}"
              for name in sorted(set(va) | set(vb)) if va.get(name) != vb.get(name)]
    return lines


def _recomputed_physics_hash(provenance: dict[str, Any]) -> str | None:
    config = provenance.get("config")
    return physics_hash(config) if isinstance(config, dict) else None


def _short(value: Any) -> str:
    text = " ".join(value) if isinstance(value, list) else str(value)
    return text if len(text) <= 80 else text[:77] + "..."


@dataclass
class Comparison:
    rows: list[CompareRow]
    provenance: list[str]

    @property
    def failed(self) -> list[CompareRow]:
        return [row for row in self.rows if not row.passed]


def _compare_single(run_dir: Path, base_dir: Path, ours: dict, base: dict, stage: str,
                    exact: bool) -> Comparison:
    where = stage or "run"
    if ours.get("study") != base.get("study"):
        return Comparison([CompareRow(stage, "", "", False, f"{where}: study "
                                      f"{ours.get('study')!r}, baseline {base.get('study')!r}")],
                          [])
    rows = []
    for problem in (_status_problem(run_dir, ours, "run"),
                    _status_problem(base_dir, base, "baseline")):
        if problem:
            rows.append(CompareRow(stage, "", "", False, problem))
    if rows:
        return Comparison(rows, [])
    tolerances = declared_tolerances(base_dir, base)
    if exact:
        tolerances = exact_tolerances(tolerances)
    tables_a, tables_b = list(ours.get("tables", [])), list(base.get("tables", []))
    for table in dict.fromkeys([*tables_b, *tables_a]):
        if table not in tables_a:
            rows.append(CompareRow(stage, table, "", False, f"{_location(stage, table)}: table "
                                   "missing (the baseline has it)"))
            continue
        if table not in tables_b:
            rows.append(CompareRow(stage, table, "", False, f"{_location(stage, table)}: table "
                                   "is not in the baseline"))
            continue
        problems = [p for p in (_integrity_problem(run_dir, ours, table),
                                _integrity_problem(base_dir, base, table)) if p]
        if problems:
            rows.append(CompareRow(stage, table, "", False, "; ".join(problems)))
            continue
        rows += compare_table(stage, table, run_dir / f"{table}.parquet",
                              base_dir / f"{table}.parquet", tolerances)
    return Comparison(rows, provenance_differences(ours, base, stage))


def compare_runs(run_dir: Path, base_dir: Path, exact: bool = False) -> Comparison:
    """Compare run_dir with base_dir (see the module docstring); exact: every numeric column
    bit for bit instead of within the baseline's tolerances (exact_tolerances)."""
    run_dir, base_dir = Path(run_dir), Path(base_dir)
    for path, what in ((run_dir, "run directory"), (base_dir, "baseline directory")):
        if not (path / PROVENANCE_FILE).is_file():
            raise UserInputError(f"{path}: not an aga-studio {what} (no {PROVENANCE_FILE})")
    ours, base = read_provenance(run_dir), read_provenance(base_dir)
    if not (ours.get("pipeline") or base.get("pipeline")):
        return _compare_single(run_dir, base_dir, ours, base, "", exact)
    if ours.get("study") != base.get("study") or not (ours.get("pipeline")
                                                      and base.get("pipeline")):
        return Comparison([CompareRow("", "", "", False, f"run: study {ours.get('study')!r}, "
                                      f"baseline {base.get('study')!r}")], [])
    rows = []
    for problem in (_status_problem(run_dir, ours, "run"),
                    _status_problem(base_dir, base, "baseline")):
        if problem:
            rows.append(CompareRow("", "", "", False, problem))
    result = Comparison(rows, provenance_differences(ours, base))
    stages_a, stages_b = ours.get("stages") or {}, base.get("stages") or {}
    for name in dict.fromkeys([*stages_b, *stages_a]):
        a, b = stages_a.get(name), stages_b.get(name)
        if b is None or a is None:
            which = "run" if a is None else "baseline"
            result.rows.append(CompareRow(name, "", "", False, f"stage {name}: not in the "
                                          f"{which}"))
            continue
        if a.get("status") == "skipped" and b.get("status") == "skipped":
            continue
        dir_a, dir_b = run_dir / a.get("dir", name), base_dir / b.get("dir", name)
        if not (dir_a / PROVENANCE_FILE).is_file() or not (dir_b / PROVENANCE_FILE).is_file():
            missing = dir_a if not (dir_a / PROVENANCE_FILE).is_file() else dir_b
            result.rows.append(CompareRow(name, "", "", False, f"stage {name}: {missing} has no "
                                          f"{PROVENANCE_FILE}"))
            continue
        stage = _compare_single(dir_a, dir_b, read_provenance(dir_a), read_provenance(dir_b),
                                name, exact)
        result.rows += stage.rows
        result.provenance += stage.provenance
    return result


__all__ = ["CompareRow", "Comparison", "compare_runs", "declared_tolerances", "tolerance_for"]
