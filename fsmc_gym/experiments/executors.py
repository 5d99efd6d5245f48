"""Where independent jobs run: a local process pool (the default, embedded, nothing to start) or Ray
tasks (issue 11 item 3), behind one interface.

An :class:`Executor` maps a module-level function over argument tuples:

* :meth:`Executor.imap_unordered` yields each result as its job finishes (the leaderboard stores a
  scenario's cells as they come, so a stopped run resumes from the cells on disk);
* :meth:`Executor.map` returns the results in the order of the jobs (training seeds, tuning trials).

The jobs of this project are independent by construction: a leaderboard job is one scenario's
(agent, seed) cells, a tuning trial one set of gains over the validation suite, a training job one
training seed. A job's result depends only on its arguments (seeded episodes, one torch thread), so
where it runs changes nothing but the timing columns.

:class:`LocalExecutor` is a pool of at most ``workers`` spawned processes (in this process when
``workers <= 1``); with the leaderboard's ``initializer`` (:func:`~.leaderboard.jobs.worker_init`)
its workers ignore SIGINT and die with their parent. :class:`RayExecutor` submits each job as a Ray
task (``ray.remote``, one CPU each) to the cluster at ``address`` (``--ray-address``, else the
``RAY_ADDRESS`` environment variable); with neither, a local Ray of ``num_cpus`` CPUs starts and is
shut down by :meth:`close`. A Ray it did not start (a cluster, or one the caller initialized) is
left running. Ray is an optional dependency (the ``cluster`` extra): it is imported only when a Ray
executor is used.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from typing import Any, Callable, Iterable, Iterator, Sequence

__all__ = ["EXECUTORS", "Executor", "LocalExecutor", "RayExecutor", "make_executor", "ray_address"]

EXECUTORS = ("local", "ray")
"""The ``--executor`` choices."""
LOCAL_RAY_CPUS = 2
"""CPUs of the local Ray started when no address is given (this project's reference machine has two)."""


class Executor:
    """Runs ``fn(*args)`` for each argument tuple (module docstring); a context manager (:meth:`close`)."""

    name = "executor"

    def imap_unordered(self, fn: Callable, jobs: Iterable[Sequence]) -> Iterator[Any]:
        raise NotImplementedError

    def map(self, fn: Callable, jobs: Iterable[Sequence]) -> list:
        """The results in the order of ``jobs``."""
        indexed = [(i, fn, tuple(args)) for i, args in enumerate(jobs)]
        out: dict[int, Any] = dict(self.imap_unordered(_indexed_call, indexed))
        return [out[i] for i in range(len(indexed))]

    def close(self) -> None: ...

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _indexed_call(i: int, fn: Callable, args: tuple) -> tuple[int, Any]:
    return i, fn(*args)


class LocalExecutor(Executor):
    """At most ``workers`` spawned processes (``initializer(*initargs)`` at each start); in this
    process when ``workers <= 1`` or there is one job. Stopping early (an error, a
    :class:`KeyboardInterrupt`, the generator closed) cancels the queued jobs and ends the workers."""

    name = "local"

    def __init__(self, workers: int = 1, initializer: Callable | None = None, initargs: tuple = ()) -> None:
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self.workers, self.initializer, self.initargs = workers, initializer, initargs

    def imap_unordered(self, fn: Callable, jobs: Iterable[Sequence]) -> Iterator[Any]:
        jobs = [tuple(a) for a in jobs]
        if self.workers <= 1 or len(jobs) <= 1:
            for args in jobs:
                yield fn(*args)
            return
        pool = ProcessPoolExecutor(max_workers=min(self.workers, len(jobs)), mp_context=get_context("spawn"),
                                   initializer=self.initializer, initargs=self.initargs)
        finished = False
        try:
            futures = [pool.submit(fn, *args) for args in jobs]
            for fut in as_completed(futures):
                yield fut.result()
            finished = True
        finally:
            if finished:
                pool.shutdown(wait=True)
            else:
                stop_pool(pool)


def stop_pool(pool: ProcessPoolExecutor, grace: float = 3.0) -> None:
    """Cancel the queued jobs and end the running workers now (SIGTERM, then SIGKILL after ``grace`` s)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # no public handle in Python < 3.14
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.terminate()
    deadline = time.monotonic() + grace
    for p in processes:
        p.join(max(0.0, deadline - time.monotonic()))
        if p.is_alive():
            p.kill()
            p.join(1.0)


def ray_address(address: str | None = None) -> str | None:
    """``address``, else ``$RAY_ADDRESS``, else ``None`` (start a local Ray)."""
    return address or os.environ.get("RAY_ADDRESS") or None


class RayExecutor(Executor):
    """Each job a Ray task of one CPU (module docstring). ``address``: a cluster to join (``"auto"``,
    ``"HEAD:6379"``, ``"ray://HEAD:10001"``); ``None``: ``$RAY_ADDRESS`` or a local Ray of ``num_cpus``.

    On a cluster of several machines, the jobs' output folders (the leaderboard's ``cells/``, the
    training runs, the tuning storage's SQLite file) must be on a file system every node mounts at
    the same path (docs/cluster.md)."""

    name = "ray"

    def __init__(self, address: str | None = None, num_cpus: int = LOCAL_RAY_CPUS) -> None:
        try:
            # Deferred on purpose: ray is the optional `cluster` extra and takes seconds to import.
            import ray
        except ImportError:
            raise RuntimeError("--executor ray needs the ray package: pip install 'fsmc-gym[cluster]'") from None
        self.ray, self.started = ray, False
        self.address = ray_address(address)
        if not ray.is_initialized():
            if self.address:
                ray.init(address=self.address, log_to_driver=False)
            else:
                ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
            self.started = True
        self._remote: dict = {}

    def _task(self, fn: Callable):
        if fn not in self._remote:
            self._remote[fn] = self.ray.remote(num_cpus=1, max_retries=0)(fn)
        return self._remote[fn]

    def imap_unordered(self, fn: Callable, jobs: Iterable[Sequence]) -> Iterator[Any]:
        task = self._task(fn)
        pending = [task.remote(*args) for args in jobs]
        try:
            while pending:
                done, pending = self.ray.wait(pending, num_returns=1)
                yield self.ray.get(done[0])
        finally:
            for ref in pending:  # stopped early: the queued and running tasks are cancelled
                self.ray.cancel(ref, force=True)

    def close(self) -> None:
        if self.started and self.ray.is_initialized():
            self.ray.shutdown()
        self.started = False


def make_executor(kind: str = "local", workers: int = 1, address: str | None = None,
                  initializer: Callable | None = None, initargs: tuple = ()) -> Executor:
    """The ``--executor`` ``kind``: ``local`` (``workers`` processes) or ``ray`` (``address``, module docstring)."""
    if kind == "local":
        if address:
            raise ValueError(f"--ray-address {address!r} needs --executor ray")
        return LocalExecutor(workers, initializer, initargs)
    if kind == "ray":
        return RayExecutor(address)
    raise ValueError(f"--executor {kind!r}: choose one of {list(EXECUTORS)}")
