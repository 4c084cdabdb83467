"""Flange-climb derailment criterion: Nadal's limit on the ratio of lateral to vertical wheel force.

A wheel in flange contact climbs when the lateral force Y the rail exerts on it exceeds what the
flange can carry against the vertical force Q with friction mu at flange angle gamma:

    (Y/Q)_lim = (tan gamma - mu) / (1 + mu tan gamma)   (Nadal, 1896)

With gamma = 70 deg (the S1002 flange) and mu = 0.36 the limit is 1.20. It bounds the speeds at
which a curving steady state is admissible: above the speed where its quasi-static Y/Q passes the
limit, the vehicle would derail in the curve before it could hunt.
"""

from __future__ import annotations

import math

import numpy as np

from .model import Model

FLANGE_ANGLE = math.radians(70.0)  # rad, S1002 flange
FLANGE_FRICTION = 0.36  # -, wheel-flange friction of Nadal's limit


def nadal_limit(flange_angle: float = FLANGE_ANGLE, mu: float = FLANGE_FRICTION) -> float:
    """Nadal's Y/Q limit (-) for the flange angle ``flange_angle`` (rad, in (0, pi/2)) and
    friction coefficient ``mu`` (-, >= 0)."""
    if not 0.0 < flange_angle < math.pi / 2:
        raise ValueError(f"flange_angle must lie in (0, pi/2) rad, got {flange_angle}")
    if not mu >= 0.0:
        raise ValueError(f"mu (flange friction coefficient, -) must be >= 0, got {mu}")
    t = math.tan(flange_angle)
    return (t - mu) / (1.0 + mu * t)


NADAL_LIMIT = nadal_limit()


def y_over_q(model: Model, state: np.ndarray, t: float = 0.0) -> dict[str, tuple[float, float]]:
    """Y/Q (-) of the left and right wheel of every wheelset at ``state`` (length 2 n, SI) and time
    ``t`` (s) of the model's speed program (positive: the rail pushes the wheel towards the track
    centre, the flange-climbing sense; 0 for an unloaded wheel)."""
    x = np.asarray(state, float)
    n = model.n_coordinates
    q, v = x[:n], x[n:]
    out = {}
    for name, el in model.elements.items():
        st = el.observe(t, q, v, model.index(f"{name}.x"))
        out[name] = tuple(float(r) for r in st.y_over_q)
    return out


def worst_y_over_q(model: Model, state: np.ndarray, t: float = 0.0) -> tuple[float, str]:
    """Largest Y/Q (-) over all wheels at ``state`` and which wheel (``"wheelset name left"``)."""
    best, where = 0.0, ""
    for name, (left, right) in y_over_q(model, state, t).items():
        for side, r in (("left", left), ("right", right)):
            if r > best:
                best, where = r, f"{name} {side}"
    return best, where
