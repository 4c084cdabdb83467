"""Representative freight vehicles: a Y25-type bogie and a two-axle wagon.

No complete public parameter set exists for either class (../shared/vehicles/freight.md, "the sheet"
below). Every value is taken from the sheet (its section is named) or is an *estimate* whose
reasoning is given. These are representative models of their classes, not models of a particular
vehicle: their critical speeds say how such a design behaves, not what a given wagon does.

Contact: S1002 on UIC60 inclined 1:40, gauge 1435 mm, flange-back spacing 1360 mm, r0 = 0.46 m (the
sheet's 920 mm wheels), elastic two-point normal contact and Shen-Hedrick-Elkins creep with the
constants of the other library vehicles (E 2.1e11 Pa, nu 0.27, mu 0.15), so classes compare under
one contact model.

Named vehicles (``railmbs critical freight:y25_bogie``):

* ``y25_bogie``: a Y25-type bogie under a held wagon body, primary suspension with Lenoir-type
  friction proportional to the spring load (``friction=False``: the sheet's equivalent viscous
  dampers instead), ``lock_yaw=True`` for wheelsets that cannot yaw in the frame (the 25TN model's
  constraint), ``laden`` or tare;
* ``two_axle_wagon``: a body directly on two wheelsets (the five-objects topology) with UIC
  double-link suspension as load-proportional pendulum stiffness, ``laden`` or tare.

Provenance of ``y25_bogie``:

=================================  ======================  =========================================
quantity                           value                   source
=================================  ======================  =========================================
wheelbase                          1.80 m                  sheet, Y25
wheel radius r0                    0.46 m                  sheet, Y25 (diameter 920 mm)
bogie frame mass                   1 600 kg                sheet, Y25
wheelset + 2 axle boxes            1 400 + 2 x 100 kg      sheet, Y25 (boxes move with the wheelset
                                                           but do not spin)
frame inertia Ix, Iy, Iz           555, 855, 1 367 kg m^2  *estimate*: uniform box 2.5 x 2.0 x 0.4 m
wheelset inertia Ix, Iy, Iz        700, 80, 700 kg m^2     *estimate*: two 350 kg wheels of 0.46 m
                                                           at +-0.75 m and a 700 kg, 2.2 m axle
frame CoM height                   0.60 m                  *estimate*
axle load laden / tare             22.5 t / 6.25 t         sheet (22.5 t); tare *estimate*: a 25 t
                                                           Eanos-type four-axle wagon
primary vertical stiffness         2 280 / 1 017 kN/m      sheet, Y25 (laden / empty), taken per
                                                           axle box (static deflection 45 / 22 mm)
primary vertical equivalent        123.3 / 7 kN s/m        sheet, Y25 (laden / empty), per axle box;
damping                                                    used with ``friction=False``
primary longitudinal, lateral      5 000 / 1 140 kN/m      *estimate*: longitudinal guidance by the
stiffness per box (laden)                                  axle-box guides (stiff); lateral: coil
                                                           shear at half the vertical stiffness
Lenoir friction coefficient        0.06                    *estimate*: the friction force 0.06 x
                                                           spring load (6.2 kN laden) equals the
                                                           sheet's laden equivalent damping 123.3
                                                           kN s/m at 2 mm and 5 Hz (4F/(pi w A));
                                                           acts on vertical and lateral motion
centre bowl (frame to held body)   rigid but in yaw; yaw   *estimate*: the frame turns in yaw only,
                                   damping 50 kN m s/rad   the side bearers' friction as an
                                                           equivalent viscous yaw damping
wheelset yaw lock (``lock_yaw``)   1e9 N m/rad             *estimate*: a stiff yaw spring (penalty)
                                                           in place of the 25TN model's constraint
=================================  ======================  =========================================

Provenance of ``two_axle_wagon``:

=================================  ======================  =========================================
quantity                           value                   source
=================================  ======================  =========================================
wheelbase                          9.0 m                   sheet, two-axle wagons (typical European)
axle load laden / tare             22.5 t / 6.0 t          sheet (UIC 22.5 t); tare *estimate*
                                                           (12 t two-axle wagon)
wheelset                           1 400 kg, r0 0.46 m     sheet, Y25 wheelset (estimate here)
body CoM height laden / tare       1.6 / 1.1 m             *estimate*
body inertia                       uniform box 12 x 2.8 x  *estimate*: length over buffers ~ 13 m
                                   2.0 m (laden) / 1.0 m
vertical leaf spring per wheel     1 600 / 500 kN/m        *estimate*: two-stage leaf springs
                                   laden / tare            (static deflection 63 / 22 mm)
leaf-spring friction               0.05 x spring load      *estimate*: inter-leaf friction, vertical
double-link lateral and            W / l, l = 0.1 m        sheet (pendulum relation k = W / l);
longitudinal stiffness                                     link length *estimate*; W the spring load
link friction, lateral and        0.05 x spring load      *estimate*: friction in the link pins and
longitudinal                                               shackles (5 kN laden: an equivalent
                                                           viscous damping of ~130 kN s/m at 1.5 Hz
                                                           and 5 mm, 4F/(pi w A))
lateral, longitudinal damping      5 kN s/m per wheel      *estimate*: a small viscous part
=================================  ======================  =========================================
"""

from __future__ import annotations

from railmbs.vehicles.manchester import CONTACT_DAMPING, FADE, G_SHEAR, MU, NU, table_contact

from railmbs.vehicle import (
    BogieFrame,
    CarBody,
    CreepLawSpec,
    LoadProportionalFriction,
    SpringDamper,
    VehicleSpec,
    Wheelset,
    bogie_subsystem,
)

G_ACC = 9.81
R0 = 0.46
AXLE_LOAD_LADEN = 22_500.0  # kg
M_WS, M_BOX, I_WS = 1_400.0, 100.0, (700.0, 80.0, 700.0)

# Y25
Y25_HALF_WHEELBASE = 0.90
M_FRAME, I_FRAME, Z_FRAME = 1_600.0, (555.0, 855.0, 1_367.0), 0.60
Y25_TARE_AXLE_LOAD = 6_250.0  # kg
Y25_KZ = {True: 2_280e3, False: 1_017e3}  # N/m per axle box, laden / empty
Y25_CZ = {True: 123.3e3, False: 7e3}  # N s/m per axle box, laden / empty
Y25_KX = 5_000e3  # N/m per axle box
LENOIR = 0.06
PIVOT_CYAW = 50e3  # N m s/rad
YAW_LOCK = 1e9  # N m/rad
PRIMARY_SPACING = 1.0  # m, spring sets over the axle boxes at +-1.0 m (estimate: usual journal spacing 2.0 m)

# two-axle wagon
WAGON_HALF_WHEELBASE = 4.5
WAGON_TARE_AXLE_LOAD = 6_000.0  # kg
LEAF_KZ = {True: 1_600e3, False: 500e3}
LEAF_FRICTION = 0.05
LINK_FRICTION = 0.05
LINK_LENGTH = 0.1
WAGON_C = 5e3
WAGON_SPACING = 1.0  # m, spring half spacing (estimate)


def _box(mass: float, a: float, b: float, c: float) -> tuple[float, float, float]:
    """Inertia (kg m^2) of a uniform box of length a (x), width b (y), height c (z), in m."""
    return (mass * (b * b + c * c) / 12, mass * (a * a + c * c) / 12, mass * (a * a + b * b) / 12)


def y25_bogie(laden: bool = True, friction: bool = True, lock_yaw: bool = False, lenoir: float = LENOIR,
              law: str = "she", mu: float = MU, table_dy: float = 1e-5, contact_damping: float = CONTACT_DAMPING,
              fade: float = FADE) -> VehicleSpec:
    """A representative Y25-type freight bogie under a held wagon body (laden or tare).

    ``friction``: Lenoir-type friction (``lenoir`` (-) times the spring load, on vertical and lateral
    axle-box motion) or, if False, the sheet's equivalent viscous vertical dampers; ``lock_yaw``: the
    wheelsets cannot yaw in the frame (a 1e9 N m/rad penalty spring, 100 times the primary's yaw
    stiffness); ``mu`` (-) adhesion; ``table_dy`` (m); ``contact_damping`` (N s/m per wheel);
    ``fade`` (m/m)."""
    if lenoir < 0:
        raise ValueError(f"lenoir (friction force per spring load) must be zero or positive (-), got {lenoir}")
    axle = AXLE_LOAD_LADEN if laden else Y25_TARE_AXLE_LOAD
    m_ws = M_WS + 2 * M_BOX
    body_share = 2 * axle - 2 * m_ws - M_FRAME  # kg carried by the pivot
    f_box = (body_share + M_FRAME) * G_ACC / 4  # N per axle box
    kz, cz = Y25_KZ[laden], Y25_CZ[laden]
    # the held body sits on the frame's centre bowl: with it held, the frame can only turn in yaw
    frame = BogieFrame("y25 frame", M_FRAME, I_FRAME, (0.0, 0.0, Z_FRAME), free=("yaw",))
    proto = Wheelset("wheelset", m_ws, I_WS, (0.0, 0.0, R0), free=("y", "z", "roll", "pitch", "yaw"), r0=R0)

    def primary(ws, side, s):
        p = (ws.position[0], s * PRIMARY_SPACING, R0)
        out = [SpringDamper(f"{ws.name} primary {side}", ws.name, frame.name, p, stiffness=(Y25_KX, 0.5 * kz, kz),
                            damping=(0.0, 0.0, 0.0 if friction else cz), preload=(0.0, 0.0, f_box))]
        if friction:
            out += [LoadProportionalFriction(f"{ws.name} Lenoir {axis} {side}", ws.name, frame.name, p, axis, lenoir,
                                             f_box, kz) for axis in ("z", "y")]
        return out

    def yaw_lock(ws):
        return [SpringDamper(f"{ws.name} yaw lock", ws.name, frame.name, (ws.position[0], 0.0, R0),
                             rot_stiffness=(0.0, 0.0, YAW_LOCK))] if lock_yaw else []

    wheelsets, elements = bogie_subsystem(proto, Y25_HALF_WHEELBASE, 0.0, "y25 {} wheelset", per_wheel=primary,
                                          per_wheelset=yaw_lock)
    elements.append(SpringDamper("y25 side bearers", "ground", frame.name, (0.0, 0.0, Z_FRAME),
                                 rot_damping=(0.0, 0.0, PIVOT_CYAW)))
    wheel_load = 2 * axle * G_ACC / 4
    state = "laden" if laden else "tare"
    return VehicleSpec(f"Y25 bogie ({state}{', yaw locked' if lock_yaw else ''})", (frame, *wheelsets),
                       tuple(elements), table_contact(table_dy, NU, contact_damping, fade),
                       CreepLawSpec(law=law, G=G_SHEAR, nu=NU, mu=mu), normal="elastic", wheel_load=wheel_load)


def two_axle_wagon(laden: bool = True, link_length: float = LINK_LENGTH, leaf_friction: float = LEAF_FRICTION,
                   link_friction: float = LINK_FRICTION, law: str = "she", mu: float = MU, table_dy: float = 1e-5,
                   contact_damping: float = CONTACT_DAMPING, fade: float = FADE) -> VehicleSpec:
    """A representative two-axle freight wagon (laden or tare): body directly on two wheelsets 9 m
    apart through UIC double-link suspension.

    ``link_length`` (m): the pendulum length of the links (lateral and longitudinal stiffness = spring
    load / link_length); ``leaf_friction`` (-): vertical leaf-spring friction per spring load;
    ``link_friction`` (-): the links' lateral and longitudinal friction per spring load; ``mu``
    (-); ``table_dy`` (m); ``contact_damping`` (N s/m per wheel); ``fade`` (m/m)."""
    if not link_length > 0:
        raise ValueError(f"link_length must be positive (m), got {link_length}")
    for name, value in (("leaf_friction", leaf_friction), ("link_friction", link_friction)):
        if value < 0:
            raise ValueError(f"{name} must be zero or positive (-), got {value}")
    axle = AXLE_LOAD_LADEN if laden else WAGON_TARE_AXLE_LOAD
    m_body = 2 * axle - 2 * M_WS
    h_body, h_load = (1.6, 2.0) if laden else (1.1, 1.0)
    body = CarBody("wagon body", m_body, _box(m_body, 12.0, 2.8, h_load), (0.0, 0.0, h_body),
                   free=("y", "z", "roll", "pitch", "yaw"))
    w_spring = m_body * G_ACC / 4  # N per spring
    k_link = w_spring / link_length
    kz = LEAF_KZ[laden]
    proto = Wheelset("wheelset", M_WS, I_WS, (0.0, 0.0, R0), free=("y", "z", "roll", "pitch", "yaw"), r0=R0)

    def suspension(ws, side, s):
        p = (ws.position[0], s * WAGON_SPACING, R0)
        out = [SpringDamper(f"{ws.name} suspension {side}", ws.name, body.name, p, stiffness=(k_link, k_link, kz),
                            damping=(WAGON_C, WAGON_C, 0.0), preload=(0.0, 0.0, w_spring))]
        return out + [LoadProportionalFriction(f"{ws.name} friction {axis} {side}", ws.name, body.name, p, axis, coef,
                                               w_spring, kz)
                      for axis, coef in (("z", leaf_friction), ("y", link_friction), ("x", link_friction)) if coef]

    wheelsets, elements = bogie_subsystem(proto, WAGON_HALF_WHEELBASE, 0.0, "{} wheelset", per_wheel=suspension)
    state = "laden" if laden else "tare"
    return VehicleSpec(f"two-axle wagon ({state})", (body, *wheelsets), tuple(elements),
                       table_contact(table_dy, NU, contact_damping, fade),
                       CreepLawSpec(law=law, G=G_SHEAR, nu=NU, mu=mu), normal="elastic")


VEHICLES = {"y25_bogie": y25_bogie, "two_axle_wagon": two_axle_wagon}
