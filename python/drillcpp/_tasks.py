"""Running tasks: [fn(item) for item in items] computed in parallel, in this
process (``workers=1``), in local processes (default: one per core,
concurrent.futures) or on a Dask cluster (``scheduler="tcp://HOST:PORT"`` or
a ``distributed.Client``; ``pip install 'drillcpp[dask]'``). The sweeps and
the replay of many logs run on it (run_tasks)."""
from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import re
import signal
import threading
from collections.abc import Callable, Sequence
from typing import Any

from ._ffi import DrillcppError, InvalidInputError, MissingDependencyError
from ._stream import Progress

#: A Dask scheduler must answer within this [s] (the connection and its first reply).
CONNECT_TIMEOUT_S = 10.0
#: The longest wait [s] for the next task of a batch to finish (each is one simulation or one log).
TASK_WAIT_S = 1800.0
_ADDRESS = re.compile(r"^(tcp://)?(\[[0-9A-Fa-f:.]+\]|[^/:\[\]\s]+):(\d{1,5})$")


class ClusterError(DrillcppError):
    """The Dask cluster failed a batch: its workers died, or no task finished in time."""


def _probe(address: str, timeout: float) -> None:
    """Connects to a Dask scheduler and waits for its identity, all within timeout [s]
    (distributed.Client's own timeout covers only the connection: a server that
    accepts it and never answers would hold the Client forever)."""
    import asyncio
    from distributed.comm import connect

    async def ask():
        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity"})
            return await comm.read()
        finally:
            comm.abort()

    box: dict[str, Any] = {}

    def target():  # its own thread and event loop: the caller may be running one (Jupyter)
        try:
            box["reply"] = asyncio.run(asyncio.wait_for(ask(), timeout))
        except BaseException as e:  # noqa: BLE001 - reported below
            box["error"] = e

    t = threading.Thread(target=target, name="drillcpp-dask-probe", daemon=True)
    t.start()
    t.join(timeout + 5.0)
    reply, err = box.get("reply"), box.get("error")
    if "reply" not in box and (err is None or isinstance(err, (TimeoutError, asyncio.TimeoutError))):
        raise InvalidInputError(f"the Dask scheduler at {address} accepted the connection but did not answer in "
                                f"{timeout:g} s: is it a Dask scheduler (its port, not the dashboard's), and "
                                f"not overloaded?")
    if err is not None:
        raise InvalidInputError(f"cannot reach the Dask scheduler at {address}: {_one_line(err)}")
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        raise InvalidInputError(f"{address} answered, but not as a Dask scheduler (it says "
                                f"{str(reply)[:60]!r}): give the scheduler's address tcp://HOST:PORT")


def _one_line(e: BaseException) -> str:
    text = str(e).strip()
    return f"{type(e).__name__}: {text.splitlines()[0]}" if text else type(e).__name__


def _client(scheduler: Any):
    """(a distributed.Client, whether we made it) for an address or a Client."""
    try:
        import distributed
    except ImportError:
        raise MissingDependencyError("a Dask scheduler needs dask.distributed: pip install 'drillcpp[dask]'") \
            from None
    if isinstance(scheduler, distributed.Client):
        return scheduler, False
    if not (isinstance(scheduler, str) and _ADDRESS.match(scheduler.strip())):
        raise InvalidInputError(f"scheduler {scheduler!r} is not a Dask scheduler address: give tcp://HOST:PORT "
                                f"(e.g. tcp://10.0.0.5:8786)")
    scheduler = scheduler.strip()
    _probe(scheduler, CONNECT_TIMEOUT_S)
    try:
        return distributed.Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s"), True
    except (OSError, TimeoutError) as e:
        raise InvalidInputError(f"cannot reach the Dask scheduler at {scheduler}: {e}") from None


def _dask_results(futures: list, results: list, tick: Callable[[], None], wait_s: float) -> None:
    """Fills results[i] from futures[i] as they finish, each wait bounded by wait_s [s]."""
    import distributed
    index = {f.key: i for i, f in enumerate(futures)}
    pending = set(futures)
    while pending:
        done, pending = _wait_some(pending, wait_s)
        for f in done:
            try:
                results[index[f.key]] = f.result()
            except distributed.KilledWorker as e:
                raise ClusterError(f"the Dask workers died running a task ({_one_line(e)}): a worker that "
                                   f"crashes or runs out of memory is restarted and the task retried, then "
                                   f"given up; see the workers' logs (memory limit, a core dump)") from None
            tick()


def _wait_some(pending: set, wait_s: float) -> tuple[set, set]:
    import distributed
    try:
        return distributed.wait(pending, timeout=wait_s, return_when="FIRST_COMPLETED")
    except TimeoutError:
        raise ClusterError(f"no task finished in {wait_s:g} s ({len(pending)} waiting): does the Dask cluster "
                           f"have workers, and are they alive? (the wait per task: --task-timeout)") from None


def _mp_context() -> multiprocessing.context.BaseContext:
    """fork (fast, and a script needs no __main__ guard) unless this process runs
    threads (a Dask client, a GUI): forking those is unsafe, so forkserver then."""
    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def run_tasks(fn: Callable[[Any], Any], items: Sequence[Any], scheduler: Any = None, workers: int | None = None,
              progress: Progress | None = None, wait_s: float | None = None) -> list[Any]:
    """[fn(item) for item in items], in order, computed in parallel: on the Dask
    cluster of `scheduler` (an address "tcp://HOST:PORT" or a distributed.Client),
    else in `workers` local processes (default: one per core; 1: in this process).
    fn must be a module-level function (it is pickled). progress(done, total)
    after each task. On Dask, the scheduler must answer within CONNECT_TIMEOUT_S
    and each wait for the next task is bounded by wait_s [s] (default
    TASK_WAIT_S); a timeout or workers that keep dying raise ClusterError."""
    items = list(items)
    n = len(items)
    results: list[Any] = [None] * n
    done = 0

    def tick():
        nonlocal done
        done += 1
        if progress:
            progress(done, n)

    if scheduler is not None:
        client, own = _client(scheduler)
        try:
            futures = client.map(fn, items, pure=False)
            try:
                _dask_results(futures, results, tick, TASK_WAIT_S if wait_s is None else float(wait_s))
            except BaseException:
                client.cancel(futures)
                raise
        finally:
            if own:
                client.close()
        return results
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    if workers < 1:
        raise InvalidInputError(f"workers must be >= 1, got {workers}")
    if workers == 1 or n <= 1:
        for i, item in enumerate(items):
            results[i] = fn(item)
            tick()
        return results
    pool = concurrent.futures.ProcessPoolExecutor(max_workers=min(workers, n), mp_context=_mp_context(),
                                                  initializer=_quiet_worker)
    try:
        futures = {pool.submit(fn, item): i for i, item in enumerate(items)}
        for f in concurrent.futures.as_completed(futures):
            results[futures[f]] = f.result()
            tick()
    except BaseException:  # Ctrl-C, an error: stop the workers now, without waiting for their tasks
        _stop(pool)
        raise
    pool.shutdown()
    return results


def _quiet_worker() -> None:
    """A local worker leaves Ctrl-C (SIGINT to the terminal's process group) to the
    parent, which stops the workers: no traceback from each of them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    procs = list((getattr(pool, "_processes", None) or {}).values())  # the executor's own processes
    manager = getattr(pool, "_executor_manager_thread", None)  # shutdown() forgets it: taken first
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(5.0)
    # The executor's manager thread closes its wake-up pipe as it ends. Python 3.11's
    # exit hook writes to that pipe unlocked, and an exit racing the close printed an
    # "Exception ignored ... Bad file descriptor" traceback after "interrupted":
    # wait for the thread here, so the pipe is closed (and skipped) before exit.
    if manager is not None and manager is not threading.current_thread():
        manager.join(10.0)
