"""The motor run-up as files: Campbell map, order cuts, overall level, worst crossings.

:func:`campbell_report` evaluates :meth:`PlanarModel.order_response` of a
vehicle's motor over a speed grid and writes, into a directory:

- ``campbell.png`` / ``campbell.csv``: the map, one CSV row per (order, speed)
  (:meth:`~mountopt.physics.order_response.OrderResponse.columns`);
- ``order_cuts.png`` / ``order_cuts.csv``: each order's level against rpm
  (one column per order, in N and dB), and the overall level (power sum);
- ``crossings.csv``: the worst order crossings inside the band (order, rpm,
  frequency, road speed, level, dB, mount), largest first.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from mountopt.errors import ParameterError
from mountopt.physics.model import PlanarModel
from mountopt.physics.order_response import ORDER_BAND, OrderResponse

__all__ = ["campbell_report", "parse_rpm_range", "crossing_table"]


def parse_rpm_range(text: str) -> np.ndarray:
    """Speeds [rpm] of ``"start:stop:step"`` (stop included), e.g. ``"1000:6000:500"``."""
    parts = str(text).split(":")
    try:
        start, stop, step = (float(x) for x in parts)
    except ValueError:
        raise ParameterError(f"rpm must be START:STOP:STEP in rpm, e.g. 1000:6000:500; got "
                             f"{text!r}.") from None
    if not (np.isfinite([start, stop, step]).all() and 0 < start < stop and step > 0):
        raise ParameterError(f"rpm START:STOP:STEP must satisfy 0 < START < STOP and STEP > 0 "
                             f"[rpm]; got {text!r}.")
    if (stop - start) / step > 1e5:
        raise ParameterError(f"rpm {text!r} gives more than 100000 speeds; take a larger STEP.")
    return np.arange(start, stop + 1e-9 * stop, step)


def crossing_table(rows: list[dict[str, Any]], unit: str = "N") -> str:
    """The worst crossings as a fixed-width text table."""
    head = (f"{'order':>6} {'rpm':>7} {'f [Hz]':>8} {'V [m/s]':>8} {'|F| [' + unit + ']':>12} "
            f"{'dB re 1':>8}  mount")
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['order']:>6g} {r['rpm']:>7.0f} {r['frequency_hz']:>8.1f} "
                     f"{r['road_speed']:>8.2f} {r['level']:>12.4e} {r['level_db']:>8.2f}  "
                     f"{r.get('mount', '-')}")
    return "\n".join(lines)


def _write_rows(path: Path, rows: list[dict[str, Any]]) -> None:
    keys = ["order", "rpm", "frequency_hz", "road_speed", "level", "level_db", "mount"]
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(",".join(keys) + "\n")
        for r in rows:
            fh.write(",".join(str(r.get(k, "")) for k in keys) + "\n")


def campbell_report(vehicle: Any, out: str | Path, rpm: Any = None, *, load: float = 1.0,
                    quantity: str = "mount", band: tuple[float, float] = ORDER_BAND,
                    n_elements: int = 80, jit: bool = False, n_rows: int = 10,
                    model: PlanarModel | None = None) -> tuple[OrderResponse, str]:
    """Evaluate the run-up of ``vehicle.motor`` and write the files (see the module docstring).

    Returns the :class:`OrderResponse` and the worst-crossing table as text.
    """
    import matplotlib.pyplot as plt

    if getattr(vehicle, "motor", None) is None:
        raise ParameterError("campbell: the vehicle has no motor; add a [vehicle.motor] table "
                             "to its file (see the paper_2025 preset).")
    if rpm is None:
        rpm = np.arange(1000.0, vehicle.motor.n_max + 1e-9, 25.0)
    model = model or PlanarModel(vehicle, n_elements=n_elements, jit=jit)
    res = model.order_response(vehicle.motor, rpm, load)
    rows = res.worst_crossings(quantity, band)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    res.to_csv(out / "campbell.csv")
    L = res.level(quantity)
    cols = {"rpm": res.rpm, "road_speed": res.road_speed}
    for i, k in enumerate(res.orders):
        cols[f"order_{k:g}"] = L[i]
        cols[f"order_{k:g}_db"] = 20 * np.log10(np.maximum(L[i], 1e-300))
    cols["overall"] = res.overall_level(quantity)
    np.savetxt(out / "order_cuts.csv", np.column_stack(list(cols.values())), delimiter=",",
               header=",".join(cols), comments="")
    _write_rows(out / "crossings.csv", rows)
    for name, draw in (("campbell", lambda ax: res.campbell(quantity, ax=ax, band=band)),
                       ("order_cuts", lambda ax: res.order_cut(list(res.orders), quantity,
                                                               ax=ax)),
                       ("overall", lambda ax: res.overall(quantity, ax=ax))):
        fig, ax = plt.subplots(figsize=(7.5, 4.8))
        draw(ax)
        fig.tight_layout()
        fig.savefig(out / f"{name}.png", dpi=120)
        plt.close(fig)
    return res, crossing_table(rows[:n_rows], "N m" if quantity == "moment" else "N")
