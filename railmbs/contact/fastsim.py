"""FASTSIM: Kalker's simplified theory of rolling contact, discretised (Kalker 1982).

The ellipse (semi-axes ``a`` along the rolling direction x, ``b`` lateral) is cut into ``ny`` strips
parallel to x; each strip into ``nx`` elements. Material enters at the leading edge x = a(y) free of
traction; marching backwards, the traction grows by the rigid slip over the flexibility L,
``p -= dx * (xi_x - phi y, xi_y + phi x) / L`` (componentwise L1, L2, L3), and is cut back to the
traction bound ``mu p_z`` where it exceeds it (slip). Compiled (numba), one element at a time.

Traction bound: ``"parabolic"`` (Kalker's original, p_z = 2N/(pi a b) (1 - x^2/a^2 - y^2/b^2)) or
``"elliptic"`` (Hertzian, p_z = 3N/(2 pi a b) sqrt(...)).
Flexibilities: ``"three"`` (L1 = 8a/(3 C11 G), L2 = 8a/(3 C22 G), L3 = pi a sqrt(a/b)/(4 C23 G): the
linear limit equals Kalker's linear theory) or ``"single"`` (Kalker's weighted mean of the three).
With three flexibilities the traction in full slip points along (xi_x C11, xi_y C22), not along the
creepage; with one flexibility it points along the creepage but the linear slopes are only
approximate. CONTACT blends the two with the creepage size; that is not implemented here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._jit import njit
from .kalker import kalker_coefficients

DEFAULT_GRID = (40, 40)
BOUNDS = ("parabolic", "elliptic")
FLEXIBILITIES = ("three", "single")


@dataclass(frozen=True)
class FastsimResult:
    """Forces on the wheel ``Fx``, ``Fy`` (N), spin moment ``Mz`` (N m) and the fraction of the
    contact area in slip ``slip_fraction`` (-); tractions (Pa) on the element grid if requested."""

    Fx: float
    Fy: float
    Mz: float
    slip_fraction: float
    x: np.ndarray | None = None
    y: np.ndarray | None = None
    px: np.ndarray | None = None
    py: np.ndarray | None = None


def flexibilities(a: float, b: float, G: float, nu: float, coefficients=None) -> tuple[float, float, float]:
    """Kalker's flexibilities L1, L2, L3 (m/Pa) that reproduce the linear theory (``coefficients``:
    C11, C22, C23 if already known)."""
    c11, c22, c23 = kalker_coefficients(a / b, nu) if coefficients is None else coefficients
    return flexibilities_core(a, b, G, c11, c22, c23)


@njit(cache=True)
def flexibilities_core(a, b, G, c11, c22, c23):
    """L1, L2, L3 (m/Pa) from Kalker's coefficients (compiled)."""
    return 8 * a / (3 * c11 * G), 8 * a / (3 * c22 * G), math.pi * a * math.sqrt(a / b) / (4 * c23 * G)


@njit(cache=True)
def fastsim_core(xi_x, xi_y, phi, a, b, N, mu, G, c11, c22, c23, nx, ny, elliptic, single, PX, PY, XX):
    """FASTSIM's forces (Fx, Fy, Mz) on the wheel and the number of slipping elements (compiled; the
    one implementation behind :func:`fastsim` and the wheel-rail kernel). ``elliptic``: Hertzian
    traction bound (else parabolic); ``single``: Kalker's single weighted flexibility (else three).
    ``PX``, ``PY``, ``XX`` (nx, ny): filled with the tractions (Pa) and element x (m) when they have
    nx rows (pass (0, 0) arrays otherwise)."""
    if N <= 0.0:
        return 0.0, 0.0, 0.0, 0
    L1, L2, L3 = flexibilities_core(a, b, G, c11, c22, c23)
    if single:
        den = math.sqrt(xi_x**2 + xi_y**2 + phi**2 * a * b)
        L = (abs(xi_x) * L1 + abs(xi_y) * L2 + abs(phi) * math.sqrt(a * b) * L3) / den if den > 0 else L1
        L1 = L2 = L3 = L
    if elliptic:
        p0, power = 1.5 * N / (math.pi * a * b), 0.5
    else:
        p0, power = 2 * N / (math.pi * a * b), 1.0
    keep = PX.shape[0] == nx
    dy = 2 * b / ny
    Fx = Fy = Mz = 0.0
    nslip = 0
    for j in range(ny):
        yj = -b + (j + 0.5) * dy
        aj = a * math.sqrt(1 - (yj / b) ** 2)
        dx = 2 * aj / nx
        dA = dx * dy
        sx = xi_x / L1 - phi * yj / L3  # slip rate term constant along the strip
        px = py = 0.0
        for k in range(nx):
            x = aj - (k + 0.5) * dx
            step = dx * (0.5 if k == 0 else 1.0)
            xm = x + 0.5 * step
            px -= step * sx
            py -= step * (xi_y / L2 + phi * xm / L3)
            arg = 1 - (x / a) ** 2 - (yj / b) ** 2
            g = mu * p0 * (arg**power if arg > 0.0 else 0.0)
            mag = math.hypot(px, py)
            if mag > g:
                sc = g / mag if mag > 0 else 1.0
                px *= sc
                py *= sc
                nslip += 1
            Fx += px * dA
            Fy += py * dA
            Mz += (x * py - yj * px) * dA
            if keep:
                PX[k, j], PY[k, j], XX[k, j] = px, py, x
    return Fx, Fy, Mz, nslip


def fastsim(xi_x: float, xi_y: float, phi: float, a: float, b: float, N: float, mu: float,
            G: float = 8.2e10, nu: float = 0.28, nx: int = DEFAULT_GRID[0], ny: int = DEFAULT_GRID[1],
            bound: str = "parabolic", flexibility: str = "three",
            return_tractions: bool = False, coefficients=None) -> FastsimResult:
    """Tangential forces of one contact by FASTSIM.

    Parameters:

    - xi_x, xi_y: longitudinal and lateral creepage (-); phi: spin (1/m).
    - a, b: semi-axes (m), ``a`` along the rolling direction; N: normal force (N); mu: friction (-).
    - G: shear modulus (Pa); nu: Poisson ratio (-).
    - nx, ny: elements per strip and number of strips (grid size).
    - bound: ``"parabolic"`` or ``"elliptic"`` traction bound.
    - flexibility: ``"three"`` or ``"single"``.
    """
    if a <= 0 or b <= 0:
        raise ValueError(f"contact semi-axes must be positive (m), got a={a}, b={b}")
    if N < 0 or mu < 0:
        raise ValueError(f"normal force (N) and friction (-) must be >= 0, got N={N}, mu={mu}")
    if nx < 2 or ny < 2:
        raise ValueError(f"FASTSIM grid must have at least 2x2 elements, got {nx}x{ny}")
    if flexibility not in FLEXIBILITIES:
        raise ValueError(f"flexibility must be 'three' or 'single', got {flexibility!r}")
    if bound not in BOUNDS:
        raise ValueError(f"bound must be 'parabolic' or 'elliptic', got {bound!r}")
    if N == 0:
        return FastsimResult(0.0, 0.0, 0.0, 0.0)
    c11, c22, c23 = kalker_coefficients(a / b, nu) if coefficients is None else coefficients
    shape = (nx, ny) if return_tractions else (0, 0)
    PX, PY, XX = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    Fx, Fy, Mz, nslip = fastsim_core(float(xi_x), float(xi_y), float(phi), float(a), float(b), float(N), float(mu),
                                     float(G), float(c11), float(c22), float(c23), int(nx), int(ny),
                                     bound == "elliptic", flexibility == "single", PX, PY, XX)
    frac = nslip / (nx * ny)
    if return_tractions:
        yj = -b + (np.arange(ny) + 0.5) * (2 * b / ny)
        return FastsimResult(Fx, Fy, Mz, frac, XX, np.broadcast_to(yj, (nx, ny)).copy(), PX, PY)
    return FastsimResult(Fx, Fy, Mz, frac)
