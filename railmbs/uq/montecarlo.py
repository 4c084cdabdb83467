"""Monte Carlo and Latin hypercube estimates with confidence intervals.

Intervals (level ``confidence``): the mean by the normal approximation, mean +- z s / sqrt(n); the
standard deviation by a seeded bootstrap (percentiles of 2000 resamples, distribution-free); each
quantile by order statistics (the binomial interval, exact for independent samples). For Latin
hypercube samples these independent-sample intervals are conservative (LHS has a smaller variance).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from ..status import Status
from .models import evaluate
from .parameters import from_unit, joint

RULES = ("random", "latin_hypercube", "sobol")


@dataclass
class MonteCarloResult:
    """Sample statistics of a quantity (its unit, e.g. m/s). ``samples`` (d, n) parameter values,
    ``values`` (n,) with NaN for failed evaluations (left out of the statistics); intervals as
    (low, high) at ``confidence``; ``quantiles`` level -> (estimate, low, high)."""

    names: list
    samples: np.ndarray
    values: np.ndarray
    mean: float
    std: float
    mean_interval: tuple
    std_interval: tuple
    quantiles: dict
    confidence: float
    rule: str
    n_evaluations: int
    status: str = Status.CONVERGED
    message: str = ""
    extra: dict = field(default_factory=dict)


def unit_samples(d: int, n: int, rule: str = "random", seed: int = 0) -> np.ndarray:
    """n points (d, n) in the unit cube: ``random`` (numpy's PCG64), ``latin_hypercube`` or
    scrambled ``sobol`` (scipy.stats.qmc), reproducible from ``seed``."""
    if n < 2:
        raise ValueError(f"the number of samples n must be at least 2, got {n}")
    if rule == "random":
        return np.random.default_rng(seed).random((d, n))
    if rule == "latin_hypercube":
        return stats.qmc.LatinHypercube(d, seed=seed).random(n).T
    if rule == "sobol":
        return stats.qmc.Sobol(d, seed=seed).random(n).T
    raise ValueError(f"rule must be one of {RULES}, got {rule!r}")


def sample_statistics(values: np.ndarray, confidence: float = 0.99, levels=(0.05, 0.5, 0.95),
                      seed: int = 0) -> dict:
    """Mean, standard deviation and quantiles of the finite ``values`` with their intervals."""
    y = np.asarray(values, float)
    y = y[np.isfinite(y)]
    n = y.size
    if n < 2:
        raise ValueError(f"statistics need at least 2 finite values, got {n}")
    z = stats.norm.ppf(0.5 + confidence / 2)
    mean, std = float(y.mean()), float(y.std(ddof=1))
    half = z * std / np.sqrt(n)
    rng = np.random.default_rng(seed)
    boot = y[rng.integers(0, n, size=(2000, n))].std(axis=1, ddof=1)
    a = (1 - confidence) / 2
    ys = np.sort(y)
    quant = {}
    for q in levels:
        lo_i = int(stats.binom.ppf(a, n, q))
        hi_i = int(stats.binom.ppf(1 - a, n, q))
        quant[float(q)] = (float(np.quantile(y, q)), float(ys[max(lo_i - 1, 0)]), float(ys[min(hi_i, n - 1)]))
    return {"mean": mean, "std": std, "mean_interval": (mean - half, mean + half),
            "std_interval": (float(np.quantile(boot, a)), float(np.quantile(boot, 1 - a))), "quantiles": quant}


def monte_carlo(model, params, n: int, rule: str = "random", seed: int = 0, confidence: float = 0.99,
                levels=(0.05, 0.5, 0.95)) -> MonteCarloResult:
    """Monte Carlo (``rule="random"``) or Latin hypercube estimate of the mean, standard
    deviation and ``levels`` quantiles of ``model`` over the independent uncertain ``params``."""
    params = list(params)
    joint(params)  # checks names
    names = [p.name for p in params]
    X = from_unit(params, unit_samples(len(params), n, rule, seed))
    y = evaluate(model, names, X)
    bad = int(np.sum(~np.isfinite(y)))
    if n - bad < 2:
        return MonteCarloResult(names, X, y, np.nan, np.nan, (np.nan, np.nan), (np.nan, np.nan), {}, confidence,
                                rule, n, "failed", f"{bad} of {n} evaluations failed")
    s = sample_statistics(y, confidence, levels, seed)
    status = Status.CONVERGED if bad == 0 else Status.PARTIAL
    msg = f"{n} evaluations ({rule})" + (f"; {bad} failed and left out" if bad else "")
    return MonteCarloResult(names, X, y, s["mean"], s["std"], s["mean_interval"], s["std_interval"],
                            s["quantiles"], confidence, rule, n, status, msg)
