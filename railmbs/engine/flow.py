"""The flow map of an assembled model: x(t_end) from x(0) at constant speed, lean enough for shooting.

:func:`simulate` records every body and evaluates the contact history at every output time; the
periodic-orbit solver needs hundreds of runs over one period in which only the end state (and,
once per orbit, one coordinate's history) matters. :func:`flow` integrates with a *fixed* number of
steps over exactly ``t_end``, so the end state is a smooth function of the start state, the
duration and the speed (an adaptive step-size control is not, and finite differences of it are
noise), and reads the end state straight from Exudyn.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np

from ..options import FLOW_SOLVERS  # noqa: F401 - re-exported
from .model import Model
from .solve import _sensor_history, implicit_settings, solve_watched, start_run


@dataclass
class FlowResult:
    """End state of :func:`flow` (``state``: coordinates then velocities, SI), ``status``
    (``completed``, ``derailed``, ``failed``) and ``message``; with ``record``: the output times
    ``t`` (s), the coordinates ``q`` and velocities ``v`` (rows per output time)."""

    state: np.ndarray
    status: str
    message: str
    t: np.ndarray | None = None
    q: np.ndarray | None = None
    v: np.ndarray | None = None


def flow(model: Model, state: np.ndarray, t_end: float, speed: float, steps: int, solver: str = "rk4",
         newton_tol: float = 1e-10, record: int = 0) -> FlowResult:
    """Integrate ``model`` from ``state`` over ``t_end`` (s) at constant ``speed`` (m/s) in ``steps``
    equal steps.

    ``solver="rk4"``: Exudyn's classical Runge-Kutta RK44 (explicit; the step must stay below the
    stability limit of the stiffest mode, about 2.8 / |lambda|: elastic Hertz contact and spin creep
    allow 5e-4 s on the Cooperrider truck). Exudyn's DOPRI5 cannot serve here: with
    ``automaticStepSize=False`` it still adapts its step (measured: about 50 right-hand sides per
    0.001 s whatever the step count). ``"implicit"``: generalized-alpha (spectral radius 0.9, as
    :func:`simulate`) with full Newton iterations to the relative/absolute tolerance ``newton_tol``
    (tight, so the end state does not depend on how many iterations a step took; about 3 times
    slower than RK44 at the same step on the truck). ``record``: number of output intervals over
    the run at which all coordinates are kept (0: none, the end state only). A wheelset leaving its
    contact table ends the run as ``derailed``.
    """
    if not (t_end > 0 and np.isfinite(t_end)):
        raise ValueError(f"t_end must be positive (s), got {t_end}")
    if steps < 1:
        raise ValueError(f"steps must be at least 1, got {steps}")
    if solver not in FLOW_SOLVERS:
        raise ValueError(f"solver must be one of {FLOW_SOLVERS}, got {solver!r}")
    model.set_speed(speed, 0.0, 0.0)
    x0, ss = start_run(model, state)
    ti = ss.timeIntegration
    ti.startTime, ti.endTime = 0.0, float(t_end)
    ti.numberOfSteps = int(steps)
    ti.automaticStepSize = False
    ss.solution.sensors.writePeriod = float(t_end) / record if record else 2.0 * float(t_end)
    if solver == "rk4":
        ti.explicit.computeEndOfStepAccelerations = False
        kind = exu.DynamicSolverType.RK44
    else:
        kind = implicit_settings(ti, newton_tol, newton_tol, modified_newton=False)
    status, message = solve_watched(model, ss, kind, f"integrated {t_end:g} s in {steps} steps",
                                    f"Exudyn's {solver} integration did not complete (Newton failure)")
    sd = model.mbs.systemData
    end = np.concatenate([np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t())])
    out = FlowResult(end, status, message)
    if record:
        out.t, out.q, out.v = _sensor_history(model, x0)
    return out
