"""The controllers and their gain sets (public; defined in :mod:`stratotrack.config.controllers`)."""

from .config.controllers import (CE_DAMPINGS, CONTROLLER_TYPES, CONTROLLERS, PID_MODES, AdaptiveGains, CEGains, ControllerGains,
                                 LQR, OpenLoop, PidGains, controller_type)

__all__ = ["ControllerGains", "AdaptiveGains", "PidGains", "CEGains", "OpenLoop", "LQR", "CONTROLLER_TYPES", "CONTROLLERS",
           "PID_MODES", "CE_DAMPINGS", "controller_type"]
