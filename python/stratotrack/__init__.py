"""stratotrack: fast, trustworthy closed-loop simulation of stratospheric-airship trajectory
tracking under parametric uncertainty, with the immersion-and-invariance (non-certainty-
equivalence) adaptive controller and a PID baseline.

Quick start::

    import stratotrack as st
    res = st.Simulator(st.paper_scenario("A")).run(t_final_s=100.0, dt_s=1e-3, record_every=100)
    res.z1[-1], res.theta_est[-1]
    res.to_dataframe()
    res.plot()
"""

from . import errors
from ._core import __version__
from .errors import (
    ConfigurationError,
    DivergenceError,
    InternalError,
    SimulationError,
    SingularityError,
    StratotrackError,
    TrajectoryError,
)
from .result import ACTUATOR_LABELS, RATE_LABELS, STATE_LABELS, U_LABELS, SimulationResult
from .scenario import (
    PAPER_THETA_HAT0,
    PID_MODES,
    THETA_LABELS,
    AdaptiveGains,
    AirshipParams,
    Fourier,
    Helix,
    InitialState,
    Limits,
    Line,
    PidGains,
    Scenario,
    circle,
    paper_scenario,
)
from .simulator import DEFAULT_DT_S, Simulator
from .integrators import RK4, Adaptive
from .batch import DEFAULT_SPREAD, monte_carlo, run_batch

__all__ = [
    "__version__",
    "errors",
    "Simulator",
    "RK4",
    "Adaptive",
    "run_batch",
    "monte_carlo",
    "DEFAULT_SPREAD",
    "SimulationResult",
    "Scenario",
    "paper_scenario",
    "AirshipParams",
    "Helix",
    "Line",
    "Fourier",
    "circle",
    "AdaptiveGains",
    "PidGains",
    "InitialState",
    "Limits",
    "PAPER_THETA_HAT0",
    "PID_MODES",
    "THETA_LABELS",
    "STATE_LABELS",
    "RATE_LABELS",
    "U_LABELS",
    "ACTUATOR_LABELS",
    "DEFAULT_DT_S",
    "StratotrackError",
    "ConfigurationError",
    "SimulationError",
    "DivergenceError",
    "SingularityError",
    "TrajectoryError",
    "InternalError",
]
