"""The executors (aga_studio.contracts.Executor): the local pool's results, progress,
cancellation and crash isolation on real processes; the dask executor's chunks, errors,
cancellation and a worker killed inside a chunk on a real LocalCluster; a misbehaving
aerodynamics plugin (tests/data/misbehaving_plugin, installed with a real `pip install`) through
the real CLI: every fault -> its exit status and its line; the rows of every executor bit for
bit."""

from __future__ import annotations

import json
import logging
import multiprocessing
import os
import shutil
import signal
import subprocess
import sys
import time
import traceback
from pathlib import Path

import pandas as pd
import pytest

from aga_studio.builtin.executors import (
    DaskExecutor,
    DaskExecutorParams,
    DaskPool,
    InProcessPool,
    LocalExecutor,
    LocalExecutorParams,
    ProcessPool,
    raise_failure,
    report_activity,
)
from aga_studio.contracts import ItemFailure, PoolOptions
from conftest import REPO, make_venv, pip_install, run_cli


# ----------------------------------------------------------------- item functions (picklable)
def _square(offset: int, item: int) -> int:
    return offset + item * item


def _misbehave(offset: int, item: tuple[str, int]) -> int:
    """item (what, value): 'ok' -> offset + value; the rest misbehave in the worker."""
    what, value = item
    report_activity(f"test plugin {what!r}")
    if what == "raise":
        raise ZeroDivisionError("division by zero")
    if what == "exit":
        os._exit(7)
    if what == "segv":
        os.kill(os.getpid(), signal.SIGSEGV)
        time.sleep(10)
    if what == "sleep":
        time.sleep(3600)
    if what == "sys_exit":
        sys.exit(3)
    if what == "nap":
        time.sleep(0.02)
    return offset + value


def _die_once(offset: int, item: tuple[str, int]) -> int:
    """item (marker, value): the worker process dies if the marker file is not there yet
    (it makes it first); offset + value otherwise."""
    marker, value = item
    if marker and not os.path.exists(marker):
        Path(marker).touch()
        os._exit(9)
    time.sleep(0.02)
    return offset + value


def _children() -> set[int]:
    return {p.pid for p in multiprocessing.active_children()}


@pytest.fixture
def pool():
    others = _children()
    pool = LocalExecutor(LocalExecutorParams(isolate=False)).open(10, PoolOptions(workers=2))
    assert isinstance(pool, ProcessPool)
    yield pool
    pool.close()
    assert _children() <= others  # every worker gone, replacements included


def test_results_carry_their_index_in_order_and_progress_counts_each_once(pool):
    counts: list[int] = []
    results = pool.map(_square, list(range(50)), progress=counts.append)
    assert [r.index for r in results] == list(range(50))
    assert [r.value for r in results] == [10 + i * i for i in range(50)]
    assert all(r.failure is None for r in results) and sum(counts) == 50
    assert [r.value for r in pool.map(_square, [3, 1])] == [19, 11]  # the same pool again


@pytest.mark.parametrize("workers", [1, 2])
def test_on_result_gets_every_result_once_in_this_process_as_it_comes(workers):
    """The callback a caller journals with: each item's result once (values and a dead
    worker's failure alike), before map returns, in this process."""
    pool = LocalExecutor(LocalExecutorParams(isolate=workers > 1)).open(
        10, PoolOptions(workers=workers))
    seen: list[tuple[int, int]] = []
    try:
        items = [("ok", 1), ("exit", 0), ("ok", 2), ("ok", 3)] if workers > 1 else \
            [("ok", 1), ("ok", 2), ("ok", 3)]
        results = pool.map(_misbehave, items,
                           on_result=lambda r: seen.append((r.index, os.getpid())))
    finally:
        pool.close()
    assert sorted(index for index, _ in seen) == list(range(len(items)))
    assert {pid for _, pid in seen} == {os.getpid()}
    assert [r.value for r in results if r.failure is None] == [11, 12, 13]


def test_one_worker_runs_in_this_process_and_isolate_starts_one():
    assert isinstance(LocalExecutor(LocalExecutorParams(isolate=False)).open(
        0, PoolOptions(workers=1)), InProcessPool)
    isolated = LocalExecutor(LocalExecutorParams(isolate=True)).open(0, PoolOptions(workers=1))
    try:
        assert isinstance(isolated, ProcessPool) and len(isolated.pids()) == 1
        failed = isolated.map(_misbehave, [("ok", 1), ("exit", 0), ("ok", 2)])
        assert [r.value for r in failed] == [1, None, 2]
        assert failed[1].failure is not None and failed[1].failure.kind == "died"
    finally:
        isolated.close()


@pytest.mark.parametrize(("what", "death"), [("exit", "exited with status 7"),
                                              ("segv", "killed by SIGSEGV")])
def test_a_worker_that_dies_fails_its_item_only_and_is_replaced(pool, what, death):
    items = [("ok", i) for i in range(6)] + [(what, 0)] + [("ok", i) for i in range(6, 12)]
    before = set(pool.pids())
    results = pool.map(_misbehave, items)
    failed = results[6].failure
    assert failed is not None and failed.kind == "died" and failed.index == 6
    assert failed.message == f"worker process {death}"
    assert failed.activity == f"test plugin {what!r}"  # what the worker was doing
    others = [r for r in results if r.index != 6]
    assert all(r.failure is None for r in others)  # nothing lost, nothing twice
    assert [r.value for r in others] == [10 + v for _, v in items if _ == "ok"]
    assert len(pool.pids()) == 2 and set(pool.pids()) != before  # replaced
    assert [r.value for r in pool.map(_square, [1, 2, 3])] == [11, 14, 19]


def test_an_item_past_its_timeout_is_killed_and_fails_alone(pool):
    started = time.monotonic()
    results = pool.map(_misbehave, [("ok", 1), ("sleep", 0), ("ok", 2), ("ok", 3)],
                       timeout_s=1.0)
    elapsed = time.monotonic() - started
    failure = results[1].failure
    assert failure is not None and failure.kind == "timeout"
    assert "no result within 1 s" in failure.message and failure.activity == "test plugin 'sleep'"
    assert [results[i].value for i in (0, 2, 3)] == [11, 12, 13]
    assert 1.0 <= elapsed < 10.0  # killed at the timeout, not after the hour


def _raise_stops_the_batch(pool, where: str) -> ItemFailure:
    """Three good items, one that raises, then 200 naps: the raise comes back as item 3 with
    the worker's traceback (`where` names the worker), and the naps after it are cancelled."""
    items = [("ok", i) for i in range(3)] + [("raise", 0)] + [("nap", i) for i in range(200)]
    results = pool.map(_misbehave, items)
    failure = results[3].failure
    assert failure is not None and failure.kind == "raised" and failure.index == 3
    assert failure.message == "ZeroDivisionError: division by zero"
    assert where in failure.traceback and "_misbehave" in failure.traceback
    cancelled = [r for r in results if r.failure is not None and r.failure.kind == "cancelled"]
    assert cancelled, "the batch went on after the bug"  # 200 naps of 20 ms: 2 s on 2 workers
    return failure


def test_an_item_that_raises_stops_the_batch_and_comes_back_with_its_traceback(pool):
    failure = _raise_stops_the_batch(pool, "in worker process")
    with pytest.raises(ZeroDivisionError) as raised:
        raise_failure(failure)
    assert "_misbehave" in str(raised.value.__cause__)  # the worker's traceback as the cause
    # sys.exit in a worker is reported like any raise, and the worker lives on
    exited = pool.map(_misbehave, [("sys_exit", 0), ("ok", 1)])
    assert exited[0].failure is not None and isinstance(exited[0].failure.exception, SystemExit)
    assert [r.value for r in pool.map(_square, [2])] == [14]


def test_cancel_stops_the_batch_between_items(pool):
    results = pool.map(_misbehave, [("nap", i) for i in range(200)], cancel=lambda: True)
    kinds = {r.failure.kind for r in results if r.failure is not None}
    assert kinds == {"cancelled"} and sum(r.failure is None for r in results) < 200


def test_in_process_timeout_and_raise():
    pool = InProcessPool(10)
    results = pool.map(_misbehave, [("ok", 1), ("sleep", 0), ("ok", 2)], timeout_s=0.5)
    assert [r.value for r in results] == [11, None, 12]
    assert results[1].failure is not None and results[1].failure.kind == "timeout"
    assert results[1].failure.activity == "test plugin 'sleep'"
    raised = pool.map(_misbehave, [("raise", 0), ("ok", 1)])
    assert raised[0].failure is not None and raised[0].failure.kind == "raised"
    assert raised[1].failure is not None and raised[1].failure.kind == "cancelled"
    with pytest.raises(ZeroDivisionError):
        raise_failure(raised[0].failure)


@pytest.mark.slow  # >= 3 s measured (full suite, this 2-core machine)
def test_workers_beyond_the_cpus_are_refused_naming_the_key(workdir):
    cpus = len(os.sched_getaffinity(0))
    result = run_cli("run", "+study=mars_gravity_assist", f"run.workers={cpus + 1}",
                     "hydra.run.dir=run", cwd=workdir)
    assert result.returncode == 2, result.stderr
    line = result.stderr.strip()
    assert "\n" not in line and "run.workers" in line and "run.force_workers=true" in line
    assert not (workdir / "run").exists()
    forced = run_cli("run", "+study=mars_gravity_assist", f"run.workers={cpus + 1}",
                     "run.force_workers=true", "hydra.run.dir=forced", cwd=workdir)
    assert forced.returncode == 0, forced.stderr


# ------------------------------------------------------------- the misbehaving-plugin matrix
DATA = REPO / "tests" / "data"
# mars_pareto at its smallest: one iteration of four particles, no polish
TINY_PARETO = ["+study=mars_pareto", "study.table_altitude_step_m=1000",
               "study.alpha_deg=[0,3,6,10,16,30]", "optimizer=mopso", "optimizer.particles=4",
               "optimizer.archive_size=10", "study.iterations=1", "study.polish_evaluations=0",
               "study.reference_front_csv=null", "run.progress=false",
               "aerodynamics=misbehaving"]


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    root = tmp_path_factory.mktemp("misbehaving-env")
    python = make_venv(root / "venv")
    copy = root / "misbehaving_plugin"  # build artefacts never land in the checkout
    shutil.copytree(DATA / "misbehaving_plugin", copy)
    pip_install(python, str(copy))
    return python


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("gas-cache")


def _run(env, workdir, cache, *args) -> subprocess.CompletedProcess:
    return run_cli("run", *TINY_PARETO, *args, f"run.cache_dir={cache}", "hydra.run.dir=run",
                   cwd=workdir, python=str(env))


def _status(workdir: Path) -> str:
    return json.loads((workdir / "run" / "provenance.json").read_text())["status"]


def _log(workdir: Path) -> str:
    return "".join(path.read_text() for path in (workdir / "run").glob("*.log"))


#: faults that fail the run: (fault, workers) -> (exit status, fragment of the one line); the
#: plugin misbehaves for every body (planform_above_m2 = 0)
FATAL = {
    ("raise", 1): (1, "aerodynamics plugin 'misbehaving' raised ZeroDivisionError: float "
                      "division by zero (traceback in "),
    ("raise", 2): (1, "aerodynamics plugin 'misbehaving' raised ZeroDivisionError: float "
                      "division by zero (traceback in "),
    ("sys_exit", 1): (1, "sys.exit(3) was called during the run (by a plugin?)"),
    ("sys_exit", 2): (1, "sys.exit(3) was called during the run (by a plugin?)"),
    ("keyboard_interrupt", 1): (130, "interrupted; continue with run.resume=true"),
    ("keyboard_interrupt", 2): (130, "interrupted; continue with run.resume=true"),
}


@pytest.mark.slow
@pytest.mark.parametrize(("fault", "workers"), list(FATAL))
def test_a_plugin_bug_fails_the_run_with_one_line_and_the_traceback_in_the_log(
        env, workdir, cache, fault, workers):
    status, fragment = FATAL[(fault, workers)]
    result = _run(env, workdir, cache, f"aerodynamics.fault={fault}", f"run.workers={workers}")
    assert result.returncode == status, result.stderr
    line = result.stderr.strip().splitlines()[-1]
    assert fragment in line, result.stderr
    assert _status(workdir) == "failed"
    assert not (workdir / "run" / "pareto.parquet").exists()
    if fault == "raise":  # the plugin's own frame, from the worker when it ran in one
        log = _log(workdir)
        assert "Traceback" in log and "aga_misbehaving" in log and "ZeroDivisionError" in log


#: faults that make the design an infeasible row in an optimization: (fault, workers, extra
#: overrides) -> fragment of the rows' reason; the plugin misbehaves for bodies above 100 m^2
#: (one of the four designs of seed 0: 161 m^2; the other three are 64, 79 m^2 and infeasible)
ROWS = {
    ("domain", 1, ()): "aerodynamics plugin 'misbehaving': outside the model's validity: "
                       "planform area 161.3 m^2 is above the 100 m^2",
    ("domain", 2, ()): "aerodynamics plugin 'misbehaving': outside the model's validity: ",
    ("nan_cd", 1, ()): "aerodynamics plugin 'misbehaving': cd = nan at index (0,): must be finite",
    ("wrong_shape", 1, ()): "aerodynamics plugin 'misbehaving': cl has shape (2,), expected (6,)",
    ("sleep", 1, ("run.evaluation_timeout_s=2",)):
        "no result within 2 s in aerodynamics plugin 'misbehaving' while evaluating this design",
    ("sleep", 2, ("run.evaluation_timeout_s=2",)):
        "no result within 2 s (worker process killed) in aerodynamics plugin 'misbehaving'",
    ("os_exit", 2, ()): "worker process exited with status 0 in aerodynamics plugin "
                        "'misbehaving' while evaluating this design",
    ("os_exit", 1, ("executor.isolate=true",)): "worker process exited with status 0 in "
                                                "aerodynamics plugin 'misbehaving'",
    ("sigsegv", 2, ()): "worker process killed by SIGSEGV in aerodynamics plugin 'misbehaving'",
    ("sigsegv", 1, ("executor.isolate=true",)): "worker process killed by SIGSEGV in "
                                                "aerodynamics plugin 'misbehaving'",
}


@pytest.mark.slow
@pytest.mark.parametrize(("fault", "workers", "extra"), list(ROWS))
def test_a_design_outside_a_plugin_or_that_crashes_it_is_an_infeasible_row(
        env, workdir, cache, fault, workers, extra):
    result = _run(env, workdir, cache, f"aerodynamics.fault={fault}",
                  "aerodynamics.planform_above_m2=100", f"run.workers={workers}", *extra)
    assert result.returncode == 0, result.stderr
    population = pd.read_parquet(workdir / "run" / "population.parquet")
    reasons = population.infeasible_reason[~population.feasible.astype(bool)]
    assert reasons.str.contains(ROWS[(fault, workers, extra)], regex=False).sum() == 1, \
        list(reasons)
    assert population.feasible.sum() == 2  # the run went on: the other designs are whole
    assert _status(workdir) == "complete"


@pytest.mark.slow
@pytest.mark.parametrize(("fault", "status"), [("os_exit", 0), ("sigsegv", -signal.SIGSEGV)])
def test_a_crash_in_the_runs_own_process_is_a_documented_limit_that_check_reports(
        env, workdir, cache, fault, status):
    """docs/reliability.md: os._exit and a fatal signal in the run's own process (run.workers=1
    without executor.isolate) end it at once, no handler runs; the provenance stays `running`
    and `check` says the run never finished."""
    result = _run(env, workdir, cache, f"aerodynamics.fault={fault}", "run.workers=1")
    assert result.returncode == status, result.stderr
    assert _status(workdir) == "running" and not (workdir / "run" / "pareto.parquet").exists()
    check = run_cli("check", "run", cwd=workdir, python=str(env))
    assert check.returncode == 1 and "killed or crashed" in check.stdout


# ------------------------------------------------------------------------------------- dask
BIT_FOR_BIT = ["+study=mars_pareto", "study.table_altitude_step_m=1000",
               "study.alpha_deg=[0,3,6,10,16,30]", "optimizer=mopso", "optimizer.particles=6",
               "optimizer.archive_size=12", "study.iterations=2", "study.polish_evaluations=0",
               "run.progress=false"]


@pytest.fixture
def dask_cluster(tmp_path):
    """A real `dask scheduler` and two `dask worker` processes on 127.0.0.1 (ports chosen by
    the scheduler, given to the workers by its scheduler file), stopped after the test."""
    dask = str(Path(sys.executable).parent / "dask")
    scheduler_file = tmp_path / "scheduler.json"
    common = ["--no-dashboard"]
    scheduler = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
                                  "--scheduler-file", str(scheduler_file), *common],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    processes = [scheduler]
    try:
        deadline = time.monotonic() + 120
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert scheduler_file.exists(), "the dask scheduler did not start"
        for _ in range(2):
            processes.append(subprocess.Popen(
                [dask, "worker", "--scheduler-file", str(scheduler_file), "--host", "127.0.0.1",
                 "--nworkers", "1", "--nthreads", "1", *common],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")  # loopback only
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=180)
        yield address
    finally:  # the workers first, then the scheduler: a worker whose scheduler stops with it
        # does not exit, and its nanny kills it after 8 s of grace (measured: 8.2 s, now 0.75 s)
        workers, scheduler = processes[1:], processes[0]
        for batch in (workers, [scheduler]):
            for process in batch:
                process.send_signal(signal.SIGINT)
            for process in batch:
                try:
                    process.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()


@pytest.fixture(scope="module")
def dask_pool():
    """The dask executor on a LocalCluster of 2 workers, for the module; a worker's death
    fails the tasks it held at once (allowed-failures 0), so that the tests see what a chunk
    whose workers keep dying does."""
    import dask
    import distributed  # noqa: F401 (its config's defaults, before one is set for a while)

    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        pool = DaskExecutor(DaskExecutorParams()).open(10, PoolOptions(workers=2))
    assert isinstance(pool, DaskPool)
    yield pool
    pool.close()


@pytest.mark.slow  # the LocalCluster's start: 5-9 s
def test_dask_sends_quick_items_in_chunks_and_reports_each_once_in_this_process(dask_pool):
    from distributed import get_task_stream

    seen: list[tuple[int, int]] = []
    counts: list[int] = []
    with get_task_stream(dask_pool._client) as stream:
        results = dask_pool.map(_square, list(range(400)), progress=counts.append,
                                on_result=lambda r: seen.append((r.index, os.getpid())))
    assert [r.index for r in results] == list(range(400))
    assert [r.value for r in results] == [10 + i * i for i in range(400)]
    assert sorted(index for index, _ in seen) == list(range(400)) and sum(counts) == 400
    assert {pid for _, pid in seen} == {os.getpid()}
    tasks = [t for t in stream.data if "_dask_chunk" in str(t["key"])]
    # 4 tasks of one item (2 per worker), then at most a quarter of what is left each
    # (microsecond items: DASK_TASK_S never binds): about 4 + log(396) / log(4 / 3) + 4 = 29
    assert 4 < len(tasks) < 60, len(tasks)
    assert [r.value for r in dask_pool.map(_square, [3, 1])] == [19, 11]  # the same pool
    # the workers run with glibc's malloc defaults, as a local worker (docs/benchmarks.md)
    trim = dask_pool._client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_")
    assert len(trim) == 2 and set(trim.values()) == {None}


@pytest.mark.slow
def test_dask_an_item_that_raises_stops_the_batch_and_cancel_stops_it(dask_pool):
    failure = _raise_stops_the_batch(dask_pool, "in dask worker process")
    with pytest.raises(ZeroDivisionError) as raised:
        raise_failure(failure)
    # the worker's frames: in the exception's own traceback (dask pickles it, with tblib)
    assert "_misbehave" in "".join(traceback.format_exception(raised.value))
    stopped = dask_pool.map(_misbehave, [("nap", i) for i in range(200)], cancel=lambda: True)
    kinds = {r.failure.kind for r in stopped if r.failure is not None}
    assert kinds == {"cancelled"} and sum(r.failure is None for r in stopped) < 200


@pytest.mark.slow
def test_dask_a_worker_that_dies_mid_chunk_loses_nothing_and_repeats_nothing(dask_pool,
                                                                            tmp_path, caplog):
    """Item 30 kills its worker once, inside a chunk (the chunks are 12 naps by then): the
    chunk's task fails at once (allowed-failures 0), its items go again one a task, and every
    item comes back once with its value."""
    marker = tmp_path / "died"
    items = [(str(marker) if i == 30 else "", i) for i in range(60)]
    seen: list[int] = []
    with caplog.at_level(logging.INFO, logger="aga_studio"):
        results = dask_pool.map(_die_once, items, on_result=lambda r: seen.append(r.index))
    assert marker.exists(), "no worker died"
    assert "dask: the workers of a chunk of" in caplog.text  # item 30 was in a chunk
    assert sorted(seen) == list(range(60))  # each once
    assert [r.failure for r in results] == [None] * 60
    assert [r.value for r in results] == [10 + i for i in range(60)]
    assert [r.value for r in dask_pool.map(_square, [2])] == [14]  # the cluster goes on


@pytest.mark.slow
def test_rows_are_bit_identical_on_every_executor_and_worker_count(workdir, cache,
                                                                   dask_cluster):
    """executor=local with 1 and 2 workers and executor=dask on a real scheduler with two
    worker processes: the same tables, bit for bit. (executor=dask on the LocalCluster it
    starts itself is the same dispatch on another cluster: tests/test_monte_carlo.py runs it,
    bit for bit against 2 local workers.)"""
    ways = {"local1": ["run.workers=1"], "local2": ["run.workers=2"],
            "dask_cluster": ["executor=dask", f"executor.address={dask_cluster}"]}
    for name, overrides in ways.items():
        result = run_cli("run", *BIT_FOR_BIT, *overrides, f"run.cache_dir={cache}",
                         f"hydra.run.dir={name}", cwd=workdir)
        assert result.returncode == 0, f"{name}: {result.stderr}"
    for table in ("population", "pareto", "history", "selected"):
        expected = pd.read_parquet(workdir / "local1" / f"{table}.parquet")
        for name in ways:
            pd.testing.assert_frame_equal(pd.read_parquet(workdir / name / f"{table}.parquet"),
                                          expected, check_exact=True, obj=f"{name}/{table}")
    population = pd.read_parquet(workdir / "local1" / "population.parquet")
    assert population.feasible.sum() >= 2  # rows that carry numbers, not only reasons
