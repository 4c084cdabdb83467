"""Wheel and rail profiles: loading, validation and smooth evaluation.

Conventions (SI inside, millimetres only in files):

* Wheel profile: ``y`` lateral (m), 0 at the nominal rolling circle, negative towards the flange;
  the first point (smallest ``y``) is the back of the flange. ``z = -(r(y) - r0)`` (m): the profile
  height in a z-up frame with the wheel standing on the rail, so the rolling radius is
  ``r(y) = r0 - z(y)``.
* Rail profile: local rail frame, rail *not* inclined, ``y`` lateral (m) with the **gauge side at
  negative y**, ``z`` up (m) with 0 at the top of the rail.

Both are stored as a strictly increasing ``y`` and a function ``z(y)`` evaluated by a cubic spline
(interpolating, or smoothing for measured data) with first and second derivatives.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline, make_lsq_spline, make_smoothing_spline

MIN_POINTS = 10
BUILTIN = {
    "s1002": ("s1002.csv", "wheel"),
    "cone_1in20": ("cone_1in20.csv", "wheel"),
    "cone_1in40": ("cone_1in40.csv", "wheel"),
    "uic60": ("uic60.csv", "rail"),
}


class ProfileError(ValueError):
    """A profile file or point list that cannot be used; the message names the problem."""


@dataclass(frozen=True, eq=False)
class Profile:
    """A wheel or rail profile z(y) with smooth derivatives.

    Parameters:

    - name: label used in tables and messages.
    - kind: ``"wheel"`` or ``"rail"`` (see module docstring for the conventions).
    - y: lateral coordinates (m), strictly increasing.
    - z: heights (m).
    - smoothing: smoothing parameter of the spline (``lam`` of
      :func:`scipy.interpolate.make_smoothing_spline`, in m^3) for measured, noisy profiles.
    - knot_step: with ``smoothing = 0``, a least-squares cubic spline with a knot at every
      ``knot_step``-th point (1 interpolates every point). Profile files carry coordinates rounded
      to 1e-6 mm at about 0.1 mm spacing; interpolating them exactly turns the rounding into
      curvature noise of several per cent, which a knot every 4 points (about 0.4 mm) removes.
    """

    name: str
    kind: str
    y: np.ndarray
    z: np.ndarray
    smoothing: float = 0.0
    knot_step: int = 4
    _spline: object = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        y = np.asarray(self.y, dtype=float)
        z = np.asarray(self.z, dtype=float)
        validate_points(y, z, self.name, unit="m")
        if self.kind not in ("wheel", "rail"):
            raise ProfileError(f"profile {self.name!r}: kind must be 'wheel' or 'rail', got {self.kind!r}")
        if self.smoothing < 0:
            raise ProfileError(f"profile {self.name!r}: smoothing must be >= 0 (m^3), got {self.smoothing}")
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "z", z)
        if self.smoothing > 0:
            spline = make_smoothing_spline(y, z, lam=self.smoothing)
        elif self.knot_step <= 1 or y.size < 4 * self.knot_step:
            spline = CubicSpline(y, z, bc_type="not-a-knot")
        else:
            inner = y[self.knot_step:-self.knot_step:self.knot_step]
            t = np.concatenate([[y[0]] * 4, inner, [y[-1]] * 4])
            spline = make_lsq_spline(y, z, t, k=3)
        object.__setattr__(self, "_spline", spline)

    # --- evaluation -------------------------------------------------------------------------------
    @property
    def y_min(self) -> float:
        """Smallest lateral coordinate (m); for a wheel, the back of the flange."""
        return float(self.y[0])

    @property
    def y_max(self) -> float:
        """Largest lateral coordinate (m)."""
        return float(self.y[-1])

    def height(self, y, nu: int = 0):
        """z(y) (m) or its ``nu``-th derivative (nu = 1: slope, 2: 1/m) at lateral positions ``y`` (m)."""
        return self._spline(y, nu)

    def slope(self, y):
        """dz/dy (-) at ``y`` (m)."""
        return self._spline(y, 1)

    def curvature(self, y):
        """Signed curvature z'' / (1 + z'^2)^(3/2) (1/m) at ``y`` (m); positive when the profile curves upwards."""
        d1 = self._spline(y, 1)
        d2 = self._spline(y, 2)
        return d2 / (1.0 + d1 * d1) ** 1.5

    def rolling_radius(self, y, r0: float):
        """Rolling radius r = r0 - z(y) (m) of a wheel profile with nominal radius ``r0`` (m)."""
        if self.kind != "wheel":
            raise ProfileError(f"profile {self.name!r} is a rail; rolling radius is defined for wheels only")
        return r0 - self._spline(y)

    def mirrored(self) -> Profile:
        """The same profile reflected about y = 0 (for a rail whose gauge side is at +y in its file)."""
        return Profile(self.name, self.kind, -self.y[::-1], self.z[::-1], self.smoothing, self.knot_step)


def validate_points(y: np.ndarray, z: np.ndarray, name: str, unit: str = "mm") -> None:
    """Reject point lists that cannot describe a profile z(y); messages name the profile and unit."""
    if y.ndim != 1 or z.ndim != 1 or y.shape != z.shape:
        raise ProfileError(f"profile {name!r}: y and z must be 1-D arrays of equal length")
    if y.size < MIN_POINTS:
        raise ProfileError(f"profile {name!r}: {y.size} points, at least {MIN_POINTS} are needed")
    bad = ~(np.isfinite(y) & np.isfinite(z))
    if bad.any():
        i = int(np.argmax(bad))
        raise ProfileError(f"profile {name!r}: point {i} is not finite (y={y[i]}, z={z[i]} {unit})")
    dy = np.diff(y)
    if (dy == 0).any():
        i = int(np.argmax(dy == 0))
        raise ProfileError(f"profile {name!r}: duplicate y = {y[i]} {unit} at points {i} and {i + 1}")
    if (dy < 0).any():
        i = int(np.argmax(dy < 0))
        raise ProfileError(
            f"profile {name!r}: y must be strictly increasing, but y[{i + 1}] = {y[i + 1]} {unit} "
            f"follows y[{i}] = {y[i]} {unit}"
        )


def _guess_unit_problem(y_mm: np.ndarray, z_mm: np.ndarray, name: str) -> None:
    """Wheel and rail profiles are 20-200 mm wide; other spans mean the file is not in mm."""
    span = float(y_mm[-1] - y_mm[0])
    if span < 5.0:
        raise ProfileError(
            f"profile {name!r}: y spans only {span:g} mm; profile files are in mm "
            f"(this looks like metres: multiply by 1000 or pass unit='m')"
        )
    if span > 1000.0:
        raise ProfileError(
            f"profile {name!r}: y spans {span:g} mm; profile files are in mm "
            f"(this looks like micrometres or a whole wheelset: expected 20-200 mm)"
        )
    if float(np.ptp(z_mm)) > 500.0:
        raise ProfileError(f"profile {name!r}: z spans {np.ptp(z_mm):g} mm, expected less than 500 mm")


def read_points(source, name: str = "profile") -> tuple[np.ndarray, np.ndarray]:
    """Read ``y, z`` columns from a CSV text (``#`` comments, an optional header line, comma,
    semicolon or whitespace separated). Returns the raw numbers, in the file's unit."""
    text = Path(source).read_text() if not isinstance(source, io.StringIO) else source.getvalue()
    rows = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        s = line.split("#", 1)[0].strip()
        if not s:
            continue
        parts = s.replace(";", ",").replace(",", " ").split()
        try:
            values = [float(p) for p in parts]
        except ValueError:
            if not rows:  # a header line such as "y_mm,z_mm"
                continue
            raise ProfileError(f"profile {name!r}: line {lineno} is not numeric: {line!r}") from None
        if len(values) < 2:
            raise ProfileError(f"profile {name!r}: line {lineno} has {len(values)} column(s), need y and z")
        rows.append(values[:2])
    if not rows:
        raise ProfileError(f"profile {name!r}: no data rows found")
    arr = np.asarray(rows, dtype=float)
    return arr[:, 0], arr[:, 1]


def load_profile(
    path: str | Path, kind: str, name: str | None = None, unit: str = "mm", smoothing: float = 0.0
) -> Profile:
    """Load a user profile from a CSV file of ``y, z`` points.

    Parameters:

    - path: CSV file (``#`` comments allowed, optional header).
    - kind: ``"wheel"`` or ``"rail"``; conventions in the module docstring.
    - name: label (default: file stem).
    - unit: unit of the file's numbers, ``"mm"`` (default) or ``"m"``.
    - smoothing: spline smoothing parameter (m^3) for measured profiles; 0 interpolates.
    """
    name = name or Path(path).stem
    y, z = read_points(path, name)
    validate_points(y, z, name, unit=unit)
    if unit == "mm":
        _guess_unit_problem(y, z, name)
        scale = 1e-3
    elif unit == "m":
        _guess_unit_problem(y * 1e3, z * 1e3, name)
        scale = 1.0
    else:
        raise ProfileError(f"profile {name!r}: unit must be 'mm' or 'm', got {unit!r}")
    return Profile(name, kind, y * scale, z * scale, smoothing)


_CACHE: dict[str, Profile] = {}


def builtin_profile(name: str) -> Profile:
    """One of the profiles shipped with railmbs: ``s1002``, ``cone_1in20``, ``cone_1in40`` (wheels),
    ``uic60`` (rail head, not inclined)."""
    key = name.lower().replace("-", "_").replace(":", "_")
    if key not in BUILTIN:
        raise ProfileError(f"unknown profile {name!r}; built-in profiles: {', '.join(sorted(BUILTIN))}")
    if key not in _CACHE:
        fname, kind = BUILTIN[key]
        with resources.as_file(resources.files("railmbs.profiles") / "data" / fname) as p:
            _CACHE[key] = load_profile(p, kind, name=key)
    return _CACHE[key]


def get_profile(spec: str | Path | Profile, kind: str) -> Profile:
    """A profile from a built-in name, a CSV path (mm) or a :class:`Profile` (returned as is)."""
    if isinstance(spec, Profile):
        if spec.kind != kind:
            raise ProfileError(f"profile {spec.name!r} is a {spec.kind} profile, a {kind} profile is needed")
        return spec
    s = str(spec)
    if s.lower().replace("-", "_") in BUILTIN:
        p = builtin_profile(s)
        if p.kind != kind:
            raise ProfileError(f"profile {s!r} is a {p.kind} profile, a {kind} profile is needed")
        return p
    if not Path(s).exists():
        raise ProfileError(f"{kind} profile {s!r}: neither a built-in profile ({', '.join(sorted(BUILTIN))}) "
                           f"nor an existing file")
    return load_profile(s, kind)
