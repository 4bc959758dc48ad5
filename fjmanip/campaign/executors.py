"""Where a campaign's runs execute: local worker processes, or a Dask cluster.

Both take the runs as an iterator of ``(run_id, point)`` and keep only a bounded number in
flight, so that points are drawn as they are run; both turn a run that raises into its
failed row (:func:`~fjmanip.campaign.point.failed_row`) and go on.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import itertools
import os
import time
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

import numpy as np

from .._optional import optional_import
from ..errors import ClusterError, ParameterError
from .point import failed_row, raised_row, run_point

__all__ = [
    "DASK_BATCH_MAX",
    "DASK_BATCH_S",
    "DASK_WINDOW",
    "SCHEDULER_TIMEOUT_S",
    "iter_dask",
    "iter_local",
    "run_batch",
    "run_seed",
]

Task = tuple[int, dict[str, Any]]


def iter_local(
    tasks: Iterable[Task], args: tuple[Any, ...], workers: int
) -> Iterator[dict[str, Any]]:
    """Rows of ``tasks`` on ``workers`` local processes (inline for one).

    At most two runs per worker are in flight; the next task is taken from ``tasks`` as
    one finishes.

    A run that raises is its own failed row (:func:`failed_row`), never the campaign's
    end. A worker that dies (killed, or crashed in native code) breaks the pool: the runs
    in flight then are run again one at a time, each in a pool of its own, so the one
    that kills its worker again is the failed row and the others finish; then the rest
    go on in a new pool. Workers exit by themselves when the campaign's process is gone
    (:func:`_exit_with_parent`), so a killed campaign leaves no process behind.
    """
    scenario, seed0, keep = args
    if workers <= 1:
        for i, point in tasks:
            yield _run_one(scenario, i, point, seed0, keep)
        return
    queue = iter(tasks)
    more = True
    while more:
        suspects: list[Task] = []
        with _pool(workers) as pool:
            pending: dict[Future[dict[str, Any]], Task] = {}
            while (more or pending) and not suspects:
                while more and len(pending) < 2 * workers:  # a few in flight per worker
                    task = next(queue, None)
                    if task is None:
                        more = False
                        break
                    i, point = task
                    job = pool.submit(run_point, scenario, point, i, run_seed(seed0, i), keep)
                    pending[job] = task
                if not pending:
                    break
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for f in done:
                    i, point = pending.pop(f)
                    row = _row_of(f, point, i, run_seed(seed0, i))
                    if row is None:  # the pool broke: every run in flight is a suspect
                        suspects.append((i, point))
                    else:
                        yield row
            if suspects:
                suspects += list(pending.values())
        for i, point in sorted(suspects, key=lambda s: s[0]):  # alone, to find the culprit
            seed = run_seed(seed0, i)
            with _pool(1) as alone:
                row = _row_of(alone.submit(run_point, scenario, point, i, seed, keep),
                              point, i, seed)  # fmt: skip
            yield row if row is not None else failed_row(
                point, i, seed, "its worker process died while running it (killed, or "
                "crashed in native code); the other runs went on",
            )  # fmt: skip


@contextlib.contextmanager
def _pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """A pool of local workers, stopped at once if left by an exception.

    On Ctrl-C or a campaign stopped early (its consumer gone), the queued runs are dropped
    and the running ones' workers terminated, instead of waited for.
    """
    pool = ProcessPoolExecutor(
        max_workers=workers, initializer=_worker_start, initargs=(os.getpid(),)
    )
    try:
        yield pool
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown(wait=True)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Drop the queued runs and terminate the running ones' workers (SIGTERM, then join)."""
    workers = list((getattr(pool, "_processes", None) or {}).values())  # the executor's own
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in workers:
        proc.terminate()
    for proc in workers:
        proc.join(timeout=5)


def _worker_start(parent: int) -> None:
    """A local worker's initializer: one BLAS thread, and exit with the campaign's process.

    The processes are the parallelism: a worker's BLAS threads on top would oversubscribe
    the cores, and each run in a worker would take longer than inline
    (``python -m benchmarks campaign`` compares the two).
    """
    _one_blas_thread()
    _exit_with_parent(parent)


def _row_of(
    future: Future[dict[str, Any]], point: dict[str, Any], run_id: int, seed: int
) -> dict[str, Any] | None:
    """The finished future's row, its failed row if it raised, None if its pool broke."""
    from concurrent.futures.process import BrokenProcessPool

    try:
        return future.result()
    except BrokenProcessPool:
        return None
    except Exception as exc:  # raised in the worker: that run failed, the others go on
        return raised_row(point, run_id, seed, exc)


def _exit_with_parent(parent: int) -> None:
    """A worker's initializer: exit as soon as the campaign's process ``parent`` is gone.

    A pool worker blocks reading its task pipe, and the pipe stays open when its parent
    is killed (SIGKILL, SIGTERM), so without this it would wait forever; a daemon thread
    checks four times a second that the process that started it is still its parent and
    still alive.
    """
    import threading

    start = os.getppid()

    def alive() -> bool:
        try:
            os.kill(parent, 0)
        except ProcessLookupError:
            return False
        except PermissionError:  # pragma: no cover - exists, owned by someone else
            pass
        return True

    def watch() -> None:
        while os.getppid() == start and alive():
            time.sleep(0.25)
        os._exit(1)

    threading.Thread(target=watch, name="fjmanip-exit-with-parent", daemon=True).start()


#: Runs a Dask campaign keeps submitted at once, at least (or 16 per local worker).
DASK_WINDOW = 256
#: Wall time a Dask task aims at, s: short runs are sent several to a task, so that the
#: scheduler's cost per task is shared (a batch grows to this from the runs' own times).
DASK_BATCH_S = 0.5
#: The most runs in one Dask task.
DASK_BATCH_MAX = 64


@functools.cache
def _one_blas_thread() -> None:
    """Keep this worker process to one BLAS thread (once per process)."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1)


def run_batch(
    scenario: Any, batch: list[Task], seed0: int, keep: str | None
) -> list[dict[str, Any]]:
    """Several runs in one task (a Dask worker's): each its row, a raising one its failed row.

    Parameters
    ----------
    scenario : Scenario
        The campaign's scenario.
    batch : list of (int, dict)
        The runs: (run id, point).
    seed0 : int
        The campaign's seed (run i's seed: :func:`run_seed`).
    keep : str or None
        A folder for full results.
    """
    _one_blas_thread()
    return [_run_one(scenario, i, point, seed0, keep) for i, point in batch]


def _run_one(
    scenario: Any, i: int, point: dict[str, Any], seed0: int, keep: str | None
) -> dict[str, Any]:
    """Run ``i``'s row where it runs (inline, a Dask task); its failed row if it raises."""
    seed = run_seed(seed0, i)
    try:
        return run_point(scenario, point, i, seed, keep)
    except Exception as exc:  # the run's own failure, not the campaign's
        return raised_row(point, i, seed, exc)


def run_seed(seed0: int, i: int) -> int:
    """Run i's seed: the i-th child of ``numpy.random.SeedSequence(seed0)``, as 32 bits.

    Independent streams per run and per campaign seed (``seed0 + i`` made run i of seed 8
    reuse the noise of run i + 1 of seed 7); the same campaign seed gives the same seeds.

    Parameters
    ----------
    seed0 : int
        The campaign's seed.
    i : int
        The run's number.
    """
    child = np.random.SeedSequence(int(seed0), spawn_key=(int(i),))
    return int(child.generate_state(1, np.uint32)[0])


def iter_dask(
    tasks: Iterable[Task],
    args: tuple[Any, ...],
    workers: int,
    scheduler: str | None,
    total: int | None = None,
    batch_s: float = DASK_BATCH_S,
) -> Iterator[dict[str, Any]]:
    """Rows of ``tasks`` on a Dask cluster: ``scheduler``'s, or a local one of ``workers``.

    The scenario is sent to the workers once (``scatter``). Runs go in batches
    (:func:`run_batch`) sized from the runs' own wall times to take about ``batch_s``
    (1 to :data:`DASK_BATCH_MAX` runs); at most ``max(DASK_WINDOW, 16 x workers)`` runs
    are submitted at once and the next batch is submitted as one finishes, so that the
    points are drawn as they are run. A worker lost mid-batch has its batch run again by
    the cluster; a lost scheduler is a :class:`~fjmanip.errors.ClusterError` (the rows so
    far are kept). ``total`` is the number of tasks, where known, for messages.
    """
    distributed = optional_import("distributed", "dask")
    scenario, seed0, keep = args
    if scheduler:
        client = _connect(distributed, scheduler)
        cluster = None
    else:
        cluster = distributed.LocalCluster(
            n_workers=max(1, workers), threads_per_worker=1, processes=True,
            dashboard_address=None,
        )  # fmt: skip
        client = distributed.Client(cluster)
    finished = 0
    futures: dict[Any, list[Task]] = {}
    try:
        queue = iter(tasks)
        shared = client.scatter(scenario, broadcast=True)
        window, size, in_flight = max(DASK_WINDOW, 16 * workers), 1, 0

        def submit() -> list[Any]:
            nonlocal in_flight
            out = []
            while in_flight < window:
                batch = list(itertools.islice(queue, size))
                if not batch:
                    break
                f = client.submit(run_batch, shared, batch, seed0, keep, pure=False)
                futures[f] = batch
                in_flight += len(batch)
                out.append(f)
            return out

        running = distributed.as_completed(submit())
        for f in running:
            batch = futures.pop(f)
            in_flight -= len(batch)
            try:
                rows = f.result()
            except Exception as exc:  # the task raised in the worker: its runs failed
                if _cluster_failure(exc, comm=False):
                    raise  # the cluster's own failure (a lost scheduler), not the runs'
                rows = [raised_row(p, i, run_seed(seed0, i), exc) for i, p in batch]
            walls = [r["wall_time_s"] for r in rows if r.get("wall_time_s")]
            if walls:  # the next batches take about batch_s each
                size = int(min(DASK_BATCH_MAX, max(1, batch_s * len(walls) / sum(walls))))
            for g in submit():
                running.add(g)
            for row in rows:
                finished += 1
                yield row
    except KeyboardInterrupt:
        _quiet_dask()  # Ctrl-C: one line from the command, not the cluster's shutdown noise
        raise
    except Exception as exc:
        if not _cluster_failure(exc):
            raise
        raise ClusterError(
            scheduler or "the local cluster",
            f"it stopped answering after {finished}{'' if total is None else f' of {total}'} runs "
            f"({type(exc).__name__}: {exc}); the finished rows are kept and the campaign "
            "resumes from them when run again (check the scheduler and its workers)",
        ) from None  # fmt: skip
    finally:
        with contextlib.suppress(Exception):  # a lost scheduler cannot be closed cleanly
            if futures:  # stopped early (an interrupt, a closed generator): drop the rest
                _quiet_dask()  # the cluster's complaints about dropped work are not news
                client.cancel(list(futures))
            client.close()
            if cluster is not None:
                cluster.close()


def _cluster_failure(exc: BaseException, comm: bool = True) -> bool:
    """Whether ``exc`` is the cluster's own failure (lost scheduler, closed comm).

    With ``comm=False`` (an exception a run's future holds) an ``OSError`` is the run's own
    (a file its scenario reads), not the cluster's.
    """
    from concurrent.futures import CancelledError

    if type(exc).__module__.startswith(("distributed", "tornado", "asyncio")):
        return True
    return isinstance(exc, (CancelledError, OSError, TimeoutError) if comm else CancelledError)


def _quiet_dask() -> None:
    """Silence the cluster's loggers while it is torn down after an interrupt."""
    import logging

    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


#: Seconds a campaign waits for a Dask scheduler to answer.
SCHEDULER_TIMEOUT_S = 10.0


def _connect(distributed: Any, scheduler: str) -> Any:
    """A client of the scheduler at ``scheduler``, or a clear error naming --scheduler.

    A client whose start fails is left half-made in reference cycles (its traceback's
    frames). It is collected here, before the error is raised: left to a later garbage
    collection, its ``__del__`` may run while another client starts, inside distributed's
    class-wide, non-reentrant ``LoopRunner`` lock, and wait for that lock for ever (a
    hang seen in CI: a malformed address, then a client of another).
    """
    want = "a Dask scheduler address, tcp://HOST:PORT, that answers (--scheduler)"
    try:
        return distributed.Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT_S:g}s")
    except ValueError as exc:
        failure = ParameterError("scheduler", scheduler, f"{want}: it is malformed ({exc})")
    except (OSError, TimeoutError) as exc:
        failure = ParameterError(
            "scheduler",
            scheduler,
            f"{want}: none answered within {SCHEDULER_TIMEOUT_S:g} s ({type(exc).__name__})",
        )
    except Exception as exc:  # the client's own start-up failed (e.g. its IO loop, on a
        # loaded machine, did not start in time: a bare AssertionError from distributed)
        failure = ParameterError(
            "scheduler",
            scheduler,
            f"{want}: the Dask client could not start or none answered "
            f"({type(exc).__name__}: {exc}); check the address and that the scheduler runs",
        )
    gc.collect()  # outside the handlers, the exception and its frames gone: see above
    raise failure
