"""The airship model's pieces as functions: the plant as an API (docs/model.md sections 2-3, 10, 11).

Every function is computed by the Rust core, with the code the simulator runs (there is no
second implementation in numpy), and takes the airship's parameters as an
:class:`~stratotrack.AirshipParams`::

    import numpy as np
    import stratotrack as st

    p = st.AirshipParams()
    M = st.model.mass_matrix(p)                                # (6, 6)
    y = np.array([0.0, 0.0, 0.01, 10.0, 0.5, -0.2])            # [p, q, r, u, v, w]
    n3, q = st.model.aero(p, y)                                # N3 (6,), Q (Pa)
    B = st.model.input_matrix(p, q)                            # (6, 6)
    x = np.array([0.0, 0.02, 0.3, 0.0, 0.0, -2e4])             # [phi, theta, psi, x_n, y_e, z_d]
    u = np.zeros(6)
    xdot, ydot = st.model.plant_rhs(p, x, y, u)                # M ydot = T theta + N3 + B u

**Conventions** (docs/model.md section 1). SI units (rad, m, s, N, N m, Pa). Earth frame NED,
body frame at the centre of volume (x forward, y right, z down). Plant state
``x = [phi, theta, psi, x_n, y_e, z_d]`` (Z-Y-X Euler angles, rad; position of the centre of
volume, m NED) and ``y = [p, q, r, u, v, w]`` (body rates rad/s, body velocity m/s); generalized
forces ``[L, M, N, X, Y, Z]`` (body moments about the centre of volume N m, body forces N); input
vector ``u = [F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]``.

**Batches.** Every array argument is one value (``(6,)``, ``(3,)``, a scalar ``Q``) or a batch
with a leading axis (``(n, 6)``, ``(n,)``); the batched arguments of one call must share ``n``,
and an unbatched one is used for every row. The results have the leading axis when any
argument has it. A batch gives, row by row, exactly the numbers of single calls (bit for bit).

**Errors.** A bad shape, a batch-size mismatch or an argument of the wrong type raises
:class:`~stratotrack.errors.ConfigurationError` naming the argument (``param``) and its shape.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Optional

import numpy as np
import numpy.typing as npt

from ._core import (
    model_actuators_to_u,
    model_aero,
    model_closed_loop_rhs,
    model_coriolis_gravity,
    model_input_matrix,
    model_jacobian,
    model_mass_matrix,
    model_plant_rhs,
    model_u_to_actuators,
)
from .config.checks import invalid
from .config.realism import Wind
from .config.scenario import AirshipParams, Scenario

__all__ = [
    "mass_matrix",
    "coriolis_gravity",
    "aero",
    "Aero",
    "input_matrix",
    "u_to_actuators",
    "actuators_to_u",
    "plant_rhs",
    "PlantRhs",
    "jacobian",
    "PlantJacobian",
    "closed_loop_rhs",
]

Array = npt.NDArray[np.float64]


class Aero(NamedTuple):
    """The aerodynamics at one air-relative velocity (or a batch), as :func:`aero` returns it.

    Attributes
    ----------
    N3 : numpy.ndarray, shape (6,) or (n, 6)
        Aerodynamic wrench ``[L_a, M_a, N_a, X_a, Y_a, Z_a]`` (N m, N; body frame).
    Q : numpy.ndarray, shape () or (n,)
        Dynamic pressure ``Q = rho V^2 / 2`` (Pa).
    """

    N3: Array
    Q: Array


class PlantRhs(NamedTuple):
    """The plant's state derivative, as :func:`plant_rhs` returns it.

    Attributes
    ----------
    xdot : numpy.ndarray, shape (6,) or (n, 6)
        ``[phidot, thetadot, psidot, x_n dot, y_e dot, z_d dot]`` (rad/s, m/s NED).
    ydot : numpy.ndarray, shape (6,) or (n, 6)
        ``[pdot, qdot, rdot, udot, vdot, wdot]`` (rad/s^2, m/s^2).
    """

    xdot: Array
    ydot: Array


def _params(p: Any) -> dict:
    if not isinstance(p, AirshipParams):
        raise invalid("p", p, "must be a stratotrack.AirshipParams")
    return p.to_config()


def _array(name: str, value: Any) -> Array:
    """``value`` as a float64 array (shapes are checked by the core)."""
    if isinstance(value, (str, bytes)) or np.iscomplexobj(value):
        raise invalid(name, value, "must be an array of real numbers")
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise invalid(name, value, "must be an array of real numbers") from e


def _real(name: str, value: Any) -> float:
    if isinstance(value, (str, bytes, bool, np.bool_)) or np.iscomplexobj(value):
        raise invalid(name, value, "must be a real number")
    try:
        return float(value)
    except (TypeError, ValueError) as e:
        raise invalid(name, value, "must be a real number") from e


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise invalid(name, value, "must be True or False")
    return bool(value)


def mass_matrix(p: AirshipParams) -> Array:
    """The generalized mass matrix ``M`` (docs/model.md section 3.3).

    ``M a = L(a) theta`` for every 6-vector ``a``: the rigid body about the centre of volume plus
    the added mass ``rho Vol k1`` (surge), ``rho Vol k2`` (sway, heave) and the added inertia
    ``rho Vol k3`` (pitch, yaw). Symmetric and positive definite.

    Parameters
    ----------
    p : AirshipParams
        The airship.

    Returns
    -------
    numpy.ndarray
        ``M``, shape ``(6, 6)``, rows and columns ordered ``[p, q, r, u, v, w]``: kg m^2 in the
        angular block, kg in the linear block, kg m in the couplings.

    Raises
    ------
    ConfigurationError
        ``p`` is not an :class:`~stratotrack.AirshipParams` or its mass matrix is not positive
        definite (``param`` ``"p"``).
    """
    return model_mass_matrix(_params(p))


def coriolis_gravity(p: AirshipParams, gamma: Any, y: Any, *, munk: bool = False, matrix: bool = False) -> Any:
    """The Coriolis/centripetal and gravity-buoyancy wrench ``N1 + N2 = T(gamma, y) theta``
    (docs/model.md section 3.4).

    ``N1`` is Kirchhoff's rigid-body and added-mass term (without the Munk moment unless
    ``munk``), ``N2`` the gravity-buoyancy couple under neutral buoyancy (weight at the centre of
    gravity, buoyancy at the centre of volume); ``theta`` is ``p.theta()`` (section 3.2).

    Parameters
    ----------
    p : AirshipParams
        The airship (``theta`` and ``g_m_s2``).
    gamma : array_like, shape (3,) or (n, 3)
        Attitude ``[phi, theta, psi]`` (rad, Z-Y-X Euler angles of the body relative to NED).
    y : array_like, shape (6,) or (n, 6)
        Body velocity ``[p, q, r, u, v, w]`` (rad/s, m/s). In the air-relative plant (section
        11) the plant evaluates ``T`` at the air-relative velocity.
    munk : bool, optional
        Add the Munk moment (the scenario's ``munk`` option). Default ``False`` (the paper's).
    matrix : bool, optional
        Also return ``T`` itself. Default ``False``.

    Returns
    -------
    numpy.ndarray or tuple of numpy.ndarray
        ``T theta`` (N m, N; body frame), shape ``(6,)`` or ``(n, 6)``; with ``matrix=True`` the
        pair ``(T theta, T)``, ``T`` of shape ``(6, 8)`` or ``(n, 6, 8)`` (columns in the order
        of ``theta``).

    Raises
    ------
    ConfigurationError
        A bad shape (``param`` ``"gamma"`` or ``"y"``), batch sizes that differ, or bad ``p``.
    """
    t_theta, t = model_coriolis_gravity(_params(p), _array("gamma", gamma), _array("y", y), _flag("munk", munk))
    return (t_theta, t) if _flag("matrix", matrix) else t_theta


def aero(p: AirshipParams, y_air: Any) -> Aero:
    """The aerodynamic wrench ``N3`` and the dynamic pressure ``Q`` (docs/model.md section 3.5).

    ``V = |[u, v, w]|``, ``Q = rho V^2 / 2``, angle of attack ``alpha = atan2(w, u)``, sideslip
    ``beta = atan2(v cos(alpha), u)``; at ``V = 0``, ``alpha = beta = 0`` and ``Q = 0``.

    Parameters
    ----------
    p : AirshipParams
        The airship (``rho_kg_m3`` and the aerodynamic coefficients).
    y_air : array_like, shape (6,) or (n, 6)
        Air-relative body velocity ``[p, q, r, u, v, w]`` (rad/s, m/s); in still air the body
        velocity itself. Only ``[u, v, w]`` is used.

    Returns
    -------
    Aero
        ``(N3, Q)``: ``N3 = [L_a, M_a, N_a, X_a, Y_a, Z_a]`` (N m, N; body frame), shape ``(6,)``
        or ``(n, 6)``; ``Q`` (Pa), a 0-d array or shape ``(n,)``.

    Raises
    ------
    ConfigurationError
        A bad shape (``param`` ``"y_air"``) or bad ``p``.
    """
    n3, q = model_aero(_params(p), _array("y_air", y_air))
    return Aero(n3, q)


def input_matrix(p: AirshipParams, Q: Any) -> Array:
    """The input matrix ``B(Q)`` of the wrench ``B u`` (docs/model.md section 3.6).

    Columns 1-4 are the thrust components ``[r x f; f]`` of the two vectored propellers at
    ``(x_p, +-y_p, z_p)``; columns 5-6 the rudder and elevator through ``2 Q C_n4, 2 Q C_y4``
    and ``2 Q C_m4, 2 Q C_z4``. Singular at ``Q = 0``.

    Parameters
    ----------
    p : AirshipParams
        The airship (propeller geometry ``x_p_m, y_p_m, z_p_m, xi_rad`` and the 4th coefficients).
    Q : float or array_like, shape () or (n,)
        Dynamic pressure (Pa), e.g. ``aero(p, y_air).Q``.

    Returns
    -------
    numpy.ndarray
        ``B``, shape ``(6, 6)`` or ``(n, 6, 6)``: rows ``[L, M, N, X, Y, Z]``, columns the entries
        of ``u`` (N m and N per N of thrust, per rad of deflection).

    Raises
    ------
    ConfigurationError
        A bad shape (``param`` ``"Q"``) or bad ``p``.
    """
    return model_input_matrix(_params(p), _array("Q", Q))


def u_to_actuators(u: Any) -> Array:
    """The physical actuators of input vectors (Remark 3; docs/model.md sections 3.6 and 10).

    ``F_i = hypot(u_i, u_{i+2})``, ``mu_i = atan2(u_{i+2}, u_i)`` in ``(-pi, pi]``,
    ``delta_R = u_5``, ``delta_E = u_6``.

    Parameters
    ----------
    u : array_like, shape (6,) or (n, 6)
        Input vector ``[F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]``
        (N, rad).

    Returns
    -------
    numpy.ndarray
        ``a = [F_1, F_2, mu_1, mu_2, delta_R, delta_E]`` (N, N, rad, rad, rad, rad), the shape of
        ``u``.

    Raises
    ------
    ConfigurationError
        A bad shape (``param`` ``"u"``).
    """
    return model_u_to_actuators(_array("u", u))


def actuators_to_u(a: Any) -> Array:
    """The input vectors of physical actuators, ``u(a)`` (docs/model.md section 10).

    The inverse of :func:`u_to_actuators` for ``F_i >= 0`` (to round-off).

    Parameters
    ----------
    a : array_like, shape (6,) or (n, 6)
        ``[F_1, F_2, mu_1, mu_2, delta_R, delta_E]`` (N, N, rad, rad, rad, rad).

    Returns
    -------
    numpy.ndarray
        ``u = [F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]``, the
        shape of ``a``.

    Raises
    ------
    ConfigurationError
        A bad shape (``param`` ``"a"``).
    """
    return model_actuators_to_u(_array("a", a))


def plant_rhs(
    p: AirshipParams, x: Any, y: Any, u: Any, wind: Optional[Wind] = None, t: float = 0.0, *, munk: bool = False
) -> PlantRhs:
    """The plant's state derivative at a given input vector (docs/model.md sections 2, 3 and 11).

    Still air (``wind=None``)::

        xdot = R(gamma) y
        M ydot = T(gamma, y) theta + N3(y) + B(Q) u

    With a wind ``w(t, zeta)`` the plant is the air-relative one of section 11: ``y`` is the
    air-relative velocity ``y_r = [omega; v_r]`` (what the closed loop integrates), and::

        gammadot = R_gamma omega,   zetadot = R_g v_r + w(t, zeta)
        M ydot_r = T(gamma, y_r) theta + N3(y_r) + B(Q_r) u + G_w

    with the gust moment ``G_w`` of the wind's rate of change along the path. It is the closed
    loop's plant with the input held (an open-loop controller, ideal actuators): the same
    numbers, and a zero wind gives still air bit for bit.

    Parameters
    ----------
    p : AirshipParams
        The airship (the plant: its ``theta``, aerodynamics and propellers).
    x : array_like, shape (6,) or (n, 6)
        ``[phi, theta, psi, x_n, y_e, z_d]`` (rad, m NED).
    y : array_like, shape (6,) or (n, 6)
        ``[p, q, r, u, v, w]`` (rad/s, m/s), air-relative when ``wind`` is given.
    u : array_like, shape (6,) or (n, 6)
        Input vector (N, rad), docs/model.md section 3.6.
    wind : Wind, optional
        The wind (mean, shear, turbulence), evaluated exactly at time ``t``. A Dryden turbulence
        needs its ``v_ref_m_s``.
    t : float, optional
        Time (s), for the wind's turbulence. Default 0.
    munk : bool, optional
        Add the Munk moment to ``T`` (docs/model.md section 3.4). Default ``False``.

    Returns
    -------
    PlantRhs
        ``(xdot, ydot)``, each of shape ``(6,)`` or ``(n, 6)``.

    Raises
    ------
    ConfigurationError
        A bad shape (``param`` ``"x"``, ``"y"`` or ``"u"``), batch sizes that differ, a
        non-finite ``t``, or a bad ``p`` or ``wind``.
    """
    if wind is not None and not isinstance(wind, Wind):
        raise invalid("wind", wind, "must be a stratotrack.Wind or None")
    t_s = _real("t", t)
    xdot, ydot = model_plant_rhs(
        _params(p), _array("x", x), _array("y", y), _array("u", u),
        None if wind is None else wind.to_config(), t_s, _flag("munk", munk),
    )
    return PlantRhs(xdot, ydot)


class PlantJacobian(NamedTuple):
    """The plant's derivative and its exact Jacobians, as :func:`jacobian` returns them.

    The state is ``s = [x; y] = [phi, theta, psi, x_n, y_e, z_d, p, q, r, u, v, w]`` (``y``
    air-relative with a wind), ``f(s, u) = [xdot; ydot]``.

    Attributes
    ----------
    f : numpy.ndarray, shape (12,) or (n, 12)
        ``[xdot; ydot]`` (rad/s, m/s, rad/s^2, m/s^2).
    A : numpy.ndarray, shape (12, 12) or (n, 12, 12)
        ``df/ds``: entry ``(i, j)`` in the unit of ``f_i`` per unit of ``s_j``.
    B : numpy.ndarray, shape (12, 6) or (n, 12, 6)
        ``df/du``: per N (thrust components) or per rad (rudder, elevator).
    """

    f: Array
    A: Array
    B: Array


def jacobian(
    p: AirshipParams, x: Any, y: Any, u: Any, wind: Optional[Wind] = None, t: float = 0.0, *, munk: bool = False
) -> PlantJacobian:
    """The plant's exact Jacobians ``A = df/d[x; y]`` (12 x 12) and ``B = df/du`` (12 x 6)
    (docs/model.md section 17).

    Computed by the Rust core with forward-mode dual numbers (one evaluation of the plant with
    16 partial derivatives), not by finite differences: exact to rounding. The plant is the one
    of :func:`plant_rhs` (the same arguments, still air or the air-relative plant of section
    11 in ``wind`` at time ``t``); ``f`` equals :func:`plant_rhs` to 1e-14 relative.

    Parameters
    ----------
    p, x, y, u, wind, t, munk
        As for :func:`plant_rhs` (single values or batches with a leading axis).

    Returns
    -------
    PlantJacobian
        ``(f, A, B)``: shapes ``(12,)``, ``(12, 12)``, ``(12, 6)``, with a leading axis ``n``
        for a batch.

    Raises
    ------
    ConfigurationError
        As for :func:`plant_rhs`.
    """
    if wind is not None and not isinstance(wind, Wind):
        raise invalid("wind", wind, "must be a stratotrack.Wind or None")
    t_s = _real("t", t)
    f, a, b = model_jacobian(
        _params(p), _array("x", x), _array("y", y), _array("u", u),
        None if wind is None else wind.to_config(), t_s, _flag("munk", munk),
    )
    return PlantJacobian(f, a, b)


def closed_loop_rhs(scenario: Scenario, t: float, state: Any, *, psi_c_near: Optional[float] = None) -> Array:
    """The whole closed loop's derivative ``d state / dt``: plant, controller, actuators and
    environment, as the simulator integrates it.

    The state is in the documented layout (docs/model.md section 1.1, ``rust/simulator/layout.rs``),
    as :meth:`stratotrack.Simulator.states` returns it: ``x`` 0..6, ``y`` 6..12 (air-relative
    with wind), then the controller's states (adaptive: ``zf1``, ``zf2``, ``Yf`` as a 6x8 matrix
    stored column-major, ``thetahat``; 80 in all), then the actuators' lag states. The 12 entries
    of ``Yf`` that are zero at all times have derivative 0 and must be 0. The reference is
    evaluated at ``t`` and the wind's turbulence exactly at ``t``.

    Parameters
    ----------
    scenario : Scenario
        The closed loop.
    t : float
        Time (s).
    state : array_like, shape (n_states,) or (n, n_states)
        The closed-loop state(s); ``n_states`` as ``Simulator(scenario).n_states``.
    psi_c_near : float, optional
        The reference heading ``psi_c`` is taken on the 2 pi branch nearest this (rad). Default:
        the state's own heading ``psi = state[2]``. A run keeps ``psi_c`` continuous; the two
        agree while the heading error stays below pi.

    Returns
    -------
    numpy.ndarray
        ``d state / dt``, the shape of ``state``.

    Raises
    ------
    ConfigurationError
        A bad shape (``param`` ``"state"``), a non-zero structurally zero ``Yf`` entry, a
        non-finite ``t`` or ``psi_c_near``.
    SimulationError
        The loop is not defined there (e.g. :class:`~stratotrack.errors.SingularityError` at zero
        airspeed, :class:`~stratotrack.errors.TrajectoryError` for a degenerate reference).
    """
    if not isinstance(scenario, Scenario):
        raise invalid("scenario", scenario, "must be a stratotrack.Scenario")
    t_s = _real("t", t)
    hint = None if psi_c_near is None else _real("psi_c_near", psi_c_near)
    return model_closed_loop_rhs(scenario._core_simulator(), t_s, _array("state", state), hint)
