"""The dry-friction wheelset of the UQ studies (../shared/references/uq_wheelset.md, after True &
Asmund 2002 and Bigoni's UQ paper): lateral and yaw motion of one wheelset tied to a car body moving
straight at speed V by two lateral springs and a dry-friction damper, on a straight track with a
sinusoidal lateral irregularity, with a saturating (Vermeulen-Johnson-type cubic) creep law.

Written in railmbs's conventions (x forward, y left, yaw about z), state x = (y, y', psi, psi'):

    y_r = y - a sin(2 pi V t / l)                 wheelset relative to the irregular track (m)
    nu_y = y_r' / V - psi                          lateral creepage
    nu_x = l0 psi' / V + conicity y_r / r0         longitudinal creepage (left wheel; right: -nu_x)
    nu_r = sqrt((nu_x / psi_x)^2 + (nu_y / psi_y)^2)
    F_r = C nu_r (1 - C nu_r / (3 mu_t) + (C nu_r)^2 / (27 mu_t^2))  if C nu_r < 3 mu_t, else mu_t
    F_x = nu_x F_r / (psi_x nu_r),  F_y = nu_y F_r / (psi_y nu_r)     per wheel (N)
    F_in = -2 F_y - 2 K_s y                        (two springs to the car body)
    F_d  = F_st sech(alpha y') + F_sl (1 - sech(alpha y')),  F_sl = -sign(y') mu_d N,
           F_st = -sign(F_in) mu_s N if |F_in| > mu_s N else -F_in
    m y'' = F_in + F_d,    I psi'' = -2 l0 F_x

Differences from the source, on purpose: the source prints nu_x in place of nu_r inside F_r's
bracket, which makes F_r jump at C nu_r = 3 mu_t (a typo; nu_r is used); the source's two creepage
labels are swapped against ours; the springs and the damper act between the wheelset and the car
body, so they see the absolute y and y' (the source writes the relative ones), while the contact
sees the motion relative to the rails. Without friction and irregularity the linear model is
Wickens' wheelset with k_y = 2 K_s, k_psi = 0 and linear creep coefficients f11 = C / psi_x,
f22 = C / psi_y (tested), and its centred motion loses stability at the Hopf speed found by the
eigenvalues.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit


@dataclass(frozen=True)
class FrictionWheelset:
    """Parameters (SI). Wheelset: ``m`` (kg), ``I`` yaw inertia (kg m^2), ``l0`` half distance of
    the contact points (m), ``r0`` rolling radius (m), ``conicity`` (-). Suspension: ``Ks`` (N/m,
    each of two lateral springs), friction normal force ``N`` (N), ``mu_s``, ``mu_d`` static and
    dynamic friction coefficients (-), ``alpha`` (s/m) sharpness of the stick-slip switch. Creep:
    ``C`` (N), ``mu_t`` (N, saturation force of a wheel), ``psi_x``, ``psi_y`` (-) scaling of the
    longitudinal and lateral creepage. Track: irregularity amplitude ``a`` (m) and wavelength ``l`` (m).
    """

    m: float = 1022.0
    I: float = 678.0
    l0: float = 0.7163
    r0: float = 0.4572
    conicity: float = 0.05
    Ks: float = 1.823e6
    N: float = 10_000.0
    mu_s: float = 0.2
    mu_d: float = 0.15
    alpha: float = 1000.0
    C: float = 1.2105e7
    mu_t: float = 9990.0
    psi_x: float = 1.0
    psi_y: float = 1.2105e7 / 1.0893e7
    a: float = 0.0
    l: float = 20.0
    name: str = field(default="dry-friction wheelset", compare=False)

    def __post_init__(self) -> None:
        units = {"m": "kg", "I": "kg m^2", "l0": "m", "r0": "m", "conicity": "-", "C": "N", "mu_t": "N",
                 "psi_x": "-", "psi_y": "-", "l": "m", "alpha": "s/m"}
        for k, u in units.items():
            v = getattr(self, k)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{k} must be positive ({u}), got {v}")
        for k, u in {"Ks": "N/m", "N": "N", "mu_s": "-", "mu_d": "-", "a": "m"}.items():
            v = getattr(self, k)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{k} must be zero or positive ({u}), got {v}")
        if self.mu_d > self.mu_s:
            raise ValueError(f"the dynamic friction coefficient mu_d = {self.mu_d} must not exceed the static "
                             f"mu_s = {self.mu_s}")

    @property
    def f11(self) -> float:
        """Linear longitudinal creep coefficient per wheel (N)."""
        return self.C / self.psi_x

    @property
    def f22(self) -> float:
        """Linear lateral creep coefficient per wheel (N)."""
        return self.C / self.psi_y

    def without_friction(self) -> FrictionWheelset:
        return replace(self, N=0.0)

    def vector(self) -> np.ndarray:
        """The parameters as the kernel's array (order of :data:`KERNEL_ORDER`)."""
        return np.array([getattr(self, k) for k in KERNEL_ORDER], float)

    def creep(self, nu_x: float, nu_y: float) -> tuple[float, float]:
        """Longitudinal and lateral creep force of the left wheel (N) at the creepages."""
        fx, fy = _creep(nu_x, nu_y, self.vector())
        return float(fx), float(fy)

    def forces(self, t: float, x, V: float) -> dict:
        """Forces (N, N m) at time t (s), state x = (y, y', psi, psi') and speed V (m/s): ``F_in``
        (creep and springs), ``F_d`` (damper), ``M_z`` (creep yaw moment), creepages ``nu_x``, ``nu_y``."""
        out = _forces(float(t), np.asarray(x, float), float(V), self.vector())
        return dict(zip(("F_in", "F_d", "M_z", "nu_x", "nu_y"), map(float, out), strict=True))

    def rhs(self, V: float):
        """f(t, x) of the first-order system at speed V (m/s)."""
        p = self.vector()

        def f(t, x):
            return _rhs(float(t), np.asarray(x, float), float(V), p)

        return f

    def jacobian(self, V: float, x0=(0.0, 0.0, 0.0, 0.0), h: float = 1e-10) -> np.ndarray:
        """Central-difference Jacobian of the frictionless, irregularity-free system at x0 and V (steps
        ``h`` in m, m/s, rad, rad/s: the cubic creep law softens at first order in |nu|, so the
        steps must be small for the linearisation at the centre)."""
        f = replace(self, N=0.0, a=0.0).rhs(V)
        x0 = np.asarray(x0, float)
        return np.column_stack([(f(0.0, x0 + h * e) - f(0.0, x0 - h * e)) / (2 * h) for e in np.eye(4)])

    def linear_critical_speed(self, v_min: float = 1.0, v_max: float = 500.0, n: int = 100) -> float:
        """Hopf speed (m/s) of the centred motion without friction and irregularity: where the
        largest real part of the eigenvalues crosses zero (scan of ``n`` speeds, then Brent);
        inf when stable up to ``v_max``, nan when unstable already at ``v_min``."""
        from scipy.optimize import brentq

        def g(V):
            return float(np.max(np.linalg.eigvals(self.jacobian(V)).real))

        vs = np.linspace(v_min, v_max, n)
        gs = [g(v) for v in vs]
        if gs[0] > 0:
            return math.nan
        for i in range(1, n):
            if gs[i] > 0:
                return float(brentq(g, vs[i - 1], vs[i], xtol=1e-6))
        return math.inf

    def simulate(self, V: float, t_end: float, x0=(1e-3, 0.0, 0.0, 0.0), t0: float = 0.0, dt: float = 1e-4,
                 every: int = 10) -> Trajectory:
        """Trajectory from x0 over [t0, t0 + t_end] at speed V (m/s): classical Runge-Kutta with the
        fixed step ``dt`` (s; the stick-slip switch makes the system stiff, with an eigenvalue of
        about mu_s N alpha / m, so ``dt`` must stay well below 2.8 m / (mu_s N alpha)); every
        ``every``-th step kept. ``status`` is ``failed`` when the state leaves the finite numbers."""
        limit = 2.78 * self.m / max(self.mu_s * self.N * self.alpha, 1e-300)
        if not 0 < dt < limit:
            raise ValueError(f"dt = {dt} s must be positive and below the explicit stability limit {limit:.3g} s "
                             f"of the friction switch (2.78 m / (mu_s N alpha))")
        n = max(1, int(round(t_end / dt)))
        t, x = _rk4(self.vector(), float(V), np.asarray(x0, float), float(t0), float(dt), n, int(every))
        ok = bool(np.all(np.isfinite(x)))
        return Trajectory(t, x.T, "converged" if ok else "failed", "" if ok else "the state became non-finite")


@dataclass
class Trajectory:
    """Times ``t`` (s) and states ``y`` (4, n): y, y' (m, m/s), psi, psi' (rad, rad/s)."""

    t: np.ndarray
    y: np.ndarray
    status: str = "converged"
    message: str = ""

    @property
    def success(self) -> bool:
        return self.status == "converged"


#: kernel parameter order
KERNEL_ORDER = ("m", "I", "l0", "r0", "conicity", "Ks", "N", "mu_s", "mu_d", "alpha", "C", "mu_t", "psi_x", "psi_y",
                "a", "l")


@njit(cache=True)
def _creep(nu_x, nu_y, p):
    psi_x, psi_y, C, mu_t = p[12], p[13], p[10], p[11]
    nr = math.sqrt((nu_x / psi_x) ** 2 + (nu_y / psi_y) ** 2)
    if nr == 0.0:
        return 0.0, 0.0
    s = C * nr
    Fr = s * (1 - s / (3 * mu_t) + s * s / (27 * mu_t * mu_t)) if s < 3 * mu_t else mu_t
    return nu_x * Fr / (psi_x * nr), nu_y * Fr / (psi_y * nr)


@njit(cache=True)
def _forces(t, x, V, p):
    y, yd, psi, psid = x[0], x[1], x[2], x[3]
    l0, r0, lam, Ks, N, mu_s, mu_d, alpha, a, lw = p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[14], p[15]
    w = 2 * math.pi * V / lw
    yr = y - a * math.sin(w * t)
    yrd = yd - a * w * math.cos(w * t)
    nu_y = yrd / V - psi
    nu_x = l0 * psid / V + lam * yr / r0
    Fx, Fy = _creep(nu_x, nu_y, p)
    F_in = -2 * Fy - 2 * Ks * y
    lim = mu_s * N
    F_st = -math.copysign(lim, F_in) if abs(F_in) > lim else -F_in
    F_sl = -mu_d * N * (1.0 if yd > 0 else (-1.0 if yd < 0 else 0.0))
    sech = 1.0 / math.cosh(min(alpha * abs(yd), 700.0))
    F_d = F_st * sech + F_sl * (1 - sech)
    return np.array([F_in, F_d, -2 * l0 * Fx, nu_x, nu_y])


@njit(cache=True)
def _rhs(t, x, V, p):
    F = _forces(t, x, V, p)
    return np.array([x[1], (F[0] + F[1]) / p[0], x[3], F[2] / p[1]])


@njit(cache=True)
def _rk4(p, V, x0, t0, dt, n, every):
    m = n // every + 1
    ts = np.empty(m)
    xs = np.empty((m, 4))
    x = x0.copy()
    t = t0
    ts[0] = t
    xs[0] = x
    k = 1
    for i in range(1, n + 1):
        k1 = _rhs(t, x, V, p)
        k2 = _rhs(t + dt / 2, x + dt / 2 * k1, V, p)
        k3 = _rhs(t + dt / 2, x + dt / 2 * k2, V, p)
        k4 = _rhs(t + dt, x + dt * k3, V, p)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t = t0 + i * dt
        if i % every == 0:
            ts[k] = t
            xs[k] = x
            k += 1
    return ts[:k], xs[:k]


def amplitude(sol, fraction: float = 0.25) -> float:
    """Half the peak-to-peak lateral displacement (m) over the last ``fraction`` of a run."""
    y = sol.y[0]
    k = int(len(y) * (1 - fraction))
    return float(np.ptp(y[k:]) / 2)


def hunting_amplitude(w: FrictionWheelset, V: float, t_run: float = 30.0, x0=(8e-3, 0.0, 0.0, 0.0),
                      fraction: float = 0.2) -> float:
    """Lateral amplitude (m, half peak-to-peak over the last ``fraction`` of the run) after
    ``t_run`` s at speed V (m/s) from x0: the size of the limit cycle the wheelset settles on (a
    scalar of a run for UQ; NaN if the run failed)."""
    tr = w.simulate(V, t_run, x0, every=20)
    return amplitude(tr, fraction) if tr.success else math.nan
