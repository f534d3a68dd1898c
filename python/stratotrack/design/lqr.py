"""LQR design on the linearised plant (docs/model.md section 18): trim, linearise, solve the
continuous algebraic Riccati equation, return the :class:`~stratotrack.LQR` configuration.

The design's state is the controller's tracking error ``e = [e_gamma; e_zeta; e_y]`` (12; rad,
m in the reference's heading frame, rad/s, m/s), which at a trim flying north (``psi = 0``,
position 0) is the deviation of the plant state ``[x; y]`` itself, so the plant's Jacobians
``A = df/d[x; y]``, ``B = df/du`` are the design model. With integral action the state is
augmented with ``s = int e_x dt`` (``e_x = e[0:6]``): ``A_aug = [[A, 0], [C, 0]]``,
``B_aug = [B; 0]``, ``C = [I_6, 0]``. The law is ``u = u_ff - K e - K_i s`` with
``[K, K_i] = R^-1 B_aug^T P`` (``P`` the stabilising solution of the Riccati equation) and
``u_ff`` the trim input, ``gamma_0`` the trim attitude (the reference's attitude is level).

Default weights (Bryson's rule, ``Q = diag(1 / e_max^2)``, ``R = diag(1 / u_max^2)``):
``e_max`` = 0.1 rad (attitude), 20 m (position), 0.02 rad/s (rates), 1 m/s (velocity),
10 rad s and 2000 m s (integrals: a heavier weight winds the integrals up at the actuator
limits, docs/comparison.md); ``u_max`` from the scenario's actuator limits (thrust per
propeller, rudder and elevator deflection), else 10 kN and 20 degrees.

The design model is the scenario's ``model`` (its ``plant`` when ``model`` is None) with the
scenario's Munk option, in still air, trimmed by :func:`stratotrack.trim` at zero angle of
attack and linearised exactly by :func:`stratotrack.linearize`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, NamedTuple, Optional, Tuple, Union

import numpy as np

from .._optional import require
from ..config.checks import finite_real, invalid
from ..config.controllers import LQR
from ..config.scenario import AirshipParams, Scenario
from ..run.simulator import Simulator
from ..plant import LevelFlight, TrimResult, linearize, trim

__all__ = ["lqr_design", "lqr_synthesis", "LqrDesign", "E_MAX", "S_MAX"]

Array = np.ndarray

#: Bryson's maximum errors of ``e`` (rad, m, rad/s, m/s), the default ``q = 1 / E_MAX^2``.
E_MAX = np.array([0.1] * 3 + [20.0] * 3 + [0.02] * 3 + [1.0] * 3)
#: Bryson's maximum integrals of ``e_x`` (rad s, m s), the default ``q_i = 1 / S_MAX^2``.
S_MAX = np.array([10.0] * 3 + [2000.0] * 3)


class LqrDesign(NamedTuple):
    """What :func:`lqr_synthesis` computed: the controller and its design model."""

    #: The configuration to put in ``Scenario.controller``.
    controller: LQR
    #: The trim (design point, :func:`stratotrack.trim`): ``x``, ``y``, ``u``, residual, margins.
    trim: TrimResult
    #: Plant Jacobians at the trim, ``A`` (12 x 12) and ``B`` (12 x 6).
    a: Array
    b: Array
    #: The design model: augmented with the integrals when ``integral`` (18 states), else A, B.
    a_design: Array
    b_design: Array
    #: The weights used (square matrices of the design model's size and 6 x 6).
    q: Array
    r: Array
    #: The gain ``[K, K_i]`` (6 x 18) or ``K`` (6 x 12).
    gain: Array
    #: Eigenvalues of ``a_design - b_design @ gain`` (1/s).
    eigenvalues: Array


def _weights(w: Any, n: int, default: Array, name: str) -> Array:
    if w is None:
        return np.diag(default)
    m = np.asarray(w, dtype=float)
    if m.shape == (n,):
        m = np.diag(m)
    if m.shape != (n, n) or not np.all(np.isfinite(m)):
        raise invalid(name, w, f"must be {n} finite numbers (a diagonal) or an {n} x {n} matrix")
    if not np.allclose(m, m.T, rtol=0.0, atol=1e-12 * max(1.0, float(np.abs(m).max()))):
        raise invalid(name, w, "must be symmetric")
    return m


def _rows(m: Array) -> Tuple[Tuple[float, ...], ...]:
    return tuple(tuple(float(v) for v in row) for row in m)


def _u_max(scn: Optional[Scenario]) -> Array:
    act = scn.actuators if scn is not None else None
    f = act.thrust_max_n if act is not None and act.thrust_max_n is not None else 1.0e4
    dr = act.rudder_max_rad if act is not None and act.rudder_max_rad is not None else math.radians(20.0)
    de = act.elevator_max_rad if act is not None and act.elevator_max_rad is not None else math.radians(20.0)
    return np.array([f, f, f, f, dr, de])


def _reference_speed(scn: Scenario) -> float:
    """The reference's speed at t = 0 (m/s): the body velocity ``y_c`` of a one-step run."""
    res = Simulator(scn).run(t_final_s=1e-3, dt_s=1e-3, record_every=1)
    return float(np.linalg.norm(res.y_ref[0, 3:6]))


def _design_point(model: Union[Scenario, AirshipParams], p: AirshipParams, scn: Optional[Scenario],
                  at: Any) -> TrimResult:
    """The trim to design at: level straight flight heading north at the origin, still air
    (where the controller's error is the deviation of the plant state, docs/model.md 16.1)."""
    if isinstance(at, TrimResult):
        if not isinstance(at.flight, LevelFlight) or at.wind is not None or at.x[2] != 0.0:
            raise invalid("at", "TrimResult", "must be a level straight trim (LevelFlight) heading north (psi = 0) "
                                              "in still air: the design's error coordinates are those of that trim")
        if at.params != p:
            raise invalid("at", "TrimResult", "was trimmed for other airship parameters than the design's")
        return at
    if at is None:
        if scn is None:
            raise invalid("at", at, "the airspeed (m/s) is needed when designing for AirshipParams")
        speed = _reference_speed(scn)
    elif isinstance(at, LevelFlight):
        speed = at.airspeed_m_s
    else:
        speed = finite_real("at", at)
    return trim(model, LevelFlight(speed), wind=False, heading_rad=0.0, position_m=(0.0, 0.0, -2.0e4))


def lqr_synthesis(scenario_or_params: Union[Scenario, AirshipParams], q: Any = None, r: Any = None, *,
                  at: Any = None, integral: bool = True, q_i: Any = None) -> LqrDesign:
    """The LQR design with its model (see :func:`lqr_design` for the arguments)."""
    scn = scenario_or_params if isinstance(scenario_or_params, Scenario) else None
    model: Union[Scenario, AirshipParams]
    if scn is not None:
        # the controller's model of the airship, in still air
        p = scn.model if scn.model is not None else scn.plant
        model = dataclasses.replace(scn, plant=p, model=None, wind=None)
    elif isinstance(scenario_or_params, AirshipParams):
        p = model = scenario_or_params
    else:
        raise invalid("scenario_or_params", scenario_or_params, "must be a stratotrack.Scenario or AirshipParams")
    tr = _design_point(model, p, scn, at)
    lin = linearize(model, at=tr)
    a, b = lin.A, lin.B
    qx = _weights(q, 12, 1.0 / E_MAX**2, "q")
    rr = _weights(r, 6, 1.0 / _u_max(scn) ** 2, "r")
    linalg = require("scipy.linalg", extra="design", feature="st.lqr_design")
    if integral:
        qs = _weights(q_i, 6, 1.0 / S_MAX**2, "q_i")
        ad = np.zeros((18, 18))
        ad[:12, :12] = a
        ad[12:, :6] = np.eye(6)
        bd = np.vstack([b, np.zeros((6, 6))])
        qd = linalg.block_diag(qx, qs)
    else:
        ad, bd, qd = a, b, qx
    # inputs scaled to unit weight (u = D u_s, D = diag(R)^-1/2): N and rad weights differ by 1e10
    if not np.all(np.diag(rr) > 0.0) or not np.all(np.linalg.eigvalsh(rr) > 0.0):
        raise invalid("r", r, "must be positive definite")
    dsc = np.diag(1.0 / np.sqrt(np.diag(rr)))
    rs, bs = dsc @ rr @ dsc, bd @ dsc
    try:
        pr = linalg.solve_continuous_are(ad, bs, qd, rs)
    except (np.linalg.LinAlgError, ValueError) as e:
        raise invalid("q", q, f"the Riccati equation has no stabilising solution at {tr.flight} ({e})") from None
    gain = dsc @ np.linalg.solve(rs, bs.T @ pr)
    eig = np.linalg.eigvals(ad - bd @ gain)
    if not np.all(eig.real < 0.0):
        raise invalid("q", q, f"the design is not stable at {tr.flight} (max Re = {eig.real.max():.3e})")
    k = gain[:, :12]
    k_i = gain[:, 12:] if integral else np.zeros((6, 6))
    ctrl = LQR(k=_rows(k), k_i=_rows(k_i), u_ff=tuple(float(v) for v in tr.u), gamma_0=tuple(float(v) for v in tr.x[:3]))
    return LqrDesign(ctrl, tr, a, b, ad, bd, qd, rr, gain, eig)


def lqr_design(scenario_or_params: Union[Scenario, AirshipParams], q: Any = None, r: Any = None, *,
               at: Any = None, integral: bool = True, q_i: Any = None) -> LQR:
    """An LQR tracking controller designed on the plant linearised at a level straight trim.

    Parameters
    ----------
    scenario_or_params : Scenario or AirshipParams
        The design model: a scenario's ``model`` (its ``plant`` when ``model`` is None), or
        the parameters themselves. Its actuator limits set the default ``r``.
    q : array_like, optional
        State weight on ``e`` (12 numbers, a diagonal, or 12 x 12). Default: Bryson's rule
        with :data:`E_MAX`.
    r : array_like, optional
        Input weight (6 or 6 x 6). Default: ``1 / u_max^2``.
    at : float, LevelFlight or TrimResult, optional
        The design point: an airspeed (m/s) or a :class:`~stratotrack.LevelFlight` (trimmed by
        :func:`stratotrack.trim` heading north at 20 km in still air, within the scenario's
        actuator limits), or such a trim itself. Default: level flight at the reference's
        speed at t = 0 (a scenario).
    integral : bool
        Integral action on ``e_x`` (attitude and position errors).
    q_i : array_like, optional
        Weight on the integrals (6 or 6 x 6); default Bryson's rule with :data:`S_MAX`.

    Returns
    -------
    LQR
        ``k``, ``k_i``, ``u_ff`` (the trim input) and ``gamma_0`` (the trim attitude).

    Raises
    ------
    ConfigurationError
        A weight of the wrong shape, no trim (:class:`~stratotrack.TrimError`), or no
        stabilising solution.
    """
    return lqr_synthesis(scenario_or_params, q, r, at=at, integral=integral, q_i=q_i).controller
