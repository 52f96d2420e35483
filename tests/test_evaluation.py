"""The coupled evaluation: accuracy of the altitude table grid, infeasible rows, workers, and the
mars_design study through the CLI."""

import copy
import dataclasses
import multiprocessing
import os

import numpy as np
import pandas as pd
import pytest
import threadpoolctl

from aga_studio import load_plugin
from aga_studio.api import compose, design_evaluator
from aga_studio.builtin.evaluation import AltitudeTableGrid
from aga_studio.builtin.executors import BatchQueue
from conftest import cli_in_process, run_study

SOLN1 = {"length_m": 20.0, "width_m": 4.1509, "theta_deg": 5.0, "delta_deg": 6.0, "m": 0.5,
         "n": 0.7, "nose_radius_m": 0.10, "altitude_m": 30000.0}


@pytest.fixture(scope="module")
def evaluator(tmp_path_factory):
    cache = tmp_path_factory.mktemp("cache")
    run = compose("mars_design", [f"run.cache_dir={cache}", "run.progress=false",
                                  "+design.altitude_m=30000",
                                  "study.table_altitude_step_m=1000"])
    return design_evaluator(run, (30000.0, 34000.0))


def test_grid_error_in_l_over_d_max_is_below_0_2_percent(evaluator):
    # tables on an altitude grid, interpolated, within 0.2 % in (L/D)max of tables built
    # at the design's own altitude; 1 km nodes here (the studies default to 250 m)
    gas = load_plugin("gas", "cea_equilibrium")
    for altitude in (30500.0, 31300.0, 33500.0):  # off the nodes, up to half a step away
        design = {**SOLN1, "altitude_m": altitude}
        on_grid = evaluator.evaluate(design)[0]
        exact = AltitudeTableGrid.build(gas, evaluator.atmosphere, evaluator.scenario, altitude,
                                        altitude, 1.0, None)
        original, evaluator.grid = evaluator.grid, exact
        try:
            reference = evaluator.evaluate(design)[0]
        finally:
            evaluator.grid = original
        assert on_grid["l_over_d_max"] == pytest.approx(reference["l_over_d_max"], rel=2e-3)
        assert on_grid["v_s_plus_m_s"] == pytest.approx(reference["v_s_plus_m_s"], rel=1e-3)


def test_soln1_like_design_is_close_to_table2(evaluator):
    row, history = evaluator.evaluate(SOLN1, with_history=True)
    assert row["feasible"]
    # Armellin et al., Table 2 solution 1 (theta, delta, m, n not printed; these are ours).
    # NOT INDEPENDENT for q_stag (mars_paper_fit was fitted to it) nor fully for V_s+ (V_p from
    # Table 2's V_s-): docs/derivations.md §2, §4. The closed-form glide of
    # tests/test_third_party_plugins.py is the independent check of the coupled evaluation.
    # V_s+ 29 808 m/s (1 %), bending 77.78 deg (3 deg), q_stag 1998.3 W/cm^2 (2 %)
    assert row["v_s_plus_m_s"] == pytest.approx(29808.0, rel=0.01)
    assert row["bending_deg"] == pytest.approx(77.78, abs=3.0)
    assert row["q_stag_w_cm2"] == pytest.approx(1998.3, rel=0.02)
    assert row["mass_kg"] == pytest.approx(80.0 * row["volume_m3"])
    # swept-cylinder leading edge and flat-plate centerline heat less than the stagnation point
    # (paper section II.D: the nose is the hottest of the three regions)
    assert 0 < row["q_centerline_w_cm2"] < row["q_leading_edge_max_w_cm2"] < row["q_stag_w_cm2"]
    assert row["wall_temp_centerline_k"] < row["wall_temp_leading_edge_k"] < row["wall_temp_k"]
    assert np.all(np.diff(history.speed_m_s) < 0)  # drag slows the glide monotonically
    assert history.cl[0] < 0  # lift toward the planet: the vehicle flies upside down


def test_infeasible_designs_are_rows_with_a_reason(evaluator):
    crossing = {**SOLN1, "theta_deg": 4.0, "delta_deg": 20.0, "m": 0.1, "n": 0.9}
    row = evaluator.evaluate(crossing)[0]
    assert not row["feasible"] and row["infeasible_reason"] and row["violation"] > 0
    assert np.isnan(row["v_s_plus_m_s"])
    # 30x the vehicle density: the lift that radial equilibrium needs exceeds the polar's C_L
    heavy = copy.copy(evaluator)
    heavy.scenario = dataclasses.replace(evaluator.scenario, vehicle_density_kg_m3=2400.0)
    row = heavy.evaluate(SOLN1)[0]
    assert not row["feasible"] and row["infeasible_reason"] == "cl_required_exceeds_limit"
    assert row["violation"] > 0 and row["cl_required_max"] > 0.2


def test_omega_changes_the_evaluation_exactly_as_it_changes_a_direct_polar(evaluator):
    """The evaluation asks the aerodynamics plugin for the polar at the design's flight condition;
    it does not rescale friction itself, so the plugin's omega (mu ~ T^omega) is honoured. The
    reference is the plugin's own polar, asked directly with the same tables and condition."""
    from aga_studio.contracts import FlightCondition
    from aga_studio.physics.aerodynamics import max_lift_to_drag

    design = {**SOLN1, "altitude_m": 31300.0}  # off a node: the friction is rescaled
    results = {}
    for omega in (0.75, 0.6):
        changed = copy.copy(evaluator)
        changed.aerodynamics = load_plugin("aerodynamics", "hab", omega=omega)
        row = changed.evaluate(design)[0]
        shape = changed.shape(design)
        state = changed.atmosphere.state(np.array([design["altitude_m"]]))
        flight = FlightCondition(float(state.density_kg_m3[0]), float(state.temperature_k[0]),
                                 changed.scenario.entry_speed_m_s(design["altitude_m"]))
        direct = changed.aerodynamics.polar(shape.mesh, changed.grid.nearest(31300.0),
                                            changed.alpha_rad, shape.reference_area_m2, flight)
        best = max_lift_to_drag(changed.alpha_rad, direct.cl / direct.cd)
        assert row["l_over_d_max"] == best.l_over_d  # bit for bit: one computation, not two
        results[omega] = row
    # and omega does act: it changes the Chapman-Rubesin factor and the viscosity scaling
    assert results[0.6]["l_over_d_max"] != pytest.approx(results[0.75]["l_over_d_max"],
                                                         rel=1e-4)


def test_workers_give_the_same_rows_whatever_the_callers_blas_threads(evaluator):
    """Bit for bit, whatever the worker count: matrix products on two BLAS threads sum in
    another order than on one (differences of ~1e-16 in some of these rows), so the evaluation
    pins BLAS to one thread in the caller's process as in the workers."""
    rng = np.random.default_rng(5)
    designs = [{"length_m": rng.uniform(15, 20), "width_m": rng.uniform(4, 10),
                "theta_deg": rng.uniform(4, 6), "delta_deg": rng.uniform(6, 20),
                "m": rng.uniform(0.1, 0.9), "n": rng.uniform(0.1, 0.9),
                "nose_radius_m": rng.uniform(0.1, 0.3), "altitude_m": rng.uniform(30000, 34000)}
               for _ in range(40)]
    runs = {}
    for threads in (1, 2):
        with threadpoolctl.threadpool_limits(limits=threads, user_api="blas"):
            runs[threads] = pd.DataFrame(evaluator.evaluate_many(designs, workers=1))
    parallel = pd.DataFrame(evaluator.evaluate_many(designs, workers=2))
    assert runs[1].feasible.sum() >= 20
    pd.testing.assert_frame_equal(runs[2], runs[1], check_exact=True)
    pd.testing.assert_frame_equal(parallel, runs[1], check_exact=True)


def test_one_pool_serves_every_batch_and_is_gone_after_close(evaluator):
    """The workers are started once, after the shared state is built here, reused for every
    batch, and ended (their processes gone) by close() -- or by leaving a `with` block."""
    designs = [{**SOLN1, "delta_deg": d} for d in (6.0, 7.0, 8.0, 9.0)]

    def workers() -> list[int]:  # this process's children but those of other evaluators
        return sorted(p.pid for p in multiprocessing.active_children() if p.pid not in others)

    others = {p.pid for p in multiprocessing.active_children()}
    with copy.copy(evaluator) as own:  # a copy has no pool until it needs one
        own.evaluate_many(designs, workers=2)
        first = workers()
        own.evaluate_many(designs[::-1], workers=2)
        assert len(first) == 2 and workers() == first
    assert workers() == []
    for pid in first:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
@pytest.mark.parametrize("start_method", ["spawn", "forkserver"])
def test_workers_started_fresh_give_the_same_rows(evaluator, start_method):
    """run.start_method: a spawned (or forkserver) worker gets the evaluator pickled, tables and
    plugins included, and computes bit for bit what this process computes."""
    rng = np.random.default_rng(4)
    designs = [{**SOLN1, "delta_deg": rng.uniform(6, 10), "altitude_m": rng.uniform(30000, 34000)}
               for _ in range(4)]
    fresh = copy.copy(evaluator)
    fresh.start_method = start_method
    serial = pd.DataFrame(evaluator.evaluate_many(designs, workers=1))
    pd.testing.assert_frame_equal(serial, pd.DataFrame(fresh.evaluate_many(designs, workers=2)),
                                  check_exact=True)
    fresh.close()


def test_start_method_is_validated(workdir):
    result = cli_in_process("run", "+study=mars_design", "run.start_method=thread",
                            "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2 and "run.start_method" in result.stderr
    assert not (workdir / "run").exists()


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_mars_design_study_writes_designs_and_history(workdir):
    # the study in this process (conftest.run_study: the runner of `aga-studio run`)
    run_study("mars_design", "+design.altitude_m=32000", f"run.cache_dir={workdir / 'cache'}",
              run_dir=workdir / "run")
    designs = pd.read_parquet(workdir / "run" / "designs.parquet")
    for column in ("length_m", "width_m", "theta_deg", "delta_deg", "m", "n", "nose_radius_m",
                   "altitude_m", "v_s_plus_m_s", "bending_deg", "l_over_d_max", "q_stag_w_cm2",
                   "q_conv_w_cm2", "q_rad_w_cm2", "wall_temp_k", "mass_kg", "volume_m3",
                   "feasible", "infeasible_reason"):
        assert column in designs.columns
    history = pd.read_parquet(workdir / "run" / "glide_history.parquet")
    assert len(history) > 10 and (workdir / "run" / "glide.png").is_file()


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_designs_csv_and_its_errors(workdir):
    good = workdir / "designs.csv"
    good.write_text("length_m,width_m,theta_deg,delta_deg,m,n,nose_radius_m,altitude_m\n"
                    "20,4.15,5,6,0.5,0.7,0.1,30000\n18,5,5,10,0.5,0.5,0.2,35000\n")
    run_study("mars_design", f"study.designs_csv={good}", f"run.cache_dir={workdir / 'cache'}",
              run_dir=workdir / "run")
    assert len(pd.read_parquet(workdir / "run" / "designs.parquet")) == 2
    bad = workdir / "bad.csv"
    bad.write_text("length_m,width_m,theta_deg,delta_deg,m,n,nose_radius_m,altitude_m\n"
                   "20,4.15,five,6,0.5,0.7,0.1,30000\n")
    result = cli_in_process("run", "+study=mars_design", f"study.designs_csv={bad}",
                            "hydra.run.dir=bad", cwd=workdir)
    assert result.returncode == 2 and "bad.csv:2: theta_deg is 'five'" in result.stderr
    assert not (workdir / "bad").exists()


def test_design_out_of_range_is_bad_input(workdir):
    result = cli_in_process("run", "+study=mars_design", "+design.m=1.5",
                            "+design.altitude_m=30000", "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2 and "design.m" in result.stderr
    assert not (workdir / "run").exists()


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_table2_solutions_reproduce_the_paper(workdir):
    # for Table 2's l, w, r_n, h with theta, delta, m, n chosen within the
    # bounds to maximize V_s+: V_s+ within 1 %, bending within 3 deg, heating within 2 %.
    # NOT INDEPENDENT: the heating goes through mars_paper_fit, fitted to Table 2's heating, and
    # V_p was derived from Table 2's V_s- (docs/derivations.md §2, §4)
    run_study("mars_table2", "run.workers=2", "run.progress=false",
              f"run.cache_dir={workdir / 'cache'}", run_dir=workdir / "run")
    check = cli_in_process("check", "run", cwd=workdir)
    assert check.returncode == 0, check.stdout
    assert "9 passed, 0 failed" in check.stdout
    table = pd.read_parquet(workdir / "run" / "table2.parquet")
    assert list(table.label) == ["soln1", "soln2", "soln3"]
    assert table.l_over_d_max.is_monotonic_decreasing  # 3.56 > 2.95 > 2.33 in the paper




def test_batch_queue_hands_out_each_index_once_and_nothing_of_a_stopped_batch():
    queue = BatchQueue(multiprocessing.get_context("fork"), 2)
    first = queue.start()
    taken = [queue.take(first, 5, slot % 2) for slot in range(6)]  # two workers in turn
    assert taken == [0, 1, 2, 3, 4, None]
    with queue.lock:  # what each worker holds: slot 0 the last index, slot 1 nothing
        assert queue.held(0)[:2] == (first, 4) and queue.held(1)[1] == -1
    second = queue.start()  # a new batch starts from index 0
    assert second != first
    assert queue.take(first, 5, 0) is None  # the old batch's worker gets nothing, holds nothing
    with queue.lock:
        assert queue.held(0)[1] == -1
    assert queue.take(second, 5, 1) == 0
    queue.stop()
    assert queue.take(second, 5, 1) is None


def test_workers_report_progress_and_a_workers_error_reaches_the_caller(evaluator):
    """Progress counts every design once; a design that raises in a worker (not a mapping:
    a caller's bug, not an infeasible design) raises here, and the pool serves the next batch."""
    designs = [{**SOLN1, "delta_deg": d} for d in np.linspace(6.0, 9.0, 7)]
    with copy.copy(evaluator) as own:
        counts: list[int] = []
        rows = own.evaluate_many(designs, workers=2, progress=counts.append)
        assert sum(counts) == len(designs) and all(count >= 1 for count in counts)
        assert rows == [own.evaluate(design)[0] for design in designs]
        with pytest.raises(TypeError, match="subscriptable"):
            own.evaluate_many(designs[:3] + [None] + designs[3:], workers=2)
        assert own.evaluate_many(designs[::-1], workers=2) == rows[::-1]
