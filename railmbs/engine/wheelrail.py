"""Wheel-rail force element of one wheelset (pure Python floats: it runs in Exudyn's inner loop).

Kinematics (vehicle frame moving at speed V along straight track; rails move at -V):

* wheelset state: displacement (x, y, z), rotation (roll phi, spin perturbation beta, yaw psi),
  their rates, and the nominal spin Omega0 = V / r_c about the axle, r_c the rolling radius of
  the centred wheelset;
* per wheel the contact point rho (from the wheelset centre), the contact normal n (pointing into
  the wheel) and the in-plane axes e_x (rolling direction of the yawed wheel) and e_t;
* slip velocity s = (V + xdot, ydot, zdot) + omega x rho with omega = angular velocity + Omega0 axle;
  creepages xi_x = s.e_x / V, xi_y = s.e_t / V, spin phi = omega.n / V;
* forces on the wheel: N n + Fx e_x + Fy e_t, spin moment Mz n, with (Fx, Fy, Mz) from the creep law.

Normal forces: ``kinematic`` (wheelset z and roll held by constraints; quasi-static normal forces:
the wheels carry twice the static wheel load W together and the contact forces have no roll moment
about the wheelset centre, so flange forces transfer load to the flanging wheel; the lateral
components of N give the gravitational stiffness) or ``elastic`` (z and roll free; Hertz N from the
penetration of the wheel below the rigid-contact position of the table row, exact to first order in
the deviation).

The nominal spin's gyroscopic couple (+Iy Omega psidot in roll, -Iy Omega phidot in yaw) is added
here, so it is part of the connector and hence of Exudyn's linearisation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..contact.creep import ALIASES, scalar_creep_law
from ..contact.ellipse import ellipse_columns
from ..contact.hertz import effective_modulus
from ..vehicle.specs import ConicalContact, CreepLawSpec, LinearCreep, TableContact, Wheelset
from . import wheelrail_kernel as wk
from .trackframe import DPHI_REF, KAPPA, KAPPA_REF, PHI, PHI_REF, PSI, Y, Z

SIDES = ("left", "right")
POINT_COLUMNS = ("delta", "y_track", "z_track", "gap", "hz_m", "hz_n", "hz_pen", "AB", "c11", "c22", "c23", "wheel_y")
_DELTA, _Y, _Z, _GAP, _M, _N, _PEN, _AB, _C11, _C22, _C23, _WY = range(len(POINT_COLUMNS))
_INACTIVE_GAP = 1.0  # m: a slot without a contact point


def _contact_slots(table, side: str, single: bool = False, fade: float = 0.0) -> list[dict]:
    """Up to two contact points per wheel as continuous table columns ("slots").

    The table has a primary point (gap 0) and a candidate second point per row. Following the rows
    outwards from y = 0, each point is kept in the slot whose wheel-profile position it continues, so
    a slot does not swap identity at a contact jump (where primary and second exchange roles); a slot
    without a point carries its last geometry with a gap of 1 m (inactive).

    ``fade`` (m of gap per m of lateral displacement, 0: off): where the table loses a second point
    (its local gap minimum merges into a shoulder of the profile pair) the gap there is often
    smaller than the static approach (10 um on our S1002/UIC60 table at 0.49 mm, approach 70 um), so
    a loaded point would drop out within one row: the force jumps, and Newton's method on periodic
    orbits cannot converge across it. With ``fade`` the rows without a point take the geometry of
    the nearest row that has one and a gap growing from it at this rate, so the load leaves the
    point over a lateral distance of about approach / fade."""
    fields = ("delta", "y_track", "z_track", "A", "B", "wheel_y")
    n = table.y.size
    p1 = {f: table[f"{side}_{f}"] for f in fields}
    p1["gap"] = np.zeros(n)
    if f"{side}_approach_scale" in table.columns:  # single-point tables only (RSGEO, DYTSI's reading)
        p1["approach_scale"] = table[f"{side}_approach_scale"]
    if single or f"{side}_wheel_y2" not in table.columns:
        return [p1]
    p2 = {f: table[f"{side}_{f}2"] for f in fields}
    p2["gap"] = table[f"{side}_gap2"]
    keys = fields + ("gap",)
    slots = [{f: np.empty(n) for f in keys}, {f: np.empty(n) for f in keys}]
    i0 = int(np.argmin(np.abs(table.y)))
    order = [i0] + list(range(i0 + 1, n)) + list(range(i0 - 1, -1, -1))
    prev = {}
    for i in order:
        ref = prev.get(i - 1 if i > i0 else i + 1)
        pts = [{f: p1[f][i] for f in keys}]
        if np.isfinite(p2["wheel_y"][i]):
            pts.append({f: p2[f][i] for f in keys})
        if ref is None:
            assign = sorted(pts, key=lambda p: -p["wheel_y"])
        elif len(pts) == 2:
            keep = _match_cost(pts, ref)
            swap = _match_cost(pts[::-1], ref)
            assign = pts if keep <= swap else [pts[1], pts[0]]
        else:
            k = 0 if _match_cost([pts[0], None], ref) <= _match_cost([None, pts[0]], ref) else 1
            other = dict(ref[1 - k])
            other["gap"] = _INACTIVE_GAP
            assign = [pts[0], other] if k == 0 else [other, pts[0]]
        if len(assign) == 1:
            other = dict(assign[0])
            other["gap"] = _INACTIVE_GAP
            assign = [assign[0], other]
        for k in range(2):
            for f in keys:
                slots[k][f][i] = assign[k][f]
        prev[i] = assign
    for slot in slots:
        slot["gap"] = np.minimum(slot["gap"], _INACTIVE_GAP)
        if fade > 0:
            _fade_inactive(slot, table.y, fade)
    return slots


def _fade_inactive(slot: dict, y: np.ndarray, rate: float) -> None:
    """In place: each run of inactive rows of ``slot`` between (or beside) rows with a point takes,
    row by row, the geometry of the nearer of the two bounding rows with a point and a gap growing
    from that row's gap by ``rate`` (m/m) times the lateral distance (capped at the inactive gap)."""
    active = slot["gap"] < _INACTIVE_GAP
    if active.all() or not active.any():
        return
    idx = np.flatnonzero(active)
    rows = np.flatnonzero(~active)
    # nearest row with a point below and above each inactive row (-1 where there is none)
    k = np.searchsorted(idx, rows)
    below = np.where(k > 0, idx[np.maximum(k - 1, 0)], -1)
    above = np.where(k < idx.size, idx[np.minimum(k, idx.size - 1)], -1)
    gap = slot["gap"]
    g_below = np.where(below >= 0, gap[below] + rate * np.abs(y[rows] - y[below]), np.inf)
    g_above = np.where(above >= 0, gap[above] + rate * np.abs(y[rows] - y[above]), np.inf)
    src = np.where(g_below <= g_above, below, above)
    new_gap = np.minimum(np.minimum(g_below, g_above), _INACTIVE_GAP)
    for f, col in slot.items():
        if f != "gap":
            col[rows] = col[src]
    gap[rows] = new_gap


def _match_cost(assign: list, ref: list) -> float:
    """Distance on the wheel profile (m) between the points ``assign`` (None: no point) and the slots
    of the previous row ``ref`` they would continue. Only slots that had a point count: an inactive
    slot's carried geometry is not a point to be continued (counting it once sent the primary point
    of our table at y = 3.91 mm into the other slot, so it left one slot and entered the other within
    one row)."""
    cost = 0.0
    for p, r in zip(assign, ref, strict=True):
        if r["gap"] < _INACTIVE_GAP:
            cost += abs(p["wheel_y"] - r["wheel_y"]) if p is not None else 1.0
    return cost


def _rxyz_g(rot) -> tuple:
    """G of an Rxyz node (omega = G theta_dot, global axes) for the angles (a, b, c)."""
    sa, ca, sb, cb = math.sin(rot[0]), math.cos(rot[0]), math.sin(rot[1]), math.cos(rot[1])
    return ((1.0, 0.0, sb), (0.0, ca, -sa * cb), (0.0, sa, ca * cb))


def _to_frame(v, psi: float, phi: float) -> list:
    """Vector in the local track axes (rolled by phi, yawed by psi relative to the vehicle frame)
    expressed in the vehicle frame."""
    c, s = math.cos(phi), math.sin(phi)
    x, y, z = v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]
    c, s = math.cos(psi), math.sin(psi)
    return [c * x - s * y, s * x + c * y, z]


@dataclass
class SpeedProgram:
    """Vehicle speed V(t) = v0 + accel * (t - t0) in m/s (accel in m/s^2), held above ``v_min``,
    and the route position s(t) (m) of the vehicle reference point, ``s0`` at t0."""

    v0: float
    accel: float = 0.0
    t0: float = 0.0
    v_min: float = 0.1
    s0: float = 0.0

    def __call__(self, t: float) -> float:
        v = self.v0 + self.accel * (t - self.t0)
        return v if v > self.v_min else self.v_min

    def acceleration(self, t: float) -> float:
        """dV/dt (m/s^2)."""
        return self.accel if self.v0 + self.accel * (t - self.t0) > self.v_min else 0.0

    def distance(self, t: float) -> float:
        """Route position s(t) (m)."""
        dt = t - self.t0
        v = self.v0 + self.accel * dt
        if v >= self.v_min or self.accel == 0.0:
            return self.s0 + self.v0 * dt + 0.5 * self.accel * dt * dt
        t_min = (self.v_min - self.v0) / self.accel  # speed reached v_min here and stays there
        return self.s0 + self.v0 * t_min + 0.5 * self.accel * t_min * t_min + self.v_min * (dt - t_min)


@dataclass
class ContactState:
    """What one wheel-rail element computed at one state (SI, track axes, forces on the wheels)."""

    t: float
    speed: float
    y: float
    normal: tuple[float, float]  # N on left, right wheel
    creepage: tuple[tuple[float, float, float], tuple[float, float, float]]  # (xi_x, xi_y, spin 1/m)
    creep_force: tuple[tuple[float, float, float], tuple[float, float, float]]  # (Fx, Fy, Mz)
    lateral: tuple[float, float]  # track-lateral force on each wheel (N)
    vertical: tuple[float, float]  # track-vertical force on each wheel (N)
    contact_angle: tuple[float, float]
    rail_contact_y: tuple[float, float]  # lateral contact position in the track frame (m)
    force: tuple[float, float, float]  # total on the wheelset (N)
    moment: tuple[float, float, float]  # total about the wheelset centre (N m)
    out_of_table: bool = False

    @property
    def y_over_q(self) -> tuple[float, float]:
        """Lateral over vertical wheel force, positive when the rail pushes the wheel towards the
        track centre (flange side): -Y/Q on the left wheel, +Y/Q on the right."""
        out = []
        for k, s in enumerate((-1.0, 1.0)):
            q = self.vertical[k]
            out.append(s * self.lateral[k] / q if q > 1.0 else 0.0)
        return tuple(out)


@dataclass(eq=False)
class WheelRailElement:
    """Contact forces between one wheelset and the two rails."""

    wheelset: Wheelset
    contact: object
    creep: object
    normal: str
    wheel_load: float
    speed: SpeedProgram
    table_columns: dict = field(default_factory=dict, repr=False)
    r_centre: float = 0.0
    out_of_table: bool = False
    free_mask: tuple = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    y_range: tuple | None = None
    track: object = None  # TrackSampler on a curved route, None on straight track
    gravity: float = 9.81
    track_dofs: int = 0  # flexible track: 1 (lateral) or 2 (lateral, vertical) track coordinates
    track_index: int = -1  # ODE2 index of the first track coordinate
    spin_dofs: int = 0  # 1: the spin perturbation is a coordinate of its own (not the node's pitch)
    spin_index: int = -1  # ODE2 index of that coordinate
    calls: int = 0  # user-function calls by Exudyn so far (diagnostics, benchmarks)

    def __post_init__(self) -> None:
        ws = self.wheelset
        self._Iy = ws.inertia[1] if ws.gyroscopic_inertia is None else ws.gyroscopic_inertia
        self._load_factor = 1.0
        if isinstance(self.contact, ConicalContact):
            self.r_centre = ws.r0
        elif isinstance(self.contact, TableContact):
            t = self.contact.table
            if abs(t.r0 - ws.r0) > 1e-9:
                raise ValueError(f"{ws.name}: contact table r0 = {t.r0} m differs from the wheelset r0 = {ws.r0} m")
            self._prepare_table()
        if isinstance(self.creep, CreepLawSpec):
            self._law = scalar_creep_law(self.creep.law)
        if isinstance(self.contact, TableContact):
            self._estar = effective_modulus(self.contact.E, self.contact.nu)
        self._build_kernel()

    # --- table preparation ------------------------------------------------------------------------
    def _prepare_table(self) -> None:
        t = self.contact.table
        nu = self.creep.nu if isinstance(self.creep, CreepLawSpec) else self.contact.nu
        names, cols = ["z", "phi"], [t["z"], t["phi"]]
        self._slots = {}
        for side in SIDES:
            slots = _contact_slots(t, side, single=not (self.contact.two_point and self.normal == "elastic"),
                                   fade=self.contact.fade)
            self._slots[side] = len(slots)
            for k, slot in enumerate(slots):
                ell, _ = ellipse_columns(slot["A"], slot["B"], nu)
                slot.update(ell)
                if "approach_scale" in slot:  # the approach at the tabulated force is the table's
                    slot["hz_pen"] = slot["hz_pen"] * slot["approach_scale"]
                slot["AB"] = slot["A"] + np.maximum(slot["B"], 0.02 * slot["A"])
                for f in POINT_COLUMNS:
                    names.append(f"{side}{k}_{f}")
                    cols.append(slot[f])
        data = np.column_stack(cols)
        # C1 interpolation (monotone cubic Hermite): a piecewise-linear table has a kink at every row,
        # which forces adaptive integrators into tiny steps; PCHIP keeps jumps local without overshoot
        slopes = PchipInterpolator(t.y, data, axis=0).derivative()(t.y) * t.dy
        self._y0 = float(t.y[0])
        self._inv_dy = 1.0 / t.dy
        self._n = t.y.size
        self._rows = [tuple(r) for r in data.tolist()]  # Python floats: fast scalar access
        self._slopes = [tuple(r) for r in slopes.tolist()]
        # the same Hermite cubic per interval as polynomial coefficients in w (Horner form, numpy):
        # evaluating all columns at once costs a few numpy operations instead of a Python loop
        a, b, da, db = data[:-1], data[1:], slopes[:-1], slopes[1:]
        self._coef = np.ascontiguousarray(np.stack([a, da, 3 * (b - a) - 2 * da - db, 2 * (a - b) + da + db], axis=1))
        self._ix = {n: i for i, n in enumerate(names)}
        self.r_centre = 0.5 * (float(t("left_r", 0.0)) + float(t("right_r", 0.0)))
        self.y_range = t.y_range

    def rigid_contact(self, y: float) -> tuple[float, float]:
        """Wheelset height (m) and roll (rad) in rigid contact at lateral displacement ``y`` (m)."""
        if isinstance(self.contact, ConicalContact):
            return 0.0, 0.0
        flag = self.out_of_table
        row = self._row(y)[0]
        self.out_of_table = flag
        return float(row[0]), float(row[1])

    def rigid_contact_height(self) -> float:
        """Wheelset vertical displacement (m) at which the centred wheelset touches both rails."""
        return self.rigid_contact(0.0)[0]

    def _row(self, y: float):
        """Table row at y (monotone cubic Hermite) and the slopes dz_r/dy, dphi_r/dy of its first two columns."""
        s = (y - self._y0) * self._inv_dy
        i = int(s)
        if s < 0 or i >= self._n - 1:
            self.out_of_table = True
            i = 0 if s < 0 else self._n - 2
            w = 0.0 if s < 0 else 1.0
        else:
            w = s - i
        a, b = self._rows[i], self._rows[i + 1]
        da, db = self._slopes[i], self._slopes[i + 1]
        w2 = w * w
        c = self._coef[i]
        row = (((c[3] * w + c[2]) * w + c[1]) * w + c[0]).tolist()
        g00, g10, g01, g11 = 6 * w2 - 6 * w, 3 * w2 - 4 * w + 1, 6 * w - 6 * w2, 3 * w2 - 2 * w
        inv = self._inv_dy
        dz = (g00 * a[0] + g10 * da[0] + g01 * b[0] + g11 * db[0]) * inv
        dphi = (g00 * a[1] + g10 * da[1] + g01 * b[1] + g11 * db[1]) * inv
        return row, dz, dphi

    # --- contact points ---------------------------------------------------------------------------
    def _points(self, y: float, z: float, phi: float, yd: float, zd: float, phid: float, table_row=None):
        """Active contact points: (wheel index 0/1, rho, delta, N or None, row, column offset).
        ``table_row``: :meth:`_row` at y if the caller has it already."""
        if isinstance(self.contact, ConicalContact):
            lam, l0, r0 = self.contact.conicity, self.contact.l0, self.wheelset.r0
            return [(0, (0.0, l0, -(r0 + lam * y)), 0.0, None, None, 0),
                    (1, (0.0, -l0, -(r0 - lam * y)), 0.0, None, None, 0)]
        row, dz_dy, dphi_dy = table_row if table_row is not None else self._row(y)
        z_r, phi_r = row[0], row[1]
        out = []
        for w, (side, sgn) in enumerate((("left", 1.0), ("right", -1.0))):
            offsets = [self._ix[f"{side}{k}_delta"] for k in range(self._slots[side])]
            if self.normal == "kinematic":
                # the point in rigid contact (smallest gap) carries the static load
                o = min(offsets, key=lambda o: row[o + _GAP])
                out.append((w, (0.0, row[o + _Y] - y, row[o + _Z] - (self.wheelset.r0 + z_r)), row[o], None, row, o))
                continue
            dz, dphi = z - z_r, phi - phi_r
            dphid = phid - dphi_dy * yd
            for o in offsets:
                delta = row[o]
                ry = row[o + _Y] - y
                rz = row[o + _Z] - (self.wheelset.r0 + z_r)
                sd, cd = math.sin(delta), math.cos(delta)
                # normal approach: displacement of the point from the rigid-contact configuration,
                # less the gap the point had there
                pen = sgn * (-rz * dphi) * sd - (dz + ry * dphi) * cd - row[o + _GAP] * cd
                if pen <= 0.0:
                    continue
                N = self._estar * (pen / (row[o + _PEN] * row[o + _AB] ** (1.0 / 3.0))) ** 1.5
                pen_rate = -sgn * rz * dphid * sd - (zd - dz_dy * yd + ry * dphid) * cd
                N = N + self.contact.damping * wk.damping_onset(pen) * pen_rate
                if N > 0.0:
                    out.append((w, (0.0, ry, rz), delta, N, row, o))
        return out

    # --- forces -----------------------------------------------------------------------------------
    def evaluate(self, t: float, disp, rot, vel, angvel, record: bool = True):
        """Contact forces for the wheelset state (track axes; rot = roll, spin perturbation, yaw).

        Returns a :class:`ContactState` (per wheel: summed normal, lateral and vertical forces; angle,
        creepages and creep forces of its most loaded point), or with ``record=False`` just
        (force, moment) lists."""
        V, kap, frame_rate, g, disp, rot, vel, angvel = self._track_axes(t, disp, rot, vel, angvel)
        y, z = disp[1], disp[2]
        phi, psi = rot[0], rot[2]
        body_angvel = angvel  # of the coordinates: the gyroscopic couple below
        table_row = None
        if self.normal == "kinematic" and isinstance(self.contact, TableContact):
            # quasi-static contact: the contact points move as those of a wheelset in rigid contact, at
            # the table's height and roll for its lateral displacement (the held z and roll coordinates
            # stay centred). The roll matters: on level rails both contact points lie equally deep below
            # the axle in track axes, and the rolling-radius difference acts through the rolled spin axis.
            # Like the roll inertia, the gyroscopic couple of this geometric roll is left out: at the
            # flange (d phi_r / dy up to 10 rad/m) it would act as an impulsive yaw moment.
            table_row = self._row(y)
            row, dz_dy, dphi_dy = table_row
            z, phi = row[0], row[1]
            vel = (vel[0], vel[1], dz_dy * vel[1])
            angvel = (dphi_dy * vel[1], angvel[1], angvel[2])
        Omega = V / self.r_centre
        # total angular velocity: measured perturbation + nominal spin about the rolled/yawed axle
        ea = (-math.sin(psi) * math.cos(phi), math.cos(psi) * math.cos(phi), math.sin(phi))
        w = (angvel[0] + Omega * ea[0], angvel[1] + Omega * ea[1], angvel[2] + Omega * ea[2])
        vc = (V + vel[0], vel[1], vel[2])
        e1 = (math.cos(psi), math.sin(psi), 0.0)
        F = [0.0, 0.0, 0.0]
        M = [0.0, 0.0, 0.0]
        if record:
            normals, lat, vert = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]
            best = [None, None]
        pts = []
        row = None
        for wheel, rho, delta, N, row, o in self._points(y, z, phi, vel[1], vel[2], angvel[0], table_row):
            sgn = 1.0 if wheel == 0 else -1.0
            sd, cd = math.sin(delta), math.cos(delta)
            n = (0.0, -sgn * sd, cd)
            # lateral in-plane axis e_t = n x e1 (normalised), rolling axis e_x = e_t x n
            et = (n[1] * e1[2] - n[2] * e1[1], n[2] * e1[0] - n[0] * e1[2], n[0] * e1[1] - n[1] * e1[0])
            nt = math.sqrt(et[0] ** 2 + et[1] ** 2 + et[2] ** 2)
            et = (et[0] / nt, et[1] / nt, et[2] / nt)
            ex = (et[1] * n[2] - et[2] * n[1], et[2] * n[0] - et[0] * n[2], et[0] * n[1] - et[1] * n[0])
            # in a curve the track frame turns at V kappa: the rail under a wheel at lateral position
            # y_c is longer by the factor (1 - kappa y_c), and the yaw rate adds to the spin
            s = (vc[0] + w[1] * rho[2] - w[2] * rho[1] - V * kap * (y + rho[1]),
                 vc[1] + w[2] * rho[0] - w[0] * rho[2],
                 vc[2] + w[0] * rho[1] - w[1] * rho[0])
            xi = ((s[0] * ex[0] + s[1] * ex[1] + s[2] * ex[2]) / V, (s[0] * et[0] + s[1] * et[1] + s[2] * et[2]) / V,
                  (w[0] * n[0] + w[1] * n[1] + w[2] * n[2]) / V + kap * n[2])
            if N is None:  # kinematic or conical: first estimate from the static wheel load
                N = self.wheel_load / cd
            pts.append([wheel, rho, delta, N, row, o, n, ex, et, xi])
        if self.normal == "kinematic" and row is not None and len(pts) == 2:
            self._load_factor = self._vertical_load_factor(V, g)
            self._load_transfer(pts)
        for wheel, rho, delta, N, row, o, n, ex, et, xi in pts:
            fx, fy, mz = self._creep(N, xi, row, o)
            f0 = fx * ex[0] + fy * et[0]
            f1 = N * n[1] + fx * ex[1] + fy * et[1]
            f2 = N * n[2] + fx * ex[2] + fy * et[2]
            F[0] += f0
            F[1] += f1
            F[2] += f2
            M[0] += rho[1] * f2 - rho[2] * f1
            M[1] += rho[2] * f0 - rho[0] * f2 + mz * n[1]
            M[2] += rho[0] * f1 - rho[1] * f0 + mz * n[2]
            if record:
                normals[wheel] += N
                lat[wheel] += f1
                vert[wheel] += f2
                if best[wheel] is None or N > best[wheel][0]:
                    best[wheel] = (N, delta, xi, (fx, fy, mz), y + rho[1])
        F, M = self._vehicle_axes(F, M, g, Omega, body_angvel, frame_rate)
        if not record:
            return F, M
        empty = (0.0, float("nan"), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), float("nan"))
        b = [bb if bb is not None else empty for bb in best]
        return ContactState(t, V, y, tuple(normals), (b[0][2], b[1][2]), (b[0][3], b[1][3]), tuple(lat), tuple(vert),
                            (b[0][1], b[1][1]), (b[0][4], b[1][4]), tuple(F), tuple(M), self.out_of_table)

    def _track_axes(self, t: float, disp, rot, vel, angvel):
        """Speed V (m/s), track curvature (1/m), the vehicle frame's roll and yaw rates (rad/s), the
        track geometry under the wheelset (None on straight track) and the wheelset state in the local
        track axes."""
        V = self.speed(t)
        if self.track is None:
            return V, 0.0, (0.0, 0.0), None, disp, rot, vel, angvel
        # track under the wheelset: its position, heading, cant and their rates in the vehicle frame
        g, d = self.track(self.speed.distance(t))
        frame_rate = (V * g[DPHI_REF], V * g[KAPPA_REF])
        cps, sps = math.cos(g[PSI]), math.sin(g[PSI])
        dy = disp[1] - g[Y]
        disp = (cps * disp[0] + sps * dy, cps * dy - sps * disp[0], disp[2] - g[Z])
        rot = (rot[0] - g[PHI], rot[1], rot[2] - g[PSI])
        vy = vel[1] - V * d[Y]
        vel = (cps * vel[0] + sps * vy, cps * vy - sps * vel[0], vel[2] - V * d[Z])
        angvel = (angvel[0] - V * d[PHI], angvel[1], angvel[2] - V * d[PSI])
        return V, g[KAPPA], frame_rate, g, disp, rot, vel, angvel

    def _vertical_load_factor(self, V: float, g) -> float:
        """Weight and centrifugal force normal to the canted track plane, per unit weight (-)."""
        if g is None:
            return 1.0
        return math.cos(g[PHI_REF]) - V * V * g[KAPPA_REF] * math.sin(g[PHI_REF]) / self.gravity

    def _vehicle_axes(self, F, M, g, Omega: float, angvel, frame_rate):
        """Contact force and moment from the local track axes back to the vehicle frame, plus the
        gyroscopic couple of the nominal spin (absolute yaw and roll rates)."""
        if g is not None:
            F, M = _to_frame(F, g[PSI], g[PHI]), _to_frame(M, g[PSI], g[PHI])
        M[0] += self._Iy * Omega * (angvel[2] + frame_rate[1])
        M[2] -= self._Iy * Omega * (angvel[0] + frame_rate[0])
        return F, M

    def forces(self, t: float, disp, rot, vel, angvel):
        """Total contact force (N) and moment (N m) on the wheelset, vehicle frame: the compiled kernel
        where it covers the model (:mod:`.wheelrail_kernel`), else :meth:`evaluate`."""
        if self._kernel_params is None:
            return self.evaluate(t, disp, rot, vel, angvel, record=False)
        V, kap, frame_rate, g, disp, rot, vel, angvel = self._track_axes(t, disp, rot, vel, angvel)
        Omega = V / self.r_centre
        r = wk.contact_forces(self._kernel_params, self._kernel_coef, V, Omega, kap, self._vertical_load_factor(V, g),
                           disp[1], disp[2], rot[0], rot[2], vel[0], vel[1], vel[2], angvel[0], angvel[1], angvel[2])
        if r[6]:
            self.out_of_table = True
        return self._vehicle_axes([r[0], r[1], r[2]], [r[3], r[4], r[5]], g, Omega, angvel, frame_rate)

    @property
    def _mask_array(self) -> np.ndarray:
        if getattr(self, "_mask_cache", (None,))[0] != self.free_mask:
            self._mask_cache = (self.free_mask, np.asarray(self.free_mask, dtype=float))
        return self._mask_cache[1]

    def _build_kernel(self) -> None:
        """Parameter vector and table coefficients of the compiled kernel, or None where it does not
        apply (no numba, FASTSIM, conical wheels with a nonlinear law)."""
        self._kernel_params = None
        self._kernel_coef = np.zeros((0, 4, 0))
        table = isinstance(self.contact, TableContact)
        linear = isinstance(self.creep, LinearCreep)
        law = None if linear else ALIASES.get(self.creep.law.lower().replace("-", "_"), self.creep.law.lower())
        if not wk.HAVE_NUMBA or (not linear and law not in wk.LAW_CODES):
            return
        if not table and not (isinstance(self.contact, ConicalContact) and linear):
            return
        p = np.zeros(wk.N_PARAMS)
        p[wk.P_TABLE] = float(table)
        p[wk.P_KINEMATIC] = float(self.normal == "kinematic")
        p[wk.P_R0] = self.wheelset.r0
        p[wk.P_WHEEL_LOAD] = self.wheel_load
        p[wk.P_R_CENTRE] = self.r_centre
        p[wk.P_SPEED] = np.nan
        p[wk.P_KA] = p[wk.P_KS] = p[wk.P_A_FRIC] = 1.0
        if linear:
            p[wk.P_LAW] = wk.LAW_SPEC_LINEAR
            c = self.creep
            p[wk.P_F11], p[wk.P_F22], p[wk.P_F23], p[wk.P_F33] = c.f11, c.f22, c.f23, c.f33
        else:
            p[wk.P_LAW] = wk.LAW_CODES[law]
            p[wk.P_MU], p[wk.P_G], p[wk.P_NU] = self.creep.mu, self.creep.G, self.creep.nu
            opts = dict(self.creep.options)
            for key, idx in (("kA", wk.P_KA), ("kS", wk.P_KS), ("A_fric", wk.P_A_FRIC), ("B_fric", wk.P_B_FRIC)):
                p[idx] = float(opts.pop(key, p[idx]))
            speed = opts.pop("speed", None)
            p[wk.P_SPEED] = np.nan if speed is None else float(speed)
        if table:
            p[wk.P_ESTAR] = self._estar
            p[wk.P_DAMPING] = self.contact.damping
            p[wk.P_Y0], p[wk.P_INV_DY], p[wk.P_NROWS] = self._y0, self._inv_dy, self._n
            p[wk.P_SLOTS_LEFT], p[wk.P_SLOTS_RIGHT] = self._slots["left"], self._slots["right"]
            self._kernel_coef = self._coef
        else:
            p[wk.P_CONICITY], p[wk.P_L0] = self.contact.conicity, self.contact.l0
        self._kernel_params = p

    def _creep(self, N: float, xi, row, o):
        """Creep forces (Fx, Fy, Mz) at one point for normal force N (N) and creepages xi."""
        if isinstance(self.creep, LinearCreep):
            c = self.creep
            return -c.f11 * xi[0], -c.f22 * xi[1] - c.f23 * xi[2], c.f23 * xi[1] - c.f33 * xi[2]
        if N <= 0.0:
            return 0.0, 0.0, 0.0
        cr = self.creep
        cc = (3.0 * N / (4.0 * self._estar * row[o + _AB])) ** (1.0 / 3.0)
        return self._law(xi[0], xi[1], xi[2], row[o + _M] * cc, row[o + _N] * cc, N, cr.mu, cr.G, cr.nu,
                         (row[o + _C11], row[o + _C22], row[o + _C23]), **cr.options)

    def _load_transfer(self, pts, iterations: int = 3) -> None:
        """Quasi-static normal forces of a wheelset held in z and roll: the two wheels together carry
        twice the static wheel load and the contact forces have no roll moment about the wheelset
        centre (the suspension's forces are taken as symmetric). A flange force therefore loads the
        flanging wheel, as on a real wheelset, instead of being capped at W tan(delta). Solved by a
        fixed-point iteration with the creep forces taken per unit normal force (2x2 linear system per
        iteration)."""
        W2 = 2.0 * self.wheel_load * self._load_factor
        for _ in range(iterations):
            a = []  # per wheel: vertical force and roll moment per newton of normal force
            for _w, rho, _d, N, row, o, n, ex, et, xi in pts:
                fx, fy, _ = self._creep(N, xi, row, o)
                # creep forces counted per unit normal force (secant): exact once they saturate (F ~ mu N)
                k = 1.0 / N if N > 1e-9 else 0.0
                gy = n[1] + (fx * ex[1] + fy * et[1]) * k
                gz = n[2] + (fx * ex[2] + fy * et[2]) * k
                a.append((gz, rho[1] * gz - rho[2] * gy))
            (a11, a21), (a12, a22) = a
            det = a11 * a22 - a12 * a21
            if abs(det) < 1e-12:
                return
            nl = W2 * a22 / det
            nr = -W2 * a21 / det
            if nl < 0.0:  # left wheel lifts: the right carries the vertical load alone
                nl, nr = 0.0, W2 / a12
            elif nr < 0.0:
                nl, nr = W2 / a11, 0.0
            pts[0][3], pts[1][3] = max(nl, 0.0), max(nr, 0.0)

    def relative_y(self, t: float, y: float, y_track: float = 0.0) -> float:
        """Lateral displacement (m) of the wheelset relative to the track under it, from its
        displacement ``y`` in the vehicle frame and the flexible track's lateral displacement."""
        y = y - y_track
        if self.track is None:
            return y
        return y - self.track(self.speed.distance(t))[0][Y]

    def observe(self, t: float, q, v, i0: int) -> ContactState:
        """The :class:`ContactState` of the wheelset at time ``t`` (s) from the full coordinate and
        velocity vectors (``i0``: index of its x coordinate), as an observation: the out-of-table
        flag of the running simulation is left as it was."""
        flag = self.out_of_table
        st = self.evaluate(t, *self.wheelset_state(q, v, i0))
        self.out_of_table = flag
        return st

    def wheelset_state(self, q, v, i0: int):
        """(disp, rot, vel, angvel) of the wheelset relative to its (flexible) track from the full
        coordinate and velocity vectors; ``i0`` is the index of the wheelset's x coordinate."""
        extra_q, extra_v = [], []
        for k in range(self.spin_dofs):
            extra_q.append(q[self.spin_index + k])
            extra_v.append(v[self.spin_index + k])
        for k in range(self.track_dofs):
            extra_q.append(q[self.track_index + k])
            extra_v.append(v[self.track_index + k])
        return self._node_state(list(q[i0:i0 + 6]) + extra_q, list(v[i0:i0 + 6]) + extra_v)[:4]

    def _node_state(self, q, q_t):
        """(disp, rot, vel, angvel, G, axle) from the coordinates of the wheel-rail object: wheelset
        node (6), spin (``spin_dofs``), track masses (``track_dofs``)."""
        ns, nt = self.spin_dofs, self.track_dofs
        k = 6 + ns
        disp = (q[0], q[1] - (q[k] if nt else 0.0), q[2] - (q[k + 1] if nt > 1 else 0.0))
        vel = (q_t[0], q_t[1] - (q_t[k] if nt else 0.0), q_t[2] - (q_t[k + 1] if nt > 1 else 0.0))
        G = _rxyz_g((q[3], q[4], q[5]))
        a, b, c = q_t[3], q_t[4], q_t[5]
        w = [G[0][0] * a + G[0][1] * b + G[0][2] * c, G[1][0] * a + G[1][1] * b + G[1][2] * c,
             G[2][0] * a + G[2][1] * b + G[2][2] * c]
        axle = None
        if ns:  # the spin perturbation turns about the (rolled, yawed) axle
            cp, sp = math.cos(q[3]), math.sin(q[3])
            axle = (-math.sin(q[5]) * cp, math.cos(q[5]) * cp, sp)
            s = q_t[6]
            w = [w[0] + s * axle[0], w[1] + s * axle[1], w[2] + s * axle[2]]
        rot = (q[3], q[6] if ns else q[4], q[5])
        return disp, rot, vel, w, G, axle

    def generic_user_function(self, mbs, t, itemNumber, q, q_t):
        """Exudyn ``ObjectGenericODE2`` force user function over (wheelset node, spin, track nodes):
        the contact forces as generalised forces on the wheelset's Rxyz coordinates and its spin,
        and their reaction on the track coordinates."""
        self.calls += 1
        if self.track is None and self._kernel_params is not None:  # straight track: all compiled
            V = self.speed(t)
            Omega = V / self.r_centre
            out, oot = wk.generalised_forces(self._kernel_params, self._kernel_coef, V, Omega, self._Iy,
                                             self._mask_array, self.spin_dofs, self.track_dofs,
                                             np.asarray(q, dtype=float), np.asarray(q_t, dtype=float))
            if oot:
                self.out_of_table = True
            return out
        if not isinstance(q, list):  # numpy arrays from Exudyn: Python floats are much faster below
            q, q_t = q.tolist(), q_t.tolist()
        disp, rot, vel, w, G, axle = self._node_state(q, q_t)
        F, M = self.forces(t, disp, rot, vel, w)
        k = self.free_mask
        out = [F[0] * k[0], F[1] * k[1], F[2] * k[2]]
        M0, M1, M2 = M
        out += [(G[0][0] * M0 + G[1][0] * M1 + G[2][0] * M2) * k[3],
                (G[0][1] * M0 + G[1][1] * M1 + G[2][1] * M2) * k[4],
                (G[0][2] * M0 + G[1][2] * M1 + G[2][2] * M2) * k[5]]
        if axle is not None:
            out.append(M0 * axle[0] + M1 * axle[1] + M2 * axle[2])
        if self.track_dofs:
            out.append(-F[1])
            if self.track_dofs > 1:
                out.append(-F[2])
        return out
