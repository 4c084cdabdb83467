"""Exudyn engine: assembly of a VehicleSpec, wheel-rail force elements, simulation, linearisation.

The only package of railmbs that imports Exudyn.
"""

from .model import Model, assemble
from .solve import LinearModel, Trajectory, accelerations, linearise, simulate, static_equilibrium, steady_state
from .wheelrail import ContactState, SpeedProgram, WheelRailElement

__all__ = ["ContactState", "LinearModel", "Model", "SpeedProgram", "Trajectory", "WheelRailElement",
           "accelerations", "assemble", "linearise", "simulate", "static_equilibrium",
           "steady_state"]
