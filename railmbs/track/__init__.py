"""Track: route geometry (curvature and cant along the distance) and superelevation rules."""

from .flexible import FlexibleTrack, TrackSpecError
from .route import (
    CANT_BASE,
    H_MAX,
    CircularCurve,
    Route,
    RouteError,
    Straight,
    Transition,
    balance_speed,
    balance_superelevation,
    cant_deficiency,
    parse_track,
    uncompensated_acceleration,
)

__all__ = ["CANT_BASE", "H_MAX", "CircularCurve", "FlexibleTrack", "Route", "RouteError", "Straight", "TrackSpecError",
           "Transition", "balance_speed", "balance_superelevation", "cant_deficiency", "parse_track",
           "uncompensated_acceleration"]
