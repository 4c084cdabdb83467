"""``ContactTable``: contact geometry precomputed over the wheelset lateral displacement.

Kik's RSGEO idea: solve the contact geometry once on a fine uniform grid of lateral displacement
``y`` (zero yaw) and interpolate linearly in the simulation's inner loop. One row holds, per wheel,
the quantities of :data:`railmbs.contact.geometry.POINT_FIELDS` for the primary and the candidate
second contact point, plus the wheelset height ``z`` and roll ``phi`` that keep both wheels on the
rails. All columns are SI (m, rad, 1/m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .geometry import POINT_FIELDS, SIDES, ContactSolver, WheelRailGeometry

UNITS = {"wheel_y": "m", "rail_y": "m", "rail_y_top": "m", "r": "m", "delta": "rad", "a_w": "m",
         "y_track": "m", "z_track": "m", "x_track": "m", "A": "1/m", "B": "1/m", "gap": "m"}


def _column_names() -> tuple[str, ...]:
    cols = ["z", "phi"]
    for side in SIDES:
        for tag in ("", "2"):
            cols += [f"{side}_{f}{tag}" for f in POINT_FIELDS if not (f == "gap" and tag == "")]
    return tuple(cols)


COLUMNS = _column_names()


def column_unit(name: str) -> str:
    """Unit of a table column (``m``, ``rad`` or ``1/m``)."""
    if name in ("z", "y"):
        return "m"
    if name == "phi":
        return "rad"
    base = name.split("_", 1)[1].rstrip("2")
    return UNITS[base]


@dataclass(frozen=True, eq=False)
class ContactJump:
    """A jump of the contact point on one wheel between two neighbouring table rows."""

    side: str
    y: float  # lateral displacement at the jump (m), midway between the rows
    wheel_y_from: float  # contact position on the wheel profile before / after (m)
    wheel_y_to: float


@dataclass(frozen=True, eq=False)
class ContactTable:
    """Contact geometry on a uniform grid of lateral displacement ``y`` (m).

    Use :func:`build_contact_table` to make one. ``data[i, j]`` is column ``columns[j]`` at
    ``y[i]``; :meth:`row` interpolates linearly (the engine's inner-loop call).
    """

    y: np.ndarray
    data: np.ndarray
    columns: tuple[str, ...]
    r0: float
    description: dict = field(default_factory=dict)
    _index: dict = field(init=False, repr=False)

    def __post_init__(self) -> None:
        y = np.asarray(self.y, float)
        if y.ndim != 1 or y.size < 2:
            raise ValueError("contact table needs at least two rows")
        step = np.diff(y)
        if not np.allclose(step, step[0], rtol=1e-6, atol=1e-12) or step[0] <= 0:
            raise ValueError("contact table rows must be on a uniform, increasing y grid (m)")
        if self.data.shape != (y.size, len(self.columns)):
            raise ValueError(f"data shape {self.data.shape} does not match {y.size} rows x {len(self.columns)} columns")
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "_index", {c: i for i, c in enumerate(self.columns)})

    # --- access --------------------------------------------------------------------------------
    @property
    def dy(self) -> float:
        """Grid step (m)."""
        return float(self.y[1] - self.y[0])

    @property
    def y_range(self) -> tuple[float, float]:
        return float(self.y[0]), float(self.y[-1])

    def index(self, name: str) -> int:
        """Column index of ``name`` (for fast access to :meth:`row` results)."""
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.columns)}") from None

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "y":
            return self.y
        return self.data[:, self.index(name)]

    def in_range(self, y: float) -> bool:
        return self.y[0] <= y <= self.y[-1]

    def row(self, y: float) -> np.ndarray:
        """All columns linearly interpolated at one lateral displacement ``y`` (m); clamped at the ends."""
        s = (y - self.y[0]) / (self.y[1] - self.y[0])
        n = self.y.size - 2
        i = int(math.floor(s))
        if i < 0:
            i, s = 0, 0.0
        elif i > n:
            i, s = n, float(n + 1)
        w = s - i
        d = self.data
        return d[i] + w * (d[i + 1] - d[i])

    def __call__(self, name: str, y):
        """Column ``name`` interpolated at ``y`` (m, scalar or array)."""
        return np.interp(y, self.y, self[name])

    # --- derived quantities ---------------------------------------------------------------------
    def delta_r(self) -> np.ndarray:
        """Rolling radius difference r_left - r_right (m) at the table rows."""
        return self["left_r"] - self["right_r"]

    def jumps(self, threshold: float = 1e-3) -> list[ContactJump]:
        """Jumps of the contact point on each wheel larger than ``threshold`` (m) between rows."""
        out = []
        for side in SIDES:
            w = self[f"{side}_wheel_y"]
            for i in np.flatnonzero(np.abs(np.diff(w)) > threshold):
                out.append(ContactJump(side, 0.5 * (self.y[i] + self.y[i + 1]), float(w[i]), float(w[i + 1])))
        return out

    def flange_contact_onset(self, angle: float = 0.6) -> dict:
        """Smallest ``|y|`` (m) at which each wheel's contact angle exceeds ``angle`` (rad): the left wheel
        for y > 0, the right wheel for y < 0. ``nan`` where it does not happen in the table."""
        res = {}
        for side, sgn in (("left", 1.0), ("right", -1.0)):
            d = self[f"{side}_delta"]
            sel = (sgn * self.y >= 0) & (d > angle)
            res[side] = float(np.min(np.abs(self.y[sel]))) if sel.any() else float("nan")
        return res

    def two_point_contact(self, tolerance: float = 1e-5) -> np.ndarray:
        """Boolean rows (per side, shape (n, 2)) where the second point's gap is below ``tolerance`` (m)."""
        return np.stack([np.nan_to_num(self[f"{s}_gap2"], nan=np.inf) < tolerance for s in SIDES], axis=1)

    def roughness(self, column: str = "left_delta", y_max: float = 6e-3) -> float:
        """Median relative change of ``column``'s slope from one row to the next for ``|y|`` < ``y_max``
        (m): 0.0027 for our S1002/UIC60 table, 0.076 for the contact angle of the published RSGEO file
        (8 printed digits at 0.01 mm), 0.012 for that file smoothed over 0.1 mm. Above about 0.02 the
        shooting of periodic orbits fails on the table; :meth:`smoothed` helps."""
        sel = np.abs(self.y[1:-1]) < y_max
        v = self[column]
        slope = np.abs(np.diff(v)[1:][sel])
        change = np.abs(np.diff(v, 2)[sel])
        return float(np.median(change) / max(np.median(slope), 1e-300))

    def smoothed(self, width: float) -> ContactTable:
        """This table with every column convolved along y with a Gaussian of standard deviation
        ``width`` (m); ``width = 0`` returns the table itself. The rows stay where they are.

        The engine interpolates between rows (monotone cubic Hermite), so the wheel-rail forces are as
        rough as the table: where the contact point jumps (:meth:`jumps`) they jump, and where the tabulated
        values carry row-to-row noise (a file printed with 8 digits at 0.01 mm spacing: its contact
        angle's slope changes by a median 8 % from row to row, :meth:`roughness`) their derivatives jump at every row. A
        fixed-step integrator's map then has no usable derivative: finite-difference monodromy
        matrices stop satisfying M f = f, and Newton's method on periodic orbits fails. Smoothing over
        several rows and a few integrator steps of lateral travel removes both; it changes a smooth
        column by about width**2 / 2 times its second derivative (on the published RSGEO table at
        0.1 mm: the rolling radius by up to 3.4e-6 m, where the contact point runs fastest)."""
        if not (width >= 0):
            raise ValueError(f"width must be >= 0 (m), got {width}")
        if width > 1e-3:
            raise ValueError(f"width = {width} m smooths the contact geometry over more than 1 mm; is it in mm?")
        if width == 0:
            return self
        from scipy.ndimage import gaussian_filter1d

        sigma = width / self.dy
        data = gaussian_filter1d(self.data, sigma, axis=0, mode="nearest", truncate=5.0)
        # columns with gaps (a second contact point exists only on some rows, NaN elsewhere): a
        # normalised convolution over the rows that have a value, the others stay NaN
        holes = ~np.isfinite(self.data)
        if holes.any():
            have = (~holes).astype(float)
            filled = np.where(holes, 0.0, self.data)
            num = gaussian_filter1d(filled, sigma, axis=0, mode="nearest", truncate=5.0)
            den = gaussian_filter1d(have, sigma, axis=0, mode="nearest", truncate=5.0)
            cols = holes.any(axis=0)
            with np.errstate(invalid="ignore", divide="ignore"):
                data[:, cols] = np.where(holes[:, cols], np.nan, num[:, cols] / den[:, cols])
        desc = dict(self.description)
        desc["smoothing_m"] = width
        return ContactTable(self.y, data, self.columns, self.r0, description=desc)

    # --- output ---------------------------------------------------------------------------------
    def to_csv(self, path: str | Path, columns: tuple[str, ...] | None = None) -> None:
        """Write the table as CSV with a header naming each column and unit (``y_m``, ``left_r_m`` ...)."""
        cols = columns or self.columns
        header = ["y_m"] + [f"{c}_{column_unit(c).replace('/', 'per_')}" for c in cols]
        arr = np.column_stack([self.y] + [self[c] for c in cols])
        meta = "".join(f"# {k}: {v}\n" for k, v in self.description.items())
        with open(path, "w") as fh:
            fh.write("# railmbs contact table, SI units; columns named <quantity>_<unit>\n")
            fh.write(meta)
            fh.write(",".join(header) + "\n")
            np.savetxt(fh, arr, delimiter=",", fmt="%.10g")

    def standard_columns(self) -> dict[str, np.ndarray]:
        """The columns named in the issue/README: y, radii, delta_r, angles, rail contact positions."""
        return {
            "y_m": self.y,
            "r_left_m": self["left_r"],
            "r_right_m": self["right_r"],
            "delta_r_m": self.delta_r(),
            "contact_angle_left_rad": self["left_delta"],
            "contact_angle_right_rad": self["right_delta"],
            "rail_contact_y_left_m": self["left_y_track"],
            "rail_contact_y_right_m": self["right_y_track"],
            "rail_profile_y_left_m": self["left_rail_y"],
            "rail_profile_y_right_m": self["right_rail_y"],
            "wheel_profile_y_left_m": self["left_wheel_y"],
            "wheel_profile_y_right_m": self["right_wheel_y"],
            "roll_rad": self["phi"],
            "z_m": self["z"],
        }

    def write_summary_csv(self, path: str | Path) -> None:
        """CSV of :meth:`standard_columns` (header names carry the units)."""
        cols = self.standard_columns()
        with open(path, "w") as fh:
            fh.write("# railmbs contact table (S.I. units). y > 0: wheelset displaced to the left.\n")
            for k, v in self.description.items():
                fh.write(f"# {k}: {v}\n")
            fh.write(",".join(cols) + "\n")
            np.savetxt(fh, np.column_stack(list(cols.values())), delimiter=",", fmt="%.10g")


def build_contact_table(geometry: WheelRailGeometry, y_max: float = 0.015, dy: float = 1e-5,
                        chunk: int = 256, du: float = 5e-5) -> ContactTable:
    """Solve the contact geometry for y in [-y_max, y_max] (m) with step ``dy`` (m).

    ``du`` (m) is the contact search grid on the wheel profile. Raises ``ValueError`` for a
    non-positive range or step, and ``RuntimeError`` if the height/roll solution fails somewhere.
    """
    if not (y_max > 0 and dy > 0):
        raise ValueError(f"y_max (m) and dy (m) must be positive, got {y_max}, {dy}")
    if y_max > 0.05:
        raise ValueError(f"y_max = {y_max} m is beyond any flange (expected <= 0.05 m); is it in mm?")
    n = int(round(2 * y_max / dy)) + 1
    y = np.linspace(-y_max, y_max, n)
    solver = ContactSolver(geometry, du=du)
    data = np.empty((n, len(COLUMNS)))
    bad = []
    for s in range(0, n, chunk):
        c = solver.contact(y[s:s + chunk])
        for j, col in enumerate(COLUMNS):
            data[s:s + chunk, j] = c[col]
        bad += list(y[s:s + chunk][~c["converged"]])
    if bad:
        raise RuntimeError(f"contact geometry did not converge at {len(bad)} rows, first y = {bad[0]:.6g} m")
    return ContactTable(y, data, COLUMNS, geometry.r0, description=geometry.describe())
