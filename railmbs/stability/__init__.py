"""Critical speeds: linear (Hopf, eigenvalues) and nonlinear (periodic orbits, ramping, continuation, sweeps)."""

from .acceptance import AcceptanceSpeedResult, acceptance_speed
from .bifurcation import BifurcationDiagram, bifurcation_diagram
from .linear import HopfPoint, LinearStabilityResult, linear_critical_speed
from .nonlinear import (
    METHODS,
    CriticalSpeedOptions,
    CriticalSpeedResult,
    classify,
    disturbed_everywhere,
    nonlinear_critical_speed,
)
from .orbit import Bifurcation, Branch, OrbitOptions, OrbitSearch, orbit_search
from .search import CriticalSpeeds, critical_speeds
from .shooting import OrbitPoint, OrbitProblem, ShootingOptions

__all__ = [
    "AcceptanceSpeedResult", "Bifurcation", "BifurcationDiagram", "Branch", "CriticalSpeedOptions",
    "CriticalSpeedResult", "CriticalSpeeds", "HopfPoint", "LinearStabilityResult", "METHODS", "OrbitOptions",
    "OrbitPoint", "OrbitProblem", "OrbitSearch", "ShootingOptions", "acceptance_speed", "bifurcation_diagram",
    "classify", "critical_speeds", "disturbed_everywhere", "linear_critical_speed", "nonlinear_critical_speed",
    "orbit_search",
]
