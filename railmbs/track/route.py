"""Route geometry: straight track, transition curves and circular curves with cant.

A :class:`Route` is a sequence of sections with lengths (m). Along the distance s (m) it gives the
signed curvature kappa(s) (1/m, positive for a curve to the left, i.e. towards +y), the signed cant
angle phi(s) (rad, the roll of the track about its centre line, positive lifting the left rail, so a
left curve has phi <= 0), their derivatives with respect to s, and the heading
theta(s) = integral of kappa. Superelevation h (m) and cant angle are related by h = b sin(phi)
with the cant base b (default 1.5 m, the distance between the rail-head centres of standard gauge).

Transitions take curvature and cant from their neighbours (a transition at the start or the end of
the route connects to straight track) and ramp both with the same shape: ``"clothoid"`` (linear in
s, the usual clothoid with a linear cant ramp) or ``"bloss"`` (3u^2 - 2u^3, whose curvature and cant
rates vanish at both ends). Beyond the ends of the route the values of the first and last section
continue.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .flexible import FlexibleTrack
from .irregularity import TrackIrregularity

GRAVITY = 9.81  # m/s^2
CANT_BASE = 1.5  # m
H_MAX = 0.150  # m, the superelevation cap of the studies
TRANSITION_SHAPES = ("clothoid", "bloss")


class RouteError(ValueError):
    """A route that cannot be built (names the section, the parameter and its unit)."""


def _positive(label: str, name: str, value: float, unit: str) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise RouteError(f"{label}: {name} must be a positive number ({unit}), got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Straight:
    """Straight track of ``length`` (m)."""

    length: float


@dataclass(frozen=True)
class CircularCurve:
    """Circular curve of ``length`` (m) and ``radius`` (m) turning ``direction`` ("left"/"right"),
    with ``superelevation`` h (m, the outer rail raised) or, alternatively, ``cant`` (rad, magnitude
    of the cant angle). Give at most one of the two; none means no cant."""

    length: float
    radius: float
    superelevation: float | None = None
    direction: str = "left"
    cant: float | None = None


@dataclass(frozen=True)
class Transition:
    """Transition of ``length`` (m) between its neighbours, with ``shape`` "clothoid" or "bloss"."""

    length: float
    shape: str = "clothoid"


def _shape(shape: str, u):
    """Ramp function f(u), its derivative f'(u) and its integral F(u) on 0 <= u <= 1."""
    if shape == "clothoid":
        return u, np.ones_like(u), 0.5 * u * u
    return 3 * u**2 - 2 * u**3, 6 * u - 6 * u**2, u**3 - 0.5 * u**4


@dataclass(frozen=True)
class Route:
    """A sequence of sections; see the module docstring for signs and units.

    Parameters:

    - sections: :class:`Straight`, :class:`Transition` and :class:`CircularCurve` in running order.
    - cant_base: b in h = b sin(phi) (m).
    - allow_jumps: accept a step in curvature or cant between two sections that are not transitions
      (a curve entered without a transition); by default this is an error.
    - flexible: :class:`~railmbs.track.flexible.FlexibleTrack` masses under every wheelset, or None
      for rigid track (default).
    - irregularity: :class:`~railmbs.track.irregularity.TrackIrregularity` added to the design track
      under every wheelset (alignment, level, cross-level), or None (default). Steady states and
      linearisations use the design track.
    """

    sections: tuple
    cant_base: float = CANT_BASE
    allow_jumps: bool = False
    flexible: FlexibleTrack | None = None
    irregularity: TrackIrregularity | None = None

    def __post_init__(self) -> None:
        secs = tuple(self.sections)
        object.__setattr__(self, "sections", secs)
        if not secs:
            raise RouteError("a route needs at least one section")
        _positive("route", "cant_base", self.cant_base, "m")
        if self.flexible is not None and not isinstance(self.flexible, FlexibleTrack):
            raise RouteError("route: flexible must be a FlexibleTrack or None")
        if self.irregularity is not None and not isinstance(self.irregularity, TrackIrregularity):
            raise RouteError("route: irregularity must be a TrackIrregularity or None")
        start, kap, cant = [], [], []
        s = 0.0
        for k, sec in enumerate(secs):
            label = f"section {k} ({type(sec).__name__})"
            if not isinstance(sec, Straight | Transition | CircularCurve):
                raise RouteError(f"{label}: sections must be Straight, Transition or CircularCurve")
            _positive(label, "length", sec.length, "m")
            start.append(s)
            s += float(sec.length)
            if isinstance(sec, Transition):
                if sec.shape not in TRANSITION_SHAPES:
                    raise RouteError(f"{label}: shape must be one of {TRANSITION_SHAPES}, got {sec.shape!r}")
                kap.append(None)
                cant.append(None)
            elif isinstance(sec, Straight):
                kap.append(0.0)
                cant.append(0.0)
            else:
                _positive(label, "radius", sec.radius, "m")
                if sec.direction not in ("left", "right"):
                    raise RouteError(f"{label}: direction must be 'left' or 'right', got {sec.direction!r}")
                if sec.superelevation is not None and sec.cant is not None:
                    raise RouteError(f"{label}: give superelevation (m) or cant (rad), not both")
                sign = 1.0 if sec.direction == "left" else -1.0
                if sec.cant is not None:
                    mag = float(sec.cant)
                    if not (0.0 <= mag < 0.5 * math.pi):
                        raise RouteError(f"{label}: cant must be in [0, pi/2) (rad), got {sec.cant!r}")
                else:
                    h = 0.0 if sec.superelevation is None else float(sec.superelevation)
                    if not (0.0 <= h < self.cant_base):
                        raise RouteError(f"{label}: superelevation must be in [0, cant_base = {self.cant_base} m) "
                                         f"(m), got {sec.superelevation!r}")
                    mag = math.asin(h / self.cant_base)
                kap.append(sign / float(sec.radius))
                cant.append(-sign * mag)
        n = len(secs)
        k_end = [None] * n
        c_end = [None] * n
        k_start, c_start = list(kap), list(cant)
        for k in range(n):
            if kap[k] is None:  # transition: from the previous section's end to the next one's start
                k_start[k] = k_end[k - 1] if k > 0 else 0.0
                c_start[k] = c_end[k - 1] if k > 0 else 0.0
                nxt = next((j for j in range(k + 1, n) if kap[j] is not None), None)
                if nxt is not None and nxt != k + 1:
                    raise RouteError(f"section {k}: two transitions in a row; put a section between them")
                k_end[k] = kap[k + 1] if nxt is not None else 0.0
                c_end[k] = cant[k + 1] if nxt is not None else 0.0
            else:
                k_end[k], c_end[k] = kap[k], cant[k]
            if k > 0 and not self.allow_jumps:
                jump_k = abs(k_start[k] - k_end[k - 1])
                jump_c = abs(c_start[k] - c_end[k - 1])
                if jump_k > 1e-12 or jump_c > 1e-12:
                    kind = type(secs[k]).__name__
                    raise RouteError(f"section {k} ({kind}) starts with a step of {jump_k:.3g} 1/m in "
                                     f"curvature and {jump_c:.3g} rad in cant; insert a Transition or pass "
                                     "allow_jumps=True")
        object.__setattr__(self, "_start", np.array(start + [s]))
        object.__setattr__(self, "_k0", np.array(k_start, float))
        object.__setattr__(self, "_k1", np.array(k_end, float))
        object.__setattr__(self, "_c0", np.array(c_start, float))
        object.__setattr__(self, "_c1", np.array(c_end, float))
        theta = [0.0]
        for k, sec in enumerate(secs):
            L = float(sec.length)
            theta.append(theta[-1] + L * 0.5 * (k_start[k] + k_end[k]))  # both shapes: mean of the ends
        object.__setattr__(self, "_theta0", np.array(theta))

    # --- construction helpers -------------------------------------------------------------------
    @classmethod
    def straight(cls, length: float = 1e5, flexible: FlexibleTrack | None = None) -> Route:
        """Straight track of ``length`` (m)."""
        return cls((Straight(length),), flexible=flexible)

    @classmethod
    def constant_curve(cls, radius: float, superelevation: float = 0.0, direction: str = "left",
                       length: float = 1e5, flexible: FlexibleTrack | None = None) -> Route:
        """A circular curve everywhere (radius m, superelevation m): the track of a stationary curving state."""
        return cls((CircularCurve(length, radius, superelevation, direction),), flexible=flexible)

    @classmethod
    def curve_entry(cls, radius: float, superelevation: float = 0.0, straight: float = 500.0,
                    transition: float = 100.0, curve: float = 500.0, direction: str = "left",
                    shape: str = "clothoid") -> Route:
        """Straight, transition, circular curve (lengths in m): the route of the five-objects study."""
        return cls((Straight(straight), Transition(transition, shape),
                    CircularCurve(curve, radius, superelevation, direction)))

    def with_irregularity(self, irregularity: TrackIrregularity | None) -> Route:
        """The same route with ``irregularity`` (None: the design track)."""
        from dataclasses import replace

        return replace(self, irregularity=irregularity)

    # --- evaluation -----------------------------------------------------------------------------
    @property
    def length(self) -> float:
        """Total length (m)."""
        return float(self._start[-1])

    @property
    def is_straight(self) -> bool:
        return bool(np.all(self._k0 == 0) and np.all(self._k1 == 0) and np.all(self._c0 == 0) and np.all(self._c1 == 0))

    def _locate(self, s):
        s = np.asarray(s, float)
        k = np.clip(np.searchsorted(self._start, s, side="right") - 1, 0, len(self.sections) - 1)
        L = np.array([float(sec.length) for sec in self.sections])[k]
        u = np.clip((s - self._start[k]) / L, 0.0, 1.0)
        return s, k, u, L

    def _ramp(self, s, a0, a1):
        s, k, u, L = self._locate(s)
        f = np.empty_like(u)
        df = np.empty_like(u)
        F = np.empty_like(u)
        for j, sec in enumerate(self.sections):
            m = k == j
            if not m.any():
                continue
            shape = sec.shape if isinstance(sec, Transition) else "clothoid"
            f[m], df[m], F[m] = _shape(shape, u[m])
        inside = (s >= self._start[0]) & (s <= self._start[-1])
        d = a1[k] - a0[k]
        return a0[k] + d * f, np.where(inside, d * df / L, 0.0), k, u, L, d * F

    def curvature(self, s):
        """Signed curvature kappa(s) (1/m)."""
        return self._ramp(s, self._k0, self._k1)[0]

    def curvature_rate(self, s):
        """d kappa / d s (1/m^2)."""
        return self._ramp(s, self._k0, self._k1)[1]

    def cant(self, s):
        """Signed cant angle phi(s) (rad; positive lifts the left rail)."""
        return self._ramp(s, self._c0, self._c1)[0]

    def cant_rate(self, s):
        """d phi / d s (rad/m)."""
        return self._ramp(s, self._c0, self._c1)[1]

    def superelevation(self, s):
        """Superelevation ``|h|(s) = b |sin phi|`` (m)."""
        return self.cant_base * np.abs(np.sin(self.cant(s)))

    def heading(self, s):
        """Heading theta(s) = integral of kappa from 0 (rad)."""
        s_arr = np.asarray(s, float)
        _, _, k, u, L, dF = self._ramp(s_arr, self._k0, self._k1)
        ss = np.clip(s_arr, self._start[0], self._start[-1])
        u_lin = (ss - self._start[k]) / L
        theta = self._theta0[k] + L * (self._k0[k] * u_lin + dF)
        # beyond the ends the end curvature continues
        theta = theta + np.where(s_arr > self._start[-1], (s_arr - self._start[-1]) * self._k1[-1], 0.0)
        return theta + np.where(s_arr < 0, s_arr * self._k0[0], 0.0)

    def local_geometry(self, s_ref, offset: float, nodes: int = 12) -> dict:
        """Track under a point ``offset`` (m) ahead of the frame that follows the track centre line at
        ``s_ref`` (m, array) with its heading and cant: lateral position ``y`` and vertical position
        ``z`` of the centre line in that frame (m), relative heading ``psi`` and relative cant ``phi``
        (rad), and the local curvature ``kappa`` (1/m). Planar geometry by Gauss-Legendre quadrature of
        the heading; the track is level apart from its cant (no gradient)."""
        s_ref = np.asarray(s_ref, float)
        th0 = self.heading(s_ref)
        xg, wg = np.polynomial.legendre.leggauss(nodes)
        u = 0.5 * offset * (xg + 1.0)
        dth = self.heading(s_ref[..., None] + u) - th0[..., None]
        y = 0.5 * offset * np.sum(wg * np.sin(dth), axis=-1)
        phi_ref = self.cant(s_ref)
        return {"y": y * np.cos(phi_ref), "z": -y * np.sin(phi_ref),
                "psi": self.heading(s_ref + offset) - th0,
                "phi": self.cant(s_ref + offset) - phi_ref,
                "kappa": self.curvature(s_ref + offset)}


# --- superelevation rules and cant deficiency ----------------------------------------------------
def balance_superelevation(radius: float, speed: float, cant_base: float = CANT_BASE, h_max: float = H_MAX,
                           gravity: float = GRAVITY) -> float:
    """Superelevation h (m) for zero cant deficiency at ``speed`` (m/s) in a curve of ``radius`` (m):
    tan(phi) = V^2 / (g R), h = b sin(phi), capped at ``h_max`` (m)."""
    _positive("balance_superelevation", "radius", radius, "m")
    _positive("balance_superelevation", "speed", speed, "m/s")
    phi = math.atan(speed**2 / (gravity * radius))
    return min(cant_base * math.sin(phi), h_max)


def balance_speed(radius: float, superelevation: float, cant_base: float = CANT_BASE,
                  gravity: float = GRAVITY) -> float:
    """Speed (m/s) at which the track-plane lateral acceleration vanishes for superelevation h (m)."""
    _positive("balance_speed", "radius", radius, "m")
    phi = math.asin(superelevation / cant_base)
    return math.sqrt(gravity * radius * math.tan(phi))


def uncompensated_acceleration(radius: float, speed: float, superelevation: float, cant_base: float = CANT_BASE,
                               gravity: float = GRAVITY) -> float:
    """Lateral acceleration in the track plane (m/s^2), positive towards the outside of the curve:
    V^2/R cos(phi) - g sin(phi) (the usual V^2/R - g h/b for small cant)."""
    _positive("uncompensated_acceleration", "radius", radius, "m")
    phi = math.asin(superelevation / cant_base)
    return speed**2 / radius * math.cos(phi) - gravity * math.sin(phi)


def cant_deficiency(radius: float, speed: float, superelevation: float, cant_base: float = CANT_BASE,
                    gravity: float = GRAVITY) -> float:
    """Cant deficiency (m): the superelevation missing for balance at ``speed``, b V^2/(g R) - h."""
    _positive("cant_deficiency", "radius", radius, "m")
    return cant_base * speed**2 / (gravity * radius) - superelevation


def parse_track(text: str) -> Route:
    """Route from a command-line description: ``straight``, ``curve:R=1800,h=0.045[,dir=right]``
    (a constant curve: R in m, h in m) or ``entry:R=1800,h=0.045,ST=500,TC=100,CC=500``, each
    optionally followed by ``+IRREGULARITY`` (:func:`railmbs.track.irregularity.parse_irregularity`,
    e.g. ``straight+fra:class=5,seed=1`` or ``straight+sin:lateral=0.001,wavelength=20``)."""
    base, plus, irr_text = text.partition("+")
    if plus:
        from .irregularity import IrregularityError, parse_irregularity

        try:
            irr = parse_irregularity(irr_text)
        except IrregularityError as exc:
            raise RouteError(str(exc)) from None
        return parse_track(base).with_irregularity(irr)
    kind, _, rest = text.partition(":")
    kind = kind.strip().lower()
    if kind not in ("straight", "curve", "entry"):
        raise RouteError(f"track {text!r}: kind must be straight, curve or entry (e.g. curve:R=1800,h=0.045)")
    if kind == "straight":
        if rest.strip():
            raise RouteError(f"track {text!r}: straight takes no parameters (got {rest.strip()!r})")
        return Route.straight()
    params = {}
    for item in filter(None, (p.strip() for p in rest.split(","))):
        key, eq, val = item.partition("=")
        if not eq:
            raise RouteError(f"track parameter {item!r} must be KEY=VALUE")
        params[key.strip()] = val.strip()
    if "R" not in params:
        raise RouteError(f"track {text!r}: give the radius R (m), e.g. curve:R=1800,h=0.045")
    try:
        R = float(params.pop("R"))
        h = float(params.pop("h", 0.0))
        direction = {"left": "left", "right": "right"}[params.pop("dir", "left")]
        lengths = {k: float(params.pop(k)) for k in ("ST", "TC", "CC") if k in params}
    except (ValueError, KeyError) as exc:
        raise RouteError(f"track {text!r}: bad value ({exc}); R and h in m, dir left or right") from None
    if params:
        raise RouteError(f"track {text!r}: unknown parameter(s) {sorted(params)}")
    if kind == "curve":
        return Route.constant_curve(R, h, direction)
    if kind == "entry":
        return Route.curve_entry(R, h, lengths.get("ST", 500.0), lengths.get("TC", 100.0), lengths.get("CC", 500.0),
                                 direction)
    raise RouteError(f"track {text!r}: kind must be straight, curve or entry")
