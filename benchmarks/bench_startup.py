"""CPU a user pays before anything runs: `aga-studio --help`, `plugins` and config errors.

Each command runs as a subprocess of this one; its CPU is user + sys of the child
(resource.getrusage RUSAGE_CHILDREN), median of --repeats runs. Beside it, the same command
in a process that first imports what the start-up imported before issue 28 (every plugin
kind's contract, hence the physics with scipy; the results store with pandas and pyarrow; the
runner), i.e. the previous path, in the same run of this script. The previous `run` also
started a second interpreter (os.execv), which this baseline leaves out (it cost ~0.1 s more).

    python benchmarks/bench_startup.py [--repeats 5]

Where `perf` is installed, the instructions each command retires (`perf stat -e
instructions`, median of the same repeats) are printed too: they do not change with the VM's
speed, which varied ~2.4x between sessions on this project's machine, so they are the figures to
compare across days.

The children run without PYTHONDONTWRITEBYTECODE (which some images set): a user's interpreter
writes the package's bytecode at its first import and reuses it, and the first of the repeats
here writes it too, so the median is the CPU of a start-up from bytecode.

Target (issue 28): <= 0.5 s CPU for --help, plugins and a config error.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile

from machine import print_machine

COMMANDS = {
    "--help": ["--help"],
    "plugins": ["plugins"],
    "unknown study": ["run", "+study=nope"],
    "unknown key": ["run", "+study=mars_design", "geometry.bogus=1"],
}
#: the imports of the start-up before issue 28 (aga_studio.runner imported them all)
EAGER = ("from aga_studio.contracts import KIND_CONTRACTS; import aga_studio.store, "
         "aga_studio.runner, aga_studio.spec")
PROGRAM = "import sys; {eager}; from aga_studio.cli import main; sys.exit(main(sys.argv[1:]))"


#: the children's environment: bytecode written and reused, as a user's interpreter does
CHILD_ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def child_cpu_s(argv: list[str], cwd: str) -> float:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(argv, cwd=cwd, capture_output=True, check=False, env=CHILD_ENV)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def median_cpu_s(argv: list[str], cwd: str, repeats: int) -> float:
    return statistics.median(child_cpu_s(argv, cwd) for _ in range(repeats))


def child_instructions(argv: list[str], cwd: str) -> float | None:
    """Instructions the command retires in user and kernel mode, by `perf stat` (None where
    perf is missing or not permitted)."""
    if shutil.which("perf") is None:
        return None
    result = subprocess.run(["perf", "stat", "-x", ",", "-e", "instructions", *argv], cwd=cwd,
                            capture_output=True, text=True, check=False, env=CHILD_ENV)
    for line in result.stderr.splitlines():
        fields = line.split(",")
        if len(fields) > 2 and fields[2].startswith("instructions") and fields[0].isdigit():
            return float(fields[0])
    return None


def median_instructions_g(argv: list[str], cwd: str, repeats: int) -> float | None:
    counts = [child_instructions(argv, cwd) for _ in range(repeats)]
    known = [count for count in counts if count is not None]
    return statistics.median(known) / 1e9 if known else None


def main() -> None:
    print_machine()
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    interpreter = median_cpu_s([sys.executable, "-c", "pass"], ".", args.repeats)
    print(f"python -c pass: {interpreter:.3f} s CPU (the floor)")
    print(f"{'command':<15} {'now s':>7} {'eager s':>8} {'ratio':>6} {'now G instr':>12}  "
          f"(median CPU of {args.repeats}; target <= 0.5 s)")
    with tempfile.TemporaryDirectory() as cwd:  # a config error writes nothing; kept apart
        for name, command in COMMANDS.items():
            argv = [sys.executable, "-c", PROGRAM.format(eager="pass"), *command]
            now = median_cpu_s(argv, cwd, args.repeats)
            eager = median_cpu_s([sys.executable, "-c", PROGRAM.format(eager=EAGER), *command],
                                 cwd, args.repeats)
            instructions = median_instructions_g(argv, cwd, args.repeats)
            counted = "n/a (no perf)" if instructions is None else f"{instructions:.3f}"
            print(f"{name:<15} {now:>7.3f} {eager:>8.3f} {eager / now:>6.2f} {counted:>12}"
                  f"{'' if now <= 0.5 else '  over the target'}")


if __name__ == "__main__":
    main()
