"""Flow-map runs of one model in worker processes.

The orbit method's monodromy matrix is 2 n + 4 independent one-period runs from perturbed states
(n = 28 on the Cooperrider truck); a :class:`FlowPool` runs them on several processes. Each worker
assembles its own copy of the model from the model's vehicle spec and route (an Exudyn system
cannot be pickled); a run depends only on the model, the start state, the duration, the speed and
the step count, so the workers' results are those of the parent's model (checked bit for bit in
tests/test_orbits.py). Workers are started with ``spawn`` (no fork of a process holding Exudyn).
"""

from __future__ import annotations

import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from .model import Model

_WORKER_MODEL: Model | None = None


def _start_worker(payload: bytes) -> None:
    global _WORKER_MODEL
    from .model import assemble

    vehicle, route, speed = pickle.loads(payload)
    _WORKER_MODEL = assemble(vehicle, speed, route=route)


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
        payload = pickle.dumps((model.vehicle, model.route, float(model.speed.v0)))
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
