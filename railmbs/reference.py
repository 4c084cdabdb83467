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
