"""Benchmark of the trajectory optimizers (issue 12, speed).

Prints, on this machine, with one BLAS thread:
- Betts' shuttle with IPOPT on 100 nodes (8 RK4 substeps, linear controls), both settings:
  iterations, wall time (target <= 3 s), crossrange against Betts;
- one Mars refinement (Table 2's soln 1, 100 nodes) with IPOPT: model build and solve (target
  <= 5 s), V_s+;
- IPOPT against SLSQP (the paper's SQP family, a dense quasi-Newton method) on the same coarse
  grids, the naive baseline run in the same process: iterations, wall time, optimum, and the
  ratio of wall times.

    python benchmarks/bench_trajectory.py [--cache DIR]
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time

import numpy as np
import threadpoolctl

from aga_studio.api import compose, design_evaluator
from aga_studio.builtin.refinement import polar_altitudes, vehicle_models
from aga_studio.builtin.studies.mars_refinement import read_vehicles_csv
from aga_studio.trajectory.aga import AgaScenario, aga_problem, glide_guess
from aga_studio.trajectory.multiple_shooting import MultipleShooting
from aga_studio.trajectory.shuttle import shuttle_problem, straight_line_guess

BETTS = {None: (34.1412, 2008.6), 70.0: (30.6255, 2198.7)}


def shuttle(nodes: int, limit, solver: str):
    transcription = MultipleShooting(shuttle_problem(heating_limit_btu_ft2_s=limit), nodes=nodes,
                                     substeps=8, control_interpolation="linear")
    solution = transcription.solve(straight_line_guess(), solver=solver, max_iterations=3000)
    return solution, math.degrees(solution.states[-1, 2])


def mars_problem(cache: str):
    run = compose("mars_refinement", [f"run.cache_dir={cache}", "run.progress=false",
                                      "+study.table_altitude_step_m=5000"])
    planet = run.spec.planet
    scenario = AgaScenario(planet.mu_m3_s2, planet.radius_m,
                           planet.atmosphere_interface_altitude_m, 10000.0, 23312.4,
                           math.radians(102.0))
    evaluator = design_evaluator(run, altitudes_m=(10000.0, 105000.0))
    vehicle = read_vehicles_csv("builtin:mars_refinement_vehicles.csv")[0]
    start = time.perf_counter()
    models, _ = vehicle_models(evaluator, vehicle.design, scenario,
                               polar_altitudes(10000.0, 105000.0, 5000.0), 15000.0)
    problem, _ = aga_problem(scenario, models, vehicle.q_max_w_cm2, 15000.0)
    _, history = evaluator.evaluate(vehicle.design, with_history=True)
    guess = glide_guess(scenario, models.vehicle, vehicle.design["altitude_m"], history.time_s,
                        np.radians(history.arc_angle_deg), history.speed_m_s, history.cl)
    return problem, guess, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", default=None, help="gas-table cache directory")
    args = parser.parse_args()
    cache = args.cache or tempfile.mkdtemp(prefix="aga-bench-cache-")
    threadpoolctl.threadpool_limits(1)

    print("Betts' shuttle, IPOPT, 100 nodes x 8 RK4 substeps, linear controls (target <= 3 s)")
    for limit, (crossrange, final_time) in BETTS.items():
        solution, value = shuttle(100, limit, "ipopt")
        label = "no limit" if limit is None else f"q <= {limit:g}"
        print(f"  {label:9s} {solution.iterations:4d} iterations {solution.wall_time_s:6.2f} s  "
              f"crossrange {value:.4f} deg (Betts {crossrange}), tf {solution.final_time_s:.1f} s "
              f"(Betts {final_time})")

    problem, guess, build = mars_problem(cache)
    transcription = MultipleShooting(problem, nodes=100, substeps=4,
                                     control_interpolation="linear", control_smoothing=1e-6)
    solution = transcription.solve(guess)
    print("Mars refinement, Table 2 soln 1, IPOPT, 100 nodes (target <= 5 s)")
    print(f"  models {build:.2f} s, solve {solution.wall_time_s:.2f} s, {solution.iterations} "
          f"iterations, V_s+ {-solution.objective:.1f} m/s")

    print("IPOPT against SLSQP (the naive baseline: dense SQP, quasi-Newton) on the same grid")
    for label, run in (
            ("shuttle, 20 nodes", lambda solver: shuttle(20, None, solver)),
            ("Mars soln 1, 16 nodes", lambda solver: _mars(problem, guess, solver))):
        results = {solver: run(solver) for solver in ("ipopt", "slsqp")}
        for solver, (sol, value) in results.items():
            print(f"  {label:22s} {solver:5s} converged={sol.converged!s:5s} "
                  f"{sol.iterations:4d} iterations {sol.wall_time_s:7.2f} s  optimum {value:.6f}")
        ratio = results["slsqp"][0].wall_time_s / results["ipopt"][0].wall_time_s
        print(f"  {label:22s} SLSQP / IPOPT wall time: {ratio:.1f}x, optimum difference "
              f"{abs(results['slsqp'][1] - results['ipopt'][1]):.2e}")


def _mars(problem, guess, solver):
    transcription = MultipleShooting(problem, nodes=16, substeps=4,
                                     control_interpolation="linear", control_smoothing=1e-6)
    solution = transcription.solve(guess, solver=solver, max_iterations=3000)
    return solution, -solution.objective


if __name__ == "__main__":
    main()
