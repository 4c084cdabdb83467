"""The dominant Floquet multipliers of an orbit without the whole monodromy matrix (the Newton-Picard
splitting of Lust, Roose, Spence & Champneys, SIAM J. Sci. Comput. 19, 1998).

Only a few multipliers of a hunting orbit lie near the unit circle; the rest belong to contact and
suspension modes damped within a fraction of a period (measured on the Cooperrider truck's
flange-contact orbit at 60 m/s: 5 of its 28 multipliers have |mu| > 0.5, trivial included; 16 are below
1e-3). Those few decide stability, folds, period doublings and Neimark-Sacker points. Here they come
from the projection of the monodromy operator M onto its dominant invariant subspace, found by
subspace iteration on directional derivatives of the flow (each a pair of one-period runs, central
differences as the full matrix's columns), so the cost per orbit is 2 m runs for a subspace of m
vectors instead of 2 n for the full matrix.

The basis (scaled coordinates, orthonormal) always holds the flow direction f first: M f = f for the
exact map, so with V = [f, Q] the multipliers other than the trivial one are the eigenvalues of
Q^T M Q (the block below f of the projected matrix), and the trivial one is f^T M f. Accuracy checks
reported with the result: the invariance residual |M V - V S| / |S|, the largest Ritz value kept out
(the first discarded one, which must lie below the threshold rho: otherwise the subspace grows) and
the trivial multiplier.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: invariance residual of the whole subspace (margin included) below which it counts as found
WHOLE_TOL = 0.05


@dataclass
class DominantSubspace:
    """The dominant invariant subspace of the monodromy operator at one orbit.

    ``basis``: n x m orthonormal columns in scaled coordinates (z / scale), the flow direction first;
    ``S``: m x m projected monodromy matrix basis^T M basis; ``multipliers``: the nontrivial Ritz
    values (eigenvalues of S without its first row and column), largest modulus first;
    ``trivial``: f^T M f for the unit flow direction f; ``residual``: the largest relative residual
    of the Ritz pairs above ``rho`` (what the multipliers reported rest on); ``invariance``:
    |M V - V S|_F / |S|_F of the whole subspace, margin included;
    ``discarded``: modulus of the largest Ritz value at or below ``rho`` (nan when every Ritz value
    lies above it); ``kink``: largest difference of a forward and a backward difference column,
    relative to |S|_2; ``iterations``: subspace iterations made; ``runs``: one-period runs they took;
    ``image``: M basis (n x m, scaled), the monodromy operator applied to the returned basis."""

    basis: np.ndarray
    S: np.ndarray
    multipliers: np.ndarray
    trivial: complex
    residual: float
    invariance: float
    discarded: float
    kink: float
    iterations: int
    runs: int
    rho: float
    image: np.ndarray | None = None

    @property
    def size(self) -> int:
        return int(self.basis.shape[1])

    @property
    def dominant(self) -> np.ndarray:
        """The nontrivial multipliers with modulus above ``rho``."""
        return self.multipliers[np.abs(self.multipliers) > self.rho]

    def monodromy(self) -> np.ndarray:
        """The rank-m approximation basis S basis^T of the scaled monodromy matrix (its complement, the
        multipliers below rho, is dropped: the Picard part of the Newton-Picard splitting)."""
        return self.basis @ self.S @ self.basis.T

    def updated(self, model: np.ndarray) -> np.ndarray:
        """``model`` (an n x n scaled monodromy matrix of an earlier orbit) with its action on the
        subspace replaced by this orbit's: model + (M V - model V) V^T, so it maps the basis V as M
        does and the complement as before (the complement's multipliers belong to strongly damped
        contact and suspension modes that change slowly along a branch; Picard's choice is zero)."""
        V, W = self.basis, self.image
        return model + (W - model @ V) @ V.T

    def checks(self) -> dict:
        return {"subspace_size": self.size, "ritz_residual": float(self.residual),
                "invariance_residual": float(self.invariance),
                "first_discarded_ritz": float(self.discarded), "trivial_multiplier": [float(self.trivial.real),
                                                                                      float(self.trivial.imag)],
                "iterations": self.iterations, "runs": self.runs}


def orthonormal_with(f: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Orthonormal columns [f / |f|, ...] spanning f and the columns of X (columns of X that are
    numerically in the span of the others are dropped)."""
    q = [f / np.linalg.norm(f)]
    for x in X.T:
        v = x.copy()
        for _ in range(2):  # twice is enough (Kahan)
            for b in q:
                v -= (b @ v) * b
        nv = np.linalg.norm(v)
        if nv > 1e-10 * max(np.linalg.norm(x), 1e-300):
            q.append(v / nv)
    return np.column_stack(q)


def _ritz(V: np.ndarray, W: np.ndarray, rho: float):
    """S = V^T W; the nontrivial Ritz values (eigenvalues of the block below the first row and column)
    sorted by modulus; the trivial one; and the largest relative residual of the Ritz pairs above
    ``rho``, |(I - f f^T)(M Q y - theta Q y)| / |theta| (the part along f is allowed: the subspace is
    invariant modulo the flow direction)."""
    S = V.T @ W
    if S.shape[0] == 1:
        return S, np.zeros(0, complex), complex(S[0, 0]), 0.0
    mu, Y = np.linalg.eig(S[1:, 1:])
    order = np.argsort(-np.abs(mu), kind="stable")
    mu, Y = mu[order], Y[:, order]
    f, Q = V[:, 0], V[:, 1:]
    worst = 0.0
    for theta, y in zip(mu, Y.T, strict=True):
        if abs(theta) <= rho:
            break
        r = W[:, 1:] @ y - theta * (Q @ y)
        r = r - f * (f @ r)
        worst = max(worst, float(np.linalg.norm(r) / (abs(theta) * np.linalg.norm(Q @ y))))
    return S, mu, complex(S[0, 0]), worst


def dominant_subspace(apply, f: np.ndarray, start: np.ndarray, rho: float = 0.5, margin: int = 2,
                      tol: float = 1e-3, max_iter: int = 8, max_size: int | None = None,
                      seed: int = 0) -> DominantSubspace:
    """Subspace iteration for the invariant subspace of the multipliers with |mu| > ``rho``.

    ``apply(X)`` returns (M X, kink, runs) for the columns of X (scaled coordinates); ``f``: the flow
    direction at the section (scaled); ``start``: n x k starting columns (e.g. the basis of the orbit
    before on the branch; f is put first; fewer than 2 + 2 ``margin`` columns are filled up with
    seeded random directions). The subspace keeps at least ``margin`` nontrivial Ritz values at or
    below ``rho``, and grows by random directions when fewer are left; iterations stop when every
    Ritz pair above ``rho`` has a relative residual below ``tol`` and the margin holds, after at most
    ``max_iter``, and the whole subspace's invariance residual is below :data:`WHOLE_TOL` (or ten
    times ``tol``; the margin's Ritz values converge more slowly, and are not used). ``max_size``: at
    most that many columns (default n)."""
    n = f.size
    max_size = n if max_size is None else min(int(max_size), n)
    rng = np.random.default_rng(seed)
    V = orthonormal_with(f, start)
    low_size = min(max_size, 2 + 2 * margin)
    if V.shape[1] < low_size:
        V = orthonormal_with(f, np.column_stack([V[:, 1:], rng.standard_normal((n, low_size - V.shape[1]))]))
    runs, it = 0, 0
    while True:
        it += 1
        W, kink, r = apply(V)
        runs += r
        S, mu, trivial, worst = _ritz(V, W, rho)
        residual = float(np.linalg.norm(W - V @ S) / max(np.linalg.norm(S), 1e-300))
        above = int(np.sum(np.abs(mu) > rho))
        low = np.abs(mu[np.abs(mu) <= rho])
        discarded = float(low.max()) if low.size else float("nan")
        want = min(max(V.shape[1], 1 + above + margin), max_size)
        # the wanted pairs must be converged and the whole subspace nearly invariant (a subspace far
        # from the dominant one can have every Ritz value below rho: nothing to test, and wrong)
        if (worst < tol and residual < max(10 * tol, WHOLE_TOL) and V.shape[1] >= want) or it >= max_iter:
            return DominantSubspace(V, S, mu, trivial, worst, residual, discarded, kink, it, runs, rho, W)
        # next basis: f, then M times the rest (a power step of the whole subspace: its span turns
        # towards the dominant invariant subspace by |mu_m+1 / mu_p| per step), grown by random
        # directions when the margin is used up
        Y = W[:, 1:]
        extra = max(0, want - V.shape[1])
        if extra:
            Y = np.column_stack([Y, rng.standard_normal((n, extra))])
        V = orthonormal_with(f, Y)
