"""The wheel-rail equations of railmbs, compiled (numba): the one implementation.

:func:`contact_forces` gives the contact points, normal forces, creepages and creep forces of one
wheelset in the local track axes, their totals, and on request one row of details per point (what
:meth:`railmbs.engine.wheelrail.WheelRailElement.evaluate` reports in trajectories);
:func:`_generalised_into` adds the track-axes transforms (curves, cant) and the generalised forces
on the Exudyn coordinates; :func:`group_forces` and :func:`group_jacobian` do every wheelset of a
vehicle in one call (:mod:`railmbs.engine.wheelrail_group`). The creep laws are the compiled cores
of :mod:`railmbs.contact.creep` and :mod:`railmbs.contact.fastsim`. Without numba the same code runs
as Python (slowly).

SI units throughout; the model is documented in :mod:`railmbs.engine.wheelrail`.
"""

from __future__ import annotations

import math

import numpy as np

from ..contact._jit import HAVE_NUMBA, njit  # noqa: F401 - HAVE_NUMBA re-exported
from ..contact.creep import linear_core, polach_core, she_core, vermeulen_johnson_core
from ..contact.fastsim import fastsim_core

# creep law codes
LAW_SPEC_LINEAR = 0  # fixed coefficients f11, f22, f23, f33 (LinearCreep)
LAW_CODES = {"kalker": 1, "she": 2, "vermeulen_johnson": 3, "polach": 4, "fastsim": 5}
LAW_CODES_KALKER, LAW_CODES_SHE, LAW_CODES_VJ, LAW_CODES_POLACH, LAW_CODES_FASTSIM = 1, 2, 3, 4, 5

# parameter vector
(P_TABLE, P_KINEMATIC, P_LAW, P_R0, P_WHEEL_LOAD, P_ESTAR, P_DAMPING, P_MU, P_G, P_NU, P_F11, P_F22, P_F23,
 P_F33, P_CONICITY, P_L0, P_Y0, P_INV_DY, P_NROWS, P_SLOTS_LEFT, P_SLOTS_RIGHT, P_KA, P_KS, P_A_FRIC, P_B_FRIC,
 P_SPEED, P_R_CENTRE, P_GRAVITY, P_FS_NX, P_FS_NY, P_FS_ELLIPTIC, P_FS_SINGLE, P_ROLL_LEVER) = range(33)
N_PARAMS = 33
# track sample columns (railmbs.engine.trackframe.COLUMNS)
T_Y, T_Z, T_PSI, T_PHI, T_KAPPA, T_KAPPA_REF, T_PHI_REF, T_DKAPPA_REF, T_DPHI_REF = range(9)
N_TRACK = 9
# normal damping fades in over the first DAMPING_ONSET (m) of approach (C1 smoothstep): a point that
# comes into contact with a nonzero approach rate would otherwise take the force c * rate at once,
# a jump in the vector field at every entry of a second contact point (measured on the Cooperrider
# truck: it stops the continuation of periodic orbits and spoils their monodromy matrices); the
# primary points run at 40-100 um of approach and never see the fade
DAMPING_ONSET = 1e-5
# quasi-static normal forces (kinematic contact): converged to this fraction of the axle load, at most
# LOAD_ITERATIONS fixed-point steps
LOAD_TOLERANCE = 1e-13
LOAD_ITERATIONS = 50

# columns of one contact slot (the order of wheelrail.POINT_COLUMNS)
_DELTA, _Y, _Z, _GAP, _M, _N, _PEN, _AB, _C11, _C22, _C23 = range(11)
SLOT_WIDTH = 12
MAX_POINTS = 4
# per-point detail columns of contact_forces (for trajectories and tests)
(D_WHEEL, D_N, D_DELTA, D_XIX, D_XIY, D_SPIN, D_FX, D_FY, D_MZ, D_LAT, D_VERT, D_RAIL_Y, D_A, D_B, D_C11, D_C22,
 D_C23) = range(17)
N_DETAIL = 17


@njit(cache=True)
def damping_onset(pen):
    """Weight (0..1) of the normal damping at the approach ``pen`` (m): 3 s^2 - 2 s^3 with
    s = pen / DAMPING_ONSET below the onset, 1 above."""
    s = pen / DAMPING_ONSET
    return s * s * (3.0 - 2.0 * s) if s < 1.0 else 1.0


@njit(cache=True)
def _semi_axes(p, N, row, o):
    """Contact ellipse semi-axes a, b (m) at normal force N (N) from the table's Hertz columns."""
    cc = (3.0 * N / (4.0 * p[P_ESTAR] * row[o + _AB])) ** (1.0 / 3.0)
    return row[o + _M] * cc, row[o + _N] * cc


@njit(cache=True)
def _creep(p, N, xix, xiy, sp, row, o):
    """(Fx, Fy, Mz) on the wheel at one contact point: the compiled cores of
    :mod:`railmbs.contact.creep` and :mod:`railmbs.contact.fastsim` (one implementation of each law)."""
    law = int(p[P_LAW])
    if law == LAW_SPEC_LINEAR:
        return (-p[P_F11] * xix, -p[P_F22] * xiy - p[P_F23] * sp, p[P_F23] * xiy - p[P_F33] * sp)
    if N <= 0.0:
        return 0.0, 0.0, 0.0
    a, b = _semi_axes(p, N, row, o)
    c11, c22, c23 = row[o + _C11], row[o + _C22], row[o + _C23]
    G, mu = p[P_G], p[P_MU]
    if law == LAW_CODES_POLACH:
        return polach_core(xix, xiy, sp, a, b, N, mu, G, c11, c22, c23, p[P_KA], p[P_KS], p[P_A_FRIC],
                           p[P_B_FRIC], p[P_SPEED])
    if law == LAW_CODES_VJ:
        return vermeulen_johnson_core(xix, xiy, a, b, N, mu, G, c11, c22)
    if law == LAW_CODES_KALKER:
        return linear_core(xix, xiy, sp, a, b, G, c11, c22, c23)
    if law == LAW_CODES_FASTSIM:
        none = np.zeros((0, 0))  # no traction output
        fx, fy, mz, _ = fastsim_core(xix, xiy, sp, a, b, N, mu, G, c11, c22, c23, int(p[P_FS_NX]), int(p[P_FS_NY]),
                                     p[P_FS_ELLIPTIC] > 0.5, p[P_FS_SINGLE] > 0.5, none, none, none)
        return fx, fy, mz
    return she_core(xix, xiy, sp, a, b, N, mu, G, c11, c22, c23)


@njit(cache=True)
def contact_forces(p, coef, V, Omega, kap, load_factor, y, z, phi, psi, vx, vy, vz, wx, wy, wz, detail):
    """Total contact force and moment on the wheelset in the local track axes.

    p: parameter vector (``P_*``); coef: Hermite coefficients of the table, shape (rows - 1, 4,
    columns) (an empty array for conical wheels); V speed (m/s); Omega nominal spin (rad/s); kap track
    curvature (1/m); load_factor vertical load factor of the quasi-static model (-); y, z (m), phi, psi
    (rad) the wheelset's lateral and vertical displacement, roll and yaw; vx, vy, vz (m/s) its velocity;
    wx, wy, wz (rad/s) its angular velocity without the nominal spin.

    Returns (Fx, Fy, Fz, Mx, My, Mz, out_of_table, points, phi, wx) with forces in N, moments in N m
    about the centre, and the roll (rad) and roll rate (rad/s) the contact used (with quasi-static
    contact the table's, see below). With quasi-static contact on a table, the contact points move
    with the rigid-contact height and roll of the table row (the held z and roll coordinates stay
    centred). ``detail``: an
    array (MAX_POINTS, N_DETAIL) that receives one row per active contact point (columns ``D_*``),
    or an empty (0, N_DETAIL) array.
    """
    r0 = p[P_R0]
    out_of_table = 0.0
    # contact points: wheel index, rho (y, z), angle, normal force (NaN: from the static load), column offset
    pw = np.zeros(MAX_POINTS, np.int64)
    prho = np.zeros((MAX_POINTS, 2))
    pdelta = np.zeros(MAX_POINTS)
    pN = np.zeros(MAX_POINTS)
    po = np.zeros(MAX_POINTS, np.int64)
    npts = 0
    ncols = coef.shape[2]
    row = np.zeros(max(ncols, 1))
    table = p[P_TABLE] > 0.5
    kinematic = p[P_KINEMATIC] > 0.5
    if not table:
        lam, l0 = p[P_CONICITY], p[P_L0]
        pw[0], prho[0, 0], prho[0, 1], pN[0] = 0, l0, -(r0 + lam * y), np.nan
        pw[1], prho[1, 0], prho[1, 1], pN[1] = 1, -l0, -(r0 - lam * y), np.nan
        npts = 2
    else:
        n = int(p[P_NROWS])
        s = (y - p[P_Y0]) * p[P_INV_DY]
        if s < 0.0 or s >= n - 1:
            out_of_table = 1.0
            i = 0 if s < 0.0 else n - 2
            w = 0.0 if s < 0.0 else 1.0
        else:
            i = int(s)
            w = s - i
        for j in range(ncols):
            row[j] = ((coef[i, 3, j] * w + coef[i, 2, j]) * w + coef[i, 1, j]) * w + coef[i, 0, j]
        inv = p[P_INV_DY]
        dz_dy = (coef[i, 1, 0] + (2.0 * coef[i, 2, 0] + 3.0 * coef[i, 3, 0] * w) * w) * inv
        dphi_dy = (coef[i, 1, 1] + (2.0 * coef[i, 2, 1] + 3.0 * coef[i, 3, 1] * w) * w) * inv
        z_r, phi_r = row[0], row[1]
        if kinematic:  # contact points of the wheelset in rigid contact: the table's roll and height for y;
            # its roll coordinate is held, so wx is the spin perturbation's part alone (kept: overwriting
            # it dropped -beta_dot sin(psi) from the creepages, found by railmbs.reference_wheelrail)
            phi, wx, vz = phi_r, wx + dphi_dy * vy, dz_dy * vy
        nslots = (int(p[P_SLOTS_LEFT]), int(p[P_SLOTS_RIGHT]))
        first = (2, 2 + SLOT_WIDTH * nslots[0])
        dz, dphi = z - z_r, phi - phi_r
        dphid = wx - dphi_dy * vy
        for wh in range(2):
            sgn = 1.0 if wh == 0 else -1.0
            if kinematic:  # the point in rigid contact (smallest gap) carries the static load
                o = first[wh]
                for k in range(1, nslots[wh]):
                    ok = first[wh] + SLOT_WIDTH * k
                    if row[ok + _GAP] < row[o + _GAP]:
                        o = ok
                pw[npts], po[npts], pdelta[npts], pN[npts] = wh, o, row[o], np.nan
                prho[npts, 0], prho[npts, 1] = row[o + _Y] - y, row[o + _Z] - (r0 + z_r)
                npts += 1
                continue
            for k in range(nslots[wh]):
                o = first[wh] + SLOT_WIDTH * k
                delta = row[o]
                ry = row[o + _Y] - y
                rz = row[o + _Z] - (r0 + z_r)
                sd, cd = math.sin(delta), math.cos(delta)
                pen = sgn * (-rz * dphi) * sd - (dz + ry * dphi) * cd - row[o + _GAP] * cd
                if pen <= 0.0:
                    continue
                N = p[P_ESTAR] * (pen / (row[o + _PEN] * row[o + _AB] ** (1.0 / 3.0))) ** 1.5
                pen_rate = -sgn * rz * dphid * sd - (vz - dz_dy * vy + ry * dphid) * cd
                N = N + p[P_DAMPING] * damping_onset(pen) * pen_rate
                if N > 0.0:
                    pw[npts], po[npts], pdelta[npts], pN[npts] = wh, o, delta, N
                    prho[npts, 0], prho[npts, 1] = ry, rz
                    npts += 1
    # total angular velocity, creepages and contact axes per point
    ea0, ea1, ea2 = -math.sin(psi) * math.cos(phi), math.cos(psi) * math.cos(phi), math.sin(phi)
    w0, w1, w2 = wx + Omega * ea0, wy + Omega * ea1, wz + Omega * ea2
    vc0 = V + vx
    e10, e11 = math.cos(psi), math.sin(psi)
    pn = np.zeros((MAX_POINTS, 3))
    pex = np.zeros((MAX_POINTS, 3))
    pet = np.zeros((MAX_POINTS, 3))
    pxi = np.zeros((MAX_POINTS, 3))
    for k in range(npts):
        sgn = 1.0 if pw[k] == 0 else -1.0
        sd, cd = math.sin(pdelta[k]), math.cos(pdelta[k])
        n0, n1, n2 = 0.0, -sgn * sd, cd
        et0, et1, et2 = -n2 * e11, n2 * e10, n0 * e11 - n1 * e10
        nt = math.sqrt(et0 * et0 + et1 * et1 + et2 * et2)
        et0, et1, et2 = et0 / nt, et1 / nt, et2 / nt
        ex0, ex1, ex2 = et1 * n2 - et2 * n1, et2 * n0 - et0 * n2, et0 * n1 - et1 * n0
        ry, rz = prho[k, 0], prho[k, 1]
        s0 = vc0 + w1 * rz - w2 * ry - V * kap * (y + ry)
        s1 = vy - w0 * rz
        s2 = vz + w0 * ry
        pxi[k, 0] = (s0 * ex0 + s1 * ex1 + s2 * ex2) / V
        pxi[k, 1] = (s0 * et0 + s1 * et1 + s2 * et2) / V
        pxi[k, 2] = (w0 * n0 + w1 * n1 + w2 * n2) / V + kap * n2
        pn[k, 0], pn[k, 1], pn[k, 2] = n0, n1, n2
        pex[k, 0], pex[k, 1], pex[k, 2] = ex0, ex1, ex2
        pet[k, 0], pet[k, 1], pet[k, 2] = et0, et1, et2
        if math.isnan(pN[k]):
            pN[k] = p[P_WHEEL_LOAD] / cd
    if kinematic and table and npts == 2:
        _load_transfer(p, row, npts, pN, prho, pn, pex, pet, pxi, po, load_factor)
    F0 = F1 = F2 = M0 = M1 = M2 = 0.0
    at_axle = p[P_ROLL_LEVER] > 0.5  # lateral forces act at axle height (TableContact.roll_lever="axle")
    record = detail.shape[0] >= MAX_POINTS
    for k in range(npts):
        N = pN[k]
        fx, fy, mz = _creep(p, N, pxi[k, 0], pxi[k, 1], pxi[k, 2], row, po[k])
        f0 = fx * pex[k, 0] + fy * pet[k, 0]
        f1 = N * pn[k, 1] + fx * pex[k, 1] + fy * pet[k, 1]
        f2 = N * pn[k, 2] + fx * pex[k, 2] + fy * pet[k, 2]
        ry, rz = prho[k, 0], prho[k, 1]
        F0 += f0
        F1 += f1
        F2 += f2
        M0 += ry * f2 - (ry * math.tan(phi) if at_axle else rz) * f1
        M1 += rz * f0 + mz * pn[k, 1]
        M2 += -ry * f0 + mz * pn[k, 2]
        if record:
            d = detail[k]
            d[D_WHEEL], d[D_N], d[D_DELTA] = pw[k], N, pdelta[k]
            d[D_XIX], d[D_XIY], d[D_SPIN] = pxi[k, 0], pxi[k, 1], pxi[k, 2]
            d[D_FX], d[D_FY], d[D_MZ], d[D_LAT], d[D_VERT] = fx, fy, mz, f1, f2
            d[D_RAIL_Y] = y + ry
            if table and N > 0.0:
                d[D_A], d[D_B] = _semi_axes(p, N, row, po[k])
                d[D_C11], d[D_C22], d[D_C23] = row[po[k] + _C11], row[po[k] + _C22], row[po[k] + _C23]
            else:
                d[D_A] = d[D_B] = d[D_C11] = d[D_C22] = d[D_C23] = np.nan
    return F0, F1, F2, M0, M1, M2, out_of_table, npts, phi, wx


@njit(cache=True)
def _load_transfer(p, row, npts, pN, prho, pn, pex, pet, pxi, po, load_factor):
    """Quasi-static normal forces of a wheelset held in z and roll (the module docstring of
    :mod:`railmbs.engine.wheelrail`): vertical balance and no roll moment of the contact forces, whose
    creep part depends on the normal forces, solved by fixed-point iteration to LOAD_TOLERANCE of the
    load (2-4 iterations in tread contact, up to about 10 in flange contact; a fixed 3 left 2.5e-4 of
    the flange load, found by the independent reference :mod:`railmbs.reference_wheelrail`)."""
    W2 = 2.0 * p[P_WHEEL_LOAD] * load_factor
    for _ in range(LOAD_ITERATIONS):
        n_old, n_old_r = pN[0], pN[1]
        a = np.zeros((2, 2))
        for k in range(2):
            N = pN[k]
            fx, fy, _mz = _creep(p, N, pxi[k, 0], pxi[k, 1], pxi[k, 2], row, po[k])
            inv = 1.0 / N if N > 1e-9 else 0.0
            gy = pn[k, 1] + (fx * pex[k, 1] + fy * pet[k, 1]) * inv
            gz = pn[k, 2] + (fx * pex[k, 2] + fy * pet[k, 2]) * inv
            a[k, 0] = gz
            a[k, 1] = prho[k, 0] * gz - prho[k, 1] * gy
        a11, a21 = a[0, 0], a[0, 1]
        a12, a22 = a[1, 0], a[1, 1]
        det = a11 * a22 - a12 * a21
        if abs(det) < 1e-12:
            return
        nl = W2 * a22 / det
        nr = -W2 * a21 / det
        if nl < 0.0:
            nl, nr = 0.0, W2 / a12
        elif nr < 0.0:
            nl, nr = W2 / a11, 0.0
        pN[0], pN[1] = max(nl, 0.0), max(nr, 0.0)
        if abs(pN[0] - n_old) + abs(pN[1] - n_old_r) <= LOAD_TOLERANCE * W2:
            return


@njit(cache=True)
def generalised_forces(p, coef, V, Iy, mask, ns, nt, q, q_t, g, dg):
    """The wheel-rail object's generalised forces for one wheelset (what
    ``WheelRailElement.generic_user_function`` returns): q, q_t are the coordinates of (wheelset Rxyz
    node (6), spin (``ns``), track masses (``nt``)); mask (6) zeroes the held node coordinates; Iy (kg
    m^2) gives the nominal spin's gyroscopic couple; g, dg: the track under the wheelset and its
    s-derivatives (zeros on straight track). Returns (array of generalised forces, out_of_table)."""
    out = np.empty(6 + ns + nt)
    oot = _generalised_into(p, coef, V, Iy, mask, ns, nt, q, q_t, 0, out, g, dg, np.zeros((0, N_DETAIL)))
    return out, oot


@njit(cache=True)
def track_sample(rows, slopes, s0, inv_ds, n, s, g, dg):
    """Linear interpolation of a tabulated track sampler (:class:`~railmbs.engine.trackframe.TrackSampler`:
    rows and s-derivatives of its columns at spacing 1 / inv_ds from s0, n rows, clamped at the ends)
    at route position s (m), written into g and dg."""
    x = (s - s0) * inv_ds
    i = int(x)
    if x < 0:
        i, w = 0, 0.0
    elif i >= n - 1:
        i, w = n - 2, 1.0
    else:
        w = x - i
    for k in range(N_TRACK):
        g[k] = rows[i, k] + w * (rows[i + 1, k] - rows[i, k])
        dg[k] = slopes[i, k] + w * (slopes[i + 1, k] - slopes[i, k])


@njit(cache=True)
def _node_inputs(ns, nt, q, q_t, i0):
    """From the coordinates of one wheelset's block at ``q[i0]`` (Rxyz node, ns spin, nt track masses):
    lateral and vertical displacement and velocity relative to the track masses, the angular velocity
    (node rates through G plus the spin about the rolled and yawed axle) and that axle."""
    k = i0 + 6 + ns
    y = q[i0 + 1] - (q[k] if nt > 0 else 0.0)
    z = q[i0 + 2] - (q[k + 1] if nt > 1 else 0.0)
    vy = q_t[i0 + 1] - (q_t[k] if nt > 0 else 0.0)
    vz = q_t[i0 + 2] - (q_t[k + 1] if nt > 1 else 0.0)
    sa, ca, sb, cb = math.sin(q[i0 + 3]), math.cos(q[i0 + 3]), math.sin(q[i0 + 4]), math.cos(q[i0 + 4])
    w0 = q_t[i0 + 3] + sb * q_t[i0 + 5]
    w1 = ca * q_t[i0 + 4] - sa * cb * q_t[i0 + 5]
    w2 = sa * q_t[i0 + 4] + ca * cb * q_t[i0 + 5]
    a0 = a1 = a2 = 0.0
    if ns > 0:
        a0, a1, a2 = -math.sin(q[i0 + 5]) * ca, math.cos(q[i0 + 5]) * ca, sa
        w0 += q_t[i0 + 6] * a0
        w1 += q_t[i0 + 6] * a1
        w2 += q_t[i0 + 6] * a2
    return y, z, vy, vz, w0, w1, w2, a0, a1, a2


@njit(cache=True)
def history(p, coef, V, Iy, ns, nt, Q, Qt, g, dg):
    """Contact details of one wheelset along a trajectory: rows k of ``Q``, ``Qt`` are its block's
    coordinates and velocities at output k, ``V[k]`` the speed (m/s), ``g[k]``, ``dg[k]`` the track
    under it. Returns (totals (T, 6): force N and moment N m in the vehicle frame; detail (T,
    MAX_POINTS, N_DETAIL); points per output (T); out_of_table per output (T))."""
    T = Q.shape[0]
    tot = np.zeros((T, 6))
    det = np.zeros((T, MAX_POINTS, N_DETAIL))
    npts = np.zeros(T, np.int64)
    oot = np.zeros(T, np.bool_)
    for k in range(T):
        q, q_t = Q[k], Qt[k]
        y, z, vy, vz, w0, w1, w2, _, _, _ = _node_inputs(ns, nt, q, q_t, 0)
        F0, F1, F2, M0, M1, M2, out, n = vehicle_forces(p, coef, V[k], Iy, q[0], y, z, q[3], q[5], q_t[0], vy, vz,
                                                        w0, w1, w2, g[k], dg[k], det[k])
        tot[k, 0], tot[k, 1], tot[k, 2], tot[k, 3], tot[k, 4], tot[k, 5] = F0, F1, F2, M0, M1, M2
        oot[k] = out > 0.5
        npts[k] = n
    return tot, det, npts, oot


@njit(cache=True)
def _generalised_into(p, coef, V, Iy, mask, ns, nt, q, q_t, i0, out, g, dg, detail):
    """Generalised forces of the wheelset whose coordinates start at ``q[i0]`` (node (6), spin (ns),
    track masses (nt)), written into ``out[i0:i0 + 6 + ns + nt]``, with the track under it ``g`` and
    its s-derivatives ``dg`` (the columns of :data:`railmbs.engine.trackframe.COLUMNS`; zeros on
    straight track; see :func:`vehicle_forces`), mapped onto the node's Rxyz coordinates, the spin
    and the track masses. ``detail``: see :func:`contact_forces`. Returns out_of_table."""
    k = i0 + 6 + ns
    y, z, vy, vz, w0, w1, w2, a0, a1, a2 = _node_inputs(ns, nt, q, q_t, i0)
    sa, ca, sb, cb = math.sin(q[i0 + 3]), math.cos(q[i0 + 3]), math.sin(q[i0 + 4]), math.cos(q[i0 + 4])
    g00, g01, g02 = 1.0, 0.0, sb
    g10, g11, g12 = 0.0, ca, -sa * cb
    g20, g21, g22 = 0.0, sa, ca * cb
    F0, F1, F2, M0, M1, M2, oot, _ = vehicle_forces(p, coef, V, Iy, q[i0], y, z, q[i0 + 3], q[i0 + 5], q_t[i0], vy,
                                                    vz, w0, w1, w2, g, dg, detail)
    out[i0], out[i0 + 1], out[i0 + 2] = F0 * mask[0], F1 * mask[1], F2 * mask[2]
    out[i0 + 3] = (g00 * M0 + g10 * M1 + g20 * M2) * mask[3]
    out[i0 + 4] = (g01 * M0 + g11 * M1 + g21 * M2) * mask[4]
    out[i0 + 5] = (g02 * M0 + g12 * M1 + g22 * M2) * mask[5]
    if ns > 0:
        out[i0 + 6] = M0 * a0 + M1 * a1 + M2 * a2
    if nt > 0:
        out[k] = -F1
    if nt > 1:
        out[k + 1] = -F2
    return oot


@njit(cache=True)
def vehicle_forces(p, coef, V, Iy, x, y, z, phi, psi, vx, vy, vz, w0, w1, w2, g, dg, detail):
    """Total contact force (N) and moment (N m, about the wheelset centre) on a wheelset in the vehicle
    frame, with the nominal spin's gyroscopic couple; its state (x, y, z m; roll phi, yaw psi rad;
    velocity m/s; angular velocity rad/s without the nominal spin) is in the vehicle frame, relative
    to the (flexible) track masses; g, dg: the track under it (zeros on straight track). The state
    goes into the local track axes (heading psi_t, cant phi_t), :func:`contact_forces` works there,
    and the forces come back. Returns (Fx, Fy, Fz, Mx, My, Mz, out_of_table, points), ``points`` the
    number of rows of ``detail`` filled."""
    Omega = V / p[P_R_CENTRE]
    cps, sps = math.cos(g[T_PSI]), math.sin(g[T_PSI])
    dy = y - g[T_Y]
    ly, lz = cps * dy - sps * x, z - g[T_Z]
    vy = vy - V * dg[T_Y]
    lvx, lvy, lvz = cps * vx + sps * vy, cps * vy - sps * vx, vz - V * dg[T_Z]
    lw0, lw2 = w0 - V * dg[T_PHI], w2 - V * dg[T_PSI]
    grav = p[P_GRAVITY]
    load = math.cos(g[T_PHI_REF])
    if grav > 0.0:
        load -= V * V * g[T_KAPPA_REF] * math.sin(g[T_PHI_REF]) / grav
    lpsi = psi - g[T_PSI]
    F0, F1, F2, M0, M1, M2, oot, npts, lphi, lwx = contact_forces(p, coef, V, Omega, g[T_KAPPA], load, ly, lz,
                                                                  phi - g[T_PHI], lpsi, lvx, lvy, lvz, lw0, w1,
                                                                  lw2, detail)
    # gyroscopic couple of the spin, -Iy (Omega + omega.e_a) (omega x e_a) in the local track axes: e_a the
    # axle (rolled by the roll the contact used), omega the angular velocity without the nominal spin plus
    # the rotation of the track axes (heading rate V kappa, cant rate); omega.e_a is the spin perturbation
    ox, oy, oz = lwx + V * g[T_DPHI_REF], w1, lw2 + V * g[T_KAPPA_REF]
    ca = math.cos(lphi)
    ex, ey, ez = -math.sin(lpsi) * ca, math.cos(lpsi) * ca, math.sin(lphi)
    h = Iy * (Omega + ox * ex + oy * ey + oz * ez)
    M0 -= h * (oy * ez - oz * ey)
    M1 -= h * (oz * ex - ox * ez)
    M2 -= h * (ox * ey - oy * ex)
    # back to the vehicle frame (roll by the cant, then yaw by the heading)
    c, s = math.cos(g[T_PHI]), math.sin(g[T_PHI])
    F1, F2 = c * F1 - s * F2, s * F1 + c * F2
    M1, M2 = c * M1 - s * M2, s * M1 + c * M2
    F0, F1 = cps * F0 - sps * F1, sps * F0 + cps * F1
    M0, M1 = cps * M0 - sps * M1, sps * M0 + cps * M1
    return F0, F1, F2, M0, M1, M2, oot, npts


@njit(cache=True)
def _samples(tracks, s, ext):
    """Track geometry and its s-derivatives under each wheelset at route position s (zeros where a
    wheelset has no sampler, i.e. on straight track): arrays (wheelsets, N_TRACK); ``ext`` when given."""
    if ext.shape[0] > 0:
        return ext[:, 0, :], ext[:, 1, :]
    rows, slopes, s0, inv_ds, nrows = tracks
    n = s0.size
    g, dg = np.zeros((n, N_TRACK)), np.zeros((n, N_TRACK))
    for j in range(n):
        if nrows[j] > 1:
            track_sample(rows[j], slopes[j], s0[j], inv_ds[j], nrows[j], s, g[j], dg[j])
    return g, dg


@njit(cache=True)
def group_forces(P, coef, V, s, Iy, masks, ns, nt, starts, tracks, ext, q, q_t, out):
    """Generalised forces of all wheelsets of a vehicle, written into ``out``: wheelset j has
    parameters ``P[j]``, table coefficients ``coef[j]``, gyroscopic inertia ``Iy[j]`` (kg m^2), mask
    ``masks[j]``, ``ns[j]`` spin and ``nt[j]`` track coordinates, and its coordinates start at
    ``q[starts[j]]``; V (m/s) and route position s (m) of the reference point; ``tracks`` = (rows,
    slopes, s0, inv_ds, nrows) of each wheelset's track sampler (nrows 0: straight track), or ``ext``
    (wheelsets, 2, N_TRACK): samples and s-derivatives taken in Python (irregular routes; empty
    otherwise). Returns the wheelsets out of their table as a bit mask (bit j: wheelset j)."""
    g, dg = _samples(tracks, s, ext)
    oot = 0
    none = np.zeros((0, N_DETAIL))
    for j in range(P.shape[0]):
        if _generalised_into(P[j], coef[j], V, Iy[j], masks[j], ns[j], nt[j], q, q_t, starts[j], out, g[j], dg[j],
                             none):
            oot |= 1 << j
    return oot


@njit(cache=True)
def group_jacobian(P, coef, V, s, Iy, masks, ns, nt, starts, tracks, ext, q, q_t, f_q, f_v, rel_eps):
    """Jacobian of the left-hand side of the wheel-rail object (minus the derivatives of
    :func:`group_forces`), f_q d/dq + f_v d/dq_t, by central differences in compiled code; each
    wheelset's forces depend only on its own coordinates, so the matrix is block diagonal. Step per
    coordinate: rel_eps * max(|value|, 1e-2) (SI units)."""
    g, dg = _samples(tracks, s, ext)
    none = np.zeros((0, N_DETAIL))
    dim = q.size
    jac = np.zeros((dim, dim))
    qp, vp = q.copy(), q_t.copy()
    fp, fm = np.empty(dim), np.empty(dim)
    for j in range(P.shape[0]):
        i0 = starts[j]
        d = 6 + ns[j] + nt[j]
        for c in range(i0, i0 + d):
            for level in range(2):
                x = qp if level == 0 else vp
                fac = f_q if level == 0 else f_v
                if fac == 0.0:
                    continue
                x0 = x[c]
                h = rel_eps * max(abs(x0), 1e-2)
                x[c] = x0 + h
                _generalised_into(P[j], coef[j], V, Iy[j], masks[j], ns[j], nt[j], qp, vp, i0, fp, g[j], dg[j], none)
                x[c] = x0 - h
                _generalised_into(P[j], coef[j], V, Iy[j], masks[j], ns[j], nt[j], qp, vp, i0, fm, g[j], dg[j], none)
                x[c] = x0
                sc = -fac / (2.0 * h)
                for r in range(i0, i0 + d):
                    jac[r, c] += sc * (fp[r] - fm[r])
    return jac


@njit(cache=True)
def rigid_contact(p, coef, y):
    """Wheelset height (m) and roll (rad) in rigid contact at lateral displacement y (m) from the
    table (first two columns; clamped at the table's ends) and whether y lies outside it."""
    n = int(p[P_NROWS])
    s = (y - p[P_Y0]) * p[P_INV_DY]
    if s < 0.0 or s >= n - 1:
        i = 0 if s < 0.0 else n - 2
        w = 0.0 if s < 0.0 else 1.0
        out = True
    else:
        i = int(s)
        w = s - i
        out = False
    z = ((coef[i, 3, 0] * w + coef[i, 2, 0]) * w + coef[i, 1, 0]) * w + coef[i, 0, 0]
    phi = ((coef[i, 3, 1] * w + coef[i, 2, 1]) * w + coef[i, 1, 1]) * w + coef[i, 0, 1]
    return z, phi, out
