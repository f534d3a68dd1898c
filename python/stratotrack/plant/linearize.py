"""Linearisation of the plant and of the closed loop (docs/model.md section 17).

The plant's state is ``s = [x; y] = [phi, theta, psi, x_n, y_e, z_d, p, q, r, u, v, w]`` (rad,
m NED, rad/s, m/s; ``y`` is the air-relative velocity when there is wind, as the simulator
integrates it) and its input the vector ``u = [F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1,
F_2 sin mu_2, delta_R, delta_E]`` (N, rad) of docs/model.md section 3.6. About a point
``(s0, u0)``::

    d(ds)/dt = f0 + A ds + B du,      A = df/ds (12 x 12),  B = df/du (12 x 6)

with ``f0 = f(s0, u0)``: zero only at an equilibrium. A trim is steady in its attitude and
velocity but moves (position, and the heading in a turn), so ``f0`` has those entries and the
matching columns of ``A`` are what makes the model translation- and (in still air)
heading-invariant. ``A`` and ``B`` are exact (forward-mode dual numbers in the Rust core,
:func:`stratotrack.model.jacobian`).

The closed loop (plant, controller, actuators, environment) is linearised by central
differences of :func:`stratotrack.model.closed_loop_rhs` (see :func:`linearize_closed_loop`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from .. import model as _model
from ..config.checks import invalid, override
from ..config.controllers import AdaptiveGains
from ..config.realism import Wind
from ..config.scenario import AirshipParams, Scenario

__all__ = [
    "STATE_NAMES",
    "STATE_UNITS",
    "INPUT_NAMES",
    "INPUT_UNITS",
    "LinearModel",
    "linearize",
    "ClosedLoopLinearization",
    "linearize_closed_loop",
]

Array = npt.NDArray[np.float64]

#: The plant's 12 states ``[x; y]`` (docs/model.md section 1).
STATE_NAMES: Tuple[str, ...] = ("phi", "theta", "psi", "x_n", "y_e", "z_d", "p", "q", "r", "u", "v", "w")
STATE_UNITS: Tuple[str, ...] = ("rad", "rad", "rad", "m", "m", "m", "rad/s", "rad/s", "rad/s", "m/s", "m/s", "m/s")
#: The input vector of docs/model.md section 3.6.
INPUT_NAMES: Tuple[str, ...] = ("u1", "u2", "u3", "u4", "u5", "u6")
INPUT_UNITS: Tuple[str, ...] = ("N", "N", "N", "N", "rad", "rad")
#: What each input is.
INPUT_MEANINGS: Tuple[str, ...] = ("F_1 cos mu_1", "F_2 cos mu_2", "F_1 sin mu_1", "F_2 sin mu_2", "delta_R", "delta_E")


@dataclass(frozen=True, eq=False)
class LinearModel:
    """The plant linearised about ``(x0, u0)``: ``d(ds)/dt = f0 + A ds + B du``,
    ``dy_out = C ds + D du`` (docs/model.md section 17), as :func:`linearize` returns it.

    Attributes
    ----------
    A, B : numpy.ndarray
        ``df/ds`` (12, 12) and ``df/du`` (12, 6), exact.
    C, D : numpy.ndarray
        Output matrices (n_out, 12) and (n_out, 6): by default ``C = I``, ``D = 0`` (the
        outputs are the states).
    x0 : numpy.ndarray
        The point's state ``[x; y]`` (12,), ``y`` air-relative with wind.
    u0 : numpy.ndarray
        The point's input vector (6,).
    f0 : numpy.ndarray
        ``f(x0, u0)`` (12,): the drift of the point (zero at an equilibrium; a trim's position
        rates, and its heading rate in a turn).
    state_names, state_units, input_names, input_units, output_names, output_units : tuple of str
        Names and units (:data:`STATE_NAMES`, :data:`INPUT_NAMES`, ...).
    wind : Wind or None
        The wind the plant was linearised in (air-relative plant), ``None`` for still air.
    t_s : float
        The time of the linearisation (the wind's turbulence).
    """

    A: Array
    B: Array
    C: Array
    D: Array
    x0: Array
    u0: Array
    f0: Array
    state_names: Tuple[str, ...] = STATE_NAMES
    state_units: Tuple[str, ...] = STATE_UNITS
    input_names: Tuple[str, ...] = INPUT_NAMES
    input_units: Tuple[str, ...] = INPUT_UNITS
    output_names: Tuple[str, ...] = STATE_NAMES
    output_units: Tuple[str, ...] = STATE_UNITS
    wind: Optional[Wind] = None
    t_s: float = 0.0
    params: Optional[AirshipParams] = field(default=None, repr=False)

    def __post_init__(self) -> None:
        _freeze(self, ("A", "B", "C", "D", "x0", "u0", "f0"))

    def eigenvalues(self) -> npt.NDArray[np.complex128]:
        """The eigenvalues of ``A`` (1/s), sorted by real part then imaginary part."""
        ev = np.linalg.eigvals(self.A).astype(np.complex128)
        return ev[np.lexsort((ev.imag, ev.real))]

    def to_python_control(self, name: str = "airship") -> Any:
        """The model as a ``control.StateSpace`` (python-control, ``pip install
        "stratotrack[control]"``) with named states, inputs and outputs.

        The drift ``f0`` is not part of a state-space model: it is zero at an equilibrium; at a
        trim only the position (and, in a turn, heading) rates are non-zero, and those states
        feed back into nothing in still air (their columns of ``A`` are zero).
        """
        try:
            import control
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError('to_python_control() needs python-control: pip install "stratotrack[control]"') from e
        return control.ss(self.A, self.B, self.C, self.D, states=list(self.state_names),
                          inputs=list(self.input_names), outputs=list(self.output_names), name=name)


def _freeze(obj: Any, names: Tuple[str, ...]) -> None:
    """Read-only float copies of the array fields ``names`` of a frozen dataclass."""
    for name in names:
        arr = np.array(getattr(obj, name), dtype=np.float64)
        arr.setflags(write=False)
        object.__setattr__(obj, name, arr)


def _point(at: Any, u: Any) -> Tuple[Array, Array, Any]:
    """``(state (12,), u (6,), trim or None)`` of the ``at`` argument."""
    from .trim import TrimResult

    if isinstance(at, TrimResult):
        u0 = at.u if u is None else _vector("u", u, 6)
        return at.state, u0, at
    s = _vector("at", at, 12)
    return s, np.zeros(6) if u is None else _vector("u", u, 6), None


def _vector(name: str, v: Any, n: int) -> Array:
    if isinstance(v, (str, bytes)) or np.iscomplexobj(v):
        raise invalid(name, v, f"must be {n} real numbers")
    try:
        a = np.asarray(v, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise invalid(name, v, f"must be {n} real numbers") from e
    if a.shape != (n,):
        raise invalid(name, v, f"must have shape ({n},), not {a.shape}")
    if not np.all(np.isfinite(a)):
        raise invalid(name, v, "must be finite")
    return a


def linearize(
    scenario_or_params: Union[Scenario, AirshipParams],
    at: Any,
    u: Any = None,
    wind: Union[Wind, None, bool] = None,
    *,
    t: float = 0.0,
    outputs: Optional[Sequence[str]] = None,
) -> LinearModel:
    """The plant linearised about a trim or a state: exact ``A = df/dx``, ``B = df/du``
    (docs/model.md section 17).

    Parameters
    ----------
    scenario_or_params : Scenario or AirshipParams
        The airship: a scenario's plant (with its Munk option and its wind), or parameters
        (still air, no Munk moment).
    at : TrimResult or array_like, shape (12,)
        The point: a :func:`~stratotrack.trim` result (its state, input and wind), or a state
        ``[phi, theta, psi, x_n, y_e, z_d, p, q, r, u, v, w]`` (``y`` air-relative with wind).
    u : array_like, shape (6,), optional
        The input vector at the point. Default: the trim's; zero for a state.
    wind : Wind, None or False, optional
        The wind. ``None`` (default): the trim's wind when ``at`` is a trim, else the
        scenario's (none for parameters). ``False``: still air.
    t : float, optional
        Time (s), for the wind's turbulence. Default 0.
    outputs : sequence of str, optional
        State names to use as outputs (``C`` selects them, ``D = 0``). Default: every state.

    Returns
    -------
    LinearModel

    Raises
    ------
    ConfigurationError
        A bad argument (``param`` names it).
    """
    if isinstance(scenario_or_params, Scenario):
        params, munk, scn_wind = scenario_or_params.plant, scenario_or_params.munk, scenario_or_params.wind
    elif isinstance(scenario_or_params, AirshipParams):
        params, munk, scn_wind = scenario_or_params, False, None
    else:
        raise invalid("scenario_or_params", scenario_or_params, "must be a stratotrack.Scenario or AirshipParams")
    s0, u0, tr = _point(at, u)
    if tr is not None:
        if tr.params != params:
            raise invalid("at", "TrimResult", "was trimmed for other airship parameters")
        munk = tr.munk
    w = override("wind", wind, tr.wind if tr is not None else scn_wind, Wind, "stratotrack.Wind")
    if w is not None and w.is_still_air:
        w = None
    jac = _model.jacobian(params, s0[:6], s0[6:], u0, wind=w, t=t, munk=munk)
    if outputs is None:
        c, names = np.eye(12), STATE_NAMES
    else:
        names = tuple(outputs)
        unknown = [n for n in names if n not in STATE_NAMES]
        if unknown or not names:
            raise invalid("outputs", outputs, f"must be state names among {list(STATE_NAMES)}")
        c = np.eye(12)[[STATE_NAMES.index(n) for n in names]]
    units = tuple(STATE_UNITS[STATE_NAMES.index(n)] for n in names)
    return LinearModel(A=jac.A, B=jac.B, C=c, D=np.zeros((len(names), 6)), x0=s0, u0=u0, f0=jac.f,
                       output_names=names, output_units=units, wind=w, t_s=float(t), params=params)


@dataclass(frozen=True, eq=False)
class ClosedLoopLinearization:
    """The closed loop linearised about a point, as :func:`linearize_closed_loop` returns it.

    Attributes
    ----------
    A : numpy.ndarray, shape (n_states, n_states)
        ``d f_cl / d state`` by central differences (see :func:`linearize_closed_loop`).
    state : numpy.ndarray
        The point (the documented closed-loop layout, docs/model.md section 1.1).
    t_s : float
        Its time.
    f0 : numpy.ndarray
        ``f_cl(t_s, state)``.
    steps : numpy.ndarray
        The difference step of each state (0 for the structurally zero ``Yf`` entries, whose
        rows and columns are zero).
    """

    A: Array
    state: Array
    t_s: float
    f0: Array
    steps: Array

    def __post_init__(self) -> None:
        _freeze(self, ("A", "state", "f0", "steps"))

    def eigenvalues(self) -> npt.NDArray[np.complex128]:
        """The eigenvalues of ``A`` (1/s), sorted by real part then imaginary part."""
        ev = np.linalg.eigvals(self.A).astype(np.complex128)
        return ev[np.lexsort((ev.imag, ev.real))]


def _fixed_zero_states(scenario: Scenario, n: int) -> npt.NDArray[np.bool_]:
    """Mask of the closed-loop states that are zero at all times (the adaptive controller's 12
    structurally zero ``Yf`` entries, docs/model.md section 1.1)."""
    mask = np.zeros(n, dtype=bool)
    if isinstance(scenario.controller, AdaptiveGains):
        for j in range(4):
            for i in range(3, 6):
                mask[24 + 6 * j + i] = True
    return mask


def linearize_closed_loop(
    scenario: Scenario, t_s: float = 0.0, state: Any = None, *, rel_step: float = 6e-6
) -> ClosedLoopLinearization:
    """The whole closed loop's ``A = d f_cl / d state`` and its eigenvalues about a point
    (local stability of a gain set; e.g. the fast filter modes that bound the step size).

    **Central differences, not dual numbers** (this version): column ``j`` is
    ``(f_cl(s + h_j e_j) - f_cl(s - h_j e_j)) / (2 h_j)`` with the step rule
    ``h_j = rel_step max(|s_j|, 1)`` (``rel_step = 6e-6``, about the cube root of the machine
    epsilon, balancing truncation ``O(h^2)`` against rounding ``O(eps / h)``: about 1e-10
    relative for smooth right-hand sides), the reference heading held on the point's
    ``2 pi`` branch. Active actuator limits (clamps, rate limits) are kinks: there the
    difference is one-sided in effect and the result is the average of the two slopes.

    Parameters
    ----------
    scenario : Scenario
        The closed loop.
    t_s : float, optional
        Time (s) of the point. Default 0.
    state : array_like, shape (n_states,), optional
        The closed-loop state in the documented layout (as ``Simulator(scenario).states(...)``
        returns it). Default: the scenario's initial state (only at ``t_s = 0``).
    rel_step : float, optional
        The relative difference step. Default 6e-6.

    Returns
    -------
    ClosedLoopLinearization

    Raises
    ------
    ConfigurationError
        A bad argument, or ``state=None`` with ``t_s != 0``.
    SimulationError
        The closed loop is not defined at the point (or a perturbed one).
    """
    if not isinstance(scenario, Scenario):
        raise invalid("scenario", scenario, "must be a stratotrack.Scenario")
    sim = scenario._core_simulator()
    n = sim.n_states
    if state is None:
        if t_s != 0.0:
            raise invalid("state", None, "must be given when t_s != 0 (e.g. Simulator(scenario).states(t_s)[-1])")
        s0 = np.asarray(sim.states(1e-3, 1e-3)[0], dtype=np.float64)
    else:
        s0 = _vector("state", state, n)
    if not (isinstance(rel_step, float) and 0.0 < rel_step < 1e-2):
        raise invalid("rel_step", rel_step, "must be a float in (0, 1e-2)")
    psi = float(s0[2])
    f0 = _model.closed_loop_rhs(scenario, t_s, s0, psi_c_near=psi)
    fixed = _fixed_zero_states(scenario, n)
    steps = np.where(fixed, 0.0, rel_step * np.maximum(np.abs(s0), 1.0))
    # all perturbed states in two batches (one call each)
    idx = np.flatnonzero(~fixed)
    plus = np.repeat(s0[None, :], idx.size, axis=0)
    minus = plus.copy()
    plus[np.arange(idx.size), idx] += steps[idx]
    minus[np.arange(idx.size), idx] -= steps[idx]
    fp = _model.closed_loop_rhs(scenario, t_s, plus, psi_c_near=psi)
    fm = _model.closed_loop_rhs(scenario, t_s, minus, psi_c_near=psi)
    # the actual steps (s + h) - (s - h), exactly representable differences
    h2 = plus[np.arange(idx.size), idx] - minus[np.arange(idx.size), idx]
    a = np.zeros((n, n))
    a[:, idx] = ((fp - fm) / h2[:, None]).T
    return ClosedLoopLinearization(A=a, state=s0, t_s=float(t_s), f0=f0, steps=steps)
