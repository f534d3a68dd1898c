"""The plant as an API for model-based design: trim points and linearisations
(docs/model.md section 17).

* :func:`~stratotrack.plant.trim.trim`: steady flight (:class:`LevelFlight`, :class:`LevelTurn`,
  :class:`Climb`) within the actuator limits, a frozen :class:`TrimResult`;
* :func:`~stratotrack.plant.linearize.linearize`: ``A = df/dx``, ``B = df/du`` of the plant
  at a trim or any state, exact (dual numbers in the Rust core), a :class:`LinearModel` with
  named states, inputs and outputs and :meth:`LinearModel.to_python_control`;
* :func:`~stratotrack.plant.linearize.linearize_closed_loop`: the whole closed loop's ``A``
  and eigenvalues about a point (central differences, documented step rule).

This layer sits on :mod:`stratotrack.model` (the plant's functions) and :mod:`stratotrack.config`.
"""

from .linearize import INPUT_NAMES, INPUT_UNITS, STATE_NAMES, STATE_UNITS, ClosedLoopLinearization, LinearModel, linearize, linearize_closed_loop
from .trim import Climb, LevelFlight, LevelTurn, TrimError, TrimResult, trim

__all__ = [
    "trim",
    "TrimResult",
    "TrimError",
    "LevelFlight",
    "LevelTurn",
    "Climb",
    "linearize",
    "LinearModel",
    "linearize_closed_loop",
    "ClosedLoopLinearization",
    "STATE_NAMES",
    "STATE_UNITS",
    "INPUT_NAMES",
    "INPUT_UNITS",
]
