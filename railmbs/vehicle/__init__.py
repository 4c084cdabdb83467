"""Vehicle specs (frozen dataclasses) and builders for the usual topologies."""

from .builder import (
    WHEEL_SIDES,
    bogie_subsystem,
    four_axle_car,
    primary_suspension,
    restrained_wheelset,
    two_axle_bogie,
    two_axle_car,
)
from .specs import (
    COORDINATES,
    GROUND,
    BogieFrame,
    BumpStop,
    CarBody,
    ConicalContact,
    CreepLawSpec,
    DryFrictionDamper,
    LinearCreep,
    LoadProportionalFriction,
    RigidBodySpec,
    SpecError,
    SpringDamper,
    TableContact,
    TabulatedStop,
    VehicleSpec,
    Wheelset,
    YawDamper,
)

__all__ = [
    "COORDINATES", "GROUND", "WHEEL_SIDES", "BogieFrame", "BumpStop", "CarBody", "ConicalContact", "CreepLawSpec",
    "DryFrictionDamper", "LinearCreep", "LoadProportionalFriction", "RigidBodySpec", "SpecError", "SpringDamper",
    "TableContact", "TabulatedStop", "VehicleSpec", "Wheelset", "YawDamper", "bogie_subsystem", "four_axle_car",
    "primary_suspension", "restrained_wheelset", "two_axle_bogie", "two_axle_car",
]
