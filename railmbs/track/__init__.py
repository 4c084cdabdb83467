"""Track: route geometry (curvature and cant along the distance), superelevation rules and track
irregularities."""

from .flexible import FlexibleTrack, TrackSpecError
from .irregularity import (
    IrregularityError,
    TrackIrregularity,
    erri_spectrum,
    fra_spectrum,
    from_psd,
    parse_irregularity,
    sinusoidal,
)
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

__all__ = ["CANT_BASE", "H_MAX", "CircularCurve", "FlexibleTrack", "IrregularityError", "Route", "RouteError",
           "Straight", "TrackIrregularity", "TrackSpecError", "Transition", "balance_speed", "balance_superelevation",
           "cant_deficiency", "erri_spectrum", "fra_spectrum", "from_psd", "parse_irregularity", "parse_track",
           "sinusoidal", "uncompensated_acceleration"]
