"""Benchmark of the monte_carlo study (issue 24 item 2): 1000 guided Mars AGA passes.

A Table 2 vehicle (soln3, the quick 30-node refinement: refined here first unless
--refinement-run DIR is given) flown 1000 times through the Mars dispersion set
(configs/dispersions/mars.yaml) under `tracking`, through the real CLI, on
- executor=local with 1 worker (the run's process) and with 2 worker processes: the wall time
  of the cases (the study's "flew N cases in T s" line; the pool's start is printed apart;
  target <= 60 s for 1000 with 2 workers on this 2-core machine) and the speed-up of 2 workers
  over 1 (target >= 1.8);
- executor=dask on a LocalCluster of 2 workers: its overhead per case against local with 2
  workers in the same session, (T_dask - T_local) / N, the cluster's start apart (target
  <= 5 ms); and the naive baseline, one case a task (executor.task_s=0, as the executor was
  before it sent chunks);
and checks that the four `cases` tables are identical. The machine may be shared: the load
average is printed beside every figure (1-minute, before and after each run). A wall time on a
machine that other jobs load measures the share of the cores the run got, so the dask overhead
is also given in CPU, which the load changes far less: each 2-worker way is run again with
--small cases, and the CPU of the run's whole process tree (getrusage of the waited-for
children: the run, its workers, the nannies) over the extra cases is the CPU per case, the
starts cancelled out. On two cores that both workers keep busy, extra CPU X per case costs at
most X of wall time (X / 2 when it spreads over both).

    python benchmarks/bench_monte_carlo.py [--cases N] [--small M] [--refinement-run DIR]
                                           [--strict]

--strict exits with status 1 if a target is missed (dask's by its CPU figure, the one a
loaded machine leaves meaningful).
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

CASE_PHASE_TARGET_S = 60.0
SPEED_UP_TARGET = 1.8
DASK_OVERHEAD_TARGET_S = 5e-3
QUICK = ("trajectory.nodes=30", "run.progress=false")


def load() -> str:
    return f"{os.getloadavg()[0]:.2f}"


def children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def cli(work: Path, *args: str) -> str:
    env = {k: v for k, v in os.environ.items() if not k.startswith("HYDRA_")}
    result = subprocess.run([sys.executable, "-m", "aga_studio", "run", *args], cwd=work,
                            env=env, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"aga-studio run {' '.join(args)} failed:\n{result.stderr}")
    return result.stdout + result.stderr  # the log is on stdout


class Flown:
    """One run's case phase (wall, from the study's log) and its whole process tree's CPU."""

    def __init__(self, work: Path, common: list[str], overrides: list[str], cases: int,
                 name: str):
        before, cpu = load(), children_cpu_s()
        started = time.perf_counter()
        log = cli(work, *common, f"study.cases={cases}", *overrides, f"hydra.run.dir={name}")
        total = time.perf_counter() - started
        self.cpu_s = children_cpu_s() - cpu
        match = re.search(r"flew (\d+) cases in ([0-9.]+) s .*pool's start: ([0-9.]+) s", log)
        assert match, log
        self.phase_s, self.start_s = float(match.group(2)), float(match.group(3))
        self.text = (f"cases {self.phase_s:7.2f} s ({1e3 * self.phase_s / cases:.1f} ms/case), "
                     f"pool start {self.start_s:5.2f} s, whole run {total:6.1f} s, CPU "
                     f"{self.cpu_s:6.1f} s  [load {before} -> {load()}]")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=1000)
    parser.add_argument("--small", type=int, default=200,
                        help="cases of the second run of each 2-worker way (the CPU per case)")
    parser.add_argument("--refinement-run", type=Path, default=None)
    parser.add_argument("--strict", action="store_true")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench_monte_carlo_"))
    cache = f"run.cache_dir={work / 'cache'}"
    refined = args.refinement_run
    if refined is None:
        print(f"refining soln3 (load {load()}) ...", flush=True)
        cli(work, "+study=mars_refinement", "study.vehicles=[soln3]",
            "study.node_doubling_check=false", *QUICK, cache, "hydra.run.dir=refined")
        refined = work / "refined"
    common = ["+study=mars_monte_carlo", f"study.refinement_run={refined.resolve()}",
              "study.vehicle=soln3", "guidance=tracking", *QUICK, cache]
    local1, local2, dask, naive = ("local, 1 worker", "local, 2 workers",
                                   "dask LocalCluster, 2 workers", "dask, one case a task")
    ways = {local1: ["run.workers=1"], local2: ["run.workers=2"],
            dask: ["executor=dask", "run.workers=2"],
            naive: ["executor=dask", "run.workers=2", "executor.task_s=0"]}
    print(f"{args.cases} cases of soln3 under tracking, Mars dispersion set; "
          f"{os.cpu_count()} CPUs", flush=True)
    flown: dict[str, Flown] = {}
    for number, (name, overrides) in enumerate(ways.items()):
        flown[name] = Flown(work, common, overrides, args.cases, f"run{number}")
        print(f"  {name:29s} {flown[name].text}", flush=True)
    tables = [pd.read_parquet(work / f"run{n}" / "cases.parquet") for n in range(len(ways))]
    for table in tables[1:]:
        pd.testing.assert_frame_equal(table, tables[0], check_exact=True)
    print(f"  the {len(tables)} cases tables are identical")
    print(f"{args.small} cases again on each 2-worker way (the CPU per case):", flush=True)
    cpu_per_case: dict[str, float] = {}
    for number, name in enumerate((local2, dask, naive)):
        small = Flown(work, common, ways[name], args.small, f"small{number}")
        print(f"  {name:29s} {small.text}", flush=True)
        cpu_per_case[name] = (flown[name].cpu_s - small.cpu_s) / (args.cases - args.small)
    speed_up = flown[local1].phase_s / flown[local2].phase_s
    overhead = (flown[dask].phase_s - flown[local2].phase_s) / args.cases
    naive_overhead = (flown[naive].phase_s - flown[local2].phase_s) / args.cases
    per_1000 = flown[local2].phase_s * 1000 / args.cases
    scaled = "" if args.cases == 1000 else f" ({args.cases} flown, scaled)"
    print(f"1000 cases with 2 workers: {per_1000:.1f} s{scaled} (target <= "
          f"{CASE_PHASE_TARGET_S:g} s) [load {load()}]")
    print(f"2 workers / 1: {speed_up:.2f}x (target >= {SPEED_UP_TARGET:g}) [load {load()}]")
    print(f"dask overhead per case vs local, wall: {1e3 * overhead:.2f} ms (target <= "
          f"{1e3 * DASK_OVERHEAD_TARGET_S:g} ms); one case a task: {1e3 * naive_overhead:.2f} ms "
          f"[load {load()}]")
    cpu_overhead = cpu_per_case[dask] - cpu_per_case[local2]
    print(f"CPU per case: local {1e3 * cpu_per_case[local2]:.1f} ms, dask "
          f"{1e3 * cpu_per_case[dask]:.1f} ms, one case a task {1e3 * cpu_per_case[naive]:.1f} "
          f"ms; dask's extra CPU per case: {1e3 * cpu_overhead:.2f} ms (one case a task: "
          f"{1e3 * (cpu_per_case[naive] - cpu_per_case[local2]):.2f} ms)")
    missed = (per_1000 > CASE_PHASE_TARGET_S or speed_up < SPEED_UP_TARGET
              or cpu_overhead > DASK_OVERHEAD_TARGET_S)
    return 1 if args.strict and missed else 0


if __name__ == "__main__":
    sys.exit(main())
