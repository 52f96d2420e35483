"""The `local` executor (aga_studio.contracts.Executor): a persistent pool of worker processes
on this machine, or the run's own process for one worker.

A batch costs one message to each worker (the function and the items) and one message back per
item: every worker takes the batch's items one at a time from a counter in shared memory
(BatchQueue), so that no worker idles while another has more than one item left. The counter
also records which item each worker holds and since when, so that

- a worker that dies (os._exit, a signal) fails the item it held, which names what the worker
  was doing (the plugin it called, told by report_activity), and is replaced;
- a worker that holds an item longer than the timeout is killed, its item fails, and it is
  replaced;
- an item whose function raises stops the batch (a bug: the caller fails); the exception comes
  back with the traceback text of the worker.

Workers die with their parent (aga_studio.lifecycle) and ignore Ctrl-C, which reaches the whole
process group: the parent ends them. With one worker the items run in the caller's process
(unless `isolate`), with the timeout from SIGALRM; a crash there ends the run's process
(docs/reliability.md).

`dask`: the same contract on a dask.distributed cluster (DaskExecutor, at the end).
"""

from __future__ import annotations

import ctypes
import logging
import math
import multiprocessing
import os
import pickle
import signal
import threading
import time
import traceback
import uuid
import weakref
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from multiprocessing.connection import Connection, wait
from typing import Any, NamedTuple, NoReturn

from pydantic import Field

from aga_studio.contracts import (
    Executor,
    ItemFailure,
    ItemResult,
    PluginParams,
    PoolOptions,
    WorkerPool,
)
from aga_studio.errors import UserInputError
from aga_studio.lifecycle import exit_with_parent

#: multiprocessing start methods the worker pool can use (run.start_method)
START_METHODS = ("fork", "spawn", "forkserver")
#: bytes of the shared cell in which a worker says what it is doing
ACTIVITY_BYTES = 200
#: workers that die before they take an item, in a row, before the pool gives up
MAX_EMPTY_DEATHS = 3
#: seconds between two looks at timeouts, progress and cancellation while a batch runs
POLL_S = 0.25

log = logging.getLogger("aga_studio")

_ACTIVITY: Any = None  # this process's activity cell (a worker's, or the in-process pool's)


def report_activity(text: str) -> None:
    """Say what this process is doing for its item now (e.g. the plugin it calls), so that a
    death or a timeout can name it. Nothing happens outside a pool's item."""
    if _ACTIVITY is not None:
        _ACTIVITY.value = text.encode(errors="replace")[:ACTIVITY_BYTES - 1]


def _activity_text(cell: Any) -> str:
    return bytes(cell.value).decode(errors="replace")


class LocalExecutorParams(PluginParams):
    isolate: bool = Field(False, description="run the items in a worker process even with "
                          "run.workers=1, so that a plugin's crash (os._exit, a signal) fails "
                          "its item instead of ending the run")


class LocalExecutor(Executor):
    Params = LocalExecutorParams
    params: LocalExecutorParams
    summary = "worker processes on this machine (run.workers; 1: the run's own process)"

    def open(self, shared: Any, options: PoolOptions,
             setup: Callable[[Any], None] | None = None) -> WorkerPool:
        if options.start_method not in START_METHODS:
            raise ValueError(f"start_method must be one of {', '.join(START_METHODS)}, "
                             f"not {options.start_method!r}")
        if options.workers <= 1 and not self.params.isolate:
            return InProcessPool(shared)
        return ProcessPool(shared, options, setup)


class ItemTimeout(BaseException):
    """An in-process item passed its timeout (a BaseException: plugin code that catches
    Exception must not swallow it)."""


def _raised(index: int, error: BaseException, where: str) -> ItemFailure:
    text = " ".join(str(error).split())
    message = f"{type(error).__name__}: {text}" if text else type(error).__name__
    return ItemFailure(index, "raised", message, exception=error,
                       traceback=f"{where}:\n{''.join(traceback.format_exception(error))}")


def _cancelled(index: int) -> ItemResult:
    return ItemResult(index, failure=ItemFailure(index, "cancelled", "not started: the batch "
                                                 "stopped"))


class _RemoteTraceback(Exception):
    def __init__(self, text: str):
        super().__init__(text)

    def __str__(self) -> str:
        return str(self.args[0])


def raise_failure(failure: ItemFailure) -> NoReturn:
    """Raise the exception of a `raised` item as the caller's (with the worker's traceback as its
    cause when it ran elsewhere); a RuntimeError with the message otherwise."""
    error = failure.exception
    if error is None:
        raise RuntimeError(f"item {failure.index}: {failure.message}")
    if error.__traceback__ is None and failure.traceback:  # pickled back from a worker
        raise error from _RemoteTraceback(failure.traceback)
    raise error


# ------------------------------------------------------------------------- in this process
class InProcessPool(WorkerPool):
    """The items in the caller's process, one after another; the timeout from SIGALRM (in the
    main thread only)."""

    def __init__(self, shared: Any):
        self._shared = shared

    def map(self, function: Callable[[Any, Any], Any], items: Sequence[Any],
            progress: Callable[[int], None] | None = None,
            cancel: Callable[[], bool] | None = None,
            timeout_s: float = math.inf,
            on_result: Callable[[ItemResult], None] | None = None) -> list[ItemResult]:
        global _ACTIVITY
        results: list[ItemResult] = []
        cell, _ACTIVITY = _ACTIVITY, ctypes.create_string_buffer(ACTIVITY_BYTES)
        try:
            with _alarm_handler(timeout_s) as arm:
                for index, item in enumerate(items):
                    if cancel is not None and cancel():
                        break
                    report_activity("")
                    try:
                        with arm():
                            value = function(self._shared, item)
                    except ItemTimeout:
                        results.append(ItemResult(index, failure=ItemFailure(
                            index, "timeout", f"no result within {timeout_s:g} s",
                            activity=_activity_text(_ACTIVITY))))
                    except Exception as error:  # a bug: the batch stops, the caller raises
                        results.append(ItemResult(index, failure=_raised(
                            index, error, "in the run's process")))
                    else:
                        results.append(ItemResult(index, value))
                    if on_result is not None:
                        on_result(results[-1])
                    if progress is not None:
                        progress(1)
                    failure = results[-1].failure
                    if failure is not None and failure.kind == "raised":
                        break
        finally:
            _ACTIVITY = cell
        return results + [_cancelled(index) for index in range(len(results), len(items))]

    def close(self) -> None:
        pass


@contextmanager
def _alarm_handler(timeout_s: float) -> Iterator[Callable[[], Any]]:
    """A context whose arm() is a context that raises ItemTimeout in its body after timeout_s
    (no-op off the main thread or for an infinite timeout)."""
    usable = math.isfinite(timeout_s) and threading.current_thread() is threading.main_thread()

    @contextmanager
    def arm() -> Iterator[None]:
        if usable:
            signal.setitimer(signal.ITIMER_REAL, timeout_s)
        try:
            yield
        finally:
            if usable:
                signal.setitimer(signal.ITIMER_REAL, 0.0)

    if not usable:
        yield arm
        return

    def expire(signum: int, frame: Any) -> None:
        raise ItemTimeout

    previous = signal.signal(signal.SIGALRM, expire)
    try:
        yield arm
    finally:
        signal.signal(signal.SIGALRM, previous)


# ------------------------------------------------------------------------- worker processes
class BatchQueue:
    """The indices of the current batch, handed out one at a time to whichever worker asks
    next, in shared memory under one lock: the batch's number and its next index, and for each
    worker slot the batch and index it holds and since when (time.monotonic, one clock for all
    processes). A worker that holds another batch's number (one that stopped) gets nothing."""

    def __init__(self, context: Any, slots: int):
        self.lock = context.Lock()
        self._cells = context.RawArray("q", 2)  # batch number, next index
        self._held = context.RawArray("q", 2 * slots)  # per slot: batch, index (-1: none)
        self._since = context.RawArray("d", slots)
        self._batches = 0
        for slot in range(slots):
            self._held[2 * slot + 1] = -1

    def start(self) -> int:
        """Open the next batch; its number, for the workers."""
        self._batches += 1
        with self.lock:
            self._cells[0], self._cells[1] = self._batches, 0
        return self._batches

    def stop(self) -> None:
        with self.lock:
            self._cells[0] = 0

    def take(self, batch: int, count: int, slot: int) -> int | None:
        """The next index of `batch` for the worker in `slot` (None when the batch is all taken,
        or over); the slot holds it from now."""
        with self.lock:
            index = int(self._cells[1])
            if self._cells[0] != batch or index >= count:
                self._held[2 * slot + 1] = -1
                return None
            self._cells[1] = index + 1
            self._held[2 * slot], self._held[2 * slot + 1] = batch, index
            self._since[slot] = time.monotonic()
            return index

    def held(self, slot: int) -> tuple[int, int, float]:
        """(batch, index, since) the slot holds; index -1: none. Call with the lock held."""
        return int(self._held[2 * slot]), int(self._held[2 * slot + 1]), float(self._since[slot])

    def release(self, slot: int) -> None:
        """The slot holds nothing (its worker is gone). Call with the lock held."""
        self._held[2 * slot + 1] = -1


class _Worker(NamedTuple):
    process: Any  # multiprocessing.Process of the pool's context
    connection: Connection


def _worker_main(connection: Connection, shared: Any, setup: Callable[[Any], None] | None,
                 queue: BatchQueue, slot: int, activity: Any, parent_pid: int) -> None:
    """A worker: set up, then for every batch message take items until the batch is done."""
    global _ACTIVITY
    exit_with_parent(parent_pid)  # a killed run must not leave workers holding its pipes
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the group: the parent ends us
    _ACTIVITY = activity
    setup_error: BaseException | None = None
    try:
        if setup is not None:
            setup(shared)
    except BaseException as error:  # every item of this worker reports it
        setup_error = error
    where = f"in worker process {os.getpid()}"
    while True:
        try:
            message = connection.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        batch, function, items = message
        index = queue.take(batch, len(items), slot)
        while index is not None:
            report_activity("")
            try:
                if setup_error is not None:
                    raise setup_error
                outcome: tuple[int, Any, ItemFailure | None] = (
                    index, function(shared, items[index]), None)
            except BaseException as error:  # SystemExit and KeyboardInterrupt too: reported
                outcome = (index, None, _picklable(_raised(index, error, where)))
            try:
                connection.send(outcome)
            except Exception as error:  # a value that does not pickle
                connection.send((index, None, _picklable(_raised(index, error, where))))
            index = queue.take(batch, len(items), slot)


def _picklable(failure: ItemFailure) -> ItemFailure:
    """The failure, without its exception if that does not pickle (the message and the
    traceback text still say what it was)."""
    try:
        pickle.dumps(failure.exception)
    except Exception:
        return ItemFailure(failure.index, failure.kind, failure.message, None,
                           failure.traceback, failure.activity)
    return failure


def _death(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exited with status {exitcode}"


def _end_workers(workers: list[_Worker | None], at_once: bool = False) -> None:
    """Ask each worker to stop (or kill it, at_once), then wait until every one is gone."""
    for worker in workers:
        if worker is None:
            continue
        if at_once:
            worker.process.kill()
        else:
            try:
                worker.connection.send(None)
            except OSError:
                pass
    deadline = time.monotonic() + 5.0
    for worker in workers:
        if worker is None:
            continue
        worker.process.join(max(0.0, deadline - time.monotonic()))
        if worker.process.is_alive():  # busy with an item of a batch that was abandoned
            worker.process.kill()
            worker.process.join()
        worker.connection.close()
    workers[:] = [None] * len(workers)


class ProcessPool(WorkerPool):
    """`options.workers` processes started now with `options.start_method`, each with its copy
    of `shared` (inherited with fork, pickled otherwise), for the pool's life."""

    def __init__(self, shared: Any, options: PoolOptions,
                 setup: Callable[[Any], None] | None = None):
        self._context: Any = multiprocessing.get_context(options.start_method)
        self._shared, self._setup = shared, setup
        self._queue = BatchQueue(self._context, options.workers)
        self._activity = [self._context.RawArray("c", ACTIVITY_BYTES)
                          for _ in range(options.workers)]
        self._workers: list[_Worker | None] = [None] * options.workers
        # the workers end with the pool, also when a caller forgets close()
        self._finalizer = weakref.finalize(self, _end_workers, self._workers)
        for slot in range(options.workers):
            self._workers[slot] = self._start(slot)

    def _start(self, slot: int) -> _Worker:
        ours, theirs = self._context.Pipe(duplex=True)
        process = self._context.Process(
            target=_worker_main, name=f"aga-studio worker {slot}", daemon=True,
            args=(theirs, self._shared, self._setup, self._queue, slot, self._activity[slot],
                  os.getpid()))
        process.start()
        theirs.close()
        return _Worker(process, ours)

    def pids(self) -> list[int]:
        return [w.process.pid for w in self._workers if w is not None]

    def close(self) -> None:
        self._finalizer()

    def map(self, function: Callable[[Any, Any], Any], items: Sequence[Any],
            progress: Callable[[int], None] | None = None,
            cancel: Callable[[], bool] | None = None,
            timeout_s: float = math.inf,
            on_result: Callable[[ItemResult], None] | None = None) -> list[ItemResult]:
        if not self._finalizer.alive:
            raise RuntimeError("the worker pool is closed")
        if not items:
            return []
        batch = _Batch(self._queue, function, items, progress, on_result)
        try:
            for worker in self._workers:
                assert worker is not None
                worker.connection.send(batch.message)
            empty_deaths = 0
            while batch.pending and not (batch.stopped and self._idle(batch)):
                waited = [w.connection for w in self._workers if w is not None] + [
                    w.process.sentinel for w in self._workers if w is not None]
                wait(waited, timeout=self._next_wake(batch, timeout_s))
                for slot, worker in enumerate(self._workers):
                    assert worker is not None
                    self._receive(worker, batch)
                    if not worker.process.is_alive():
                        blamed = self._replace(slot, batch, f"worker process "
                                               f"{_death(worker.process.exitcode)}")
                        empty_deaths = 0 if blamed else empty_deaths + 1
                        if empty_deaths >= MAX_EMPTY_DEATHS:
                            raise RuntimeError(f"worker processes die before they take an item "
                                               f"({_death(worker.process.exitcode)})")
                    elif math.isfinite(timeout_s):
                        self._expire(slot, batch, timeout_s)
                if cancel is not None and not batch.stopped and cancel():
                    batch.stop()
                batch.report()
            for worker in self._workers:  # results sent before a worker's last take()
                assert worker is not None
                self._receive(worker, batch)
        except BaseException:  # Ctrl-C, a bug here: no worker goes on with this batch
            self._queue.stop()
            _end_workers(self._workers, at_once=True)
            self._finalizer.detach()
            raise
        finally:
            self._queue.stop()
        batch.report()
        return batch.outcome()

    def _idle(self, batch: _Batch) -> bool:
        with self._queue.lock:
            return all(self._queue.held(slot)[1] < 0 or self._queue.held(slot)[0] != batch.number
                       for slot in range(len(self._workers)))

    def _next_wake(self, batch: _Batch, timeout_s: float) -> float:
        wake = POLL_S if (batch.progress is not None or batch.stopped) else 1.0
        if math.isfinite(timeout_s):
            now = time.monotonic()
            with self._queue.lock:
                for slot in range(len(self._workers)):
                    number, index, since = self._queue.held(slot)
                    if number == batch.number and index >= 0:
                        wake = min(wake, max(0.0, since + timeout_s - now) + 0.01)
        return wake

    @staticmethod
    def _receive(worker: _Worker, batch: _Batch) -> None:
        try:
            while worker.connection.poll():
                batch.record(*worker.connection.recv())
        except (EOFError, OSError):  # a dead worker's pipe, read to its end
            pass

    def _replace(self, slot: int, batch: _Batch, why: str) -> bool:
        """A new worker in `slot`, given the batch; the item the old one held fails with `why`
        (True if there was one)."""
        with self._queue.lock:
            number, index, _ = self._queue.held(slot)
            self._queue.release(slot)
        blamed = number == batch.number and index >= 0 and batch.results[index] is None
        if blamed:
            batch.fail(ItemFailure(index, "died", why,
                                   activity=_activity_text(self._activity[slot])))
        old = self._workers[slot]
        assert old is not None
        old.process.join()
        old.connection.close()
        self._workers[slot] = worker = self._start(slot)
        worker.connection.send(batch.message)
        return blamed

    def _expire(self, slot: int, batch: _Batch, timeout_s: float) -> None:
        """Kill the worker of `slot` if it holds an item of the batch for longer than timeout_s
        (under the queue's lock, so that it cannot die holding it), and replace it."""
        worker = self._workers[slot]
        assert worker is not None
        with self._queue.lock:
            number, index, since = self._queue.held(slot)
            if not (number == batch.number and index >= 0
                    and time.monotonic() - since > timeout_s):
                return
            worker.process.kill()
            worker.process.join()
            activity = _activity_text(self._activity[slot])
            self._queue.release(slot)
        self._receive(worker, batch)  # its result may have been sent just before the kill
        if batch.results[index] is None:
            batch.fail(ItemFailure(index, "timeout", f"no result within {timeout_s:g} s "
                                   "(worker process killed)", activity=activity))
        self._replace(slot, batch, "")


class _Batch:
    """The parent's record of one batch: a result per item as they come."""

    def __init__(self, queue: BatchQueue, function: Callable[[Any, Any], Any],
                 items: Sequence[Any], progress: Callable[[int], None] | None,
                 on_result: Callable[[ItemResult], None] | None):
        self._queue = queue
        self.number = number = queue.start()
        self.message = (number, function, items)
        self.results: list[ItemResult | None] = [None] * len(items)
        self.pending = len(items)
        self.progress = progress
        self.on_result = on_result
        self.stopped = False
        self._unreported = 0

    def record(self, index: int, value: Any, failure: ItemFailure | None) -> None:
        if self.results[index] is not None:
            return
        self.results[index] = result = ItemResult(index, value, failure)
        self.pending -= 1
        self._unreported += 1
        if self.on_result is not None:
            self.on_result(result)
        if failure is not None and failure.kind == "raised":
            self.stop()  # the items in flight still come in; no new one starts

    def fail(self, failure: ItemFailure) -> None:
        self.record(failure.index, None, failure)

    def stop(self) -> None:
        self.stopped = True
        self._queue.stop()

    def report(self) -> None:
        if self.progress is not None and self._unreported:
            self.progress(self._unreported)
        self._unreported = 0

    def outcome(self) -> list[ItemResult]:
        return [result if result is not None else _cancelled(index)
                for index, result in enumerate(self.results)]


# ---------------------------------------------------------------------------------- dask
class DaskExecutorParams(PluginParams):
    address: str | None = Field(None, description="scheduler of an existing cluster, e.g. "
                                "tcp://HOST:8786 (`dask scheduler`, `dask worker`); null: a "
                                "LocalCluster of run.workers processes on this machine")
    connect_timeout_s: float = Field(10.0, gt=0, le=600, description="seconds to reach the "
                                     "scheduler before the run fails")
    # A task costs dask ~5-7 ms of CPU in the scheduler, the client and the worker together
    # (an empty task, LocalCluster of 2 on this 2-core machine: docs/benchmarks.md), so one
    # item a task would cost a 30 ms Monte Carlo case 20 %; a chunk of 0.25 s pays it once for
    # all its items (dask's advice: tasks of 100 ms or more), and the items in flight stay a
    # fraction of a second of work per worker.
    task_s: float = Field(0.25, ge=0, le=60, description="seconds of work a task aims at: the "
                          "items go in chunks of about this much (at the batch's measured "
                          "seconds per item); 0: one item a task")


class DaskExecutor(Executor):
    """Batches on a dask.distributed cluster (`pip install "aga-studio[dask]"`): the shared
    object is scattered to every worker once; the items go in chunks, a task each (DaskPool).
    A worker that dies has its tasks recomputed by the scheduler elsewhere (up to its allowed
    failures; then the chunk's items go again one a task, and the item that kills its workers
    fails as `died`). The per-item timeout is not enforced here (tasks run in the workers'
    threads)."""

    Params = DaskExecutorParams
    params: DaskExecutorParams
    summary = "a dask.distributed cluster: a LocalCluster, or executor.address=tcp://HOST:PORT"

    def open(self, shared: Any, options: PoolOptions,
             setup: Callable[[Any], None] | None = None) -> WorkerPool:
        try:
            import distributed
        except ImportError:
            raise UserInputError("executor=dask: dask.distributed is not installed; install it "
                                 "with: pip install \"aga-studio[dask]\"") from None
        return DaskPool(distributed, shared, options, setup, self.params)


#: tasks in flight per worker thread: one running, one ready to start when it ends
DASK_TASKS_PER_THREAD = 2


class DaskPool(WorkerPool):
    """A batch is sent in chunks of items, one task each, submitted as earlier ones finish:
    the first chunks are one item each; then a chunk is as many items as executor.task_s
    holds at the batch's measured seconds per item, and at most a 1 / DASK_TASKS_PER_THREAD
    share of what is left per worker thread, so that the workers finish together. on_result
    and progress get each item in the caller's process when its chunk comes back: a kill of
    the run loses the chunks in flight (about 2 x task_s of work per worker thread)."""

    def __init__(self, distributed: Any, shared: Any, options: PoolOptions,
                 setup: Callable[[Any], None] | None, params: DaskExecutorParams):
        self._distributed = distributed
        self._cluster = None
        address = params.address
        if address is None:
            import dask

            # The workers as a local worker runs: glibc's malloc defaults, not the
            # MALLOC_TRIM_THRESHOLD_=65536 that dask's nanny sets so that freed memory goes back
            # to the system at once (the cases allocate and free arrays all along; one local run
            # with it set took 54.8 s of CPU for 1000 cases, against 33.9-52.7 s without:
            # docs/benchmarks.md); and no statistical profiler (a look at the task's stack every
            # 10 ms, under the GIL: ~20 % of a case), which no dashboard shows here.
            with dask.config.set({
                    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
                    "distributed.worker.profile.enabled": False}):
                self._cluster = distributed.LocalCluster(
                    n_workers=options.workers, threads_per_worker=1, processes=True,
                    host="127.0.0.1", dashboard_address=None)
            address = self._cluster.scheduler_address
        try:
            self._client = distributed.Client(address, timeout=params.connect_timeout_s)
        except (OSError, TimeoutError) as error:
            self._end_cluster()
            text = " ".join(str(error).split())
            raise UserInputError(f"executor.address: no Dask scheduler answered at {address!r} "
                                 f"within {params.connect_timeout_s:g} s ({text})") from None
        # The shared object travels as one pickled blob (dask's pickle: cloudpickle where pickle
        # cannot, all in band) that each worker unpickles once (_worker_shared): a plain copy,
        # as a forked worker's (scattered as it is, its arrays travel as out-of-band frames;
        # the cases measured slower on that copy, in a run that had the malloc setting above).
        from distributed.protocol.pickle import dumps

        blob = (uuid.uuid4().hex, dumps(shared))
        self._shared = self._client.scatter(blob, broadcast=True, hash=False)
        self._setup = setup
        self._task_s = params.task_s

    def map(self, function: Callable[[Any, Any], Any], items: Sequence[Any],
            progress: Callable[[int], None] | None = None,
            cancel: Callable[[], bool] | None = None,
            timeout_s: float = math.inf,
            on_result: Callable[[ItemResult], None] | None = None) -> list[ItemResult]:
        results: list[ItemResult | None] = [None] * len(items)
        todo = list(range(len(items)))[::-1]  # popped from the end: the items' order
        alone: list[int] = []  # items of a chunk whose workers kept dying: one a task now
        in_flight: dict[str, tuple[Any, list[int]]] = {}  # task key -> (future, indices)
        finished = self._distributed.as_completed()
        seconds, counted = 0.0, 0  # the function's time over the items that came back
        threads = max(1, sum(self._client.nthreads().values()))

        def submit() -> None:
            while (todo or alone) and len(in_flight) < DASK_TASKS_PER_THREAD * threads:
                if alone:
                    chunk = [alone.pop()]
                else:
                    size = 1 if counted == 0 else max(1, min(
                        round(self._task_s * counted / max(seconds, 1e-9)),
                        math.ceil(len(todo) / (DASK_TASKS_PER_THREAD * threads))))
                    chunk = [todo.pop() for _ in range(min(size, len(todo)))]
                future = self._client.submit(_dask_chunk, function, self._shared, self._setup,
                                             [(index, items[index]) for index in chunk],
                                             pure=False)
                in_flight[future.key] = (future, chunk)
                finished.add(future)

        def record(result: ItemResult) -> None:
            results[result.index] = result
            if on_result is not None:
                on_result(result)
            if progress is not None:
                progress(1)

        stop = False
        try:
            submit()
            for future in finished:
                _, chunk = in_flight.pop(future.key)
                try:
                    outcomes, elapsed = future.result()
                except self._distributed.KilledWorker as error:
                    if len(chunk) > 1:  # find the item that kills them: one a task
                        log.info("dask: the workers of a chunk of %d items died; its items go "
                                 "again, one a task", len(chunk))
                        alone.extend(chunk[::-1])
                        submit()
                        continue
                    why = f"dask worker died ({' '.join(str(error).split())})"
                    outcomes, elapsed = [(chunk[0], None, ItemFailure(chunk[0], "died", why))], 0.0
                except Exception as error:  # the task itself erred (a pickle)
                    outcomes, elapsed = [(index, None, _picklable(_raised(
                        index, error, "in a dask worker"))) for index in chunk], 0.0
                seconds, counted = seconds + elapsed, counted + len(outcomes)
                for index, value, failure in outcomes:
                    record(ItemResult(index, value, failure))
                    stop = stop or (failure is not None and failure.kind == "raised")
                if stop or (cancel is not None and cancel()):
                    break
                submit()
        finally:
            self._client.cancel([future for future, _ in in_flight.values()])
        return [result if result is not None else _cancelled(index)
                for index, result in enumerate(results)]

    def close(self) -> None:
        self._client.close()
        self._end_cluster()

    def _end_cluster(self) -> None:
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


_WORKER_SHARED: dict[str, Any] = {}  # this dask worker's copy of a pool's shared object


def _worker_shared(blob: tuple[str, bytes], setup: Callable[[Any], None] | None) -> Any:
    """The shared object of the pool whose blob (token, pickled bytes) this is: unpickled
    and set up once in this worker, kept for the pool's next tasks (one pool's at a time, so
    that a long-lived cluster does not keep every past run's)."""
    token, data = blob
    if token not in _WORKER_SHARED:
        from distributed.protocol.pickle import loads

        _WORKER_SHARED.clear()
        shared = loads(data)
        if setup is not None:
            setup(shared)
        _WORKER_SHARED[token] = shared
    return _WORKER_SHARED[token]


def _dask_chunk(function: Callable[[Any, Any], Any], blob: tuple[str, bytes],
                setup: Callable[[Any], None] | None, chunk: list[tuple[int, Any]]
                ) -> tuple[list[tuple[int, Any, ItemFailure | None]], float]:
    """A task: (index, value, failure) for each (index, item) of the chunk, as a local worker
    sends them, up to the first item that raises (the batch stops: the rest are cancelled); and
    the seconds the function took over them (the setup apart)."""
    where = f"in dask worker process {os.getpid()}"
    outcomes: list[tuple[int, Any, ItemFailure | None]] = []
    try:
        shared = _worker_shared(blob, setup)
    except BaseException as error:  # the chunk's first item reports it: the batch stops
        index = chunk[0][0]
        return [(index, None, _picklable(_raised(index, error, where)))], 0.0
    started = time.perf_counter()
    for index, item in chunk:
        try:
            outcomes.append((index, function(shared, item), None))
        except BaseException as error:
            outcomes.append((index, None, _picklable(_raised(index, error, where))))
            break
    return outcomes, time.perf_counter() - started
