"""Result store: one Parquet table per kind of result, with units and provenance.

Every column's unit is in its name (``_m_s``, ``_deg``, ...) and in the field metadata ``unit``;
the run's provenance is in ``RUN_DIR/provenance.json`` and in each table's schema metadata under
the key ``aga_studio.provenance``. Each table's schema metadata also holds the sha256 of its
content (``aga_studio.content_sha256``: names, types and values), and provenance.json the sha256
of each table and figure file: `aga-studio check` recomputes both. Files are written under a
temporary name and renamed, so a killed run never leaves half a file.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aga_studio.errors import DISK_ERRNOS, UserInputError, did_you_mean

if TYPE_CHECKING:  # pandas and pyarrow are imported by the functions on tables (~0.5 s)
    import pandas as pd
    import pyarrow as pa

PROVENANCE_KEY = b"aga_studio.provenance"
CONTENT_KEY = b"aga_studio.content_sha256"
PROVENANCE_FILE = "provenance.json"

# Column-name suffixes and the SI unit they state; the longest matching suffix wins.
UNIT_SUFFIXES = {
    "_m_s": "m/s",
    "_m_s2": "m/s^2",
    "_m3_s2": "m^3/s^2",
    "_m": "m",
    "_m2": "m^2",
    "_m3": "m^3",
    "_kg": "kg",
    "_kg_m3": "kg/m^3",
    "_s": "s",
    "_deg": "deg",
    "_rad": "rad",
    "_k": "K",
    "_pa": "Pa",
    "_pa_s": "Pa s",
    "_w_cm2": "W/cm^2",
    "_w_m2": "W/m^2",
    "_j_kg": "J/kg",
    "_j_kg_k": "J/(kg K)",
}


def unit_of(column: str) -> str:
    """SI unit stated by a column name's suffix; '1' for a dimensionless name."""
    matches = [suffix for suffix in UNIT_SUFFIXES if column.endswith(suffix)]
    return UNIT_SUFFIXES[max(matches, key=len)] if matches else "1"


def temporary_name(path: Path) -> Path:
    """A unique temporary name beside `path`: .NAME.PID.RANDOM.tmp (a killed writer's leftover is
    removed by the next run in that directory, see aga_studio.rundir)."""
    return path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")


def atomic_write_bytes(path: Path, data: bytes) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = temporary_name(path)
    # created 0666 less the process umask, like any file the user writes; results are for sharing
    handle = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException as error:
        Path(temporary).unlink(missing_ok=True)
        if isinstance(error, OSError) and error.filename is None:  # say which file it was
            raise OSError(error.errno, error.strerror, str(path)) from error
        raise


@contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A temporary path beside `path` for a writer that takes a file name; renamed on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = temporary_name(path)
    try:
        yield temporary
        os.replace(temporary, path)
    except OSError as error:
        if error.filename is None or Path(error.filename) == temporary:  # name the result file
            raise OSError(error.errno, error.strerror, str(path)) from error
        raise
    finally:
        temporary.unlink(missing_ok=True)


def read_user_text(path: Path, what: str = "file") -> str:
    """A text file the user named, as UTF-8; UserInputError naming the file (and the line of
    the first byte that is not UTF-8) when it is missing, unreadable or not text."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserInputError(f"{path}: {what} not found") from None
    except IsADirectoryError:
        raise UserInputError(f"{path}: is a directory; expected a {what}") from None
    except UnicodeDecodeError as error:
        line = error.object[:error.start].count(b"\n") + 1
        raise UserInputError(f"{path}:{line}: {what} is not UTF-8 text (byte "
                             f"0x{error.object[error.start]:02x}); save it as UTF-8") from None
    except OSError as error:
        raise UserInputError(f"{path}: cannot read {what} ({error.strerror})") from None


#: spaces after a `running` provenance record (JSON allows trailing whitespace): the blocks
#: they hold let the run record its end in place when the disk is full by then
PROVENANCE_RESERVE_BYTES = 4096


def _json_bytes(data: Mapping[str, Any]) -> bytes:
    return (json.dumps(data, indent=2, sort_keys=True, default=str) + "\n").encode()


def write_json(path: Path, data: Mapping[str, Any], reserve: int = 0) -> None:
    atomic_write_bytes(path, _json_bytes(data) + b" " * reserve)


def write_end_record(path: Path, data: Mapping[str, Any]) -> None:
    """Replace a record written with a reserve (a run's `running` provenance) by its end
    (`complete` or `failed`): atomically when the disk allows, else — a full disk, a file-size
    limit — in place, into the bytes the reserve holds, so that a run on a full disk does not
    stay `running`. In place is not atomic (a kill during those few bytes can leave them
    half-written); the configuration is dropped if even the reserve is too small."""
    try:
        write_json(path, data)
        return
    except OSError as error:
        if error.errno not in DISK_ERRNOS:
            raise
        full = error
    with open(path, "r+b") as stream:
        size = os.fstat(stream.fileno()).st_size
        encoded = _json_bytes(data)
        if len(encoded) > size:
            encoded = _json_bytes({key: value for key, value in data.items()
                                   if key not in ("config", "versions", "plugins", "host")})
        if len(encoded) > size:
            raise full
        stream.write(encoded.ljust(size))
        stream.flush()
        os.fsync(stream.fileno())


def write_table(path: Path, table: pd.DataFrame, provenance: Mapping[str, Any],
                units: Mapping[str, str] | None = None) -> Path:
    """Write `table` to `path` as Parquet with per-column units and the run's provenance."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    units = dict(units or {})
    unknown = sorted(set(units) - set(table.columns))
    if unknown:
        raise ValueError(f"units given for columns that are not in the table: {unknown}")
    arrow = pa.Table.from_pandas(table, preserve_index=False)
    fields = []
    for field in arrow.schema:
        numeric = pa.types.is_integer(field.type) or pa.types.is_floating(field.type)
        unit = units.get(field.name, unit_of(field.name) if numeric else "")
        fields.append(field.with_metadata({b"unit": unit.encode()}))
    metadata = dict(arrow.schema.metadata or {})
    metadata[PROVENANCE_KEY] = json.dumps(provenance, sort_keys=True, default=str).encode()
    arrow = arrow.cast(pa.schema(fields, metadata=metadata))
    arrow = arrow.replace_schema_metadata({**metadata, CONTENT_KEY: content_sha256(arrow).encode()})
    sink = pa.BufferOutputStream()
    pq.write_table(arrow, sink)
    atomic_write_bytes(path, sink.getvalue().to_pybytes())
    return path


def content_sha256(table: pa.Table) -> str:
    """sha256 of a table's content: each column's name, type, nulls and values, independent of
    its metadata and of how Parquet encodes and chunks it (the same as written and read back)."""
    import pyarrow as pa
    import pyarrow.compute as pc

    digest = hashlib.sha256()
    for field, column in zip(table.schema, table.columns, strict=True):
        digest.update(f"{field.name}\0{field.type}\0{len(column)}\0".encode())
        digest.update(pc.is_null(column).to_numpy(zero_copy_only=False).tobytes())
        if pa.types.is_integer(field.type) or pa.types.is_floating(field.type) \
                or pa.types.is_boolean(field.type):
            filled = pc.fill_null(column, pa.scalar(0, field.type) if not pa.types.is_boolean(
                field.type) else False)
            digest.update(filled.to_numpy(zero_copy_only=False).tobytes())
        else:
            digest.update(json.dumps(column.to_pylist(), default=str).encode())
    return digest.hexdigest()


def stored_content_sha256(path: Path) -> str | None:
    """The content sha256 a table's schema metadata holds (None: written by an older
    aga-studio, or stripped)."""
    import pyarrow.parquet as pq

    value = (pq.read_schema(path).metadata or {}).get(CONTENT_KEY)
    return value.decode() if value is not None else None


def read_content_sha256(path: Path) -> str:
    """The sha256 of a table file's content, recomputed from the values read back."""
    import pyarrow.parquet as pq

    return content_sha256(pq.read_table(path))


def figure_hashes(run_dir: Path) -> dict[str, str]:
    """sha256 of every figure (PNG) under a run directory, by its path relative to it."""
    run_dir = Path(run_dir)
    return {str(path.relative_to(run_dir)): file_sha256(path)
            for path in sorted(run_dir.rglob("*.png")) if not path.name.startswith(".")}


def file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def read_table(path: Path) -> pd.DataFrame:
    import pandas as pd

    return pd.read_parquet(path)


def table_units(path: Path) -> dict[str, str]:
    import pyarrow.parquet as pq

    schema = pq.read_schema(path)
    return {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in schema}


def table_provenance(path: Path) -> dict[str, Any]:
    import pyarrow.parquet as pq

    metadata = pq.read_schema(path).metadata or {}
    if PROVENANCE_KEY not in metadata:
        raise UserInputError(f"{path}: not an aga-studio table (no provenance in its metadata)")
    return json.loads(metadata[PROVENANCE_KEY])


def read_provenance(run_dir: Path) -> dict[str, Any]:
    path = Path(run_dir) / PROVENANCE_FILE
    if not path.is_file():
        raise UserInputError(f"{path}: not found; is {run_dir} a finished aga-studio run?")
    try:
        provenance = json.loads(path.read_text())
    except json.JSONDecodeError as error:
        raise UserInputError(f"{path}:{error.lineno}: not valid JSON ({error.msg})") from None
    except (UnicodeDecodeError, OSError) as error:
        raise UserInputError(f"{path}: cannot be read ({getattr(error, 'strerror', None) or error})"
                             ) from None
    if not isinstance(provenance, dict):
        raise UserInputError(f"{path}: found a JSON {type(provenance).__name__}; expected an "
                             "object (the run's provenance, as aga-studio writes it)")
    return provenance


def check_csv_header(path: Path, line: int, header: Sequence[str],
                     allowed: Sequence[str] | None, required: Sequence[str]) -> None:
    """A CSV header the user wrote: no column twice (csv readers keep the last one silently), no
    column that nothing reads (a misspelt one would be ignored; allowed=None: the caller checks
    the names itself), every required one present. UserInputError naming the file, the line and
    the column (1-based) otherwise."""
    seen: dict[str, int] = {}
    for column, name in enumerate(header, start=1):
        if name in seen:
            raise UserInputError(f"{path}:{line}: column {column} {name!r} repeats column "
                                 f"{seen[name]}; each column may appear once")
        seen[name] = column
        if allowed is not None and name not in allowed:
            raise UserInputError(f"{path}:{line}: column {column} {name!r} is not read"
                                 f"{did_you_mean(name, allowed)}; allowed columns: "
                                 f"{', '.join(allowed)}")
    missing = [name for name in required if name not in seen]
    if missing:
        raise UserInputError(f"{path}:{line}: missing columns {', '.join(missing)}; expected "
                             f"{', '.join(required)}")


def table_problem(run_dir: Path, name: str, provenance: Mapping[str, Any]) -> str | None:
    """Why RUN_DIR/NAME.parquet is not the table its run wrote (None if it is): missing, no
    recorded sha256 in a complete run, or a sha256 other than the one recorded when it was
    written. (A killed run records no sha256: its tables are only as good as its status.)"""
    path = Path(run_dir) / f"{name}.parquet"
    recorded = (provenance.get("table_sha256") or {}).get(name)
    if not path.is_file():
        return f"no {path.name}"
    if not recorded:
        if provenance.get("status") != "complete":
            return None
        return f"{path.name} has no sha256 in {PROVENANCE_FILE}"
    if file_sha256(path) != recorded:
        return (f"{path.name} is not the table its run wrote (sha256 {file_sha256(path)[:12]}, "
                f"recorded {str(recorded)[:12]}): edited, truncated or replaced")
    return None


def job_dirs(sweep_dir: Path) -> list[Path]:
    """Run directories of a multirun (sub-directories holding a provenance.json), in job order."""
    sweep_dir = Path(sweep_dir)
    found = [p.parent for p in sweep_dir.glob(f"*/{PROVENANCE_FILE}")]

    def job_number(path: Path) -> tuple[int, str]:
        return (int(path.name), "") if path.name.isdigit() else (1 << 30, path.name)

    return sorted(found, key=job_number)


def gather(sweep_dir: Path, table: str, include_incomplete: bool = False) -> pd.DataFrame:
    """One table of every complete job of a multirun, with `job`, `status` and `overrides`
    columns in front.

    Jobs whose provenance is not `complete` (failed, still running, killed) are left out unless
    include_incomplete; ``frame.attrs["jobs"]`` lists the jobs the table holds and
    ``frame.attrs["left_out"]`` the others with their status (and reason)."""
    import pandas as pd

    frames, jobs, left_out = [], [], {}
    for run_dir in job_dirs(sweep_dir):
        try:
            provenance = read_provenance(run_dir)
        except UserInputError as error:  # a job killed mid-write of an old, non-atomic version
            left_out[run_dir.name] = f"unreadable provenance ({error})"
            continue
        status = str(provenance.get("status"))
        path = run_dir / f"{table}.parquet"
        if status != "complete" and not include_incomplete:
            reason = provenance.get("reason")
            left_out[run_dir.name] = f"{status}: {reason}" if reason else status
            continue
        problem = table_problem(run_dir, table, provenance)
        if problem is not None:
            left_out[run_dir.name] = f"{status}, {problem}"
            continue
        try:
            frame = read_table(path)
        except (OSError, ValueError) as error:  # pyarrow's ArrowInvalid is a ValueError
            detail = " ".join(str(error).split())
            left_out[run_dir.name] = f"{status}, {path.name} unreadable ({detail})"
            continue
        frame.insert(0, "overrides", " ".join(provenance.get("overrides", [])))
        frame.insert(0, "status", status)
        frame.insert(0, "job", run_dir.name)
        frames.append(frame)
        jobs.append(run_dir.name)
    if not frames:
        detail = "; ".join(f"job {job} {why}" for job, why in left_out.items())
        raise UserInputError(f"{sweep_dir}: no complete job holds {table}.parquet"
                             + (f" ({detail})" if detail else ""))
    gathered = pd.concat(frames, ignore_index=True)
    gathered.attrs.update(jobs=jobs, left_out=left_out)
    return gathered
