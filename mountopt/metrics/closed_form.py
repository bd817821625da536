"""Parameter metrics: closed-form functions of the named parameters (sag, mass, combinations).

Each is a :class:`~mountopt.metrics.base.Metric`: one expression of ``P[name]``
serves the NLP (an MX entry) and the numeric check (a float). The statics they
read are in :mod:`mountopt.physics.statics`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from mountopt.errors import ParameterError
from mountopt.metrics.base import GraphContext, Metric
from mountopt.physics.statics import GRAVITY, static_deflection
from mountopt.physics.topology import mount_data
from mountopt.vehicle.parameter_vector import NumericParameters
from mountopt.vehicle.validation import GRAVITY_RANGE, check_field, check_range

__all__ = ["ParameterMetric", "StaticSag", "MountMass", "ParameterCombination",
           "ParameterExpression"]



@dataclass(frozen=True)
class ParameterMetric(Metric):
    """A metric that is a closed-form function ``_value(P)`` of the named parameters.

    ``P[name]`` is an MX entry of the NLP's parameter vector in :meth:`symbolic`
    and a float in :meth:`numeric`: one expression serves both.
    """

    def _value(self, P: Any) -> Any:
        raise NotImplementedError

    def symbolic(self, ctx: GraphContext) -> Any:
        return self._value(ctx)

    def numeric(self, model: Any, p: np.ndarray) -> float:
        return self.finite(self._value(NumericParameters(model.parameter_names, p)), model, p)


@dataclass(frozen=True)
class StaticSag(ParameterMetric):
    """Static sag of the powertrain on its mounts under its weight [m] (module docstring).

    It uses E at ω → 0, which is E0 for both modulus laws and at every mount
    temperature (the WLF shift moves E(ω) along the frequency axis only), so
    the sag does not change with ``mounts.*.temperature``.

    Parameters
    ----------
    point : (float, float)
        Powertrain point (a, b) from its centre of mass [m] where the vertical
        deflection is measured; default the centre of mass.
    gravity : float
        [m/s²].
    """

    point: tuple[float, float] = (0.0, 0.0)
    gravity: float = GRAVITY
    name: str = "static_sag"
    unit: str = "m"

    def __post_init__(self) -> None:
        try:
            a, b = self.point
        except (TypeError, ValueError):
            raise ParameterError(f"StaticSag: point must be an (x, y) pair [m]; got "
                                 f"{self.point!r}.") from None
        object.__setattr__(self, "point", (check_field("Point", "x", a, "StaticSag: point"),
                                           check_field("Point", "y", b, "StaticSag: point")))
        object.__setattr__(self, "gravity", check_range("StaticSag: gravity", self.gravity,
                                                        GRAVITY_RANGE))

    def _value(self, P: Any) -> Any:
        d = static_deflection(P, P.mount_names, self.gravity)
        return -(d[1] + self.point[0] * d[2])


@dataclass(frozen=True)
class MountMass(ParameterMetric):
    """Total mass ρ·(πD²/4)·h of the mounts [kg] (all, or the named ones)."""

    mounts: tuple[str, ...] | None = None
    name: str = "mount_mass"
    unit: str = "kg"

    def __post_init__(self) -> None:
        if self.mounts is not None:
            if isinstance(self.mounts, str) or not hasattr(self.mounts, "__iter__") \
                    or not all(isinstance(m, str) for m in self.mounts):
                raise ParameterError(f"MountMass: mounts must be a sequence of mount names; "
                                     f"got {self.mounts!r}.")
            object.__setattr__(self, "mounts", tuple(self.mounts))

    def _value(self, P: Any) -> Any:
        total = 0.0
        unknown = sorted(set(self.mounts or ()) - set(P.mount_names))
        if unknown:
            raise ParameterError(f"MountMass: mounts {unknown} are not mounts of the vehicle; "
                                 f"its mounts are {list(P.mount_names)}.")
        for m in (self.mounts or P.mount_names):
            total = total + mount_data(P, m).mass          # ρ·A·h of physics.topology
        return total


@dataclass(frozen=True)
class ParameterCombination(ParameterMetric):
    """Σ c_j·p_j over named parameters: packaging bounds such as a mount spacing.

    Example: ``ParameterCombination({"mounts.front_vertical.on_powertrain.x": 1.0,
    "mounts.rear_vertical.on_powertrain.x": -1.0}, name="vertical_spacing")``.
    """

    coefficients: Mapping[str, float] | tuple[tuple[str, float], ...] = ()
    name: str = "parameter_combination"
    unit: str = ""

    def __post_init__(self) -> None:
        items = tuple(dict(self.coefficients).items())
        if not items:
            raise ParameterError("ParameterCombination: coefficients must name at least one "
                                 "parameter.")
        object.__setattr__(self, "coefficients", items)

    def _value(self, P: Any) -> Any:
        total = 0.0
        for path, c in self.coefficients:
            try:
                total = total + float(c) * P[path]
            except KeyError:
                raise ParameterError(f"{self.name}: unknown parameter path {path!r}.") from None
        return total


@dataclass(frozen=True)
class ParameterExpression(ParameterMetric):
    """A user metric ``function(P)`` of the parameters, P[name] an MX or a float.

    Write the function with operators and ``casadi`` functions (``ca.sqrt``
    works on floats too), e.g. ``lambda P: P["mounts.front_vertical.D"] /
    P["mounts.front_vertical.h"]``.
    """

    function: Callable[[Any], Any] = lambda P: 0.0  # noqa: E731
    name: str = "expression"
    unit: str = ""

    def _value(self, P: Any) -> Any:
        return self.function(P)


