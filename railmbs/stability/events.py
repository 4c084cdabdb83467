"""Events on a followed branch: folds (located by Newton at fixed section values), period
doublings, Neimark-Sacker and branch points (where the number of unstable multipliers changes,
classified by the multiplier that crossed), non-smooth gaps, and the stability of orbits whose
multipliers are unreliable (:func:`analyse_branch` does all of it)."""

from __future__ import annotations

import numpy as np

from ..options import OrbitOptions
from ..status import Status
from .branches import Bifurcation, Branch, turns_at
from .shooting import OrbitPoint, OrbitProblem, SolveError


def analyse_branch(prob: OrbitProblem, br: Branch, n_down: int, statuses: tuple, opt: OrbitOptions,
                   seed_stable: bool = True) -> Branch:
    """Status, message, non-smooth gaps, folds and other bifurcations of a followed branch whose seed is
    its orbit ``n_down``; stability inferred where the multipliers are unreliable."""
    pts = br.points
    why_down, why_up = br.ends
    bad = [s for s in statuses if s != Status.CONVERGED]
    br.status = bad[0] if bad else Status.CONVERGED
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


def classify_crossing(mu: np.ndarray) -> str:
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
        if turns_at(pts, k, prob.opt.speed_scale):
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
            kind = classify_crossing(more.multipliers)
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
