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
    "check_actuators",
    "dryden_sinusoids",
    "wind_eval",
    "run_adaptive",
    "run_batch_adaptive",
    "default_atol",
    "time_run_adaptive",
]

__version__: str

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
