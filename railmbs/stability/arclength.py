"""Pseudo-arclength continuation of periodic orbits in the speed: predictor along the tangent (then
the secant), Newton-Broyden corrector on the hyperplane normal to it, step control, stepping over or
bridging non-smooth points, stop rules (speed range, stationary solution, retracing, past a fold),
and the multipliers where they decide on a branch followed with lean orbits."""

from __future__ import annotations

import numpy as np

from ..options import OrbitOptions
from ..status import Status
from .branches import Branch, turns_at
from .events import analyse_branch
from .seeding import seed_from_run, solve_at_speed
from .shooting import OrbitPoint, OrbitProblem, SolveError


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


def retraced(pts: list) -> OrbitPoint | None:
    """The earlier orbit of this direction next to which the last one repeats the path followed
    before (not counting its two predecessors): at its speed, the amplitude and section value
    interpolated between two earlier orbits agree within 0.1 % of the amplitude, the period within
    5e-4, the stability is the same and the largest multiplier's modulus within 5e-3 (the two sides of
    a fold are as close in speed and amplitude, but a multiplier lies on either side of 1 there).
    None when the last orbit is new."""
    q = pts[-1]
    if not q.multipliers.size:
        return retraced_lean(pts)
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


def retraced_lean(pts: list) -> OrbitPoint | None:
    """:func:`retraced` for a last orbit without multipliers (a lean orbit): it repeats the path when its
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
        back = retraced(pts)
        if back is not None:
            return pts, (f"turned back onto its own orbits near {q.speed:.2f} m/s (at {back.speed:.2f} m/s, "
                         f"{back.amplitude * 1e3:.2f} mm; a branch point, where the corrector went back along "
                         f"the same orbits)"), Status.CONVERGED
        if q.amplitude < opt.min_amplitude or (q.section_value - eq) * (pts[-2].section_value - eq if len(pts) > 1
                                                                       else p0.section_value - eq) < 0:
            # shrunk to, or passed through, the stationary solution (the section value changed sign)
            return pts, (f"reached the stationary solution (amplitude {q.amplitude * 1e3:.3f} mm) at "
                         f"{q.speed:.2f} m/s: a Hopf point"), Status.CONVERGED
        if past_fold is not None:
            k_low = int(np.argmin([p.speed for p in pts]))
            if q.speed >= min(pts[k_low].speed, p0.speed) + past_fold and k_low <= len(pts) - 3 and \
                    pts[k_low].speed < p0.speed:
                return pts, (f"turned at {pts[k_low].speed:.3f} m/s and rose {q.speed - pts[k_low].speed:.2f} m/s "
                             f"above it (the targeted search stops {past_fold:g} m/s past the fold)"), Status.CONVERGED
        if v_min is not None and q.speed < v_min:
            return pts, f"left the speed range below v_min = {v_min} m/s", Status.CONVERGED
        if v_max is not None and q.speed > v_max:
            return pts, f"left the speed range above v_max = {v_max} m/s", Status.CONVERGED
    return pts, f"stopped after {opt.max_points} orbits", Status.CONVERGED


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
        if turns_at(pts, k, prob.opt.speed_scale):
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
