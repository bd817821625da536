"""Force metrics: the band peak of the transmitted force |F_T| per unit input."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from mountopt.errors import ParameterError
from mountopt.metrics.base import DESIGN_SPEED, BandPeak, GraphContext, refined_grid
from mountopt.physics.model import EXCITATIONS, PlanarModel
from mountopt.vehicle.validation import SPEED_RANGE, check_choice, check_range, check_real

__all__ = ["PeakForce"]


@dataclass(frozen=True)
class PeakForce(BandPeak):
    """Peak over a band of the transmitted force norm |F_T| per unit input.

    Parameters
    ----------
    band : (float, float)
        Band [f_lo, f_hi] [Hz]; default 1 kHz to 5 kHz.
    n_frequencies : int
        Grid points in the band (the epigraph has one constraint each).
    excitation : str
        One of :data:`mountopt.physics.model.EXCITATIONS`; default ``"powertrain_fy"``.
    speed : float
        Forward speed [m/s] (enters only the road excitation's wheelbase delay).
    spacing : {"linear", "log"}
        Grid spacing.
    working_rows : int, optional
        As an objective, the epigraph's rows at a time: the optimiser keeps this many of
        the ``n_frequencies`` grid points as rows, chosen near the peaks and refined on
        the whole grid until every point holds (``mountopt.design.working_set``); the
        optimum is that of the whole grid. As a band-peak constraint
        (``Constraint(PeakForce(...), upper=...)``), the same for its rows |F|² <= bound²:
        the points near or above the bound are rows. None (default): a row at every grid
        point. The metric's value does not depend on it.

    Notes
    -----
    |F_T| = sqrt(|F_Tx|² + |F_Ty|²) [N/N for a powertrain force, N/(N m) for
    the moment, N/m for the road].
    """

    band: tuple[float, float] = (1000.0, 5000.0)
    n_frequencies: int = 500
    excitation: str = "powertrain_fy"
    speed: float = DESIGN_SPEED
    spacing: str = "linear"
    name: str = "peak_force"
    working_rows: int | None = None

    def __post_init__(self) -> None:
        try:
            lo, hi = (check_real("PeakForce: band", b, "Hz") for b in self.band)
        except (TypeError, ValueError) as err:
            raise ParameterError(f"PeakForce: band must be a pair (f_lo, f_hi) [Hz]; got "
                                 f"{self.band!r}. {err}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
            raise ParameterError(f"PeakForce: band must satisfy 0 < f_lo < f_hi [Hz]; "
                                 f"got {self.band!r}.")
        object.__setattr__(self, "band", (lo, hi))
        if (isinstance(self.n_frequencies, bool)
                or not isinstance(self.n_frequencies, (int, np.integer)) or self.n_frequencies < 2):
            raise ParameterError(f"PeakForce: n_frequencies must be an integer >= 2; got "
                                 f"{self.n_frequencies!r}.")
        object.__setattr__(self, "speed", check_range("PeakForce: speed", self.speed,
                                                      SPEED_RANGE))
        check_choice("PeakForce: excitation", self.excitation, EXCITATIONS)
        self.check_working_rows()
        if self.spacing not in ("linear", "log"):
            raise ParameterError(f"PeakForce: spacing must be 'linear' or 'log'; got "
                                 f"{self.spacing!r}.")

    @property
    def unit(self) -> str:  # type: ignore[override]
        return {"road": "N/m", "powertrain_moment": "N/(N m)"}.get(self.excitation, "N/N")

    def at_speed(self, speed: float) -> PeakForce:
        return dataclasses.replace(self, speed=float(speed))

    pointwise: ClassVar[bool] = True       # |F_T(f_i)|²: one frequency per row

    def samples(self, ctx: GraphContext, f: Any) -> ca.MX:
        o = ctx.response(f, ctx.speed(self.speed), self.excitation)
        s = (ca.sum1(o["FT_re"] * o["FT_re"]) + ca.sum1(o["FT_im"] * o["FT_im"]))
        return ca.vec(s)

    def numeric_samples(self, model: PlanarModel, p: np.ndarray, f: np.ndarray) -> np.ndarray:
        fr = model.frequency_response(np.asarray(f, dtype=float), self.speed,
                                      self.excitation, params=p)
        return fr.transmitted_force_norm ** 2

    def curve(self, model: PlanarModel, p: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, str, str]:
        f = refined_grid(self.grid, 2, self.spacing == "log")
        return (f, np.sqrt(self.numeric_samples(model, p, f)), f"|F_T| [{self.unit}]",
                "log" if self.spacing == "log" else "linear")
