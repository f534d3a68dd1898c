"""Deprecated: moved to :mod:`stratotrack.config.scenario`, :mod:`stratotrack.config.trajectories`,
:mod:`stratotrack.config.controllers` and :mod:`stratotrack.config.presets` (this path stays for one release)."""

from ._moved import moved

__getattr__, __dir__ = moved(__name__, "stratotrack.config.scenario", "stratotrack.config.trajectories",
                             "stratotrack.config.controllers", "stratotrack.config.presets", "stratotrack.config.checks")
