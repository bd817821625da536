"""Calibration of the preset's assumed values against the paper's claims, with the design solver.

Only the values MODEL.md section 7 marks *assumed* move (:data:`RANGES`, each
within a documented plausible range); the values the paper gives never do.
The objective is the least-squares change Σ ln(v/v₀)² (positions:
Σ (Δy / 50 mm)²), so the answer is the variant *closest* to the assumed
preset. The claims that fail for the preset become smooth constraints
(:mod:`mountopt.metrics.shape`), each with a stated margin:

- unsprung transmissibility higher at 10 m/s than at 20 and 30 m/s
  (front and rear): band level over 8–30 Hz, ratio >= 1 + :data:`SPEED_MARGIN`;
- a rear-hop PSD peak near 20 Hz (10 m/s): band level over [20/√2, 20·√2] Hz
  above the PSD at both band edges by :data:`PEAK_MARGIN_DB`.

The claims that hold for the preset (bounce band, acceleration peak, force
peaks, N = 80, ...) are not constraints; :func:`mountopt.studies.claims.evaluate_claims`
checks them on the result (``mountopt reproduce --preset calibrated``). The
solution is frozen, rounded to three figures and with changes under 2 %
reverted, in :func:`mountopt.vehicle.presets.paper_2025_calibrated`.

Run ``python -m mountopt.studies.calibration`` (or :func:`calibrate`); the
result says, constraint by constraint, what the closest variant reaches.

The preset violates the claims, so the solve starts infeasible. The frozen
values are the optimum IPOPT reaches with its probing barrier update
(:data:`CALIBRATION_OPTIONS`, 176 iterations, objective 1.197). With the
monotone barrier that :func:`~mountopt.design.solve.solve` now takes from an
infeasible start, it reaches another local optimum that also meets every
claim and is slightly closer to the assumed values (50 iterations, objective
1.142: c_f 787, c_r 1473 N s/m, β 0.348, front vertical D/h 44.2/38.0 mm,
rear 48.6/36.3 mm); ``calibrate(options={})`` gives it. The frozen preset is
kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from mountopt.design.constraints import at_least
from mountopt.design.problem import DesignProblem
from mountopt.design.solve import solve
from mountopt.design.variables import DesignVariable
from mountopt.metrics.closed_form import ParameterExpression
from mountopt.metrics.shape import BandLevel, LevelRatio
from mountopt.studies.claims import near
from mountopt.vehicle.parameter_vector import flatten
from mountopt.vehicle.params import Vehicle
from mountopt.vehicle.presets import paper_2025

__all__ = ["RANGES", "POSITION_RANGES", "SPEED_MARGIN", "PEAK_MARGIN_DB", "claim_constraints",
           "calibration_problem", "calibrate", "CalibrationReport", "CALIBRATION_OPTIONS"]

MOUNTS = ("front_vertical", "rear_vertical", "front_horizontal", "rear_horizontal")
RANGES: dict[str, tuple[float, float, str]] = {
    "c_f": (430.0, 1430.0, "sprung bounce damping ratio 0.15-0.5 (the preset's 1.0 kN s/m: 0.35)"),
    "c_r": (600.0, 2000.0, "sprung bounce damping ratio 0.15-0.5 (the preset's 1.4 kN s/m: 0.35)"),
    "c_pf": (20.0, 500.0, "tyre damping ratio on the hop mode about 0.3-7 %"),
    "c_pr": (20.0, 500.0, "tyre damping ratio on the hop mode about 0.3-7 %"),
    "mounts.*.material.tau": (1e-10, 1e-7, "filled-rubber relaxation times"),
    "mounts.*.material.alpha": (0.05, 0.3, "fractional order of the weak element"),
    "mounts.*.material.beta": (0.15, 0.6, "fractional order of the strong element"),
    "mounts.*.material.rho": (900.0, 1300.0, "natural to filled rubber"),
    "phi": (math.radians(2.0), math.radians(30.0), "swing-arm angle of road motorcycles"),
    "k_sa": (2e7, 5e8, "axial stiffness of steel or aluminium swing arms"),
    **{f"mounts.{m}.{g}": (0.025, 0.06, "cylindrical mounts of 25-60 mm")
       for m in MOUNTS for g in ("D", "h")},
}
"""Assumed values the calibration may move: path -> (lower, upper [SI], why plausible)."""
POSITION_RANGES: dict[str, tuple[float, float, str]] = {
    f"mounts.{m}.on_frame.y": (-0.08, 0.08, "frame brackets within 80 mm of the CoM height")
    for m in MOUNTS}
"""Frame points' y [m] (assumed 0): linear variables, change measured against 50 mm."""
POSITION_SCALE = 0.05
SPEED_MARGIN = 0.02
"""Relative margin of "higher at 10 m/s" (2 %)."""
PEAK_MARGIN_DB = 0.5
"""Margin of "a peak inside the band": band level above each edge value [dB]. The band
level is below the band maximum, so the maximum stands out further (the frozen preset's
rear hop PSD peak has a prominence of 3 dB; a peak needs 1 dB). 1.5 dB is infeasible
within :data:`RANGES`."""
HOP_BAND = (8.0, 30.0)
"""Band of the hop peaks [Hz] whose level is compared across speeds."""
ORDER = 64.0
"""Order q of the power means (within a few per cent of the band maximum)."""


def claim_constraints(speed_margin: float = SPEED_MARGIN,
                      peak_margin_db: float = PEAK_MARGIN_DB) -> list:
    """The failing claims as constraints (module docstring)."""
    out = []
    for dof in ("y_f", "y_r"):
        lvl = {V: BandLevel(dof=dof, speed=V, band=HOP_BAND, n_frequencies=120, order=ORDER,
                            name=f"{dof}_level_V{V:g}") for V in (10.0, 20.0, 30.0)}
        for V in (20.0, 30.0):
            out.append(at_least(LevelRatio(lvl[10.0], lvl[V], name=f"{dof}_10_over_{V:g}"),
                                1.0 + speed_margin))
    lo, hi = near(20.0)
    band = BandLevel(dof="y_r", speed=10.0, band=(lo, hi), n_frequencies=60, quantity="psd",
                     order=ORDER, name="psd_y_r_band")
    for edge, f in (("low", lo), ("high", hi)):
        e = BandLevel(dof="y_r", speed=10.0, band=(f, f), quantity="psd",
                      name=f"psd_y_r_{edge}_edge")
        out.append(at_least(LevelRatio(band, e, name=f"psd_peak_over_{edge}_edge"),
                            10 ** (peak_margin_db / 20)))
    return out


def _change(vehicle: Vehicle) -> ParameterExpression:
    names, values = flatten(vehicle)
    base = dict(zip(names, values))
    first = {p: next(n for n in names if _match(p, n)) for p in RANGES}
    ypaths = list(POSITION_RANGES)

    def fun(P: Any) -> Any:
        total = 1.0
        for n in first.values():
            total = total + ca.log(P[n] / base[n]) ** 2
        for n in ypaths:
            total = total + ((P[n] - base[n]) / POSITION_SCALE) ** 2
        return total
    return ParameterExpression(function=fun, name="calibration_change", unit="-")


def _match(pattern: str, name: str) -> bool:
    a, b = pattern.split("."), name.split(".")
    return len(a) == len(b) and all(x in ("*", y) for x, y in zip(a, b))


def calibration_problem(vehicle: Vehicle | None = None, only: tuple[str, ...] | None = None,
                        **margins: float) -> DesignProblem:
    """The calibration as a :class:`~mountopt.design.problem.DesignProblem` (rod mounts).

    ``only``: keep the constraints whose label starts with one of these
    prefixes (one claim at a time: which claim can be met alone?).
    """
    vehicle = vehicle or paper_2025()
    cons = [c for c in claim_constraints(**margins)
            if only is None or c.label.startswith(tuple(only))]
    variables = [DesignVariable(p, lo, hi) for p, (lo, hi, _) in RANGES.items()]
    variables += [DesignVariable(p, lo, hi, scale="linear")
                  for p, (lo, hi, _) in POSITION_RANGES.items()]
    return DesignProblem(vehicle=vehicle, variables=variables, objective=_change(vehicle),
                         constraints=cons, mount_model="rod",
                         name="paper_calibration")


@dataclass
class CalibrationReport:
    """The solve's outcome: each claim constraint before and after, and the moved values."""

    result: Any
    rows: list[tuple[str, float, float, float]]
    moved: dict[str, tuple[float, float]]

    @property
    def feasible(self) -> bool:
        return bool(self.result.success) and all(a >= b * (1 - 1e-6)
                                                 for _, _, a, b in self.rows)

    def table(self) -> str:
        lines = [f"calibration: IPOPT {self.result.status}; every claim met: {self.feasible}",
                 f"{'constraint':<28}{'preset':>10}{'closest':>10}{'needed':>10}"]
        lines += [f"{n:<28}{b:>10.4f}{a:>10.4f}{lo:>10.4f}" for n, b, a, lo in self.rows]
        lines.append("moved values (preset -> closest variant):")
        lines += [f"  {k:<34}{v0:>12.4g} -> {v1:.4g}" for k, (v0, v1) in self.moved.items()]
        return "\n".join(lines)


CALIBRATION_OPTIONS: dict[str, Any] = {"mu_strategy": "adaptive", "mu_oracle": "probing"}
"""IPOPT's barrier update of the study: the one the frozen preset came from."""


def calibrate(vehicle: Vehicle | None = None, quiet: bool = True,
              only: tuple[str, ...] | None = None, x0: dict | None = None,
              options: dict[str, Any] | None = None, **margins: float) -> CalibrationReport:
    """Solve :func:`calibration_problem` and report (module docstring); ``options``
    (IPOPT's, default :data:`CALIBRATION_OPTIONS`)."""
    prob = calibration_problem(vehicle, only, **margins)
    res = solve(prob, quiet=quiet, refine=False, x0=x0,
                options=CALIBRATION_OPTIONS if options is None else options)
    before = {e.name: e.value for e in res.constraints_before}
    rows = [(e.name, before.get(e.name, math.nan), e.value, e.lower) for e in res.constraints]
    moved = {k: (res.x_before[k], v) for k, v in (res.x or res.last_iterate).items()
             if not np.isclose(v, res.x_before[k], rtol=1e-3, atol=1e-5)}
    return CalibrationReport(res, rows, moved)


if __name__ == "__main__":
    print(calibrate(quiet=False).table())
