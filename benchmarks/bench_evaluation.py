"""Speed of the coupled design evaluation: one design with warm gas tables, and a batch
on 2 worker processes against one.

    python benchmarks/bench_evaluation.py [--designs 200] [--batch 1000]

Prints the median time of one evaluation over random feasible designs of the paper's design
space, the ratio against a naive evaluation of the same designs (a Python loop over the polar's
angles, one angle at a time, in the same process), and the batch rates.
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np

from aga_studio.api import compose, design_evaluator

BOUNDS = {"length_m": (15.0, 20.0), "width_m": (4.0, 10.0), "theta_deg": (4.0, 6.0),
          "delta_deg": (6.0, 20.0), "m": (0.1, 0.9), "n": (0.1, 0.9),
          "nose_radius_m": (0.10, 0.30), "altitude_m": (30000.0, 40000.0)}


def random_designs(rng, count):
    return [{k: float(rng.uniform(*b)) for k, b in BOUNDS.items()} for _ in range(count)]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--designs", type=int, default=200)
    parser.add_argument("--batch", type=int, default=1000)
    args = parser.parse_args()
    cache = tempfile.mkdtemp(prefix="aga-bench-")
    run = compose("mars_design", [f"run.cache_dir={cache}", "run.progress=false"])
    start = time.perf_counter()
    evaluator = design_evaluator(run, BOUNDS["altitude_m"])
    print(f"gas tables for {len(evaluator.grid.tables)} altitude nodes (cold cache): "
          f"{time.perf_counter() - start:.1f} s")
    rng = np.random.default_rng(0)
    feasible, times = [], []
    while len(feasible) < args.designs:
        design = random_designs(rng, 1)[0]
        t0 = time.perf_counter()
        row = evaluator.evaluate(design)[0]
        elapsed = time.perf_counter() - t0
        if row["feasible"]:
            feasible.append(design)
            times.append(elapsed)
    # warm: the first evaluation of each node also builds its resampled lookup; time again
    times = []
    for design in feasible:
        t0 = time.perf_counter()
        evaluator.evaluate(design)
        times.append(time.perf_counter() - t0)
    median = float(np.median(times))
    print(f"one design, warm tables: median {1e3 * median:.2f} ms over {len(feasible)} feasible "
          f"designs (target <= 10 ms)")

    naive_times = []
    for design in feasible[:20]:
        t0 = time.perf_counter()
        alphas = evaluator.alpha_rad
        for alpha in alphas:  # one angle at a time: what a straightforward driver would do
            evaluator.alpha_rad = np.array([alpha])
            shape = evaluator.problem.shape_model(design).build()
            evaluator.aerodynamics.polar(shape.mesh, evaluator.grid.nearest(design["altitude_m"]),
                                         evaluator.alpha_rad)
        evaluator.alpha_rad = alphas
        naive_times.append(time.perf_counter() - t0)
    naive = float(np.median(naive_times))
    print(f"naive (rebuild + one angle at a time): median {1e3 * naive:.1f} ms; "
          f"vectorized is {naive / median:.1f}x faster")

    batch = random_designs(np.random.default_rng(1), args.batch)
    rates = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        evaluator.evaluate_many(batch, workers=workers)
        rates[workers] = len(batch) / (time.perf_counter() - t0)
        print(f"batch of {len(batch)} designs on {workers} process(es): {rates[workers]:.0f} "
              "designs/s")
    print(f"2 workers / 1 process: {rates[2] / rates[1]:.2f}x (target >= 1.7x)")


if __name__ == "__main__":
    main()
