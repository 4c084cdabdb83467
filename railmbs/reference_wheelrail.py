"""Independent wheel-rail forces for the plain-numpy reference models (:mod:`railmbs.reference`).

The quasi-static (kinematic) contact of a wheelset on straight track, written again from the
equations, sharing no code with the engine (:mod:`railmbs.engine.wheelrail_kernel`) or the contact
library (:mod:`railmbs.contact`): its own Hertz ellipse (complete elliptic integrals by the arithmetic-geometric mean),
its own reading and interpolation of Kalker's coefficient table, its own creep laws and its own
kinematics and load transfer. The only inputs it shares are facts: the contact table's columns
(the profile geometry over the lateral displacement), Kalker's table file and the material data.
What it is meant to catch is an error in any of the engine's force equations; what it cannot catch
is an error in the contact geometry table itself (that is checked against CONTACT and RSGEO).

The model (SI units, z up, y to the left, x in the running direction, wheel 0 on the left):

* the wheelset rides on the table's rigid contact at its lateral displacement y: height z_r(y) and
  roll phi_r(y), so its roll rate is phi_r'(y) y_dot and its vertical velocity z_r'(y) y_dot; each
  wheel touches its rail at the table's primary point (contact angle delta, position on the rail
  (y_c, z_c)), so the contact point lies at rho = (0, y_c - y, z_c - r0 - z_r) from the centre;
* the contact normal n = (0, -s sin(delta), cos(delta)) (s = +1 left, -1 right) points into the
  wheel; the lateral contact axis is e_t = n x e_1 / |n x e_1| with e_1 = (cos psi, sin psi, 0) the
  yawed wheelset's rolling direction, and e_x = e_t x n;
* the wheelset spins at Omega = V / r_c about its axle e_a = (-sin psi cos phi, cos psi cos phi,
  sin phi) (r_c the mean rolling radius of the centred wheelset) and, with its spin free, at beta_dot
  about the yawed axle (-sin psi, cos psi, 0) as well; the slip velocity of the wheel against the
  rail at the contact point is (V + x_dot, y_dot, z_dot) + omega x rho, the creepages are its
  components along e_x and e_t over V and the spin creepage omega . n / V;
* Hertz: the relative curvatures A (rolling) and B (lateral) of the table, B raised to 0.02 A where
  it is smaller (conformal contact); the semi-axes scale as (3 N / (4 E* (A + B)))^(1/3); the
  ellipse coefficients and Kalker's C11, C22, C23 are computed at the table's rows and interpolated
  between rows with the other columns, by monotone cubic (PCHIP) interpolation;
* creep forces on the wheel (Fx along e_x, Fy along e_t, spin moment Mz about n): Kalker's linear
  theory (C33 = 32 / (15 pi) C23 (b/a)^(3/2)) or Shen-Hedrick-Elkins (the linear forces' resultant,
  spin included, saturated by the Johnson-Vermeulen cubic, all three scaled alike);
* normal forces: the two wheels carry twice the static wheel load W together, and the contact forces
  (normal plus creep) have no roll moment about the wheelset centre; this system is solved to
  convergence (fixed point in the creep forces' dependence on N); a wheel whose normal force would be
  negative lifts off and the other carries the load;
* the spin's gyroscopic couple -Iy (Omega + omega . e_a) d(e_a)/dt = -Iy (Omega + omega . e_a)
  (omega x e_a), omega the wheelset's angular velocity without the nominal spin (the table's roll
  rate, the yaw rate and the spin perturbation about the yawed axle).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from importlib import resources

import numpy as np
from numba import njit
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq

SIDES = ("left", "right")
CONFORMAL_RATIO = 0.02  # B is raised to this fraction of A (conformal contact, outside Hertz theory)


# --- Hertz ------------------------------------------------------------------------------------------
def _elliptic_integrals(m: float) -> tuple[float, float]:
    """K(m), E(m) (parameter m = e^2 < 1) by the arithmetic-geometric mean: K = pi / (2 M(1, sqrt(1 - m))),
    E = K (1 - sum 2^(n-1) c_n^2) with c_0^2 = m and c_(n+1) = (a_n - b_n) / 2."""
    a, b = 1.0, math.sqrt(1.0 - m)
    total, power = 0.5 * m, 0.5
    for _ in range(60):
        c = 0.5 * (a - b)
        a, b = 0.5 * (a + b), math.sqrt(a * b)
        power *= 2.0
        total += power * c * c
        if abs(c) < 1e-17 * a:
            break
    K = 0.5 * math.pi / a
    return K, K * (1.0 - total)


def hertz_shape(A: float, B: float) -> tuple[float, float]:
    """Dimensionless Hertz semi-axes (m_a, m_b) of the curvature pair A (rolling), B (lateral) 1/m:
    a = m_a c, b = m_b c with c = (3 N / (4 E* (A + B)))^(1/3).

    For a pressure p0 sqrt(1 - (x/a_1)^2 - (y/a_2)^2) on an ellipse with major semi-axis a_1 and
    eccentricity e (e^2 = 1 - (a_2/a_1)^2), the surfaces' gap curvatures are, along the major axis,
    (p0 a_2 / (E* e^2 a_1^2)) (K - E) and, along the minor one, (p0 a_2 / (E* e^2 a_1^2))
    ((a_1/a_2)^2 E - K); their ratio fixes e, their sum p0 E / (E* a_2) with the load
    N = 2/3 pi p0 a_1 a_2 fixes the size: a_1^3 = (3 N / (4 E* (A + B))) 2 E / (pi (1 - e^2))."""
    big, small = max(A, B), min(A, B)
    q = big / small

    def mismatch(m):
        K, E = _elliptic_integrals(m)
        return ((E / (1.0 - m) - K) / (K - E)) - q

    lo, hi = 1e-6, 1.0 - 1e-12
    if mismatch(lo) >= 0.0:  # nearly circular: the ratio is 1 + 3/4 e^2 + O(e^4)
        m = (q - 1.0) / 0.75
    else:
        m = brentq(mismatch, lo, hi, xtol=1e-15, rtol=1e-15)
    K, E = _elliptic_integrals(m)
    major = (2.0 * E / (math.pi * (1.0 - m))) ** (1.0 / 3.0)
    minor = major * math.sqrt(1.0 - m)
    # the larger curvature has the shorter axis
    return (major, minor) if A <= B else (minor, major)


# --- Kalker's coefficients --------------------------------------------------------------------------
def _read_kalker() -> dict:
    """Kalker's table (Kalker 1990, Table E.3) from the package's data file: per branch (a <= b: 'ab',
    a > b: 'ba') the ratio nodes g and C[coef][nu] arrays over g."""
    text = (resources.files("railmbs.contact") / "data" / "kalker_c11_c22_c23.csv").read_text()
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    header = lines[0].split(",")
    out = {"ab": {}, "ba": {}}
    for ln in lines[1:]:
        cells = ln.split(",")
        rec = dict(zip(header, cells, strict=True))
        out["ab" if rec["ratio_kind"] == "a/b" else "ba"][float(rec["ratio"])] = rec
    out["ba"][1.0] = out["ab"][1.0]  # a = b belongs to both branches
    tables = {}
    for branch, rows in out.items():
        g = np.array(sorted(rows))
        tables[branch] = {"g": g, **{(c, n): np.array([float(rows[x][f"{c}_nu{n}"]) for x in g])
                                     for c in ("C11", "C22", "C23") for n in ("0", "025", "05")}}
    return tables


_KALKER: dict | None = None


def kalker(a_over_b: float, nu: float) -> tuple[float, float, float]:
    """C11, C22, C23 (-) for the ellipse ratio a/b (a rolling, b lateral) and Poisson ratio nu:
    linear in g = min(a/b, b/a) between the table's nodes 0.1 ... 1, then the reciprocals 1/C by the
    quadratic through nu = 0, 0.25, 0.5 (CONTACT's rule); below g = 0.1 Kalker's slender-ellipse
    asymptotes."""
    global _KALKER
    if _KALKER is None:
        _KALKER = _read_kalker()
    r = float(a_over_b)
    g = r if r <= 1.0 else 1.0 / r
    if g < 0.1 - 1e-12:
        if r <= 1.0:  # a << b
            return (math.pi**2 / (4 * (1 - nu)), math.pi**2 / 4,
                    math.pi * math.sqrt(g) / (3 * (1 - nu)) * (1 + nu * (math.log(16 / g) - 5)))
        L = math.log(16 / g**2)  # a >> b
        c = 3 - math.log(4)
        d = (1 - nu) * L + 2 * nu
        return (2 * math.pi / ((L - 2 * nu) * g) * (1 + c / (L - 2 * nu)),
                2 * math.pi / (g * d) * (1 + (1 - nu) * c / d),
                2 * math.pi / (3 * g**1.5 * ((1 - nu) * L - 2 + 4 * nu)))
    tab = _KALKER["ab" if r <= 1.0 else "ba"]
    nodes = (0.0, 0.25, 0.5)
    lag = [math.prod((nu - nodes[j]) / (nodes[i] - nodes[j]) for j in range(3) if j != i) for i in range(3)]
    out = []
    for c in ("C11", "C22", "C23"):
        inv = sum(w / float(np.interp(g, tab["g"], tab[(c, n)])) for w, n in zip(lag, ("0", "025", "05"), strict=True))
        out.append(1.0 / inv)
    return tuple(out)


# --- the wheelset ---------------------------------------------------------------------------------
# columns of the interpolated table: z, phi, then per wheel (left, right) these
_WHEEL_COLUMNS = ("delta", "yc", "zc", "sum", "ma", "mb", "c11", "c22", "c23")
_NW = len(_WHEEL_COLUMNS)
# per-point outputs of _wheelset: N, creepages (3), creep forces (3), a, b, C11, C22, C23
POINT_FIELDS = ("N", "xi_x", "xi_y", "spin", "Fx", "Fy", "Mz", "a", "b", "c11", "c22", "c23")


@njit(cache=True)
def _cubic(x, c, y, out, slope):
    """Values and slopes at y of the piecewise cubics c (4, rows - 1, columns) over breakpoints x
    (power basis in y - x[i], scipy's PPoly layout)."""
    i = np.searchsorted(x, y, side="right") - 1
    i = min(max(i, 0), x.size - 2)
    h = y - x[i]
    for j in range(c.shape[2]):
        out[j] = ((c[0, i, j] * h + c[1, i, j]) * h + c[2, i, j]) * h + c[3, i, j]
        slope[j] = (3.0 * c[0, i, j] * h + 2.0 * c[1, i, j]) * h + c[2, i, j]


@njit(cache=True)
def _tangential(law, xi_x, xi_y, spin, N, f, o, e_star, mu, G):
    """(Fx, Fy, Mz, a, b) at one wheel of normal force N with the row f, wheel columns from o."""
    if N <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    c = (3.0 * N / (4.0 * e_star * f[o + 3])) ** (1.0 / 3.0)
    a, b = f[o + 4] * c, f[o + 5] * c
    c11, c22, c23 = f[o + 6], f[o + 7], f[o + 8]
    ab = a * b
    c33 = 32.0 / (15.0 * math.pi) * c23 * (b / a) ** 1.5
    fx = -G * ab * c11 * xi_x
    fy = -G * ab * c22 * xi_y - G * ab**1.5 * c23 * spin
    mz = G * ab**1.5 * c23 * xi_y - G * ab**2 * c33 * spin
    if law == 1:  # Shen-Hedrick-Elkins: the resultant saturated by the Johnson-Vermeulen cubic
        F = math.hypot(fx, fy)
        cap = mu * N
        u = F / cap
        k = 1.0 if F == 0.0 else (cap * (u - u * u / 3.0 + u**3 / 27.0) / F if u < 3.0 else cap / F)
        fx, fy, mz = fx * k, fy * k, mz * k
    return fx, fy, mz, a, b


@njit(cache=True)
def _wheelset(x, c, prm, V, y, psi, yd, psid, bd, detail):
    """(F_y, M_z, M_axle) on the wheelset; prm = (r0, r_c, W, E*, G, mu, Iy, law 0 Kalker / 1 SHE);
    detail (2, 12) receives the points' POINT_FIELDS."""
    r0, rc, W, e_star, G, mu, Iy, law = prm[0], prm[1], prm[2], prm[3], prm[4], prm[5], prm[6], int(prm[7])
    f = np.empty(c.shape[2])
    df = np.empty(c.shape[2])
    _cubic(x, c, y, f, df)
    z_r, phi = f[0], f[1]
    Om = V / rc
    sp, cp = math.sin(psi), math.cos(psi)
    ea = (-sp * math.cos(phi), cp * math.cos(phi), math.sin(phi))
    wn = (df[1] * yd - bd * sp, bd * cp, psid)  # angular velocity without the nominal spin
    w = (wn[0] + Om * ea[0], wn[1] + Om * ea[1], wn[2] + Om * ea[2])
    vz = df[0] * yd
    n = np.empty((2, 3))
    ex = np.empty((2, 3))
    et = np.empty((2, 3))
    rho = np.zeros((2, 3))
    xi = np.empty((2, 3))
    for k in range(2):
        o = 2 + _NW * k
        s = 1.0 if k == 0 else -1.0
        sd, cd = math.sin(f[o]), math.cos(f[o])
        n[k, 0], n[k, 1], n[k, 2] = 0.0, -s * sd, cd
        t0, t1, t2 = -cd * sp, cd * cp, s * sd * cp  # n x (cos psi, sin psi, 0)
        tn = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        et[k, 0], et[k, 1], et[k, 2] = t0 / tn, t1 / tn, t2 / tn
        ex[k, 0] = et[k, 1] * n[k, 2] - et[k, 2] * n[k, 1]
        ex[k, 1] = et[k, 2] * n[k, 0] - et[k, 0] * n[k, 2]
        ex[k, 2] = et[k, 0] * n[k, 1] - et[k, 1] * n[k, 0]
        ry, rz = f[o + 1] - y, f[o + 2] - (r0 + z_r)
        rho[k, 1], rho[k, 2] = ry, rz
        s0, s1, s2 = V + w[1] * rz - w[2] * ry, yd - w[0] * rz, vz + w[0] * ry  # (V, y', z') + w x rho
        xi[k, 0] = (s0 * ex[k, 0] + s1 * ex[k, 1] + s2 * ex[k, 2]) / V
        xi[k, 1] = (s0 * et[k, 0] + s1 * et[k, 1] + s2 * et[k, 2]) / V
        xi[k, 2] = (w[0] * n[k, 0] + w[1] * n[k, 1] + w[2] * n[k, 2]) / V
    # normal forces: vertical balance 2 W, no roll moment about the centre, to a fixed point in the
    # creep forces' dependence on N
    W2 = 2.0 * W
    N = np.array([W / n[0, 2], W / n[1, 2]])
    for _ in range(200):
        m = np.empty((2, 2))
        for k in range(2):
            o = 2 + _NW * k
            fx, fy, _mz, _a, _b = _tangential(law, xi[k, 0], xi[k, 1], xi[k, 2], N[k], f, o, e_star, mu, G)
            inv = 1.0 / N[k] if N[k] > 0.0 else 0.0
            gy = n[k, 1] + (fx * ex[k, 1] + fy * et[k, 1]) * inv
            gz = n[k, 2] + (fx * ex[k, 2] + fy * et[k, 2]) * inv
            m[0, k] = gz
            m[1, k] = rho[k, 1] * gz - rho[k, 2] * gy
        det = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
        nl, nr = W2 * m[1, 1] / det, -W2 * m[1, 0] / det
        if nl < 0.0:
            nl, nr = 0.0, W2 / m[0, 1]
        elif nr < 0.0:
            nl, nr = W2 / m[0, 0], 0.0
        change = abs(nl - N[0]) + abs(nr - N[1])
        N[0], N[1] = nl, nr
        if change <= 1e-15 * W2:
            break
    F = np.zeros(3)
    M = np.zeros(3)
    for k in range(2):
        o = 2 + _NW * k
        fx, fy, mz, a, b = _tangential(law, xi[k, 0], xi[k, 1], xi[k, 2], N[k], f, o, e_star, mu, G)
        fv = N[k] * n[k] + fx * ex[k] + fy * et[k]
        ry, rz = rho[k, 1], rho[k, 2]
        F += fv
        M[0] += ry * fv[2] - rz * fv[1] + mz * n[k, 0]
        M[1] += rz * fv[0] + mz * n[k, 1]
        M[2] += -ry * fv[0] + mz * n[k, 2]
        d = detail[k]
        d[0], d[1], d[2], d[3], d[4], d[5], d[6] = N[k], xi[k, 0], xi[k, 1], xi[k, 2], fx, fy, mz
        d[7], d[8], d[9], d[10], d[11] = a, b, f[o + 6], f[o + 7], f[o + 8]
    # gyroscopic couple of the spin: -Iy (Omega + w_n.e_a) d(e_a)/dt = -Iy (Omega + w_n.e_a) (w_n x e_a)
    h = Iy * (Om + wn[0] * ea[0] + wn[1] * ea[1] + wn[2] * ea[2])
    M[0] -= h * (wn[1] * ea[2] - wn[2] * ea[1])
    M[1] -= h * (wn[2] * ea[0] - wn[0] * ea[2])
    M[2] -= h * (wn[0] * ea[1] - wn[1] * ea[0])
    return F[1], M[2], -sp * M[0] + cp * M[1]


@cache
def _ellipse(ratio: float, nu: float) -> tuple[float, ...]:
    """Hertz shape (m_a, m_b) and Kalker's C11, C22, C23 for B/A = ``ratio`` and Poisson ratio nu."""
    sa, sb = hertz_shape(1.0, ratio)
    return (sa, sb, *kalker(sa / sb, nu))


@dataclass
class QuasiStaticWheelRail:
    """Kinematic contact of one wheelset on a contact table (see the module docstring).

    ``table``: a contact table (any object with ``y`` (m), ``r0`` (m) and columns by name: ``z``,
    ``phi``, ``<side>_delta``, ``_y_track``, ``_z_track``, ``_r``, ``_A``, ``_B``); ``wheel_load`` W
    (N) per wheel; ``E`` (Pa), ``nu`` (-) for Hertz; ``G`` (Pa) shear modulus and ``mu`` (-) friction
    of the creep law ``law`` ('she' or 'kalker'); ``spin_inertia`` Iy (kg m^2) about the axle."""

    table: object
    wheel_load: float
    E: float
    nu: float
    G: float
    mu: float
    law: str = "she"
    spin_inertia: float = 0.0
    _c: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.law not in ("kalker", "she"):
            raise ValueError(f"the reference has the creep laws 'kalker' and 'she', got {self.law!r}")
        t = self.table
        y = np.asarray(t.y, float)
        cols = [t["z"], t["phi"]]
        for side in SIDES:
            A, B = np.asarray(t[f"{side}_A"], float), np.asarray(t[f"{side}_B"], float)
            B = np.where(B > CONFORMAL_RATIO * A, B, CONFORMAL_RATIO * A)
            ell = np.empty((y.size, 5))
            for i in range(y.size):
                ell[i] = _ellipse(float(B[i] / A[i]), self.nu)
            cols += [t[f"{side}_delta"], t[f"{side}_y_track"], t[f"{side}_z_track"], A + B, *ell.T]
        pchip = PchipInterpolator(y, np.column_stack([np.asarray(v, float) for v in cols]), axis=0)
        self._x, self._c = np.ascontiguousarray(pchip.x), np.ascontiguousarray(pchip.c)
        self._y_range = (float(y[0]), float(y[-1]))
        r = [float(PchipInterpolator(y, np.asarray(t[f"{s}_r"], float))(0.0)) for s in SIDES]
        e_star = self.E / (2.0 * (1.0 - self.nu**2))
        self._prm = np.array([float(t.r0), 0.5 * (r[0] + r[1]), self.wheel_load, e_star, self.G, self.mu,
                              self.spin_inertia, 1.0 if self.law == "she" else 0.0])

    @property
    def r_centre(self) -> float:
        """Rolling radius (m) of the centred wheelset, the mean of the two wheels'."""
        return float(self._prm[1])

    def _run(self, V, y, psi, y_dot, psi_dot, beta_dot):
        lo, hi = self._y_range
        if not lo <= y <= hi:
            raise ValueError(f"lateral displacement y = {y} m outside the contact table [{lo}, {hi}] m")
        detail = np.zeros((2, len(POINT_FIELDS)))
        out = _wheelset(self._x, self._c, self._prm, float(V), float(y), float(psi), float(y_dot), float(psi_dot),
                        float(beta_dot), detail)
        return out, detail

    def forces(self, V: float, y: float, psi: float, y_dot: float, psi_dot: float,
               beta_dot: float = 0.0) -> tuple[float, float, float]:
        """(F_y N, M_z N m, M_axle N m) on the wheelset at speed V (m/s), lateral displacement y (m),
        yaw psi (rad), their rates (m/s, rad/s) and the spin perturbation's rate beta_dot (rad/s):
        the lateral force, the yaw moment about the centre and the moment about the yawed axle."""
        return self._run(V, y, psi, y_dot, psi_dot, beta_dot)[0]

    def points(self, V: float, y: float, psi: float, y_dot: float, psi_dot: float,
               beta_dot: float = 0.0) -> list[dict]:
        """Per wheel (left, right) at the state of :meth:`forces`: the :data:`POINT_FIELDS` (normal
        force N, creepages -, -, 1/m, creep forces N, N, N m, semi-axes m, Kalker's coefficients)."""
        detail = self._run(V, y, psi, y_dot, psi_dot, beta_dot)[1]
        return [dict(zip(POINT_FIELDS, row.tolist(), strict=True)) for row in detail]
