"""Tables on disk: a pandas DataFrame as CSV or Parquet, chosen by the suffix.

CSV keeps exact floats and writes a JSON metadata sidecar ``NAME.csv.json``;
Parquet keeps the metadata in the file's schema. Both carry
:func:`~mountopt.io.archive.version_metadata`; sweeps and Pareto fronts use them.
"""

from __future__ import annotations

import importlib.util
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mountopt.errors import ConfigError, MissingDependencyError
from mountopt.io.archive import to_jsonable, version_metadata
from mountopt.io.files import read_json

__all__ = ["save_table", "load_table"]


def _require(module: str, extra: str) -> None:
    if importlib.util.find_spec(module) is None:
        raise MissingDependencyError(f"{module} is not installed; it is needed for this "
                                     "table format. Install it with "
                                     f'pip install "mountopt[{extra}]".')


def _table_format(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".parquet"):
        raise ConfigError(f"table file {str(path)!r}: the suffix must be .csv or .parquet; got "
                          f"{suffix or 'none'!r}.")
    return suffix[1:]


def _sidecar(path: Path) -> Path:
    return path.with_name(path.name + ".json")


def save_table(df: Any, path: str | Path, metadata: Mapping[str, Any] | None = None) -> Path:
    """Write a DataFrame as CSV or Parquet (by the suffix of ``path``), with metadata.

    Parameters
    ----------
    df : pandas.DataFrame
        Flat columns; a non-default index is stored too.
    path : str or Path
        ``*.csv``: floats at repr precision (they read back bit-exactly), the
        metadata in a sidecar ``*.csv.json``. ``*.parquet``: the metadata in
        the file's schema (needs pyarrow: ``pip install "mountopt[parquet]"``).
    metadata : mapping, optional
        JSON-able extras, stored beside :func:`version_metadata`.

    Returns
    -------
    Path
    """
    path = Path(path)
    fmt = _table_format(path)
    _require("pandas", "parquet")
    import pandas as pd
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"save_table: expected a pandas DataFrame; got {type(df).__name__}.")
    meta = version_metadata(**to_jsonable(dict(metadata or {})))
    default_index = isinstance(df.index, pd.RangeIndex) and df.index.start == 0 \
        and df.index.step == 1 and df.index.name is None
    if fmt == "parquet":
        _require("pyarrow", "parquet")
        import pyarrow as pa
        import pyarrow.parquet as pq
        table = pa.Table.from_pandas(df, preserve_index=not default_index)
        schema_meta = dict(table.schema.metadata or {})
        schema_meta[b"mountopt"] = json.dumps(meta, allow_nan=False).encode()
        pq.write_table(table.replace_schema_metadata(schema_meta), path)
        return path
    if isinstance(df.columns, pd.MultiIndex):
        raise ValueError("save_table: CSV needs flat column names; use .parquet or flatten "
                         "the columns.")
    index = None if default_index else [n if n is not None else f"level_{i}"
                                        for i, n in enumerate(df.index.names)]
    out = df if default_index else df.rename_axis(index)
    out.to_csv(path, index=not default_index)
    kinds = {str(c): ("string" if (df[c].dtype == object or isinstance(df[c].dtype,
                                                                        pd.StringDtype))
                      else str(df[c].dtype)) for c in df.columns}
    side = {"format": "mountopt.table", "metadata": meta, "index": index, "dtypes": kinds}
    _sidecar(path).write_text(json.dumps(side, indent=1, allow_nan=False) + "\n",
                              encoding="utf-8")
    return path


def load_table(path: str | Path) -> Any:
    """Read a table written by :func:`save_table`; its metadata is in ``df.attrs["mountopt"]``."""
    path = Path(path)
    fmt = _table_format(path)
    _require("pandas", "parquet")
    import pandas as pd
    if fmt == "parquet":
        _require("pyarrow", "parquet")
        import pyarrow.parquet as pq
        if not path.is_file():
            raise FileNotFoundError(f"no table file {str(path)!r}")
        try:
            table = pq.read_table(path)
        except (ValueError, OSError) as err:          # pyarrow's ArrowInvalid is a ValueError
            raise ConfigError(f"not a readable Parquet table: {err}", path=str(path)) from None
        df = table.to_pandas()
        raw = (table.schema.metadata or {}).get(b"mountopt")
        df.attrs["mountopt"] = json.loads(raw) if raw else {}
        return df
    side = read_json(_sidecar(path), "table sidecar") if _sidecar(path).is_file() else {}
    if not isinstance(side, dict):
        raise ConfigError("the table sidecar is not a JSON object.", path=str(_sidecar(path)))
    kw: dict[str, Any] = {}
    if int(pd.__version__.split(".")[0]) < 3:      # exact floats (pandas 3: the default)
        kw["float_precision"] = "round_trip"
    strings = [c for c, k in side.get("dtypes", {}).items() if k == "string"]
    if strings:
        kw["dtype"] = {c: str for c in strings}
    index = side.get("index")
    try:
        df = pd.read_csv(path, **kw)
    except (ValueError, UnicodeDecodeError) as err:   # pandas' EmptyDataError, ParserError
        raise ConfigError(f"not a readable CSV table: {' '.join(str(err).split())}",
                          path=str(path)) from None
    if index:
        df = df.set_index(index)
    df.attrs["mountopt"] = side.get("metadata", {})
    return df
