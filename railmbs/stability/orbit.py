"""v_n from the periodic solutions themselves: pseudo-arclength continuation of hunting orbits in V.

Branches of periodic orbits (:mod:`railmbs.stability.shooting`) are followed in the speed by
pseudo-arclength continuation (predictor along the tangent, Newton-Broyden corrector on the
hyperplane normal to it), so they pass turning points (folds) onto their unstable parts. Along a
branch, between consecutive orbits:

* a **fold** (saddle-node of cycles) is where the speed component of the tangent changes sign; it is
  located by solving orbits at fixed section values of the observed coordinate (a regular parameter
  through the fold) and fitting V as a parabola in it, until the vertex moves by less than
  ``fold_tol``; the located orbit is evaluated, so a fold carries its period, amplitude and
  multipliers (one of them real, near +1);
* a change in the number of unstable Floquet multipliers is classified by the multiplier that
  crossed the unit circle: real positive without a fold (branch point), real negative
  (**period-doubling**), complex pair (**Neimark-Sacker**), and located by interpolating its
  modulus linearly.

Branches are seeded from runs at several speeds and disturbances (the sweep's start states): the
end of a run that keeps oscillating gives a state on the section and a period, and Newton's method
at fixed speed turns it into an orbit; seeds whose orbit lies on a branch already found are
skipped. A branch is followed downwards in speed from its seed, then upwards, until it leaves the
speed range, shrinks to the stationary solution (a Hopf point), or the corrector fails even at the
smallest step (the branch's status says which).

v_n is the lowest speed on any stable part of any branch found: a fold, or the end of the stable part
at a Hopf point (supercritical branch). A stable part that ends at a period-doubling or
Neimark-Sacker point, at a failed solve or at an unreliable orbit (forward and backward differences
disagree: grazing or a contact jump) gives no speed of its own; the result's status says so
(``unreliable``) instead of reporting a number.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..engine import Model, linearise
from ..engine.flow import flow
from ..options import SEARCHES, OrbitOptions  # noqa: F401 - re-exported
from .runs import CriticalSpeedOptions, disturbed_everywhere, start_disturbances
from .shooting import OrbitPoint, OrbitProblem, SolveError, section_crossings

FOLD_TANGENT = 1e-3  # |dV/ds| (scaled) one side of a fold must exceed


@dataclass
class Bifurcation:
    """A bifurcation of periodic orbits on a branch: ``kind`` (``fold``, ``period-doubling``,
    ``neimark-sacker``, ``branch-point``), ``speed`` (m/s), ``period`` (s), ``amplitude`` (m),
    ``multipliers`` (nontrivial, largest first), ``index``: it lies between the branch's orbits
    index and index + 1; ``located``: ``newton`` (solved) or ``interpolated``; ``reliable``."""

    kind: str
    speed: float
    period: float
    amplitude: float
    multipliers: np.ndarray
    index: int
    located: str
    reliable: bool = True

    def summary(self) -> dict:
        return {"kind": self.kind, "speed_m_s": float(self.speed), "period_s": float(self.period),
                "amplitude_m": float(self.amplitude), "located": self.located, "reliable": bool(self.reliable),
                "multipliers": [[float(m.real), float(m.imag)] for m in np.asarray(self.multipliers)[:4]]}


@dataclass
class Branch:
    """A branch of periodic orbits, ordered along the arclength; ``seed`` says where it came from;
    ``status``/``message`` say how each end was reached (``ends``: the stop reasons of the two
    directions followed from the seed, first the one that started towards decreasing speed; it is
    the branch's first orbit)."""

    name: str
    seed: str
    points: list = field(default_factory=list)
    bifurcations: list = field(default_factory=list)
    ends: tuple = ("", "")
    status: str = "converged"
    message: str = ""

    @property
    def speeds(self) -> np.ndarray:
        return np.array([p.speed for p in self.points])

    @property
    def amplitudes(self) -> np.ndarray:
        return np.array([p.amplitude for p in self.points])

    @property
    def stable(self) -> np.ndarray:
        return np.array([p.stable for p in self.points], bool)

    def folds(self) -> list:
        return [b for b in self.bifurcations if b.kind == "fold"]

    def segments(self) -> list[tuple[bool, int, int]]:
        """(stable, first index, last index) of the runs of equal stability along the branch."""
        out, st = [], self.stable
        if not st.size:
            return out
        k0 = 0
        for k in range(1, st.size + 1):
            if k == st.size or st[k] != st[k0]:
                out.append((bool(st[k0]), k0, k - 1))
                k0 = k
        return out

    def summary(self) -> dict:
        return {"name": self.name, "seed": self.seed, "status": self.status, "message": self.message,
                "ends": list(self.ends), "orbits": [p.summary() for p in self.points],
                "bifurcations": [b.summary() for b in self.bifurcations],
                "segments": [{"stable": s, "v_from_m_s": float(self.points[a].speed),
                              "v_to_m_s": float(self.points[b].speed)} for s, a, b in self.segments()]}


# --- seeding ----------------------------------------------------------------------------------------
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


# --- continuation -----------------------------------------------------------------------------------
def _step(prob: OrbitProblem, p: OrbitPoint, tau: np.ndarray, step: float, lean: bool = False):
    """One predictor-corrector step of arclength ``step`` from orbit p along ``tau``: (orbit, secant,
    Newton iterations); raises SolveError. ``lean``: the orbit without its monodromy matrix
    (:meth:`~railmbs.stability.shooting.OrbitProblem.evaluate_lean`)."""
    N = p.steps  # the branch keeps its seed's step count
    u, it = prob.correct(p.u + step * tau, p.jacobian, tau, N)
    secant = u - p.u
    if secant @ tau < 0.5 * step or np.linalg.norm(secant) > 2.0 * step:
        raise SolveError("the corrector left the predicted neighbourhood (another branch?)")
    if lean:
        return prob.evaluate_lean(u, N, it, prob.last_jacobian, tangent_hint=tau), secant, it
    basis = p.subspace.basis if p.subspace is not None else None  # carried along the branch
    return prob.evaluate(u, N, it, tangent_hint=tau, basis=basis), secant, it


def evaluated(prob: OrbitProblem, p: OrbitPoint) -> OrbitPoint:
    """``p`` with its monodromy matrix and multipliers (``p`` itself when it has them)."""
    if p.stability != "not computed":
        return p
    q = prob.evaluate(p.u, p.steps, p.newton, tangent_hint=p.tangent)
    q.note = p.note
    return q


def _retraced(pts: list) -> OrbitPoint | None:
    """The earlier orbit of this direction next to which the last one repeats the path followed
    before (not counting its two predecessors): at its speed, the amplitude and section value
    interpolated between two earlier orbits agree within 0.1 % of the amplitude, the period within
    5e-4, the stability is the same and the largest multiplier's modulus within 5e-3 (the two sides of
    a fold are as close in speed and amplitude, but a multiplier lies on either side of 1 there).
    None when the last orbit is new."""
    q = pts[-1]
    if not q.multipliers.size:
        return _retraced_lean(pts)
    for a, b in zip(pts[:-4], pts[1:-3], strict=True):
        lo, hi = sorted((a.speed, b.speed))
        if not (lo - 1e-9 <= q.speed <= hi + 1e-9) or a.stable != q.stable or b.stable != q.stable:
            continue
        if not (a.multipliers.size and b.multipliers.size):
            continue
        w = 0.0 if hi == lo else (q.speed - a.speed) / (b.speed - a.speed)
        amp, sec, per, mu = (x + w * (y - x) for x, y in ((a.amplitude, b.amplitude),
                                                           (a.section_value, b.section_value),
                                                           (a.period, b.period),
                                                           (abs(a.multipliers[0]), abs(b.multipliers[0]))))
        if abs(amp - q.amplitude) < 1e-3 * q.amplitude and abs(sec - q.section_value) < 1e-3 * q.amplitude and \
                abs(per - q.period) < 5e-4 * q.period and abs(mu - abs(q.multipliers[0])) < 5e-3:
            return a if w < 0.5 else b
    return None


def _retraced_lean(pts: list) -> OrbitPoint | None:
    """:func:`_retraced` for a last orbit without multipliers (a lean orbit): it repeats the path when its
    unknowns lie on the chord between two earlier orbits (not its three predecessors), within 5 % of the
    chord's length (the two sides of a fold are apart by twice the arclength from it)."""
    q = pts[-1]
    for a, b in zip(pts[:-4], pts[1:-3], strict=True):
        d = b.u - a.u
        length = float(np.linalg.norm(d))
        if length == 0.0:
            continue
        w = float((q.u - a.u) @ d) / length ** 2
        if -0.05 <= w <= 1.05 and np.linalg.norm(q.u - a.u - w * d) < 0.05 * length:
            return a if w < 0.5 else b
    return None


STALL, STALL_STEPS = 4.0, 8  # a branch direction stops after 8 steps shorter than 4 ds_min
STEP_OVER = (2.0, 4.0, 8.0)  # multiples of the last good step tried across a non-smooth point
BRIDGE_DV = (0.5, 1.0, 2.0)  # m/s: speed changes tried by a run from the last orbit across a non-smooth point


def _bridge(prob: OrbitProblem, p: OrbitPoint, tau: np.ndarray, opt: OrbitOptions) -> OrbitPoint | None:
    """Across a non-smooth point of a stable branch: a run at a speed a little further along (from the
    last orbit's state, ``seed_time`` long) settles on the branch beyond, and Newton's method at that
    speed gives its orbit. Accepted when its amplitude is within 20 % of the last orbit's. Only from
    orbits that are stable or whose stability the multipliers cannot tell (a run leaves an unstable
    orbit)."""
    if p.reliable and not p.stable:
        return None
    sign = 1.0 if tau[-1] > 0 else -1.0
    for dv in BRIDGE_DV:
        V = p.speed + sign * dv
        seed = seed_from_run(prob, V, p.state, opt.seed_time, opt.decay_threshold)
        if isinstance(seed, str):
            continue
        try:
            q = solve_at_speed(prob, *seed[:2], V)
        except SolveError:
            continue
        if abs(q.amplitude - p.amplitude) < 0.2 * p.amplitude:
            return q
    return None


def follow_branch(prob: OrbitProblem, p0: OrbitPoint, direction: float, opt: OrbitOptions, progress=None,
                  past_fold: float | None = None, every: int = 1):
    """Continue from orbit p0 towards decreasing (``direction`` -1) or increasing speed first.
    Predictor: the tangent at p0, then the secant of the last two orbits (it needs no accurate
    monodromy matrix); corrector on the hyperplane normal to it. Where the corrector fails even at
    the smallest step (the flow map is not smooth there: an orbit grazing a contact jump or a
    flange), larger steps (``STEP_OVER`` times the last good one) try to reach the smooth part beyond;
    the orbit found there carries a note, and the gap becomes a ``non-smooth`` bifurcation of the
    branch. With ``past_fold`` (m/s; towards decreasing speed only) the direction stops once the branch
    has turned at a lowest speed and risen this far above it, at least two orbits after it. ``every``:
    the monodromy matrix at every ``every``-th orbit only, the others lean (the corrector's Broyden
    Jacobian is carried instead; where the corrector fails from a lean orbit, that orbit is evaluated in
    full and the step tried again).
    Returns (points after p0, stop reason, status)."""
    tau = p0.tangent if p0.tangent[-1] * direction > 0 else -p0.tangent
    pts, p, ds, good = [], p0, opt.ds, opt.ds
    short = 0  # consecutive steps at the smallest step sizes
    v_min, v_max = opt.v_min, opt.v_max
    eq = prob.reduce(prob.template)[prob.j]  # the observed coordinate in the stationary state
    while len(pts) < opt.max_points:
        lean = every > 1 and (len(pts) + 1) % every != 0
        cap = opt.max_dv / (abs(tau[-1]) * prob.opt.speed_scale) if abs(tau[-1]) > 1e-12 else np.inf
        note = ""
        try:
            q, secant, it = _step(prob, p, tau, min(ds, cap), lean)
        except SolveError as exc:
            if p.stability == "not computed" and exc.status not in ("derailed", "failed"):
                p = evaluated(prob, p)  # a fresh Jacobian first, then the same step again
                if pts:
                    pts[-1] = p
                continue
            if exc.status in ("derailed", "failed") and ds <= 2 * opt.ds_min:
                return pts, f"a run ended {exc.status} near {p.speed:.2f} m/s: {exc}", exc.status
            ds *= 0.5
            if ds >= opt.ds_min:
                continue
            q = None
            for mult in STEP_OVER:
                try:
                    q, secant, it = _step(prob, p, tau, mult * good, lean)
                    note = (f"stepped over a non-smooth point after {p.speed:.3f} m/s (the corrector failed at the "
                            f"smallest step: {exc})")
                    break
                except SolveError:
                    continue
            if q is None:
                q = _bridge(prob, p, tau, opt)
                if q is None:
                    return pts, f"the corrector failed near {p.speed:.2f} m/s at the smallest step: {exc}", "failed"
                note = (f"bridged a non-smooth point after {p.speed:.3f} m/s by a run at {q.speed:.3f} m/s (the "
                        f"corrector failed at the smallest step: {exc})")
                secant = q.u - p.u
                it = 0
            ds = good
        q.note = note
        pts.append(q)
        if progress is not None:
            progress(q)
        tau = secant / np.linalg.norm(secant)
        p = q
        good = min(ds, cap)
        short = short + 1 if np.linalg.norm(secant) < STALL * opt.ds_min else 0
        if short >= STALL_STEPS:
            return pts, (f"stalled near {q.speed:.2f} m/s ({q.amplitude * 1e3:.2f} mm): {STALL_STEPS} steps below "
                         f"{STALL} x ds_min, a non-smooth point the corrector cannot pass"), "failed"
        # corrector iterations of an easy and of a hard step (Newton-Picard converges linearly on the
        # complement of the subspace, complement="picard": measured 12-16 iterations where full Newton takes 7)
        # (the targeted search's lean orbits cost a run per iteration and one more: larger steps pay for more
        # iterations; not in the exploration, where larger steps moved the lateral truck's Hopf end from
        # 78.85 to 79.04 m/s)
        lean_target = past_fold is not None and every > 1
        easy, hard = (8, 14) if lean_target else (12, 20) if prob.picard else (5, 8)
        ds = min(ds * 1.5, opt.ds_max) if it <= easy else ds * 0.7 if it >= hard else ds
        back = _retraced(pts)
        if back is not None:
            return pts, (f"turned back onto its own orbits near {q.speed:.2f} m/s (at {back.speed:.2f} m/s, "
                         f"{back.amplitude * 1e3:.2f} mm; a branch point, where the corrector went back along "
                         f"the same orbits)"), "converged"
        if q.amplitude < opt.min_amplitude or (q.section_value - eq) * (pts[-2].section_value - eq if len(pts) > 1
                                                                       else p0.section_value - eq) < 0:
            # shrunk to, or passed through, the stationary solution (the section value changed sign)
            return pts, (f"reached the stationary solution (amplitude {q.amplitude * 1e3:.3f} mm) at "
                         f"{q.speed:.2f} m/s: a Hopf point"), "converged"
        if past_fold is not None:
            k_low = int(np.argmin([p.speed for p in pts]))
            if q.speed >= min(pts[k_low].speed, p0.speed) + past_fold and k_low <= len(pts) - 3 and \
                    pts[k_low].speed < p0.speed:
                return pts, (f"turned at {pts[k_low].speed:.3f} m/s and rose {q.speed - pts[k_low].speed:.2f} m/s "
                             f"above it (the targeted search stops {past_fold:g} m/s past the fold)"), "converged"
        if v_min is not None and q.speed < v_min:
            return pts, f"left the speed range below v_min = {v_min} m/s", "converged"
        if v_max is not None and q.speed > v_max:
            return pts, f"left the speed range above v_max = {v_max} m/s", "converged"
    return pts, f"stopped after {opt.max_points} orbits", "converged"


def continue_branch(prob: OrbitProblem, p0: OrbitPoint, opt: OrbitOptions, name: str, seed: str,
                    progress=None, seed_stable: bool = True) -> Branch:
    """The whole branch through orbit p0: followed towards decreasing speed, then increasing; its
    folds and other bifurcations located, the stability of orbits with unreliable multipliers
    inferred (``seed_stable``: p0 is an attractor of a run)."""
    every = opt.multipliers_every
    down, why_down, st_down = follow_branch(prob, p0, -1.0, opt, progress, every=every)
    up, why_up, st_up = follow_branch(prob, p0, +1.0, opt, progress, every=every)
    pts = list(reversed(down)) + [p0] + up
    complete_multipliers(prob, pts)
    return analyse_branch(prob, Branch(name, seed, pts, ends=(why_down, why_up)), len(down), (st_down, st_up), opt,
                          seed_stable)


def _unstable_count(prob: OrbitProblem, p: OrbitPoint) -> int:
    return int(np.sum(p.floquet_exponents > prob.opt.neutral))


def complete_multipliers(prob: OrbitProblem, pts: list) -> None:
    """Multipliers (:func:`evaluated`) wherever they decide on a branch followed with lean orbits: its
    two ends, the orbits at and next to every turn in speed (the two sides of a fold), and, until none is
    left, the middle orbit between two evaluated ones whose numbers of unstable multipliers differ (a
    bisection, so that a period doubling, Neimark-Sacker or branch point ends between two adjacent
    evaluated orbits, as when every orbit is evaluated). Two crossings between the same pair of
    evaluated orbits are missed."""
    if not pts:
        return
    want = {0, len(pts) - 1}
    for k in range(1, len(pts) - 1):
        if _turns(pts, k, prob.opt.speed_scale):
            want |= {k - 1, k, k + 1}
    for i in sorted(want):
        pts[i] = evaluated(prob, pts[i])
    changed = True
    while changed:
        changed = False
        done = [i for i, p in enumerate(pts) if p.stability != "not computed"]
        for a, b in zip(done, done[1:], strict=False):
            if b - a > 1 and _unstable_count(prob, pts[a]) != _unstable_count(prob, pts[b]):
                m = (a + b) // 2  # bisection: the crossing ends between two adjacent evaluated orbits
                pts[m] = evaluated(prob, pts[m])
                changed = True


def analyse_branch(prob: OrbitProblem, br: Branch, n_down: int, statuses: tuple, opt: OrbitOptions,
                   seed_stable: bool = True) -> Branch:
    """Status, message, non-smooth gaps, folds and other bifurcations of a followed branch whose seed is
    its orbit ``n_down``; stability inferred where the multipliers are unreliable."""
    pts = br.points
    why_down, why_up = br.ends
    bad = [s for s in statuses if s != "converged"]
    br.status = bad[0] if bad else "converged"
    br.message = f"low end: {why_down}; high end: {why_up}"
    for i, q in enumerate(pts):
        if q.note:  # the gap lies between q and its neighbour towards p0
            i0 = i if i < n_down else i - 1
            a_, b_ = pts[i0], pts[i0 + 1]
            br.bifurcations.append(Bifurcation("non-smooth", 0.5 * (a_.speed + b_.speed), 0.5 * (a_.period + b_.period),
                                               0.5 * (a_.amplitude + b_.amplitude), np.array([]), i0,
                                               "skipped: " + q.note, False))
    _neutral_at_hopf(br, opt)
    locate_bifurcations(prob, br, opt)
    infer_stability(br, n_down, seed_stable)
    return br


HOPF_NEUTRAL = 1e-4  # | |mu| - 1 | of orbits next to a Hopf point that is numerical noise


def _neutral_at_hopf(br: Branch, opt: OrbitOptions) -> None:
    """Orbits at an end that shrank to the stationary solution, smaller than 10 min_amplitude and with
    their largest multiplier within HOPF_NEUTRAL of the unit circle, take the stability of the orbit
    before them: next to a Hopf point the critical multiplier tends to 1 (as the amplitude squared),
    and its side of the circle there is noise."""
    pts = br.points
    for end, order in ((0, range(len(pts))), (1, range(len(pts) - 1, -1, -1))):
        if "stationary solution" not in br.ends[end]:
            continue
        order = list(order)
        for b in order[:-1]:
            p = pts[b]
            if p.stability == "not computed":
                continue
            if p.amplitude < 10 * opt.min_amplitude and p.multipliers.size and \
                    abs(abs(p.multipliers[0]) - 1) < HOPF_NEUTRAL:
                continue
            # b is the first orbit from the end whose stability is known: carry it to the end
            for c in order[:order.index(b)]:
                pts[c].stable = p.stable
            break


def _turns(pts: list, k: int, speed_scale: float) -> bool:
    """True when the branch turns in speed at its interior orbit k (the speed steps before and after
    have opposite signs, and at least one is more than noise on a segment at constant speed)."""
    a, b, c = pts[k - 1], pts[k], pts[k + 1]
    d1, d2 = b.speed - a.speed, c.speed - b.speed
    if d1 * d2 >= 0:
        return False
    arc = max(np.linalg.norm(b.u - a.u), np.linalg.norm(c.u - b.u))
    return max(abs(d1), abs(d2)) / speed_scale > FOLD_TANGENT * arc


def infer_stability(br: Branch, k_seed: int, seed_stable: bool) -> None:
    """Orbits whose multipliers are unreliable get the stability of the nearest reliable orbit (or
    of the seed) carried along the branch, changing at every fold in between."""
    pts = br.points
    fold_at = {b.index for b in br.bifurcations if b.kind == "fold"}
    anchors = [k for k, p in enumerate(pts) if p.reliable]
    for k, p in enumerate(pts):
        if p.reliable:
            continue
        ref = min(anchors, key=lambda a: abs(a - k)) if anchors else k_seed
        ref_stable = pts[ref].stable if anchors else seed_stable
        lo, hi = sorted((ref, k))
        flips = sum(1 for f in fold_at if lo <= f < hi)
        p.stable = ref_stable if flips % 2 == 0 else not ref_stable
        p.stability = "inferred"


def _same_branch(branches: list, V: float, amp: float, T: float, section: float | None = None,
                 tol: float = 0.05, mirror: float | None = None) -> str | None:
    """The branch holding an orbit of amplitude ``amp`` (m) and period ``T`` (s) at speed V (m/s): the
    amplitude within ``tol`` (relative), the period within 0.6 ``tol`` and, when ``section`` (m, the
    observed coordinate on the section, its maximum) is given, that within ``tol`` of the amplitude,
    interpolated between the branch's orbits. The section value tells a symmetric orbit from an
    asymmetric one of nearly the same amplitude (RSGEO truck at 66.7 m/s: 7.56 and 7.46 mm).
    ``mirror`` (m): on a vehicle symmetric about the track centre line, the observed coordinate's
    stationary value; an orbit whose mirror image lies on a branch (maximum 2 mirror - (s - 2 amp))
    belongs to it too (name suffixed " (mirror image)")."""
    for br in branches:
        v, a = br.speeds, br.amplitudes
        for k in range(len(v) - 1):
            lo, hi = sorted((v[k], v[k + 1]))
            if lo - 1e-9 <= V <= hi + 1e-9:
                w = 0.0 if hi == lo else (V - v[k]) / (v[k + 1] - v[k])
                ai = a[k] + w * (a[k + 1] - a[k])
                Ti = br.points[k].period + w * (br.points[k + 1].period - br.points[k].period)
                si = br.points[k].section_value + w * (br.points[k + 1].section_value - br.points[k].section_value)
                if not (abs(ai - amp) < tol * max(ai, amp) and abs(Ti - T) < 0.6 * tol * Ti):
                    continue
                if section is None or abs(si - section) < tol * max(ai, amp):
                    return br.name
                if mirror is not None and abs(2 * mirror - (si - 2 * ai) - section) < tol * max(ai, amp):
                    return f"{br.name} (mirror image)"
    return None


def stability_losses(br: Branch) -> list:
    """Bifurcations of ``br`` other than folds where a stable orbit next to it becomes unstable:
    (bifurcation, the unstable orbit next to it)."""
    out = []
    for b in br.bifurcations:
        if b.kind not in ("branch-point", "period-doubling", "neimark-sacker") or not b.reliable:
            continue
        a, c = br.points[b.index], br.points[b.index + 1]
        if a.stable != c.stable:
            out.append((b, c if a.stable else a))
    return out


SWITCH_KICK = 5e-4  # m: lateral displacement of every body added to an unstable orbit's state to leave it


# --- bifurcations -----------------------------------------------------------------------------------
def _classify(mu: np.ndarray) -> str:
    """Kind of the crossing from the multipliers of the orbit on the more unstable side: the one outside
    the unit circle nearest to it is the one that crossed (a pair that met on the negative real axis and
    split, one of them through -1, is a period doubling, not a Neimark-Sacker point)."""
    out = mu[np.abs(mu) > 1.0]
    pool = out if out.size else mu
    z = pool[np.argmin(np.abs(np.abs(pool) - 1.0))]
    if abs(z.imag) > 1e-3 * abs(z) and abs(np.angle(z)) < np.pi - 0.05:
        return "neimark-sacker"
    return "period-doubling" if z.real < 0 else "branch-point"


def locate_fold(prob: OrbitProblem, pts: list, k: int, opt: OrbitOptions) -> tuple[OrbitPoint | None, str]:
    """The fold near the turning orbit pts[k]: orbits at fixed section values s of the observed
    coordinate (a regular parameter through a fold), V(s) fitted as a parabola through the three
    of lowest (or highest) speed, until the vertex speed moves by less than ``fold_tol``."""
    jj = prob.section_unknown
    lowest = pts[k].speed < pts[k - 1].speed  # a fold at a minimum of speed along the branch
    sign = 1.0 if lowest else -1.0
    data = [(p.section_value, p.speed, p.u, p.jacobian) for p in pts[k - 1:k + 2]]
    N = pts[k].steps
    v_prev, best = np.inf, None
    for _ in range(8):
        pick = sorted(data, key=lambda d: sign * d[1])[:3]
        s_, v_ = np.array([d[0] for d in pick]), np.array([d[1] for d in pick])
        try:
            c2, c1, _ = np.linalg.solve(np.vander(s_ - s_[0], 3), v_)
        except np.linalg.LinAlgError:
            break
        if c2 * sign <= 0:
            break
        s_new = float(s_[0] - c1 / (2 * c2))
        span = np.ptp(s_)
        s_new = float(np.clip(s_new, s_.min() - span, s_.max() + span))
        near = min(data, key=lambda d: abs(d[0] - s_new))
        guess = near[2].copy()
        guess[jj] = s_new / prob.scale[prob.j]
        try:
            u, it = prob.correct(guess, near[3], prob.hold(jj), N)
        except SolveError as exc:
            if best is None:
                return None, f"Newton at fixed section value failed: {exc}"
            break
        z, T, V = prob.unpack(u)
        best = (u, it)
        data.append((float(z[prob.j]), V, u, near[3]))
        if abs(V - v_prev) < opt.fold_tol:
            break
        v_prev = V
    if best is None:
        return None, "no parabola through the turning orbits"
    fine = N if prob.opt.fold_step is None else max(1, int(np.ceil(prob.unpack(best[0])[1] / prob.opt.fold_step)))
    basis = pts[k].subspace.basis if pts[k].subspace is not None else None
    return prob.evaluate(best[0], N, best[1], monodromy_steps=fine, basis=basis), "newton"


def locate_bifurcations(prob: OrbitProblem, br: Branch, opt: OrbitOptions) -> None:
    pts = br.points
    gaps = {b.index for b in br.bifurcations if b.kind == "non-smooth"}
    for k in range(1, len(pts) - 1):
        if _turns(pts, k, prob.opt.speed_scale):
            if gaps & {k - 1, k}:
                p = pts[k]
                br.bifurcations.append(Bifurcation("fold", p.speed, p.period, p.amplitude, p.multipliers, k,
                                                   "at the turning orbit, next to a non-smooth gap", False))
                continue
            pf, how = locate_fold(prob, pts, k, opt)
            if pf is not None:
                # the fold lies between orbits k - 1 and k, or between k and k + 1: by its section value
                s0, s1, sf = pts[k - 1].section_value, pts[k].section_value, pf.section_value
                i = k - 1 if min(s0, s1) <= sf <= max(s0, s1) else k
                br.bifurcations.append(Bifurcation("fold", pf.speed, pf.period, pf.amplitude, pf.multipliers, i,
                                                   how, pts[k].reliable or pf.reliable))
            else:
                p = pts[k]
                br.bifurcations.append(Bifurcation("fold", p.speed, p.period, p.amplitude, p.multipliers, k,
                                                   f"at the turning orbit ({how})", False))
    for k in range(len(pts) - 1):
        a, b = pts[k], pts[k + 1]
        if not (a.reliable and b.reliable):
            continue
        na = int(np.sum(a.floquet_exponents > prob.opt.neutral))
        nb = int(np.sum(b.floquet_exponents > prob.opt.neutral))
        near_fold = any(abs(f.index - k) <= 1 or abs(f.index - k - 1) <= 1 for f in br.folds())
        if na != nb and not (near_fold and abs(na - nb) == 1):
            more = a if na > nb else b
            kind = _classify(more.multipliers)
            ga = np.sort(np.log(np.abs(a.multipliers)))[::-1]
            gb = np.sort(np.log(np.abs(b.multipliers)))[::-1]
            i = min(na, nb)
            w = ga[i] / (ga[i] - gb[i]) if ga[i] != gb[i] else 0.5
            w = float(np.clip(w, 0.0, 1.0))
            br.bifurcations.append(Bifurcation(kind, a.speed + w * (b.speed - a.speed),
                                               a.period + w * (b.period - a.period),
                                               a.amplitude + w * (b.amplitude - a.amplitude), more.multipliers, k,
                                               "interpolated", True))
    br.bifurcations.sort(key=lambda b: b.index)


# --- v_n --------------------------------------------------------------------------------------------
@dataclass
class OrbitSearch:
    """All branches found and the v_n read off them (``v_nonlinear``, m/s, nan when none); ``status``
    (``converged``, ``not_found``, ``unreliable``, ``failed``) and ``message``; ``seeds``: what became of
    every seeding run; ``runs`` and ``simulated_s``: cost."""

    branches: list
    v_nonlinear: float
    status: str
    message: str
    seeds: list = field(default_factory=list)
    runs: int = 0
    simulated_s: float = 0.0
    resolution: float | None = None  # m/s, when v_n was decided by runs (else the fold tolerance)
    settled: list = field(default_factory=list)  # the runs that decided what follows below a stable end


@dataclass(frozen=True)
class StableEnd:
    """Where the lowest stable part over all branches ends (:func:`lowest_stable`): ``speed`` (m/s),
    ``description`` of what sets it, ``trusted`` (a located fold on reliable orbits, or a Hopf end),
    ``kind`` (``fold``, ``hopf``, a bifurcation's kind such as ``neimark-sacker``, ``branch-end``,
    ``lowest-orbit``; ``none`` when no stable orbit exists), ``orbit``: the stable orbit next to it,
    ``branch`` and ``bifurcation`` (if one ends it)."""

    speed: float
    description: str
    trusted: bool
    kind: str = "none"
    orbit: OrbitPoint | None = None
    branch: Branch | None = None
    bifurcation: Bifurcation | None = None


def lowest_stable(branches: list, speed_tol: float = 0.01) -> StableEnd:
    """The lowest stable orbit over all branches and what ends its stable part there: a located
    fold, or a branch end at the stationary solution (a Hopf point; within ``speed_tol`` m/s of the
    lowest stable speed, as on the constant-speed segment of a linear system's cycles), else another
    bifurcation (period doubling, Neimark-Sacker or branch point: what follows below it is for runs
    to decide, :mod:`railmbs.stability.stable_end`) or the lowest stable orbit itself, not trusted
    (the branch ended there)."""
    best = StableEnd(np.inf, "no stable periodic orbit on any branch", False)
    for br in branches:
        last = len(br.points) - 1
        for stable, i0, i1 in br.segments():
            if not stable:
                continue
            k = i0 + int(np.argmin([p.speed for p in br.points[i0:i1 + 1]]))
            p = br.points[k]
            cand = StableEnd(p.speed, f"the lowest stable orbit of {br.name} ({p.speed:.3f} m/s), where its "
                                      f"stability ends without a located fold", False, "lowest-orbit", p, br)
            ends_here = [b for b in br.bifurcations if b.index in (k - 1, k) and b.speed <= p.speed + 1e-9]
            ends = [(i, why) for i, why in ((0, br.ends[0]), (last, br.ends[1])) if i0 <= i <= i1]
            hopf = [i for i, why in ends if "stationary solution" in why and br.points[i].speed - p.speed <= speed_tol]
            if ends_here:
                bif = ends_here[0]
                desc = (f"the {bif.kind} of {br.name} at {bif.speed:.3f} m/s (period {bif.period:.4f} s, amplitude "
                        f"{bif.amplitude * 1e3:.2f} mm, largest multipliers "
                        f"{', '.join(f'{m:.4f}' for m in bif.multipliers[:2])})")
                cand = StableEnd(bif.speed, desc, bif.kind == "fold" and bif.located == "newton", bif.kind, p, br,
                                 bif)
            elif hopf:
                e = br.points[hopf[0]]
                cand = StableEnd(min(e.speed, p.speed), f"the stable end of {br.name} at the stationary solution "
                                                         f"({e.speed:.3f} m/s: a Hopf point)", True, "hopf", p, br)
            elif k in (0, last):
                why = br.ends[0] if k == 0 else br.ends[1]
                cand = StableEnd(p.speed, f"the end of {br.name} at {p.speed:.3f} m/s ({why})", False, "branch-end",
                                 p, br)
            if cand.speed < best.speed:
                best = cand
    return best


def branch_listing(branches: list, low_end: bool = False) -> str:
    """One line per branch for result messages: seed, orbits, speed range, folds (m/s); ``low_end``: also
    why its low end stopped."""
    def folds(br) -> str:
        speeds = ", ".join(f"{f.speed:.3f}" for f in br.folds())
        return f"folds at {speeds} m/s" if speeds else "no fold"

    return "; ".join(f"{br.name} ({br.seed}): {len(br.points)} orbits, {br.speeds.min():.2f}-"
                     f"{br.speeds.max():.2f} m/s, {folds(br)}" + (f" ({br.ends[0]})" if low_end else "")
                     for br in branches)


def orbit_search(model: Model, v_start: float, options: OrbitOptions | None = None, observe: str | None = None,
                 progress=None, seeds: list | None = None) -> OrbitSearch:
    """Seed, follow and analyse the periodic branches of ``model``; v_n is the lowest speed of a stable
    orbit on any of them (see the module docstring).

    Seeding runs start at ``options.seed_speeds`` (default: ``v_start`` and 0.85, 0.7, 0.55 of it,
    within the speed range) from every body displaced by each of ``options.seed_amplitudes`` (m).
    ``seeds``: further seeds as (speed m/s, full state) pairs, e.g. states of earlier runs.
    Where a branch loses stability other than at a fold, a run from the unstable orbit next to it,
    kicked sideways by SWITCH_KICK, may seed a further branch (up to ``options.max_switches``).
    ``progress(orbit)`` is called after every orbit. With ``options.shooting.workers`` > 1 the
    monodromy runs go to worker processes, stopped when the search ends."""
    holder: list = []
    try:
        return _orbit_search(model, v_start, options, observe, progress, seeds, holder)
    finally:
        for prob in holder:
            prob.close()


def _orbit_search(model: Model, v_start: float, options: OrbitOptions | None, observe: str | None,
                  progress, seeds: list | None, holder: list) -> OrbitSearch:
    """:func:`orbit_search`; the shooting problem it creates is put in ``holder``."""
    opt = options or OrbitOptions()
    v_lo = opt.v_min if opt.v_min is not None else 0.3 * v_start
    v_hi = opt.v_max if opt.v_max is not None else 1.3 * v_start
    if not v_lo < v_start <= v_hi:
        raise ValueError(f"v_start = {v_start} m/s must lie in the speed range ({v_lo}, {v_hi}] m/s")
    opt = replace(opt, v_min=v_lo, v_max=v_hi)
    speeds = opt.seed_speeds or tuple(v for v in (v_start, 0.85 * v_start, 0.7 * v_start, 0.55 * v_start)
                                      if v >= v_lo)
    starts = [(float(V), a, disturbed_everywhere(model, a)) for V in speeds for a in opt.seed_amplitudes]
    starts += [(float(V), None, np.asarray(x, float)) for V, x in (seeds or [])]
    prob = None
    branches, log = [], []
    for V_H in opt.hopf_speeds:
        label = f"Hopf point at {V_H:.2f} m/s"
        if prob is None:
            prob = OrbitProblem(model, observe, opt.shooting)
            holder.append(prob)
        try:
            p0 = seed_from_hopf(prob, V_H, opt.hopf_amplitude)
        except SolveError as exc:
            log.append(f"{label}: no periodic orbit ({exc})")
            continue
        name = f"branch {len(branches) + 1}"
        log.append(f"{label}: seeds {name} (amplitude {p0.amplitude * 1e3:.3f} mm at {p0.speed:.3f} m/s, period "
                   f"{p0.period:.4f} s)")
        branches.append(continue_branch(prob, p0, opt, name, label, progress, seed_stable=p0.stable))

    def seed_branch(V: float, x0: np.ndarray, label: str) -> bool:
        nonlocal prob
        if prob is None:
            prob = OrbitProblem(model, observe, opt.shooting)
            holder.append(prob)
        # straight track: the vehicle is symmetric about the centre line, so asymmetric orbits come in
        # mirror pairs (one branch each, the same stability and folds)
        mirror = None if model.track_is_curved() else float(prob.reduce(prob.template)[prob.j])
        seed = seed_from_run(prob, V, x0, opt.seed_time, opt.decay_threshold)
        if isinstance(seed, str):
            log.append(f"{label}: {seed}")
            return False
        z, T, amp = seed
        twin = _same_branch(branches, V, amp, T, z[prob.j], tol=0.01, mirror=mirror)
        if twin is not None:
            log.append(f"{label}: on {twin} (amplitude {amp * 1e3:.2f} mm, period {T:.4f} s)")
            return False
        if not branches:
            prob.period_scale = T
        try:
            p0 = solve_at_speed(prob, z, T, V)
        except SolveError as exc:
            log.append(f"{label}: no periodic orbit from the run's end ({exc}); the motion may be quasi-periodic "
                       f"or chaotic, or still transient")
            return False
        twin = _same_branch(branches, p0.speed, p0.amplitude, p0.period, p0.section_value, tol=0.005,
                            mirror=mirror)
        if twin is not None:
            log.append(f"{label}: converged onto {twin}")
            return False
        if p0.amplitude < opt.min_amplitude:
            log.append(f"{label}: converged onto the stationary solution")
            return False
        name = f"branch {len(branches) + 1}"
        log.append(f"{label}: seeds {name} (amplitude {p0.amplitude * 1e3:.2f} mm, period {p0.period:.4f} s)")
        branches.append(continue_branch(prob, p0, opt, name, label, progress))
        return True

    for V, a, x0 in starts:
        label = f"run at {V:.2f} m/s from {a * 1e3:.2f} mm" if a is not None else f"given state at {V:.2f} m/s"
        seed_branch(V, x0, label)
    # branch switching by runs: where a branch loses stability other than at a fold (branch point,
    # period doubling, Neimark-Sacker), a run from the unstable orbit next to it, kicked sideways,
    # settles on the attractor that took over (an asymmetric orbit at a symmetry-breaking branch point)
    kick = disturbed_everywhere(model, SWITCH_KICK) - disturbed_everywhere(model, 0.0)
    done, attempts = 0, 0
    while done < len(branches) and attempts < opt.max_switches:
        br = branches[done]
        done += 1
        for b, q in stability_losses(br):
            if attempts >= opt.max_switches or not opt.v_min <= q.speed <= opt.v_max:
                continue
            attempts += 1
            for sign in (1.0, -1.0):
                label = (f"run from {br.name}'s unstable orbit at {q.speed:.2f} m/s next to its {b.kind} at "
                         f"{b.speed:.2f} m/s, kicked {sign * SWITCH_KICK * 1e3:+.1f} mm")
                if seed_branch(q.speed, q.state + sign * kick, label):
                    break
    runs = prob.runs if prob else 0
    sim = prob.simulated if prob else 0.0
    if not branches:
        return OrbitSearch([], float("nan"), "not_found", "no periodic orbit found: " + "; ".join(log), log, runs,
                           sim)
    end = lowest_stable(branches)
    listing = branch_listing(branches)
    if not np.isfinite(end.speed):
        return OrbitSearch(branches, float("nan"), "not_found", f"{end.description}. Branches: {listing}", log, runs,
                           sim)
    if not end.trusted and end.kind in SETTLED_KINDS:
        from .stable_end import settle_end

        return settled_search(branches, end, settle_end(prob, end, opt), listing, log, prob)
    status = "converged" if end.trusted else "unreliable"
    msg = f"v_n = {end.speed:.3f} m/s, set by {end.description}. Branches: {listing}"
    if not end.trusted:
        msg += (". The end of the stable part is not a located fold on reliable orbits, so this speed is not "
                "a fold of the periodic branch")
    return OrbitSearch(branches, float(end.speed), status, msg, log, runs, sim)


SETTLED_KINDS = ("neimark-sacker", "period-doubling", "branch-point")  # stable ends below which runs decide


def settled_search(branches: list, end: StableEnd, settled, listing: str, log: list, prob: OrbitProblem) -> OrbitSearch:
    """The search's result where runs decided what follows below ``end``
    (:func:`railmbs.stability.stable_end.settle_end`'s ``settled``)."""
    v = settled.v_nonlinear
    head = f"v_n = {v:.3f} m/s" if np.isfinite(v) else "no v_n"
    return OrbitSearch(branches, float(v), settled.status, f"{head}: {settled.message}. Branches: {listing}", log,
                       prob.runs, prob.simulated, settled.resolution, settled.runs)


def orbit_options_from(options: CriticalSpeedOptions, v_start: float, v_linear: float | None = None,
                       v_max: float = np.inf) -> OrbitOptions:
    """The orbit method's options from the run-based ones: seeding runs of ``t_run`` (s) from
    ``disturbance`` (m; ``extended``: 0.5, 1 and 1.5 times it, both signs), decay threshold, the
    speed range [v_min, min(1.3 v_start, v_max)] (m/s), and branch switching at the Hopf point
    ``v_linear`` (m/s) when it is given and inside the range."""
    amps = tuple(start_disturbances(options))
    v_max = min(1.3 * v_start, v_max)
    hopf = (float(v_linear),) if v_linear is not None and options.v_min < v_linear < v_max else ()
    return OrbitOptions(seed_amplitudes=amps, seed_time=options.t_run, decay_threshold=options.decay_threshold,
                        v_min=options.v_min, v_max=v_max, hopf_speeds=hopf)
