"""`aga-studio` command line: parses the subcommand and dispatches; no logic of its own.

Exit status: 0 success, 1 a failed check or a failed run, 2 bad input or usage.
Each command imports what it needs when it runs (`--help` and a config error cost no physics).
`run` is the Hydra application in this process, which ends it with sys.exit on a failed run, so
call it as a command, not as `main(["run", ...])` from a Python program that should go on (use
aga_studio.api there).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from aga_studio import __version__
from aga_studio.errors import DISK_ERRNOS, UserInputError, os_error_line

USAGE = """usage: aga-studio [--version] [--help] COMMAND [ARGS]

commands:
  run [HYDRA ARGS]        run a study: aga-studio run +study=NAME [key=value ...] [-m]
                          (all Hydra syntax: +group=option, -m sweeps, hydra.run.dir=DIR,
                          --cfg job, hydra/launcher=joblib|submitit_local|submitit_slurm)
  plugins [--kind KIND]   list installed plugins (kind, name, distribution, version, error)
  check RUN_DIR           compare a run's tables with its study's references (exit 1 on a fail)
                          [--against BASELINE_DIR] every table against a baseline run instead
                          [--exact] with --against: bit for bit (a rerun on the same machine)
                          [--junit FILE] also write JUnit XML (a test case per reference/column)
  report RUN_DIR          rebuild RUN_DIR/report.md and report.html from the stored tables
  results DIR TABLE       gather one table of every complete job of a multirun
                          [--out FILE.parquet] [--include-incomplete]
"""


def _help_text() -> str:
    from aga_studio.registry import CONFIG_GROUPS, config_group_options  # no Hydra, no pydantic

    found = config_group_options()
    groups = [*CONFIG_GROUPS, *sorted(set(found) - set(CONFIG_GROUPS))]
    lines = [USAGE, "config groups (select with GROUP=OPTION, a study with +study=NAME):"]
    for group in groups:
        if group != "study":
            lines.append(f"  {group:<13} {', '.join(found.get(group, [])) or '(none yet)'}")
    lines += ["", "studies:"]
    lines += [f"  {name}" for name in found.get("study", [])]
    lines += ["", "Exit status: 0 success, 1 failed check or run, 2 bad input or usage."]
    return "\n".join(lines)


def _plugins(argv: list[str]) -> int:
    from aga_studio.registry import KINDS, config_contributions, list_plugins

    parser = argparse.ArgumentParser(prog="aga-studio plugins")
    parser.add_argument("--kind", choices=[*KINDS, "configs"],
                        help="one plugin kind, or 'configs' for contributed config packages")
    args = parser.parse_args(argv)
    rows = [("kind", "name", "distribution", "version", "summary", "status")]
    infos = [] if args.kind == "configs" else list_plugins(args.kind)
    if args.kind in (None, "configs"):
        infos += config_contributions()
    for info in infos:
        rows.append((info.kind, info.name, info.distribution, info.version, info.summary,
                     f"error: {info.error}" if info.error else "ok"))
    widths = [max(len(row[i]) for row in rows) for i in range(5)]
    for row in rows:
        print("  ".join(cell.ljust(w) for cell, w in zip(row[:5], widths, strict=True)), row[5])
    return 0


def _check(argv: list[str]) -> int:
    from aga_studio.regression import check_command

    parser = argparse.ArgumentParser(prog="aga-studio check")
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--against", type=Path, metavar="BASELINE_DIR",
                        help="compare every table with a baseline run of the same study")
    parser.add_argument("--junit", type=Path, metavar="FILE", help="write JUnit XML")
    parser.add_argument("--exact", action="store_true",
                        help="with --against: every numeric column bit for bit, not within the "
                        "baseline's cross-machine tolerances (a rerun on the same machine)")
    args = parser.parse_args(argv)
    if args.exact and args.against is None:
        print("aga-studio: check: --exact compares with a baseline: add --against BASELINE_DIR",
              file=sys.stderr)
        return 2
    return check_command(args.run_dir, args.against, args.junit, exact=args.exact)


def _results(argv: list[str]) -> int:
    from aga_studio.store import gather, write_table

    parser = argparse.ArgumentParser(prog="aga-studio results")
    parser.add_argument("sweep_dir", type=Path)
    parser.add_argument("table", help="table name, e.g. flyby")
    parser.add_argument("--out", type=Path, help="write the gathered table as Parquet")
    parser.add_argument("--include-incomplete", action="store_true",
                        help="also gather jobs whose run failed or did not finish")
    args = parser.parse_args(argv)
    frame = gather(args.sweep_dir, args.table, include_incomplete=args.include_incomplete)
    jobs, left_out = frame.attrs["jobs"], frame.attrs["left_out"]
    print(f"gathered jobs: {', '.join(jobs)}", file=sys.stderr)
    for job, why in left_out.items():
        print(f"left out job {job}: {why}", file=sys.stderr)
    if args.out:
        write_table(args.out, frame, {"gathered_from": str(args.sweep_dir), "table": args.table,
                                      "jobs": jobs, "left_out": left_out})
        print(f"wrote {args.out} ({len(frame)} rows of jobs {', '.join(jobs)})")
    else:
        with __import__("pandas").option_context("display.width", 200,
                                                 "display.max_columns", 50):
            print(frame.to_string(index=False))
    return 0


def _report(argv: list[str]) -> int:
    from aga_studio.report import write_report

    parser = argparse.ArgumentParser(prog="aga-studio report")
    parser.add_argument("run_dir", type=Path)
    args = parser.parse_args(argv)
    md, page = write_report(args.run_dir)
    print(f"wrote {md} and {page}")
    return 0


def _run(argv: list[str]) -> int:
    """The Hydra application, in this process: Hydra 1.3 reads its command line from sys.argv
    only, so sys.argv is the run's for the run's life (a second interpreter cost ~1 s of CPU
    more, for its imports again)."""
    from aga_studio.runner import main as run_main

    saved = sys.argv
    sys.argv = ["aga-studio run", *argv]
    try:
        return run_main()
    finally:
        sys.argv = saved


COMMANDS = {"run": _run, "plugins": _plugins, "check": _check, "results": _results,
            "report": _report}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(_help_text())
        return 0 if argv else 2
    if argv[0] == "--version":
        print(f"aga-studio {__version__}")
        return 0
    command = COMMANDS.get(argv[0])
    if command is None:
        print(f"aga-studio: error: unknown command {argv[0]!r}; available: "
              f"{', '.join(COMMANDS)}", file=sys.stderr)
        return 2
    try:
        return command(argv[1:])
    except UserInputError as error:
        print(f"aga-studio: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:  # a path given that the system refuses (too long, no permission)
        if error.errno in DISK_ERRNOS:  # the disk failed us, not the path we were given
            print(f"aga-studio: failed: {os_error_line(error)}", file=sys.stderr)
            return 1
        print(f"aga-studio: error: {os_error_line(error)}", file=sys.stderr)
        return 2


def entry_point() -> None:
    sys.exit(main())


if __name__ == "__main__":
    entry_point()
