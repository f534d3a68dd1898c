"""Trim: steady flight of the plant within the actuator limits (docs/model.md section 17.2).

A trim is a plant state and an input at which the attitude and the (air-relative) velocity
are constant: ``ydot = 0`` and ``gammadot = [0, 0, psidot]``. The flights:

* :class:`LevelFlight`: straight at airspeed ``V``, constant altitude;
* :class:`LevelTurn`: a turn of radius ``R`` (air-relative) at airspeed ``V``, ``psidot = V / R``
  (``R > 0``: to the right, the heading increasing), constant altitude;
* :class:`Climb`: straight at airspeed ``V`` with altitude rate ``climb_rate`` (m/s, up).

Unknowns (13): ``phi, theta, p, q, r, u, v, w`` and the actuators ``F_1, F_2`` (N), one
vectoring angle ``mu = mu_1 = mu_2`` (rad), ``delta_R, delta_E`` (rad). Equations (13):
``ydot = 0`` (6), ``gammadot = [0, 0, V / R]`` (3), ``|v_r| = V``, ``zetadot_D = -climb_rate``,
and two choices that make the solution unique: no sideslip (``v_r = 0``) and the angle of
attack ``alpha`` (default 0, the hull along the airflow). Solved by
``scipy.optimize.least_squares`` (Levenberg-Marquardt) with the exact Jacobian of the plant
(:func:`stratotrack.model.jacobian`, dual numbers) chained through ``u(a)``. The wind is the
scenario's mean wind (with its shear at the trim's altitude, a uniform constant wind;
turbulence is not part of a trim). The solution is then checked against the actuator limits:
a trim that needs more than the airship has raises :class:`TrimError` naming the actuator,
what it needs and the limit.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from .. import model as _model
from ..config.checks import finite_real, invalid, override
from ..config.controllers import OpenLoop
from ..config.realism import Actuators, Wind
from ..config.scenario import AirshipParams, InitialState, Scenario
from ..errors import ConfigurationError

__all__ = ["LevelFlight", "LevelTurn", "Climb", "TrimResult", "TrimError", "trim", "ACTUATOR_NAMES"]

Array = npt.NDArray[np.float64]
ACTUATOR_NAMES: Tuple[str, ...] = ("F_1", "F_2", "mu_1", "mu_2", "delta_R", "delta_E")
#: Largest residual (max norm of the 13 equations, in their SI units) a trim may have.
TRIM_TOL = 1e-10


def _airspeed(cls: str, v: Any) -> float:
    a = finite_real(f"{cls}.airspeed_m_s", v)
    if not a > 0.0:
        raise invalid(f"{cls}.airspeed_m_s", v, "must be > 0")
    return a


@dataclass(frozen=True)
class LevelFlight:
    """Straight level flight at airspeed ``airspeed_m_s`` (m/s, air-relative)."""

    airspeed_m_s: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "airspeed_m_s", _airspeed("LevelFlight", self.airspeed_m_s))

    def rates(self) -> Tuple[float, float]:
        """``(psidot rad/s, climb rate m/s)``."""
        return 0.0, 0.0


@dataclass(frozen=True)
class LevelTurn:
    """A level turn of radius ``radius_m`` (m, air-relative; > 0: to the right, < 0: to the
    left) at airspeed ``airspeed_m_s`` (m/s): heading rate ``V / R``."""

    airspeed_m_s: float
    radius_m: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "airspeed_m_s", _airspeed("LevelTurn", self.airspeed_m_s))
        r = finite_real("LevelTurn.radius_m", self.radius_m)
        if not abs(r) > 0.0:
            raise invalid("LevelTurn.radius_m", self.radius_m, "must be non-zero (> 0: right turn, < 0: left turn)")
        object.__setattr__(self, "radius_m", r)

    def rates(self) -> Tuple[float, float]:
        return self.airspeed_m_s / self.radius_m, 0.0


@dataclass(frozen=True)
class Climb:
    """A straight climb at airspeed ``airspeed_m_s`` (m/s) and altitude rate
    ``climb_rate_m_s`` (m/s, > 0 up, < 0 a descent; ``|climb_rate| < airspeed``)."""

    airspeed_m_s: float
    climb_rate_m_s: float

    def __post_init__(self) -> None:
        v = _airspeed("Climb", self.airspeed_m_s)
        c = finite_real("Climb.climb_rate_m_s", self.climb_rate_m_s)
        if not abs(c) < v:
            raise invalid("Climb.climb_rate_m_s", self.climb_rate_m_s, f"must be smaller in size than the airspeed {v} m/s")
        object.__setattr__(self, "airspeed_m_s", v)
        object.__setattr__(self, "climb_rate_m_s", c)

    def rates(self) -> Tuple[float, float]:
        return 0.0, self.climb_rate_m_s


Flight = Union[LevelFlight, LevelTurn, Climb]


@dataclass(frozen=True, eq=False)
class TrimResult:
    """A steady flight of the plant, as :func:`trim` returns it.

    Attributes
    ----------
    flight : LevelFlight, LevelTurn or Climb
        What was trimmed for.
    x : numpy.ndarray, shape (6,)
        ``[phi, theta, psi, x_n, y_e, z_d]`` (rad, m NED) at the start.
    y : numpy.ndarray, shape (6,)
        ``[p, q, r, u, v, w]`` (rad/s, m/s; air-relative, what the plant integrates with wind).
    u : numpy.ndarray, shape (6,)
        The input vector (docs/model.md section 3.6).
    actuators : numpy.ndarray, shape (6,)
        ``[F_1, F_2, mu_1, mu_2, delta_R, delta_E]`` (N, rad) of ``u``.
    residual : float
        The largest of the 13 trim equations at the solution (their SI units: rad/s^2, m/s^2,
        rad/s, m/s); at most 1e-10.
    residuals : numpy.ndarray, shape (13,)
        ``[ydot (6), gammadot - target (3), airspeed error, climb-rate error, v_r, alpha
        equation]``.
    margins : dict
        Per actuator (``"F_1"``, ..., ``"delta_E"``), the distance to its nearest limit (N or
        rad; ``inf`` without a limit, negative beyond it).
    params : AirshipParams
    munk : bool
    wind : Wind or None
        The uniform constant wind of the trim (``None``: still air).
    alpha_rad : float
        The angle of attack chosen.
    nfev : int
        Evaluations of the residual the solver needed.
    """

    flight: Flight
    x: Array
    y: Array
    u: Array
    actuators: Array
    residual: float
    residuals: Array
    margins: Dict[str, float]
    params: AirshipParams
    munk: bool
    wind: Optional[Wind]
    alpha_rad: float
    nfev: int

    def __post_init__(self) -> None:
        for name in ("x", "y", "u", "actuators", "residuals"):
            arr = np.array(getattr(self, name), dtype=np.float64)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def state(self) -> Array:
        """``[x; y]`` (12,), the plant's state (as :func:`~stratotrack.linearize` takes it)."""
        return np.concatenate([self.x, self.y])

    def to_initial_state(self) -> InitialState:
        """The scenario's initial state at this trim (the body velocity air-relative, as a
        scenario with wind takes it)."""
        x, y = [float(v) for v in self.x], [float(v) for v in self.y]
        return InitialState(gamma_rad=(x[0], x[1], x[2]), zeta_m=(x[3], x[4], x[5]),
                            omega_rad_s=(y[0], y[1], y[2]), upsilon_m_s=(y[3], y[4], y[5]))

    def open_loop(self, scenario: Optional[Scenario] = None) -> Scenario:
        """A scenario that holds this trim open loop: ``OpenLoop(u_trim=u)``, started at the
        trim, in the trim's wind, with this airship (``scenario``'s other settings, e.g. its
        reference and actuators, are kept; default: a fresh :class:`~stratotrack.Scenario`)."""
        base = Scenario() if scenario is None else scenario
        return dataclasses.replace(base, plant=self.params, model=None, munk=self.munk, wind=self.wind,
                                   controller=OpenLoop(u_trim=tuple(float(v) for v in self.u)),
                                   initial=self.to_initial_state(), name=f"trim ({type(self.flight).__name__})")


class TrimError(ConfigurationError):
    """No trim within the actuator limits (or none at all).

    Attributes: ``param`` (``"flight"``), ``violations`` (a list of ``(actuator, needed,
    limit)``, empty when the solver found no trim at all) and ``trim`` (the trim without the
    limits, or ``None``).
    """

    violations: List[Tuple[str, float, float]]
    trim: Optional[TrimResult]


def _trim_error(text: str, violations: List[Tuple[str, float, float]], tr: Optional[TrimResult]) -> TrimError:
    e = TrimError(text)
    e.param, e.value, e.reason = "flight", None, text
    e.violations, e.trim = violations, tr
    return e


def _uniform_wind(w: Optional[Wind], altitude_m: float) -> Optional[Wind]:
    """The wind as a uniform constant one at ``altitude_m`` (mean + shear (h - h_ref))."""
    if w is None:
        return None
    mean = np.asarray(w.mean_m_s) + np.asarray(w.shear_per_m) * (altitude_m - w.h_ref_m)
    out = Wind(mean_m_s=tuple(float(v) for v in mean))  # type: ignore[arg-type]
    return None if out.is_still_air else out


def _u_of(a5: Array) -> Tuple[Array, Array]:
    """``u`` of ``[F_1, F_2, mu, delta_R, delta_E]`` and ``du/da5`` (6, 5)."""
    f1, f2, mu, dr, de = a5
    c, s = math.cos(mu), math.sin(mu)
    u = np.array([f1 * c, f2 * c, f1 * s, f2 * s, dr, de])
    j = np.zeros((6, 5))
    j[0, 0], j[0, 2] = c, -f1 * s
    j[1, 1], j[1, 2] = c, -f2 * s
    j[2, 0], j[2, 2] = s, f1 * c
    j[3, 1], j[3, 2] = s, f2 * c
    j[4, 3] = j[5, 4] = 1.0
    return u, j


def _margins(act: Array, limits: Optional[Actuators]) -> Tuple[Dict[str, float], List[Tuple[str, float, float]]]:
    """Distances to the limits, and the violated ones ``(actuator, needed, limit)``."""
    inf = math.inf
    m = {n: inf for n in ACTUATOR_NAMES}
    bad: List[Tuple[str, float, float]] = []
    if limits is None:
        return m, bad
    if limits.thrust_max_n is not None:
        for i in (0, 1):
            m[ACTUATOR_NAMES[i]] = limits.thrust_max_n - act[i]
            if act[i] > limits.thrust_max_n:
                bad.append((ACTUATOR_NAMES[i], float(act[i]), limits.thrust_max_n))
    if limits.vectoring_range_rad is not None:
        lo, hi = limits.vectoring_range_rad
        for i in (2, 3):
            # the angle on its 2 pi branch nearest the range's middle
            mu = act[i] + 2.0 * math.pi * round((0.5 * (lo + hi) - act[i]) / (2.0 * math.pi))
            m[ACTUATOR_NAMES[i]] = min(mu - lo, hi - mu)
            if not lo <= mu <= hi:
                bad.append((ACTUATOR_NAMES[i], float(mu), lo if mu < lo else hi))
    for i, lim in ((4, limits.rudder_max_rad), (5, limits.elevator_max_rad)):
        if lim is not None:
            m[ACTUATOR_NAMES[i]] = lim - abs(act[i])
            if abs(act[i]) > lim:
                bad.append((ACTUATOR_NAMES[i], float(act[i]), lim))
    return m, bad


def _describe(name: str, needed: float, limit: float) -> str:
    if name.startswith("F_"):
        return f"needs {abs(needed) / 1e3:.3g} kN on propeller {name[-1]} ({name}), limit actuators.thrust_max_n = {limit / 1e3:.3g} kN"
    field = {"m": "vectoring_range_rad", "d": ""}[name[0]]
    if name == "delta_R":
        field = "rudder_max_rad"
    elif name == "delta_E":
        field = "elevator_max_rad"
    return f"needs {name} = {needed:.4g} rad ({math.degrees(needed):.3g} deg), limit actuators.{field} = {limit:.4g} rad"


def trim(
    scenario_or_params: Union[Scenario, AirshipParams],
    flight: Flight,
    *,
    wind: Union[Wind, None, bool] = None,
    actuators: Union[Actuators, None, bool] = None,
    heading_rad: Optional[float] = None,
    position_m: Optional[Tuple[float, float, float]] = None,
    alpha_rad: float = 0.0,
) -> TrimResult:
    """A steady flight of the plant within the actuator limits (module docs; docs/model.md
    section 17.2).

    Parameters
    ----------
    scenario_or_params : Scenario or AirshipParams
        The airship: a scenario's plant (its Munk option, wind, actuator limits, initial
        position and heading), or parameters (still air, no limits, at 20 km heading north).
    flight : LevelFlight, LevelTurn or Climb
        What to trim for.
    wind : Wind, None or False, optional
        ``None`` (default): the scenario's wind; ``False``: still air. Its mean and its shear at
        the trim's altitude are used (a uniform constant wind); turbulence is left out.
    actuators : Actuators, None or False, optional
        The limits to check. ``None`` (default): the scenario's; ``False``: none.
    heading_rad, position_m : optional
        Where the trim starts (``psi`` in rad, ``[x_n, y_e, z_d]`` in m). Default: the scenario's
        initial heading and position (0 and ``(0, 0, -20000)`` for parameters).
    alpha_rad : float, optional
        The angle of attack (rad), ``|alpha| < pi/2``. Default 0.

    Returns
    -------
    TrimResult

    Raises
    ------
    TrimError
        The trim needs more than an actuator's limit ("needs 14 kN on propeller 1 (F_1),
        limit actuators.thrust_max_n = 10 kN"), or no trim was found; a
        :class:`~stratotrack.errors.ConfigurationError`.
    ConfigurationError
        A bad argument (``param`` names it).
    """
    try:
        from scipy.optimize import least_squares
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError('trim() needs scipy: pip install "stratotrack[control]"') from e

    if isinstance(scenario_or_params, Scenario):
        scn: Optional[Scenario] = scenario_or_params
        params, munk = scenario_or_params.plant, scenario_or_params.munk
    elif isinstance(scenario_or_params, AirshipParams):
        scn, params, munk = None, scenario_or_params, False
    else:
        raise invalid("scenario_or_params", scenario_or_params, "must be a stratotrack.Scenario or AirshipParams")
    if not isinstance(flight, (LevelFlight, LevelTurn, Climb)):
        raise invalid("flight", flight, "must be stratotrack.LevelFlight, LevelTurn or Climb")
    psi0 = (scn.initial.gamma_rad[2] if scn is not None else 0.0) if heading_rad is None else finite_real("heading_rad", heading_rad)
    if position_m is None:
        zeta0 = np.asarray(scn.initial.zeta_m if scn is not None else (0.0, 0.0, -20000.0), dtype=float)
    else:
        zeta0 = np.array([finite_real(f"position_m[{i}]", v) for i, v in enumerate(position_m)])
        if zeta0.shape != (3,):
            raise invalid("position_m", position_m, "must be 3 numbers [x_n, y_e, z_d] (m)")
    alpha = finite_real("alpha_rad", alpha_rad)
    if not abs(alpha) < 0.5 * math.pi:
        raise invalid("alpha_rad", alpha_rad, "must be smaller than pi/2 in size")
    w_in = override("wind", wind, scn.wind if scn is not None else None, Wind, "stratotrack.Wind")
    w = _uniform_wind(w_in, -float(zeta0[2]))
    limits = override("actuators", actuators, scn.actuators if scn is not None else None, Actuators,
                      "stratotrack.Actuators")

    v_air = flight.airspeed_m_s
    psidot, climb = flight.rates()
    ca, sa = math.cos(alpha), math.sin(alpha)
    cols = [0, 1, 6, 7, 8, 9, 10, 11]  # phi, theta, p, q, r, u, v, w in the 12-state

    def unpack(z: Array) -> Tuple[Array, Array, Array, Array]:
        x = np.array([z[0], z[1], psi0, *zeta0])
        y = z[2:8].copy()
        u, du = _u_of(z[8:13])
        return x, y, u, du

    def evaluate(z: Array) -> Tuple[Array, Array]:
        x, y, u, du = unpack(z)
        jac = _model.jacobian(params, x, y, u, wind=w, t=0.0, munk=munk)
        f, a, b = jac.f, jac.A, jac.B
        r = np.empty(13)
        jr = np.zeros((13, 13))
        r[0:6] = f[6:12]
        r[6:9] = f[0:3] - np.array([0.0, 0.0, psidot])
        r[9] = (y[3] ** 2 + y[4] ** 2 + y[5] ** 2 - v_air**2) / (2.0 * v_air)
        r[10] = f[5] + climb
        r[11] = y[4]
        r[12] = y[5] * ca - y[3] * sa
        rows = [6, 7, 8, 9, 10, 11, 0, 1, 2]  # ydot, gammadot in f
        for k, i in enumerate(rows):
            jr[k, :8] = a[i, cols]
            jr[k, 8:] = b[i] @ du
        jr[9, 5:8] = y[3:6] / v_air
        jr[10, :8] = a[5, cols]
        jr[10, 8:] = b[5] @ du
        jr[11, 6] = 1.0
        jr[12, 5], jr[12, 7] = -sa, ca
        return r, jr

    cache: Dict[bytes, Tuple[Array, Array]] = {}

    def cached(z: Array) -> Tuple[Array, Array]:
        key = z.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = evaluate(z)
        return cache[key]

    # start: wings level, hull along the airflow at the trim's pitch, thrust balancing the drag
    gam = math.asin(max(-1.0, min(1.0, climb / v_air)))
    q_pa = 0.5 * params.rho_kg_m3 * v_air**2
    f_half = max(q_pa * params.c_x[0] / (2.0 * math.cos(params.xi_rad)), 1.0)
    z0 = np.array([0.0, gam + alpha, 0.0, 0.0, psidot, v_air * ca, 0.0, v_air * sa, f_half, f_half, 0.0, 0.0, 0.0])
    sol = least_squares(lambda z: cached(z)[0], z0, jac=lambda z: cached(z)[1], method="lm",
                        xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=400)
    z = sol.x
    r, _ = evaluate(z)
    x, y, u, _ = unpack(z)
    act = _model.u_to_actuators(u)
    margins, bad = _margins(act, limits)
    res = TrimResult(flight=flight, x=x, y=y, u=u, actuators=act, residual=float(np.max(np.abs(r))), residuals=r,
                     margins=margins, params=params, munk=munk, wind=w, alpha_rad=alpha, nfev=int(sol.nfev))
    if not res.residual <= TRIM_TOL or abs(z[1]) >= 0.5 * math.pi:
        raise _trim_error(f"no trim found for {flight}: the solver stopped at residual {res.residual:.3g} "
                          f"({sol.message}); the flight may need more than the airship's aerodynamics and thrust can give", [], None)
    if bad:
        parts = "; ".join(_describe(*v) for v in bad)
        raise _trim_error(f"no trim within the actuator limits for {flight}: {parts}", bad, res)
    return res
