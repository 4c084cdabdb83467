"""Wheel-rail force element of one wheelset: the model, its contact-table preparation and its
per-wheel details; the equations themselves are compiled once in :mod:`.wheelrail_kernel`, and
Exudyn calls all wheelsets of a vehicle together (:mod:`.wheelrail_group`).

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

The spin's gyroscopic couple -Iy (Omega + omega . e_a) (omega x e_a) (e_a the axle, omega the wheelset's
angular velocity without the nominal spin, omega . e_a its spin perturbation: to first order
+Iy Omega psidot in roll, -Iy Omega phidot in yaw, with quasi-static contact phidot the table's roll
rate) is added here, so it is part of the connector and hence of Exudyn's linearisation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..contact.creep import ALIASES
from ..contact.ellipse import ellipse_columns
from ..contact.fastsim import BOUNDS, DEFAULT_GRID, FLEXIBILITIES
from ..contact.hertz import effective_modulus
from ..vehicle.specs import ConicalContact, CreepLawSpec, LinearCreep, TableContact, Wheelset
from . import wheelrail_kernel as wk
from .table_interp import hermite_coefficients
from .trackframe import COLUMNS, PSI, Y

SIDES = ("left", "right")
POINT_COLUMNS = ("delta", "y_track", "z_track", "gap", "hz_m", "hz_n", "hz_pen", "AB", "c11", "c22", "c23", "wheel_y")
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


_STRAIGHT = np.zeros(len(COLUMNS))  # the track sample of straight track
_NO_DETAIL = np.zeros((0, wk.N_DETAIL))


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
        track centre (flange side): -Y/Q on the left wheel, +Y/Q on the right (:func:`y_over_q`)."""
        return tuple(float(y_over_q(self.lateral[k], self.vertical[k], s)) for k, s in enumerate(WHEEL_SIGNS))


WHEEL_SIGNS = (-1.0, 1.0)  # left, right: the sign that makes Y/Q positive towards the flange


def y_over_q(lateral, vertical, sign: float):
    """sign * Y / Q of a wheel (0 where Q <= 1 N); floats or arrays (N)."""
    loaded = np.asarray(vertical) > 1.0
    return np.where(loaded, sign * np.asarray(lateral) / np.where(loaded, vertical, 1.0), 0.0)


def wheel_summary(det: np.ndarray, npts: np.ndarray) -> list[dict]:
    """Per wheel (left, right) from kernel detail rows ``det`` (T, points, N_DETAIL) with ``npts``
    (T) rows used: normal, lateral and vertical force summed over its points (N), and ``best``, the
    detail row of its most loaded point (the first of equal ones), with ``any`` False where the wheel
    has no point."""
    T = det.shape[0]
    used = np.arange(det.shape[1])[None, :] < np.asarray(npts)[:, None]
    out = []
    for w in range(2):
        mine = used & (det[:, :, wk.D_WHEEL] == w)
        N = np.where(mine, det[:, :, wk.D_N], 0.0)
        best = np.argmax(np.where(mine, N, -np.inf), axis=1)
        out.append({"normal": N.sum(axis=1), "lateral": np.where(mine, det[:, :, wk.D_LAT], 0.0).sum(axis=1),
                    "vertical": np.where(mine, det[:, :, wk.D_VERT], 0.0).sum(axis=1),
                    "best": det[np.arange(T), best], "any": mine.any(axis=1)})
    return out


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
        self._estar = 0.0
        if isinstance(self.contact, ConicalContact):
            self.r_centre = ws.r0
            if not isinstance(self.creep, LinearCreep):
                raise ValueError(f"{ws.name}: conical wheels carry no contact ellipse, so they need fixed creep "
                                 f"coefficients (LinearCreep); got the creep law {self.creep.law!r}")
        elif isinstance(self.contact, TableContact):
            t = self.contact.table
            if abs(t.r0 - ws.r0) > 1e-9:
                raise ValueError(f"{ws.name}: contact table r0 = {t.r0} m differs from the wheelset r0 = {ws.r0} m")
            self._estar = effective_modulus(self.contact.E, self.contact.nu)
            self._prepare_table()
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
                cols += [slot[f] for f in POINT_COLUMNS]
                names += [f"{side}{k}_{f}" for f in POINT_COLUMNS]
        data = np.column_stack(cols)
        # the kernel's table at the rows, columns by name (diagnostics and tests)
        self.table_data, self.table_index = data, {n: i for i, n in enumerate(names)}
        # cubic Hermite interpolation between rows (a piecewise-linear table has a kink at every row,
        # which forces adaptive integrators into tiny steps), slopes by TableContact.interpolation;
        # the kernel evaluates the cubic per interval as polynomial coefficients in w (Horner form).
        self._y0 = float(t.y[0])
        self._inv_dy = 1.0 / t.dy
        self._n = t.y.size
        self._coef = hermite_coefficients(t.y, data, self.contact.interpolation)
        self.r_centre = 0.5 * (float(t("left_r", 0.0)) + float(t("right_r", 0.0)))
        self.y_range = t.y_range

    def rigid_contact(self, y: float) -> tuple[float, float]:
        """Wheelset height (m) and roll (rad) in rigid contact at lateral displacement ``y`` (m)."""
        if isinstance(self.contact, ConicalContact):
            return 0.0, 0.0
        z, phi, _ = wk.rigid_contact(self._kernel_params, self._kernel_coef, float(y))
        return float(z), float(phi)

    def rigid_contact_height(self) -> float:
        """Wheelset vertical displacement (m) at which the centred wheelset touches both rails."""
        return self.rigid_contact(0.0)[0]

    # --- forces -----------------------------------------------------------------------------------
    def track_sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The track under the wheelset at time ``t`` (s): the :data:`~railmbs.engine.trackframe.COLUMNS`
        (m, rad, 1/m) and their derivatives along the route, zeros on straight track."""
        if self.track is None:
            return _STRAIGHT, _STRAIGHT
        g, d = self.track(self.speed.distance(t))
        return np.asarray(g, dtype=float), np.asarray(d, dtype=float)

    def points(self, t: float, disp, rot, vel, angvel) -> np.ndarray:
        """One row per active contact point (columns ``D_*`` of :mod:`.wheelrail_kernel`: wheel 0 left /
        1 right, N (N), angle (rad), creepages (-, -, 1/m), creep forces (N, N, N m), lateral and
        vertical force in the local track axes (N), contact position y (m), semi-axes a, b (m) and
        Kalker's C11, C22, C23) for the state as in :meth:`evaluate`."""
        return self._evaluate(t, disp, rot, vel, angvel, True)[2]

    def evaluate(self, t: float, disp, rot, vel, angvel, record: bool = True):
        """Contact forces for the wheelset state in the vehicle frame (relative to its flexible track;
        rot = roll, spin perturbation, yaw; angvel without the nominal spin), by the compiled
        equations of :mod:`.wheelrail_kernel`.

        Returns a :class:`ContactState` (per wheel: summed normal, lateral and vertical forces in the
        local track axes; angle, creepages and creep forces of its most loaded point), or with
        ``record=False`` just (force, moment) lists in the vehicle frame."""
        F, M, detail, g = self._evaluate(t, disp, rot, vel, angvel, record)
        if not record:
            return F, M
        wheels = wheel_summary(detail[None], np.array([detail.shape[0]]))
        best = []
        for w in wheels:
            r = w["best"][0]
            if w["any"][0]:
                best.append((float(r[wk.D_DELTA]), (float(r[wk.D_XIX]), float(r[wk.D_XIY]), float(r[wk.D_SPIN])),
                             (float(r[wk.D_FX]), float(r[wk.D_FY]), float(r[wk.D_MZ])), float(r[wk.D_RAIL_Y])))
            else:
                best.append((float("nan"), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), float("nan")))
        cps, sps = math.cos(g[PSI]), math.sin(g[PSI])
        y = cps * (disp[1] - g[Y]) - sps * disp[0]  # in the local track axes
        pair = [tuple(float(w[k][0]) for w in wheels) for k in ("normal", "lateral", "vertical")]
        return ContactState(t, self.speed(t), y, pair[0], (best[0][1], best[1][1]), (best[0][2], best[1][2]),
                            pair[1], pair[2], (best[0][0], best[1][0]), (best[0][3], best[1][3]), tuple(F),
                            tuple(M), self.out_of_table)

    def _evaluate(self, t: float, disp, rot, vel, angvel, record: bool):
        """(F, M lists in the vehicle frame, detail rows of the active points, track sample)."""
        g, dg = self.track_sample(t)
        detail = np.zeros((wk.MAX_POINTS, wk.N_DETAIL)) if record else _NO_DETAIL
        r = wk.vehicle_forces(self._kernel_params, self._kernel_coef, self.speed(t), self._Iy, float(disp[0]),
                              float(disp[1]), float(disp[2]), float(rot[0]), float(rot[2]), float(vel[0]),
                              float(vel[1]), float(vel[2]), float(angvel[0]), float(angvel[1]), float(angvel[2]), g,
                              dg, detail)
        if r[6]:
            self.out_of_table = True
        return [r[0], r[1], r[2]], [r[3], r[4], r[5]], detail[:int(r[7])], g

    def forces(self, t: float, disp, rot, vel, angvel):
        """Total contact force (N) and moment (N m) on the wheelset, vehicle frame (see :meth:`evaluate`)."""
        return self.evaluate(t, disp, rot, vel, angvel, record=False)

    @property
    def _mask_array(self) -> np.ndarray:
        if getattr(self, "_mask_cache", (None,))[0] != self.free_mask:
            self._mask_cache = (self.free_mask, np.asarray(self.free_mask, dtype=float))
        return self._mask_cache[1]

    def _build_kernel(self) -> None:
        """Parameter vector and table coefficients of the compiled equations."""
        self._kernel_coef = np.zeros((0, 4, 0))
        table = isinstance(self.contact, TableContact)
        linear = isinstance(self.creep, LinearCreep)
        p = np.zeros(wk.N_PARAMS)
        p[wk.P_TABLE] = float(table)
        p[wk.P_KINEMATIC] = float(self.normal == "kinematic")
        p[wk.P_R0] = self.wheelset.r0
        p[wk.P_WHEEL_LOAD] = self.wheel_load
        p[wk.P_R_CENTRE] = self.r_centre
        p[wk.P_ROLL_LEVER] = float(table and self.contact.roll_lever == "axle")
        p[wk.P_GRAVITY] = self.gravity
        p[wk.P_SPEED] = np.nan
        p[wk.P_KA] = p[wk.P_KS] = p[wk.P_A_FRIC] = 1.0
        if linear:
            p[wk.P_LAW] = wk.LAW_SPEC_LINEAR
            c = self.creep
            p[wk.P_F11], p[wk.P_F22], p[wk.P_F23], p[wk.P_F33] = c.f11, c.f22, c.f23, c.f33
        else:
            law = ALIASES.get(self.creep.law.lower().replace("-", "_"), self.creep.law.lower().replace("-", "_"))
            if law not in wk.LAW_CODES:
                raise ValueError(f"{self.wheelset.name}: creep law {self.creep.law!r} is not one of "
                                 f"{', '.join(wk.LAW_CODES)}")
            p[wk.P_LAW] = wk.LAW_CODES[law]
            p[wk.P_MU], p[wk.P_G], p[wk.P_NU] = self.creep.mu, self.creep.G, self.creep.nu
            opts = dict(self.creep.options)
            for key, idx in (("kA", wk.P_KA), ("kS", wk.P_KS), ("A_fric", wk.P_A_FRIC), ("B_fric", wk.P_B_FRIC)):
                p[idx] = float(opts.pop(key, p[idx]))
            speed = opts.pop("speed", None)
            p[wk.P_SPEED] = np.nan if speed is None else float(speed)
            nx, ny = opts.pop("nx", DEFAULT_GRID[0]), opts.pop("ny", DEFAULT_GRID[1])
            bound, flex = opts.pop("bound", "parabolic"), opts.pop("flexibility", "three")
            if bound not in BOUNDS or flex not in FLEXIBILITIES or int(nx) < 2 or int(ny) < 2:
                raise ValueError(f"{self.wheelset.name}: FASTSIM options bound in {BOUNDS}, flexibility in "
                                 f"{FLEXIBILITIES}, nx, ny >= 2; got {bound!r}, {flex!r}, {nx}, {ny}")
            p[wk.P_FS_NX], p[wk.P_FS_NY] = int(nx), int(ny)
            p[wk.P_FS_ELLIPTIC], p[wk.P_FS_SINGLE] = float(bound == "elliptic"), float(flex == "single")
        if table:
            p[wk.P_ESTAR] = self._estar
            p[wk.P_DAMPING] = self.contact.damping
            p[wk.P_Y0], p[wk.P_INV_DY], p[wk.P_NROWS] = self._y0, self._inv_dy, self._n
            p[wk.P_SLOTS_LEFT], p[wk.P_SLOTS_RIGHT] = self._slots["left"], self._slots["right"]
            self._kernel_coef = self._coef
        else:
            p[wk.P_CONICITY], p[wk.P_L0] = self.contact.conicity, self.contact.l0
        self._kernel_params = p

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

    def history(self, t: np.ndarray, q: np.ndarray, v: np.ndarray, i0: int) -> dict:
        """Contact quantities along a trajectory in one compiled call: ``t`` (s) output times, ``q``,
        ``v`` rows of all coordinates and velocities, ``i0`` the index of the wheelset's x coordinate.
        Returns arrays per output time: per wheel (``_left``, ``_right``) normal, lateral and vertical
        force in the local track axes (N, summed over its points), Y/Q (see :class:`ContactState`),
        contact angle (rad), rail contact position (m) and creepages (-, -, 1/m) of the most loaded point
        (NaN angle and position, zero creepages without contact), and ``force_y`` (N, vehicle frame).
        The out-of-table flag of the running simulation is left as it was."""
        cols = list(range(i0, i0 + 6))
        cols += [self.spin_index + k for k in range(self.spin_dofs)]
        cols += [self.track_index + k for k in range(self.track_dofs)]
        Q, Qt = np.ascontiguousarray(q[:, cols]), np.ascontiguousarray(v[:, cols])
        T = t.size
        V = np.array([self.speed(tt) for tt in t], dtype=float)
        g, dg = np.zeros((T, len(COLUMNS))), np.zeros((T, len(COLUMNS)))
        if self.track is not None:
            for k in range(T):
                g[k], dg[k] = self.track_sample(float(t[k]))
        tot, det, npts, _ = wk.history(self._kernel_params, self._kernel_coef, V, self._Iy, self.spin_dofs,
                                       self.track_dofs, Q, Qt, g, dg)
        out = {"force_y": tot[:, 1]}
        for w, side, sign in zip(wheel_summary(det, npts), SIDES, WHEEL_SIGNS, strict=True):
            for key in ("normal", "lateral", "vertical"):
                out[f"{key}_{side}"] = w[key]
            out[f"y_over_q_{side}"] = y_over_q(w["lateral"], w["vertical"], sign)
            rows, any_point = w["best"], w["any"]
            out[f"angle_{side}"] = np.where(any_point, rows[:, wk.D_DELTA], np.nan)
            out[f"rail_y_{side}"] = np.where(any_point, rows[:, wk.D_RAIL_Y], np.nan)
            for key, c in (("xi_x", wk.D_XIX), ("xi_y", wk.D_XIY), ("spin", wk.D_SPIN)):
                out[f"{key}_{side}"] = np.where(any_point, rows[:, c], 0.0)
        return out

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
        """Generalised contact forces over (wheelset node, spin, track nodes), as one block of
        :class:`~railmbs.engine.wheelrail_group.WheelRailGroup` (diagnostics and tests; Exudyn calls
        the group)."""
        self.calls += 1
        g, dg = self.track_sample(t)
        out, oot = wk.generalised_forces(self._kernel_params, self._kernel_coef, self.speed(t), self._Iy,
                                         self._mask_array, self.spin_dofs, self.track_dofs,
                                         np.asarray(q, dtype=float), np.asarray(q_t, dtype=float), g, dg)
        if oot:
            self.out_of_table = True
        return out
