"""Scenario files (TOML): :func:`load_scenario`, :func:`scenario_to_toml`, :func:`loads_scenario`.

A scenario file holds the fields of :class:`~stratotrack.Scenario`: plain values at the top
(``name``, ``attitude_mode``, ``theta_hat0``, ``munk``) and one table per part (``[plant]``,
``[model]``, ``[trajectory]`` with ``kind``, ``[controller]`` with ``kind``, ``[initial]``,
``[limits]``). Units are those of the field names (SI, angles in rad). A key left out takes
its default, so ``[controller]\\nkind = "pid"`` is a complete file. Round trips are exact:
``loads_scenario(scenario_to_toml(s)) == s`` for every scenario.
"""

from __future__ import annotations

import os
import re
import sys
from typing import Any, Callable, Dict, Optional

from ..errors import ConfigurationError
from .scenario import Scenario
from . import toml_writer as tomlw
from .codec import config_error, from_data, to_data

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["load_scenario", "loads_scenario", "scenario_to_toml", "parse_toml", "key_locator"]

_HEADER = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
_KEYLINE = re.compile(r'^\s*("(?:[^"\\]|\\.)*"|[A-Za-z0-9_.\- ]+?)\s*=')
_LINE_COL = re.compile(r"\(at line (\d+), column (\d+)\)")


def _split_key(text: str) -> str:
    """Dotted key of a header or key (quotes removed, spaces around dots dropped)."""
    text = text.strip()
    if text.startswith('"') and text.endswith('"'):
        return text[1:-1]
    return ".".join(part.strip().strip('"') for part in text.split("."))


def key_locator(text: str) -> Callable[[str], Optional[int]]:
    """``locate(dotted_key) -> line`` (1-based) of a key or table header in TOML ``text``; keys
    written inside inline tables or arrays are located at their enclosing key."""
    where: Dict[str, int] = {}
    table = ""
    for n, line in enumerate(text.splitlines(), 1):
        m = _HEADER.match(line)
        if m and "=" not in line.split("]")[0]:
            table = _split_key(m.group(1))
            where.setdefault(table, n)
            continue
        m = _KEYLINE.match(line)
        if m:
            k = _split_key(m.group(1))
            where.setdefault(f"{table}.{k}" if table else k, n)

    def locate(key: str) -> Optional[int]:
        key = re.sub(r"\[\d+\]", "", key)
        while key:
            if key in where:
                return where[key]
            key = key.rpartition(".")[0]
        return None

    return locate


def parse_toml(text: str, source: str = "<string>") -> Dict[str, Any]:
    """``tomllib.loads`` with a :class:`ConfigurationError` (``param`` = the source, ``line``)
    for malformed text."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        m = _LINE_COL.search(str(e))
        err = ConfigurationError(f"{source}: malformed TOML: {e}")
        err.param, err.value, err.reason = source, None, str(e)
        err.line = int(m.group(1)) if m else None  # type: ignore[attr-defined]
        raise err from None
    except RecursionError:
        err = ConfigurationError(f"{source}: malformed TOML: arrays or tables nested too deeply")
        err.param, err.value, err.reason = source, None, "arrays or tables nested too deeply"
        err.line = None  # type: ignore[attr-defined]
        raise err from None


def read_text(path) -> str:
    """The UTF-8 text of the file ``path`` (a ConfigurationError naming ``path`` if it cannot be read)."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as e:
        raise config_error("path", os.fspath(path), f"cannot read the file: {e.strerror}") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise config_error("path", os.fspath(path), f"not UTF-8 text ({e.reason} at byte {e.start})") from None


def scenario_data(scenario: Scenario) -> Dict[str, Any]:
    """The plain tables of a scenario (what :func:`scenario_to_toml` writes)."""
    if not isinstance(scenario, Scenario):
        raise config_error("scenario", scenario, "must be a stratotrack.Scenario")
    return to_data(scenario, Scenario)


def scenario_to_toml(scenario: Scenario) -> str:
    """TOML text of ``scenario`` (exact round trip with :func:`loads_scenario`)."""
    return tomlw.dumps(scenario_data(scenario))


def scenario_from_data(data: Dict[str, Any], key: str = "", locate=lambda k: None) -> Scenario:
    return from_data(Scenario, data, key, locate)


def loads_scenario(text: str, source: str = "<string>") -> Scenario:
    """A :class:`~stratotrack.Scenario` from TOML text (errors name the key and its line)."""
    data = parse_toml(text, source)
    return with_source(lambda: scenario_from_data(data, "", key_locator(text)), source)


def load_scenario(path) -> Scenario:
    """Read a scenario file (see the module documentation)."""
    return loads_scenario(read_text(path), os.fspath(path))


def with_source(build: Callable[[], Any], source: str) -> Any:
    """``build()``, its ConfigurationError prefixed with ``source`` (the file it came from)."""
    try:
        return build()
    except ConfigurationError as e:
        if not str(e).startswith(source):
            e.args = (f"{source}: {e}",) + e.args[1:]
        raise
