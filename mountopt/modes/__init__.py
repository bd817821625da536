"""Natural modes of the full system (mount internal DOFs included) and their results."""

from mountopt.modes.result import RIGID_LABELS, ModalResult, Mode
from mountopt.modes.solver import modes
from mountopt.modes.system import ModalSystem, assemble_system

__all__ = ["modes", "ModalResult", "Mode", "ModalSystem", "assemble_system", "RIGID_LABELS"]
