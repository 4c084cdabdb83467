"""Runs of one model in worker processes.

:class:`ModelPool` maps a function of (model, task) over tasks on any executor of
:mod:`railmbs.parallel` (joblib processes, dask workers): each worker assembles the model once from
its vehicle spec, route and assembly speed and keeps it for later tasks of the same model (a few
models per worker process, the most recent ones). The run-based critical-speed searches run their
sweep start states and bisection candidates through it.

The orbit method's monodromy matrix is 2 n + 4 independent one-period runs from perturbed states
(n = 28 on the Cooperrider truck); a :class:`FlowPool` runs them on several processes. Each worker
assembles its own copy of the model from the model's vehicle spec and route (an Exudyn system
cannot be pickled); a run depends only on the model, the start state, the duration, the speed and
the step count, so the workers' results are those of the parent's model (checked bit for bit in
tests/test_orbits.py). Workers are started with ``spawn`` (no fork of a process holding Exudyn) and
end with their parent, also when it is killed (:func:`exit_with_parent`).
"""

from __future__ import annotations

import hashlib
import multiprocessing
import multiprocessing.connection
import os
import pickle
import threading
from collections import OrderedDict
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from .model import Model

_WORKER_MODEL: Model | None = None
_MODELS: OrderedDict[str, Model] = OrderedDict()  # a worker's assembled models, by payload hash
MODELS_KEPT = 2  # models a worker process keeps (each holds an Exudyn system)


def model_payload(model: Model) -> bytes:
    """What a worker needs to assemble its own copy of ``model``: vehicle spec, route and assembly
    speed, pickled (an Exudyn system cannot be)."""
    return pickle.dumps((model.vehicle, model.route, float(model.speed.v0)))


def worker_model(payload: bytes) -> Model:
    """The model of ``payload`` (see :func:`model_payload`), assembled in this process on first use
    and kept for later calls."""
    from .assemble import assemble

    key = hashlib.sha1(payload).hexdigest()
    if key in _MODELS:
        _MODELS.move_to_end(key)
        return _MODELS[key]
    vehicle, route, speed = pickle.loads(payload)
    _MODELS[key] = assemble(vehicle, speed, route=route)
    while len(_MODELS) > MODELS_KEPT:
        _MODELS.popitem(last=False)
    return _MODELS[key]


@dataclass(frozen=True)
class ModelTask:
    """``fn(model, *args)`` on the worker's copy of the model of ``payload`` (picklable; ``fn`` must
    be a module-level function)."""

    payload: bytes
    fn: Callable

    def __call__(self, args: tuple):
        return self.fn(worker_model(self.payload), *args)


class ModelPool:
    """An executor of :mod:`railmbs.parallel` (``executor``, ``workers``, ``scheduler`` as in
    :func:`~railmbs.parallel.open_executor`) whose tasks run on worker copies of ``model``. The
    workers' results are those of the parent's model for the same inputs (same assembly; tested
    bit for bit). Close it (or use it as a context manager)."""

    def __init__(self, model: Model, executor="local", workers: int = 2, scheduler: str | None = None):
        from ..parallel import open_executor

        self.payload = model_payload(model)
        self.executor = open_executor(executor, workers, scheduler)

    @property
    def slots(self) -> int:
        """Tasks that run at once."""
        return self.executor.slots

    def map(self, fn: Callable, tasks: list[tuple]) -> list:
        """``[fn(model, *task) for task in tasks]`` on the workers' models, in order."""
        return self.executor.map(ModelTask(self.payload, fn), tasks)

    def close(self) -> None:
        self.executor.close()

    def __enter__(self) -> ModelPool:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def exit_with_parent() -> None:
    """In a spawned worker: end this process as soon as its parent process ends, however it ends.
    A parent killed by a signal (SIGTERM, SIGKILL) never shuts its pool down, and the workers, blocked
    on a task queue they hold open themselves, would run on for ever; the parent's sentinel (a pipe
    whose writing end only the parent holds) becomes readable when it dies."""
    parent = multiprocessing.parent_process()
    if parent is None:
        return

    def watch() -> None:
        multiprocessing.connection.wait([parent.sentinel])
        os._exit(1)

    threading.Thread(target=watch, name="railmbs-exit-with-parent", daemon=True).start()


def _start_worker(payload: bytes) -> None:
    global _WORKER_MODEL
    exit_with_parent()
    _WORKER_MODEL = worker_model(payload)


def _run(task: tuple) -> tuple[np.ndarray, str, str]:
    from .flow import flow

    state, t_end, speed, steps, solver = task
    res = flow(_WORKER_MODEL, state, t_end, speed, steps, solver)
    return res.state, res.status, res.message


class FlowPool:
    """``workers`` processes (at least 2), each with its own copy of ``model``, for
    :meth:`run_many`. Close it (or use it as a context manager) to stop the processes."""

    def __init__(self, model: Model, workers: int):
        if not (isinstance(workers, int) and workers >= 2):
            raise ValueError(f"a flow pool needs workers >= 2 processes, got {workers!r}")
        payload = model_payload(model)
        self.workers = workers
        self._pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                                         initializer=_start_worker, initargs=(payload,))

    def run_many(self, tasks: list[tuple]) -> list[tuple[np.ndarray, str, str]]:
        """(end state, status, message) of each task (state, t_end s, speed m/s, steps, solver), in
        order; see :func:`railmbs.engine.flow.flow`."""
        chunk = max(1, len(tasks) // (4 * self.workers))
        return list(self._pool.map(_run, tasks, chunksize=chunk))

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self) -> FlowPool:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
