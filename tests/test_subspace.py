"""The dominant Floquet multipliers from subspace iteration (railmbs.stability.subspace) against
the eigenvalues of known matrices, and against the full finite-difference monodromy matrix of a
hunting orbit (the reference)."""

import numpy as np
import pytest

from railmbs.stability.subspace import dominant_subspace, orthonormal_with


def _map(mu: list, n: int = 20, seed: int = 1):
    """A non-normal n x n matrix with the eigenvalue 1 on the flow direction f, the multipliers ``mu``
    (complex ones as conjugate pairs) and the rest spread below 0.2."""
    rng = np.random.default_rng(seed)
    blocks = [np.array([[1.0]])]
    for m in mu:
        if np.iscomplexobj(m) and m.imag:
            blocks.append(abs(m) * np.array([[np.cos(np.angle(m)), -np.sin(np.angle(m))],
                                             [np.sin(np.angle(m)), np.cos(np.angle(m))]]))
        else:
            blocks.append(np.array([[float(np.real(m))]]))
    k = sum(b.shape[0] for b in blocks)
    D = np.zeros((n, n))
    i = 0
    for b in blocks:
        D[i:i + b.shape[0], i:i + b.shape[0]] = b
        i += b.shape[0]
    D[k:, k:] = np.diag(rng.uniform(-0.2, 0.2, n - k))
    D += np.triu(rng.normal(0, 0.05, (n, n)), 1)  # non-normal
    X = rng.normal(size=(n, n)) + 3 * np.eye(n)
    M = X @ D @ np.linalg.inv(X)
    return M, X[:, 0]


def _apply(M):
    return lambda V: (M @ V, 0.0, 2 * V.shape[1])


def test_the_multipliers_above_rho_are_the_matrix_eigenvalues():
    """From a random start (f and random directions) the subspace grows to hold the four nontrivial
    multipliers above rho = 0.5 and iterates until their Ritz pairs are converged."""
    from railmbs.stability.subspace import WHOLE_TOL

    M, f = _map([0.95 * np.exp(2.2j), -0.8, 0.6])
    ev = np.linalg.eigvals(M)
    exact = ev[(np.abs(ev) > 0.5) & (np.abs(ev - 1.0) > 1e-6)]
    sub = dominant_subspace(_apply(M), f, np.zeros((20, 0)), rho=0.5, margin=2, tol=1e-10, max_iter=60)
    got = sub.dominant
    assert got.size == exact.size == 4
    assert np.abs(np.sort_complex(got) - np.sort_complex(exact)).max() < 1e-9
    assert sub.residual < 1e-10 and sub.invariance < WHOLE_TOL and sub.iterations < 60
    assert abs(sub.trivial - 1.0) < 1e-9 and sub.discarded < 0.5
    assert sub.size >= 1 + 4 + 2
    assert np.allclose(sub.basis.T @ sub.basis, np.eye(sub.size), atol=1e-12)
    assert abs(sub.basis[:, 0] @ f / np.linalg.norm(f)) == pytest.approx(1.0)


def test_the_subspace_grows_when_a_multiplier_enters_above_rho():
    """Along a branch the basis of one orbit starts the next: when another multiplier rises above rho
    the margin is used up and the subspace grows until it holds it."""
    M1, f = _map([-0.8, 0.3, 0.25], seed=3)
    first = dominant_subspace(_apply(M1), f, np.zeros((20, 0)), rho=0.5, margin=2, tol=1e-10, max_iter=80)
    assert first.dominant.size == 1
    M2, _ = _map([-0.8, 0.7, 0.65], seed=3)  # same eigenvectors, two multipliers now above rho
    second = dominant_subspace(_apply(M2), f, first.basis, rho=0.5, margin=2, tol=1e-10, max_iter=80)
    assert second.dominant.size == 3 and second.size > first.size - 1
    assert np.abs(np.sort(second.dominant.real) - np.sort([-0.8, 0.65, 0.7])).max() < 1e-8
    assert second.discarded < 0.5


def test_the_carried_complement_keeps_the_jacobian_close_where_picard_drops_it():
    """The corrector's monodromy model in subspace mode (complement="carried"): an earlier orbit's
    matrix, corrected on this orbit's dominant subspace, maps the subspace exactly as this orbit's
    matrix does and its complement as before. With the earlier matrix off by 1 % everywhere, the model
    is off by about that much, while Newton-Picard's rank-m matrix misses the whole complement (its
    multipliers up to 0.2 plus the non-normal coupling)."""
    M, f = _map([0.95 * np.exp(2.2j), -0.8, 0.6])
    rng = np.random.default_rng(5)
    E = rng.normal(size=M.shape)
    old = M + 0.01 * np.linalg.norm(M, 2) * E / np.linalg.norm(E, 2)
    sub = dominant_subspace(_apply(M), f, np.zeros((20, 0)), rho=0.5, margin=2, tol=1e-10, max_iter=60)
    model = sub.updated(old)
    assert np.allclose(model @ sub.basis, M @ sub.basis, atol=1e-12)
    P = np.eye(20) - sub.basis @ sub.basis.T  # the complement
    assert np.allclose(model @ P, old @ P, atol=1e-12)
    carried, picard = np.linalg.norm(model - M, 2), np.linalg.norm(sub.monodromy() - M, 2)
    print(f"|model - M| {carried:.3g}, |rank-m - M| {picard:.3g}, |M| {np.linalg.norm(M, 2):.3g}")
    assert carried < 0.011 * np.linalg.norm(M, 2) < picard


def test_orthonormal_with_puts_f_first_and_drops_dependent_columns():
    rng = np.random.default_rng(0)
    f = rng.normal(size=6)
    X = rng.normal(size=(6, 3))
    Q = orthonormal_with(f, np.column_stack([X, X[:, 0] + 2 * X[:, 1], f]))
    assert Q.shape == (6, 4)
    assert np.allclose(Q.T @ Q, np.eye(4), atol=1e-12) and np.allclose(Q[:, 0], f / np.linalg.norm(f))


@pytest.fixture(scope="module")
def truck_orbit(cooperrider):
    """The RSGEO truck (smoothed over 0.1 mm) on its flange-contact orbit at 60 m/s, solved with the
    full monodromy matrix, and that matrix (the reference)."""
    from railmbs.engine import assemble
    from railmbs.stability import OrbitProblem, ShootingOptions, disturbed_everywhere
    from railmbs.stability.seeding import seed_from_run, solve_at_speed

    model = assemble(cooperrider.truck(table="rsgeo", G=cooperrider.DYTSI_G, smoothing=1e-4), 65.0)
    prob = OrbitProblem(model, options=ShootingOptions(step=2.5e-4))
    z, T, _ = seed_from_run(prob, 60.0, disturbed_everywhere(model, 7.5e-3), 6.0, 1e-5)
    prob.period_scale = T
    p = solve_at_speed(prob, z, T, 60.0)
    _, M, f, *_ = prob.jacobian(p.u, p.steps)
    return model, prob, p, M, f


@pytest.mark.slow
def test_truck_multipliers_from_the_subspace_equal_the_full_matrix(truck_orbit):
    """The multipliers above rho = 0.5 of the truck's orbit from the dominant subspace agree with the full
    matrix's within 1e-3, from the full matrix's basis (as along a branch, where the basis of the orbit
    before starts the iteration: measured the four above rho within 3.2e-6 in one iteration of 16 runs,
    against 63 runs for the matrix); the trivial one is 1. (Before the gyroscopic couple was made exact
    the fifth multiplier was 0.483, just below rho, and came out within 4.2e-5 too; now it is 0.23,
    below the first discarded Ritz value's level, and one iteration does not resolve it.) (From the flow
    direction and random directions alone, which the search never does: seeds get the full matrix, 7
    iterations of 90 runs left the four above rho 1.3e-3 from the full matrix's at the default
    subspace_tol.)"""
    from railmbs.stability import OrbitProblem, ShootingOptions
    from railmbs.stability.shooting import _basis_from_matrix

    model, full, p, M, f = truck_orbit
    prob = OrbitProblem(model, options=ShootingOptions(step=2.5e-4, monodromy="subspace"))
    prob.period_scale = full.period_scale
    q = prob.evaluate(p.u, p.steps, basis=_basis_from_matrix(M, f, prob.scale, prob.opt))
    sub = q.subspace
    above = p.multipliers[np.abs(p.multipliers) > 0.5]
    diff_above = np.abs(np.sort_complex(sub.dominant) - np.sort_complex(above)).max()
    ref, got = p.multipliers[:5], q.multipliers[:5]
    diff = np.abs(np.sort_complex(got) - np.sort_complex(ref)).max()
    print(f"{sub.checks()}; leading {np.round(got, 5)}; full {np.round(ref, 5)}; difference "
          f"{diff:.2e} (above rho {diff_above:.2e})")
    assert sub.dominant.size == above.size and diff_above < 1e-3
    assert abs(sub.trivial - 1.0) < 2e-3 and q.reliable
    assert sub.discarded < 0.5
    assert q.stable == p.stable
    assert sub.iterations == 1 and sub.runs < 2 * full.n / 3
