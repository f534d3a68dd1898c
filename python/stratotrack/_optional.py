"""Optional dependencies: import one, or fail with a one-line message naming the extra.

>>> pd = require("pandas", extra="pandas", feature="to_dataframe()")
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["require"]


def require(module: str, extra: str, feature: str) -> ModuleType:
    """Import ``module``; if it is not installed raise an ``ImportError`` whose one-line message
    says that ``feature`` needs it and to ``pip install "stratotrack[extra]"``."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise ImportError(f'{feature} needs {module}, which is not installed: pip install "stratotrack[{extra}]"') from None
