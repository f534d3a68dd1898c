"""Deprecated: moved to :mod:`stratotrack.experiments.stratosphere_study` (this path stays for one release)."""

from ._moved import moved

__getattr__, __dir__ = moved(__name__, "stratotrack.experiments.stratosphere_study")
