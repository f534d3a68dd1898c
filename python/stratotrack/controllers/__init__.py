"""The controllers: the built-in controllers' configurations and gain sets (defined in
:mod:`stratotrack.config.controllers`), and Python controllers of the
:class:`~stratotrack.Controller` protocol (called at the sample instants of a sampled run,
``Simulator(scn).run(..., controller=obj)``):

* :class:`PID`: a Python port of the built-in PID (docs/model.md section 7), every mode;
* :class:`SlidingMode`: a sliding-mode law with a boundary layer (a PD law in computed-torque
  form when ``eta = 0``);
* :func:`~stratotrack.controllers.tracking.tracking_errors`: ``z1``, ``z2`` and the desired
  derivatives of a measurement, for your own law (:mod:`stratotrack.controllers.kinematics`
  has ``R``, ``P``, ``Rdot``, ``M(theta)`` and the computed torque).
"""

from ..config.controllers import (CE_DAMPINGS, CONTROLLER_TYPES, CONTROLLERS, LQR, PID_MODES, AdaptiveGains, CEGains,
                                  ControllerGains, External, OpenLoop, PidGains, controller_type)
from .pid import PID
from .sliding_mode import SlidingMode
from .tracking import TrackingErrors, tracking_errors

__all__ = ["ControllerGains", "AdaptiveGains", "PidGains", "CEGains", "OpenLoop", "External", "LQR", "CONTROLLER_TYPES", "CONTROLLERS",
           "PID_MODES", "CE_DAMPINGS", "controller_type", "PID", "SlidingMode", "TrackingErrors", "tracking_errors"]
