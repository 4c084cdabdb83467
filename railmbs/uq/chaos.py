"""Generalised polynomial chaos (chaospy): an orthonormal expansion in the uncertain parameters,
fitted by pseudo-spectral projection on a Gaussian quadrature (``method="projection"``) or by
point collocation (least squares on ``oversampling`` times as many Latin hypercube points as terms,
``method="collocation"``). Mean, standard deviation and the first- and total-order Sobol indices
follow from the coefficients; :func:`chaos_with_convergence` raises the order until the mean and
standard deviation stop changing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..status import Status
from .models import evaluate
from .montecarlo import unit_samples
from .parameters import from_unit, joint

METHODS = ("projection", "collocation")


@dataclass
class ChaosResult:
    """A fitted expansion of a quantity (its unit, e.g. m/s) in ``names``: ``mean``, ``std``,
    ``sobol_first`` and ``sobol_total`` (name -> index), from ``n_evaluations`` model evaluations at
    ``nodes`` (d, n) with ``values``; ``history``: (order, evaluations, mean, std) of a convergence
    run."""

    names: list
    parameters: tuple
    order: int
    method: str
    expansion: object
    distribution: object
    mean: float
    std: float
    sobol_first: dict
    sobol_total: dict
    nodes: np.ndarray
    values: np.ndarray
    n_evaluations: int
    status: str = Status.CONVERGED
    message: str = ""
    history: list = field(default_factory=list)

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """The surrogate at parameter values X (d, n)."""
        return np.asarray(self.expansion(*np.atleast_2d(X)), float)

    def sample(self, n: int = 100_000, seed: int = 0) -> np.ndarray:
        """n values of the surrogate at random parameter samples (for its PDF and quantiles)."""
        return self(from_unit(self.parameters, unit_samples(len(self.names), n, "random", seed)))


def _nodes(params, dist, order: int, method: str, oversampling: float, seed: int, n_terms: int):
    import chaospy as cp

    if method == "projection":
        return cp.generate_quadrature(order, dist, rule="gaussian")
    n = int(np.ceil(oversampling * n_terms))
    return from_unit(params, unit_samples(len(params), n, "latin_hypercube", seed)), None


def polynomial_chaos(model, params, order: int, method: str = "projection", oversampling: float = 2.0,
                     seed: int = 0) -> ChaosResult:
    """Expansion of total degree ``order`` of ``model`` over the independent ``params``.

    ``projection``: Gaussian quadrature of ``order + 1`` points per parameter (tensor grid);
    ``collocation``: least squares on ``oversampling`` times the number of terms (Latin
    hypercube points from ``seed``). An expansion is only fitted on finite values: with failed
    evaluations, projection fails and collocation drops them (status ``partial``)."""
    import chaospy as cp

    params = list(params)
    if order < 1:
        raise ValueError(f"the chaos order must be at least 1, got {order}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if method == "collocation" and oversampling < 1:
        raise ValueError(f"oversampling must be at least 1 (samples per expansion term), got {oversampling}")
    dist = joint(params)
    names = [p.name for p in params]
    expansion = cp.generate_expansion(order, dist, normed=True)
    nodes, weights = _nodes(params, dist, order, method, oversampling, seed, len(expansion))
    nodes = np.atleast_2d(nodes)
    y = evaluate(model, names, nodes)
    ok = np.isfinite(y)
    status, msg = Status.CONVERGED, f"order {order} {method}, {y.size} evaluations"
    if not ok.all():
        if method == "projection" or ok.sum() < len(expansion):
            nan = {n: np.nan for n in names}
            return ChaosResult(names, tuple(params), order, method, None, dist, np.nan, np.nan, nan, dict(nan),
                               nodes, y, y.size, "failed",
                               f"{int((~ok).sum())} of {y.size} evaluations failed; {method} cannot fit")
        status, msg = Status.PARTIAL, msg + f"; {int((~ok).sum())} failed and left out"
    if method == "projection":
        poly = cp.fit_quadrature(expansion, nodes, weights, y)
    else:
        poly = cp.fit_regression(expansion, nodes[:, ok], y[ok])
    mean, std = float(cp.E(poly, dist)), float(cp.Std(poly, dist))
    if len(names) > 1:
        s1, st = np.atleast_1d(cp.Sens_m(poly, dist)), np.atleast_1d(cp.Sens_t(poly, dist))
    else:
        s1 = st = np.ones(1)
    return ChaosResult(names, tuple(params), order, method, poly, dist, mean, std,
                       dict(zip(names, map(float, s1), strict=True)), dict(zip(names, map(float, st), strict=True)),
                       nodes, y, y.size, status, msg)


def chaos_with_convergence(model, params, orders=range(1, 9), tol: float = 1e-3, method: str = "projection",
                           oversampling: float = 2.0, seed: int = 0) -> ChaosResult:
    """Raise the order through ``orders`` until the mean and the standard deviation change by
    less than ``tol`` (relative to the standard deviation, i.e. in units of the spread) from one
    order to the next; returns the last expansion with the ``history`` and the total number of
    evaluations. Not converged within ``orders``: status ``not_converged``."""
    history, last, total = [], None, 0
    for order in orders:
        res = polynomial_chaos(model, params, order, method, oversampling, seed)
        total += res.n_evaluations
        history.append((order, res.n_evaluations, res.mean, res.std))
        if res.status == "failed":
            res.history, res.n_evaluations = history, total
            return res
        if last is not None:
            scale = max(abs(res.std), 1e-300)
            if abs(res.mean - last.mean) / scale < tol and abs(res.std - last.std) / scale < tol:
                res.history, res.n_evaluations = history, total
                res.message += f"; converged at order {order} (tol {tol:g} of the std), {total} evaluations in all"
                return res
        last = res
    last.history, last.n_evaluations = history, total
    last.status = "not_converged"
    last.message += f"; mean/std still changing by more than {tol:g} of the std at order {history[-1][0]}"
    return last


def surrogate_minimum(chaos: ChaosResult, params, starts: int = 9) -> tuple[float, dict]:
    """Minimum of the surrogate over the parameters' ranges (:attr:`UncertainParameter.bounds`),
    by bounded L-BFGS-B from a grid of ``starts`` points per parameter; (value, parameters)."""
    from scipy.optimize import minimize

    params = list(params)
    bounds = [p.bounds for p in params]
    grids = np.meshgrid(*[np.linspace(lo, hi, starts) for lo, hi in bounds], indexing="ij")
    X = np.vstack([g.ravel() for g in grids])
    y = chaos(X)
    best = None
    for j in np.argsort(y)[:3]:
        r = minimize(lambda x: float(chaos(x[:, None])[0]), X[:, j], bounds=bounds, method="L-BFGS-B")
        if best is None or r.fun < best.fun:
            best = r
    return float(best.fun), {p.name: float(v) for p, v in zip(params, best.x, strict=True)}
