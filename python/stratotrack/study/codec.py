"""Deprecated: moved to :mod:`stratotrack.config.codec` (this path stays for one release)."""

from .._moved import moved

__getattr__, __dir__ = moved(__name__, "stratotrack.config.codec")
