"""Vehicle specifications: frozen dataclasses, SI units, vehicle frame (x forward, y left, z up).

A vehicle is plain data: rigid bodies (wheelsets, bogie frames, car bodies), suspension elements
between them or to the frame moving with the vehicle (``"ground"``), and the wheel-rail contact and
creep models. :func:`railmbs.engine.assemble` turns it into an Exudyn model.

Body coordinates are displacements from the nominal position: ``x, y, z`` (m) and ``roll, pitch,
yaw`` (rad) about x, y, z. For a wheelset the pitch coordinate is the perturbation ``spin`` of its
rotation angle about the axle; the nominal rolling speed V/r0 is added analytically (creepages and
gyroscopic terms), so no body ever turns through large angles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

COORDINATES = ("x", "y", "z", "roll", "pitch", "yaw")
GROUND = "ground"


class SpecError(ValueError):
    """Invalid vehicle input; the message names the parameter and its unit."""


def _finite(name: str, value, unit: str, positive: bool = False, nonneg: bool = False):
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise SpecError(f"{name} must be finite ({unit}), got {value}")
    if positive and np.any(arr <= 0):
        raise SpecError(f"{name} must be positive ({unit}), got {value}")
    if nonneg and np.any(arr < 0):
        raise SpecError(f"{name} must not be negative ({unit}), got {value}")
    return value


def _vec3(name: str, value, unit: str, nonneg: bool = False) -> tuple[float, float, float]:
    v = tuple(float(x) for x in np.broadcast_to(np.asarray(value, float), (3,)))
    _finite(name, v, unit, nonneg=nonneg)
    return v


@dataclass(frozen=True)
class RigidBodySpec:
    """A rigid body.

    Parameters:

    - name: unique label.
    - mass: kg.
    - inertia: principal moments (Ix, Iy, Iz) about the centre of mass, kg m^2.
    - position: nominal centre of mass (x, y, z) in the vehicle frame, m.
    - free: coordinates left free (subset of x, y, z, roll, pitch, yaw); the others are held at 0.
    """

    name: str
    mass: float
    inertia: tuple[float, float, float]
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    free: tuple[str, ...] = ("y", "z", "roll", "pitch", "yaw")

    def __post_init__(self) -> None:
        if not self.name or self.name == GROUND:
            raise SpecError(f"body name {self.name!r} is empty or reserved")
        _finite(f"{self.name}.mass", self.mass, "kg", positive=True)
        object.__setattr__(self, "inertia", _vec3(f"{self.name}.inertia", self.inertia, "kg m^2"))
        if any(i <= 0 for i in self.inertia):
            raise SpecError(f"{self.name}.inertia must be positive (kg m^2), got {self.inertia}")
        object.__setattr__(self, "position", _vec3(f"{self.name}.position", self.position, "m"))
        bad = [c for c in self.free if c not in COORDINATES]
        if bad:
            raise SpecError(f"{self.name}.free: unknown coordinate(s) {bad}; use {COORDINATES}")
        object.__setattr__(self, "free", tuple(c for c in COORDINATES if c in self.free))

    @property
    def kind(self) -> str:
        return "body"


@dataclass(frozen=True)
class Wheelset(RigidBodySpec):
    """A wheelset; ``r0`` (m) is its nominal rolling radius (axle height above the top of rail).
    Its ``pitch`` coordinate is the spin perturbation. Default free coordinates: y, z, roll, pitch, yaw.

    ``gyroscopic_inertia`` (kg m^2): the inertia J in the gyroscopic couple of the nominal spin Omega,
    +J Omega (yaw rate) in roll and -J Omega (roll rate) in yaw. ``None`` (default): the spin inertia
    Iy, the physical couple. A model that writes the couple differently (DYTSI's Cooperrider code:
    (Iy - Iz) in roll and (Ix - Iy) in yaw, i.e. J = Iy - Iz for an axisymmetric wheelset) sets it."""

    r0: float = 0.46
    gyroscopic_inertia: float | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        _finite(f"{self.name}.r0", self.r0, "m", positive=True)
        if self.gyroscopic_inertia is not None:
            _finite(f"{self.name}.gyroscopic_inertia", self.gyroscopic_inertia, "kg m^2")
        if not 0.1 < self.r0 < 1.0:
            raise SpecError(f"{self.name}.r0 must be given in m (0.1-1.0), got {self.r0}")

    @property
    def kind(self) -> str:
        return "wheelset"


@dataclass(frozen=True)
class BogieFrame(RigidBodySpec):
    """A bogie frame (see :class:`RigidBodySpec`)."""

    @property
    def kind(self) -> str:
        return "frame"


@dataclass(frozen=True)
class CarBody(RigidBodySpec):
    """A car body (see :class:`RigidBodySpec`)."""

    @property
    def kind(self) -> str:
        return "carbody"


@dataclass(frozen=True)
class SpringDamper:
    """Linear spring-damper between attachment points on two bodies (``"ground"``: the frame moving
    with the vehicle), acting along the fixed vehicle axes.

    Parameters:

    - name: label.
    - body_a, body_b: the two bodies; forces are reported as acting on ``body_b``.
    - point_a, point_b: nominal attachment points (x, y, z) in the vehicle frame, m; ``point_b``
      defaults to ``point_a``.
    - stiffness: (kx, ky, kz), N/m; damping: (cx, cy, cz), N s/m.
    - rot_stiffness: (k_roll, k_pitch, k_yaw) between the two bodies, N m/rad; rot_damping: N m s/rad.
    - preload: force (N, vehicle axes) the element exerts on ``body_b`` in the nominal geometry,
      e.g. the static load of a vertical spring.
    """

    name: str
    body_a: str
    body_b: str
    point_a: tuple[float, float, float]
    point_b: tuple[float, float, float] | None = None
    stiffness: tuple[float, float, float] = (0.0, 0.0, 0.0)
    damping: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rot_stiffness: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rot_damping: tuple[float, float, float] = (0.0, 0.0, 0.0)
    preload: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.body_a == self.body_b:
            raise SpecError(f"{self.name}: body_a and body_b are the same body {self.body_a!r}")
        _set_points(self)
        for f, unit in (("stiffness", "N/m"), ("damping", "N s/m"), ("rot_stiffness", "N m/rad"),
                        ("rot_damping", "N m s/rad")):
            object.__setattr__(self, f, _vec3(f"{self.name}.{f}", getattr(self, f), unit, nonneg=True))
        object.__setattr__(self, "preload", _vec3(f"{self.name}.preload", self.preload, "N"))


@dataclass(frozen=True)
class YawDamper:
    """Longitudinal damper (x direction) between two bodies at the given points: ``damping`` (N s/m)
    and optionally a ``series_stiffness`` (N/m) in series with it (Maxwell element; 0 = rigid
    connection, a plain damper)."""

    name: str
    body_a: str
    body_b: str
    point_a: tuple[float, float, float]
    damping: float
    point_b: tuple[float, float, float] | None = None
    series_stiffness: float = 0.0

    def __post_init__(self) -> None:
        _finite(f"{self.name}.damping", self.damping, "N s/m", nonneg=True)
        _finite(f"{self.name}.series_stiffness", self.series_stiffness, "N/m", nonneg=True)
        if self.series_stiffness and not self.damping:
            raise SpecError(f"{self.name}: a series_stiffness (N/m) needs a positive damping (N s/m)")
        _set_points(self)

    def as_spring_damper(self) -> SpringDamper:
        return SpringDamper(self.name, self.body_a, self.body_b, self.point_a, self.point_b,
                            damping=(self.damping, 0.0, 0.0))


_AXES = {"x": 0, "y": 1, "z": 2}


def _set_points(element) -> None:
    """Validate point_a and point_b (default: point_a) of a two-point element, in m."""
    object.__setattr__(element, "point_a", _vec3(f"{element.name}.point_a", element.point_a, "m"))
    pb = element.point_a if element.point_b is None else element.point_b
    object.__setattr__(element, "point_b", _vec3(f"{element.name}.point_b", pb, "m"))


def _axis(name: str, axis) -> int:
    if axis in _AXES:
        return _AXES[axis]
    if axis in (0, 1, 2):
        return int(axis)
    raise SpecError(f"{name}.axis must be 'x', 'y' or 'z', got {axis!r}")


@dataclass(frozen=True)
class BumpStop:
    """A stop acting along one vehicle ``axis`` between two bodies: no force while the relative
    displacement of the points stays within +-``clearance`` (m), then ``stiffness`` (N/m) on the
    excess, with ``damping`` (N s/m) while in contact. ``smoothing`` (m, default 0: the sharp
    stop): the excess is replaced by s ln(1 + exp(excess / s)) on either side, a stop whose
    stiffness rises over a few s instead of at once (infinitely differentiable: no kink in the
    vector field for the periodic-orbit solver; damping is left out when smoothing)."""

    name: str
    body_a: str
    body_b: str
    point_a: tuple[float, float, float]
    axis: str
    clearance: float
    stiffness: float
    damping: float = 0.0
    point_b: tuple[float, float, float] | None = None
    smoothing: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "axis", "xyz"[_axis(self.name, self.axis)])
        _finite(f"{self.name}.clearance", self.clearance, "m", nonneg=True)
        _finite(f"{self.name}.stiffness", self.stiffness, "N/m", positive=True)
        _finite(f"{self.name}.damping", self.damping, "N s/m", nonneg=True)
        _finite(f"{self.name}.smoothing", self.smoothing, "m", nonneg=True)
        _set_points(self)

    def force(self, d: float, v: float) -> float:
        """Force on ``body_b`` (N) along the axis for relative displacement d (m) and velocity v (m/s)."""
        if self.smoothing > 0:
            s = self.smoothing
            up, down = (d - self.clearance) / s, (-d - self.clearance) / s
            # s ln(1 + e^x), evaluated without overflow
            soft = [s * (x + math.log1p(math.exp(-x))) if x > 0 else s * math.log1p(math.exp(x)) for x in (up, down)]
            return -self.stiffness * (soft[0] - soft[1])
        excess = abs(d) - self.clearance
        if excess <= 0:
            return 0.0
        s = 1.0 if d > 0 else -1.0
        return -s * self.stiffness * excess - self.damping * v


@dataclass(frozen=True)
class DryFrictionDamper:
    """Friction damper along one vehicle ``axis`` with the smooth stick-slip law of the simplified-
    wheelset UQ model: magnitude F(v) = F_stick sech(alpha v) + F_slip (1 - sech(alpha v)) (N) for the
    relative velocity v (m/s), ``alpha`` in s/m, opposing the motion. The sign change at v = 0 is
    smoothed by tanh(v / v_reg) with ``v_reg`` (m/s), which is this implementation's choice."""

    name: str
    body_a: str
    body_b: str
    point_a: tuple[float, float, float]
    axis: str
    F_stick: float
    F_slip: float
    alpha: float
    v_reg: float = 1e-3
    point_b: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "axis", "xyz"[_axis(self.name, self.axis)])
        _finite(f"{self.name}.F_stick", self.F_stick, "N", nonneg=True)
        _finite(f"{self.name}.F_slip", self.F_slip, "N", nonneg=True)
        _finite(f"{self.name}.alpha", self.alpha, "s/m", nonneg=True)
        _finite(f"{self.name}.v_reg", self.v_reg, "m/s", positive=True)
        _set_points(self)

    def force(self, d: float, v: float) -> float:
        """Force on ``body_b`` (N) along the axis at relative velocity v (m/s)."""
        sech = 1.0 / np.cosh(self.alpha * v)
        return -float(np.tanh(v / self.v_reg)) * (self.F_stick * sech + self.F_slip * (1.0 - sech))


@dataclass(frozen=True)
class TabulatedStop:
    """A symmetric stop along one vehicle ``axis`` with a tabulated force curve: force magnitude
    ``forces`` (N, non-decreasing, from 0) at relative displacements ``deflections`` (m, increasing,
    from >= 0), linearly interpolated, zero below the first deflection, continued with the last
    slope beyond the last; it opposes the displacement (e.g. a rubber lateral bump stop)."""

    name: str
    body_a: str
    body_b: str
    point_a: tuple[float, float, float]
    axis: str
    deflections: tuple
    forces: tuple
    point_b: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "axis", "xyz"[_axis(self.name, self.axis)])
        d = np.asarray(self.deflections, float)
        f = np.asarray(self.forces, float)
        _finite(f"{self.name}.deflections", d, "m", nonneg=True)
        _finite(f"{self.name}.forces", f, "N", nonneg=True)
        if d.ndim != 1 or d.size < 2 or d.shape != f.shape:
            raise SpecError(f"{self.name}: deflections (m) and forces (N) need the same length, at least 2")
        if np.any(np.diff(d) <= 0):
            raise SpecError(f"{self.name}.deflections must increase strictly (m), got {self.deflections}")
        if np.any(np.diff(f) < 0) or f[0] != 0.0:
            raise SpecError(f"{self.name}.forces must start at 0 and not decrease (N), got {self.forces}")
        object.__setattr__(self, "deflections", tuple(float(x) for x in d))
        object.__setattr__(self, "forces", tuple(float(x) for x in f))
        _set_points(self)

    def force(self, d: float, v: float) -> float:
        """Force on ``body_b`` (N) along the axis for relative displacement d (m)."""
        a = abs(d)
        xs, fs = self.deflections, self.forces
        if a <= xs[0]:
            return 0.0
        if a >= xs[-1]:
            mag = fs[-1] + (fs[-1] - fs[-2]) / (xs[-1] - xs[-2]) * (a - xs[-1])
        else:
            mag = float(np.interp(a, xs, fs))
        return -mag if d > 0 else mag


@dataclass(frozen=True)
class LoadProportionalFriction:
    """Friction along ``axis`` whose normal force is the vertical load of a spring set (Lenoir-type
    damper of freight bogies): magnitude ``coefficient`` * N with N = max(0, ``preload`` -
    ``vertical_stiffness`` * dz) (N), dz (m) the vertical displacement of ``body_b`` (above, e.g. the
    frame) relative to ``body_a`` (e.g. the wheelset), opposing the relative velocity along ``axis``;
    the sign change at zero velocity is smoothed by tanh(v / ``v_reg``) (``v_reg`` in m/s).
    ``coefficient`` (-) is the friction force per unit spring load."""

    name: str
    body_a: str
    body_b: str
    point_a: tuple[float, float, float]
    axis: str
    coefficient: float
    preload: float
    vertical_stiffness: float
    v_reg: float = 1e-3
    point_b: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "axis", "xyz"[_axis(self.name, self.axis)])
        _finite(f"{self.name}.coefficient", self.coefficient, "-", nonneg=True)
        _finite(f"{self.name}.preload", self.preload, "N", nonneg=True)
        _finite(f"{self.name}.vertical_stiffness", self.vertical_stiffness, "N/m", nonneg=True)
        _finite(f"{self.name}.v_reg", self.v_reg, "m/s", positive=True)
        _set_points(self)

    def normal_force(self, dz: float) -> float:
        """The spring load (N) at vertical relative displacement dz (m)."""
        return max(0.0, self.preload - self.vertical_stiffness * dz)

    def force(self, dz: float, v: float) -> float:
        """Force on ``body_b`` (N) along the axis at vertical displacement dz (m) and velocity v (m/s)."""
        return -math.tanh(v / self.v_reg) * self.coefficient * self.normal_force(dz)


@dataclass(frozen=True)
class ConicalContact:
    """Conical wheels on knife-edge rails: r = r0 -+ conicity * y (left/right), contact points at
    +-l0, contact angle 0 (no gravitational stiffness). For closed-form checks.

    conicity (-), l0 half distance between contact points (m); r0 is the wheelset's.
    """

    conicity: float
    l0: float

    def __post_init__(self) -> None:
        _finite("conicity", self.conicity, "-", nonneg=True)
        _finite("l0", self.l0, "m", positive=True)


#: slope rules of TableContact.interpolation (railmbs.engine.table_interp)
TABLE_INTERPOLATIONS = ("pchip", "spline")
#: where the lateral contact forces act for the wheelset's roll moment (TableContact.roll_lever)
ROLL_LEVERS = ("contact", "axle")


@dataclass(frozen=True, eq=False)
class TableContact:
    """Contact geometry from a :class:`~railmbs.contact.table.ContactTable` (zero yaw), Hertz normal
    contact with Young's modulus ``E`` (Pa) and Poisson ratio ``nu`` (-), and a viscous normal
    ``damping`` (N s/m per wheel) in elastic contact: about 6 % of critical for the wheelset bouncing
    on the Hertz stiffness (1.4e9 N/m); without it the explicit integrators let the undamped contact
    vibrations grow until the wheels lift. It fades in over the first 10 um of approach
    (:data:`railmbs.engine.wheelrail_kernel.DAMPING_ONSET`), so a point entering contact takes no
    force at once. ``two_point``: use the table's second contact point too
    (elastic contact only), so that the load passes smoothly from tread to flange at contact jumps;
    False gives the single-point (RSGEO-like) model. ``fade`` (m/m, two-point contact only): where
    the table loses a second point with a gap smaller than the wheel's approach, its gap is made to
    grow at this rate beyond that row instead of the point vanishing within one row (a force jump;
    see :func:`railmbs.engine.wheelrail._contact_slots`); 0 switches it off. At 0.5 the load leaves
    such a point over about 0.15 mm of lateral travel on the Cooperrider truck. ``interpolation``
    between the table's rows: ``"pchip"`` (monotone cubic Hermite, C1) or ``"spline"`` (cubic splines
    between the columns' jumps, C2 there; see :mod:`railmbs.engine.table_interp`). ``roll_lever``: where
    the lateral contact forces act for the wheelset's roll moment: ``"contact"`` (default, at the
    contact points, so the roll moment has the lever r F_y of the rolling radius) or ``"axle"`` (at
    the height of the rolled axle, at the contact point's lateral position: no r F_y; DYTSI's
    Cooperrider code writes the roll moment so, sheet §3.6)."""

    table: object
    E: float = 2.1e11
    nu: float = 0.28
    damping: float = 1.0e5
    two_point: bool = True
    fade: float = 0.5
    interpolation: str = "pchip"
    roll_lever: str = "contact"

    def __post_init__(self) -> None:
        _finite("E", self.E, "Pa", positive=True)
        if self.roll_lever not in ROLL_LEVERS:
            raise SpecError(f"roll_lever must be 'contact' (lateral contact forces at the contact points) or 'axle' "
                            f"(at axle height, DYTSI's roll moment), got {self.roll_lever!r}")
        _finite("damping", self.damping, "N s/m", nonneg=True)
        _finite("fade", self.fade, "m of gap per m of lateral displacement", nonneg=True)
        if self.interpolation not in TABLE_INTERPOLATIONS:
            raise SpecError(f"interpolation must be 'pchip' or 'spline' (between the contact table's rows), "
                            f"got {self.interpolation!r}")
        if not 0 <= self.nu < 0.5:
            raise SpecError(f"nu must lie in [0, 0.5), got {self.nu}")


@dataclass(frozen=True)
class LinearCreep:
    """Fixed linear creep coefficients per wheel: f11 (N), f22 (N), f23 (N m), f33 (N m^2);
    Fx = -f11 xi_x, Fy = -f22 xi_y - f23 phi, Mz = f23 xi_y - f33 phi."""

    f11: float
    f22: float
    f23: float = 0.0
    f33: float = 0.0

    def __post_init__(self) -> None:
        _finite("f11", self.f11, "N", nonneg=True)
        _finite("f22", self.f22, "N", nonneg=True)


@dataclass(frozen=True)
class CreepLawSpec:
    """A creep law of :mod:`railmbs.contact.creep` with Hertz ellipses from the contact table.

    law: ``kalker``, ``she``, ``vermeulen_johnson``, ``polach`` or ``fastsim``; G shear modulus (Pa);
    nu Poisson ratio (-); mu friction coefficient (-); options passed to the law.
    """

    law: str = "she"
    G: float = 8.2e10
    nu: float = 0.28
    mu: float = 0.3
    options: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        from ..contact.creep import get_creep_law

        get_creep_law(self.law)
        _finite("G", self.G, "Pa", positive=True)
        _finite("mu", self.mu, "-", nonneg=True)


@dataclass(frozen=True, eq=False)
class VehicleSpec:
    """A complete vehicle.

    Parameters:

    - name: label.
    - bodies: rigid bodies (wheelsets, frames, car bodies).
    - suspensions: spring-dampers and yaw dampers.
    - contact: :class:`ConicalContact` or :class:`TableContact`.
    - creep: :class:`LinearCreep` or :class:`CreepLawSpec`.
    - normal: ``"kinematic"`` (wheelset z and roll held; normal forces are the static wheel loads) or
      ``"elastic"`` (z and roll free, Hertz normal forces from the penetration).
    - wheel_load: static normal force per wheel for ``"kinematic"`` (N); default: the weight of the
      whole vehicle shared equally by all wheels.
    - gravity: m/s^2.
    """

    name: str
    bodies: tuple
    suspensions: tuple = ()
    contact: object = None
    creep: object = None
    normal: str = "kinematic"
    wheel_load: float | None = None
    gravity: float = 9.81

    def __post_init__(self) -> None:
        names = [b.name for b in self.bodies]
        if len(set(names)) != len(names):
            raise SpecError(f"{self.name}: body names must be unique, got {names}")
        if not any(isinstance(b, Wheelset) for b in self.bodies):
            raise SpecError(f"{self.name}: a vehicle needs at least one Wheelset")
        for s in self.suspensions:
            for b in (s.body_a, s.body_b):
                if b != GROUND and b not in names:
                    raise SpecError(f"{self.name}: suspension {s.name!r} refers to unknown body {b!r}")
        if self.normal not in ("kinematic", "elastic"):
            raise SpecError(f"{self.name}: normal must be 'kinematic' or 'elastic', got {self.normal!r}")
        if self.normal == "elastic" and not isinstance(self.contact, TableContact):
            raise SpecError(f"{self.name}: elastic normal contact needs a TableContact")
        if not isinstance(self.contact, ConicalContact | TableContact):
            raise SpecError(f"{self.name}: contact must be a ConicalContact or TableContact")
        if not isinstance(self.creep, LinearCreep | CreepLawSpec):
            raise SpecError(f"{self.name}: creep must be a LinearCreep or CreepLawSpec")
        if isinstance(self.contact, ConicalContact) and not isinstance(self.creep, LinearCreep):
            raise SpecError(f"{self.name}: a ConicalContact has no contact ellipse; use LinearCreep")
        if self.wheel_load is not None:
            _finite("wheel_load", self.wheel_load, "N", positive=True)

    @property
    def wheelsets(self) -> tuple[Wheelset, ...]:
        return tuple(b for b in self.bodies if isinstance(b, Wheelset))

    def body(self, name: str) -> RigidBodySpec:
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(name)

    @property
    def total_mass(self) -> float:
        return float(sum(b.mass for b in self.bodies))

    @property
    def static_wheel_load(self) -> float:
        """Normal force per wheel (N): ``wheel_load`` or the total weight shared by all wheels."""
        if self.wheel_load is not None:
            return float(self.wheel_load)
        return self.total_mass * self.gravity / (2 * len(self.wheelsets))

    def all_suspensions(self) -> tuple:
        """Suspension elements with plain yaw dampers expressed as spring-dampers (Maxwell yaw dampers,
        with a series stiffness, are left out: see :attr:`maxwell_dampers`)."""
        return tuple(s.as_spring_damper() if isinstance(s, YawDamper) else s for s in self.suspensions
                     if not (isinstance(s, YawDamper) and s.series_stiffness))

    @property
    def maxwell_dampers(self) -> tuple:
        """Yaw dampers with a series stiffness."""
        return tuple(s for s in self.suspensions if isinstance(s, YawDamper) and s.series_stiffness)
