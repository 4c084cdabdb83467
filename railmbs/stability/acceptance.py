"""True's acceptance speed: the lowest nonlinear critical speed over given parameter ranges."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

from ..engine import assemble
from ..status import Status
from .linear import linear_critical_speed
from .nonlinear import CriticalSpeedOptions, CriticalSpeedResult, nonlinear_critical_speed


@dataclass
class AcceptanceSpeedResult:
    """``v_acceptance`` (m/s): min of v_n over the parameter combinations in ``cases`` (each a dict
    of parameters with its :class:`CriticalSpeedResult`); ``status``/``message`` as usual."""

    v_acceptance: float
    worst: dict
    cases: list = field(default_factory=list)
    status: str = Status.NOT_FOUND
    message: str = ""


def acceptance_speed(build, ranges: dict, method: str = "continuation", v_min: float = 10.0, v_max: float = 160.0,
                     options: CriticalSpeedOptions | None = None,
                     v_start: float | None = None) -> AcceptanceSpeedResult:
    """Minimum of v_n over the grid of parameter values ``ranges`` (name -> list of values), with
    ``build(**params)`` returning a VehicleSpec (e.g. a builder script's vehicle function)."""
    if not ranges:
        raise ValueError("ranges must name at least one parameter with its values")
    names = list(ranges)
    cases = []
    for combo in itertools.product(*(ranges[n] for n in names)):
        params = dict(zip(names, combo, strict=True))
        model = assemble(build(**params), v_min)
        lin = linear_critical_speed(model, v_min, v_max, n=max(10, int((v_max - v_min) / 5) + 1))
        res: CriticalSpeedResult = nonlinear_critical_speed(model, method, v_start=v_start, v_linear=lin.v_linear,
                                                            options=options)
        cases.append((params, res))
    good = [(p, r) for p, r in cases if r.status == Status.CONVERGED and math.isfinite(r.v_nonlinear)]
    out = AcceptanceSpeedResult(float("nan"), {}, cases)
    if not good:
        out.message = "no parameter combination gave a converged critical speed"
        return out
    p, r = min(good, key=lambda pr: pr[1].v_nonlinear)
    out.v_acceptance, out.worst = r.v_nonlinear, p
    out.status = Status.CONVERGED if len(good) == len(cases) else Status.PARTIAL
    out.message = (f"minimum v_n {r.v_nonlinear:.2f} m/s at {p}; {len(good)} of {len(cases)} combinations converged")
    return out
