"""Assembly of a :class:`~railmbs.vehicle.specs.VehicleSpec` into an Exudyn model, step by step:
bodies, held coordinates, suspension, wheel-rail contact, sensors, then the equilibrium.

Every body is an ``ObjectRigidBody`` on a ``NodeRigidBodyRxyz`` whose six coordinates are the
displacements (x, y, z, roll, pitch, yaw) from the nominal position in the vehicle frame, which
moves with the vehicle along straight track and is inertial there. Coordinates not listed in a
body's ``free`` are held by ``CoordinateConstraint``\\ s. Wheelset rotations stay small because the
nominal spin is not a body rotation (see :mod:`railmbs.engine.wheelrail`), so the Rxyz node never
nears its singularity. A free wheelset spin perturbation is a coordinate of its own (named
``<wheelset>.pitch``; the node's pitch, ``<wheelset>.axle pitch``, is held at 0): the spin angle
drifts without bound while a wheelset hunts (its mean rolling radius changes), and as the node's
middle Rxyz angle it would tilt the node's yaw axis. Suspensions are ``CartesianSpringDamper``
(translations) and ``RigidBodySpringDamper`` (rotations). Wheel-rail forces are one Python user
function for all wheelsets, which Exudyn includes in its linearisation (unlike load user functions):
an ``ObjectGenericODE2`` over every wheelset node with its spin coordinate and its track masses,
with a Jacobian user function (:mod:`railmbs.engine.wheelrail_group`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    CoordinateConstraint,
    LoadMassProportional,
    MarkerBodyMass,
    MarkerNodeCoordinate,
    NodeGenericODE2,
    NodePointGround,
    NodeRigidBodyRxyz,
    ObjectGenericODE2,
    ObjectGround,
    ObjectRigidBody,
    SensorNode,
)
from scipy.linalg import block_diag

from ..track.route import Route
from ..vehicle.specs import COORDINATES, VehicleSpec, Wheelset
from .elements import Assembly, add_element
from .maxwell import add_maxwell_damper
from .model import AXLE_PITCH, Model
from .solve import on_track_centre, static_equilibrium, steady_state
from .trackframe import FrameLoads, TrackSampler
from .wheelrail import SpeedProgram, WheelRailElement
from .wheelrail_group import WheelRailGroup

WHEEL_RAIL_OBJECTS = ("vehicle", "wheelset")


@dataclass
class _Build:
    """What the steps of :func:`assemble` share: the Exudyn system, the vehicle and its route, and
    what each step adds (nodes and bodies by name, coordinate names, held coordinates, ...)."""

    vehicle: VehicleSpec
    route: Route | None
    mbs: object
    prog: SpeedProgram
    ground: int = -1
    gmarker: int = -1
    nodes: dict = field(default_factory=dict)
    bodies: dict = field(default_factory=dict)
    names: list = field(default_factory=list)
    held: list = field(default_factory=list)
    elements: dict = field(default_factory=dict)
    extra_nodes: list = field(default_factory=list)  # spin, track and Maxwell-damper nodes with sensors
    samplers: dict = field(default_factory=dict)

    @property
    def curved(self) -> bool:
        return self.route is not None and not self.route.is_straight

    @property
    def irregular(self) -> bool:
        return self.route is not None and self.route.irregularity is not None

    spinning: set = field(init=False)  # wheelsets whose spin is free (a coordinate of its own)

    def __post_init__(self) -> None:
        self.spinning = {b.name for b in self.vehicle.bodies if isinstance(b, Wheelset) and "pitch" in b.free}

    def sampler(self, offset: float) -> TrackSampler:
        """The track under the vehicle point at ``offset`` (m) ahead of the reference point."""
        if offset not in self.samplers:
            self.samplers[offset] = TrackSampler(self.route, offset)
        return self.samplers[offset]

    def node_coordinate(self, body: str, c: str) -> str:
        """Name of a body node's coordinate (a spinning wheelset's node pitch is the held axle pitch)."""
        return f"{body}.{AXLE_PITCH if c == 'pitch' and body in self.spinning else c}"


def _add_bodies(b: _Build) -> None:
    """Ground, one Rxyz node and rigid body per body, and the loads of gravity (straight track) or of
    the moving frame (curves: gravity in the canted frame, centrifugal and yaw-acceleration loads of all
    bodies in one compiled object)."""
    mbs, vehicle = b.mbs, b.vehicle
    b.ground = mbs.AddObject(ObjectGround())
    b.gmarker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    for body in vehicle.bodies:
        n = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=list(body.position) + [0.0, 0.0, 0.0]))
        o = mbs.AddObject(ObjectRigidBody(mass=body.mass, inertia=list(body.inertia) + [0.0, 0.0, 0.0], nodeNumber=n))
        b.nodes[body.name], b.bodies[body.name] = n, o
        # a free wheelset spin is its own coordinate (added with the wheel-rail element); the node's
        # middle Rxyz angle stays 0, so the accumulating spin angle never tilts the node's yaw axis
        b.names += [b.node_coordinate(body.name, c) for c in COORDINATES]
        if not b.curved and vehicle.gravity:
            mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=o)),
                                             loadVector=[0.0, 0.0, -vehicle.gravity]))
    if b.curved:
        loads = FrameLoads([b.sampler(body.position[0]) for body in vehicle.bodies], b.prog,
                           [body.mass for body in vehicle.bodies], [body.inertia[2] for body in vehicle.bodies],
                           ["yaw" in body.free for body in vehicle.bodies], vehicle.gravity)
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=[b.nodes[body.name] for body in vehicle.bodies],
                                        massMatrix=np.zeros((loads.dim, loads.dim)), forceUserFunction=loads.force,
                                        jacobianUserFunction=loads.jacobian))


def _hold_coordinates(b: _Build) -> None:
    """A ``CoordinateConstraint`` on every coordinate a body does not free (with quasi-static contact
    also the wheelsets' z and roll; a spinning wheelset's node pitch)."""
    for body in b.vehicle.bodies:
        free = set(body.free)
        if isinstance(body, Wheelset) and b.vehicle.normal == "kinematic":
            free -= {"z", "roll"}
        if body.name in b.spinning:
            free -= {"pitch"}
        for k, c in enumerate(COORDINATES):
            if c not in free:
                m = b.mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=b.nodes[body.name], coordinate=k))
                b.mbs.AddObject(CoordinateConstraint(markerNumbers=[b.gmarker, m]))
                b.held.append(b.node_coordinate(body.name, c))


def _add_suspension(b: _Build) -> None:
    """Every suspension element of the vehicle (:data:`railmbs.engine.elements.ADDERS`)."""
    asm = Assembly(b.mbs, b.vehicle, b.ground, b.bodies)
    for s in b.vehicle.all_suspensions():
        add_element(asm, s)


def _check_flexible_track(vehicle: VehicleSpec, route: Route | None) -> None:
    flexible = route.flexible if route is not None else None
    if flexible is not None and flexible.vertical and vehicle.normal != "elastic":
        raise ValueError(f"{vehicle.name}: a vertical track mass needs elastic normal contact (normal='elastic'); "
                         "with quasi-static normal forces use a laterally flexible track only")
    if flexible is not None and flexible.vertical:
        stiff = [w.name for w in vehicle.wheelsets if "z" not in w.free]
        if stiff:
            raise ValueError(f"{vehicle.name}: a vertical track mass needs the wheelsets' z free; held in {stiff}")


def _add_wheel_rail(b: _Build, objects: str):
    """The wheel-rail element of every wheelset with its spin coordinate and track masses, as one
    Exudyn object for the vehicle (``objects="vehicle"``) or one per wheelset; returns the group."""
    mbs, vehicle = b.mbs, b.vehicle
    flexible = b.route.flexible if b.route is not None else None
    blocks = []
    for ws in vehicle.wheelsets:
        el = WheelRailElement(ws, vehicle.contact, vehicle.creep, vehicle.normal, vehicle.static_wheel_load, b.prog,
                              gravity=vehicle.gravity)
        el.free_mask = tuple(0.0 if b.node_coordinate(ws.name, c) in b.held else 1.0 for c in COORDINATES)
        if b.curved or b.irregular:
            el.track = b.sampler(ws.position[0])
        b.elements[ws.name] = el
        extra = []  # further nodes of the wheel-rail object: the spin, then the track masses
        if ws.name in b.spinning:
            extra.append(mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                                     initialCoordinates_t=[0.0], numberOfODE2Coordinates=1)))
            b.names.append(f"{ws.name}.pitch")
            el.spin_dofs = 1
        coords = flexible.coordinates if flexible is not None else ()
        if coords:
            # track masses under the wheelset, with the contact forces' reaction in the same user function
            extra.append(mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * len(coords),
                                                     initialCoordinates=[0.0] * len(coords),
                                                     initialCoordinates_t=[0.0] * len(coords),
                                                     numberOfODE2Coordinates=len(coords))))
            b.names += [f"{ws.name} track.{c}" for c in coords]
            el.track_dofs = len(coords)
        b.extra_nodes += extra
        # the wheel-rail object's block of this wheelset: (wheelset node, spin, track nodes); its mass
        # matrix holds the spin inertia and the track masses
        dim = 6 + el.spin_dofs + len(coords)
        Mt, Kt, Dt = np.zeros((dim, dim)), np.zeros((dim, dim)), np.zeros((dim, dim))
        if el.spin_dofs:
            Mt[6, 6] = ws.inertia[1]
        if coords:
            k, fl = 6 + el.spin_dofs, flexible
            Mt[k, k], Kt[k, k], Dt[k, k] = fl.lateral_mass, fl.lateral_stiffness, fl.lateral_damping
            if fl.vertical:
                Mt[k + 1, k + 1], Kt[k + 1, k + 1], Dt[k + 1, k + 1] = (fl.vertical_mass, fl.vertical_stiffness,
                                                                       fl.vertical_damping)
        blocks.append((el, [b.nodes[ws.name], *extra], Mt, Kt, Dt))
    group = None
    if blocks and objects == "vehicle":
        # one generic ODE2 object over all wheelsets: the contact forces of the vehicle in one user
        # function call, and their Jacobian (see railmbs.engine.wheelrail_group)
        starts = np.cumsum([0] + [bl[2].shape[0] for bl in blocks[:-1]])
        group = WheelRailGroup([bl[0] for bl in blocks], list(starts))
        Mg, Kg, Dg = (block_diag(*[bl[i] for bl in blocks]) for i in (2, 3, 4))
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=[n for bl in blocks for n in bl[1]], massMatrix=Mg,
                                        stiffnessMatrix=Kg, dampingMatrix=Dg, forceUserFunction=group.force,
                                        jacobianUserFunction=group.jacobian))
    for el, block_nodes, Mt, Kt, Dt in blocks if objects == "wheelset" else ():
        one = WheelRailGroup([el], [0])
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=block_nodes, massMatrix=Mt, stiffnessMatrix=Kt, dampingMatrix=Dt,
                                        forceUserFunction=one.force))
    return group


def _add_maxwell_dampers(b: _Build) -> None:
    """Each yaw damper in series with its stiffness: one more node and coordinate (:mod:`.maxwell`)."""
    for yd in b.vehicle.maxwell_dampers:
        nu, cname = add_maxwell_damper(b.mbs, b.vehicle, yd, b.nodes, set(b.held))
        b.extra_nodes.append(nu)
        b.names.append(cname)


def _add_sensors(b: _Build) -> list:
    """Coordinate and velocity sensors of every body node, then of the extra nodes (spins, track
    masses, Maxwell dampers): the order of :attr:`Model.coordinate_names`."""
    sensors = []
    for n in [b.nodes[body.name] for body in b.vehicle.bodies] + b.extra_nodes:
        for ovt in (exu.OutputVariableType.Coordinates, exu.OutputVariableType.Coordinates_t):
            sensors.append(b.mbs.AddSensor(SensorNode(nodeNumber=n, outputVariableType=ovt, storeInternal=True,
                                                      writeToFile=False)))
    return sensors


def _find_equilibrium(model: Model) -> None:
    """With elastic contact the static equilibrium under gravity; where the track under the vehicle is
    curved or canted, the stationary curving state there (both on the design track, without the route's
    irregularity; see solve._newton_or_settle)."""
    model.equilibrium = np.zeros(len(model.coordinate_names))
    if model.vehicle.normal == "elastic":
        model.equilibrium, model.equilibrium_velocity = static_equilibrium(model)
    if model.route is not None and not model.route.is_straight and model.track_is_curved():
        # the elastic static equilibrium above started on the track centre line already
        q0 = model.equilibrium if model.vehicle.normal == "elastic" else on_track_centre(model, model.equilibrium)
        model.equilibrium, model.equilibrium_velocity = steady_state(model, state=model.state_vector(q0))


def assemble(vehicle: VehicleSpec, speed: float = 10.0, find_equilibrium: bool = True, route: Route | None = None,
             position: float = 0.0, wheel_rail_objects: str = "vehicle") -> Model:
    """Build the Exudyn model of ``vehicle`` at initial speed ``speed`` (m/s) on ``route`` (default:
    straight track), its reference point (x = 0) at route position ``position`` (m).

    ``wheel_rail_objects``: ``"vehicle"`` (default) puts the contacts of all wheelsets into one Exudyn
    object with a compiled Jacobian; ``"wheelset"`` is the earlier layout kept as the benchmarks'
    baseline: one object per wheelset, differentiated numerically by Exudyn (same forces).

    With elastic normal contact, the static equilibrium under gravity is solved and stored in
    ``Model.equilibrium`` (the model starts from it); with kinematic contact the nominal position
    is the equilibrium on straight track. Where the track under the vehicle is curved or canted,
    the equilibrium is the stationary curving state there (:func:`~railmbs.engine.steady_state`).
    ``find_equilibrium=False`` leaves ``Model.equilibrium`` at zero.
    """
    if wheel_rail_objects not in WHEEL_RAIL_OBJECTS:
        raise ValueError(f"wheel_rail_objects must be 'vehicle' or 'wheelset', got {wheel_rail_objects!r}")
    if route is not None and not isinstance(route, Route):
        raise TypeError(f"route must be a railmbs.track.Route, got {type(route).__name__}")
    SC = exu.SystemContainer()
    b = _Build(vehicle, route, SC.AddSystem(), SpeedProgram(float(speed), s0=float(position)))
    _add_bodies(b)
    _hold_coordinates(b)
    _add_suspension(b)
    _check_flexible_track(vehicle, route)
    group = _add_wheel_rail(b, wheel_rail_objects)
    _add_maxwell_dampers(b)
    sensors = _add_sensors(b)
    b.mbs.Assemble()
    for name, el in b.elements.items():
        if el.track_dofs:
            el.track_index = b.names.index(f"{name} track.y")
        if el.spin_dofs:
            el.spin_index = b.names.index(f"{name}.pitch")
    held = set(b.held)
    free_idx = np.array([i for i, nm in enumerate(b.names) if nm not in held], dtype=int)
    model = Model(vehicle, SC, b.mbs, b.nodes, tuple(b.names), free_idx, b.elements, b.prog, route=route,
                  info={"sensors": sensors, "wheel_rail": group})
    model.equilibrium = np.zeros(len(b.names))
    if find_equilibrium:
        _find_equilibrium(model)
    return model
