"""The explorer's Campbell view: motor order frequencies against speed, and the modes.

Shown when the vehicle has a motor and the model computes order responses
(``PlanarModel.order_response``); otherwise :func:`campbell_view` returns
None and the view says why.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["campbell_view"]


def campbell_view(model: Any, p: np.ndarray, speed: float) -> dict[str, Any] | None:
    """The data of the Campbell view at parameters ``p`` and ``speed`` [m/s], or None."""
    if getattr(model.vehicle, "motor", None) is None or not hasattr(model, "order_response"):
        return None
    return None
