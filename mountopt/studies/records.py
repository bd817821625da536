"""Table rows of study results, shared by sweeps and Pareto fronts: the row of one
optimisation result and a tidy DataFrame of rows."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

__all__ = ["records_frame", "result_record"]


def records_frame(records: Sequence[dict]) -> Any:
    """A tidy pandas DataFrame of study records (keys starting with ``_`` left out)."""
    import pandas as pd
    return pd.DataFrame([{k: v for k, v in r.items() if not k.startswith("_")}
                         for r in records])


def result_record(r: Any) -> dict[str, Any]:
    """The table row of an OptimizationResult: ``objective``, the metrics after (NaN if
    it failed), the design ``x.<name>`` (IPOPT's last iterate if it failed),
    ``success``, ``status``, ``message`` and ``nit``."""
    rec: dict[str, Any] = {"objective": float(r.objective_after) if r.success else math.nan}
    for k, v in (r.metrics_after or {}).items():
        rec[k] = float(v) if r.success else math.nan
    x = r.x if r.success else r.last_iterate
    for k, v in (x or {}).items():
        rec[f"x.{k}"] = float(v)
    rec.update(success=bool(r.success), status=str(r.status), message=str(r.message),
               nit=int(r.nit))
    return rec
