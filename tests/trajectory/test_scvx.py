"""Successive convexification against IPOPT on the same multiple-shooting grid.

The reference for every figure is IPOPT's optimum of the very same NLP (same nodes, RK4 substeps,
linear controls, constraints), an independent solver of the same transcription: SCvx must reach
the same point. Betts' published optima (34.1412 deg / 30.6255 deg) are checked for IPOPT on 100
nodes elsewhere; on the test's 40 nodes both solvers differ from them by the discretization.

SCvx starts from IPOPT's optimum on half the nodes interpolated onto the grid (a mesh-refinement
warm start): a different point from the reference optimum (its defects on the fine grid are
O(1e-3)), so the test can fail. Cold starts from the straight-line guess are measured in
benchmarks/bench_scvx.py, not here (too slow for a test).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from aga_studio.trajectory.multiple_shooting import MultipleShooting
from aga_studio.trajectory.scvx import ScvxSettings, SuccessiveConvexification
from aga_studio.trajectory.shuttle import BTU_FT2_S, shuttle_problem, straight_line_guess
from aga_studio.trajectory.verify import verify

NODES = 40
SUBSTEPS = 8


@pytest.fixture(scope="module", params=[None, 70.0], ids=["no_limit", "q_le_70"])
def shuttle_case(request):
    problem = shuttle_problem(heating_limit_btu_ft2_s=request.param)
    guess = straight_line_guess()
    reference = MultipleShooting(problem, nodes=NODES, substeps=SUBSTEPS,
                                 control_interpolation="linear").solve(guess)
    coarse = MultipleShooting(problem, nodes=NODES // 2, substeps=SUBSTEPS,
                              control_interpolation="linear").solve(guess)
    assert reference.converged and coarse.converged
    scvx = SuccessiveConvexification(problem, nodes=NODES, substeps=SUBSTEPS,
                                     control_interpolation="linear")
    result = scvx.solve(coarse)
    return request.param, problem, reference, coarse, scvx, result


def test_shuttle_reaches_ipopt_optimum(shuttle_case):
    limit, problem, reference, coarse, scvx, result = shuttle_case
    solution = result.solution
    assert solution.converged, solution.message
    # acceptance of issue 16: theta_f within 0.01 deg and tf within 1 s of IPOPT, same grid
    theta = math.degrees(solution.states[-1, 2])
    theta_ipopt = math.degrees(reference.states[-1, 2])
    assert abs(theta - theta_ipopt) < 0.01, (theta, theta_ipopt)
    assert abs(solution.final_time_s - reference.final_time_s) < 1.0
    # the start was a different point: its fine-grid defects were far from converged
    start_defect = scvx.transcription._measure(scvx.initial_vector(coarse))[0]
    assert start_defect > 1e-5
    # scaled dynamics error <= 1e-6 and virtual controls <= 1e-7 at convergence
    assert solution.max_defect <= 1e-6
    assert result.history.virtual_norm[-1] <= 1e-7
    # the independent check: each segment re-integrated by DOP853 reaches the next node as
    # closely as it does for IPOPT's optimum (what remains is the RK4 truncation error of the
    # grid, ~1e-5 on 40 nodes x 8 substeps, the same for both solvers)
    check = verify(problem, solution)
    check_ipopt = verify(problem, reference)
    assert check.max_segment_error <= 1.01 * check_ipopt.max_segment_error + 1e-9
    assert check.max_segment_error < 1e-4
    if limit is not None:
        heating = np.asarray(problem.path.map(solution.time_s.size)(
            solution.states.T, solution.controls.T)).ravel() / BTU_FT2_S
        # the limit is active on the optimum: its peak within 0.1 BTU/ft^2/s of it
        assert abs(heating.max() - limit) < 0.1, heating.max()


def test_history_is_complete(shuttle_case):
    *_, result = shuttle_case
    history = result.history
    n = result.solution.iterations
    columns = history.as_columns()
    assert {"time_linearize_s", "time_canonicalize_s", "time_solve_s", "trust_weight",
            "virtual_norm", "defect", "cost"} <= set(columns)
    assert all(np.asarray(values).shape == (n,) for values in columns.values())
    assert np.all(np.isfinite(history.cost)) and np.all(history.solve_s > 0)


def test_subproblem_is_dpp_and_built_once(shuttle_case):
    *_, coarse, scvx, result = shuttle_case
    assert scvx.is_dpp()
    problem_before = scvx.subproblem
    again = scvx.solve(coarse, virtual_weight=result.final_virtual_weight)
    assert scvx.subproblem is problem_before  # re-solved, never rebuilt
    assert again.solution.converged


def test_iteration_limit_is_a_result_not_a_crash():
    problem = shuttle_problem()
    scvx = SuccessiveConvexification(problem, nodes=10, substeps=4,
                                     control_interpolation="linear",
                                     settings=ScvxSettings(max_iterations=2))
    result = scvx.solve(straight_line_guess())
    assert not result.solution.converged
    assert result.solution.message == "iteration limit"
    assert result.solution.iterations == 2 and result.history.iteration.size == 2


def test_trust_region_collapse_is_reported():
    problem = shuttle_problem()
    settings = ScvxSettings(trust_weight=1e3, trust_weight_max=1e4, trust_increase=100.0,
                            max_iterations=50)
    scvx = SuccessiveConvexification(problem, nodes=10, substeps=4,
                                     control_interpolation="linear", settings=settings)
    result = scvx.solve(straight_line_guess())
    assert not result.solution.converged
    assert result.solution.message.startswith("trust region collapse")


@pytest.mark.parametrize("key, value", [("conic_solver", "gurobi"), ("curvature", "bfgs"),
                                        ("max_iterations", 0), ("trust_weight", -1.0)])
def test_bad_settings_name_the_key(key, value):
    with pytest.raises(ValueError, match=key):
        ScvxSettings(**{key: value})
