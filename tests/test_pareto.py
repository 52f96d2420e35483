"""The mars_pareto study, reduced: tables, figures, the default optimizer (SMS-EMOA) and NSGA-II
(the paper's swarm: tests/test_paper.py's quick pipeline), and a killed-and-resumed run that ends
with exactly the uninterrupted front.

The run that is killed is a real CLI subprocess (SIGKILL); the others run in this process through
the Python API (conftest.run_study: the runner of `aga-studio run`, its tables and checkpoints),
which spares each the 3-5 s of a subprocess's imports."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import optuna
import pandas as pd
import pytest
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend

from aga_studio.api import compose, design_evaluator
from aga_studio.optim.state import load_state
from conftest import run_study

#: slow: the full suite only (the README's test command), not the fast tier;
#: reduced pareto runs, killed and resumed
pytestmark = pytest.mark.slow

REDUCED = ["+study=mars_pareto", "study.table_altitude_step_m=1000",
           "study.alpha_deg=[0,3,6,10,16,30]",
           "run.progress=false"]
SMALL_POPULATION = ["optimizer.population=12", "optimizer.batch=12", "optimizer.archive_size=30"]


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("cache")


def test_reduced_run_writes_front_selection_history_and_figures(workdir, cache):
    run = workdir / "run"
    run_study("mars_pareto", *REDUCED[1:], *SMALL_POPULATION, "study.iterations=4",
              f"run.cache_dir={cache}", "study.polish_evaluations=120", run_dir=run)
    pareto = pd.read_parquet(run / "pareto.parquet")
    assert len(pareto) >= 3 and pareto.feasible.all()
    for column in ("length_m", "altitude_m", "v_s_plus_m_s", "q_stag_w_cm2", "bending_deg",
                   "l_over_d_max", "mass_kg"):
        assert column in pareto.columns
    # non-dominated: sorted by heating, V_s+ must rise with it
    assert pareto.sort_values("q_stag_w_cm2").v_s_plus_m_s.is_monotonic_increasing
    selected = pd.read_parquet(run / "selected.parquet")
    assert list(selected.label) == ["max_velocity", "intermediate", "min_heating"]
    history = pd.read_parquet(run / "history.parquet")
    assert list(history.iteration) == [1, 2, 3, 4]
    assert list(history.evaluations) == [12, 24, 36, 48]
    assert history.hypervolume.iloc[-1] > 0
    comparison = pd.read_parquet(run / "comparison.parquet")
    assert {"value", "paper", "deviation"} <= set(comparison.columns)
    for name in ("pareto_front.png", "shapes.png"):
        assert (run / name).stat().st_size > 20000
    # the polish: the two ends, each searched at its own r_n and h (which fix the
    # heating), so each polished design has its start's heating and at least its V_s+
    polish = load_state(run / "optimizer_state" / "polish.npz")
    start, polished = polish["start"], polish["x"]
    assert len(start) == 2 and 0 < int(polish["evaluations"]) <= 2 * 130
    held = [i for i, name in enumerate(pareto.columns[:8]) if name in ("nose_radius_m",
                                                                         "altitude_m")]
    np.testing.assert_array_equal(polished[:, held], start[:, held])
    run_config = compose("mars_pareto", REDUCED[1:] + [f"run.cache_dir={cache}"])
    with design_evaluator(run_config, (30000.0, 40000.0)) as evaluator:
        names = evaluator.problem.variables
        for before, after in zip(start, polished, strict=True):
            old, new = (evaluator.evaluate(dict(zip(names, x, strict=True)))[0]
                        for x in (before, after))
            assert new["q_stag_w_cm2"] == old["q_stag_w_cm2"]
            assert new["v_s_plus_m_s"] >= old["v_s_plus_m_s"]
    assert set(pareto.source) <= {"optimizer", "polish"} and (pareto.source == "polish").any()


def test_nsga2_keeps_an_optuna_storage_that_optuna_opens(workdir, cache):
    run_study("mars_pareto", *REDUCED[1:], "optimizer=nsga2", "optimizer.population=12",
              "optimizer.journal=true", "study.iterations=3", f"run.cache_dir={cache}",
              run_dir=workdir / "run")
    storage = JournalStorage(JournalFileBackend(str(workdir / "run" / "optimizer_state"
                                                    / "optuna.log")))
    names = optuna.get_all_study_names(storage)
    study = optuna.load_study(study_name=names[0], storage=storage)
    assert len(study.trials) == 36
    assert len(pd.read_parquet(workdir / "run" / "pareto.parquet")) >= 1


def test_killed_and_resumed_run_and_one_worker_give_the_uninterrupted_front(workdir, cache):
    """Bit for bit: a result depends neither on a kill and resume nor on the worker count (BLAS
    is pinned to one thread in this process as in the workers)."""
    args = [*REDUCED, *SMALL_POPULATION, "study.iterations=7", "study.polish_evaluations=60",
            f"run.cache_dir={cache}"]
    run_study("mars_pareto", *args[1:], run_dir=workdir / "whole")  # 2 workers (the study's)
    run_study("mars_pareto", *args[1:], "run.workers=1", run_dir=workdir / "serial")
    for table in ("pareto", "history", "selected", "population"):
        pd.testing.assert_frame_equal(pd.read_parquet(workdir / "serial" / f"{table}.parquet"),
                                      pd.read_parquet(workdir / "whole" / f"{table}.parquet"),
                                      check_exact=True)

    env = {k: v for k, v in os.environ.items() if not k.startswith("HYDRA_")}
    victim = subprocess.Popen([sys.executable, "-m", "aga_studio", "run", *args,
                               "hydra.run.dir=killed"], cwd=workdir, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    checkpoint = workdir / "killed" / "optimizer_state" / "checkpoint.npz"
    deadline = time.monotonic() + 240
    iteration = 0
    while time.monotonic() < deadline and victim.poll() is None:
        if checkpoint.exists():
            try:
                iteration = int(load_state(checkpoint)["iteration"])
            except (OSError, ValueError, KeyError):
                iteration = 0
            if iteration >= 3:
                break
        time.sleep(0.05)
    assert victim.poll() is None, "the run finished before it could be killed"
    victim.send_signal(signal.SIGKILL)
    victim.wait()
    assert 3 <= iteration < 7
    assert not (workdir / "killed" / "pareto.parquet").exists()

    run_study("mars_pareto", *args[1:], "run.resume=true", run_dir=workdir / "killed")
    for table in ("pareto", "history", "selected"):
        pd.testing.assert_frame_equal(pd.read_parquet(workdir / "killed" / f"{table}.parquet"),
                                      pd.read_parquet(workdir / "whole" / f"{table}.parquet"),
                                      check_exact=True)
