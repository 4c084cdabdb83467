"""Independent plain-numpy reference models (no Exudyn) for cross-checking the engine.

Lateral/yaw models on straight track with conical wheels and linear creep (Kalker's f11, f22 per
wheel, no spin creep, no gravitational stiffness), written from the textbook equations:

* wheelset:  m y'' + 2 f22/V y' - 2 f22 psi = F_y,   I psi'' + 2 f11 l0^2/V psi' + 2 f11 l0 lam/r0 y = M_z
* a Cooperrider-type bogie: two such wheelsets at x = +-b under a frame (y_f, psi_f), primary
  lateral stiffness/damping k_y1, c_y1 per axle and yaw stiffness k_psi1 per axle between each
  wheelset and the frame, secondary lateral and yaw stiffness/damping from the frame to a
  frame moving with the vehicle.

Each returns mass, damping and stiffness matrices (SI) and the first-order system matrix.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ConicalWheelsetData:
    """m (kg), I yaw inertia (kg m^2), f11, f22 (N), l0 half contact distance (m), r0 (m), conicity (-)."""

    m: float
    I: float
    f11: float
    f22: float
    l0: float
    r0: float
    conicity: float


def _creep_matrices(w: ConicalWheelsetData, V: float):
    """Creep damping and stiffness of one wheelset over (y, psi)."""
    C = np.diag([2 * w.f22 / V, 2 * w.f11 * w.l0**2 / V])
    K = np.array([[0.0, -2 * w.f22], [2 * w.f11 * w.l0 * w.conicity / w.r0, 0.0]])
    return C, K


def first_order(M, C, K) -> np.ndarray:
    """A of x' = A x for M q'' + C q' + K q = 0, x = (q, q')."""
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])


def wheelset_matrices(w: ConicalWheelsetData, V: float, ky: float = 0.0, kpsi: float = 0.0, cy: float = 0.0,
                      cpsi: float = 0.0):
    """(M, C, K) of an elastically restrained wheelset over (y, psi) at speed V (m/s)."""
    M = np.diag([w.m, w.I])
    C, K = _creep_matrices(w, V)
    return M, C + np.diag([cy, cpsi]), K + np.diag([ky, kpsi])


@dataclass(frozen=True)
class BogieData:
    """Two identical wheelsets ``w`` at x = +-``b`` (m) under a frame of mass ``mf`` (kg) and yaw
    inertia ``If`` (kg m^2). Primary per axle: ``ky1`` (N/m), ``cy1`` (N s/m), ``kpsi1`` (N m/rad),
    ``cpsi1`` (N m s/rad); secondary to the moving frame: ``ky2``, ``cy2``, ``kpsi2``, ``cpsi2``."""

    w: ConicalWheelsetData
    b: float
    mf: float
    If: float
    ky1: float
    kpsi1: float
    ky2: float = 0.0
    kpsi2: float = 0.0
    cy1: float = 0.0
    cpsi1: float = 0.0
    cy2: float = 0.0
    cpsi2: float = 0.0


def bogie_matrices(d: BogieData, V: float, creep: bool = True):
    """(M, C, K) over (y1, psi1, y2, psi2, yf, psif); wheelset 1 leads at x = +b. ``creep=False``
    leaves the linear creep terms out (the suspension alone, for :func:`bogie_rhs`)."""
    M = np.diag([d.w.m, d.w.I, d.w.m, d.w.I, d.mf, d.If])
    C = np.zeros((6, 6))
    K = np.zeros((6, 6))
    Cc, Kc = _creep_matrices(d.w, V)
    for i, x in ((0, d.b), (2, -d.b)):
        if creep:
            C[i:i + 2, i:i + 2] += Cc
            K[i:i + 2, i:i + 2] += Kc
        # primary lateral element between wheelset (y_i) and frame point (y_f + x psi_f)
        g = np.zeros(6)
        g[i], g[4], g[5] = 1.0, -1.0, -x
        K += d.ky1 * np.outer(g, g)
        C += d.cy1 * np.outer(g, g)
        # primary yaw element between psi_i and psi_f
        h = np.zeros(6)
        h[i + 1], h[5] = 1.0, -1.0
        K += d.kpsi1 * np.outer(h, h)
        C += d.cpsi1 * np.outer(h, h)
    K[4, 4] += d.ky2
    K[5, 5] += d.kpsi2
    C[4, 4] += d.cy2
    C[5, 5] += d.cpsi2
    return M, C, K


def bogie_rhs(d: BogieData, V: float, contact, spin_inertia: float | None = None):
    """Right-hand side f(t, x) of the bogie with nonlinear wheel-rail forces, x = (q, q') over the
    coordinates of :func:`bogie_matrices`: M q'' + C q' + K q = F(q, q') with the suspension's M, C, K
    and ``contact(i, y, psi, y_dot, psi_dot) -> (F_y, M_z)`` (N, N m) the contact force and yaw moment
    on wheelset i (0 leading, 1 trailing) at speed V (m/s).

    With ``spin_inertia`` (kg m^2) the two wheelsets' spin perturbations beta_1, beta_2 (rad) are
    appended to q: I_y beta'' = M_spin, and the callable is
    ``contact(i, y, psi, y_dot, psi_dot, beta_dot) -> (F_y, M_z, M_spin)``."""
    M, C, K = bogie_matrices(d, V, creep=False)
    Minv = np.linalg.inv(M)
    n = 6 if spin_inertia is None else 8

    def f(t, x):
        q, v = x[:n], x[n:]
        F = np.zeros(6)
        acc_spin = []
        for i in (0, 1):
            if spin_inertia is None:
                F[2 * i], F[2 * i + 1] = contact(i, q[2 * i], q[2 * i + 1], v[2 * i], v[2 * i + 1])
            else:
                F[2 * i], F[2 * i + 1], m_spin = contact(i, q[2 * i], q[2 * i + 1], v[2 * i], v[2 * i + 1], v[6 + i])
                acc_spin.append(m_spin / spin_inertia)
        acc = Minv @ (F - C @ v[:6] - K @ q[:6])
        return np.concatenate([v, acc, acc_spin])

    return f


def eigenvalues(A: np.ndarray) -> np.ndarray:
    """Eigenvalues sorted by decreasing real part."""
    lam = np.linalg.eigvals(A)
    return lam[np.argsort(-lam.real, kind="stable")]


def klingel_wavelength(r0: float, l0: float, conicity: float, half_wheelbase: float | None = None) -> float:
    """Kinematic wavelength (m) of a free conical wheelset, or of a rigid two-axle bogie."""
    L = 2 * np.pi * np.sqrt(r0 * l0 / conicity)
    if half_wheelbase is not None:
        L *= np.sqrt(1 + half_wheelbase**2 / l0**2)
    return float(L)


def wickens_critical_speed(w: ConicalWheelsetData, ky: float, kpsi: float) -> float:
    """Wickens' closed form of the Hopf speed (m/s) of an elastically restrained wheelset."""
    m, I, f11, f22, l0, r0, lam = w.m, w.I, w.f11, w.f22, w.l0, w.r0, w.conicity
    a = I * f22 + m * l0**2 * f11
    num = 4 * l0 * r0 * a * (l0**2 * f11 * ky + f22 * kpsi)
    den = 4 * lam * a**2 - l0 * r0 * (I * ky - m * kpsi) ** 2
    if den <= 0:
        return float("inf")
    return float(np.sqrt(num / den))


def periodic_orbit(rhs_at, x0: np.ndarray, T0: float, V0: float, section: int, fixed: int | None = None,
                   rtol: float = 1e-10, atol: float = 1e-13) -> tuple[np.ndarray, float, float]:
    """An independent periodic-orbit solver for the cross-checks (scipy only, nothing shared with the
    Exudyn shooting): x(0) on the section x[section] = 0, x(T) = x(0), the flow by scipy's DOP853 at
    tolerances ``rtol``/``atol``, the equations by MINPACK's hybrid method with a central-difference
    Jacobian (steps of 1e-6 in the unknowns scaled by their start values, far above the
    integrator's noise).

    ``rhs_at(V)`` returns the right-hand side f(t, x) at speed V (m/s). With ``fixed=None`` the speed
    is V0 and the unknowns are x (without the section entry) and T; with ``fixed=j`` the entry x[j]
    keeps its value in ``x0`` and the speed is an unknown instead (an orbit at a given section
    value of coordinate j, regular through a fold of the branch). Returns (x0, T s, V m/s)."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import root

    x0 = np.asarray(x0, float).copy()
    x0[section] = 0.0
    free = [i for i in range(x0.size) if i != section and i != fixed]
    scale = np.maximum(np.abs(x0), 1e-3 * np.abs(x0).max())

    def unpack(w):
        x = x0.copy()
        x[free] = w[:len(free)] * scale[free]
        T = w[len(free)] * T0
        V = w[len(free) + 1] * V0 if fixed is not None else V0
        return x, T, V

    def F(w):
        x, T, V = unpack(w)
        sol = solve_ivp(rhs_at(V), (0.0, T), x, method="DOP853", rtol=rtol, atol=atol)
        return (sol.y[:, -1] - x) / scale

    def jac(w):
        h = 1e-6
        return np.column_stack([(F(w + h * e) - F(w - h * e)) / (2 * h) for e in np.eye(w.size)])

    w0 = np.concatenate([x0[free] / scale[free], [1.0], [1.0] if fixed is not None else []])
    sol = root(F, w0, jac=jac, method="hybr", options={"xtol": 1e-10})
    # MINPACK stops with "not making good progress" once the integrator's noise floor is reached
    if not sol.success and not np.linalg.norm(sol.fun) < 1e-8:
        raise RuntimeError(f"reference orbit not found: {sol.message} (scaled residual {np.linalg.norm(sol.fun):.2g})")
    return unpack(sol.x)


def orbit_amplitude(rhs, x0: np.ndarray, T: float, index: int, samples: int = 2000) -> float:
    """Half peak-to-peak (same unit as x[index]) of coordinate ``index`` over one period T (s) from
    x0, sampled densely (scipy DOP853, tight tolerances)."""
    from scipy.integrate import solve_ivp

    t = np.linspace(0.0, T, samples + 1)
    sol = solve_ivp(rhs, (0.0, T), x0, method="DOP853", rtol=1e-10, atol=1e-13, t_eval=t, dense_output=True)
    y = sol.y[index]
    # refine the extrema on the dense output
    from scipy.optimize import minimize_scalar

    ext = []
    for k, sign in ((int(np.argmax(y)), -1.0), (int(np.argmin(y)), 1.0)):
        lo, hi = t[max(k - 1, 0)], t[min(k + 1, samples)]
        r = minimize_scalar(lambda s, sg=sign: sg * sol.sol(s)[index], bounds=(lo, hi), method="bounded",
                            options={"xatol": 1e-12})
        ext.append(sol.sol(r.x)[index])
    return 0.5 * float(ext[0] - ext[1])
