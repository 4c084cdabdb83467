"""Sobol indices by Saltelli's estimator (SALib), as a cross-check of the chaos expansion's.

SALib samples the unit cube (its Sobol sequence, N (d + 2) points without second-order indices);
the points are mapped to the parameters' distributions by their inverse CDFs, so any independent
distribution works. Intervals are SALib's bootstrap intervals at ``confidence``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..status import Status
from .models import evaluate
from .parameters import from_unit, joint


@dataclass
class SobolResult:
    """First- and total-order indices (name -> value) with half-widths of their intervals."""

    names: list
    first: dict
    total: dict
    first_conf: dict
    total_conf: dict
    n_evaluations: int
    confidence: float
    status: str = Status.CONVERGED
    message: str = ""


def saltelli_sobol(model, params, n: int = 1024, seed: int = 0, confidence: float = 0.95) -> SobolResult:
    """Saltelli/Jansen estimates of the first- and total-order Sobol indices of ``model`` over the
    independent ``params`` from ``n`` base samples (a power of 2; n (d + 2) evaluations)."""
    from SALib.analyze import sobol as analyze
    from SALib.sample import sobol as sample

    params = list(params)
    joint(params)
    if n < 2 or n & (n - 1):
        raise ValueError(f"the base sample count n must be a power of 2, got {n}")
    names = [p.name for p in params]
    problem = {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}
    U = sample.sample(problem, n, calc_second_order=False, scramble=True, seed=seed)
    X = from_unit(params, U.T)
    y = evaluate(model, names, X)
    bad = int(np.sum(~np.isfinite(y)))
    if bad:
        nan = {k: np.nan for k in names}
        return SobolResult(names, nan, dict(nan), dict(nan), dict(nan), y.size, confidence, "failed",
                           f"{bad} of {y.size} evaluations failed; Saltelli's estimator needs all")
    s = analyze.analyze(problem, y, calc_second_order=False, conf_level=confidence, seed=seed)

    def d(key):
        return {k: float(v) for k, v in zip(names, s[key], strict=True)}

    return SobolResult(names, d("S1"), d("ST"), d("S1_conf"), d("ST_conf"), y.size, confidence, Status.CONVERGED,
                       f"Saltelli, {n} base samples, {y.size} evaluations")
