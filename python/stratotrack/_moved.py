"""Old module paths of the flat layout (before the layers of issue 19), kept for one release.

Each old module (``stratotrack.scenario``, ``stratotrack.result``, ...) is a thin shim: importing
it warns with a :class:`DeprecationWarning` naming the new path, and every attribute is looked up
in the new module, so ``from stratotrack.scenario import Scenario`` still works.
"""

from __future__ import annotations

import importlib
import warnings
from typing import Any, Callable, List, Tuple


def moved(old: str, new: str, *more: str) -> Tuple[Callable[[str], Any], Callable[[], List[str]]]:
    """Warn that ``old`` moved to ``new`` (and, for some of its names, to the modules ``more``);
    return the ``__getattr__`` and ``__dir__`` of the shim, which look names up in that order."""
    where = " / ".join((new,) + more)
    warnings.warn(f"{old} is deprecated and will be removed in the next release: import {where} "
                  "(or the same name from stratotrack) instead", DeprecationWarning, stacklevel=3)
    targets = [importlib.import_module(m) for m in (new,) + more]

    def __getattr__(name: str) -> Any:
        if name == "__all__":
            return [n for t in targets for n in getattr(t, "__all__", ())]
        for t in targets:
            if hasattr(t, name):
                return getattr(t, name)
        raise AttributeError(f"module {old!r} has no attribute {name!r}")

    def __dir__() -> List[str]:
        return sorted({n for t in targets for n in dir(t)})

    return __getattr__, __dir__
