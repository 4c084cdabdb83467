"""Contact tables in Kik's RSGEO text layout, as used by the DTU tools (DYTSI).

Layout: a ``#`` line, a line of double-quoted column names, then whitespace-separated rows in SI
units. One wheel only; positive y moves the wheelset towards that wheel (its radius grows); the
other wheel follows by symmetry (looked up at -y). Columns, in order:

====  ==========================================================  =====
 0    lateral displacement y                                       m
 1    normal force at the tabulated penetration (static load)      N
 2    contact angle                                                rad
 3,4  contact ellipse semi-axes a (rolling), b (lateral)           m
 5    lateral contact position on the wheel from the axle centre   m
 6    rolling radius                                               m
 7-9  Kalker coefficients C11, C22, C23                            -
 10   vertical contact position                                    m
 11   vertical approach of the other wheel (see below)              m
 12   lateral contact position on the rail (track frame)           m
====  ==========================================================  =====

Column 11 is not the normal approach of the row's wheel: in the DTU file it is the vertical
approach of the opposite wheel, so the normal approach of the wheel at row y is
``penetration(-y) * cos(contact angle(y))``. Read so, Hertz with the row's semi-axes gives the
tabulated normal force to 1e-3 on 3362 of 3401 rows (the others at the contact jumps;
tests/test_table_conicity.py). The engine does not use the column: its elastic contact computes
the approach from the wheelset's position.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .ellipse import ellipse_columns
from .hertz import HertzCoefficients, effective_modulus, hertz_coefficients, scale_coefficients
from .table import ContactTable

RSGEO_FIELDS = ("y", "normal_force", "delta", "a", "b", "a_w", "r", "c11", "c22", "c23", "z_contact",
                "penetration", "y_rail")
RSGEO_HEADER = ('"rh(51)"', '"Normalforce"', '"DATAN(TANDJA(1,1))"', '"a(1,1)"', '"b(1,1)"',
                '"BJA(2,1,1)+0,75"', '"R0J(1,1)"', '"c11"', '"c22"', '"c23"', '"BJA(3,1,1)"',
                '"Penetration"', '"BJA(2,1,1)+0.75+rh(51)"')


class RsgeoError(ValueError):
    """An RSGEO file that cannot be read; the message names the line."""


@dataclass(frozen=True, eq=False)
class RsgeoTable:
    """The columns of an RSGEO file by name (see :data:`RSGEO_FIELDS`), SI units."""

    columns: dict
    names: tuple[str, ...]
    comment: str = ""

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]

    @property
    def y(self) -> np.ndarray:
        return self.columns["y"]

    def to_contact_table(self, r0: float | None = None) -> ContactTable:
        """A symmetric :class:`ContactTable` (left wheel at +y, right wheel mirrored) with the columns
        this layout carries: ``{side}_r``, ``{side}_delta``, ``{side}_a_w``, ``{side}_z_track``,
        ``{side}_y_track`` plus the Hertz/creep columns ``{side}_a``, ``_b``, ``_c11``, ``_c22``,
        ``_c23``, ``_normal_force``, ``_penetration``. Requires a y grid symmetric about 0."""
        y = self.y
        n = y.size
        # use the largest grid symmetric about 0 contained in the file
        dy = float(np.median(np.diff(y)))
        k = int(np.floor(min(-y[0], y[-1]) / dy + 1e-9))
        grid = np.arange(-k, k + 1) * dy
        if n < 3 or k < 1:
            raise RsgeoError("RSGEO table must cover y on both sides of 0")
        cols, data = [], []
        for side, sgn in (("left", 1.0), ("right", -1.0)):
            for f in ("r", "delta", "a_w", "z_contact", "y_rail", "a", "b", "c11", "c22", "c23",
                      "normal_force", "penetration"):
                name = {"z_contact": "z_track", "y_rail": "y_track"}.get(f, f)
                v = np.interp(sgn * grid, y, self.columns[f])
                if f == "y_rail":
                    v = sgn * v
                cols.append(f"{side}_{name}")
                data.append(v)
        r0 = float(np.interp(0.0, y, self.columns["r"])) if r0 is None else r0
        return ContactTable(grid, np.column_stack(data), tuple(cols), r0,
                            description={"source": "RSGEO file", "comment": self.comment})


def read_rsgeo(path: str | Path) -> RsgeoTable:
    """Read an RSGEO contact table (layout in the module docstring)."""
    lines = Path(path).read_text().splitlines()
    if len(lines) < 3:
        raise RsgeoError(f"{path}: an RSGEO file has a '#' line, a header line and data rows")
    comment = lines[0].lstrip("#").strip() if lines[0].startswith("#") else ""
    start = 1 if lines[0].startswith("#") else 0
    names = tuple(t.strip('"') for t in lines[start].split())
    if len(names) < 12:
        raise RsgeoError(f"{path}: header line {start + 1} has {len(names)} column names, expected 12 or 13")
    rows = []
    for ln, text in enumerate(lines[start + 1:], start=start + 2):
        if not text.strip():
            continue
        try:
            vals = [float(v.replace("D", "E")) for v in text.split()]
        except ValueError:
            raise RsgeoError(f"{path}: line {ln} is not numeric") from None
        if len(vals) != len(names):
            raise RsgeoError(f"{path}: line {ln} has {len(vals)} values, header names {len(names)} columns")
        rows.append(vals)
    arr = np.asarray(rows)
    if arr.shape[0] < 3 or np.any(np.diff(arr[:, 0]) <= 0):
        raise RsgeoError(f"{path}: y (first column, m) must increase strictly")
    cols = {f: arr[:, i] for i, f in enumerate(RSGEO_FIELDS[: arr.shape[1]])}
    if "y_rail" not in cols:
        cols["y_rail"] = np.zeros(arr.shape[0])
    return RsgeoTable(cols, names, comment)


def rsgeo_columns(table: ContactTable, wheel_load: float, E: float = 2.1e11, nu: float = 0.28,
                  min_curvature_ratio: float = 0.02) -> dict:
    """RSGEO columns (one wheel, the left) computed from a railmbs :class:`ContactTable`.

    ``wheel_load`` (N) is the static normal force at which a, b and the penetration are tabulated;
    ``E`` (Pa), ``nu`` (-) the elastic constants. Where the lateral relative curvature B is not
    positive (conformal contact, where Hertz does not apply) it is raised to
    ``min_curvature_ratio * A`` and the row is counted in ``n_conformal``.
    """
    if wheel_load <= 0:
        raise ValueError(f"wheel_load must be positive (N), got {wheel_load}")
    es = effective_modulus(E, nu)
    A, B = table["left_A"], table["left_B"]
    ell, conformal = ellipse_columns(A, B, nu, min_curvature_ratio)
    B = np.maximum(B, min_curvature_ratio * A)
    a, b, pen = scale_coefficients(HertzCoefficients(ell["hz_m"], ell["hz_n"], ell["hz_pen"], float("nan")),
                                   A, B, wheel_load, es)
    c11, c22, c23 = ell["c11"], ell["c22"], ell["c23"]
    n = table.y.size
    return {
        "y": table.y, "normal_force": np.full(n, float(wheel_load)), "delta": table["left_delta"],
        "a": a, "b": b, "a_w": table["left_a_w"], "r": table["left_r"], "c11": c11, "c22": c22,
        "c23": c23, "z_contact": table["left_z_track"], "penetration": pen, "y_rail": table["left_y_track"],
        "n_conformal": int(conformal.sum()),
    }


def write_rsgeo(table: ContactTable, path: str | Path, wheel_load: float, E: float = 2.1e11,
                nu: float = 0.28) -> int:
    """Write ``table`` in the RSGEO layout (left wheel). Returns the number of conformal rows whose
    lateral curvature had to be raised for Hertz (see :func:`rsgeo_columns`)."""
    cols = rsgeo_columns(table, wheel_load, E, nu)
    arr = np.column_stack([cols[f] for f in RSGEO_FIELDS])
    with open(path, "w") as fh:
        fh.write(f"# railmbs contact table, wheel load {wheel_load:g} N, E {E:g} Pa, nu {nu:g}; "
                 f"{table.description.get('wheel_left', '')}/{table.description.get('rail_left', '')}\n")
        fh.write("\t".join(RSGEO_HEADER) + "\n")
        np.savetxt(fh, arr, fmt="%.10e", delimiter=" ")
    return cols["n_conformal"]


def _curvatures_from_ellipse(a: np.ndarray, b: np.ndarray, N: np.ndarray, e_star: float) -> tuple:
    """Relative curvatures A, B (1/m) whose Hertz ellipse under the normal force N (N) has the
    semi-axes a (rolling), b (lateral) (m). The axis ratio fixes B/A (monotone, inverted on a
    logarithmic grid), the size then fixes A + B."""
    ratios = np.geomspace(1e-3, 1e3, 1201)
    h = [hertz_coefficients(1.0, k) for k in ratios]
    log_ab = np.log([c.m / c.n for c in h])  # a/b grows with B/A (the ellipse is long where curvature is small)
    m = np.array([c.m for c in h])
    target = np.log(a / b)
    if np.any(target < log_ab[0]) or np.any(target > log_ab[-1]):
        raise RsgeoError("RSGEO semi-axis ratio a/b outside the Hertz range of B/A in [1e-3, 1e3]")
    k = np.exp(np.interp(target, log_ab, np.log(ratios)))
    mk = np.interp(target, log_ab, m)
    s = 3.0 * N * mk**3 / (4.0 * e_star * a**3)  # A + B
    A = s / (1.0 + k)
    return A, k * A


def rsgeo_contact_table(rs: RsgeoTable, E: float = 2.1e11, nu: float = 0.27, r0: float | None = None,
                        penetration: str = "hertz") -> ContactTable:
    """A :class:`ContactTable` the wheel-rail element can use, from an RSGEO table.

    Per wheel (left at +y, right looked up at -y as in the DTU tools): contact angle, rolling radius
    and the contact point at (y +- a_w, z_c) in the track frame, z_c the tabulated vertical rail
    contact coordinate. The rigid-contact height and roll of the wheelset follow to first order
    from the axle heights above the two contact points, h = z_c + r: the axle passes through both,
    phi = (h_L - h_R)/(a_w,L + a_w,R) and z = h_L - phi a_w,L - r0. The relative curvatures A, B are recovered from the
    tabulated semi-axes a, b at the tabulated normal force with Young's modulus ``E`` (Pa) and
    Poisson ratio ``nu`` (-), so the element's Hertz ellipse reproduces the table at that load and
    scales with N^(1/3) away from it. ``r0`` (m) is the nominal rolling radius the table is
    declared for (default: its radius at y = 0); the nominal spin uses the tabulated radius at
    y = 0 either way.

    ``penetration``: ``"hertz"`` (default): the wheel's approach under the tabulated force is
    Hertz's for the recovered curvatures (the file's penetration column, read as in the module
    docstring, agrees to 1e-3 on 99 % of the rows); ``"column"``: DYTSI's reading (its normal law
    N = N0 (1 + dq / q0)^(3/2) takes q0 from the same row, sheet §3.3), under which the tabulated
    force needs the same row's penetration column as approach: the table gets columns
    ``{side}_approach_scale`` = q0 / Hertz approach (on the published file 0.72-1.44 on the
    tread, median 2.08 at the flange root 8.5-9.5 mm with a peak of 2.96, 1.56 at 9.5-11 mm), so
    the contact stiffness 1.5 N0 / q0 is lower by that factor (higher where it is below 1)."""
    if penetration not in ("hertz", "column"):
        raise ValueError(f"penetration must be 'hertz' or 'column' (DYTSI's reading), got {penetration!r}")
    if not (E > 0):
        raise ValueError(f"E must be positive (Pa), got {E}")
    if not (0 <= nu < 0.5):
        raise ValueError(f"nu must lie in [0, 0.5), got {nu}")
    base = rs.to_contact_table()
    grid = base.y
    e_star = effective_modulus(E, nu)
    r0 = float(base("left_r", 0.0)) if r0 is None else float(r0)
    h = {side: base[f"{side}_z_track"] + base[f"{side}_r"] for side in ("left", "right")}
    span = base["left_a_w"] + base["right_a_w"]
    cols = ["z", "phi"]
    phi = (h["left"] - h["right"]) / span
    data = [h["left"] - phi * base["left_a_w"] - r0, phi]
    for side, sgn in (("left", 1.0), ("right", -1.0)):
        a, b, N = base[f"{side}_a"], base[f"{side}_b"], base[f"{side}_normal_force"]
        A, B = _curvatures_from_ellipse(a, b, N, e_star)
        a_w = base[f"{side}_a_w"]
        fields = {"r": base[f"{side}_r"], "delta": base[f"{side}_delta"], "a_w": a_w,
                  "y_track": grid + sgn * a_w, "z_track": base[f"{side}_z_track"], "A": A, "B": B,
                  "wheel_y": a_w - a_w[grid.size // 2], "a_rsgeo": a, "b_rsgeo": b,
                  "penetration_rsgeo": base[f"{side}_penetration"], "normal_force_rsgeo": N}
        if penetration == "column":
            # the approach the element's Hertz law gives at N (its coefficients, B raised as it does)
            ell, _ = ellipse_columns(A, B, nu)
            Bc = np.maximum(B, 0.02 * A)
            hz = HertzCoefficients(ell["hz_m"], ell["hz_n"], ell["hz_pen"], float("nan"))
            fields["approach_scale"] = base[f"{side}_penetration"] / scale_coefficients(hz, A, Bc, N, e_star)[2]
        for f, v in fields.items():
            cols.append(f"{side}_{f}")
            data.append(v)
    desc = dict(base.description)
    desc.update({"source": "RSGEO file", "E_Pa": E, "nu": nu})
    return ContactTable(grid, np.column_stack(data), tuple(cols), r0, description=desc)
