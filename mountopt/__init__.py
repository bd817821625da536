"""mountopt: planar dynamics and mount optimisation of an electric motorcycle powertrain."""

from .params import Material, Mount, ParameterError, Point, Vehicle
from .presets import paper_2025

__all__ = ["Material", "Mount", "ParameterError", "Point", "Vehicle", "paper_2025"]
__version__ = "0.1.0"
