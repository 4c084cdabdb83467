"""Assembly of a :class:`~railmbs.vehicle.specs.VehicleSpec` into an Exudyn model.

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

from contextlib import contextmanager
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
from .trackframe import FrameLoads, TrackSampler
from .wheelrail import SpeedProgram, WheelRailElement
from .wheelrail_group import WheelRailGroup

AXLE_PITCH = "axle pitch"  # name of a spinning wheelset's node pitch coordinate (held at 0)


@dataclass(eq=False)
class Model:
    """An assembled vehicle: the Exudyn system and the maps between it and the vehicle's names.

    ``coordinate_names`` lists all ODE2 coordinates as ``"body.coordinate"``; ``free`` holds the
    indices of the free ones (the rest are constrained to 0).
    """

    vehicle: VehicleSpec
    SC: object
    mbs: object
    nodes: dict
    coordinate_names: tuple[str, ...]
    free: np.ndarray
    elements: dict
    speed: SpeedProgram
    route: Route | None = None
    equilibrium: np.ndarray | None = None
    equilibrium_velocity: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    @property
    def n_coordinates(self) -> int:
        return len(self.coordinate_names)

    @property
    def free_names(self) -> tuple[str, ...]:
        return tuple(self.coordinate_names[i] for i in self.free)

    def index(self, name: str) -> int:
        """ODE2 index of ``"body.coordinate"``."""
        try:
            return self.coordinate_names.index(name)
        except ValueError:
            raise KeyError(f"no coordinate {name!r}; coordinates: {', '.join(self.coordinate_names)}") from None

    def set_speed(self, v0: float, accel: float = 0.0, t0: float = 0.0, position: float | None = None) -> None:
        """Speed program V(t) = v0 + accel (t - t0) (m/s, m/s^2), without rebuilding the model;
        ``position``: route position (m) of the vehicle reference point at t0 (default: unchanged)."""
        if not (v0 > 0 and np.isfinite(v0)):
            raise ValueError(f"speed v0 must be positive (m/s), got {v0}")
        self.speed.v0, self.speed.accel, self.speed.t0 = float(v0), float(accel), float(t0)
        if position is not None:
            if not np.isfinite(position):
                raise ValueError(f"position must be finite (m), got {position}")
            self.speed.s0 = float(position)

    @property
    def position(self) -> float:
        """Route position (m) of the vehicle reference point at the start of the next run."""
        return self.speed.s0

    def track_is_curved(self, position: float | None = None) -> bool:
        """True when the track under any body at route ``position`` (m; default the current one) has
        curvature or cant."""
        if self.route is None:
            return False
        s = self.position if position is None else position
        xs = np.array([b.position[0] for b in self.vehicle.bodies]) + s
        return bool(np.any(self.route.curvature(xs) != 0) or np.any(self.route.cant(xs) != 0))

    @contextmanager
    def design_track(self):
        """Within the block the wheel-rail elements see the design track without the route's
        irregularity (for steady states and linearisations)."""
        samplers = [el.track for el in self.elements.values() if el.track is not None]
        before = [t.use_irregularity for t in samplers]
        for t in samplers:
            t.use_irregularity = False
        try:
            yield self
        finally:
            for t, b in zip(samplers, before, strict=True):
                t.use_irregularity = b

    def state_vector(self, q=None, v=None) -> np.ndarray:
        """Full state [q, qdot] (length 2 n) from optional q and v (default: the steady state)."""
        n = self.n_coordinates
        base = self.equilibrium if self.equilibrium is not None else np.zeros(n)
        q = base.copy() if q is None else np.asarray(q, float)
        if v is None:
            v = self.equilibrium_velocity.copy() if self.equilibrium_velocity is not None else np.zeros(n)
        else:
            v = np.asarray(v, float)
        return np.concatenate([q, v])

    def disturbed_state(self, **displacements) -> np.ndarray:
        """Equilibrium state plus displacements given as ``body__coordinate=value`` (m or rad)."""
        x = self.state_vector()
        for key, val in displacements.items():
            body, coord = key.split("__")
            x[self.index(f"{body}.{coord}")] += val
        return x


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
    """
    if wheel_rail_objects not in ("vehicle", "wheelset"):
        raise ValueError(f"wheel_rail_objects must be 'vehicle' or 'wheelset', got {wheel_rail_objects!r}")
    if route is not None and not isinstance(route, Route):
        raise TypeError(f"route must be a railmbs.track.Route, got {type(route).__name__}")
    curved = route is not None and not route.is_straight
    irregular = route is not None and route.irregularity is not None
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(ObjectGround())
    gnode = mbs.AddNode(NodePointGround())
    gmarker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=gnode, coordinate=0))
    prog = SpeedProgram(float(speed), s0=float(position))
    samplers = {}

    def sampler(offset: float) -> TrackSampler:
        if offset not in samplers:
            samplers[offset] = TrackSampler(route, offset)
        return samplers[offset]

    nodes, bodies, names = {}, {}, []
    spinning = {b.name for b in vehicle.bodies if isinstance(b, Wheelset) and "pitch" in b.free}

    def node_coordinate(body: str, c: str) -> str:
        """Name of a body node's coordinate (a spinning wheelset's node pitch is the held axle pitch)."""
        return f"{body}.{AXLE_PITCH if c == 'pitch' and body in spinning else c}"

    for b in vehicle.bodies:
        n = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=list(b.position) + [0.0, 0.0, 0.0]))
        o = mbs.AddObject(ObjectRigidBody(mass=b.mass, inertia=list(b.inertia) + [0.0, 0.0, 0.0], nodeNumber=n))
        nodes[b.name], bodies[b.name] = n, o
        # a free wheelset spin is its own coordinate (added with the wheel-rail element); the node's
        # middle Rxyz angle stays 0, so the accumulating spin angle never tilts the node's yaw axis
        names += [node_coordinate(b.name, c) for c in COORDINATES]
        if curved:  # gravity in the canted frame, centrifugal and yaw-acceleration loads: below, all bodies at once
            continue
        if vehicle.gravity:
            mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=o)),
                                             loadVector=[0.0, 0.0, -vehicle.gravity]))
    if curved:
        loads = FrameLoads([sampler(b.position[0]) for b in vehicle.bodies], prog, [b.mass for b in vehicle.bodies],
                           [b.inertia[2] for b in vehicle.bodies], ["yaw" in b.free for b in vehicle.bodies],
                           vehicle.gravity)
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=[nodes[b.name] for b in vehicle.bodies],
                                        massMatrix=np.zeros((loads.dim, loads.dim)), forceUserFunction=loads.force,
                                        jacobianUserFunction=loads.jacobian))
    held = []
    for b in vehicle.bodies:
        free = set(b.free)
        if isinstance(b, Wheelset) and vehicle.normal == "kinematic":
            free -= {"z", "roll"}
        if b.name in spinning:
            free -= {"pitch"}
        for k, c in enumerate(COORDINATES):
            if c not in free:
                m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[b.name], coordinate=k))
                mbs.AddObject(CoordinateConstraint(markerNumbers=[gmarker, m]))
                held.append(node_coordinate(b.name, c))

    asm = Assembly(mbs, vehicle, ground, bodies)
    for s in vehicle.all_suspensions():
        add_element(asm, s)
    elements = {}
    flexible = route.flexible if route is not None else None
    if flexible is not None and flexible.vertical and vehicle.normal != "elastic":
        raise ValueError(f"{vehicle.name}: a vertical track mass needs elastic normal contact (normal='elastic'); "
                         "with quasi-static normal forces use a laterally flexible track only")
    if flexible is not None and flexible.vertical:
        stiff = [w.name for w in vehicle.wheelsets if "z" not in w.free]
        if stiff:
            raise ValueError(f"{vehicle.name}: a vertical track mass needs the wheelsets' z free; held in {stiff}")
    track_nodes, blocks = [], []
    for ws in vehicle.wheelsets:
        el = WheelRailElement(ws, vehicle.contact, vehicle.creep, vehicle.normal, vehicle.static_wheel_load, prog,
                              gravity=vehicle.gravity)
        el.free_mask = tuple(0.0 if node_coordinate(ws.name, c) in held else 1.0 for c in COORDINATES)
        if curved or irregular:
            el.track = sampler(ws.position[0])
        elements[ws.name] = el
        extra = []  # further nodes of the wheel-rail object: the spin, then the track masses
        if ws.name in spinning:
            extra.append(mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                                     initialCoordinates_t=[0.0], numberOfODE2Coordinates=1)))
            names.append(f"{ws.name}.pitch")
            el.spin_dofs = 1
        coords = flexible.coordinates if flexible is not None else ()
        if coords:
            # track masses under the wheelset, with the contact forces' reaction in the same user function
            extra.append(mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * len(coords),
                                                     initialCoordinates=[0.0] * len(coords),
                                                     initialCoordinates_t=[0.0] * len(coords),
                                                     numberOfODE2Coordinates=len(coords))))
            names += [f"{ws.name} track.{c}" for c in coords]
            el.track_dofs = len(coords)
        track_nodes += extra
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
        blocks.append((el, [nodes[ws.name], *extra], Mt, Kt, Dt))
    group = None
    if blocks and wheel_rail_objects == "vehicle":
        # one generic ODE2 object over all wheelsets: the contact forces of the vehicle in one user
        # function call, and their Jacobian (see railmbs.engine.wheelrail_group)
        starts = np.cumsum([0] + [b[2].shape[0] for b in blocks[:-1]])
        group = WheelRailGroup([b[0] for b in blocks], list(starts))
        Mg, Kg, Dg = (block_diag(*[b[i] for b in blocks]) for i in (2, 3, 4))
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=[n for b in blocks for n in b[1]], massMatrix=Mg,
                                        stiffnessMatrix=Kg, dampingMatrix=Dg, forceUserFunction=group.force,
                                        jacobianUserFunction=group.jacobian))
    for el, block_nodes, Mt, Kt, Dt in blocks if wheel_rail_objects == "wheelset" else ():
        one = WheelRailGroup([el], [0])
        mbs.AddObject(ObjectGenericODE2(nodeNumbers=block_nodes, massMatrix=Mt, stiffnessMatrix=Kt, dampingMatrix=Dt,
                                        forceUserFunction=one.force))
    sensors = []
    for b in vehicle.bodies:
        for ovt in (exu.OutputVariableType.Coordinates, exu.OutputVariableType.Coordinates_t):
            sensors.append(mbs.AddSensor(SensorNode(nodeNumber=nodes[b.name], outputVariableType=ovt,
                                                    storeInternal=True, writeToFile=False)))
    for yd in vehicle.maxwell_dampers:
        nu, cname = add_maxwell_damper(mbs, vehicle, yd, nodes, set(held))
        track_nodes.append(nu)
        names.append(cname)
    for nt in track_nodes:
        for ovt in (exu.OutputVariableType.Coordinates, exu.OutputVariableType.Coordinates_t):
            sensors.append(mbs.AddSensor(SensorNode(nodeNumber=nt, outputVariableType=ovt, storeInternal=True,
                                                    writeToFile=False)))
    mbs.Assemble()
    for name, el in elements.items():
        if el.track_dofs:
            el.track_index = names.index(f"{name} track.y")
        if el.spin_dofs:
            el.spin_index = names.index(f"{name}.pitch")
    held_set = set(held)
    free_idx = np.array([i for i, nm in enumerate(names) if nm not in held_set], dtype=int)
    model = Model(vehicle, SC, mbs, nodes, tuple(names), free_idx, elements, prog, route=route,
                  info={"sensors": sensors, "wheel_rail": group})
    from .solve import on_track_centre, static_equilibrium, steady_state

    model.equilibrium = np.zeros(len(names))
    # both solve on the design track (without the route's irregularity; see solve._newton_or_settle)
    if vehicle.normal == "elastic" and find_equilibrium:
        model.equilibrium, model.equilibrium_velocity = static_equilibrium(model)
    if curved and find_equilibrium and model.track_is_curved():
        # the elastic static equilibrium above started on the track centre line already
        q0 = model.equilibrium if vehicle.normal == "elastic" else on_track_centre(model, model.equilibrium)
        start = model.state_vector(q0)
        model.equilibrium, model.equilibrium_velocity = steady_state(model, state=start)
    return model
