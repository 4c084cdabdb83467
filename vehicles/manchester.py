"""Manchester Benchmark vehicle 1: a four-axle passenger car on two two-axle bogies, and its bogie
alone under a car body held fixed.

Source of every number: ../shared/vehicles/manchester_vehicle1.md (Iwnicki, VSD 30, 1998, as
transcribed by its sources A-D; the original table could not be read). Where the transcriptions
disagree the sheet's choice is the default and the alternative a builder parameter. Vehicle frame:
x forward, y left, z up, origin on the track centre line at the top of rail, midway between the
bogies; SI units.

The benchmark's own wheel and rail profiles are not available: the contact is S1002 on UIC60
inclined 1:40, gauge 1435 mm, flange-back spacing 1360 mm (sheet, "Geometry": back-to-back 1.360 m),
r0 = 0.46 m, with elastic two-point normal contact as for the Cooperrider truck. Creep constants
(E, nu, mu) are those of the Cooperrider sheet so the classes compare under one contact model: an
estimate for this vehicle, not benchmark data.

Named vehicles (``railmbs critical manchester:bogie``):

* ``bogie``: one bogie (frame and two wheelsets) under a car body held fixed, 15 coordinates + 2 spins;
* ``car``: the whole car, body on two bogies, 35 coordinates + 4 spins.

Provenance (sheet tables "Bodies", "Geometry", "Suspension", "Further elements"; *estimate* marks
values not in the sheet):

======================================  ==================  ===============================
quantity                                value               source
======================================  ==================  ===============================
car body mass, Ix, Iy, Iz               32 000 kg; 56 800,  Bodies, row "car body" (A, B, C)
                                        1 970 000, 1 970 000
                                        kg m^2
car body CoM height                     1.8 m               Bodies (A, B, C)
bogie frame mass, Ix, Iy, Iz            2 615 kg; 1 722,    Bodies, row "bogie frame"
                                        1 476, 3 067 kg m^2
bogie frame CoM height                  0.6 m               Bodies
wheelset mass, Ix, Iy, Iz               1 813 kg; 1 120,    Bodies, row "wheelset"
                                        112, 1 120 kg m^2
nominal rolling radius r0               0.46 m              Geometry (A, B)
half bogie-centre distance              9.5 m               Geometry (A, B, C)
half wheelbase                          1.28 m (B: 1.25)    Geometry, chosen; ``half_wheelbase``
primary, secondary lateral semi-spacing 1.0 m, 1.0 m        Geometry (A, B)
primary spring heights                  0.46 m both ends    Geometry: lower end at the axle;
                                                            the upper end is taken at the
                                                            axle height too (*estimate*: B's
                                                            1.0 m lies above the frame CoM)
secondary spring heights                0.8275 m both ends  Geometry, chosen (A);
                                        (A old, B: upper    ``secondary_upper_height``,
                                        1.13-1.15, lower    ``secondary_lower_height``
                                        0.525)
primary per axle box kx, ky, kz         31 391 000,         Suspension (A, B, D; C: kz
                                        3 884 000,          1 200 000); ``primary_kz``
                                        1 220 000 N/m
primary per axle box cx, cy, cz         15 000, 2 000,      Suspension
                                        4 000 N s/m
secondary per side kx, ky, kz           160 000, 160 000,   Suspension
                                        430 000 N/m
secondary per side cx, cy, cz           0 (B: 25 000),      Suspension, cx chosen (A);
                                        32 000, 20 000      ``secondary_cx``
                                        N s/m
secondary yaw stiffness per bogie       10 500 N m/rad      Further elements (A only)
anti-roll bar per bogie                 940 000 N m/rad     Further elements (A only)
lateral bump stop body-bogie            tabulated, 0 N at   Further elements (A only)
                                        25 mm to 230 kN at
                                        65 mm
primary / secondary preloads            45 654 N / 78 480 N derived: weights above each
                                                            spring set, g = 9.81 m/s^2
E, nu, mu                               2.1e11 Pa, 0.27,    Cooperrider sheet §3.5
                                        0.15                (*estimate* for this vehicle)
normal contact damping                  1e5 N s/m per wheel *estimate* (as Cooperrider)
======================================  ==================  ===============================

Derived checks (sheet): total mass 44 482 kg; static wheel load 54 546 N.
"""

from __future__ import annotations

from functools import lru_cache

from railmbs.contact import build_contact_table, wheel_rail_geometry
from railmbs.vehicle import (
    BogieFrame,
    CarBody,
    CreepLawSpec,
    SpringDamper,
    TableContact,
    TabulatedStop,
    VehicleSpec,
    Wheelset,
    bogie_subsystem,
)

G_ACC = 9.81  # m/s^2
E_STEEL, NU, MU = 2.1e11, 0.27, 0.15  # Pa, -, - (Cooperrider sheet §3.5; estimate here)
G_SHEAR = E_STEEL / (2 * (1 + NU))  # Pa
CONTACT_DAMPING = 1.0e5  # N s/m per wheel (estimate)
FADE = 0.5  # m/m (TableContact.fade, as for the Cooperrider truck)

# Bodies (kg, kg m^2, m)
M_BODY, I_BODY, Z_BODY = 32_000.0, (56_800.0, 1_970_000.0, 1_970_000.0), 1.8
M_FRAME, I_FRAME, Z_FRAME = 2_615.0, (1_722.0, 1_476.0, 3_067.0), 0.6
M_WS, I_WS = 1_813.0, (1_120.0, 112.0, 1_120.0)
R0 = 0.46

# Geometry (m)
HALF_BOGIE_DISTANCE = 9.5
HALF_WHEELBASE = 1.28
PRIMARY_SPACING = 1.0
SECONDARY_SPACING = 1.0
SECONDARY_HEIGHT = 0.8275

# Suspension (N/m, N s/m, N m/rad)
PRIMARY_K = (31_391_000.0, 3_884_000.0, 1_220_000.0)
PRIMARY_C = (15_000.0, 2_000.0, 4_000.0)
SECONDARY_K = (160_000.0, 160_000.0, 430_000.0)
SECONDARY_C = (0.0, 32_000.0, 20_000.0)
SECONDARY_YAW_K = 10_500.0
ANTI_ROLL_K = 940_000.0
BUMP_STOP = ((0.025, 0.030, 0.035, 0.040, 0.045, 0.050, 0.055, 0.060, 0.065),
             (0.0, 600.0, 1_760.0, 3_730.0, 6_870.0, 11_580.0, 17_170.0, 29_200.0, 230_000.0))

# preloads (N): the weight above each spring set
F_SECONDARY = M_BODY * G_ACC / 4  # 78 480 N per side
F_PRIMARY = (M_BODY + 2 * M_FRAME) * G_ACC / 8  # 45 653.7 N per axle box
WHEEL_LOAD = (M_BODY + 2 * M_FRAME + 4 * M_WS) * G_ACC / 8  # 54 546.1 N


@lru_cache(maxsize=4)
def contact_table(dy: float = 1e-5, y_max: float = 0.015):
    """S1002 on UIC60 inclined 1:40, gauge 1435 mm, flange-back spacing 1360 mm, r0 = 0.46 m."""
    geo = wheel_rail_geometry("s1002", "uic60", rail_inclination=1 / 40, gauge=1.435, flange_back_spacing=1.360,
                              r0=R0)
    return build_contact_table(geo, y_max=y_max, dy=dy)


def _check(name: str, value: float, unit: str, positive: bool = True) -> float:
    if not (value > 0 if positive else value >= 0):
        raise ValueError(f"{name} must be {'positive' if positive else 'zero or positive'} ({unit}), got {value}")
    return float(value)


def _bogie(tag: str, x_frame: float, upper: str, half_wheelbase: float, primary_k, secondary_c,
           h_upper: float, h_lower: float):
    """Frame, wheelsets and elements of one bogie; ``upper`` is the car body's name or ``"ground"``."""
    frame = BogieFrame(f"{tag} frame", M_FRAME, I_FRAME, (x_frame, 0.0, Z_FRAME),
                       free=("y", "z", "roll", "pitch", "yaw"))
    proto = Wheelset("wheelset", M_WS, I_WS, (0.0, 0.0, R0), free=("y", "z", "roll", "pitch", "yaw"), r0=R0)

    def primary(ws, side, s):
        point = (ws.position[0], s * PRIMARY_SPACING, R0)
        return [SpringDamper(f"{ws.name} primary {side}", ws.name, frame.name, point, stiffness=primary_k,
                             damping=PRIMARY_C, preload=(0.0, 0.0, F_PRIMARY))]

    def secondary(side, s):
        # body_a is the upper body (or the held body), body_b the frame: forces reported on the frame
        return [SpringDamper(f"{tag} secondary {side}", upper, frame.name, (x_frame, s * SECONDARY_SPACING, h_upper),
                             (x_frame, s * SECONDARY_SPACING, h_lower), stiffness=SECONDARY_K, damping=secondary_c,
                             preload=(0.0, 0.0, -F_SECONDARY))]

    wheelsets, elements = bogie_subsystem(proto, half_wheelbase, x_frame, f"{tag} {{}} wheelset", per_wheel=primary,
                                          per_side=secondary)
    elements.append(SpringDamper(f"{tag} anti-roll bar and secondary yaw stiffness", upper, frame.name,
                                 (x_frame, 0.0, Z_FRAME), rot_stiffness=(ANTI_ROLL_K, 0.0, SECONDARY_YAW_K)))
    elements.append(TabulatedStop(f"{tag} lateral bump stop", upper, frame.name, (x_frame, 0.0, h_upper), "y",
                                  BUMP_STOP[0], BUMP_STOP[1], point_b=(x_frame, 0.0, h_lower)))
    return frame, wheelsets, elements


def _variants(half_wheelbase, primary_kz, secondary_cx, upper, lower):
    """The sheet's alternatives, checked: (half wheelbase, primary k, secondary c, heights)."""
    return (_check("half_wheelbase", half_wheelbase, "m"),
            (PRIMARY_K[0], PRIMARY_K[1], _check("primary_kz", primary_kz, "N/m")),
            (_check("secondary_cx", secondary_cx, "N s/m", positive=False), SECONDARY_C[1], SECONDARY_C[2]),
            _check("secondary_upper_height", upper, "m"), _check("secondary_lower_height", lower, "m"))


def table_contact(table_dy: float = 1e-5, nu: float = NU, contact_damping: float = CONTACT_DAMPING, fade: float = FADE,
                  two_point: bool = True, smoothing: float = 0.0) -> TableContact:
    """Elastic contact on :func:`contact_table` (S1002/UIC60 1:40, r0 = 0.46 m): step ``table_dy``
    (m), Poisson ratio ``nu``, normal damping ``contact_damping`` (N s/m per wheel), ``fade`` (m/m),
    ``two_point``, Gaussian ``smoothing`` (m). Shared by the freight vehicles (same wheel radius)."""
    return TableContact(contact_table(table_dy).smoothed(smoothing), E=E_STEEL, nu=nu, damping=contact_damping,
                        fade=fade, two_point=two_point)


def bogie(law: str = "she", G: float = G_SHEAR, nu: float = NU, mu: float = MU, normal: str = "elastic",
          half_wheelbase: float = HALF_WHEELBASE, primary_kz: float = PRIMARY_K[2],
          secondary_cx: float = SECONDARY_C[0], secondary_upper_height: float = SECONDARY_HEIGHT,
          secondary_lower_height: float = SECONDARY_HEIGHT, table_dy: float = 1e-5,
          contact_damping: float = CONTACT_DAMPING, fade: float = FADE, two_point: bool = True,
          smoothing: float = 0.0) -> VehicleSpec:
    """The bogie of Manchester Benchmark vehicle 1 under a car body held fixed; frame centre at x = 0.

    ``half_wheelbase`` (m; sheet: 1.28, B: 1.25), ``primary_kz`` (N/m per axle box; C: 1.2e6),
    ``secondary_cx`` (N s/m per side; B: 25 000), ``secondary_upper_height`` /
    ``secondary_lower_height`` (m; A old, B: 1.14 / 0.525): the sheet's disagreements. ``law``,
    ``G`` (Pa), ``nu``, ``mu``: creep; ``normal``: ``elastic`` (Hertz, two-point) or ``kinematic``;
    ``table_dy`` (m): contact table step; ``contact_damping`` (N s/m per wheel), ``fade`` (m/m),
    ``two_point``, ``smoothing`` (m): as for the Cooperrider truck."""
    opts = _variants(half_wheelbase, primary_kz, secondary_cx, secondary_upper_height, secondary_lower_height)
    frame, wheelsets, elements = _bogie("bogie", 0.0, "ground", *opts)
    return VehicleSpec("Manchester vehicle 1 bogie", (frame, *wheelsets), tuple(elements),
                       table_contact(table_dy, nu, contact_damping, fade, two_point, smoothing),
                       CreepLawSpec(law=law, G=G, nu=nu, mu=mu), normal=normal, wheel_load=WHEEL_LOAD)


def car(law: str = "she", G: float = G_SHEAR, nu: float = NU, mu: float = MU, normal: str = "elastic",
        half_wheelbase: float = HALF_WHEELBASE, primary_kz: float = PRIMARY_K[2],
        secondary_cx: float = SECONDARY_C[0], secondary_upper_height: float = SECONDARY_HEIGHT,
        secondary_lower_height: float = SECONDARY_HEIGHT, table_dy: float = 1e-5,
        contact_damping: float = CONTACT_DAMPING, fade: float = FADE, two_point: bool = True,
        smoothing: float = 0.0) -> VehicleSpec:
    """Manchester Benchmark vehicle 1: car body on two bogies at x = +-9.5 m.

    Parameters as for :func:`bogie`."""
    opts = _variants(half_wheelbase, primary_kz, secondary_cx, secondary_upper_height, secondary_lower_height)
    body = CarBody("car body", M_BODY, I_BODY, (0.0, 0.0, Z_BODY), free=("y", "z", "roll", "pitch", "yaw"))
    f1, w1, e1 = _bogie("leading", HALF_BOGIE_DISTANCE, body.name, *opts)
    f2, w2, e2 = _bogie("trailing", -HALF_BOGIE_DISTANCE, body.name, *opts)
    return VehicleSpec("Manchester vehicle 1", (body, f1, *w1, f2, *w2), tuple(e1 + e2),
                       table_contact(table_dy, nu, contact_damping, fade, two_point, smoothing),
                       CreepLawSpec(law=law, G=G, nu=nu, mu=mu), normal=normal)


VEHICLES = {"bogie": bogie, "car": car}
