"""The vehicle frame on a curved route.

All bodies live in one reference frame that follows the track centre line at the route position
s(t) of the vehicle reference point (x = 0), with the track's heading and cant. On straight track it
is inertial; on a route it rotates at Omega = (V phi'(s), 0, V kappa(s)) and its origin accelerates
by V^2 kappa towards the curve centre. The suspensions keep working between bodies in this one frame,
unchanged; the route enters in two places:

* inertial loads on every body (:class:`FrameLoads`): gravity resolved in the canted frame,
  centrifugal force -m V^2 kappa (in the track plane and normal to it), the lateral force
  -m Omega_z' x_b of the frame's yaw acceleration at the body's longitudinal position x_b, and the
  torque -I_z Omega_z' (Omega_z' = V' kappa + V^2 kappa'). Neglected: centripetal terms
  Omega^2 x_b (longitudinal, at most (V kappa)^2 |x_b|), Coriolis forces of the small body velocities
  and the frame's roll acceleration at the ends of cant ramps;
* the track under each wheelset (:class:`TrackSampler`), displaced and rotated in the frame by the
  route ahead of or behind the reference point, for the wheel-rail contact (relative coordinates,
  their rates from the moving route, and the curvature terms of the creepages); a route's track
  irregularity is added there, at each wheelset's own position.
"""

from __future__ import annotations

import math

import numpy as np

from ..contact._jit import njit
from ..track.route import Route
from .wheelrail_kernel import track_sample

COLUMNS = ("y", "z", "psi", "phi", "kappa", "kappa_ref", "phi_ref", "dkappa_ref", "dphi_ref")
Y, Z, PSI, PHI, KAPPA, KAPPA_REF, PHI_REF, DKAPPA_REF, DPHI_REF = range(len(COLUMNS))  # indices into a sample


class TrackSampler:
    """Track geometry under a point ``offset`` (m) ahead of the reference point, tabulated against the
    route position s_ref at spacing ``ds`` (m) and linearly interpolated (pure Python: it runs in the
    contact user function). ``__call__(s)`` returns the tuple of :data:`COLUMNS` and their s-derivatives."""

    def __init__(self, route: Route, offset: float, ds: float = 0.25, margin: float = 50.0):
        self.route = route
        self.offset = float(offset)
        constant = len(route.sections) == 1
        lo = -abs(offset) - margin
        hi = route.length + abs(offset) + margin if not constant else lo + 2 * ds
        n = int(math.ceil((hi - lo) / ds)) + 1
        s = lo + ds * np.arange(n)
        g = route.local_geometry(s, self.offset)
        cols = np.column_stack([g["y"], g["z"], g["psi"], g["phi"], g["kappa"], route.curvature(s), route.cant(s),
                                route.curvature_rate(s), route.cant_rate(s)])
        slopes = np.gradient(cols, ds, axis=0)
        # exact rates of the reference point's own curvature and cant
        slopes[:, KAPPA_REF] = route.curvature_rate(s)
        slopes[:, PHI_REF] = route.cant_rate(s)
        self._s0, self._inv = float(s[0]), 1.0 / ds
        self._n = n
        self._rows = [tuple(r) for r in cols]
        self._d = [tuple(r) for r in slopes]
        irr = route.irregularity
        self.irregularity = irr.sampler() if irr is not None else None
        self.use_irregularity = True  # off while steady states and linearisations use the design track

    def __call__(self, s: float):
        x = (s - self._s0) * self._inv
        i = int(x)
        if x < 0:
            i, w = 0, 0.0
        elif i >= self._n - 1:
            i, w = self._n - 2, 1.0
        else:
            w = x - i
        a, b = self._rows[i], self._rows[i + 1]
        da, db = self._d[i], self._d[i + 1]
        v = tuple(p + w * (q - p) for p, q in zip(a, b, strict=True))
        d = tuple(p + w * (q - p) for p, q in zip(da, db, strict=True))
        if self.irregularity is not None and self.use_irregularity:
            # the rails under this point: alignment, level and cross-level added to the design track,
            # the alignment's slope to the heading and its curvature to the local curvature
            y, z, phi, dy, dz, dphi, ddy = self.irregularity(s + self.offset)
            v = list(v)
            d = list(d)
            v[Y] += y
            v[Z] += z
            v[PSI] += dy
            v[PHI] += phi
            v[KAPPA] += ddy
            d[Y] += dy
            d[Z] += dz
            d[PSI] += ddy
            d[PHI] += dphi
        return v, d


def track_tables(samplers: list) -> tuple:
    """The tables of the wheelsets' track samplers as arrays for the kernel: (rows, slopes) of shape
    (wheelsets, rows, columns), padded with the last row; s0 (m), 1 / ds (1/m) and the row count per
    wheelset (0: straight track, no sampler)."""
    n = len(samplers)
    nrows = np.array([s._n if s is not None else 0 for s in samplers], dtype=np.int64)
    width = max(int(nrows.max()), 2)
    rows = np.zeros((n, width, len(COLUMNS)))
    slopes = np.zeros((n, width, len(COLUMNS)))
    s0, inv = np.zeros(n), np.ones(n)
    for j, smp in enumerate(samplers):
        if smp is None:
            continue
        r, d = np.asarray(smp._rows, dtype=float), np.asarray(smp._d, dtype=float)
        rows[j, :r.shape[0]], slopes[j, :r.shape[0]] = r, d
        rows[j, r.shape[0]:], slopes[j, r.shape[0]:] = r[-1], d[-1]
        s0[j], inv[j] = smp._s0, smp._inv
    return rows, slopes, s0, inv, nrows


@njit(cache=True)
def _frame_load_forces(tables, mass, inertia_z, x_b, yaw, V, accel, s, gravity, q, out):
    """Generalised inertial loads of the moving frame on every body (see :class:`FrameLoads`), written
    into ``out`` over the bodies' Rxyz node coordinates ``q`` (6 per body)."""
    rows, slopes, s0, inv_ds, nrows = tables
    g = np.zeros(rows.shape[2])
    dg = np.zeros(rows.shape[2])
    for j in range(mass.size):
        track_sample(rows[j], slopes[j], s0[j], inv_ds[j], nrows[j], s, g, dg)
        kap, phi = g[KAPPA_REF], g[PHI_REF]
        wz_dot = accel * kap + V * V * g[DKAPPA_REF]  # yaw acceleration of the frame (rad/s^2)
        c, sn = math.cos(phi), math.sin(phi)
        ac = V * V * kap
        k = 6 * j
        out[k] = 0.0
        out[k + 1] = mass[j] * (-ac * c - gravity * sn - wz_dot * x_b[j])
        out[k + 2] = mass[j] * (ac * sn - gravity * c)
        tz = -inertia_z[j] * wz_dot if yaw[j] else 0.0
        # a torque about the frame's z axis on the Rxyz angles (a, b, c): G^T (0, 0, tz)
        out[k + 3] = 0.0
        out[k + 4] = math.sin(q[k + 3]) * tz
        out[k + 5] = math.cos(q[k + 3]) * math.cos(q[k + 4]) * tz


class FrameLoads:
    """The inertial loads of the moving frame on all bodies as one Exudyn ``ObjectGenericODE2`` over
    their nodes (one compiled call per evaluation instead of two Python load functions per body):
    gravity resolved in the canted frame, centrifugal force, the lateral force of the frame's yaw
    acceleration at the body's longitudinal position and, for bodies free in yaw, the torque
    -I_z Omega_z' (see the module docstring). The loads depend on time only (and, for the torque, on
    the body's roll and pitch through the Rxyz mapping); like Exudyn's load vectors before, they add
    nothing to the Jacobian."""

    def __init__(self, samplers: list[TrackSampler], speed, masses, inertias_z, yaw_free, gravity: float):
        self.tables = track_tables(samplers)
        self.mass = np.asarray(masses, dtype=float)
        self.inertia_z = np.asarray(inertias_z, dtype=float)
        self.x_b = np.array([smp.offset for smp in samplers], dtype=float)
        self.yaw = np.asarray(yaw_free, dtype=np.bool_)
        self.speed = speed
        self.gravity = float(gravity)
        self.dim = 6 * self.mass.size
        self._out = np.zeros(self.dim)
        self._jac = np.zeros((self.dim, self.dim))

    def force(self, mbs, t: float, itemNumber: int, q, q_t):
        """Exudyn ``forceUserFunction`` (generalised loads on the bodies' node coordinates)."""
        sp = self.speed
        _frame_load_forces(self.tables, self.mass, self.inertia_z, self.x_b, self.yaw, sp(t), sp.acceleration(t),
                           sp.distance(t), self.gravity, np.asarray(q, dtype=float), self._out)
        return self._out

    def jacobian(self, mbs, t: float, itemNumber: int, q, q_t, fODE2: float, fODE2_t: float) -> np.ndarray:
        """Exudyn ``jacobianUserFunction``: zero (loads, as before)."""
        return self._jac
