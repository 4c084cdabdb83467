"""Exudyn engine: assembly of a VehicleSpec, wheel-rail force elements, simulation, linearisation.

The only package of railmbs that imports Exudyn.
"""

from .assemble import assemble
from .model import Model
from .solve import LinearModel, Trajectory, accelerations, linearise, simulate, static_equilibrium, steady_state
from .stepsize import StepChoice, choose_implicit_step
from .wheelrail import ContactState, SpeedProgram, WheelRailElement
from .wheelrail_group import WheelRailGroup

__all__ = ["ContactState", "LinearModel", "Model", "SpeedProgram", "StepChoice", "Trajectory", "WheelRailElement",
           "WheelRailGroup", "accelerations", "assemble", "choose_implicit_step", "linearise", "simulate",
           "static_equilibrium", "steady_state"]
