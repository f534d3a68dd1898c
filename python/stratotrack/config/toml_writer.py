"""A small TOML 1.0 writer for the plain data of scenarios and studies.

Writes tables of ``bool``, ``int``, ``float``, ``str``, lists (of those, of lists, of tables as
inline tables) and nested tables. Floats are written with :func:`repr`, the shortest text that
reads back to the same double, so ``tomllib.loads(dumps(d)) == d`` holds exactly (``inf`` and
``nan`` included). Reading uses the standard library's :mod:`tomllib` (``tomli`` before 3.11).
"""

from __future__ import annotations

import math
import re
from typing import Any, List, Mapping

__all__ = ["dumps", "format_key", "format_value"]

_BARE = re.compile(r"[A-Za-z0-9_-]+")
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _string(s: str) -> str:
    out = []
    for ch in s:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def format_key(key: str) -> str:
    """A bare key when TOML allows one, else a quoted key (e.g. ``"controller.k_p"``)."""
    if not isinstance(key, str):
        raise TypeError(f"TOML keys must be strings, got {key!r}")
    return key if _BARE.fullmatch(key) else _string(key)


def _float(x: float) -> str:
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(x)


def format_value(v: Any) -> str:
    """One TOML value (inline form)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return _float(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{format_key(k)} = {format_value(x)}" for k, x in v.items()) + " }" if v else "{}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(format_value(x) for x in v) + "]"
    # numpy scalars and other numbers
    if hasattr(v, "item"):
        return format_value(v.item())
    raise TypeError(f"cannot write {type(v).__name__} {v!r} to TOML")


def _table(d: Mapping[str, Any], prefix: List[str], lines: List[str]) -> None:
    tables = []
    for k, v in d.items():
        if isinstance(v, Mapping):
            tables.append((k, v))
        else:
            lines.append(f"{format_key(k)} = {format_value(v)}")
    for k, v in tables:
        path = prefix + [format_key(k)]
        if lines:
            lines.append("")
        lines.append("[" + ".".join(path) + "]")
        _table(v, path, lines)


def dumps(d: Mapping[str, Any]) -> str:
    """TOML text of a mapping (plain values first, then one ``[table]`` per nested mapping)."""
    lines: List[str] = []
    _table(d, [], lines)
    return "\n".join(lines) + "\n"
