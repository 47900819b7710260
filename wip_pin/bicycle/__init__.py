"""The Whipple bicycle from a URDF, through the general rolling engine (Meijaard et al. 2007 benchmark)."""

from wip_pin.bicycle.parameters import (
    UNITS,
    WhippleParameters,
    load_whipple_parameters,
    save_whipple_parameters,
)
from wip_pin.bicycle.urdf import build_whipple_urdf, read_whipple_parameters

__all__ = [
    "UNITS",
    "WhippleParameters",
    "build_whipple_urdf",
    "load_whipple_parameters",
    "read_whipple_parameters",
    "save_whipple_parameters",
]
