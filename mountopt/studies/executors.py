"""Where the independent pieces of a study run: serially, in a process pool, on Dask.

Sweeps, multi-starts and Pareto fronts split their work into *tasks* whose
boundaries depend only on the study (never on the executor), submit them to an
executor and collect the results in task order. The numbers are therefore the
same whether the tasks ran in this process, in a local process pool or on a
Dask cluster.

``executor`` may be

- ``None`` or ``"process"``: a :class:`concurrent.futures.ProcessPoolExecutor`
  with one worker per core, started with the ``spawn`` method (IPOPT and
  CasADi's solvers are not thread-safe, and a fresh interpreter avoids
  forking a process that holds BLAS threads); it is shut down afterwards;
- an ``int`` n: the same pool with n workers;
- ``"serial"``: every task in this process, one after the other;
- any :class:`concurrent.futures.Executor` (left running), for example
  ``distributed.Client(...).get_executor()``;
- a ``distributed.Client``: its executor is used.

Tasks are pickled to the workers, so the objects of a study (vehicles,
metrics, design problems) must be picklable; with ``spawn`` they must also be
importable by name, so define custom metric classes in a module rather than
in ``__main__`` or a notebook cell (or use ``"serial"``).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import sys
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from mountopt.errors import ExecutorError

__all__ = ["SerialExecutor", "resolve_executor", "run_tasks"]


class SerialExecutor(cf.Executor):
    """A :class:`concurrent.futures.Executor` that runs each task at submission."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        fut: cf.Future = cf.Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except Exception as err:  # noqa: BLE001 - delivered through the future
            fut.set_exception(err)
        return fut


def _process_pool(n: int | None) -> cf.Executor:
    from mountopt.interrupts import die_with_parent
    n = n or os.cpu_count() or 1
    return cf.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=die_with_parent, initargs=(os.getpid(),))


def resolve_executor(executor: Any) -> tuple[cf.Executor, bool]:
    """The executor to use and whether this call owns it (and must shut it down).

    Parameters
    ----------
    executor : None, "process", "serial", int, concurrent.futures.Executor or distributed.Client

    Returns
    -------
    (concurrent.futures.Executor, bool)
    """
    if executor is None or (isinstance(executor, str) and executor == "process"):
        return _process_pool(None), True
    if isinstance(executor, str):
        if executor == "serial":
            return SerialExecutor(), True
        raise ExecutorError(f"executor must be 'process', 'serial', a worker count, a "
                            f"concurrent.futures.Executor or a distributed.Client; got "
                            f"{executor!r}.")
    if isinstance(executor, bool):
        raise ExecutorError(f"executor: got the bool {executor!r}; use 'serial' or 'process'.")
    if isinstance(executor, int):
        if executor < 1:
            raise ExecutorError(f"executor: a worker count must be >= 1; got {executor}.")
        return (SerialExecutor(), True) if executor == 1 else (_process_pool(executor), True)
    if isinstance(executor, cf.Executor):
        return executor, False
    get = getattr(executor, "get_executor", None)       # distributed.Client
    if callable(get):
        return get(), False
    raise ExecutorError(f"executor must be 'process', 'serial', a worker count, a "
                        f"concurrent.futures.Executor or a distributed.Client; got "
                        f"{executor!r}.")


def run_tasks(fn: Callable[..., Any], tasks: Sequence[tuple], executor: Any = None, *,
              progress: bool = True, units: Sequence[int] | None = None,
              description: str = "tasks",
              on_result: Callable[[int, Any], None] | None = None) -> list[Any]:
    """Run ``fn(*task)`` for every task; results in task order.

    Parameters
    ----------
    fn : callable
        A module-level function (pickled by name to the workers).
    tasks : sequence of tuple
        The argument tuples.
    executor : see :func:`resolve_executor`
    progress : bool
        A progress bar (tqdm, on stderr) counting ``units``.
    units : sequence of int, optional
        Work units of each task for the progress bar (default 1 each), e.g.
        the points of a chain.
    description : str
        The progress bar's label.
    on_result : callable, optional
        ``on_result(task_index, result)`` in this process as each task
        completes (in completion order): studies save their results there, so
        an interrupted run keeps what it finished.

    Returns
    -------
    list
        ``fn(*tasks[i])`` for each i. An exception raised by a task is raised
        here after the pool is shut down (studies catch solver failures inside
        their tasks and return them as data).
    """
    from tqdm import tqdm

    units = list(units) if units is not None else [1] * len(tasks)
    results: list[Any] = [None] * len(tasks)
    if not tasks:
        return results
    pool, owned = resolve_executor(executor)
    bar = tqdm(total=sum(units), desc=description, disable=not progress, file=sys.stderr,
               leave=False)
    futures: dict[cf.Future, int] = {}
    try:
        if isinstance(pool, SerialExecutor):      # one at a time, each saved as it ends
            for i, t in enumerate(tasks):
                results[i] = fn(*t)
                if on_result is not None:
                    on_result(i, results[i])
                bar.update(units[i])
            return results
        futures = {pool.submit(fn, *t): i for i, t in enumerate(tasks)}
        for fut in cf.as_completed(futures):
            i = futures[fut]
            results[i] = fut.result()
            if on_result is not None:
                on_result(i, results[i])
            bar.update(units[i])
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    finally:
        bar.close()
        if owned:
            pool.shutdown(wait=True, cancel_futures=True)
    return results


def chunks(items: Iterable[Any], size: int) -> list[list[Any]]:
    """Consecutive groups of ``size`` items (the last may be shorter)."""
    items = list(items)
    size = max(1, int(size))
    return [items[i:i + size] for i in range(0, len(items), size)]
