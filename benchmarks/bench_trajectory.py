"""Benchmark of the trajectory optimizers (issue 12, speed).

Prints, on this machine, with one BLAS thread:
- Betts' shuttle with IPOPT on 100 nodes (8 RK4 substeps, linear controls), both settings,
  directly and with the study's grid continuation (25 -> 50 -> 100 nodes): iterations, median
  wall and CPU times (target <= 3 s), crossrange against Betts; the study's CLI run end to end;
  the load average (the machine may be shared: CPU times say more than wall times then);
- one Mars refinement (Table 2's soln 1, 100 nodes) with IPOPT: model build and solve (target
  <= 5 s), V_s+;
- IPOPT against SLSQP (the paper's SQP family, a dense quasi-Newton method) on the same coarse
  grids, the naive baseline run in the same process: iterations, wall time, optimum, and the
  ratio of wall times;
- the refinement's cost per IPOPT iteration against a hand-written CasADi transcription of the
  same problem (benchmarks/handwritten_aga_ocp.py: one flat SX graph, same models, grid,
  constraints and start; issue 28 target <= 2x), solved alternately, with both optima;
- warm starts (issue 28 target <= 1/3 of the iterations): Table 2 soln 1 from soln 2's
  solution, soln 1 with its width 1 % larger and with its heating limit 2 % and 5 % lower
  from soln 1's, against their glide starts, with the warm-start options before and now.

    python benchmarks/bench_trajectory.py [--cache DIR] [--repeats 3]
        [--refinement-only | --warm-starts-only]
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from unittest import mock

import handwritten_aga_ocp
import numpy as np
import threadpoolctl
from machine import print_machine

from aga_studio.api import compose, design_evaluator
from aga_studio.builtin.refinement import polar_altitudes, vehicle_models
from aga_studio.builtin.studies.refinement import read_vehicles_csv
from aga_studio.builtin.trajectory import MultipleShootingOptimizer, MultipleShootingParams
from aga_studio.trajectory import multiple_shooting
from aga_studio.trajectory.aga import AgaScenario, aga_problem, glide_guess
from aga_studio.trajectory.multiple_shooting import MultipleShooting
from aga_studio.trajectory.shuttle import shuttle_problem, straight_line_guess

BETTS = {None: (34.1412, 2008.6), 70.0: (30.6255, 2198.7)}


def shuttle(nodes: int, limit, solver: str, initial_nodes: int = 0,
            control_smoothing: float = 1e-6):
    """The shuttle through the multiple_shooting plugin as the study configures it (8 RK4
    substeps, linear controls, its control smoothing; grid continuation from initial_nodes when
    > 0); the wall time is the solvers' own."""
    optimizer = MultipleShootingOptimizer(MultipleShootingParams(
        nodes=nodes, substeps=8, control_interpolation="linear", solver=solver,
        max_iterations=3000, initial_nodes=initial_nodes, control_smoothing=control_smoothing))
    solution = optimizer.solve(shuttle_problem(heating_limit_btu_ft2_s=limit),
                               straight_line_guess())
    return solution, math.degrees(solution.states[-1, 2])


def shuttle_timed(limit, initial_nodes: int, repeats: int):
    """Medians over repeats of the solver's own wall time, the wall time of the whole solve
    (transcriptions and IPOPT's set-up included) and its CPU time, with the last solution."""
    walls, totals, cpus = [], [], []
    for _ in range(repeats):
        start, cpu = time.perf_counter(), time.process_time()
        solution, value = shuttle(100, limit, "ipopt", initial_nodes)
        totals.append(time.perf_counter() - start)
        cpus.append(time.process_time() - cpu)
        walls.append(solution.wall_time_s)
    return solution, value, (float(np.median(x)) for x in (walls, totals, cpus))


def study_run_s() -> float:
    """`aga-studio run +study=shuttle_reentry` end to end: both cases, the verification, the
    tables and the figure, the interpreter's start included."""
    with tempfile.TemporaryDirectory() as run_dir:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "aga_studio", "run", "+study=shuttle_reentry",
                        "run.progress=false", f"hydra.run.dir={run_dir}/run"], check=True,
                       capture_output=True)
        return time.perf_counter() - start


def mars_problem(cache: str, index: int = 0, widen: float = 1.0, limit_scale: float = 1.0):
    """Table 2's vehicle `index` (its width times `widen`) as the study poses it (min altitude
    15 km, polar every 5 km, its Pareto heating limit times `limit_scale`): (problem, glide
    guess, seconds to build the models and the problem, scenario, models, q limit)."""
    run = compose("mars_refinement", [f"run.cache_dir={cache}", "run.progress=false",
                                      "+study.table_altitude_step_m=5000"])
    planet = run.spec.planet
    scenario = AgaScenario(planet.mu_m3_s2, planet.radius_m,
                           planet.atmosphere_interface_altitude_m, 10000.0, 23312.4,
                           math.radians(102.0))
    evaluator = design_evaluator(run, altitudes_m=(10000.0, 100000.0))
    vehicle = read_vehicles_csv("builtin:mars_refinement_vehicles.csv")[index]
    design = {**vehicle.design, "width_m": vehicle.design["width_m"] * widen}
    start = time.perf_counter()
    models, _ = vehicle_models(evaluator, design, scenario,
                               polar_altitudes(10000.0, 100000.0, 5000.0), 15000.0)
    limit = vehicle.q_max_w_m2 * limit_scale
    problem, _ = aga_problem(scenario, models, limit, 15000.0)
    _, history = evaluator.evaluate(design, with_history=True)
    guess = glide_guess(scenario, models.vehicle, design["altitude_m"], history.time_s,
                        np.radians(history.arc_angle_deg), history.speed_m_s, history.cl)
    return problem, guess, time.perf_counter() - start, scenario, models, limit


def refinement_grid(problem) -> MultipleShooting:
    """The study's default grid (configs/trajectory/multiple_shooting.yaml)."""
    return MultipleShooting(problem, nodes=100, substeps=4, control_interpolation="linear",
                            control_smoothing=1e-6)


def against_handwritten(cache: str, repeats: int) -> None:
    problem, guess, _, scenario, models, q_max = mars_problem(cache)
    transcription = refinement_grid(problem)
    z0 = transcription.pack(guess)
    print("Mars refinement, soln 1, 100 nodes x 4 RK4 substeps, linear controls: aga-studio's "
          "transcription against a hand-written one (same start, IPOPT, exact Hessian), "
          f"alternately, {repeats} each (target <= 2x per iteration)")
    print(f"  load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    ours, theirs = [], []
    for _ in range(repeats):
        hand = handwritten_aga_ocp.solve(scenario, models, q_max, 15000.0, z0)
        solution = transcription.solve(z0)
        theirs.append(hand.solve_s / hand.iterations)
        ours.append(solution.wall_time_s / solution.iterations)
        print(f"  aga-studio   {solution.iterations:3d} iterations, {solution.wall_time_s:6.2f} s, "
              f"{ours[-1] * 1e3:6.1f} ms/iteration, V_s+ {-solution.objective:.6f} m/s")
        print(f"  hand-written {hand.iterations:3d} iterations, {hand.solve_s:6.2f} s, "
              f"{theirs[-1] * 1e3:6.1f} ms/iteration, V_s+ {-hand.objective:.6f} m/s "
              f"(its graph and nlpsol {hand.setup_s:.1f} s)")
        dz = np.max(np.abs(transcription.decision_vector(solution) - hand.z))
        print(f"  optimum: relative difference {abs(hand.objective / solution.objective - 1):.1e}"
              f", max |z - z_hand| {dz:.1e} (scaled)")
    print(f"  per iteration, aga-studio / hand-written: median "
          f"{float(np.median(np.array(ours) / np.array(theirs))):.2f}x")
    print(f"  load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def warm_starts(cache: str) -> None:
    print("Warm starts, Mars refinement on the study's grid (target <= 1/3 of the glide start's "
          "iterations): a neighbour's states and IPOPT multipliers (MultipleShooting.solve). "
          "Neighbours as a front, a sweep and a dispersed case give them (a design 1 % away, "
          "a heating limit 2 % and 5 % lower), and soln 2 for soln 1, which are not "
          "neighbours (limits 1309 and 1987 W/cm^2, a third of the front apart). 'before': "
          "IPOPT_WARM_START alone (every slack 1e-9 from its bound); 'now': with "
          "IPOPT_WARM_START_INFEASIBLE where the start violates the new limit")
    print(f"  load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    solved = {}
    for label, index, widen, limit_scale, neighbour in (
            ("soln 2", 1, 1.0, 1.0, None),
            ("soln 1", 0, 1.0, 1.0, "soln 2"),
            ("soln 1, width +1 %", 0, 1.01, 1.0, "soln 1"),
            ("soln 1, limit -2 %", 0, 1.0, 0.98, "soln 1"),
            ("soln 1, limit -5 %", 0, 1.0, 0.95, "soln 1")):
        problem, guess, _, _, _, _ = mars_problem(cache, index, widen, limit_scale)
        transcription = refinement_grid(problem)
        cold = transcription.solve(guess)
        solved[label] = cold
        if neighbour is None:
            continue
        with mock.patch.dict(multiple_shooting.IPOPT_WARM_START_INFEASIBLE, clear=True):
            before = transcription.solve(solved[neighbour])
        warm = transcription.solve(solved[neighbour])
        excess = transcription.measure(transcription.decision_vector(solved[neighbour]))[1]
        print(f"  {label:19s} from its glide {cold.iterations:3d} iterations; from {neighbour}'s "
              f"solution (its scaled excess {excess:.1e}) before {before.iterations:3d} "
              f"(ratio {before.iterations / cold.iterations:.2f}), now {warm.iterations:3d} "
              f"(ratio {warm.iterations / cold.iterations:.2f}); V_s+ {-cold.objective:.4f} / "
              f"{-before.objective:.4f} / {-warm.objective:.4f} m/s (relative difference to the "
              f"glide start's: {abs(before.objective / cold.objective - 1):.1e}, "
              f"{abs(warm.objective / cold.objective - 1):.1e})")
    print(f"  load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def main() -> None:
    print_machine()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", default=None, help="gas-table cache directory")
    parser.add_argument("--repeats", type=int, default=3, help="shuttle solves per variant")
    parser.add_argument("--refinement-only", action="store_true",
                        help="only the refinement's cost per iteration and its warm starts")
    parser.add_argument("--warm-starts-only", action="store_true",
                        help="only the refinement's warm starts")
    args = parser.parse_args()
    cache = args.cache or tempfile.mkdtemp(prefix="aga-bench-cache-")
    threadpoolctl.threadpool_limits(1)
    if args.warm_starts_only:
        warm_starts(cache)
        return
    if args.refinement_only:
        against_handwritten(cache, 1)
        warm_starts(cache)
        return

    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())} "
          f"({os.cpu_count()} cores)")
    print(f"Betts' shuttle, IPOPT, 100 nodes x 8 RK4 substeps, linear controls (target <= 3 s), "
          f"medians of {args.repeats}: from the straight line at once (the naive baseline), and "
          "with grid continuation 25 -> 50 -> 100 nodes (the study's default); solver: IPOPT's "
          "own wall time, total: with the transcriptions and IPOPT's set-up, cpu: its CPU time")
    for limit, (crossrange, final_time) in BETTS.items():
        label = "no limit" if limit is None else f"q <= {limit:g}"
        times = {}
        for start, initial in (("direct", 0), ("25->100", 25)):
            solution, value, (wall, total, cpu) = shuttle_timed(limit, initial, args.repeats)
            times[start] = wall
            print(f"  {label:9s} {start:8s} {solution.iterations:4d} iterations, solver "
                  f"{wall:5.2f} s, total {total:5.2f} s, cpu {cpu:5.2f} s; crossrange "
                  f"{value:.4f} deg (Betts {crossrange}), tf {solution.final_time_s:.1f} s "
                  f"(Betts {final_time})")
        print(f"  {label:9s} continuation / direct: {times['25->100'] / times['direct']:.2f}")
    print(f"the study, CLI end to end (both cases, verification, tables, figure): "
          f"{study_run_s():.1f} s")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")

    problem, guess, build, _, _, _ = mars_problem(cache)
    solution = refinement_grid(problem).solve(guess)
    print("Mars refinement, Table 2 soln 1, IPOPT, 100 nodes (target <= 5 s)")
    print(f"  models {build:.2f} s, solve {solution.wall_time_s:.2f} s, {solution.iterations} "
          f"iterations, V_s+ {-solution.objective:.1f} m/s")

    print("IPOPT against SLSQP (the naive baseline: dense SQP, quasi-Newton) on the same grid")
    for label, run in (
            # without smoothing, as measured for the README: on 20 nodes the smoothing sends
            # IPOPT to another local optimum (25.07 deg), SLSQP not
            ("shuttle, 20 nodes", lambda solver: shuttle(20, None, solver,
                                                         control_smoothing=0.0)),
            ("Mars soln 1, 16 nodes", lambda solver: _mars(problem, guess, solver))):
        results = {solver: run(solver) for solver in ("ipopt", "slsqp")}
        for solver, (sol, value) in results.items():
            print(f"  {label:22s} {solver:5s} converged={sol.converged!s:5s} "
                  f"{sol.iterations:4d} iterations {sol.wall_time_s:7.2f} s  optimum {value:.6f}")
        ratio = results["slsqp"][0].wall_time_s / results["ipopt"][0].wall_time_s
        print(f"  {label:22s} SLSQP / IPOPT wall time: {ratio:.1f}x, optimum difference "
              f"{abs(results['slsqp'][1] - results['ipopt'][1]):.2e}")
    against_handwritten(cache, 2)
    warm_starts(cache)


def _mars(problem, guess, solver):
    transcription = MultipleShooting(problem, nodes=16, substeps=4,
                                     control_interpolation="linear", control_smoothing=1e-6)
    solution = transcription.solve(guess, solver=solver, max_iterations=3000)
    return solution, -solution.objective


if __name__ == "__main__":
    main()
