"""stratotrack: fast, trustworthy closed-loop simulation of stratospheric-airship trajectory
tracking under parametric uncertainty, with the immersion-and-invariance (non-certainty-
equivalence) adaptive controller and a PID baseline.

Quick start::

    import stratotrack as st
    res = st.Simulator(st.paper_scenario("ii")).run(t_final_s=100.0, dt_s=1e-3, record_every=100)
    res.z1[-1], res.theta_est[-1]
    res.to_dataframe()
    res.plot()

The package is in layers, each importing only those below it (checked by ``lint-imports``,
``[tool.importlinter]`` of pyproject.toml): :mod:`stratotrack.cli` > :mod:`~stratotrack.experiments`
(the paper, its report, the stratosphere study) > :mod:`~stratotrack.study` > :mod:`~stratotrack.design`
(controller design on the linearised plant) > :mod:`~stratotrack.run` (simulator, batches, integrators)
> :mod:`~stratotrack.results` > :mod:`~stratotrack.plot` (every figure) > :mod:`~stratotrack.plant` (trim and
linearisation) > :mod:`~stratotrack.model` (the airship model's pieces as functions) > :mod:`~stratotrack.config`
(the scenario and its parts, presets, TOML files). Every public
name is importable from ``stratotrack`` itself.
"""

from . import controllers, design, errors, model
from ._core import __version__, cancel_runs
from .errors import (
    ConfigurationError,
    DivergenceError,
    InternalError,
    SimulationError,
    SingularityError,
    StratotrackError,
    TrajectoryError,
)

# the layers, bottom up: config, plot, results, run, study (experiments and the CLI are imported on use)
from .config.controllers import (LQR, CONTROLLER_TYPES, EXTERNAL_OUTPUTS, PID_MODES, AdaptiveGains, CEGains, ControllerGains,
                                 External, OpenLoop, PidGains)
from .config.presets import STRATOSPHERE_GAINS, STRATOSPHERE_THETA_HAT0, paper_scenario, stratosphere_scenario
from .config.realism import ADAPT_MODES, Actuators, Dryden, Wind, WindSinusoids
from .config.sensors import SENSOR_QUANTITIES, Sensors
from .config.scenario import PAPER_THETA_HAT0, THETA_LABELS, AirshipParams, InitialState, Limits, Scenario
from .config.trajectories import Fourier, Helix, Line, circle
from .plant import (
    Climb,
    ClosedLoopLinearization,
    LevelFlight,
    LevelTurn,
    LinearModel,
    TrimError,
    TrimResult,
    linearize,
    linearize_closed_loop,
    trim,
)
from .results.result import ACTUATOR_LABELS, RATE_LABELS, STATE_LABELS, U_LABELS, SimulationResult
from .run.batch import DEFAULT_SPREAD, monte_carlo, run_batch
from .run.integrators import RK4, Adaptive
from .run.simulator import DEFAULT_DT_S, Simulator
from .run.stepping import Measurement, Run, Snapshot
from .run.protocol import Controller
from .run.external import ControllerError
from .study import StudyPlan, load_scenario, run_study, sweep
from .study.compare import Comparison, compare
from .design import lqr_design, lqr_synthesis
from .study.spec import Study, load_study

#: The module paths of the flat layout, importable for one more release (each warns).
_OLD_MODULES = frozenset({"scenario", "realism", "stratosphere", "simulator", "batch", "integrators", "result",
                          "plotting", "realism_plots", "paper", "report", "stratosphere_study"})


def __getattr__(name: str):
    """``stratotrack.paper``, ``stratotrack.batch``, ...: the deprecated old module paths, loaded on use."""
    if name in _OLD_MODULES:
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = [
    "__version__",
    "errors",
    "controllers",
    "model",
    "design",
    "cancel_runs",
    "ControllerGains",
    "CONTROLLER_TYPES",
    "Simulator",
    "Controller",
    "ControllerError",
    "RK4",
    "Adaptive",
    "run_batch",
    "lqr_design",
    "lqr_synthesis",
    "monte_carlo",
    "DEFAULT_SPREAD",
    "sweep",
    "run_study",
    "StudyPlan",
    "compare",
    "Comparison",
    "Study",
    "load_study",
    "load_scenario",
    "SimulationResult",
    "Scenario",
    "paper_scenario",
    "stratosphere_scenario",
    "STRATOSPHERE_GAINS",
    "STRATOSPHERE_THETA_HAT0",
    "AirshipParams",
    "Helix",
    "Line",
    "Fourier",
    "circle",
    "AdaptiveGains",
    "CEGains",
    "OpenLoop",
    "External",
    "EXTERNAL_OUTPUTS",
    "Run",
    "Measurement",
    "Snapshot",
    "Sensors",
    "SENSOR_QUANTITIES",
    "LQR",
    "PidGains",
    "InitialState",
    "Limits",
    "Actuators",
    "ADAPT_MODES",
    "Wind",
    "Dryden",
    "WindSinusoids",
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
]
