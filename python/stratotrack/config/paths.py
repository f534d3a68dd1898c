"""Dotted field paths into a frozen configuration: ``"controller.k_p"``, ``"plant.mass_kg"``,
``"plant.k[2]"`` (an entry of a tuple field), ``"initial.zeta_m[0]"``.

:func:`resolve` checks a path against the dataclasses' fields (generic over every dataclass,
including the members of union-typed fields: the path follows the class of the value in the
base) and returns the leaf type; :func:`set_path` builds the variant with
:func:`dataclasses.replace` at every level (so each level validates itself again);
:func:`flatten` lists every scalar leaf of a configuration with its path.
"""

from __future__ import annotations

import dataclasses
import re
import typing
from typing import Any, Dict, List, Tuple, Union

from ..errors import ConfigurationError
from .checks import renamed
from .codec import config_error, field_hints

__all__ = ["parse_path", "resolve", "get_path", "set_path", "set_paths", "flatten"]

_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")

Segment = Union[str, int]


def parse_path(path: str) -> List[Segment]:
    """``"plant.k[2]"`` -> ``["plant", "k", 2]``."""
    if not isinstance(path, str) or not path:
        raise config_error("path", path, "must be a dotted field path such as 'controller.k_p'")
    out: List[Segment] = []
    for part in path.split("."):
        m = _SEGMENT.fullmatch(part)
        if not m:
            raise config_error(path, part, "not a field name (expected name or name[index])")
        out.append(m.group(1))
        out.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    return out


def resolve(base: Any, path: str) -> Tuple[List[Segment], Any]:
    """Check ``path`` against ``base`` and return ``(segments, leaf type hint)``; an unknown
    field, an index out of range or a path into a non-configuration value is a
    :class:`ConfigurationError` naming the path."""
    segs = parse_path(path)
    obj: Any = base
    hint: Any = type(base)
    done = ""
    for s in segs:
        if isinstance(s, str):
            if not dataclasses.is_dataclass(obj) or isinstance(obj, type):
                raise config_error(path, s, f"{done or 'the base'} is not a configuration table; it has no field {s!r}")
            hints = field_hints(type(obj))
            if s not in hints:
                raise config_error(path, s, f"{type(obj).__name__} ({done or 'the base'}) has no field {s!r}; "
                                            f"its fields: {', '.join(hints)}")
            hint = hints[s]
            obj = getattr(obj, s)
            done = f"{done}.{s}" if done else s
        else:
            if not isinstance(obj, tuple):
                raise config_error(path, s, f"{done} is not a tuple; it cannot be indexed")
            if s >= len(obj):
                raise config_error(path, s, f"{done} has {len(obj)} entries")
            args = typing.get_args(hint)
            hint = args[0] if len(args) == 2 and args[1] is Ellipsis else (args[s] if s < len(args) else Any)
            obj = obj[s]
            done = f"{done}[{s}]"
        if obj is None:
            raise config_error(path, None, f"{done} is None in the base scenario; set it there first")
    return segs, hint


def get_path(obj: Any, segs: List[Segment]) -> Any:
    for s in segs:
        obj = obj[s] if isinstance(s, int) else getattr(obj, s)
    return obj


def set_path(obj: Any, segs: List[Segment], value: Any) -> Any:
    """A copy of ``obj`` with the leaf at ``segs`` replaced (every level rebuilt and validated)."""
    if not segs:
        return value
    s, rest = segs[0], segs[1:]
    if isinstance(s, int):
        items = list(obj)
        items[s] = set_path(items[s], rest, value)
        return tuple(items)
    return dataclasses.replace(obj, **{s: set_path(getattr(obj, s), rest, value)})


def set_paths(obj: Any, changes: List[Tuple[List[Segment], Any]], key: str = "") -> Any:
    """A copy of ``obj`` with every ``(segments, value)`` of ``changes`` applied at once: each
    dataclass on the way is rebuilt (and validated) once, with all its changes, so values that
    are only valid together (a gain condition on k_p and k_z) never meet a half-changed state.
    ``key``: the path of ``obj`` (an error of a part rebuilt there names its path: a plant
    given as ``model`` says ``model.mass_kg``)."""
    if not changes:
        return obj
    for segs, value in changes:
        if not segs:
            return value
    groups: Dict[Segment, List[Tuple[List[Segment], Any]]] = {}
    for segs, value in changes:
        groups.setdefault(segs[0], []).append((segs[1:], value))
    if isinstance(obj, tuple):
        items = list(obj)
        for i, sub in groups.items():
            items[int(i)] = set_paths(items[int(i)], sub, f"{key}[{int(i)}]")
        return tuple(items)
    dot = f"{key}." if key else ""
    parts = {str(k): set_paths(getattr(obj, str(k)), sub, f"{dot}{k}") for k, sub in groups.items()}
    try:
        return dataclasses.replace(obj, **parts)
    except ConfigurationError as e:
        raise renamed(e, key, [f.name for f in dataclasses.fields(obj)]) from None


def flatten(obj: Any, prefix: str = "") -> Dict[str, Any]:
    """Every scalar leaf (bool, int, float, str) of a configuration by its path; tuples give
    ``name[i]`` entries, ``None`` fields nothing."""
    out: Dict[str, Any] = {}
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            out.update(flatten(getattr(obj, f.name), f"{prefix}.{f.name}" if prefix else f.name))
    elif isinstance(obj, tuple):
        for i, x in enumerate(obj):
            out.update(flatten(x, f"{prefix}[{i}]"))
    elif isinstance(obj, (bool, int, float, str)):
        out[prefix] = obj
    return out
