"""Type and shape checks shared by the configuration dataclasses and the run arguments.

Every check raises :class:`~stratotrack.errors.ConfigurationError` with ``param`` (the dotted
name of the input), ``value`` (as text) and ``reason`` set. A configuration dataclass names its
fields by their path in a :class:`~stratotrack.Scenario` (``plant.mass_kg``, ``controller.k_p``,
``trajectory.radius_m``: the paths sweeps use); where the scenario holds it elsewhere (an
:class:`~stratotrack.AirshipParams` as ``model``), the code that builds it there renames the
error with :func:`renamed`.
"""

from __future__ import annotations

import math
import numbers
import warnings
from collections.abc import Mapping, Set
from typing import Any, Iterable, Sequence, Tuple

import numpy as np

from ..errors import ConfigurationError

__all__ = ["short_repr", "invalid", "finite_real", "finite_vector", "flag", "coerce_fields"]


def short_repr(value: Any) -> str:
    """``repr(value)``, never raising and at most ~100 characters."""
    try:
        r = repr(value)
    except Exception:  # e.g. an int too large for str() on Python >= 3.11
        r = f"<unprintable {type(value).__name__}>"
    return r if len(r) <= 100 else r[:97] + "..."


def invalid(param: str, value: Any, reason: str) -> ConfigurationError:
    """The error for ``param = value`` (not raised)."""
    text = short_repr(value)
    e = ConfigurationError(f"invalid {param} = {text}: {reason}")
    e.param, e.value, e.reason = param, text, reason
    return e


def finite_real(param: str, v: Any) -> float:
    """``v`` as a finite float. Refused: strings, booleans (Python's and numpy's), complex
    numbers (Python's and numpy's: ``float()`` would drop the imaginary part) and non-numeric
    numpy values."""
    if type(v) is float or type(v) is int:  # the common case, fast (bool is not int here)
        try:
            f = float(v)
        except OverflowError:
            raise invalid(param, v, "must be finite (too large for a float)") from None
        if not math.isfinite(f):
            raise invalid(param, v, "must be finite")
        return f
    if isinstance(v, (str, bytes, bool, np.bool_)):
        raise invalid(param, v, "must be a real number")
    if isinstance(v, (np.generic, np.ndarray)) and v.dtype.kind not in "iuf":
        raise invalid(param, v, f"must be a real number (numpy dtype {v.dtype} is not)")
    if isinstance(v, numbers.Complex) and not isinstance(v, numbers.Real):
        raise invalid(param, v, "must be a real number (not complex)")
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise invalid(param, v, "must be a real number") from None
    except OverflowError:
        raise invalid(param, v, "must be finite (too large for a float)") from None
    if not math.isfinite(f):
        raise invalid(param, v, "must be finite")
    return f


def override(param: str, v: Any, default: Any, cls: type, what: str) -> Any:
    """An optional override of a scenario's part: ``None`` keeps ``default``, ``False`` means
    none, an instance of ``cls`` replaces it; anything else is refused naming ``param``."""
    if v is None:
        return default
    if v is False:
        return None
    if isinstance(v, cls):
        return v
    raise invalid(param, v, f"must be a {what}, None or False")


def flag(param: str, v: Any) -> bool:
    """``v`` as a Python bool: ``True``/``False`` and numpy's ``np.True_``/``np.False_`` are
    accepted; anything else (strings such as ``"no"``, integers, None) is refused, not taken for
    its truth value."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    raise invalid(param, v, "must be True or False (a bool)")


def finite_vector(param: str, v: Any, n: int) -> Tuple[float, ...]:
    """``v`` as a tuple of ``n`` finite floats. ``v`` must be ordered: a set or a mapping
    (whose iteration order says nothing about which entry is which) is refused."""
    if isinstance(v, (str, bytes)):
        raise invalid(param, v, f"must be a sequence of {n} numbers")
    if isinstance(v, (Set, Mapping)):
        raise invalid(param, v, f"must be an ordered sequence of {n} numbers (a {type(v).__name__} has no order)")
    try:
        items = list(v)
    except TypeError:
        raise invalid(param, v, f"must be a sequence of {n} numbers") from None
    if len(items) != n:
        raise invalid(param, v, f"must have exactly {n} entries, got {len(items)}")
    return tuple(finite_real(f"{param}[{i}]", x) for i, x in enumerate(items))


def coerce_fields(obj: Any, prefix: str, scalars: Iterable[str] = (), vectors: Sequence[Tuple[str, int]] = ()) -> None:
    """Convert fields in place (frozen dataclass) to floats / tuples of floats."""
    for name in scalars:
        object.__setattr__(obj, name, finite_real(f"{prefix}.{name}", getattr(obj, name)))
    for name, n in vectors:
        object.__setattr__(obj, name, finite_vector(f"{prefix}.{name}", getattr(obj, name), n))


def positive(obj: Any, prefix: str, names: Iterable[str]) -> None:
    """Each field of ``names`` (already a float) must be > 0."""
    for name in names:
        v = getattr(obj, name)
        if not v > 0.0:
            raise invalid(f"{prefix}.{name}", v, "must be > 0")


def non_negative(param: str, values: Sequence[float], reason: str = "must be >= 0") -> None:
    """Each entry of ``values`` must be >= 0 (``param[i]`` names the first that is not)."""
    for i, v in enumerate(values):
        if not v >= 0.0:
            raise invalid(f"{param}[{i}]", v, reason)


def renamed(e: ConfigurationError, key: str, fields: Iterable[str]) -> ConfigurationError:
    """The error of a dataclass built as the part ``key`` of a configuration (``model``), its
    ``param`` made the path of that part: ``plant.mass_kg`` becomes ``model.mass_kg`` when
    ``mass_kg`` is one of ``fields``; a ``param`` already under ``key`` stays."""
    param = str(getattr(e, "param", None) or "")
    if not key or param == key or param.startswith(f"{key}.") or param.startswith(f"{key}["):
        return e
    rest = param.partition(".")[2] if "." in param else param
    new = f"{key}.{rest}" if rest.split("[")[0].split(".")[0] in set(fields) else key
    value, reason = getattr(e, "value", None), str(getattr(e, "reason", None) or e)
    out = ConfigurationError(f"invalid {new} = {value}: {reason}")
    out.param, out.value, out.reason = new, value, reason
    for k, v in vars(e).items():  # e.g. the line of a file
        if k not in ("param", "value", "reason"):
            setattr(out, k, v)
    out.__cause__ = e.__cause__  # e.g. the TrajectoryError of a reference undefined at t = 0
    return out


def warn_renamed(old: str, new: str, stacklevel: int = 3) -> None:
    """The DeprecationWarning of a former spelling (``old``) still read for one release."""
    warnings.warn(f"{old} is deprecated and will be removed in the next release: use {new}", DeprecationWarning,
                  stacklevel=stacklevel)
