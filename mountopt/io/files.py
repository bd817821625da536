"""Reading files so that every failure names the file (and the line, where there is one).

:func:`read_text` turns a file that is not UTF-8 into a
:class:`~mountopt.errors.ConfigError` with the path and the line of the bad
byte; :func:`read_json` adds an empty or malformed JSON document (path, line,
column). A missing or unreadable file stays an :class:`OSError`, whose message
already names the path.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from mountopt.errors import ConfigError

__all__ = ["read_text", "read_json", "parse_json"]


def read_text(path: str | Path, what: str = "file") -> str:
    """The UTF-8 text of ``path``; ConfigError naming the file and line if it is not UTF-8."""
    path = Path(path)
    data = path.read_bytes()
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[:err.start].count(b"\n") + 1
        raise ConfigError(f"the {what} is not UTF-8 text (byte {data[err.start]:#04x} at "
                          f"offset {err.start}); save it as UTF-8.", line=line,
                          path=str(path)) from None


def parse_json(text: str, path: str | Path, what: str = "file", line_offset: int = 0) -> Any:
    """``json.loads(text)``; ConfigError naming the file, line and column if malformed."""
    if not text.strip():
        raise ConfigError(f"the {what} is empty (no JSON document).", path=str(path),
                          line=line_offset + 1 if line_offset else None)
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise ConfigError(f"the {what} is not valid JSON ({err.msg}, column {err.colno}); "
                          "it may be truncated or corrupted.", line=line_offset + err.lineno,
                          path=str(path)) from None


def read_json(path: str | Path, what: str = "file") -> Any:
    """The JSON document of ``path`` (see :func:`read_text` and :func:`parse_json`)."""
    return parse_json(read_text(path, what), path, what)
