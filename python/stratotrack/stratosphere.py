"""Deprecated: moved to :mod:`stratotrack.config.presets` (this path stays for one release)."""

from ._moved import moved

__getattr__, __dir__ = moved(__name__, "stratotrack.config.presets")
