"""Contact geometry of a rigid wheelset on two rails.

Frames and signs (SI units):

* Track frame: x forward, y lateral to the left, z up; origin on the track centre line at the height
  of the top of the rails. Left wheel and rail at +y.
* Wheelset state: lateral displacement ``y`` (m, to the left), vertical displacement ``z`` (m, up,
  0 when the axle is at height r0), roll ``phi`` (rad, positive raises the left wheel) and yaw
  ``psi`` (rad, about z).
* Each side is computed in its own *outward* half-frame (lateral coordinate positive away from the
  track centre), in which the right side is the mirror image of the left one: a left-side routine
  serves both, with the signs of y, roll and yaw flipped for the right side.
* Contact angle ``delta`` (rad) is the slope angle of the contact tangent plane, positive when the
  rail surface rises towards the field side, i.e. when the normal force pushes the wheel towards
  the track centre (both wheels positive in the centred position; about 1.2 rad in flange contact).

Contact search: the wheel is a surface of revolution. For every profile coordinate ``u`` the
point of its circle whose surface normal is perpendicular to the rail direction is taken (the
"contact locus", exact for any yaw); the contact point is the minimum over ``u`` of the vertical
distance from this locus to the rail, which is a prismatic surface. The wheelset height and roll
are solved so that both wheels touch their rails (rigid contact). A second local minimum of the
distance, at least ``separation`` away on the wheel, is reported as a candidate second contact
point with its gap.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from ..profiles import Profile, get_profile

SIDES = ("left", "right")
_FAR = 1.0  # gap (m) assigned to wheel points with no rail underneath


class GeometryError(ValueError):
    """Bad wheel-rail geometry input; the message names the parameter and its unit."""


def _positive(name: str, value: float, unit: str) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise GeometryError(f"{name} must be a positive number of {unit}, got {value}")
    return value


@dataclass(frozen=True, eq=False)
class WheelRailGeometry:
    """Everything that fixes the contact geometry of a wheelset on straight track.

    Parameters:

    - wheel_left, wheel_right: wheel profiles (``kind="wheel"``).
    - rail_left, rail_right: rail profiles, not inclined, gauge side at negative y.
    - rail_inclination: slope of the rail cant towards the track centre (-), 1:40 = 0.025.
    - gauge: track gauge (m), measured ``gauge_depth`` below the top of rail.
    - gauge_depth: depth below the top of rail where the gauge is measured (m), 0.014 by EN 13848.
    - flange_back_spacing: distance between the backs of the two flanges (m).
    - r0: nominal rolling radius (m), the wheel radius where the wheel profile has z = 0.
    - flange_back_offset: distance from the back of the flange to the profile origin (m);
      by default minus the smallest y of the wheel profile (0.070 m for S1002).
    """

    wheel_left: Profile
    wheel_right: Profile
    rail_left: Profile
    rail_right: Profile
    rail_inclination: float = 0.025
    gauge: float = 1.435
    gauge_depth: float = 0.014
    flange_back_spacing: float = 1.360
    r0: float = 0.46
    flange_back_offset: float | None = None

    def __post_init__(self) -> None:
        for nm, kind in (("wheel_left", "wheel"), ("wheel_right", "wheel"), ("rail_left", "rail"),
                         ("rail_right", "rail")):
            p = getattr(self, nm)
            if not isinstance(p, Profile) or p.kind != kind:
                raise GeometryError(f"{nm} must be a {kind} Profile")
        _positive("gauge", self.gauge, "m")
        _positive("gauge_depth", self.gauge_depth, "m")
        _positive("flange_back_spacing", self.flange_back_spacing, "m")
        _positive("r0", self.r0, "m")
        if not (0.5 < self.gauge < 2.0):
            raise GeometryError(f"gauge must be given in m (0.5-2.0), got {self.gauge}")
        if not (0.05 < self.r0 < 1.0):
            raise GeometryError(f"r0 must be given in m (0.05-1.0), got {self.r0}")
        if not (0.5 < self.flange_back_spacing < self.gauge):
            raise GeometryError(
                f"flange_back_spacing must be in m and below the gauge {self.gauge} m, "
                f"got {self.flange_back_spacing}"
            )
        if not (-0.2 < self.rail_inclination < 0.2):
            raise GeometryError(
                f"rail_inclination is a slope (1:40 = 0.025, -), got {self.rail_inclination}"
            )

    @property
    def wheel_circle_offset(self) -> float:
        """Distance (m) from the back of the flange to the nominal rolling circle."""
        if self.flange_back_offset is not None:
            return float(self.flange_back_offset)
        return -self.wheel_left.y_min

    @property
    def nominal_circle_y(self) -> float:
        """Half distance between the nominal rolling circles (m), 0.75 m for 1360 mm + 2x70 mm."""
        return 0.5 * self.flange_back_spacing + self.wheel_circle_offset

    def describe(self) -> dict:
        """Plain-data description for result files (SI units)."""
        return {
            "wheel_left": self.wheel_left.name, "wheel_right": self.wheel_right.name,
            "rail_left": self.rail_left.name, "rail_right": self.rail_right.name,
            "rail_inclination": self.rail_inclination, "gauge_m": self.gauge,
            "gauge_depth_m": self.gauge_depth, "flange_back_spacing_m": self.flange_back_spacing,
            "r0_m": self.r0, "nominal_circle_y_m": self.nominal_circle_y,
        }


def wheel_rail_geometry(
    wheel="s1002", rail="uic60", *, wheel_right=None, rail_right=None, rail_inclination: float = 0.025,
    gauge: float = 1.435, gauge_depth: float = 0.014, flange_back_spacing: float = 1.360,
    r0: float = 0.46, flange_back_offset: float | None = None,
) -> WheelRailGeometry:
    """Build a :class:`WheelRailGeometry` from profile names, CSV paths (mm) or profiles.
    The right wheel and rail default to the left ones (a symmetric wheelset and track)."""
    wl = get_profile(wheel, "wheel")
    rl = get_profile(rail, "rail")
    wr = get_profile(wheel_right, "wheel") if wheel_right is not None else wl
    rr = get_profile(rail_right, "rail") if rail_right is not None else rl
    return WheelRailGeometry(wl, wr, rl, rr, rail_inclination, gauge, gauge_depth,
                             flange_back_spacing, r0, flange_back_offset)


# ------------------------------------------------------------------------------------------------
# One side: placed rail and wheel locus in the outward half-frame
# ------------------------------------------------------------------------------------------------
@dataclass(eq=False)
class _PlacedRail:
    """A rail profile rotated by its inclination and placed at the gauge, as z = Z(Y_out)."""

    profile: Profile
    theta: float
    dy: float  # shift of the rotated profile in Y_out
    z_top: float  # height of the highest point of the rotated profile before the shift
    y_top_local: float
    Y_top: float
    Y_min: float
    Y_max: float
    spline: CubicSpline

    def to_local(self, Y, Z):
        """Track outward (Y, Z) -> local rail profile coordinates (y, z) (m)."""
        c, s = np.cos(self.theta), np.sin(self.theta)
        Yr = np.asarray(Y) - self.dy
        Zr = np.asarray(Z) + self.z_top
        return c * Yr + s * Zr, -s * Yr + c * Zr

    def local_y_at(self, Y):
        """Local lateral coordinate of the rail surface point at outward position Y (m)."""
        c, s = np.cos(self.theta), np.sin(self.theta)
        target = np.asarray(Y, dtype=float) - self.dy
        y = target / c
        for _ in range(8):
            z = self.profile.height(y)
            dz = self.profile.slope(y)
            f = c * y - s * z - target
            y = y - f / (c - s * dz)
        return np.clip(y, self.profile.y_min, self.profile.y_max)


def place_rail(rail: Profile, inclination: float, gauge: float, gauge_depth: float) -> _PlacedRail:
    """Rotate the rail by atan(inclination) (head leaning inwards), put its highest point at Z = 0 and
    its innermost point within ``gauge_depth`` below the top at Y_out = gauge/2."""
    theta = float(np.arctan(inclination))
    c, s = np.cos(theta), np.sin(theta)
    y = np.linspace(rail.y_min, rail.y_max, int(np.ceil((rail.y_max - rail.y_min) / 1e-5)) + 1)
    z = rail.height(y)
    Yr = c * y - s * z
    Zr = s * y + c * z
    # highest point: dZr/dy = s + c z' = 0
    i_top = int(np.argmax(Zr))

    def dzr(yy):
        return s + c * float(rail.slope(yy))

    lo, hi = y[max(i_top - 2, 0)], y[min(i_top + 2, y.size - 1)]
    y_top = brentq(dzr, lo, hi, xtol=1e-12) if dzr(lo) * dzr(hi) < 0 else y[i_top]
    z_top = s * y_top + c * float(rail.height(y_top))
    # keep the contiguous part around the top where Y_r increases with y (a graph Z(Y))
    inc = np.diff(Yr) > 0
    lo_i = i_top
    while lo_i > 0 and inc[lo_i - 1]:
        lo_i -= 1
    hi_i = i_top
    while hi_i < y.size - 1 and inc[hi_i]:
        hi_i += 1
    # gauge point: innermost point not deeper than gauge_depth below the top, on the gauge side
    band = np.arange(lo_i, i_top + 1)
    band = band[Zr[band] >= z_top - gauge_depth]
    if band.size == 0 or band[0] == lo_i and Zr[lo_i] > z_top - gauge_depth:
        raise GeometryError(
            f"rail {rail.name!r}: the profile ends less than gauge_depth = {gauge_depth} m below its top"
        )
    j = band[0]

    def depth(yy):
        return s * yy + c * float(rail.height(yy)) - (z_top - gauge_depth)

    y_g = brentq(depth, y[j - 1], y[j], xtol=1e-12)
    Y_g = min(c * y_g - s * float(rail.height(y_g)), float(Yr[band].min()))
    dy = 0.5 * gauge - Y_g
    keep = slice(lo_i, hi_i + 1)
    Y = Yr[keep] + dy
    Z = Zr[keep] - z_top
    spline = CubicSpline(Y, Z)
    Y_top = c * y_top - s * float(rail.height(y_top)) + dy
    return _PlacedRail(rail, theta, dy, z_top, float(y_top), float(Y_top), float(Y[0]), float(Y[-1]),
                       spline)


@dataclass(eq=False)
class _WheelSide:
    profile: Profile
    circle_y: float  # outward position of the nominal rolling circle, wheelset centred (m)
    r0: float
    u: np.ndarray  # search grid over the profile (m)
    r: np.ndarray
    rp: np.ndarray  # dr/da along the axle, outward

    @classmethod
    def build(cls, profile: Profile, circle_y: float, r0: float, du: float) -> _WheelSide:
        # the search runs from the flange tip (largest radius) to the field side
        y = np.linspace(profile.y_min, profile.y_max, int((profile.y_max - profile.y_min) / 2e-5) + 1)
        u_lo = float(y[np.argmin(profile.height(y))])
        n = int(np.ceil((profile.y_max - u_lo) / du)) + 1
        u = np.linspace(u_lo, profile.y_max, n)
        return cls(profile, circle_y, r0, u, r0 - profile.height(u), -profile.slope(u))


def _locus(ws: _WheelSide, u, r, rp, Yc, Zc, phi, psi):
    """Contact-locus points (X, Y, Z) of wheel circles at profile coordinates u (outward frame)."""
    cf, sf = np.cos(phi), np.sin(phi)
    a = ws.circle_y + u
    if not np.any(psi):  # zero yaw: the locus is the lowest point of each circle
        return np.zeros(np.broadcast(u, Yc).shape), Yc + a * cf + r * sf, Zc + a * sf - r * cf
    cp, sp = np.cos(psi), np.sin(psi)
    A = sp * sf
    B = cp
    R = np.sqrt(A * A + B * B)
    th = np.arcsin(np.clip(rp * sp * cf / R, -1.0, 1.0)) - np.arctan2(A, B)
    ct, st = np.cos(th), np.sin(th)
    X = -a * sp * cf - r * (ct * sp * sf + st * cp)
    Y = Yc + a * cp * cf + r * (ct * cp * sf - st * sp)
    Z = Zc + a * sf - r * ct * cf
    return X, Y, Z


def _gap(ws: _WheelSide, rail: _PlacedRail, u, r, rp, Yc, Zc, phi, psi):
    X, Y, Z = _locus(ws, u, r, rp, Yc, Zc, phi, psi)
    inside = (Y >= rail.Y_min) & (Y <= rail.Y_max)
    g = np.where(inside, Z - rail.spline(np.clip(Y, rail.Y_min, rail.Y_max)), _FAR)
    return g, X, Y, Z


def _parabolic_min(g: np.ndarray):
    """Index of the row minimum and the sub-grid offset t (in grid steps) and value of a parabola fit."""
    n = g.shape[-1]
    i = np.argmin(g, axis=-1)
    i = np.clip(i, 1, n - 2)
    rows = np.arange(g.shape[0])
    gm, g0, gp = g[rows, i - 1], g[rows, i], g[rows, i + 1]
    den = gm - 2 * g0 + gp
    ok = den > 1e-300
    t = np.where(ok, 0.5 * (gm - gp) / np.where(ok, den, 1.0), 0.0)
    t = np.clip(t, -1.0, 1.0)
    gmin = np.where(ok, g0 - 0.25 * (gm - gp) * t, g0)
    return i, t, np.minimum(gmin, g.min(axis=-1))


@dataclass(eq=False)
class ContactSolver:
    """Precomputed search data for a :class:`WheelRailGeometry` (build once, solve many states).

    Parameters:

    - geometry: the wheel-rail geometry.
    - du: search grid step over the wheel profile (m); the contact point is refined below it.
    - separation: minimum distance on the wheel between two distinct contact points (m).
    """

    geometry: WheelRailGeometry
    du: float = 5e-5
    separation: float = 1.5e-3
    rails: dict = field(init=False)
    wheels: dict = field(init=False)

    def __post_init__(self) -> None:
        g = self.geometry
        self.rails = {
            "left": place_rail(g.rail_left, g.rail_inclination, g.gauge, g.gauge_depth),
            "right": place_rail(g.rail_right, g.rail_inclination, g.gauge, g.gauge_depth),
        }
        self.wheels = {
            "left": _WheelSide.build(g.wheel_left, g.nominal_circle_y, g.r0, self.du),
            "right": _WheelSide.build(g.wheel_right, g.nominal_circle_y, g.r0, self.du),
        }

    # --- one side ----------------------------------------------------------------------------------
    def _side_min(self, side: str, y, z, phi, psi):
        sgn = 1.0 if side == "left" else -1.0
        ws, rail = self.wheels[side], self.rails[side]
        Yc = (sgn * y)[:, None]
        Zc = (self.geometry.r0 + z)[:, None]
        ph = (sgn * phi)[:, None]
        ps = (sgn * psi)[:, None]
        g, *_ = _gap(ws, rail, ws.u[None, :], ws.r[None, :], ws.rp[None, :], Yc, Zc, ph, ps)
        i, t, gmin = _parabolic_min(g)
        return gmin, g, i, t

    def min_gap(self, y, z, phi, psi=0.0):
        """Smallest vertical wheel-rail distance (m) on (left, right) for wheelset states (arrays)."""
        y, z, phi, psi = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, float)) for v in (y, z, phi, psi)))
        return (self._side_min("left", y, z, phi, psi)[0], self._side_min("right", y, z, phi, psi)[0])

    def solve_height_roll(self, y, psi=0.0, tol: float = 1e-11, max_iter: int = 60):
        """Wheelset vertical displacement z (m) and roll phi (rad) that put both wheels on their rails.

        Returns ``(z, phi, converged)`` arrays for the lateral displacements ``y`` (m) and yaw ``psi`` (rad).
        """
        y = np.atleast_1d(np.asarray(y, float))
        psi = np.broadcast_to(np.asarray(psi, float), y.shape).astype(float)
        z = np.zeros_like(y)
        phi = np.zeros_like(y)
        h = 1e-7
        done = np.zeros(y.shape, bool)
        for _ in range(max_iter):
            act = ~done
            if not act.any():
                break
            ya, za, pa, sa = y[act], z[act], phi[act], psi[act]
            gl, gr = self.min_gap(ya, za, pa, sa)
            res = np.maximum(np.abs(gl), np.abs(gr))
            conv = res < tol
            idx = np.flatnonzero(act)
            done[idx[conv]] = True
            if conv.all():
                break
            gl2, gr2 = self.min_gap(ya, za, pa + h, sa)
            dl = (gl2 - gl) / h
            dr = (gr2 - gr) / h
            den = dl - dr
            den = np.where(np.abs(den) < 1e-6, 1e-6, den)
            dphi = (gr - gl) / den
            dphi = np.clip(dphi, -0.01, 0.01)
            dz = -gl - dl * dphi
            z[idx[~conv]] = za[~conv] + dz[~conv]
            phi[idx[~conv]] = pa[~conv] + dphi[~conv]
        gl, gr = self.min_gap(y, z, phi, psi)
        converged = np.maximum(np.abs(gl), np.abs(gr)) < 10 * tol
        return z, phi, converged

    # --- full contact description ----------------------------------------------------------------
    def contact(self, y, psi=0.0) -> dict:
        """Contact points of both wheels for lateral displacements ``y`` (m) and yaw ``psi`` (rad).

        Returns a dict of arrays: ``z`` (m), ``phi`` (rad), ``converged`` and per side (prefix
        ``left_``/``right_``) the quantities listed in :data:`POINT_FIELDS`, for the primary contact
        point and (suffix ``2``) the candidate second point with its gap ``gap2`` (m).
        """
        y = np.atleast_1d(np.asarray(y, float))
        psi = np.broadcast_to(np.asarray(psi, float), y.shape).astype(float)
        z, phi, conv = self.solve_height_roll(y, psi)
        out = {"y": y, "psi": psi, "z": z, "phi": phi, "converged": conv}
        for side in SIDES:
            out.update(self._describe_side(side, y, z, phi, psi))
        return out

    def _describe_side(self, side: str, y, z, phi, psi) -> dict:
        sgn = 1.0 if side == "left" else -1.0
        ws, rail = self.wheels[side], self.rails[side]
        gmin, g, i, t = self._side_min(side, y, z, phi, psi)
        n = y.size
        u1 = ws.u[i] + t * self.du
        # second candidate: lowest local minimum at least `separation` away from the primary one
        interior = np.zeros_like(g, bool)
        interior[:, 1:-1] = (g[:, 1:-1] <= g[:, :-2]) & (g[:, 1:-1] <= g[:, 2:]) & (g[:, 1:-1] < _FAR)
        far = np.abs(ws.u[None, :] - u1[:, None]) >= self.separation
        g2 = np.where(interior & far, g, np.inf)
        j = np.argmin(g2, axis=1)
        has2 = np.isfinite(g2[np.arange(n), j])
        u2 = ws.u[j].astype(float)
        res = {}
        for tag, uu, valid in (("", u1, np.ones(n, bool)), ("2", u2, has2)):
            # local refinement on a fine grid around the candidate
            off = np.linspace(-2 * self.du, 2 * self.du, 41)
            uf = np.clip(uu[:, None] + off[None, :], ws.u[0], ws.u[-1])
            rf = ws.r0 - ws.profile.height(uf)
            rpf = -ws.profile.slope(uf)
            Yc = (sgn * y)[:, None]
            Zc = (self.geometry.r0 + z)[:, None]
            gf, *_ = _gap(ws, rail, uf, rf, rpf, Yc, Zc, (sgn * phi)[:, None], (sgn * psi)[:, None])
            k, tt, gk = _parabolic_min(gf)
            du_f = off[1] - off[0]
            uc = np.clip(uf[np.arange(n), k] + tt * du_f, ws.u[0], ws.u[-1])
            res.update(self._point(side, uc, y, z, phi, psi, tag))
            res[f"{side}_gap{tag}"] = np.where(valid, gk, np.nan)
            if tag == "2":
                for key in list(res):
                    if key.startswith(f"{side}_") and key.endswith("2") and key != f"{side}_gap2":
                        res[key] = np.where(valid, res[key], np.nan)
        return res

    def patch_centre(self, side: str, y: float, approach: float, psi: float = 0.0, eps: float = 0.55) -> dict:
        """Centre of the elastic contact patch by the virtual interpenetration of Kik & Piotrowski.

        The wheel is lowered onto the rail by ``eps * approach`` (m) from rigid contact; the patch
        is the interpenetrated zone around the rigid contact point, and its centre the
        penetration-weighted mean position (eps = 0.55 is Kik & Piotrowski's reduction factor).
        Returns the same fields as :meth:`contact` for one side (without suffix), at that centre.
        """
        if approach <= 0:
            raise GeometryError(f"approach must be positive (m), got {approach}")
        sgn = 1.0 if side == "left" else -1.0
        ws, rail = self.wheels[side], self.rails[side]
        ya = np.array([float(y)])
        z, phi, _ = self.solve_height_roll(ya, psi)
        g, _, Y, _ = _gap(ws, rail, ws.u, ws.r, ws.rp, sgn * ya[0], self.geometry.r0 + z[0], sgn * phi[0],
                          sgn * float(psi))
        depth = eps * approach - g
        i0 = int(np.argmin(g))
        lo = i0
        while lo > 0 and depth[lo - 1] > 0:
            lo -= 1
        hi = i0
        while hi < g.size - 1 and depth[hi + 1] > 0:
            hi += 1
        w = np.clip(depth[lo:hi + 1], 0.0, None)
        uc = float(np.sum(w * ws.u[lo:hi + 1]) / np.sum(w)) if w.sum() > 0 else float(ws.u[i0])
        # the centre on the rail: weighted lateral position of the patch, mapped to the rail surface
        Yc = float(np.sum(w * Y[lo:hi + 1]) / np.sum(w)) if w.sum() > 0 else float(Y[i0])
        pt = self._point(side, np.array([uc]), ya, z, phi, np.array([float(psi)]), "")
        y_loc = rail.local_y_at(np.array([Yc]))
        pt[f"{side}_rail_y"] = y_loc
        pt[f"{side}_rail_y_top"] = np.array([Yc - rail.Y_top])
        pt[f"{side}_y_track"] = np.array([sgn * Yc])
        pt[f"{side}_delta"] = np.arctan(rail.profile.slope(y_loc)) + rail.theta
        pt[f"{side}_patch_width"] = np.array([float(Y[hi] - Y[lo])])
        return {k.replace(f"{side}_", ""): float(v[0]) for k, v in pt.items()}

    def _point(self, side: str, u, y, z, phi, psi, tag: str) -> dict:
        sgn = 1.0 if side == "left" else -1.0
        ws, rail = self.wheels[side], self.rails[side]
        r = ws.r0 - ws.profile.height(u)
        rp = -ws.profile.slope(u)
        X, Y, Z = _locus(ws, u, r, rp, sgn * y, self.geometry.r0 + z, sgn * phi, sgn * psi)
        y_loc = rail.local_y_at(Y)
        delta = np.arctan(rail.profile.slope(y_loc)) + rail.theta
        kw = ws.profile.curvature(u)  # wheel: z'' > 0 is convex towards the rail
        kr = -rail.profile.curvature(y_loc)  # rail: z'' < 0 is convex towards the wheel
        beta = np.arctan(ws.profile.slope(u))  # profile slope relative to the axle
        A = 0.5 * np.cos(beta) / r  # rolling direction (rail straight)
        B = 0.5 * (kw + kr)
        p = f"{side}_"
        return {
            p + "wheel_y" + tag: u,  # profile coordinate on the wheel (m)
            p + "rail_y" + tag: y_loc,  # local rail profile coordinate, gauge side negative (m)
            p + "rail_y_top" + tag: Y - rail.Y_top,  # outward offset from the rail's highest point (m)
            p + "r" + tag: r,
            p + "delta" + tag: delta,
            p + "a_w" + tag: ws.circle_y + u,  # axial contact position from the wheelset centre (m)
            p + "y_track" + tag: sgn * Y,  # lateral contact position in the track frame (m)
            p + "z_track" + tag: Z,  # height of the contact point above top of rail level (m)
            p + "x_track" + tag: X,  # longitudinal lead of the contact point (m)
            p + "A" + tag: A,  # relative curvature in rolling direction, half sum (1/m)
            p + "B" + tag: B,  # relative curvature across, half sum (1/m)
        }


POINT_FIELDS = ("wheel_y", "rail_y", "rail_y_top", "r", "delta", "a_w", "y_track", "z_track", "x_track",
                "A", "B", "gap")
