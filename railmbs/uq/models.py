"""Models a UQ method evaluates: the map from parameter values to one scalar quantity of interest.

* :class:`FunctionModel`: any Python function ``f(**params) -> float`` (a closed form, a scalar of
  a run); evaluated in this process.
* :class:`CriticalSpeedModel`: the linear or nonlinear critical speed of a library vehicle (or
  ``FILE.py:NAME``) on a track by one search method. Each evaluation is a point of the study layer
  (:func:`railmbs.study.run_points`): run serially, with joblib or on a dask cluster, and stored
  under ``store`` the moment it finishes, so a killed UQ run resumes with only the missing
  evaluations.

A failed evaluation (or one without a converged critical speed) is NaN; the UQ methods count them
and say so in their result's status and message.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..status import Status
from .parameters import UncertaintyError

QUANTITIES = {"v_nonlinear": "v_nonlinear_m_s", "v_linear": "v_linear_m_s"}


@dataclass
class FunctionModel:
    """``function(**fixed, **params) -> float``; ``name`` for reports."""

    function: Callable[..., float]
    fixed: dict = field(default_factory=dict)
    name: str = ""

    def evaluate_many(self, samples: Sequence[dict]) -> np.ndarray:
        return np.array([float(self.function(**self.fixed, **s)) for s in samples])


@dataclass
class CriticalSpeedModel:
    """Critical speed of ``target`` on ``track`` by ``method`` with study ``options`` (name ->
    value, :class:`railmbs.study.StudyPoint`) and fixed builder ``params``; ``quantity``
    ``"v_nonlinear"`` or ``"v_linear"`` (m/s). Evaluations are stored under ``store`` (a directory;
    None: a temporary one per call), run by ``executor`` (``"serial"``, ``"local"``, ``"dask"``
    or a ``dask.distributed.Client``) with ``workers`` processes."""

    target: str
    track: str = "straight"
    method: str = "continuation"
    options: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    quantity: str = "v_nonlinear"
    store: str | Path | None = None
    executor: object = "local"
    workers: int = 1
    scheduler: str | None = None
    progress: Callable | None = None
    evaluated: dict = field(default_factory=dict, repr=False)  # key -> stored row, every call so far

    def __post_init__(self) -> None:
        if self.quantity not in QUANTITIES:
            raise UncertaintyError(f"quantity must be one of {sorted(QUANTITIES)} (m/s), got {self.quantity!r}")

    @property
    def rows(self) -> list:
        """The stored row of every evaluation so far (all calls, in the order first evaluated)."""
        return list(self.evaluated.values())

    def value(self, row: dict) -> float:
        """The quantity (m/s) of a stored row; NaN for a failed evaluation, or for v_n without a
        converged search."""
        ok = row["status"] == Status.CONVERGED or self.quantity == "v_linear"
        v = float(row.get(QUANTITIES[self.quantity], math.nan))
        return v if ok and math.isfinite(v) else math.nan

    @property
    def name(self) -> str:
        return f"{self.quantity} of {self.target} on {self.track} ({self.method})"

    def points(self, samples: Sequence[dict]):
        from ..study import StudyPoint, VehicleCase, spec

        spec._check_options(dict(self.options), "UQ model options")
        veh = VehicleCase(self.target, params=tuple(self.params.items()))
        opts = tuple(sorted(self.options.items()))
        return [StudyPoint(veh, tuple(sorted((k, float(v)) for k, v in s.items())), self.track, self.method, opts)
                for s in samples]

    def evaluate_many(self, samples: Sequence[dict]) -> np.ndarray:
        import tempfile

        from ..study import PointStore, run_points

        points = self.points(samples)
        tmp = None
        if self.store is None:
            tmp = tempfile.TemporaryDirectory(prefix="railmbs-uq-")
            root = tmp.name
        else:
            root = self.store
        try:
            store = PointStore(root)
            lost = run_points(points, store, self.executor, self.workers, self.scheduler, self.progress)[3]
            # a lost evaluation (its worker died) is a failed one here, and is not stored: a restart computes it
            rows = [p.describe() | {"status": "failed", "message": f"lost: {lost[p.key]}"} if p.key in lost
                    else store.get(p.key) for p in points]
        finally:
            if tmp is not None:
                tmp.cleanup()
        for p, r in zip(points, rows, strict=True):
            self.evaluated.setdefault(p.key, r)
        return np.array([self.value(r) for r in rows])


def evaluate(model, names: Sequence[str], X: np.ndarray) -> np.ndarray:
    """Values (n,) of ``model`` at the columns of ``X`` (d, n) for the parameters ``names``; a plain
    callable is treated as ``f(**params)``."""
    X = np.atleast_2d(np.asarray(X, float))
    samples = [{n: float(X[i, j]) for i, n in enumerate(names)} for j in range(X.shape[1])]
    if not hasattr(model, "evaluate_many"):
        model = FunctionModel(model)
    y = np.asarray(model.evaluate_many(samples), float)
    if y.shape != (X.shape[1],):
        raise UncertaintyError(f"the model returned {y.shape} values for {X.shape[1]} samples")
    return y
