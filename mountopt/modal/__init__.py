"""Natural modes of the full system (mount internal DOFs included), the held-frame
mount-system modes of the powertrain, and their results.

Its main function is :func:`~mountopt.modal.solver.modes` (``mountopt.modes(model)``).
"""

from mountopt.modal.modal_result import RIGID_LABELS, ModalResult, Mode
from mountopt.modal.mount_system import (
    MountSystemMode,
    MountSystemModes,
    mode_frequencies,
    mount_system_modes,
)
from mountopt.modal.solver import modes
from mountopt.modal.system import ModalSystem, assemble_system

__all__ = ["modes", "ModalResult", "Mode", "ModalSystem", "assemble_system", "RIGID_LABELS",
           "mount_system_modes", "MountSystemModes", "MountSystemMode", "mode_frequencies"]
