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
average is printed beside every figure (1-minute, before and after each run).

    python benchmarks/bench_monte_carlo.py [--cases N] [--refinement-run DIR] [--strict]

--strict exits with status 1 if a target is missed.
"""

from __future__ import annotations

import argparse
import os
import re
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


def cli(work: Path, *args: str) -> str:
    env = {k: v for k, v in os.environ.items() if not k.startswith("HYDRA_")}
    result = subprocess.run([sys.executable, "-m", "aga_studio", "run", *args], cwd=work,
                            env=env, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"aga-studio run {' '.join(args)} failed:\n{result.stderr}")
    return result.stdout + result.stderr  # the log is on stdout


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=1000)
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
              "study.vehicle=soln3", f"study.cases={args.cases}", "guidance=tracking", *QUICK,
              cache]
    ways = {"local, 1 worker": ["run.workers=1"], "local, 2 workers": ["run.workers=2"],
            "dask LocalCluster, 2 workers": ["executor=dask", "run.workers=2"],
            "dask, one case a task": ["executor=dask", "run.workers=2", "executor.task_s=0"]}
    phase: dict[str, float] = {}
    print(f"{args.cases} cases of soln3 under tracking, Mars dispersion set; "
          f"{os.cpu_count()} CPUs")
    for number, (name, overrides) in enumerate(ways.items()):
        before = load()
        started = time.perf_counter()
        log = cli(work, *common, *overrides, f"hydra.run.dir=run{number}")
        total = time.perf_counter() - started
        match = re.search(r"flew (\d+) cases in ([0-9.]+) s .*pool's start: ([0-9.]+) s", log)
        assert match, log
        phase[name] = float(match.group(2))
        per_case_ms = 1e3 * phase[name] / args.cases
        print(f"  {name:29s} cases {phase[name]:7.2f} s ({per_case_ms:.1f} ms/case), pool start "
              f"{float(match.group(3)):5.2f} s, whole run {total:6.1f} s  "
              f"[load {before} -> {load()}]")
    tables = [pd.read_parquet(work / f"run{n}" / "cases.parquet") for n in range(len(ways))]
    for table in tables[1:]:
        pd.testing.assert_frame_equal(table, tables[0], check_exact=True)
    print(f"  the {len(tables)} cases tables are identical")
    local1, local2 = phase["local, 1 worker"], phase["local, 2 workers"]
    speed_up = local1 / local2
    overhead = (phase["dask LocalCluster, 2 workers"] - local2) / args.cases
    naive = (phase["dask, one case a task"] - local2) / args.cases
    per_1000 = local2 * 1000 / args.cases
    flown = "" if args.cases == 1000 else f" ({args.cases} flown, scaled)"
    print(f"1000 cases with 2 workers: {per_1000:.1f} s{flown} (target <= "
          f"{CASE_PHASE_TARGET_S:g} s) [load {load()}]")
    print(f"2 workers / 1: {speed_up:.2f}x (target >= {SPEED_UP_TARGET:g}) [load {load()}]")
    print(f"dask overhead per case vs local: {1e3 * overhead:.2f} ms (target <= "
          f"{1e3 * DASK_OVERHEAD_TARGET_S:g} ms); one case a task: {1e3 * naive:.2f} ms "
          f"[load {load()}]")
    missed = (per_1000 > CASE_PHASE_TARGET_S or speed_up < SPEED_UP_TARGET
              or overhead > DASK_OVERHEAD_TARGET_S)
    return 1 if args.strict and missed else 0


if __name__ == "__main__":
    sys.exit(main())
