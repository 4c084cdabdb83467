"""Seeds of periodic branches: an orbit from the end of a run (:func:`seed_from_run`, then
:func:`solve_at_speed`), or from the critical mode at a Hopf point of the stationary solution
(:func:`seed_from_hopf`)."""

from __future__ import annotations

import numpy as np

from ..engine import linearise
from ..engine.flow import flow
from .shooting import OrbitPoint, OrbitProblem, SolveError, section_crossings


def seed_from_run(prob: OrbitProblem, V: float, x0: np.ndarray, t_run: float, threshold: float):
    """Run ``t_run`` (s) at speed V from the full state ``x0``; returns (z, T, amplitude m) on the
    section at the last maximum of the observed coordinate, or a reason string when the motion
    died out, did not oscillate through the section twice, or the run did not complete."""
    m = prob.model
    res = flow(m, x0, t_run, V, prob.steps(t_run), prob.opt.solver, record=prob.steps(t_run))
    prob.runs += 1
    prob.simulated += t_run
    if res.status != "completed":
        return f"seeding run at {V:.2f} m/s ended {res.status}: {res.message}"
    i = m.index(prob.observe)
    y, yd, t = res.q[:, i], res.v[:, i], res.t
    k = section_crossings(yd)
    if k.size < 3:
        return f"no oscillation through the section in the seeding run at {V:.2f} m/s"
    w = yd[k] / (yd[k] - yd[k + 1])  # linear interpolation to yd = 0
    tc = t[k] + w * (t[k + 1] - t[k])
    T = float(tc[-1] - tc[-2])
    last = (t >= tc[-2]) & (t <= tc[-1])
    amp = 0.5 * float(np.ptp(y[last]))
    if amp < threshold:
        return f"the motion died out in the seeding run at {V:.2f} m/s (amplitude {amp * 1e3:.3f} mm)"
    # the recorded state nearest the crossing (every step is recorded; interpolating between states
    # across a flange contact would start the shooting with a penetration that is not on any orbit)
    kk = k[-1] + (1 if w[-1] > 0.5 else 0)
    z = prob.reduce(np.concatenate([res.q[kk], res.v[kk]]))
    z[prob.k] = 0.0
    return z, T, amp


def solve_at_speed(prob: OrbitProblem, z: np.ndarray, T: float, V: float) -> OrbitPoint:
    """Newton's method at fixed speed V (m/s) from a state ``z`` on the section and period T (s); when
    the Broyden iterations do not converge, once more from where they ended with a new Jacobian."""
    N = prob.steps(T)
    u = prob.pack(z, T, V)
    c = prob.hold(-1)
    for attempt in range(2):
        J, *_ = prob.jacobian(u, N)
        try:
            u, it, N = prob.solve(u, J, c, N)
            return prob.evaluate(u, N, it)
        except SolveError as exc:
            if attempt or exc.last is None:
                raise
            u = exc.last
    raise AssertionError("unreachable")


def seed_from_hopf(prob: OrbitProblem, V_H: float, amplitude: float) -> OrbitPoint:
    """Branch switching at a Hopf point of the stationary solution at V_H (m/s): the critical
    eigenvector of the linearisation there (the eigenvalue nearest the imaginary axis with a
    positive frequency), phased so the observed coordinate's velocity is zero and scaled to
    ``amplitude`` (m) in it, period 2 pi / omega; then Newton's method for the orbit with that
    section value, the speed free (near a Hopf point the speed is a function of the amplitude)."""
    model = prob.model
    lm = linearise(model, state=prob.template, speed=V_H)
    osc = np.flatnonzero(lm.eigenvalues.imag > 1e-3)
    if not osc.size:
        raise SolveError(f"no oscillatory mode at {V_H:.3f} m/s to switch onto")
    i = osc[int(np.argmin(np.abs(lm.eigenvalues[osc].real)))]
    lam, vec = lm.eigenvalues[i], lm.modes[:, i]
    free = [int(f) for f in model.free]
    nf = len(free)
    rows = [free.index(int(c)) for c in prob.pos] + [nf + free.index(int(c)) for c in prob.vel]
    zv = vec[rows]
    zv = zv * np.exp(1j * (np.pi / 2 - np.angle(zv[prob.k])))  # velocity of the observed coordinate: 0
    w = zv.real
    if abs(w[prob.j]) < 1e-12 * np.abs(w).max():
        raise SolveError("the critical mode does not move the observed coordinate")
    w *= amplitude / w[prob.j]
    z = prob.reduce(prob.template) + w
    z[prob.k] = 0.0
    T = 2 * np.pi / lam.imag
    prob.period_scale = T
    N = prob.steps(T)
    u0 = prob.pack(z, T, V_H)
    J, *_ = prob.jacobian(u0, N)
    u, it, N = prob.solve(u0, J, prob.hold(prob.section_unknown), N)
    return prob.evaluate(u, N, it)
