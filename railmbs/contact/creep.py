"""Tangential creep-force laws behind one interface.

Every law is a function ``law(xi_x, xi_y, phi, a, b, N, mu, G, nu, **options) -> CreepForces`` of

* creepages ``xi_x`` (longitudinal, -), ``xi_y`` (lateral, -) and spin ``phi`` (1/m), Kalker's
  definition (rigid slip velocity over rolling speed);
* contact ellipse semi-axes ``a`` (rolling direction) and ``b`` (lateral) in m;
* normal force ``N`` (N), friction coefficient ``mu`` (-), shear modulus ``G`` (Pa) and Poisson
  ratio ``nu`` (-) (the same material for wheel and rail).

It returns the forces exerted **on the wheel** in the contact plane, ``Fx``, ``Fy`` (N), and the spin
moment ``Mz`` (N m) about the contact normal; they oppose the creepage, e.g. Fx = -G a b C11 xi_x in
the linear range. All arguments broadcast (numpy arrays welcome) except FASTSIM, which loops.

The shear modulus defaults to G = E / (2 (1 + nu)) = 8.2e10 Pa for steel (E = 2.1e11 Pa, nu = 0.28).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._jit import njit
from .kalker import kalker_coefficients

G_STEEL = 8.2e10
NU_STEEL = 0.28


@dataclass(frozen=True)
class CreepForces:
    """Forces on the wheel in the contact plane: ``Fx``, ``Fy`` (N) and spin moment ``Mz`` (N m)."""

    Fx: np.ndarray
    Fy: np.ndarray
    Mz: np.ndarray

    def as_tuple(self):
        return self.Fx, self.Fy, self.Mz


def _check(a, b, N, mu, G):
    if not (a > 0 and b > 0):
        raise ValueError(f"contact semi-axes a, b must be positive (m), got {a}, {b}")
    if N < 0:
        raise ValueError(f"normal force N must be >= 0 (N), got {N}")
    if mu < 0:
        raise ValueError(f"friction coefficient mu must be >= 0 (-), got {mu}")
    if G <= 0:
        raise ValueError(f"shear modulus G must be positive (Pa), got {G}")


def _broadcast(core):
    """Turn a scalar core ``core(xi_x, xi_y, phi, a, b, N, mu, G, nu, coefficients, **options)`` into a
    law that also takes arrays (looping; a few microseconds per contact)."""

    def law(xi_x, xi_y, phi, a, b, N=0.0, mu=0.0, G: float = G_STEEL, nu: float = NU_STEEL, coefficients=None,
            **options) -> CreepForces:
        if N is None:
            N = 0.0
        if mu is None:
            mu = 0.0
        args = (xi_x, xi_y, phi, a, b, N, mu)
        if all(np.ndim(v) == 0 for v in args) and (coefficients is None or np.ndim(coefficients[0]) == 0):
            vals = [float(v) for v in args]
            _check(vals[3], vals[4], vals[5], vals[6], G)
            c = coefficients if coefficients is not None else kalker_coefficients(vals[3] / vals[4], nu)
            return CreepForces(*core(*vals, G, nu, c, **options))
        arr = np.broadcast_arrays(*(np.asarray(v, float) for v in args))
        shape = arr[0].shape
        flat = [v.ravel() for v in arr]
        if coefficients is None:
            cf = kalker_coefficients(flat[3] / flat[4], nu)
        else:
            cf = [np.broadcast_to(np.asarray(c, float), shape).ravel() for c in coefficients]
        out = np.empty((flat[0].size, 3))
        for k in range(flat[0].size):
            vals = [v[k] for v in flat]
            _check(vals[3], vals[4], vals[5], vals[6], G)
            out[k] = core(*vals, G, nu, (cf[0][k], cf[1][k], cf[2][k]), **options)
        return CreepForces(out[:, 0].reshape(shape), out[:, 1].reshape(shape), out[:, 2].reshape(shape))

    law.__doc__ = core.__doc__
    law.__name__ = core.__name__.lstrip("_")
    return law


@njit(cache=True)
def linear_core(xi_x, xi_y, phi, a, b, G, c11, c22, c23):
    """Kalker's linear forces (Fx, Fy, Mz) on the wheel with C33 from
    :func:`~railmbs.contact.kalker.spin_moment_coefficient` (compiled scalar core)."""
    ab = a * b
    sab = math.sqrt(ab)
    c33 = 32.0 / (15.0 * math.pi) * c23 * (a / b) ** -1.5
    return (-G * ab * c11 * xi_x, -G * ab * (c22 * xi_y + sab * c23 * phi),
            G * ab * sab * c23 * xi_y - G * ab * ab * c33 * phi)


@njit(cache=True)
def cubic_factor(F_lin, muN):
    """Johnson-Vermeulen cubic: F = mu N (u - u^2/3 + u^3/27) for u = F'/(mu N) < 3, else mu N.
    Returns F/F' (0 without normal force)."""
    if muN <= 0:
        return 0.0
    if F_lin <= 0:
        return 1.0
    u = F_lin / muN
    return 1.0 - u / 3.0 + u * u / 27.0 if u < 3.0 else 1.0 / u


@njit(cache=True)
def she_core(xi_x, xi_y, phi, a, b, N, mu, G, c11, c22, c23):
    """Shen-Hedrick-Elkins (Fx, Fy, Mz) (compiled scalar core of :func:`shen_hedrick_elkins`)."""
    fx, fy, mz = linear_core(xi_x, xi_y, phi, a, b, G, c11, c22, c23)
    f = cubic_factor(math.hypot(fx, fy), mu * N)
    return fx * f, fy * f, mz * f


@njit(cache=True)
def vermeulen_johnson_core(xi_x, xi_y, a, b, N, mu, G, c11, c22):
    """Vermeulen-Johnson (Fx, Fy, 0) (compiled scalar core of :func:`vermeulen_johnson`)."""
    fx = -G * a * b * c11 * xi_x
    fy = -G * a * b * c22 * xi_y
    f = cubic_factor(math.hypot(fx, fy), mu * N)
    return fx * f, fy * f, 0.0


@njit(cache=True)
def polach_core(xi_x, xi_y, phi, a, b, N, mu, G, c11, c22, c23, kA, kS, A_fric, B_fric, speed):
    """Polach (Fx, Fy, 0) (compiled scalar core of :func:`polach`; ``speed`` NaN: constant mu)."""
    sy_c = xi_y + phi * a if abs(xi_y + phi * a) > abs(xi_y) else xi_y
    sc = math.hypot(xi_x, sy_c)
    s = math.hypot(xi_x, xi_y)
    if not math.isnan(speed) and A_fric != 1.0:
        mu = mu * ((1 - A_fric) * math.exp(-B_fric * sc * speed) + A_fric)
    muN = mu * N
    if sc <= 0 or muN <= 0:
        return 0.0, 0.0, 0.0
    cj = math.hypot(c11 * xi_x / s, c22 * xi_y / s) if s > 0 else c22
    eps = math.pi * G * a * b * cj * sc / (4 * muN)
    Fres = 2 * muN / math.pi * (kA * eps / (1 + (kA * eps) ** 2) + math.atan(kS * eps))
    km = 1 + 6.3 * (1 - math.exp(-a / b))
    eps_m = 8 * b * math.sqrt(a * b) * G * c23 * abs(sy_c) / (3 * km * muN)
    de = (eps_m**2 - 1) / (eps_m**2 + 1)
    fys = 9.0 / 16.0 * a * muN * km * (eps_m * (-(de**3) / 3 + de**2 / 2 - 1.0 / 6.0) + (1 - de**2) ** 1.5 / 3.0)
    return -Fres * xi_x / sc, -(Fres * xi_y + fys * phi) / sc, 0.0


def _kalker_linear(xi_x, xi_y, phi, a, b, N, mu, G, nu, c, **_):
    """Kalker's linear theory (no saturation): Fx = -G ab C11 xi_x,
    Fy = -G ab (C22 xi_y + sqrt(ab) C23 phi), Mz = G (ab)^1.5 C23 xi_y - G (ab)^2 C33 phi."""
    return linear_core(xi_x, xi_y, phi, a, b, G, *c)


def _shen_hedrick_elkins(xi_x, xi_y, phi, a, b, N, mu, G, nu, c, **_):
    """Shen, Hedrick & Elkins (1983): the Kalker linear forces *including spin* in Fy, with their
    resultant saturated by the Johnson-Vermeulen cubic; both components and the spin moment are
    scaled by the same factor."""
    return she_core(xi_x, xi_y, phi, a, b, N, mu, G, *c)


def _vermeulen_johnson(xi_x, xi_y, phi, a, b, N, mu, G, nu, c, **_):
    """Vermeulen & Johnson (1964): cubic saturation of the resultant of the longitudinal and lateral
    creep forces, with Kalker's C11, C22 for the initial slopes; the theory has no spin, so ``phi``
    is ignored and Mz = 0."""
    return vermeulen_johnson_core(xi_x, xi_y, a, b, N, mu, G, c[0], c[1])


def _polach(xi_x, xi_y, phi, a, b, N, mu, G, nu, c, *, kA: float = 1.0, kS: float = 1.0, A_fric: float = 1.0,
            B_fric: float = 0.0, speed: float | None = None, **_):
    """Polach's method (Vehicle System Dynamics 33 (1999) 728-739; extended 2005).

    F = (2 N mu / pi) [kA eps / (1 + (kA eps)^2) + arctan(kS eps)] along the resultant creepage, with
    eps = pi G a b C_J s_C / (4 N mu); spin adds the lateral force of Polach's spin formula.
    ``kA``, ``kS`` (-): reduction factors of the 2005 extension (1 = original method).
    ``A_fric`` (-), ``B_fric`` (s/m): falling friction mu = mu0 [(1 - A) exp(-B w) + A] with the slip
    velocity w = s_C * ``speed`` (m/s); the default A = 1 keeps mu constant. Mz = 0.
    """
    return polach_core(xi_x, xi_y, phi, a, b, N, mu, G, *c, kA, kS, A_fric, B_fric,
                       math.nan if speed is None else float(speed))


def _fastsim(xi_x, xi_y, phi, a, b, N, mu, G, nu, c, **options):
    """FASTSIM (Kalker's simplified theory); see :func:`railmbs.contact.fastsim.fastsim`."""
    from .fastsim import fastsim

    r = fastsim(xi_x, xi_y, phi, a, b, N, mu, G=G, nu=nu, coefficients=c, **options)
    return r.Fx, r.Fy, r.Mz


kalker_linear = _broadcast(_kalker_linear)
shen_hedrick_elkins = _broadcast(_shen_hedrick_elkins)
vermeulen_johnson = _broadcast(_vermeulen_johnson)
polach = _broadcast(_polach)
fastsim_law = _broadcast(_fastsim)


CREEP_LAWS: dict[str, Callable[..., CreepForces]] = {
    "kalker": kalker_linear,
    "she": shen_hedrick_elkins,
    "vermeulen_johnson": vermeulen_johnson,
    "polach": polach,
    "fastsim": fastsim_law,
}
ALIASES = {"linear": "kalker", "shen_hedrick_elkins": "she", "vj": "vermeulen_johnson"}


SCALAR_LAWS = {"kalker": _kalker_linear, "she": _shen_hedrick_elkins, "vermeulen_johnson": _vermeulen_johnson,
               "polach": _polach, "fastsim": _fastsim}


def scalar_creep_law(name: str):
    """The scalar core of a law: ``core(xi_x, xi_y, phi, a, b, N, mu, G, nu, (C11, C22, C23), **options)``
    returning (Fx, Fy, Mz) as floats, without input checks (for simulation inner loops)."""
    get_creep_law(name)
    key = name.lower().replace("-", "_")
    return SCALAR_LAWS[ALIASES.get(key, key)]


def get_creep_law(name: str) -> Callable[..., CreepForces]:
    """The creep law called ``name`` (``kalker``, ``she``, ``vermeulen_johnson``, ``polach``, ``fastsim``)."""
    key = name.lower().replace("-", "_")
    key = ALIASES.get(key, key)
    if key not in CREEP_LAWS:
        raise ValueError(f"unknown creep law {name!r}; choose one of {', '.join(CREEP_LAWS)}")
    return CREEP_LAWS[key]


def creep_forces(law: str, xi_x, xi_y, phi, a, b, N, mu, G: float = G_STEEL, nu: float = NU_STEEL,
                 **options) -> CreepForces:
    """Evaluate the creep law ``law`` (see module docstring for arguments and units)."""
    return get_creep_law(law)(xi_x, xi_y, phi, a, b, N, mu, G=G, nu=nu, **options)
