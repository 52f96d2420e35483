"""Benchmark of the gas tables.

Prints, for one flight condition (T = 200 K, rho = 5e-4 kg/m^3, V = 11.2 km/s, Mars mixture):
- the time to build all tables (target <= 0.5 s), for the CEA equilibrium and perfect-gas models;
- table lookups per second (target >= 1e7 panel-angles/s) and the speed-up over a naive Python
  loop doing the same interpolation, in the same process;
- the time of a second build of the same condition from the cache (target <= 5 ms), from memory
  and from disk.

    python benchmarks/bench_gas_tables.py [--strict] [--cache-dir DIR]

--strict exits with status 1 if a target is missed.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time

import numpy as np
from machine import print_machine

from aga_studio.physics.gas import CEAEquilibriumGas, PerfectGas, TableCondition, build_tables
from aga_studio.physics.gas import tables as tb

CONDITION = TableCondition(velocity=11200.0, density=5.0e-4, temperature=200.0)
BUILD_TARGET_S = 0.5
LOOKUP_TARGET_PER_S = 1.0e7
CACHED_TARGET_S = 5.0e-3


def best_of(fn, repeats):
    """Shortest wall time of several runs (least disturbed by the machine)."""
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def naive_cp_windward(tables, theta_list):
    """The same lookup as FlowTables.cp_windward, one angle at a time in plain Python."""
    table = tables.windward[1].tolist()
    n = len(table)
    scale = 2.0 * (n - 1) / math.pi
    theta_max, cp_max = tables.theta_max, tables.cp_max
    out = []
    for t in theta_list:
        if t > theta_max:
            out.append(cp_max * math.sin(t) ** 2)
            continue
        x = scale * math.asin(math.sqrt(min(max(t / theta_max, 0.0), 1.0)))
        i = min(int(x), n - 2)
        f = x - i
        out.append(table[i] + f * (table[i + 1] - table[i]))
    return out


def main(argv=None) -> int:
    print_machine()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strict", action="store_true", help="exit 1 if a target is missed")
    parser.add_argument("--cache-dir", default=None, help="disk cache (default: a temp dir)")
    args = parser.parse_args(argv)
    missed = []

    def report(label, value, target, unit, better="lower"):
        ok = value <= target if better == "lower" else value >= target
        if not ok:
            missed.append(label)
        sign = "<=" if better == "lower" else ">="
        print(
            f"  {label:<46s} {value:12.4g} {unit:<12s} target {sign} {target:g}  "
            f"{'ok' if ok else 'MISSED'}"
        )

    v, rho, t = CONDITION.velocity, CONDITION.density, CONDITION.temperature
    print(f"flight condition: V = {v} m/s, rho = {rho} kg/m^3, T = {t} K")

    print("build all tables (fresh model, nothing cached):")
    built = {}
    for make in (CEAEquilibriumGas, lambda: PerfectGas(gamma=1.29)):
        model = make()
        model.freestream(v, rho, t)  # not a table: CEA library warm-up on first use
        start = time.perf_counter()
        built[model.name] = build_tables(model, v, rho, t)
        report(f"{model.name} build", time.perf_counter() - start, BUILD_TARGET_S, "s")

    tables = built["cea_equilibrium"]
    rng = np.random.default_rng(1)
    n = 1_000_000
    theta = rng.uniform(-0.3, 1.4, n)  # windward, leeward and detached panels
    print(f"lookups ({n:.0e} panel-angles per call, best of 5):")
    for label, fn in (
        ("cp_windward", tables.cp_windward),
        ("cp_surface (windward + leeward)", tables.cp_surface),
        ("cp_leeward", lambda a: tables.cp_leeward(np.abs(a))),
        ("edge_state (beta, C_p, 5 edge fields)", tables.edge_state),
        ("edge_state_leeward", lambda a: tables.edge_state_leeward(np.abs(a))),
    ):
        fn(theta)
        dt = best_of(lambda fn=fn: fn(theta), 5)
        report(f"{label} rate", n / dt, LOOKUP_TARGET_PER_S, "angles/s", better="higher")

    n_naive = 100_000
    theta_list = theta[:n_naive].tolist()
    dt_naive = best_of(lambda: naive_cp_windward(tables, theta_list), 3)
    dt_vec = best_of(lambda: tables.cp_windward(theta[:n_naive]), 5)
    check = np.array(naive_cp_windward(tables, theta_list[:1000]))
    assert np.allclose(check, tables.cp_windward(theta[:1000]), rtol=1e-12, atol=1e-15)
    print(
        f"  naive Python loop cp_windward: {n_naive / dt_naive:.4g} angles/s; "
        f"vectorized is {dt_naive / dt_vec:.0f}x faster"
    )

    print("second build of the same condition (cache):")
    with tempfile.TemporaryDirectory() as tmp:
        cache_dir = args.cache_dir or tmp
        model = CEAEquilibriumGas()
        tb.clear_memory_cache()
        start = time.perf_counter()
        tb.load_or_build(model, CONDITION, cache_dir)
        print(f"  first load_or_build (builds, writes): {time.perf_counter() - start:.4g} s")
        dt_mem = best_of(lambda: tb.load_or_build(model, CONDITION, cache_dir), 5)
        report("from memory", dt_mem, CACHED_TARGET_S, "s")

        fresh = CEAEquilibriumGas()  # as in a new process: no solves cached in the model

        def from_disk():
            tb.clear_memory_cache()
            tb.load_or_build(fresh, CONDITION, cache_dir)

        report("from disk (memory cache cleared)", best_of(from_disk, 5), CACHED_TARGET_S, "s")
        tb.clear_memory_cache()

    if missed:
        print("missed targets: " + ", ".join(missed))
        return 1 if args.strict else 0
    print("all targets met")
    return 0


if __name__ == "__main__":
    sys.exit(main())
