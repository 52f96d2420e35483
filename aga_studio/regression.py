"""`aga-studio check RUN_DIR [--against BASELINE_DIR] [--junit FILE]`: the references of a run
and, against a baseline, every table (aga_studio.compare), on the console and as JUnit XML."""

from __future__ import annotations

from pathlib import Path

from aga_studio.check import check_path, format_rows
from aga_studio.compare import compare_runs
from aga_studio.junit import write_junit


def check_command(run_dir: Path, against: Path | None, junit: Path | None) -> int:
    """Exit status: without a baseline 1 if a reference fails; with one 1 if a table differs
    beyond its tolerance or a reference that passes in the baseline fails in the run."""
    references = check_path(run_dir)
    if against is None:
        if references:
            print(format_rows(references))
        failed = sum(not row.passed for row in references)
        print(f"\n{len(references) - failed} passed, {failed} failed")
        if junit is not None:
            print(f"wrote {write_junit(junit, references)}")
        return 1 if failed or not references else 0
    comparison = compare_runs(run_dir, against)
    baseline_references = check_path(against)
    before = {(r.run, r.quantity): r.passed for r in baseline_references}
    regressed = [r for r in references if not r.passed and before.get((r.run, r.quantity),
                                                                      False)]
    known = [r for r in references if not r.passed and r not in regressed]
    for line in comparison.provenance:
        print(f"provenance differs: {line}")
    for row in comparison.failed:
        print(f"FAIL {row.message}")
    for reference in regressed:
        print(f"FAIL reference {reference.run}: {reference.quantity}: {reference.value or '-'} "
              f"(paper {reference.reference}, tolerance {reference.tolerance}) passes in the "
              "baseline, fails here")
    compared = len(comparison.rows)
    print(f"\n{compared - len(comparison.failed)} of {compared} compared columns and tables "
          f"agree with {against}; {len(references) - len(regressed) - len(known)} of "
          f"{len(references)} references pass ({len(regressed)} regressed, {len(known)} fail "
          "in the baseline too)")
    if junit is not None:
        print(f"wrote {write_junit(junit, references, comparison, baseline_references)}")
    return 1 if comparison.failed or regressed else 0


__all__ = ["check_command"]
