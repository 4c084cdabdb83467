"""Builders for the vehicle topologies: restrained wheelset, two-axle bogie, two-axle car, four-axle car.

Each returns a :class:`~railmbs.vehicle.specs.VehicleSpec` (plain data). Suspension elements act
along the fixed vehicle axes between attachment points (see :class:`SpringDamper`).
"""

from __future__ import annotations

from dataclasses import replace

from .specs import GROUND, BogieFrame, CarBody, SpecError, SpringDamper, VehicleSpec, Wheelset, YawDamper

WHEEL_SIDES = (("left", 1.0), ("right", -1.0))  # a wheel's side and the sign of its y


def bogie_subsystem(wheelset: Wheelset, half_wheelbase: float, x_centre: float = 0.0, names: str = "{} wheelset",
                    per_wheel=None, per_wheelset=None, per_side=None) -> tuple[list[Wheelset], list]:
    """The running gear of a bogie or of a two-axle vehicle, a template for the builders (the data stay
    in the vehicle file): the leading wheelset at x = ``x_centre`` + ``half_wheelbase`` (m) and the
    trailing one at ``x_centre`` - ``half_wheelbase``, copies of the prototype ``wheelset`` (its mass,
    inertia, height, free coordinates, radii) named ``names.format("leading")`` and
    ``names.format("trailing")``, and the suspension elements the vehicle file's functions make:
    ``per_wheel(ws, side, s)`` those of one wheel (``side`` "left"/"right", ``s`` the sign of its y),
    ``per_wheelset(ws)`` further ones of a wheelset after its wheels', ``per_side(side, s)`` those of
    one side of the frame after both wheelsets'. Returns (wheelsets, elements) in that order."""
    if not half_wheelbase > 0:
        raise SpecError(f"half_wheelbase must be positive (m), got {half_wheelbase}")
    wheelsets, elements = [], []
    for sigma, tag in ((1.0, "leading"), (-1.0, "trailing")):
        ws = replace(wheelset, name=names.format(tag),
                     position=(x_centre + sigma * half_wheelbase, 0.0, wheelset.position[2]))
        wheelsets.append(ws)
        for side, s in WHEEL_SIDES if per_wheel is not None else ():
            elements += list(per_wheel(ws, side, s))
        if per_wheelset is not None:
            elements += list(per_wheelset(ws))
    for side, s in WHEEL_SIDES if per_side is not None else ():
        elements += list(per_side(side, s))
    return wheelsets, elements


def restrained_wheelset(wheelset: Wheelset, contact, creep, *, ky: float = 0.0, kpsi: float = 0.0, cy: float = 0.0,
                        cpsi: float = 0.0, normal: str = "kinematic", wheel_load: float | None = None,
                        name: str = "restrained wheelset") -> VehicleSpec:
    """One wheelset tied to a frame moving with the vehicle by a lateral spring ``ky`` (N/m) and
    damper ``cy`` (N s/m) and a yaw spring ``kpsi`` (N m/rad) and damper ``cpsi`` (N m s/rad)."""
    susp = ()
    if ky or kpsi or cy or cpsi:
        susp = (SpringDamper(f"{wheelset.name} to frame", GROUND, wheelset.name, wheelset.position,
                             stiffness=(0.0, ky, 0.0), damping=(0.0, cy, 0.0), rot_stiffness=(0.0, 0.0, kpsi),
                             rot_damping=(0.0, 0.0, cpsi)),)
    return VehicleSpec(name, (wheelset,), susp, contact, creep, normal, wheel_load)


def primary_suspension(frame: str, wheelset: Wheelset, half_spacing: float, stiffness, damping=(0.0, 0.0, 0.0),
                       height: float | None = None, preload: float = 0.0) -> tuple[SpringDamper, ...]:
    """Two spring-dampers (left/right at +-``half_spacing`` m) between a wheelset (``body_a``) and a
    frame (``body_b``) at height ``height`` (m, default the axle), with stiffness (kx, ky, kz) N/m,
    damping N s/m and a vertical ``preload`` (N) each."""
    if half_spacing <= 0:
        raise SpecError(f"primary half_spacing must be positive (m), got {half_spacing}")
    x, _, z = wheelset.position
    h = z if height is None else height
    return tuple(SpringDamper(f"primary {wheelset.name} {side}", wheelset.name, frame, (x, sgn * half_spacing, h),
                              stiffness=tuple(stiffness), damping=tuple(damping), preload=(0.0, 0.0, preload))
                 for side, sgn in WHEEL_SIDES)


def two_axle_bogie(wheelset: Wheelset, frame: BogieFrame, half_wheelbase: float, contact, creep, *,
                   primary_half_spacing: float, primary_stiffness, primary_damping=(0.0, 0.0, 0.0),
                   secondary: tuple = (), normal: str = "kinematic", wheel_load: float | None = None,
                   name: str = "two-axle bogie") -> VehicleSpec:
    """A bogie frame on two wheelsets (copies of ``wheelset`` at x = frame x +- ``half_wheelbase``),
    with primary spring-dampers per wheel and the given ``secondary`` elements (e.g. springs to
    ``"ground"`` for a car body held fixed, or to a free :class:`CarBody` included via ``secondary``
    bodies by :func:`two_axle_car`)."""
    if half_wheelbase <= 0:
        raise SpecError(f"half_wheelbase must be positive (m), got {half_wheelbase}")
    fx = frame.position[0]
    w1 = replace(wheelset, name=f"{frame.name} wheelset 1", position=(fx + half_wheelbase, 0.0, wheelset.r0))
    w2 = replace(wheelset, name=f"{frame.name} wheelset 2", position=(fx - half_wheelbase, 0.0, wheelset.r0))
    susp = primary_suspension(frame.name, w1, primary_half_spacing, primary_stiffness, primary_damping)
    susp += primary_suspension(frame.name, w2, primary_half_spacing, primary_stiffness, primary_damping)
    return VehicleSpec(name, (frame, w1, w2), susp + tuple(secondary), contact, creep, normal, wheel_load)


def two_axle_car(wheelset: Wheelset, body: CarBody, half_wheelbase: float, contact, creep, *,
                 suspension_half_spacing: float, stiffness, damping=(0.0, 0.0, 0.0), height: float | None = None,
                 normal: str = "kinematic", name: str = "two-axle car") -> VehicleSpec:
    """A car body directly on two wheelsets (two-axle freight car)."""
    bx = body.position[0]
    w1 = replace(wheelset, name="wheelset 1", position=(bx + half_wheelbase, 0.0, wheelset.r0))
    w2 = replace(wheelset, name="wheelset 2", position=(bx - half_wheelbase, 0.0, wheelset.r0))
    susp = primary_suspension(body.name, w1, suspension_half_spacing, stiffness, damping, height)
    susp += primary_suspension(body.name, w2, suspension_half_spacing, stiffness, damping, height)
    return VehicleSpec(name, (body, w1, w2), susp, contact, creep, normal)


def four_axle_car(body: CarBody, bogies: tuple[VehicleSpec, VehicleSpec], secondary: tuple,
                  name: str = "four-axle car") -> VehicleSpec:
    """A car body on two bogies built by :func:`two_axle_bogie` (without their secondary elements);
    ``secondary`` holds the elements between the body and the frames."""
    if len(bogies) != 2:
        raise SpecError("a four-axle car needs two bogies")
    b0, b1 = bogies
    if b0.contact is not b1.contact or b0.creep is not b1.creep:
        raise SpecError("both bogies must share the contact and creep models")
    bodies = (body,) + b0.bodies + b1.bodies
    susp = b0.suspensions + b1.suspensions + tuple(secondary)
    return VehicleSpec(name, bodies, susp, b0.contact, b0.creep, b0.normal)


__all__ = ["YawDamper", "four_axle_car", "primary_suspension", "restrained_wheelset", "two_axle_bogie",
           "two_axle_car"]
