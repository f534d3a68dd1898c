"""Deprecated: moved to :mod:`stratotrack.run.integrators` (this path stays for one release)."""

from ._moved import moved

__getattr__, __dir__ = moved(__name__, "stratotrack.run.integrators")
