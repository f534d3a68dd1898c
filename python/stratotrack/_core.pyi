"""Type stubs of the native module ``stratotrack._core`` (written by hand; ``.ci/run`` checks
them against the built module with ``python -m mypy.stubtest stratotrack._core``)."""

from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple, final, overload

import numpy as np
import numpy.typing as npt

__all__ = [
    "Simulator",
    "Run",
    "MEASUREMENT_FIELDS",
    "EVENT_KINDS",
    "run",
    "time_run",
    "default_atol",
    "cancel_runs",
    "actuators",
    "simd_build",
    "set_baseline_only",
    "theta_of",
    "__version__",
    "SIGNALS",
    "check_actuators",
    "dryden_sinusoids",
    "wind_eval",
    "model_mass_matrix",
    "model_coriolis_gravity",
    "model_aero",
    "model_input_matrix",
    "model_u_to_actuators",
    "model_actuators_to_u",
    "model_plant_rhs",
    "model_jacobian",
    "model_closed_loop_rhs",
]

__version__: str
#: The recorded signals (name, width, unit, label), in record order (rust/simulator/signals.rs).
SIGNALS: Tuple[Tuple[str, int, str, str], ...]
#: The measurement of a stepped run (name, width, unit), in order (rust/simulator/stepped.rs).
MEASUREMENT_FIELDS: Tuple[Tuple[str, int, str], ...]
EVENT_KINDS: Tuple[str, ...]

_Arrays = Dict[str, npt.NDArray[np.float64]]
#: What one run returns: the recorded arrays, the exception that stopped it early (or None)
#: and the step counters (accepted, rejected, rhs_evals, step_t, step_h).
_RunOutput = Tuple[_Arrays, Optional[BaseException], Dict[str, Any]]
_Progress = Optional[Callable[[int, int], Any]]

@final
class Simulator:
    """A validated scenario ready to run (frozen; safe to share between threads)."""

    def __new__(cls, config: Mapping[str, Any]) -> "Simulator": ...
    @property
    def n_states(self) -> int: ...
    @property
    def sigma(self) -> float: ...
    def states(self, t_final_s: float, dt_s: float) -> npt.NDArray[np.float64]: ...
    def start(self, t0_s: float = 0.0, dt_s: float = 0.01, record_every: int = 1) -> "Run": ...

@final
class Run:
    """A stepped fixed-step RK4 run (rust/simulator/stepped.rs)."""

    @property
    def t_s(self) -> float: ...
    @property
    def k(self) -> int: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def record_every(self) -> int: ...
    @property
    def external_output(self) -> Optional[str]: ...
    @property
    def failed(self) -> bool: ...
    def advance(self, t_s: float, command: Optional[List[float]] = None) -> None: ...
    def measure(self) -> npt.NDArray[np.float64]: ...
    def record(self) -> _RunOutput: ...
    def state(self) -> List[float]: ...
    def snapshot(self) -> bytes: ...
    def restore(self, snapshot: bytes) -> None: ...
    def drive(self, lp: Any, t0_s: float, sample_period_s: float, t_final_s: float, n_samples: int) -> None: ...

@overload
def run(
    target: Simulator,
    integrator: Mapping[str, Any],
    t_final_s: float,
    threads: None = None,
    progress: _Progress = None,
) -> _RunOutput: ...
@overload
def run(
    target: List[Simulator],
    integrator: Mapping[str, Any],
    t_final_s: float,
    threads: Optional[int] = None,
    progress: _Progress = None,
) -> List[_RunOutput]: ...
def time_run(sim: Simulator, integrator: Mapping[str, Any], t_final_s: float, repeats: int = 5) -> float: ...
def default_atol(sim: Simulator, rtol: float) -> List[float]: ...
def actuators(u: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def theta_of(params: Mapping[str, Any]) -> List[float]: ...
def simd_build() -> str: ...
def set_baseline_only(on: bool) -> None: ...
def check_actuators(config: Mapping[str, Any]) -> None: ...
def dryden_sinusoids(wind_config: Mapping[str, Any]) -> List[Tuple[int, float, float, float]]: ...
def wind_eval(
    wind_config: Mapping[str, Any],
    t_s: List[float],
    zeta_m: List[float],
    zetadot_m_s: List[float],
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def cancel_runs() -> None: ...

# the model as functions (rust/python/model.rs, for stratotrack.model)
_F64 = npt.NDArray[np.float64]

def model_mass_matrix(params_dict: Dict[str, Any]) -> _F64: ...
def model_coriolis_gravity(params_dict: Dict[str, Any], gamma: _F64, y: _F64, munk: bool) -> Tuple[_F64, _F64]: ...
def model_aero(params_dict: Dict[str, Any], y_air: _F64) -> Tuple[_F64, _F64]: ...
def model_input_matrix(params_dict: Dict[str, Any], q_pa: _F64) -> _F64: ...
def model_u_to_actuators(u: _F64) -> _F64: ...
def model_actuators_to_u(a: _F64) -> _F64: ...
def model_plant_rhs(
    params_dict: Dict[str, Any],
    x: _F64,
    y: _F64,
    u: _F64,
    wind: Optional[Dict[str, Any]] = None,
    t_s: float = 0.0,
    munk: bool = False,
) -> Tuple[_F64, _F64]: ...
def model_jacobian(
    params_dict: Dict[str, Any],
    x: _F64,
    y: _F64,
    u: _F64,
    wind: Optional[Dict[str, Any]] = None,
    t_s: float = 0.0,
    munk: bool = False,
) -> Tuple[_F64, _F64, _F64]: ...
def model_closed_loop_rhs(sim: Simulator, t_s: float, state: _F64, psi_c_near: Optional[float] = None) -> _F64: ...
