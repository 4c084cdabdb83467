"""Equivalent conicity from a rolling-radius-difference function Delta r(y).

* :func:`en15302_conicity`: the EN 15302 integral method. The kinematic (Klingel) motion of the
  wheelset, ``y'' + Delta r(y) / (e r0) = 0`` over the distance travelled, has the first integral
  ``y'^2 / 2 + V(y) / (e r0) = const`` with ``V(y) = int Delta r dy``. For an amplitude ŷ the
  turning points y1 < y2 satisfy V(y1) = V(y2), y2 - y1 = 2 ŷ (around the equilibrium where
  Delta r = 0, which is off-centre for asymmetric wheelsets). The wavelength L gives
  ``tan(gamma_e) = 2 e r0 (pi / L)^2 = pi^2 / I^2`` with ``I = int_{y1}^{y2} dy / sqrt(V(y2) - V(y))``:
  the product e r0 cancels, so only Delta r(y) is needed.
* :func:`harmonic_conicity`: harmonic linearisation (describing function) of Delta r(y)/2 for
  y = ŷ sin(theta): ``lambda_h = 1/(pi ŷ) int_0^{2pi} Delta r(ŷ sin theta) / 2 sin theta dtheta``.

Delta r is interpolated linearly between the given points (SI: m). Amplitudes whose turning points
leave the data range give ``nan`` (no extrapolation).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq


def _check(y, dr):
    y = np.asarray(y, float)
    dr = np.asarray(dr, float)
    if y.ndim != 1 or y.shape != dr.shape or y.size < 3:
        raise ValueError("y and delta_r must be 1-D arrays of equal length (at least 3 points)")
    if np.any(np.diff(y) <= 0):
        raise ValueError("y must be strictly increasing (m)")
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(dr))):
        raise ValueError("y and delta_r must be finite (m)")
    return y, dr


def _potential(y, dr):
    """V at the nodes (exact integral of the linear interpolant), origin at y[0]."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (dr[1:] + dr[:-1]) * np.diff(y))])


def _V(yq, y, dr, V):
    """Exact integral of the piecewise-linear Delta r from y[0] to yq."""
    yq = np.asarray(yq, float)
    i = np.clip(np.searchsorted(y, yq) - 1, 0, y.size - 2)
    h = yq - y[i]
    slope = (dr[i + 1] - dr[i]) / (y[i + 1] - y[i])
    return V[i] + dr[i] * h + 0.5 * slope * h * h


def equilibrium(y, dr) -> float:
    """Lateral position (m) of the kinematic equilibrium, where Delta r changes sign (closest to y = 0)."""
    y, dr = _check(y, dr)
    idx = np.flatnonzero(np.sign(dr[:-1]) * np.sign(dr[1:]) <= 0)
    if idx.size == 0:
        raise ValueError("Delta r(y) does not change sign: the wheelset has no kinematic equilibrium")
    best = None
    for i in idx:
        if dr[i] == dr[i + 1]:
            yc = 0.5 * (y[i] + y[i + 1])
        else:
            yc = y[i] - dr[i] * (y[i + 1] - y[i]) / (dr[i + 1] - dr[i])
        if best is None or abs(yc) < abs(best):
            best = yc
    return float(best)


def en15302_conicity(y, delta_r, amplitudes, n_quad: int = 4000) -> np.ndarray:
    """Equivalent conicity tan(gamma_e) (-) by the EN 15302 integral method.

    Parameters:

    - y: lateral displacements (m), strictly increasing.
    - delta_r: rolling radius difference r_left - r_right (m) at ``y`` (positive for y > 0).
    - amplitudes: wheelset lateral amplitudes ŷ (m).
    - n_quad: quadrature points over the half period.
    """
    y, dr = _check(y, delta_r)
    amps = np.atleast_1d(np.asarray(amplitudes, float))
    if np.any(amps <= 0):
        raise ValueError("amplitudes must be positive (m)")
    V = _potential(y, dr)
    yc = equilibrium(y, dr)
    out = np.full(amps.shape, np.nan)
    # Gauss-Chebyshev-like substitution y = c + h sin(t) removes the endpoint singularities
    t = (np.arange(n_quad) + 0.5) / n_quad * np.pi - 0.5 * np.pi
    for k, A in enumerate(amps):
        def f(y2, A=A):
            return float(_V(y2, y, dr, V) - _V(y2 - 2 * A, y, dr, V))

        lo, hi = max(yc, y[0] + 2 * A), min(yc + 2 * A, y[-1])
        if lo >= hi:
            continue
        flo, fhi = f(lo), f(hi)
        if flo * fhi > 0:
            continue
        y2 = brentq(f, lo, hi, xtol=1e-13)
        y1 = y2 - 2 * A
        c = 0.5 * (y1 + y2)
        E = float(_V(y2, y, dr, V))
        yy = c + A * np.sin(t)
        gap = E - _V(yy, y, dr, V)
        if np.any(gap <= 0):
            continue  # a second well inside the swing: no simple periodic motion
        integrand = A * np.cos(t) / np.sqrt(gap)
        I_half = np.sum(integrand) * (np.pi / n_quad)
        out[k] = np.pi**2 / I_half**2
    return out


def harmonic_conicity(y, delta_r, amplitudes, centre: float = 0.0, n: int = 2048) -> np.ndarray:
    """Equivalent conicity by harmonic linearisation of Delta r(y)/2 about ``centre`` (m)."""
    y, dr = _check(y, delta_r)
    amps = np.atleast_1d(np.asarray(amplitudes, float))
    th = (np.arange(n) + 0.5) * 2 * np.pi / n
    out = np.full(amps.shape, np.nan)
    for k, A in enumerate(amps):
        yy = centre + A * np.sin(th)
        if yy.min() < y[0] or yy.max() > y[-1]:
            continue
        val = np.interp(yy, y, dr) - np.interp(centre, y, dr)
        out[k] = np.sum(0.5 * val * np.sin(th)) * (2 * np.pi / n) / (np.pi * A)
    return out


def table_conicity(table, amplitudes, method: str = "en15302") -> np.ndarray:
    """Equivalent conicity (-) of a :class:`~railmbs.contact.table.ContactTable` at amplitudes (m)."""
    if method == "en15302":
        return en15302_conicity(table.y, table.delta_r(), amplitudes)
    if method == "harmonic":
        return harmonic_conicity(table.y, table.delta_r(), amplitudes)
    raise ValueError(f"method must be 'en15302' or 'harmonic', got {method!r}")
