"""Flexible track under each wheelset: a lateral and, optionally, a vertical track mass on springs and
dampers to ground that travels with the wheelset (the equivalent moving-track model of the
five-objects study, which adds one lateral DOF per wheelset).

Both rails of a wheelset move together. The lateral track mass takes the lateral wheel-rail force;
the vertical mass takes the vertical force and needs elastic (Hertz) normal contact, because with
quasi-static normal forces the wheelset's height is held and a vertical track mass would not be
loaded consistently. Displacements are measured from the track's position under its own weight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


class TrackSpecError(ValueError):
    """Invalid flexible-track parameters (names the parameter and its unit)."""


def _check(name: str, value, unit: str, positive: bool) -> None:
    ok = isinstance(value, int | float) and math.isfinite(value) and (value > 0 if positive else value >= 0)
    if not ok:
        kind = "positive" if positive else "non-negative"
        raise TrackSpecError(f"flexible track: {name} must be a {kind} number ({unit}), got {value!r}")


@dataclass(frozen=True)
class FlexibleTrack:
    """Track masses per wheelset.

    lateral_mass: kg; lateral_stiffness: N/m; lateral_damping: N s/m (to ground, both rails together).
    vertical_mass: kg; vertical_stiffness: N/m; vertical_damping: N s/m; all three or none (none:
    vertically rigid track).
    """

    lateral_mass: float
    lateral_stiffness: float
    lateral_damping: float = 0.0
    vertical_mass: float | None = None
    vertical_stiffness: float | None = None
    vertical_damping: float | None = None

    def __post_init__(self) -> None:
        _check("lateral_mass", self.lateral_mass, "kg", True)
        _check("lateral_stiffness", self.lateral_stiffness, "N/m", True)
        _check("lateral_damping", self.lateral_damping, "N s/m", False)
        vert = (self.vertical_mass, self.vertical_stiffness, self.vertical_damping)
        if any(v is not None for v in vert):
            if any(v is None for v in vert):
                raise TrackSpecError("flexible track: give vertical_mass (kg), vertical_stiffness (N/m) and "
                                     "vertical_damping (N s/m) together, or none of them")
            _check("vertical_mass", self.vertical_mass, "kg", True)
            _check("vertical_stiffness", self.vertical_stiffness, "N/m", True)
            _check("vertical_damping", self.vertical_damping, "N s/m", False)

    @property
    def vertical(self) -> bool:
        return self.vertical_mass is not None

    @property
    def coordinates(self) -> tuple[str, ...]:
        """Track coordinates per wheelset."""
        return ("y", "z") if self.vertical else ("y",)
