"""Periodic orbits of an assembled model by shooting, with their Floquet multipliers.

The unknowns are the state on a section and the period T (and, for continuation, the speed V):

* the state ``z``: the free coordinates except the wheelset spin angles (cyclic: no force depends on
  them, so a hunting orbit is periodic in the spin *rates* but not in the angles) and all free
  velocities, spin rates included;
* the section (phase condition): the velocity of the observed coordinate (default: the leading
  wheelset's lateral displacement) is zero, i.e. the orbit starts at an extremum of it. That
  component of ``z`` is held at 0, so the phase condition needs no equation of its own;
* the equations: ``P(z, T, V) - z = 0``, ``P`` the flow over T at constant speed V.

The flow is Exudyn's, with a fixed number of steps (:func:`railmbs.engine.flow.flow`), so ``P`` is a
smooth function of (z, T, V) and finite differences of it are derivatives, not noise. The monodromy
matrix ``M = dP/dz`` comes from central differences of one-period runs, 2 n runs per matrix (n the
length of ``z``, 28 for the Cooperrider truck; each run is one period, so the matrix costs 2 n
periods of simulated time). Why central differences rather than the cheaper alternatives:

* Exudyn exposes no variational equations (its Jacobians are internal to the implicit solver and
  numerical), so the sensitivity equations would have to be differenced anyway;
* one-sided differences have a truncation error of order eps times the second derivative of the
  flow, large on the stiff Hertz contact (1e-3 relative at eps = 1e-9 m on the truck); central
  differences are second order, and the difference between the forward and the backward quotient
  is a free measure of how smooth ``P`` is where the orbit runs (grazing a flange or a contact jump
  makes the two differ at first order): :attr:`OrbitPoint.kink`;
* Broyden updates are used between Newton steps of one continuation step (each costs one run), but
  not for the multipliers, which need the true matrix at the converged orbit.

The Floquet multipliers are the eigenvalues of ``M``; one of them (the *trivial* multiplier, the
phase shift along the orbit) is 1, and how close it comes is reported as a check. Stability is
decided on the n - 1 multipliers of the Poincare map on the section, ``(I - f e_k^T / f_k) M``
without the section component, which have the trivial one removed exactly (near a fold a second
multiplier approaches 1 and the two could not be told apart in the eigenvalues of ``M``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..engine import Model
from ..engine.flow import flow
from ..options import COMPLEMENTS, MONODROMY, SCALED_TOL, ShootingOptions  # noqa: F401 - re-exported


@dataclass
class OrbitPoint:
    """A periodic orbit: ``speed`` (m/s), ``period`` (s), ``amplitude`` (m, half peak-to-peak of the
    observed coordinate over one period), ``state`` (full state on the section, SI), the nontrivial
    Floquet ``multipliers`` (Poincare map, sorted by decreasing modulus), ``trivial_multiplier``
    (the eigenvalue of the monodromy matrix M whose eigenvector is the flow direction f),
    ``monodromy_error`` (``|M f - f| / |f|`` in scaled units: how well M maps the flow direction onto
    itself, as the exact monodromy matrix does), ``kink`` (relative difference of forward and
    backward difference monodromy matrices), ``stable`` (no nontrivial multiplier outside the unit
    circle beyond the neutral band; see ``stability``), ``reliable`` (kink and monodromy error below
    their tolerances), ``stability``: ``"multipliers"`` when ``stable`` comes from reliable
    multipliers, ``"inferred"`` when it was carried along the branch from reliable orbits or the
    seeding run, changing at folds (set by the continuation), ``steps``: integration steps per
    period of the discrete map it is an orbit of, ``note``: set where the
    continuation stepped over a non-smooth point to reach this orbit, ``tangent`` (unit
    tangent of the branch in scaled unknowns, last entry the speed), ``newton`` (iterations of the
    solve), ``section_value`` (m, observed coordinate on the section)."""

    speed: float
    period: float
    amplitude: float
    state: np.ndarray
    multipliers: np.ndarray
    trivial_multiplier: complex
    kink: float
    stable: bool
    reliable: bool
    section_value: float
    tangent: np.ndarray | None = None
    newton: int = 0
    monodromy_error: float = 0.0
    stability: str = "multipliers"
    note: str = ""
    steps: int = 0
    u: np.ndarray = field(default=None, repr=False)
    jacobian: np.ndarray = field(default=None, repr=False)
    subspace: object = field(default=None, repr=False)  # DominantSubspace when monodromy="subspace"

    @property
    def floquet_exponents(self) -> np.ndarray:
        """ln|mu| / T (1/s) of the nontrivial multipliers."""
        return np.log(np.abs(self.multipliers)) / self.period

    def summary(self) -> dict:
        mu = self.multipliers
        return {"speed_m_s": float(self.speed), "period_s": float(self.period), "amplitude_m": float(self.amplitude),
                "stable": bool(self.stable), "stability": self.stability, "reliable": bool(self.reliable),
                "kink": float(self.kink), "monodromy_error": float(self.monodromy_error),
                "trivial_multiplier": [float(np.real(self.trivial_multiplier)),
                                       float(np.imag(self.trivial_multiplier))],
                "largest_multipliers": [[float(m.real), float(m.imag)] for m in mu[:4]],
                **({"subspace": self.subspace.checks()} if self.subspace is not None else {})}


class SolveError(RuntimeError):
    """A shooting solve did not converge or a run inside it did not complete (``status``)."""

    def __init__(self, message: str, status: str = "not_converged", last: np.ndarray | None = None):
        super().__init__(message)
        self.status = status
        self.last = last


def _physical(T: float, V: float) -> None:
    if not (T > 0 and V > 0):
        raise SolveError(f"a Newton iterate left the physical range (period {T:.4g} s, speed {V:.4g} m/s)")


class OrbitProblem:
    """Shooting problem of ``model`` with the section ``observe``-velocity = 0 (default: the first
    wheelset's lateral displacement). Unknowns ``u`` (scaled): ``z`` without the section component,
    T / period_scale, V / speed_scale; residual: (P(z, T, V) - z) / scale."""

    def __init__(self, model: Model, observe: str | None = None, options: ShootingOptions | None = None,
                 period_scale: float = 0.2):
        from ..engine.solve import _track_constant

        if model.track_is_curved() and not _track_constant(model, model.position, model.position + 1e3):
            raise ValueError("periodic orbits need track that stays the same along the run (straight track or "
                             "one circular curve)")
        self.model = model
        self.opt = options or ShootingOptions()
        ws = model.vehicle.wheelsets
        self.observe = observe or f"{ws[0].name}.y"
        obs = model.index(self.observe)
        spins = {el.spin_index for el in model.elements.values() if el.spin_dofs}
        free = [int(i) for i in model.free]
        if obs not in free:
            raise ValueError(f"the observed coordinate {self.observe!r} is held; observe a free coordinate")
        self.pos = np.array([i for i in free if i not in spins], dtype=int)
        self.vel = np.array(free, dtype=int)
        self.n = self.pos.size + self.vel.size
        self.j = int(np.flatnonzero(self.pos == obs)[0])  # observed coordinate in z
        self.k = self.pos.size + int(np.flatnonzero(self.vel == obs)[0])  # its velocity: the section
        self.template = model.state_vector()
        self.period_scale = float(period_scale)
        omega = 2 * np.pi / self.period_scale
        self.scale = np.concatenate([np.full(self.pos.size, self.opt.length_scale),
                                     np.full(self.vel.size, self.opt.length_scale * omega)])
        self.keep = np.array([i for i in range(self.n) if i != self.k], dtype=int)
        self.section_unknown = int(np.flatnonzero(self.keep == self.j)[0])  # the observed coordinate in u
        self.runs = 0
        self.simulated = 0.0
        self.basis = None  # the last dominant subspace (scaled), carried from orbit to orbit
        self.carried = None  # scaled monodromy matrix of the last full one, updated on each later subspace
        self.last_jacobian = None  # the Broyden-updated Jacobian of the last converged correct()
        self.pool = None
        if self.opt.workers > 1:
            from ..engine.pool import FlowPool

            self.pool = FlowPool(model, self.opt.workers)

    @property
    def picard(self) -> bool:
        """Whether the corrector's Jacobian is exact only on the dominant subspace (Newton-Picard: it
        converges linearly): subspace mode with ``complement="picard"``."""
        return self.opt.monodromy == "subspace" and self.opt.complement == "picard"

    def close(self) -> None:
        """Stop the worker processes, if any."""
        if self.pool is not None:
            self.pool.close()
            self.pool = None

    # --- conversions -------------------------------------------------------------------------
    def state(self, z: np.ndarray) -> np.ndarray:
        """Full state (length 2 n_coordinates) from ``z``; spin angles from the template."""
        x = self.template.copy()
        nc = self.model.n_coordinates
        x[self.pos] = z[:self.pos.size]
        x[nc + self.vel] = z[self.pos.size:]
        return x

    def reduce(self, x: np.ndarray) -> np.ndarray:
        nc = self.model.n_coordinates
        return np.concatenate([x[self.pos], x[nc + self.vel]])

    def pack(self, z: np.ndarray, T: float, V: float) -> np.ndarray:
        """Scaled unknowns from z (its section component is dropped), T (s) and V (m/s)."""
        return np.concatenate([(z / self.scale)[self.keep], [T / self.period_scale, V / self.opt.speed_scale]])

    def unpack(self, u: np.ndarray) -> tuple[np.ndarray, float, float]:
        z = np.zeros(self.n)
        z[self.keep] = u[:-2] * self.scale[self.keep]
        return z, float(u[-2] * self.period_scale), float(u[-1] * self.opt.speed_scale)

    def hold(self, index: int) -> np.ndarray:
        """Unit vector of unknown ``index`` (scaled unknowns; -1: the speed): the constraint of
        :meth:`correct` that keeps that unknown at its start value."""
        c = np.zeros(self.n + 1)
        c[index] = 1.0
        return c

    def steps(self, T: float) -> int:
        return max(1, int(np.ceil(T / self.opt.step)))

    # --- flow ---------------------------------------------------------------------------------
    def propagate(self, z: np.ndarray, T: float, V: float, steps: int | None = None, record: int = 0):
        """(z after T at speed V, FlowResult); raises :class:`SolveError` when the run does not complete."""
        _physical(T, V)
        res = flow(self.model, self.state(z), T, V, steps or self.steps(T), self.opt.solver, record=record)
        self.runs += 1
        self.simulated += T
        return self._end(res.state, res.status, res.message, V), res

    def _end(self, state: np.ndarray, status: str, message: str, V: float) -> np.ndarray:
        if status != "completed":
            raise SolveError(f"run over one period at {V:.3f} m/s: {message}", status)
        return self.reduce(state)

    def propagate_many(self, tasks: list[tuple], steps: int) -> list[np.ndarray]:
        """End states of the runs (z, T s, V m/s), each in ``steps`` steps: on the worker processes when
        there are any, else one after the other here. Raises :class:`SolveError` as :meth:`propagate`."""
        if self.pool is None:
            return [self.propagate(z, T, V, steps)[0] for z, T, V in tasks]
        for _z, T, V in tasks:
            _physical(T, V)
        out = self.pool.run_many([(self.state(z), T, V, steps, self.opt.solver) for z, T, V in tasks])
        self.runs += len(tasks)
        self.simulated += sum(T for _, T, _ in tasks)
        return [self._end(*res, V) for (_, _, V), res in zip(tasks, out, strict=True)]

    def vector_field(self, z: np.ndarray, V: float) -> np.ndarray:
        """dz/dt at z (SI), second-order one-sided difference of two short runs of the same integrator."""
        h = 1e-6
        z1, _ = self.propagate(z, h, V, 1)
        z2, _ = self.propagate(z, 2 * h, V, 1)
        self.simulated -= 3 * h
        return (-3 * z + 4 * z1 - z2) / (2 * h)

    def residual(self, u: np.ndarray, steps: int) -> np.ndarray:
        z, T, V = self.unpack(u)
        zT, _ = self.propagate(z, T, V, steps)
        return (zT - z) / self.scale

    def jacobian(self, u: np.ndarray, steps: int):
        """Scaled Jacobian of the residual with respect to ``u`` (n x (n + 1)), the monodromy matrix
        (SI, n x n), the vector field at the section (SI), the end state, the kink measure and the
        recorded base run (``record`` outputs over the period)."""
        z, T, V = self.unpack(u)
        zT, rec = self.propagate(z, T, V, steps, record=self.opt.record)
        h = self.opt.fd_step
        tasks = []
        for i in range(self.n):
            d = np.zeros(self.n)
            d[i] = h * self.scale[i]
            tasks += [(z + d, T, V), (z - d, T, V)]
        tasks += self._period_speed_tasks(z, T, V)
        if self.pool is not None:
            tasks.append((z, T, V))  # the base run on the workers too: every difference from one source
        ends = self.propagate_many(tasks, steps)
        if self.pool is not None:
            zT = ends.pop()
        Mf = np.empty((self.n, self.n))
        Mb = np.empty((self.n, self.n))
        for i in range(self.n):
            step_i = h * self.scale[i]
            Mf[:, i] = (ends[2 * i] - zT) / step_i
            Mb[:, i] = (zT - ends[2 * i + 1]) / step_i
        M = 0.5 * (Mf + Mb)
        # the largest column difference, relative to the matrix: a kink in one direction is not diluted
        kink = float(np.linalg.norm(Mf - Mb, axis=0).max() / max(np.linalg.norm(M, 2), 1e-300))
        f_end = self.vector_field(zT, V)
        J = self._residual_jacobian(M * self.scale[None, :] / self.scale[:, None], ends[2 * self.n:2 * self.n + 4])
        if self.opt.monodromy == "subspace":  # the start of the subspace iteration at the next orbit
            self.basis = _basis_from_matrix(M, f_end, self.scale, self.opt)
            self.carried = M * self.scale[None, :] / self.scale[:, None]
        return J, M, f_end, zT, kink, rec

    def monodromy_action(self, u: np.ndarray, steps: int, X: np.ndarray, zT: np.ndarray):
        """(M_s X, kink, runs): the scaled monodromy matrix M_s = diag(1/scale) M diag(scale) applied
        to the columns of X (scaled coordinates) by central differences of one-period runs from the
        orbit's state (``zT``: its end state from the base run), and the largest difference of a
        forward and a backward column relative to the largest column."""
        z, T, V = self.unpack(u)
        h = self.opt.fd_step
        tasks = []
        for x in X.T:
            d = h * self.scale * x
            tasks += [(z + d, T, V), (z - d, T, V)]
        ends = self.propagate_many(tasks, steps)
        fwd = np.column_stack([(ends[2 * j] - zT) / (h * self.scale) for j in range(X.shape[1])])
        bwd = np.column_stack([(zT - ends[2 * j + 1]) / (h * self.scale) for j in range(X.shape[1])])
        MX = 0.5 * (fwd + bwd)
        kink = float(np.linalg.norm(fwd - bwd, axis=0).max() / max(np.linalg.norm(MX, axis=0).max(), 1e-300))
        return MX, kink, len(tasks)

    def subspace_jacobian(self, u: np.ndarray, steps: int, start: np.ndarray | None = None):
        """As :meth:`jacobian`, with the monodromy part from the dominant subspace
        (:func:`~railmbs.stability.subspace.dominant_subspace`, started from ``start``, n x k scaled
        columns, default the flow direction alone): the residual's Jacobian uses the rank-m
        approximation of M (Newton on the dominant subspace, Picard on its complement). Returns (J,
        DominantSubspace, vector field at the section SI, end state, recorded base run)."""
        from .subspace import dominant_subspace

        z, T, V = self.unpack(u)
        zT, rec = self.propagate(z, T, V, steps, record=self.opt.record)
        pv_ends = self.propagate_many(self._period_speed_tasks(z, T, V), steps)
        f_end = self.vector_field(zT, V)
        sub = dominant_subspace(lambda X: self.monodromy_action(u, steps, X, zT), f_end / self.scale,
                                np.zeros((self.n, 0)) if start is None else start, rho=self.opt.rho,
                                margin=self.opt.subspace_margin, tol=self.opt.subspace_tol)
        if self.opt.complement == "carried" and self.carried is not None:
            self.carried = sub.updated(self.carried)
            Ms = self.carried
        else:
            Ms = sub.monodromy()
        return self._residual_jacobian(Ms, pv_ends), sub, f_end, zT, rec

    def _period_speed_tasks(self, z: np.ndarray, T: float, V: float) -> list[tuple]:
        """The four runs of the period and speed columns: differences of the same discrete map (same
        number of steps: the step changes with T, and the discretisation error with it, so dP/dT is
        not exactly f)."""
        dT = self.opt.fd_step * self.period_scale
        dV = self.opt.fd_step * self.opt.speed_scale
        return [(z, T + dT, V), (z, T - dT, V), (z, T, V + dV), (z, T, V - dV)]

    def _residual_jacobian(self, Ms: np.ndarray, pv_ends: list) -> np.ndarray:
        """Scaled Jacobian of the residual (n x (n + 1)) from the scaled monodromy matrix ``Ms``
        (d(z_T/scale)/d(z/scale)) and the end states of :meth:`_period_speed_tasks`."""
        zTp, zTm, zVp, zVm = pv_ends
        dT = self.opt.fd_step * self.period_scale
        dV = self.opt.fd_step * self.opt.speed_scale
        J = np.empty((self.n, self.n + 1))
        J[:, :-2] = (Ms - np.eye(self.n))[:, self.keep]
        J[:, -2] = (zTp - zTm) / (2 * dT) * self.period_scale / self.scale
        J[:, -1] = (zVp - zVm) / (2 * dV) * self.opt.speed_scale / self.scale
        return J

    # --- Newton -------------------------------------------------------------------------------
    def solve(self, u0: np.ndarray, J0: np.ndarray, c: np.ndarray, steps: int) -> tuple[np.ndarray, int, int]:
        """:meth:`correct`, repeated until the number of integration steps is the one of the orbit's own
        period (ceil(T / step)): the discrete map depends on it (on contact tables by 1e-4 of the
        length scale per step), so without this two solves of the same orbit from different starts
        would end on the maps of different step counts. For seeds; along a branch the step count of
        its seed is kept (changing it as the period drifts would put steps of 1e-4 into the branch,
        larger than the continuation steps near a fold). Returns (u, iterations, steps)."""
        u, total = u0, 0
        for _ in range(4):
            u, it = self.correct(u0, J0, c, steps, start=u)
            total += it
            n = self.steps(self.unpack(u)[1])
            if n == steps:
                return u, total, steps
            steps = n
        raise SolveError(f"the step count does not settle (period {self.unpack(u)[1]:.6g} s)", last=u)

    def correct(self, u0: np.ndarray, J0: np.ndarray, c: np.ndarray, steps: int,
                start: np.ndarray | None = None) -> tuple[np.ndarray, int]:
        """Newton's method (Broyden updates of ``J0`` between steps) on residual = 0 together with
        c . (u - u0) = 0 (c: a unit vector in scaled unknowns: the branch tangent for pseudo-arclength
        steps, a unit vector to hold one unknown), from ``start`` (default u0), ``steps`` integration
        steps per period. Returns (u, iterations)."""
        u = (u0 if start is None else start).copy()
        J = J0.copy()
        G = self.residual(u, steps)
        picard = self.picard
        limit = max(self.opt.max_newton, self.opt.max_picard) if picard else self.opt.max_newton
        norms = [float(np.linalg.norm(G))]
        for it in range(1, limit + 1):
            r = np.concatenate([G, [c @ (u - u0)]])
            A = np.vstack([J, c])
            try:
                du = -np.linalg.solve(A, r)
            except np.linalg.LinAlgError as exc:
                raise SolveError(f"singular Newton matrix ({exc})") from exc
            u_new = u + du
            G_new = self.residual(u_new, steps)
            if not np.all(np.isfinite(G_new)):
                raise SolveError("non-finite residual")
            J += np.outer(G_new - G - J @ du, du) / (du @ du)
            u, G = u_new, G_new
            if np.linalg.norm(du) < self.opt.tol and np.linalg.norm(G) < 10 * self.opt.tol:
                self.last_jacobian = J  # the Broyden-updated Jacobian at the solution (see evaluate_lean)
                return u, it
            if np.linalg.norm(G) > 1e3:
                raise SolveError(f"Newton diverged (scaled residual {np.linalg.norm(G):.3g})")
            norms.append(float(np.linalg.norm(G)))
            # Newton-Picard converges linearly (rate below rho on the complement): three iterations
            # that do not halve the residual mean it will not, so give up as full Newton would
            if picard and it >= 6 and norms[-1] > 0.5 * norms[-4]:
                raise SolveError(f"Newton-Picard iterations stalled (scaled residual {norms[-1]:.3g} after {it}, "
                                 f"{norms[-4]:.3g} three before)", last=u)
        raise SolveError(f"Newton did not converge in {limit} iterations (scaled residual "
                         f"{np.linalg.norm(G):.3g}, last correction {np.linalg.norm(du):.3g})", last=u)

    def evaluate(self, u: np.ndarray, steps: int, newton: int = 0, tangent_hint: np.ndarray | None = None,
                 monodromy_steps: int | None = None, basis: np.ndarray | None = None) -> OrbitPoint:
        """The orbit at converged unknowns ``u``: Jacobian, multipliers, amplitude, tangent; the
        monodromy matrix from runs of ``monodromy_steps`` steps (default ``steps``). With
        ``monodromy="subspace"`` the multipliers above ``rho`` come from the dominant subspace,
        started from ``basis`` (scaled, e.g. the subspace of the orbit before; default: the
        subspace this problem found last)."""
        if self.opt.monodromy == "subspace":
            return self._evaluate_subspace(u, steps, newton, tangent_hint, monodromy_steps, basis)
        J, M, f_end, zT, kink, rec = self.jacobian(u, monodromy_steps or steps)
        z, T, V = self.unpack(u)
        mu_all, vecs = np.linalg.eig(M)
        # the trivial multiplier: the eigenvector closest to the flow direction
        fn = f_end / np.linalg.norm(f_end)
        align = np.abs(np.conj(vecs).T @ fn) / np.linalg.norm(vecs, axis=0)
        trivial = complex(mu_all[int(np.argmax(align))])
        # Poincare map on the section z_k = 0: remove the flow direction
        Pm = (np.eye(self.n) - np.outer(f_end, np.eye(self.n)[self.k]) / f_end[self.k]) @ M
        mu = np.linalg.eigvals(Pm[np.ix_(self.keep, self.keep)])
        mu = mu[np.argsort(-np.abs(mu), kind="stable")]
        stable = bool(np.all(np.log(np.abs(mu)) / T <= self.opt.neutral))
        if monodromy_steps not in (None, steps):  # the amplitude on the orbit's own discrete map
            _, rec = self.propagate(z, T, V, steps, record=self.opt.record)
        amp = half_range(rec.q[:, self.model.index(self.observe)])
        tangent = null_vector(J, tangent_hint)
        err = float(np.linalg.norm((M @ f_end - f_end) / self.scale) / np.linalg.norm(f_end / self.scale))
        reliable = kink < self.opt.kink_tol and err < self.opt.monodromy_tol
        return OrbitPoint(V, T, amp, self.state(z), mu, trivial, kink, stable, reliable, float(z[self.j]), tangent,
                          newton, monodromy_error=err, steps=steps, u=u.copy(), jacobian=J)

    def evaluate_lean(self, u: np.ndarray, steps: int, newton: int, J: np.ndarray,
                      tangent_hint: np.ndarray | None = None) -> OrbitPoint:
        """The orbit at converged unknowns ``u`` without its monodromy matrix (one run for the
        amplitude): ``J`` is the corrector's Broyden-updated Jacobian, kept for the next step and for the
        tangent. No multipliers: ``reliable`` False, ``stability`` ``"not computed"`` (the caller
        evaluates the orbits that decide, e.g. next to folds, with :meth:`evaluate`)."""
        z, T, V = self.unpack(u)
        _, rec = self.propagate(z, T, V, steps, record=self.opt.record)
        amp = half_range(rec.q[:, self.model.index(self.observe)])
        return OrbitPoint(V, T, amp, self.state(z), np.array([]), complex(np.nan), float("nan"), False, False,
                          float(z[self.j]), null_vector(J, tangent_hint), newton, monodromy_error=float("nan"),
                          stability="not computed", steps=steps, u=u.copy(), jacobian=J.copy())

    def _evaluate_subspace(self, u, steps, newton, tangent_hint, monodromy_steps, basis) -> OrbitPoint:
        start = basis if basis is not None else self.basis
        J, sub, f_end, zT, rec = self.subspace_jacobian(u, monodromy_steps or steps, start)
        self.basis = sub.basis
        z, T, V = self.unpack(u)
        mu = sub.multipliers
        stable = bool(np.all(np.log(np.abs(mu[np.abs(mu) > 0])) / T <= self.opt.neutral))
        if monodromy_steps not in (None, steps):
            _, rec = self.propagate(z, T, V, steps, record=self.opt.record)
        amp = half_range(rec.q[:, self.model.index(self.observe)])
        tangent = null_vector(J, tangent_hint)
        err = float(abs(sub.trivial - 1.0))
        reliable = (sub.kink < self.opt.kink_tol and err < self.opt.monodromy_tol
                    and sub.residual < 10 * self.opt.subspace_tol and not sub.discarded > self.opt.rho)
        return OrbitPoint(V, T, amp, self.state(z), mu, sub.trivial, sub.kink, stable, reliable, float(z[self.j]),
                          tangent, newton, monodromy_error=err, steps=steps, u=u.copy(), jacobian=J, subspace=sub)


def _basis_from_matrix(M: np.ndarray, f: np.ndarray, scale: np.ndarray, opt: ShootingOptions) -> np.ndarray:
    """A starting basis of the dominant subspace from a full monodromy matrix (SI): the real Schur
    vectors of its eigenvalues above ``rho`` plus the margin, in scaled coordinates, the flow direction
    first."""
    from scipy.linalg import schur

    from .subspace import orthonormal_with

    Ms = M * scale[None, :] / scale[:, None]
    T, Z, sdim = schur(Ms, output="real", sort=lambda re, im: np.hypot(re, im) > opt.rho)
    m = min(Ms.shape[0], sdim + opt.subspace_margin + 1)
    return orthonormal_with(f / scale, Z[:, :m])[:, :m]


def null_vector(J: np.ndarray, hint: np.ndarray | None = None) -> np.ndarray:
    """Unit null vector of the n x (n + 1) matrix J, oriented along ``hint`` (default: decreasing
    last entry, i.e. decreasing speed)."""
    _, _, vt = np.linalg.svd(J)
    t = vt[-1]
    if hint is not None:
        if t @ hint < 0:
            t = -t
    elif t[-1] > 0:
        t = -t
    return t / np.linalg.norm(t)


def section_crossings(v: np.ndarray) -> np.ndarray:
    """Indices k where the velocity ``v`` passes from positive to non-positive between k and k + 1
    (maxima of the observed coordinate)."""
    return np.flatnonzero((v[:-1] > 0) & (v[1:] <= 0))


def _vertex(y: np.ndarray, k: int) -> float:
    """Extreme value of the parabola through y[k-1], y[k], y[k+1] (samples equally spaced)."""
    if k <= 0 or k >= y.size - 1:
        return float(y[k])
    a, b, c = y[k - 1], y[k], y[k + 1]
    den = a - 2 * b + c
    return float(b - (c - a) ** 2 / (8 * den)) if den != 0 else float(b)


def half_range(y: np.ndarray) -> float:
    """Half peak-to-peak of equally spaced samples of one period, the extrema refined by parabolas
    (error of order (2 pi / samples)^3 instead of ^2 for plain samples)."""
    y = np.asarray(y, float)
    return 0.5 * (_vertex(y, int(np.argmax(y))) - _vertex(y, int(np.argmin(y))))
