"""SI helpers for presets and configs: multiply a number written in a common unit.

>>> 325 * mm
0.325
"""

from __future__ import annotations

import math

__all__ = ["mm", "kN_per_m", "MPa", "kPa", "deg", "kg_per_m3"]

mm: float = 1e-3
"""Millimetre [m]."""
kN_per_m: float = 1e3
"""Kilonewton per metre [N/m]."""
MPa: float = 1e6
"""Megapascal [Pa]."""
kPa: float = 1e3
"""Kilopascal [Pa]."""
deg: float = math.pi / 180.0
"""Degree [rad]."""
kg_per_m3: float = 1.0
"""Kilogram per cubic metre [kg/m^3]."""
