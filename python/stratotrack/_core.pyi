"""Type stubs of the native module ``stratotrack._core`` (written by hand; ``.ci/run`` checks
them against the built module with ``python -m mypy.stubtest stratotrack._core``)."""

from typing import Any, Callable, Dict, List, Optional, Tuple, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "run_batch",
    "Simulator",
    "cancel_runs",
    "actuators",
    "simd_build",
    "set_baseline_only",
    "theta_of",
    "__version__",
    "ADAPTIVE_STATES",
    "PID_STATES",
    "check_actuators",
    "dryden_sinusoids",
    "wind_eval",
    "run_adaptive",
    "run_batch_adaptive",
    "default_atol",
    "time_run_adaptive",
    "model_mass_matrix",
    "model_coriolis_gravity",
    "model_aero",
    "model_input_matrix",
    "model_u_to_actuators",
    "model_actuators_to_u",
    "model_plant_rhs",
    "model_closed_loop_rhs",
]

__version__: str
ADAPTIVE_STATES: int
PID_STATES: int

_Arrays = Dict[str, npt.NDArray[np.float64]]

@final
class Simulator:
    """A validated scenario ready to run (frozen; safe to share between threads)."""

    def __new__(cls, config: Dict[str, Any]) -> "Simulator": ...
    @property
    def n_states(self) -> int: ...
    @property
    def sigma(self) -> float: ...
    def run(
        self,
        t_final_s: float,
        dt_s: float,
        record_every: int = 1,
        progress: Optional[Callable[[int, int], Any]] = None,
    ) -> Tuple[_Arrays, Optional[BaseException]]: ...
    def states(self, t_final_s: float, dt_s: float) -> npt.NDArray[np.float64]: ...
    def time_run(self, t_final_s: float, dt_s: float, record_every: int = 1, repeats: int = 5) -> float: ...

def run_batch(
    sims: List[Simulator],
    t_final_s: float,
    dt_s: float,
    record_every: int = 1,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> List[Tuple[_Arrays, Optional[BaseException]]]: ...
def run_adaptive(
    sim: Simulator,
    t_final_s: float,
    record_dt_s: float,
    rtol: float,
    atol: Optional[List[float]] = None,
    h_min_s: float = 1e-10,
    h_max_s: float = ...,
    keep_steps: bool = False,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Tuple[_Arrays, Optional[BaseException], Dict[str, Any]]: ...
def run_batch_adaptive(
    sims: List[Simulator],
    t_final_s: float,
    record_dt_s: float,
    rtol: float,
    atol: Optional[List[float]] = None,
    h_min_s: float = 1e-10,
    h_max_s: float = ...,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> List[Tuple[_Arrays, Optional[BaseException], Dict[str, Any]]]: ...
def default_atol(sim: Simulator, rtol: float) -> List[float]: ...
def time_run_adaptive(sim: Simulator, t_final_s: float, record_dt_s: float, rtol: float, repeats: int = 5) -> float: ...
def actuators(u: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def theta_of(params: Dict[str, Any]) -> List[float]: ...
def simd_build() -> str: ...
def set_baseline_only(on: bool) -> None: ...
def check_actuators(config: Dict[str, Any]) -> None: ...
def dryden_sinusoids(wind_config: Dict[str, Any]) -> List[Tuple[int, float, float, float]]: ...
def wind_eval(
    wind_config: Dict[str, Any],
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
def model_closed_loop_rhs(sim: Simulator, t_s: float, state: _F64, psi_c_near: Optional[float] = None) -> _F64: ...
