"""Automatic choice of the implicit solver's fixed step for one model and speed.

The generalized-alpha solver runs with a fixed step (:func:`railmbs.engine.simulate`); 2.5e-4 s
was validated on the Cooperrider truck, but most models allow larger steps: the hunting motion
(2-8 Hz) needs only a few hundred steps per period, and the stiff contact modes are damped by the
solver whatever the step. :func:`choose_implicit_step` measures it: from a state on the motion at the
given speed it integrates the same interval with a reference step and with larger candidate steps,
and takes the largest whose hunting envelope and frequency stay within ``tolerance`` of the
reference (benchmarks/bench_speed.py gives the study against DOPRI5 at rtol 1e-8).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..vehicle.specs import DryFrictionDamper, LoadProportionalFriction
from .model import Model
from .solve import REFERENCE_STEP, Trajectory, simulate

# a vehicle with any of these keeps the reference step: on the laden two-axle wagon (leaf-spring and
# link friction) the 2 ms step passed the check at its start speed (36.5 m/s), yet its continuation
# gave 22.11 m/s ('unreliable') where 0.25 ms finds the friction-sustained 0.3 mm motion down to
# 10 m/s (not_found, 13.36 m/s), measured 2026-12-20
FRICTION_ELEMENTS = (DryFrictionDamper, LoadProportionalFriction)

# s, tried from the largest. Why not larger: on the Cooperrider car a 4 ms step keeps the envelope
# at 80 m/s within 0.37 % of 0.25 ms, but a continuation with it reports a (numerical) derailment at
# 60 m/s, where the 0.25 ms and 2 ms runs decay (measured 2026-12-20): a check at one speed does not
# cover the flange impacts at the others, so the candidates stop at 2 ms, where the continuation v_n
# equals the 0.25 ms one (60.156 m/s).
CANDIDATES = (2e-3, 1e-3, 5e-4)


@dataclass(frozen=True)
class StepChoice:
    """The chosen fixed step ``step`` (s), ``status`` (``converged``: a candidate met the tolerance;
    ``reference``: none did, the reference step is returned; ``failed``: the reference run itself
    failed or derailed), ``message``, and per step tried (s) the relative envelope and frequency
    errors against the reference (``errors``)."""

    step: float
    status: str
    message: str
    errors: dict = field(default_factory=dict)


def envelope_and_frequency(tr: Trajectory, coordinate: str, window: float) -> tuple[float, float]:
    """Half the peak-to-peak (m or rad) of ``coordinate`` over the last ``window`` s of ``tr`` and its
    frequency (Hz) from upward crossings of the mean (nan with fewer than three crossings)."""
    i = tr.names.index(coordinate)
    sel = tr.t >= tr.t[-1] - window
    y, t = tr.q[sel, i], tr.t[sel]
    yc = y - y.mean()
    up = t[1:][(yc[:-1] < 0) & (yc[1:] >= 0)]
    f = (up.size - 1) / (up[-1] - up[0]) if up.size > 2 else float("nan")
    return 0.5 * float(np.ptp(y)), float(f)


def choose_implicit_step(model: Model, speed: float, state: np.ndarray | None = None, tolerance: float = 0.005,
                         candidates: tuple[float, ...] = CANDIDATES, reference_step: float = REFERENCE_STEP,
                         t_settle: float = 4.0, t_compare: float = 2.0, disturbance: float = 4.5e-3,
                         rtol: float = 1e-6, atol: float = 1e-8, start: np.ndarray | None = None) -> StepChoice:
    """The largest of ``candidates`` (s) whose run keeps the envelope and the frequency of the
    leading wheelset's lateral motion within ``tolerance`` (relative) of a run with
    ``reference_step`` (s), both over ``t_compare`` (s) from the same state at ``speed`` (m/s).

    That state is ``state`` or, by default, the end of a ``t_settle`` (s) reference-step run from a
    lateral ``disturbance`` (m) of the first wheelset (or from the state ``start``), so the comparison
    is made on the motion the search will see (hunting above the critical speed, a decay below). A
    motion that has decayed below 1 um is compared by its envelope only (no frequency to measure). A
    vehicle with dry-friction elements (:data:`FRICTION_ELEMENTS`) keeps ``reference_step`` (status
    ``reference``). The model's route position is restored afterwards."""
    if not 0 < tolerance < 1:
        raise ValueError(f"tolerance must lie in (0, 1) (relative), got {tolerance}")
    if not (reference_step > 0 and all(h > 0 for h in candidates)):
        raise ValueError(f"steps must be positive (s), got reference {reference_step}, candidates {candidates}")
    friction = [e.name for e in model.vehicle.suspensions if isinstance(e, FRICTION_ELEMENTS)]
    if friction:
        return StepChoice(reference_step, "reference", f"dry friction ({len(friction)} element(s), e.g. "
                          f"{friction[0]!r}): the step stays at the {reference_step * 1e3:g} ms reference (the "
                          f"stick-slip motion at other speeds is not covered by a check at one speed)")
    wheelsets = [ws.name for ws in model.vehicle.wheelsets]
    if not wheelsets:
        raise ValueError(f"{model.vehicle.name}: no wheelset to observe")
    coord = f"{wheelsets[0]}.y"
    s0 = model.position
    kw = {"speed": speed, "solver": "implicit", "rtol": rtol, "atol": atol, "output_step": 0.002}
    try:
        if state is None:
            x0 = model.disturbed_state(**{f"{wheelsets[0]}__y": disturbance}) if start is None else start
            settle = simulate(model, t_settle, x0, max_step=reference_step, position=s0, **kw)
            if settle.status != "completed":
                return StepChoice(reference_step, "failed", f"the settling run {settle.status}: {settle.message}")
            state = settle.final_state
        s1 = model.position
        ref = simulate(model, t_compare, state, max_step=reference_step, position=s1, **kw)
        if ref.status != "completed":
            return StepChoice(reference_step, "failed", f"the reference run {ref.status}: {ref.message}")
        e0, f0 = envelope_and_frequency(ref, coord, t_compare / 2)
        errors = {}
        for h in sorted(candidates, reverse=True):
            if h <= reference_step:
                continue
            tr = simulate(model, t_compare, state, max_step=h, position=s1, **kw)
            if tr.status != "completed":
                errors[h] = (float("nan"), float("nan"))
                continue
            e, f = envelope_and_frequency(tr, coord, t_compare / 2)
            de = abs(e / e0 - 1) if e0 > 1e-6 else abs(e - e0) / 1e-6
            df = abs(f / f0 - 1) if e0 > 1e-6 and np.isfinite(f0) and np.isfinite(f) else 0.0
            errors[h] = (de, df)
            if de <= tolerance and df <= tolerance:
                return StepChoice(h, "converged", f"implicit step {h * 1e3:g} ms: envelope within {de:.2%} and "
                                  f"frequency within {df:.2%} of {reference_step * 1e3:g} ms at {speed:g} m/s "
                                  f"(tolerance {tolerance:.1%})", errors)
        return StepChoice(reference_step, "reference", f"no candidate step within {tolerance:.1%} of the "
                          f"{reference_step * 1e3:g} ms reference at {speed:g} m/s; using the reference", errors)
    finally:
        model.speed.s0 = s0
