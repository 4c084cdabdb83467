"""Wheel-rail contact: geometry (ContactTable, conicity), Hertz, Kalker coefficients, creep laws.

Pure numpy/scipy; no Exudyn here. SI units throughout (m, rad, N, Pa).
"""

from .conicity import en15302_conicity, equilibrium, harmonic_conicity, table_conicity
from .creep import CREEP_LAWS, CreepForces, creep_forces, get_creep_law
from .fastsim import FastsimResult, fastsim
from .geometry import ContactSolver, GeometryError, WheelRailGeometry, wheel_rail_geometry
from .hertz import HertzContact, hertz_coefficients, hertz_contact
from .kalker import kalker_coefficients
from .rsgeo import RsgeoTable, read_rsgeo, rsgeo_contact_table, write_rsgeo
from .table import ContactTable, build_contact_table

__all__ = [
    "CREEP_LAWS", "ContactSolver", "ContactTable", "CreepForces", "FastsimResult", "GeometryError",
    "HertzContact", "RsgeoTable", "WheelRailGeometry", "build_contact_table", "creep_forces",
    "en15302_conicity", "equilibrium", "fastsim", "get_creep_law", "harmonic_conicity",
    "hertz_coefficients", "hertz_contact", "kalker_coefficients", "read_rsgeo", "rsgeo_contact_table", "table_conicity",
    "wheel_rail_geometry", "write_rsgeo",
]
