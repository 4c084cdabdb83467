"""Cooperrider passenger car and the Cooperrider truck alone, after the DYTSI model.

Source of every number: ../shared/vehicles/cooperrider.md, the data sheet of DYTSI's
``CooperriderOrthogonalModel`` (github daniele-bigoni/dytsi, LGPL-3; only the numbers are used).
Section numbers below refer to that sheet. Vehicle frame: x forward, y left, z up, origin on the
track centre line at the top of rail, midway between the bogies; SI units.

Named vehicles (``railmbs critical vehicles/cooperrider.py:truck``):

* ``truck``: one Cooperrider truck under a car body held fixed (sheet §5): frame (y, z, roll, pitch,
  yaw) and two wheelsets (y, z, roll, spin, yaw), 13 coordinates + 2 spins.
* ``car``: the four-axle car, two trucks under a free car body (sheet §0-§2).
* ``wheelset``: one Cooperrider wheelset held by the primary stiffness to a frame moving with the
  vehicle (fast, for trying the tools).
* ``wickens_a``, ``wickens_b``: the elastically restrained conical wheelsets of the closed-form cases
  (../shared/references/closed_forms.md); ``wickens_a_flanged``: case A with a flange stop.

The ``truck`` and the ``car`` are by default **the published model**: Kik's RSGEO table of the
DYTSI code (``table="rsgeo"``) and the code's creep modulus G = E / (2 (1 - nu)) = 1.438e11 Pa
(``G=DYTSI_G``, sheet §3.5), with which the published critical speeds were computed. Named
options give the others: ``table="railmbs"`` our own S1002/UIC60 1:40 table (gauge 1435 mm,
flange-back spacing 1360 mm, two-point elastic contact), whose near-centre contact has a far higher
conicity than the RSGEO table (docs/ARCHITECTURE.md, "The two contact tables"), and
``G=G_PHYSICAL`` the shear modulus E / (2 (1 + nu)) = 8.27e10 Pa (E = 2.1e11 Pa, nu = 0.27). The
``wheelset`` and ``lateral_truck`` keep our table and the physical G (they are for trying the
tools and for the closed-form and independent-solver checks). mu = 0.15 as in the sheet.
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache
from importlib.resources import files

from railmbs import reference
from railmbs.contact import build_contact_table, read_rsgeo, rsgeo_contact_table, wheel_rail_geometry
from railmbs.reference_wheelrail import QuasiStaticWheelRail
from railmbs.vehicle import (
    BogieFrame,
    BumpStop,
    CarBody,
    ConicalContact,
    CreepLawSpec,
    LinearCreep,
    SpringDamper,
    TableContact,
    VehicleSpec,
    Wheelset,
    bogie_subsystem,
    restrained_wheelset,
    two_axle_bogie,
)

E_STEEL = 2.1e11  # Pa, sheet §3.5
NU = 0.27  # sheet §3.5
G_PHYSICAL = E_STEEL / (2 * (1 + NU))  # 8.2677e10 Pa
DYTSI_G = E_STEEL / (2 * (1 - NU))  # 1.43836e11 Pa, what the DYTSI code computes (sheet §3.5, §6.3)
MU = 0.15  # sheet §3.5
G_ACC = 9.81

# §0 geometry
R0 = 0.425  # wheelset centre height (m)
H1 = 0.0762  # frame CoM above the wheelset centre (m)
H2 = 1.5584  # car-body CoM above the frame CoM (m)
U1 = 7.5  # half distance between bogie centres (m)
U2 = 1.074  # half wheelbase (m)
X1 = 0.349  # x of the frame end of the primary longitudinal springs (m)
S1 = 0.62  # half spacing of primary vertical/longitudinal springs (m)
A_LAT = 0.75  # wheelset end of the primary lateral spring (m)
L1 = L2 = L3 = 0.30  # lateral chain lengths (m)
V1, V2, V3, V4 = 0.6488, 0.30, 0.30, 0.3096  # vertical stack (m)
S2 = 0.6584  # height of the secondary lateral spring above the frame CoM (m)
S3 = 0.68  # half spacing of the secondary vertical springs (m)
S4 = 0.759  # length of the secondary longitudinal ("yaw") springs (m)
K1, K2, K3, K4, K5, K6 = 1_823_000.0, 3_646_000.0, 3_646_000.0, 182_300.0, 333_300.0, 903_350.0  # N/m
D1, D2, D3, D4, D5, D6 = 20_000.0, 29_200.0, 0.0, 0.0, 0.0, 166_669.0  # N s/m

# §1 bodies
M_CAR, I_CAR = 44_388.0, (2.80e5, 5.0e5, 5.0e5)
M_FRAME, I_FRAME = 2_918.9, (6_780.0, 6_780.0, 6_780.0)
M_WS, I_WS = 1_022.0, (678.0, 80.0, 678.0)

Z_FRAME = R0 + H1  # 0.5012 m
Z_CAR = R0 + H1 + H2  # 2.0596 m

# §2.3 preloads
F_SEC = M_CAR * G_ACC / 4  # 108 861.6 N per secondary vertical spring
F_PRIM = (M_CAR + 2 * M_FRAME) * G_ACC / 8  # 61 589.4 N per primary vertical spring


CONTACT_DAMPING = 1.0e5  # N s/m per wheel, viscous normal damping of elastic contact (estimate, not in the sheet)
FADE = 0.5  # m/m, fade rate of second contact points (TableContact.fade)


@lru_cache(maxsize=2)
def rsgeo_table(nu: float = NU, penetration: str = "hertz"):
    """Kik's RSGEO table of S1002 on UIC60 1:40 shipped with DYTSI (sheet §3.2), the table of the
    published model. Its flange contact starts near 7.9 mm, against 6.3 mm for our geometry at
    gauge 1435 mm and flange-back spacing 1360 mm. ``penetration``: see
    :func:`railmbs.contact.rsgeo_contact_table` (``"column"``: DYTSI's normal stiffness)."""
    path = files("railmbs.contact") / "data" / "rsgeo_s1002_uic60_1in40_dytsi.dat"
    return rsgeo_contact_table(read_rsgeo(path), E=E_STEEL, nu=nu, r0=R0, penetration=penetration)


FLANGE_BACK = 1.360  # m, flange-back spacing (nominal distance between the wheels' inner faces)


@lru_cache(maxsize=4)
def contact_table(dy: float = 1e-5, y_max: float = 0.015, flange_back_spacing: float = FLANGE_BACK):
    """S1002 on UIC60 inclined 1:40, gauge 1435 mm, flange-back spacing ``flange_back_spacing`` (m,
    default 1360 mm), r0 = 0.425 m (§3.2)."""
    geo = wheel_rail_geometry("s1002", "uic60", rail_inclination=1 / 40, gauge=1.435,
                              flange_back_spacing=flange_back_spacing, r0=R0)
    return build_contact_table(geo, y_max=y_max, dy=dy)


def _creep(law: str, G: float, nu: float, mu: float) -> CreepLawSpec:
    return CreepLawSpec(law=law, G=G, nu=nu, mu=mu)


GYROSCOPIC = {"physical": None, "dytsi": I_WS[1] - I_WS[2]}  # kg m^2, Wheelset.gyroscopic_inertia (§3.1)


def _gyroscopic_inertia(gyroscopic: str) -> float | None:
    if gyroscopic not in GYROSCOPIC:
        raise ValueError(f"gyroscopic must be 'physical' (couple Iy Omega = 80 kg m^2 times Omega) or 'dytsi' "
                         f"(the code's (Iy - Iz) Omega = -598 kg m^2 times Omega, sheet §3.1), got {gyroscopic!r}")
    return GYROSCOPIC[gyroscopic]


ROLL_MOMENT = {"physical": "contact", "dytsi": "axle"}  # TableContact.roll_lever of the builders' roll_moment


def _roll_lever(roll_moment: str) -> str:
    if roll_moment not in ROLL_MOMENT:
        raise ValueError(f"roll_moment must be 'physical' (lateral contact forces at the contact points) or 'dytsi' "
                         f"(at axle height: the code's roll moment without r F_y, sheet §3.6), got {roll_moment!r}")
    return ROLL_MOMENT[roll_moment]


def _truck_elements(tag: str, x_frame: float, upper: str, d_vertical: float = D4, gyroscopic: str = "physical",
                    uq: tuple = (K1, K2, D6)):
    """Frame, wheelsets, primary elements (§2.1) and secondary elements (§2.2) of one truck.

    ``upper`` is the car body's name, or ``"ground"`` for a car body held fixed; ``d_vertical``
    (N s/m): each primary vertical damper (the sheet's D4 = 0); ``gyroscopic``: see :func:`truck`;
    ``uq``: (K1 N/m, K2 N/m, D6 N s/m), see :func:`truck`."""
    gyro = _gyroscopic_inertia(gyroscopic)
    k1, k2, d6 = uq
    for name, value, unit in (("primary_lateral_stiffness", k1, "N/m"), ("primary_longitudinal_stiffness", k2, "N/m"),
                              ("yaw_damping", d6, "N s/m")):
        if not value >= 0:
            raise ValueError(f"{name} must be zero or positive ({unit}), got {value}")
    if d_vertical < 0:
        raise ValueError(f"primary_vertical_damping must be zero or positive (N s/m), got {d_vertical}")
    frame = BogieFrame(f"{tag} frame", M_FRAME, I_FRAME, (x_frame, 0.0, Z_FRAME),
                       free=("y", "z", "roll", "pitch", "yaw"))
    proto = Wheelset("wheelset", M_WS, I_WS, (0.0, 0.0, R0), free=("y", "z", "roll", "pitch", "yaw"), r0=R0,
                     gyroscopic_inertia=gyro)

    def primary(ws, side, s):
        xw = ws.position[0]
        sigma = 1.0 if xw > x_frame else -1.0
        return [
            SpringDamper(f"{ws.name} primary lateral {side}", ws.name, frame.name, (xw, s * A_LAT, R0),
                         (xw, s * (A_LAT + L1), R0), stiffness=(0.0, k1, 0.0), damping=(0.0, D5, 0.0)),
            SpringDamper(f"{ws.name} primary vertical {side}", ws.name, frame.name, (xw, s * S1, R0),
                         (xw, s * S1, Z_FRAME + V1), stiffness=(0.0, 0.0, K3), damping=(0.0, 0.0, d_vertical),
                         preload=(0.0, 0.0, F_PRIM)),
            SpringDamper(f"{ws.name} primary longitudinal {side}", ws.name, frame.name, (xw, s * S1, R0),
                         (x_frame + sigma * X1, s * S1, R0), stiffness=(k2, 0.0, 0.0), damping=(D3, 0.0, 0.0)),
        ]

    def secondary(side, s):
        z_lat = Z_FRAME + S2  # 1.1596 m
        return [
            SpringDamper(f"{tag} secondary lateral {side}", frame.name, upper, (x_frame, s * (A_LAT + L1 + L2), z_lat),
                         (x_frame, s * (A_LAT + L1 + L2 + L3), z_lat), stiffness=(0.0, K4, 0.0),
                         damping=(0.0, D2, 0.0)),
            SpringDamper(f"{tag} secondary vertical {side}", frame.name, upper, (x_frame, s * S3, Z_FRAME + V1 + V2),
                         (x_frame, s * S3, Z_CAR - V4), stiffness=(0.0, 0.0, K5), damping=(0.0, 0.0, D1),
                         preload=(0.0, 0.0, F_SEC)),
            SpringDamper(f"{tag} secondary longitudinal {side}", frame.name, upper,
                         (x_frame, s * (A_LAT + L1 + L2 + L3 / 2), Z_FRAME),
                         (x_frame + (1 if x_frame >= 0 else -1) * S4, s * (A_LAT + L1 + L2 + L3 / 2), Z_FRAME),
                         stiffness=(K6, 0.0, 0.0), damping=(d6, 0.0, 0.0)),
        ]

    wheelsets, elements = bogie_subsystem(proto, U2, x_frame, f"{tag} {{}} wheelset", per_wheel=primary,
                                          per_side=secondary)
    return frame, wheelsets, elements


def _table(table: str, table_dy: float, nu: float, smoothing: float = 0.0, penetration: str = "hertz",
           flange_back_spacing: float = FLANGE_BACK):
    if penetration != "hertz" and table != "rsgeo":
        raise ValueError(f"penetration = {penetration!r} reads the RSGEO file's penetration column; it needs "
                         f"table='rsgeo'")
    if flange_back_spacing != FLANGE_BACK and table != "railmbs":
        raise ValueError("flange_back_spacing (m) sets our own table's geometry; it needs table='railmbs'")
    if table == "railmbs":
        return contact_table(table_dy, flange_back_spacing=flange_back_spacing).smoothed(smoothing)
    if table == "rsgeo":
        return rsgeo_table(nu, penetration).smoothed(smoothing)
    raise ValueError(f"table must be 'railmbs' (our S1002/UIC60 1:40 geometry) or 'rsgeo' (DYTSI's RSGEO file), "
                     f"got {table!r}")


def truck(law: str = "she", G: float = DYTSI_G, nu: float = NU, mu: float = MU, table_dy: float = 1e-5,
          normal: str = "elastic", two_point: bool = True, table: str = "rsgeo",
          primary_vertical_damping: float = D4, smoothing: float = 0.0, penetration: str = "hertz",
          contact_damping: float = CONTACT_DAMPING, fade: float = FADE, gyroscopic: str = "physical",
          flange_back_spacing: float = FLANGE_BACK, primary_lateral_stiffness: float = K1,
          primary_longitudinal_stiffness: float = K2, yaw_damping: float = D6,
          interpolation: str = "pchip", roll_moment: str = "physical") -> VehicleSpec:
    """The Cooperrider truck alone under a car body held fixed (sheet §5); frame centre at x = 0.

    Defaults: the published model (the RSGEO table, single-point contact, and the code's
    G = 1.438e11 Pa; see the module docstring). ``table="railmbs"``: our S1002/UIC60 1:40 table
    (``table_dy`` m row spacing, ``two_point`` elastic second contact points, ``fade``,
    ``flange_back_spacing``); ``G`` (Pa): creep modulus, ``G_PHYSICAL`` for the shear modulus.
    ``primary_vertical_damping`` (N s/m, each of the four primary vertical dampers; the sheet has
    none): the published model added pitch dampers of unknown size; without them the frame's
    pitch/bounce mode (7.9 Hz) is damped only through the contact.
    ``smoothing`` (m): standard deviation of a Gaussian smoothing of the table along y
    (:meth:`~railmbs.contact.ContactTable.smoothed`), which makes the single-point RSGEO table's
    contact-point jumps continuous for the periodic-orbit method. ``penetration="column"`` (with
    ``table="rsgeo"``): DYTSI's normal stiffness, which reads the file's penetration column at the
    same row (sheet §3.3); that column is the other wheel's vertical approach, so DYTSI's contact is
    softer than Hertz's for the tabulated ellipse by a median factor 2.08 at the flange root
    (8.5-9.5 mm) and by 0.72-1.44 on the tread. ``contact_damping`` (N s/m per wheel): the viscous
    normal damping of elastic contact (:class:`~railmbs.vehicle.TableContact`); the sheet's
    normal law has none (§3.3). ``fade`` (m/m): how fast a second contact point our two-point table
    loses fades out (:class:`~railmbs.vehicle.TableContact`); a regularisation, and results that
    depend on it are model uncertainty (docs/ARCHITECTURE.md). ``gyroscopic``: the wheelsets'
    gyroscopic couple of the nominal spin Omega; ``"physical"`` (default) +Iy Omega psidot in roll and
    -Iy Omega phidot in yaw (Iy = 80 kg m^2), ``"dytsi"`` the code's (Iy - Iz) Omega psidot and
    (Ix - Iy) Omega phidot (sheet §3.1, §6 item 5), i.e. -598 kg m^2 in place of Iy.
    ``flange_back_spacing`` (m, ``table="railmbs"`` only): our table's wheelset; 1.355 m gives the
    flangeway clearance the RSGEO table behaves like (docs/ARCHITECTURE.md, the two tables).
    ``primary_lateral_stiffness`` (N/m, each of the 4 primary lateral springs, sheet K1),
    ``primary_longitudinal_stiffness`` (N/m, each of the 4 primary longitudinal springs, K2) and
    ``yaw_damping`` (N s/m, each of the 2 secondary longitudinal dampers that act as yaw dampers, D6):
    the suspension parameters of the UQ studies. ``interpolation``: between the table's rows,
    ``"pchip"`` (C1, the default) or ``"spline"`` (C2 between the columns' jumps;
    :class:`~railmbs.vehicle.TableContact`). ``roll_moment``: ``"physical"`` (default) the lateral
    contact forces act at the contact points; ``"dytsi"`` at axle height, as the code writes the
    wheelset's roll moment (no r F_y; sheet §3.6, §6 item 5; ``TableContact.roll_lever="axle"``)."""
    frame, wheelsets, elements = _truck_elements("truck", 0.0, "ground", primary_vertical_damping, gyroscopic,
                                                 (primary_lateral_stiffness, primary_longitudinal_stiffness,
                                                  yaw_damping))
    contact = TableContact(_table(table, table_dy, nu, smoothing, penetration, flange_back_spacing), E=E_STEEL, nu=nu,
                           two_point=two_point, damping=contact_damping, fade=fade, interpolation=interpolation,
                           roll_lever=_roll_lever(roll_moment))
    wheel_load = (2 * F_PRIM + M_WS * G_ACC) / 2  # 66 602.3 N (§2.3)
    return VehicleSpec("Cooperrider truck", (frame, *wheelsets), tuple(elements), contact, _creep(law, G, nu, mu),
                       normal=normal, wheel_load=wheel_load)


def car(law: str = "she", G: float = DYTSI_G, nu: float = NU, mu: float = MU, table_dy: float = 1e-5,
        normal: str = "elastic", table: str = "rsgeo", smoothing: float = 0.0,
        penetration: str = "hertz", contact_damping: float = CONTACT_DAMPING, fade: float = FADE,
        gyroscopic: str = "physical", body_pitch_inertia: float = I_CAR[1], body: str = "free",
        flange_back_spacing: float = FLANGE_BACK, interpolation: str = "pchip",
        roll_moment: str = "physical") -> VehicleSpec:
    """The four-axle Cooperrider car: car body on two trucks at x = +-7.5 m.

    Defaults: the published model, as for :func:`truck` (``table``, ``G`` Pa, ``table_dy`` m); ``smoothing``
    (m), ``penetration``, ``contact_damping`` (N s/m), ``fade`` (m/m), ``gyroscopic``,
    ``flange_back_spacing`` (m), ``interpolation``, ``roll_moment`` as for :func:`truck`.
    ``body_pitch_inertia`` (kg m^2): the car body's Iy; the sheet's 5.0e5, while DYTSI's code divides
    the body's pitch moment by Ix = 2.80e5 (sheet §1, §6 item 2).
    ``body="held"`` holds the car body at its nominal position: the two trucks are then two copies
    of :func:`truck` (a reduction the model must pass)."""
    if body not in ("free", "held"):
        raise ValueError(f"body must be 'free' or 'held', got {body!r}")
    inertia = (I_CAR[0], body_pitch_inertia, I_CAR[2])
    free = ("y", "z", "roll", "pitch", "yaw") if body == "free" else ()
    carbody = CarBody("car body", M_CAR, inertia, (0.0, 0.0, Z_CAR), free=free)
    f1, w1, e1 = _truck_elements("leading", U1, carbody.name, gyroscopic=gyroscopic)
    f2, w2, e2 = _truck_elements("trailing", -U1, carbody.name, gyroscopic=gyroscopic)
    contact = TableContact(_table(table, table_dy, nu, smoothing, penetration, flange_back_spacing), E=E_STEEL,
                           nu=nu, damping=contact_damping, fade=fade, interpolation=interpolation,
                           roll_lever=_roll_lever(roll_moment))
    return VehicleSpec("Cooperrider car", (carbody, f1, *w1, f2, *w2), tuple(e1 + e2), contact, _creep(law, G, nu, mu),
                       normal=normal)


def wheelset(law: str = "she", G: float = G_PHYSICAL, nu: float = NU, mu: float = MU, table_dy: float = 2e-5,
             normal: str = "kinematic", table: str = "railmbs", smoothing: float = 0.0,
             interpolation: str = "pchip") -> VehicleSpec:
    """One Cooperrider wheelset (y, yaw, spin) on a frame moving with the vehicle, held by the primary
    lateral (2 k1) and yaw (2 k2 s1^2) stiffnesses of §2.4; static wheel load of §2.3. A fast model
    for trying the critical-speed tools. ``table``, ``smoothing`` (m), ``interpolation`` as for :func:`truck`."""
    ws = Wheelset("wheelset", M_WS, I_WS, (0.0, 0.0, R0), free=("y", "yaw", "pitch"), r0=R0)
    contact = TableContact(_table(table, table_dy, nu, smoothing), E=E_STEEL, nu=nu, interpolation=interpolation)
    return restrained_wheelset(ws, contact, _creep(law, G, nu, mu), ky=2 * K1, kpsi=2 * K2 * S1**2, normal=normal,
                               wheel_load=(2 * F_PRIM + M_WS * G_ACC) / 2, name="Cooperrider wheelset")


SEC_LATERAL = (2 * K4, 2 * D2)  # 364 600 N/m, 58 400 N s/m (§5)
SEC_YAW = (2 * K6 * 1.5**2, 2 * D6 * 1.5**2)  # 4 065 075 N m/rad, 750 010.5 N m s/rad (§5)


def lateral_truck(law: str = "she", G: float = G_PHYSICAL, nu: float = NU, mu: float = MU, table_dy: float = 2e-5,
                  table: str = "railmbs", spin: bool = False) -> VehicleSpec:
    """A lateral/yaw reduction of the truck (§5 notes it; DYTSI does not make it): wheelsets and
    frame free in y and yaw only (``spin=True``: the wheelsets' spin too; else it is held at the nominal
    rolling speed), quasi-static contact with
    the full truck's wheel load (66 602.3 N); primary lateral 2 K1 and yaw 2 K2 s1^2 per axle,
    secondary lateral and yaw to the held car body. The equations of
    :func:`railmbs.reference.bogie_rhs` with :func:`lateral_truck_data`: the numpy cross-check of the
    nonlinear engine and the baseline of the engine benchmark."""
    ws = Wheelset("wheelset", M_WS, I_WS, (0.0, 0.0, R0), free=("y", "yaw", "pitch") if spin else ("y", "yaw"), r0=R0)
    fr = BogieFrame("frame", M_FRAME, I_FRAME, (0.0, 0.0, Z_FRAME), free=("y", "yaw"))
    sec = (SpringDamper("secondary", "ground", "frame", (0.0, 0.0, Z_FRAME), stiffness=(0.0, SEC_LATERAL[0], 0.0),
                        damping=(0.0, SEC_LATERAL[1], 0.0), rot_stiffness=(0.0, 0.0, SEC_YAW[0]),
                        rot_damping=(0.0, 0.0, SEC_YAW[1])),)
    contact = TableContact(_table(table, table_dy, nu), E=E_STEEL, nu=nu, two_point=False)
    return two_axle_bogie(ws, fr, U2, contact, _creep(law, G, nu, mu), primary_half_spacing=S1,
                          primary_stiffness=(K2, K1, 0.0), secondary=sec, normal="kinematic",
                          wheel_load=(2 * F_PRIM + M_WS * G_ACC) / 2, name="Cooperrider lateral truck")


def lateral_truck_data() -> reference.BogieData:
    """The suspension of :func:`lateral_truck` for :func:`railmbs.reference.bogie_rhs` (the creep
    entries of the wheelset data are unused there)."""
    w = reference.ConicalWheelsetData(M_WS, I_WS[2], 0.0, 0.0, A_LAT, R0, 0.0)
    return reference.BogieData(w, U2, M_FRAME, I_FRAME[2], ky1=2 * K1, kpsi1=2 * K2 * S1**2, ky2=SEC_LATERAL[0],
                               kpsi2=SEC_YAW[0], cy2=SEC_LATERAL[1], cpsi2=SEC_YAW[1])


def lateral_truck_wheel_rail(law: str = "she", G: float = G_PHYSICAL, nu: float = NU, mu: float = MU,
                             table_dy: float = 2e-5, table: str = "railmbs"):
    """The wheel-rail forces of :func:`lateral_truck` (same parameters) by the independent reference
    :class:`railmbs.reference_wheelrail.QuasiStaticWheelRail`, which shares no force code with the
    engine: both wheelsets' ``contact`` callable for :func:`railmbs.reference.bogie_rhs` is
    ``lambda i, *state: ref.forces(V, *state)``."""
    return QuasiStaticWheelRail(_table(table, table_dy, nu), (2 * F_PRIM + M_WS * G_ACC) / 2, E_STEEL, nu, G, mu, law,
                                spin_inertia=I_WS[1])


def wickens_a(ky: float = 1.0e6, kpsi: float = 1.0e6) -> VehicleSpec:
    """Closed-form case A: m 1500 kg, I 800 kg m^2, f11 = f22 = 1e7 N, l0 0.75 m, r0 0.45 m, lambda 0.15,
    k_y = k_psi = 1e6 (``ky`` N/m, ``kpsi`` N m/rad); V_c = 46.271 m/s."""
    ws = Wheelset("wheelset", 1500.0, (800.0, 100.0, 800.0), (0.0, 0.0, 0.45), free=("y", "yaw"), r0=0.45)
    return restrained_wheelset(ws, ConicalContact(0.15, 0.75), LinearCreep(1.0e7, 1.0e7), ky=ky, kpsi=kpsi,
                               name="Wickens case A")


def wickens_b(ky: float = 3.646e6, kpsi: float = 5.906e6) -> VehicleSpec:
    """Closed-form case B (the Cooperrider wheelset data, ``ky`` N/m, ``kpsi`` N m/rad): V_c = 215.93 m/s."""
    ws = Wheelset("wheelset", 1022.0, (678.0, 80.0, 678.0), (0.0, 0.0, 0.4572), free=("y", "yaw"), r0=0.4572)
    return restrained_wheelset(ws, ConicalContact(0.05, 0.7163), LinearCreep(1.2105e7, 1.0893e7), ky=ky,
                               kpsi=kpsi, name="Wickens case B")


def wickens_a_flanged(clearance: float = 9.1e-3, stiffness: float = 14.6e6, smoothing: float = 0.0,
                      ky: float = 1.0e6, kpsi: float = 1.0e6) -> VehicleSpec:
    """Case A with a flange: a lateral stop of ``stiffness`` (N/m) beyond ``clearance`` (m); the
    defaults are the classic Cooperrider flange values. Linear inside the flangeway, so nothing keeps
    an oscillation alive below V_c: its nonlinear critical speed is V_c = 46.271 m/s too.
    ``smoothing`` (m): a smooth stop (see :class:`BumpStop`), no longer linear inside the flangeway.
    ``ky``, ``kpsi``: as :func:`wickens_a`."""
    veh = wickens_a(ky, kpsi)
    ws = veh.bodies[0]
    flange = BumpStop("flange", "ground", ws.name, ws.position, "y", clearance=clearance, stiffness=stiffness,
                      smoothing=smoothing)
    return replace(veh, name="Wickens case A with flange", suspensions=veh.suspensions + (flange,))


VEHICLES = {"truck": truck, "car": car, "lateral_truck": lateral_truck, "wheelset": wheelset, "wickens_a": wickens_a,
            "wickens_b": wickens_b,
            "wickens_a_flanged": wickens_a_flanged}
