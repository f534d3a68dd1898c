"""The reference trajectories of a :class:`~stratotrack.Scenario`, and their registry.

Each trajectory is a frozen dataclass deriving from :class:`Trajectory` with a ``kind`` (the key
of the core's configuration dict and of the ``[trajectory]`` table of a scenario file) and a
``to_config()``. :data:`TRAJECTORY_TYPES` lists them, as ``controllers.CONTROLLER_TYPES`` lists
the controllers; adding one is its class here, its line in :data:`TRAJECTORY_TYPES` and its
Rust side (``reference/desired/``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar, Dict, Optional, Tuple, Type

from .checks import coerce_fields, finite_real, invalid, positive

__all__ = ["Trajectory", "Helix", "Line", "Fourier", "circle", "TRAJECTORY_TYPES", "TRAJECTORIES", "AXES"]


class Trajectory:
    """Base class of the trajectory configurations (not instantiated itself)."""

    #: Key of the trajectory in the core's configuration dict (``{"kind": ...}``).
    kind: ClassVar[str]

    def to_config(self) -> Dict[str, Any]:
        """The plain dict the Rust core reads (with ``"kind"``)."""
        raise NotImplementedError

    def initial_speed_m_s(self) -> Optional[float]:
        """The path's speed at t = 0 (m/s; the default Dryden reference airspeed), or None
        where it is not computed."""
        raise NotImplementedError


@dataclass(frozen=True)
class Helix(Trajectory):
    """``zeta_c = [cx + R sin(w t + ph), cy + R cos(w t + ph), cz - climb t]`` (m, NED).

    The default is the paper's helix ``[500 sin(0.01t), 500 cos(0.01t), -2t - 20000]``: it climbs
    at 2 m/s (z down) while turning counter-clockwise seen from above (sigma = -1)."""

    radius_m: float = 500.0
    rate_rad_s: float = 0.01
    climb_m_s: float = 2.0
    center_m: Tuple[float, float, float] = (0.0, 0.0, -20000.0)
    phase_rad: float = 0.0

    kind: ClassVar[str] = "helix"

    def __post_init__(self):
        coerce_fields(self, "trajectory", ("radius_m", "rate_rad_s", "climb_m_s", "phase_rad"), (("center_m", 3),))
        positive(self, "trajectory", ("radius_m",))
        if self.rate_rad_s == 0.0:
            raise invalid("trajectory.rate_rad_s", self.rate_rad_s, "must be nonzero (a zero rate is a fixed point; use a Line)")

    def to_config(self) -> dict:
        return {"kind": "helix", **{f.name: getattr(self, f.name) for f in dataclasses.fields(self)}}

    def initial_speed_m_s(self) -> Optional[float]:
        return math.hypot(self.radius_m * self.rate_rad_s, self.climb_m_s)


def circle(radius_m: float = 500.0, rate_rad_s: float = 0.01, center_m=(0.0, 0.0, -20000.0)) -> Helix:
    """A level circle (a helix that does not climb)."""
    return Helix(radius_m=radius_m, rate_rad_s=rate_rad_s, climb_m_s=0.0, center_m=center_m)


@dataclass(frozen=True)
class Line(Trajectory):
    """A straight line at constant velocity (use ``attitude_mode="level"``: a line has no
    Frenet frame)."""

    start_m: Tuple[float, float, float] = (0.0, 0.0, -20000.0)
    velocity_m_s: Tuple[float, float, float] = (5.0, 0.0, 0.0)

    kind: ClassVar[str] = "line"

    def __post_init__(self):
        coerce_fields(self, "trajectory", (), (("start_m", 3), ("velocity_m_s", 3)))
        if not math.sqrt(sum(v * v for v in self.velocity_m_s)) > 0.0:
            raise invalid("trajectory.velocity_m_s", self.velocity_m_s, "speed must be > 0 (the desired attitude is undefined at rest)")

    def to_config(self) -> dict:
        return {"kind": "line", "start_m": self.start_m, "velocity_m_s": self.velocity_m_s}

    def initial_speed_m_s(self) -> Optional[float]:
        return math.sqrt(sum(v * v for v in self.velocity_m_s))


AXES = {"x": 0, "n": 0, "north": 0, "y": 1, "e": 1, "east": 1, "z": 2, "d": 2, "down": 2}


@dataclass(frozen=True)
class Fourier(Trajectory):
    """Any smooth path as a line plus sinusoids:
    ``zeta_c(t) = offset_m + velocity_m_s t + sum_k a_k sin(w_k t + ph_k) e_axis_k`` (m, NED).

    ``terms`` is a sequence of ``(axis, amplitude_m, omega_rad_s, phase_rad)`` with ``axis`` 0/1/2
    or ``"x"``/``"y"``/``"z"`` (north, east, down); at most 64 terms. Derivatives are exact. The
    paper's helix is ``Fourier(offset_m=(0, 0, -20000), velocity_m_s=(0, 0, -2),
    terms=[("x", 500, 0.01, 0), ("y", 500, 0.01, pi/2)])``; a figure-eight is
    ``[("x", 400, 0.01, 0), ("y", 200, 0.02, 0)]``. In Frenet mode the path must curve and keep
    the third component of its binormal away from zero (a frame flip is a TrajectoryError)."""

    offset_m: Tuple[float, float, float] = (0.0, 0.0, -20000.0)
    velocity_m_s: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    terms: Tuple[Tuple[float, float, float, float], ...] = ()

    kind: ClassVar[str] = "fourier"

    def __post_init__(self):
        coerce_fields(self, "trajectory", (), (("offset_m", 3), ("velocity_m_s", 3)))
        if isinstance(self.terms, (str, bytes)):
            raise invalid("trajectory.terms", self.terms, "must be a sequence of (axis, amplitude_m, omega_rad_s, phase_rad)")
        try:
            raw = list(self.terms)
        except TypeError:
            raise invalid("trajectory.terms", self.terms, "must be a sequence of (axis, amplitude_m, omega_rad_s, phase_rad)") from None
        if len(raw) > 64:
            raise invalid("trajectory.terms", len(raw), "at most 64 terms")
        terms = []
        for k, t in enumerate(raw):
            name = f"trajectory.terms[{k}]"
            try:
                axis, amp, omega, phase = t
            except (TypeError, ValueError):
                raise invalid(name, t, "must be (axis, amplitude_m, omega_rad_s, phase_rad)") from None
            if isinstance(axis, str):
                if axis.lower() not in AXES:
                    raise invalid(f"{name}.axis", axis, 'must be 0, 1, 2 or "x", "y", "z"')
                axis = AXES[axis.lower()]
            elif isinstance(axis, bool) or axis not in (0, 1, 2):
                raise invalid(f"{name}.axis", axis, 'must be 0, 1, 2 or "x", "y", "z"')
            terms.append((float(int(axis)), finite_real(f"{name}.amplitude_m", amp), finite_real(f"{name}.omega_rad_s", omega),
                          finite_real(f"{name}.phase_rad", phase)))
        object.__setattr__(self, "terms", tuple(terms))

    def to_config(self) -> dict:
        return {"kind": "fourier", "offset_m": self.offset_m, "velocity_m_s": self.velocity_m_s, "terms": self.terms}

    def initial_speed_m_s(self) -> Optional[float]:
        return None  # not computed for a Fourier path


#: Every trajectory configuration, in the order of the core's ``Desired`` variants.
TRAJECTORY_TYPES: Tuple[Type[Trajectory], ...] = (Helix, Line, Fourier)
#: ``kind`` -> class.
TRAJECTORIES: Dict[str, Type[Trajectory]] = {c.kind: c for c in TRAJECTORY_TYPES}
