"""Slopes of the contact table's columns at its rows, for the kernel's cubic Hermite interpolation.

The kernel evaluates every column between rows i and i+1 as the cubic Hermite polynomial of the two
rows' values and slopes (:meth:`WheelRailElement._prepare_table`); the slopes decide how smooth the
interpolant is:

* ``"pchip"``: monotone piecewise cubic Hermite (Fritsch-Carlson, scipy's PCHIP): C1, no overshoot at
  jumps, but the second derivative jumps at every row, so the wheel-rail forces' derivatives have a
  kink at every row;
* ``"spline"``: cubic splines (C2) over the stretches between a column's jumps. A jump is an interval
  whose change is more than :data:`JUMP_RATIO` times the larger change of its two neighbours
  (a contact point that moves to another zone, an inactive contact slot's 1 m gap); across it the
  column keeps PCHIP's C1 Hermite cubic, so a jump is regularised over one row spacing, exactly as
  with ``"pchip"``, and each spline is clamped to PCHIP's slopes at its two ends (C1 there). A
  stretch shorter than four rows keeps PCHIP's slopes.

Slopes are in the column's unit per metre of lateral displacement.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline, PchipInterpolator

from ..vehicle.specs import TABLE_INTERPOLATIONS as INTERPOLATIONS

JUMP_RATIO = 10.0
SLOPE_TOLERANCE = 0.2
MAX_PASSES = 30


def _jumps(col: np.ndarray) -> np.ndarray:
    """Indices i of the intervals (i, i+1) where ``col`` jumps (see the module docstring)."""
    d = np.abs(np.diff(col))
    if d.size < 3:
        return np.zeros(0, int)
    floor = 1e-12 * max(float(np.max(np.abs(col))), 1e-300)
    nb = np.maximum(np.concatenate([[0.0], d[:-1]]), np.concatenate([d[1:], [0.0]]))
    return np.flatnonzero((d > JUMP_RATIO * nb) & (d > floor))


def _clamped_splines(y: np.ndarray, col: np.ndarray, pchip: np.ndarray, held: np.ndarray) -> np.ndarray:
    """Slopes of cubic splines over the stretches between the rows ``held`` (bool), clamped there to
    PCHIP's slopes; stretches shorter than four rows keep PCHIP's slopes."""
    s = pchip.copy()
    rows = np.flatnonzero(held)
    for a, b in zip(rows[:-1], rows[1:], strict=True):
        if b - a >= 3:
            sp = CubicSpline(y[a:b + 1], col[a:b + 1], bc_type=((1, pchip[a]), (1, pchip[b])))
            s[a + 1:b] = sp(y[a + 1:b], 1)
    return s


def _spline_column(y: np.ndarray, col: np.ndarray, pchip: np.ndarray) -> np.ndarray:
    held = np.zeros(y.size, bool)
    held[[0, -1]] = True
    cuts = _jumps(col)
    held[cuts] = held[cuts + 1] = True
    # local scale of the slope at each row: the larger of its two secants
    sec = np.abs(np.diff(col)) / np.diff(y)
    scale = np.maximum(np.concatenate([sec[:1], sec]), np.concatenate([sec, sec[-1:]]))
    floor = 1e-9 * max(float(np.max(np.abs(col))), 1e-300) / (y[-1] - y[0])
    for _ in range(MAX_PASSES):
        s = _clamped_splines(y, col, pchip, held)
        bad = (np.abs(s - pchip) > SLOPE_TOLERANCE * scale + floor) & ~held
        if not bad.any():
            return s
        held |= bad
    return _clamped_splines(y, col, pchip, held)


def row_slopes(y: np.ndarray, data: np.ndarray, method: str = "pchip") -> np.ndarray:
    """Slopes d(data)/dy at the rows ``y`` (m), columns of ``data`` independently, by ``method``
    (one of :data:`INTERPOLATIONS`)."""
    if method not in INTERPOLATIONS:
        raise ValueError(f"interpolation must be one of {', '.join(INTERPOLATIONS)}, got {method!r}")
    pchip = PchipInterpolator(y, data, axis=0).derivative()(y)
    if method == "pchip":
        return pchip
    out = np.empty_like(pchip)
    for j in range(data.shape[1]):
        out[:, j] = _spline_column(y, data[:, j], pchip[:, j])
    return out


def hermite_coefficients(y: np.ndarray, data: np.ndarray, method: str = "pchip") -> np.ndarray:
    """The kernel's table: per interval i and column j the cubic c0 + c1 w + c2 w^2 + c3 w^3 in
    w = (y - y[i]) / dy in [0, 1], shape (rows - 1, 4, columns); uniform rows ``y`` (m)."""
    dy = float(y[1] - y[0])  # as ContactTable.dy, which the kernel divides by
    m = row_slopes(y, data, method) * dy
    a, b, da, db = data[:-1], data[1:], m[:-1], m[1:]
    return np.ascontiguousarray(np.stack([a, da, 3 * (b - a) - 2 * da - db, 2 * (a - b) + da + db], axis=1))


def evaluate(coef: np.ndarray, y0: float, dy: float, y, derivative: int = 0) -> np.ndarray:
    """Columns (or their ``derivative``-th derivative in y, 0-2) of :func:`hermite_coefficients`'s
    table at the lateral displacements ``y`` (m) inside the table; rows of the result follow ``y``."""
    y = np.atleast_1d(np.asarray(y, float))
    u = (y - y0) / dy
    i = np.clip(np.floor(u).astype(int), 0, coef.shape[0] - 1)
    w = (u - i)[:, None]
    c = coef[i]
    if derivative == 0:
        return ((c[:, 3] * w + c[:, 2]) * w + c[:, 1]) * w + c[:, 0]
    if derivative == 1:
        return (c[:, 1] + (2 * c[:, 2] + 3 * c[:, 3] * w) * w) / dy
    if derivative == 2:
        return (2 * c[:, 2] + 6 * c[:, 3] * w) / dy**2
    raise ValueError(f"derivative must be 0, 1 or 2, got {derivative}")
