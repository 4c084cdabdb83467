"""The assembled vehicle: :class:`Model`, an Exudyn system with the names of its coordinates, its
wheel-rail elements and its speed program (built by :func:`railmbs.engine.assemble`)."""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from ..track.route import Route
from ..vehicle.specs import VehicleSpec
from .wheelrail import SpeedProgram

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
