"""Old module paths of the flat layout (before the layers of issue 19), kept for one release.

Each old module (``stratotrack.scenario``, ``stratotrack.result``, ...) is a thin shim: importing
it warns with a :class:`DeprecationWarning` naming the new path, and every attribute is looked up
in the new module, so ``from stratotrack.scenario import Scenario`` still works.
"""

from __future__ import annotations

import importlib
import warnings
from typing import Any, Callable, List, Tuple


def moved(old: str, new: str) -> Tuple[Callable[[str], Any], Callable[[], List[str]]]:
    """Warn that ``old`` moved to ``new``; return the ``__getattr__`` and ``__dir__`` of the shim."""
    warnings.warn(f"{old} is deprecated and will be removed in the next release: import {new} "
                  "(or the same name from stratotrack) instead", DeprecationWarning, stacklevel=3)
    target = importlib.import_module(new)

    def __getattr__(name: str) -> Any:
        return getattr(target, name)

    def __dir__() -> List[str]:
        return dir(target)

    return __getattr__, __dir__
