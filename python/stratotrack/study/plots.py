"""Deprecated: moved to :mod:`stratotrack.plot.study_figures` (this path stays for one release)."""

from .._moved import moved

__getattr__, __dir__ = moved(__name__, "stratotrack.plot.study_figures")
