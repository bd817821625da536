"""mountopt: planar dynamics and mount optimisation of an electric motorcycle powertrain.

The public API: the parameter dataclasses and the preset, the CasADi model and
its results. Studies live in :mod:`mountopt.studies` (convergence in N),
:mod:`mountopt.modes`, :mod:`mountopt.road` and :mod:`mountopt.comfort`.
"""

from .model import DOFS, EXCITATIONS, PlanarModel
from .params import Material, Mount, ParameterError, Point, Vehicle
from .presets import paper_2025
from .response import FrequencyResponse

__all__ = ["DOFS", "EXCITATIONS", "FrequencyResponse", "Material", "Mount", "ParameterError",
           "PlanarModel", "Point", "Vehicle", "paper_2025"]
__version__ = "0.1.0"
