"""Executors shared by the study runner and by the searches that run several simulations at once.

One choice, one argument: ``"serial"`` (this process), ``"local"`` (joblib worker processes on this
machine), ``"dask"`` (a ``dask.distributed`` cluster: a new ``LocalCluster`` of ``workers``
processes, or the scheduler at ``scheduler``), or a ``dask.distributed.Client`` passed in.
:func:`open_executor` turns it into an :class:`Executor` with an ordered :meth:`~Executor.map` and an
unordered :meth:`~Executor.imap_unordered`; the functions mapped must be importable module-level
functions (they run in other processes).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field

EXECUTORS = ("serial", "local", "dask")


@dataclass
class Executor:
    """An opened executor: ``kind`` (serial, local or dask), ``slots`` (tasks that run at once).
    Close it (or use it as a context manager) to stop what it started."""

    kind: str
    slots: int
    client: object = None
    _close: Callable[[], None] = field(default=lambda: None, repr=False)

    def map(self, fn: Callable, items: Iterable) -> list:
        """``[fn(item) for item in items]``, computed in parallel; an exception of a task is raised."""
        items = list(items)
        if self.kind == "serial" or len(items) <= 1:
            return [fn(x) for x in items]
        if self.kind == "local":
            from joblib import Parallel, delayed

            return list(Parallel(n_jobs=self.slots)(delayed(fn)(x) for x in items))
        futures = self.client.map(fn, items, pure=False)
        return self.client.gather(futures)

    def imap_unordered(self, fn: Callable, items: Iterable) -> Iterator[tuple[int, bool, object]]:
        """(index, ok, result) of each task as it finishes; ``ok`` False: ``result`` is the
        exception the task (or a lost dask worker) raised. Local tasks must not raise."""
        items = list(items)
        if self.kind == "serial":
            for i, x in enumerate(items):
                yield i, True, fn(x)
            return
        if self.kind == "local":
            from joblib import Parallel, delayed

            gen = Parallel(n_jobs=self.slots, return_as="generator_unordered")(
                delayed(_indexed)(fn, i, x) for i, x in enumerate(items))
            for i, res in gen:
                yield i, True, res
            return
        from distributed import as_completed

        futures = [self.client.submit(_indexed, fn, i, x, pure=False) for i, x in enumerate(items)]
        index = {f.key: i for i, f in enumerate(futures)}
        for fut in as_completed(futures):
            i = index[fut.key]
            try:
                res = fut.result()[1]
            except Exception as exc:  # noqa: BLE001 - e.g. a worker lost: reported, not raised
                yield i, False, exc
                continue
            yield i, True, res

    def close(self) -> None:
        self._close()

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _indexed(fn: Callable, i: int, x) -> tuple[int, object]:
    return i, fn(x)


#: seconds to wait for a dask scheduler before giving up (the default of ``connect_timeout``)
CONNECT_TIMEOUT = 10.0


class SchedulerUnreachable(ConnectionError):
    """The dask scheduler at the given address did not answer (or the address is malformed)."""


def connect(scheduler: str, connect_timeout: float = CONNECT_TIMEOUT):
    """A ``dask.distributed.Client`` of the scheduler at ``scheduler`` (e.g. ``tcp://host:8786``);
    raises :class:`SchedulerUnreachable` with a one-line message when the address is malformed or
    nothing answers within ``connect_timeout`` (s)."""
    if not (isinstance(connect_timeout, int | float) and connect_timeout > 0):
        raise ValueError(f"connect_timeout must be positive (s), got {connect_timeout!r}")
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - dask is an optional dependency
        raise ValueError("a dask scheduler needs dask.distributed: pip install 'railmbs[dask]'") from None
    try:
        return Client(scheduler, timeout=connect_timeout)
    except (OSError, ValueError, TypeError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise SchedulerUnreachable(f"no dask scheduler at {scheduler!r} within {connect_timeout:g} s "
                                   f"(addresses look like tcp://host:8786): {first}") from None


def open_executor(executor="local", workers: int = 1, scheduler: str | None = None,
                  connect_timeout: float = CONNECT_TIMEOUT) -> Executor:
    """The :class:`Executor` of a choice (see the module docstring); ``workers`` (>= 1) is the number
    of local processes or of a new LocalCluster's workers; ``"local"`` with one worker is serial;
    ``connect_timeout`` (s): how long to wait for the scheduler at ``scheduler`` (see :func:`connect`)."""
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers must be an integer of at least 1, got {workers!r}")
    if executor == "serial" or (executor == "local" and workers == 1):
        return Executor("serial", 1)
    if executor == "local":
        return Executor("local", workers)
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - dask is an optional dependency
        raise ValueError("executor='dask' needs dask.distributed: pip install 'railmbs[dask]'") from None
    if isinstance(executor, Client):
        return Executor("dask", max(1, sum(executor.nthreads().values())), executor)
    if executor != "dask":
        raise ValueError(f"executor must be one of {EXECUTORS} or a dask.distributed.Client, got {executor!r}")
    if scheduler:
        client = connect(scheduler, connect_timeout)
        return Executor("dask", max(1, sum(client.nthreads().values())), client, client.close)
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)

    def close():
        client.close()
        cluster.close()

    return Executor("dask", workers, client, close)
