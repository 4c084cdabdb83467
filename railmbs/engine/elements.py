"""Suspension elements into Exudyn: one adder per spec type.

:data:`ADDERS` maps a spec class to the function that adds it to the Exudyn system; a new element is
a spec (in :mod:`railmbs.vehicle.specs`) and one adder registered with :func:`adds`, not a branch of
:func:`railmbs.engine.assemble`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from exudyn.itemInterface import CartesianSpringDamper, MarkerBodyPosition, MarkerBodyRigid, RigidBodySpringDamper

from ..vehicle.specs import (
    GROUND,
    BumpStop,
    DryFrictionDamper,
    LoadProportionalFriction,
    SpringDamper,
    TabulatedStop,
    VehicleSpec,
)


@dataclass
class Assembly:
    """What an adder needs: the Exudyn system, the vehicle, the ground object and the body objects."""

    mbs: object
    vehicle: VehicleSpec
    ground: int
    bodies: dict

    def position_marker(self, body: str, point) -> int:
        """Marker at ``point`` (m, vehicle frame) on ``body`` (or on the frame moving with the vehicle)."""
        if body == GROUND:
            return self.mbs.AddMarker(MarkerBodyPosition(bodyNumber=self.ground, localPosition=list(point)))
        off = np.asarray(point) - np.asarray(self.vehicle.body(body).position)
        return self.mbs.AddMarker(MarkerBodyPosition(bodyNumber=self.bodies[body], localPosition=list(off)))

    def rigid_marker(self, body: str, point=None) -> int:
        """Rigid marker at the centre of mass of ``body`` (at ``point`` on the moving frame)."""
        if body == GROUND:
            return self.mbs.AddMarker(MarkerBodyRigid(bodyNumber=self.ground, localPosition=list(point)))
        return self.mbs.AddMarker(MarkerBodyRigid(bodyNumber=self.bodies[body], localPosition=[0.0, 0.0, 0.0]))

    def connector(self, element, user_function) -> int:
        """A CartesianSpringDamper between the element's points whose force is ``user_function``."""
        return self.mbs.AddObject(CartesianSpringDamper(
            markerNumbers=[self.position_marker(element.body_a, element.point_a),
                           self.position_marker(element.body_b, element.point_b)],
            springForceUserFunction=user_function))


ADDERS: dict[type, Callable[[Assembly, object], None]] = {}


def adds(*types):
    """Register the decorated function as the adder of the spec ``types``."""
    def register(fn):
        for t in types:
            ADDERS[t] = fn
        return fn
    return register


def add_element(asm: Assembly, element) -> None:
    """Add one suspension element by its adder."""
    adder = ADDERS.get(type(element))
    if adder is None:
        raise TypeError(f"{element!r}: no adder for suspension elements of type {type(element).__name__}; "
                        f"known: {sorted(t.__name__ for t in ADDERS)}")
    adder(asm, element)


@adds(SpringDamper)
def add_spring_damper(asm: Assembly, s: SpringDamper) -> None:
    """Translational part as a CartesianSpringDamper (zero force at the nominal distance plus the
    preload on ``body_b``), rotational part as a RigidBodySpringDamper between the two bodies."""
    k, c = np.asarray(s.stiffness), np.asarray(s.damping)
    if k.any() or c.any() or np.any(s.preload):
        # CartesianSpringDamper: force on marker 1 = -k (p1 - p0 - offset)
        d0 = np.asarray(s.point_b) - np.asarray(s.point_a)
        if any(s.preload[i] and not k[i] for i in range(3)):
            raise ValueError(f"{s.name}: a preload needs a stiffness in the same direction")
        offset = [d0[i] + (s.preload[i] / k[i] if k[i] > 0 else 0.0) for i in range(3)]
        asm.mbs.AddObject(CartesianSpringDamper(markerNumbers=[asm.position_marker(s.body_a, s.point_a),
                                                               asm.position_marker(s.body_b, s.point_b)],
                                                stiffness=list(k), damping=list(c), offset=offset))
    kr, cr = np.asarray(s.rot_stiffness), np.asarray(s.rot_damping)
    if kr.any() or cr.any():
        K, D = np.zeros((6, 6)), np.zeros((6, 6))
        K[3:, 3:], D[3:, 3:] = np.diag(kr), np.diag(cr)
        pa = asm.vehicle.body(s.body_b).position if s.body_a == GROUND else None
        asm.mbs.AddObject(RigidBodySpringDamper(markerNumbers=[asm.rigid_marker(s.body_a, pa),
                                                               asm.rigid_marker(s.body_b)],
                                                stiffness=K.tolist(), damping=D.tolist()))


def _one_axis(asm: Assembly, element, read: int) -> None:
    """A connector whose force acts along ``element.axis``: ``element.force(d, v)`` (N on ``body_b``)
    of the relative displacement d (m, from the nominal) along axis ``read`` (0, 1, 2 = x, y, z) and
    the relative velocity v (m/s) along the element's axis."""
    axis = "xyz".index(element.axis)
    d0 = element.point_b[read] - element.point_a[read]
    force = element.force

    def uf(mbs, t, itemNumber, displacement, velocity, *args):
        f = [0.0, 0.0, 0.0]
        # the connector applies minus the returned value to marker 1 (body_b)
        f[axis] = -force(displacement[read] - d0, velocity[axis])
        return f

    asm.connector(element, uf)


@adds(BumpStop, DryFrictionDamper, TabulatedStop)
def add_axial(asm: Assembly, element) -> None:
    """A one-axis nonlinear element, a function of displacement and velocity along its own axis."""
    _one_axis(asm, element, "xyz".index(element.axis))


@adds(LoadProportionalFriction)
def add_load_proportional_friction(asm: Assembly, element: LoadProportionalFriction) -> None:
    """Friction along ``element.axis`` whose normal force follows the vertical spring load: the force
    reads the vertical relative displacement (m) and the velocity along the friction axis (m/s)."""
    _one_axis(asm, element, 2)
