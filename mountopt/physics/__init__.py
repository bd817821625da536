"""The physics: complex pairs, material laws, elements, the planar model and its statics.

Everything here takes floats or CasADi symbols alike, so one function builds the
graph and checks a hand calculation. Depends only on :mod:`mountopt.vehicle`.
"""

from mountopt.physics.elements import (
    MOUNT_MODELS,
    chain_2x2,
    chain_profile,
    mount_2x2,
    rod_2x2,
    spring_2x2,
)
from mountopt.physics.frequency_response import FrequencyResponse
from mountopt.physics.model import EXCITATIONS, PlanarModel, assemble
from mountopt.physics.modulus_laws import complex_modulus, loss_factor
from mountopt.physics.order_response import OrderResponse
from mountopt.physics.road_events import Bump, MeasuredProfile, Pothole, Ramp, RoadEvent, road_event
from mountopt.physics.road_transient import Record
from mountopt.physics.statics import (
    GRAVITY,
    powertrain_stiffness,
    static_deflection,
)
from mountopt.physics.time_response import TimeResponse
from mountopt.physics.topology import DOFS

__all__ = ["PlanarModel", "DOFS", "EXCITATIONS", "assemble", "FrequencyResponse", "OrderResponse",
           "complex_modulus", "loss_factor", "MOUNT_MODELS", "spring_2x2", "chain_2x2",
           "rod_2x2", "mount_2x2", "chain_profile", "GRAVITY", "powertrain_stiffness",
           "static_deflection", "RoadEvent", "Bump",
           "Pothole", "Ramp", "MeasuredProfile", "road_event", "TimeResponse", "Record"]
