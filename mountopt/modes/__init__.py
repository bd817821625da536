"""Natural modes of the full system (mount internal DOFs included), the held-frame
mount-system modes of the powertrain, and their results.

The package is callable: ``mountopt.modes(model)`` is :func:`~mountopt.modes.solver.modes`.
"""

from mountopt.callable_package import make_callable
from mountopt.modes.mount_system import MountSystemMode, MountSystemModes, mount_system_modes
from mountopt.modes.result import RIGID_LABELS, ModalResult, Mode
from mountopt.modes.solver import modes
from mountopt.modes.system import ModalSystem, assemble_system

__all__ = ["modes", "ModalResult", "Mode", "ModalSystem", "assemble_system", "RIGID_LABELS",
           "mount_system_modes", "MountSystemModes", "MountSystemMode"]

make_callable(__name__, modes)
