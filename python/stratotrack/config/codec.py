"""Frozen configuration dataclasses <-> plain data (the tables of a TOML file), generically.

The fields of a dataclass and their types come from its annotations
(:func:`typing.get_type_hints`), so a new configuration dataclass needs no code here. A field
whose type is a union of dataclasses (the trajectory, the controller gains, ...) is written as a
table with a ``kind`` tag; the tags live in a small registry::

    from stratotrack.study import register_kind
    register_kind(MyGains, "my-gains")   # [controller] kind = "my-gains"

A class that is not registered is tagged with the ``"kind"`` of its ``to_config()`` (the
convention of the configuration classes), or else its class name. ``None`` (an ``Optional`` field)
is written by leaving the key out (TOML has no null), so a field may only be ``None`` when its
default is ``None``.

Reading is strict: an unknown key, a missing ``kind`` or a value of the wrong type is a
:class:`~stratotrack.errors.ConfigurationError` whose ``param`` is the dotted key
(``"controller.k_p"``); errors raised by the dataclass itself (ranges, gain conditions) are
re-raised with the dotted key of the table too.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from typing import Any, Callable, Dict, List, Optional, Tuple, Type, Union

from ..errors import ConfigurationError
from .checks import short_repr, warn_renamed

__all__ = ["register_kind", "kind_of", "to_data", "from_data", "convert", "field_hints", "config_error"]

_KIND_OF: Dict[type, str] = {}
_CLASS_OF: Dict[str, type] = {}


def register_kind(cls: type, kind: str) -> None:
    """Tag ``cls`` (a dataclass) as ``kind`` in the ``kind = "..."`` key of its TOML table."""
    if not dataclasses.is_dataclass(cls) or not isinstance(cls, type):
        raise TypeError(f"{cls!r} is not a dataclass")
    old = _CLASS_OF.get(kind)
    if old is not None and old is not cls:
        raise ValueError(f"kind {kind!r} is already registered for {old.__name__}")
    _KIND_OF[cls] = kind
    _CLASS_OF[kind] = cls


def kind_of(cls: type) -> str:
    """The ``kind`` tag of ``cls``: the registered one, else its ``kind`` class attribute, else the ``"kind"`` its default
    instance's ``to_config()`` reports (the convention of the configuration classes), else the
    class name. The first lookup registers the answer."""
    if cls not in _KIND_OF:
        declared = getattr(cls, "kind", None)  # the configuration classes declare it (a ClassVar)
        if isinstance(declared, str) and declared and declared not in _CLASS_OF:
            register_kind(cls, declared)
            return declared
        kind = cls.__name__
        try:
            k = cls().to_config().get("kind")
            if isinstance(k, str) and k and k not in _CLASS_OF:
                kind = k
        except Exception:  # no defaults, no to_config: the class name
            pass
        register_kind(cls, kind)
    return _KIND_OF[cls]


def config_error(param: str, value: Any, reason: str, line: Optional[int] = None,
                 value_is_text: bool = False) -> ConfigurationError:
    """A :class:`ConfigurationError` with ``param``, ``value``, ``reason`` (and ``line``);
    ``value_is_text``: ``value`` is already the text of the value (of another error)."""
    text = str(value) if value_is_text else short_repr(value)
    where = f" (line {line})" if line is not None else ""
    e = ConfigurationError(f"invalid {param} = {text}{where}: {reason}")
    e.param, e.value, e.reason = param, text, reason
    e.line = line  # type: ignore[attr-defined]
    return e


_HINTS: Dict[type, Dict[str, Any]] = {}


def field_hints(cls: type) -> Dict[str, Any]:
    """Resolved type of every dataclass field of ``cls`` (cached)."""
    if cls not in _HINTS:
        hints = typing.get_type_hints(cls)
        _HINTS[cls] = {f.name: hints.get(f.name, Any) for f in dataclasses.fields(cls)}
    return _HINTS[cls]


def _union_args(hint) -> Optional[Tuple[Any, ...]]:
    """The alternatives of a union type; for a base class that is not a dataclass itself (such
    as ``ControllerGains``), its dataclass subclasses."""
    origin = typing.get_origin(hint)
    if origin is Union or origin is getattr(types, "UnionType", Union):
        return typing.get_args(hint)
    if isinstance(hint, type) and not _is_dc(hint) and hint.__subclasses__():
        subs: List[type] = []
        todo: List[type] = list(hint.__subclasses__())
        while todo:
            c = todo.pop(0)
            todo.extend(c.__subclasses__())
            if _is_dc(c) and c not in subs:
                subs.append(c)
        return tuple(subs) or None
    return None


def _is_dc(t) -> bool:
    return isinstance(t, type) and dataclasses.is_dataclass(t)


# ------------------------------------------------------------------------------------- writing
def _needs_kind(hint, cls) -> bool:
    """Whether a value of ``cls`` in a field of type ``hint`` must carry its ``kind`` tag (the
    hint does not fix the class: a union of several dataclasses, or no hint)."""
    if hint is cls:
        return False
    args = _union_args(hint)
    if args is not None:
        return len([a for a in args if a is not type(None)]) != 1
    return True


def to_data(obj: Any, hint: Any = None) -> Any:
    """Plain data (dicts, lists, scalars) of a configuration value; dataclasses become dicts
    (with ``kind`` when ``hint`` does not fix the class), ``None`` fields are left out."""
    if _is_dc(type(obj)):
        out: Dict[str, Any] = {}
        if _needs_kind(hint, type(obj)):
            out["kind"] = kind_of(type(obj))
        for name, h in field_hints(type(obj)).items():
            v = getattr(obj, name)
            if v is None:
                continue
            out[name] = to_data(v, h)
        return out
    if isinstance(obj, (tuple, list)):
        args = typing.get_args(hint) if typing.get_origin(hint) in (tuple, list) else ()
        sub = args[0] if len(args) == 2 and args[1] is Ellipsis or typing.get_origin(hint) is list else None
        return [to_data(x, sub if sub is not None else (args[i] if i < len(args) else None))
                for i, x in enumerate(obj)]
    if isinstance(obj, dict):
        args = typing.get_args(hint)
        return {str(k): to_data(v, args[1] if len(args) == 2 else None) for k, v in obj.items()}
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)):  # numpy scalar
        return obj.item()
    return obj


# ------------------------------------------------------------------------------------- reading
def _type_name(hint) -> str:
    if hint is float:
        return "a real number"
    if hint is int:
        return "an integer"
    if hint is bool:
        return "true or false"
    if hint is str:
        return "a string"
    return getattr(hint, "__name__", str(hint))


def convert(hint: Any, v: Any, key: str, locate: Callable[[str], Optional[int]] = lambda k: None) -> Any:
    """Check ``v`` against the type ``hint`` and convert it (lists to tuples, tables to
    dataclasses, integers to floats where a float is expected); ``key`` names it in errors,
    ``locate(key)`` gives its line in the source file (or None)."""
    if hint is Any or hint is None:
        return v
    if hint is float:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise config_error(key, v, "must be a real number", locate(key))
        try:
            return float(v)
        except OverflowError:
            raise config_error(key, v, "too large for a float", locate(key)) from None
    if hint is int:
        if isinstance(v, bool) or not isinstance(v, int):
            if isinstance(v, float) and math.isfinite(v) and v == int(v):
                return int(v)
            raise config_error(key, v, "must be an integer", locate(key))
        return v
    if hint is bool:
        if not isinstance(v, bool):
            raise config_error(key, v, "must be true or false", locate(key))
        return v
    if hint is str:
        if not isinstance(v, str):
            raise config_error(key, v, "must be a string", locate(key))
        return v
    args = _union_args(hint)
    if args is not None:
        options = [a for a in args if a is not type(None)]
        if v is None and len(options) < len(args):
            return None
        if len(options) == 1:
            return convert(options[0], v, key, locate)
        if all(_is_dc(a) for a in options):
            return _from_union(options, v, key, locate)
        for a in options:  # e.g. Union[int, str]: the first that accepts v
            try:
                return convert(a, v, key, locate)
            except ConfigurationError:
                pass
        raise config_error(key, v, f"must be one of {', '.join(_type_name(a) for a in options)}", locate(key))
    if _is_dc(hint):
        return from_data(hint, v, key, locate)
    origin = typing.get_origin(hint)
    if origin in (tuple, list):
        if isinstance(v, (str, bytes, dict)) or not isinstance(v, (list, tuple)):
            raise config_error(key, v, "must be an array", locate(key))
        args = typing.get_args(hint)
        if origin is list or (len(args) == 2 and args[1] is Ellipsis):
            sub = args[0] if args else Any
            items = [convert(sub, x, f"{key}[{i}]", locate) for i, x in enumerate(v)]
        elif args:
            if len(v) != len(args):
                raise config_error(key, v, f"must have exactly {len(args)} entries, got {len(v)}", locate(key))
            items = [convert(a, x, f"{key}[{i}]", locate) for i, (a, x) in enumerate(zip(args, v))]
        else:
            items = list(v)
        return tuple(items) if origin is tuple else items
    if origin is dict:
        if not isinstance(v, dict):
            raise config_error(key, v, "must be a table", locate(key))
        kt, vt = (typing.get_args(hint) + (Any, Any))[:2]
        return {k: convert(vt, x, f"{key}.{k}", locate) for k, x in v.items()}
    return v


def _from_union(options: List[type], v: Any, key: str, locate) -> Any:
    if not isinstance(v, dict):
        raise config_error(key, v, "must be a table", locate(key))
    kinds = {kind_of(c): c for c in options}
    if "kind" not in v:
        raise config_error(f"{key}.kind", None, f"missing: one of {sorted(kinds)}", locate(key))
    kind = v["kind"]
    if isinstance(kind, str) and kind not in kinds:  # the core's own names ("dryden" for Dryden)
        kind = {k.lower(): k for k in kinds}.get(kind.lower(), kind)
    if kind not in kinds:  # a former name of a kind (a class's deprecated_kinds) still reads, with a warning
        for c in options:
            if kind in getattr(c, "deprecated_kinds", ()):
                warn_renamed(f"{key}.kind = {kind!r}", repr(kind_of(c)), stacklevel=2)
                kind = kind_of(c)
                break
    if kind not in kinds:
        raise config_error(f"{key}.kind", kind, f"must be one of {sorted(kinds)}", locate(f"{key}.kind"))
    return from_data(kinds[kind], {k: x for k, x in v.items() if k != "kind"}, key, locate)


def from_data(cls: Type[Any], data: Any, key: str = "", locate: Callable[[str], Optional[int]] = lambda k: None):
    """Build dataclass ``cls`` from a table: unknown keys and wrong types are errors, missing
    keys take the field's default. ``key`` is the dotted name of the table (``""`` at the top)."""
    name = key or "file"
    if not isinstance(data, dict):
        raise config_error(name, data, f"must be a table of {cls.__name__} fields", locate(key))
    hints = field_hints(cls)
    dot = f"{key}." if key else ""
    for k in data:
        if k not in hints:
            if k == "kind" and data[k] == kind_of(cls):
                continue
            fields = ", ".join(hints)
            raise config_error(f"{dot}{k}", data[k], f"unknown key ({cls.__name__} has: {fields})", locate(f"{dot}{k}"))
    kwargs = {k: convert(hints[k], x, f"{dot}{k}", locate) for k, x in data.items() if k in hints}
    try:
        return cls(**kwargs)
    except ConfigurationError as e:
        if getattr(e, "line", None) is not None or key == "":
            raise
        raise _rekey(e, key, hints, locate) from e


def _rekey(e: ConfigurationError, key: str, hints, locate) -> ConfigurationError:
    """The error of a dataclass built from table ``key``, its ``param`` made the dotted key of
    the file (the dataclass names itself its own way, e.g. ``airship.mass_kg``)."""
    param = str(getattr(e, "param", None) or "")
    rest = param.partition(".")[2] if "." in param else param
    if param.startswith(f"{key}."):
        new = param
    elif rest.split("[")[0].split(".")[0] in hints:
        new = f"{key}.{rest}"
    else:
        new = key
    reason = str(getattr(e, "reason", None) or e)
    value = getattr(e, "value", None)
    return config_error(new, value, reason, locate(new), value_is_text=value is not None)
