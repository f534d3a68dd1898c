"""Exceptions raised by stratotrack.

::

    StratotrackError
    ├── ConfigurationError (also ValueError)  bad parameter, gain, trajectory, step size
    ├── SimulationError                        a run stopped early; ``.partial`` holds what it recorded
    │   ├── DivergenceError                    a state left its bounds or became NaN/inf
    │   ├── SingularityError                   Euler singularity, airspeed too low (B singular)
    │   └── TrajectoryError                    the reference's Frenet frame degenerates or flips
    └── InternalError                          a bug in stratotrack (a caught Rust panic)

A Ctrl-C during a run raises the built-in ``KeyboardInterrupt`` (with ``.partial`` too).
See ``docs/errors.md`` for causes and fixes.
"""

from __future__ import annotations

from typing import Any, Optional

__all__ = [
    "StratotrackError",
    "ConfigurationError",
    "SimulationError",
    "DivergenceError",
    "SingularityError",
    "TrajectoryError",
    "InternalError",
]


class StratotrackError(Exception):
    """Base class of every stratotrack exception."""


class ConfigurationError(StratotrackError, ValueError):
    """A configuration value is invalid.

    Attributes: ``param`` (dotted name, e.g. ``"plant.rho_kg_m3"``), ``value`` (as text) and
    ``reason``.
    """

    param: Optional[str] = None
    value: Any = None
    reason: Optional[str] = None
    t_s: Optional[float] = None


class SimulationError(StratotrackError):
    """A run stopped before ``t_final_s``.

    Attributes: ``t_s`` (simulated time of the failure, s), ``state`` (which state or signal),
    ``value``, ``limit`` (where a bound was crossed) and ``partial`` (the
    :class:`~stratotrack.SimulationResult` recorded up to the failure).
    """

    t_s: Optional[float] = None
    state: Optional[str] = None
    value: Any = None
    limit: Optional[float] = None
    partial: Any = None


class DivergenceError(SimulationError):
    """A state exceeded its divergence bound or became non-finite."""


class SingularityError(SimulationError):
    """The model became singular: pitch at the Euler singularity, or airspeed too low for B."""


class TrajectoryError(SimulationError):
    """The reference trajectory's Frenet frame degenerates (no curvature) or flips sign."""


class InternalError(StratotrackError):
    """An internal error (a Rust panic caught at the boundary). Please report it."""
