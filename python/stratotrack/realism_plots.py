"""Deprecated: moved to :mod:`stratotrack.plot.realism_figures` (this path stays for one release)."""

from ._moved import moved

__getattr__, __dir__ = moved(__name__, "stratotrack.plot.realism_figures")
