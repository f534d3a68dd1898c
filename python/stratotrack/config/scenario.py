"""Scenario configuration: frozen, documented dataclasses.

Units are SI and in the field names (``mass_kg``, ``rho_kg_m3``, ``dt_s``); angles in rad.
Frames (docs/model.md section 1): Earth frame NED (x north, y east, z down), body frame at the centre of
volume (x forward, y right, z down). Vectors of the plant state use the order of docs/model.md section 1
``x = [phi, theta, psi, x_n, y_e, z_d]``, ``y = [p, q, r, u, v, w]``.

Make variants with :func:`dataclasses.replace`::

    import dataclasses, stratotrack as st
    scn = st.paper_scenario("A")
    heavy = dataclasses.replace(scn, plant=dataclasses.replace(scn.plant, mass_kg=6.0e4))

Every dataclass checks types, shapes and finiteness when built; a :class:`Scenario` is also
validated as a whole by the Rust core (ranges, gain conditions, the reference at t = 0), so a
bad configuration raises :class:`~stratotrack.errors.ConfigurationError` immediately.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Dict, Optional, Tuple, Union

from .. import _core
from .checks import _coerce, _err, _real, _repr, _vec  # noqa: F401 (_real, _repr: used by other modules)
from .realism import Actuators, Dryden, Wind
from .controllers import CE_DAMPINGS, CONTROLLER_TYPES, PID_MODES, AdaptiveGains, CEGains, ControllerGains, OpenLoop, PidGains  # noqa: F401

__all__ = [
    "AirshipParams",
    "Helix",
    "Line",
    "Fourier",
    "circle",
    "AdaptiveGains",
    "PidGains",
    "CEGains",
    "PID_MODES",
    "InitialState",
    "Limits",
    "Scenario",
    "paper_scenario",
    "PAPER_THETA_HAT0",
    "THETA_LABELS",
]

#: ``"frenet"`` (the paper's), ``"level"`` (zero roll, body x along the path) and ``"air"``
#: (level along the air-relative path velocity, the path velocity minus the mean wind:
#: docs/model.md section 12).
ATTITUDE_MODES: Tuple[str, ...] = ("frenet", "level", "air")
PAPER_THETA_HAT0: Tuple[float, ...] = (5e7, 3e8, 3e8, -6e4, 6.5e4, 1.1e5, 3e5, 9e5)
THETA_LABELS: Tuple[str, ...] = (
    "I_x",
    "I_y + rho Vol k3",
    "I_z + rho Vol k3",
    "I_xz",
    "m + rho Vol k1",
    "m + rho Vol k2",
    "m x_g",
    "m z_g",
)


@dataclass(frozen=True)
class AirshipParams:
    """Physical parameters (Table 1 of the paper, docs/model.md section 3.1; y_p = 10 m by choice,
    because B is singular for the printed y_p = 0). Aerodynamic coefficients are dimensional."""

    mass_kg: float = 5.6e4
    volume_m3: float = 7.4e5
    rho_kg_m3: float = 0.089
    x_g_m: float = 5.0
    z_g_m: float = 15.0
    x_p_m: float = 4.0
    y_p_m: float = 10.0
    z_p_m: float = 40.0
    i_x_kg_m2: float = 5e7
    i_y_kg_m2: float = 2.9e8
    i_z_kg_m2: float = 2.9e8
    i_xz_kg_m2: float = -6e4
    xi_rad: float = math.pi / 6
    k: Tuple[float, float, float] = (0.17, 0.83, 0.52)
    c_l1: float = 2.4e4
    c_m: Tuple[float, float, float, float] = (7.7e4,) * 4
    c_n: Tuple[float, float, float, float] = (7.7e4,) * 4
    c_x: Tuple[float, float] = (657.0, 657.0)
    c_y: Tuple[float, float, float, float] = (657.0,) * 4
    c_z: Tuple[float, float, float, float] = (657.0,) * 4
    g_m_s2: float = 9.81

    _SCALARS = (
        "mass_kg", "volume_m3", "rho_kg_m3", "x_g_m", "z_g_m", "x_p_m", "y_p_m", "z_p_m",
        "i_x_kg_m2", "i_y_kg_m2", "i_z_kg_m2", "i_xz_kg_m2", "xi_rad", "c_l1", "g_m_s2",
    )
    _VECTORS = (("k", 3), ("c_m", 4), ("c_n", 4), ("c_x", 2), ("c_y", 4), ("c_z", 4))

    def __post_init__(self):
        _coerce(self, "airship", self._SCALARS, self._VECTORS)

    def theta(self) -> Tuple[float, ...]:
        """The parameter vector theta of docs/model.md section 3.2 (the 'true values' of the estimates)."""
        rv = self.rho_kg_m3 * self.volume_m3
        m = self.mass_kg
        return (
            self.i_x_kg_m2,
            self.i_y_kg_m2 + rv * self.k[2],
            self.i_z_kg_m2 + rv * self.k[2],
            self.i_xz_kg_m2,
            m + rv * self.k[0],
            m + rv * self.k[1],
            m * self.x_g_m,
            m * self.z_g_m,
        )

    def to_config(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


@dataclass(frozen=True)
class Helix:
    """``zeta_c = [cx + R sin(w t + ph), cy + R cos(w t + ph), cz - climb t]`` (m, NED).

    The default is the paper's helix ``[500 sin(0.01t), 500 cos(0.01t), -2t - 20000]``: it climbs
    at 2 m/s (z down) while turning counter-clockwise seen from above (sigma = -1)."""

    radius_m: float = 500.0
    rate_rad_s: float = 0.01
    climb_m_s: float = 2.0
    center_m: Tuple[float, float, float] = (0.0, 0.0, -20000.0)
    phase_rad: float = 0.0

    def __post_init__(self):
        _coerce(self, "helix", ("radius_m", "rate_rad_s", "climb_m_s", "phase_rad"), (("center_m", 3),))

    def to_config(self) -> dict:
        return {"kind": "helix", **{f.name: getattr(self, f.name) for f in dataclasses.fields(self)}}


def circle(radius_m: float = 500.0, rate_rad_s: float = 0.01, center_m=(0.0, 0.0, -20000.0)) -> Helix:
    """A level circle (a helix that does not climb)."""
    return Helix(radius_m=radius_m, rate_rad_s=rate_rad_s, climb_m_s=0.0, center_m=center_m)


@dataclass(frozen=True)
class Line:
    """A straight line at constant velocity (use ``attitude_mode="level"``: a line has no
    Frenet frame)."""

    start_m: Tuple[float, float, float] = (0.0, 0.0, -20000.0)
    velocity_m_s: Tuple[float, float, float] = (5.0, 0.0, 0.0)

    def __post_init__(self):
        _coerce(self, "line", (), (("start_m", 3), ("velocity_m_s", 3)))

    def to_config(self) -> dict:
        return {"kind": "line", "start_m": self.start_m, "velocity_m_s": self.velocity_m_s}


_AXES = {"x": 0, "n": 0, "north": 0, "y": 1, "e": 1, "east": 1, "z": 2, "d": 2, "down": 2}


@dataclass(frozen=True)
class Fourier:
    """Any smooth path as a line plus sinusoids:
    ``zeta_c(t) = offset_m + velocity_m_s t + sum_k a_k sin(w_k t + ph_k) e_axis_k`` (m, NED).

    ``terms`` is a sequence of ``(axis, amplitude_m, omega_rad_s, phase_rad)`` with ``axis`` 0/1/2
    or ``"x"``/``"y"``/``"z"`` (north, east, down); at most 64 terms. Derivatives are exact. The
    paper's helix is ``Fourier(offset_m=(0, 0, -20000), velocity_m_s=(0, 0, -2),
    terms=[("x", 500, 0.01, 0), ("y", 500, 0.01, pi/2)])``; a figure-eight is
    ``[("x", 400, 0.01, 0), ("y", 200, 0.02, 0)]``. In Frenet mode the path must curve and keep
    the third component of its binormal away from zero (a frame flip is a TrajectoryError)."""

    offset_m: Tuple[float, float, float] = (0.0, 0.0, -20000.0)
    velocity_m_s: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    terms: Tuple[Tuple[float, float, float, float], ...] = ()

    def __post_init__(self):
        _coerce(self, "fourier", (), (("offset_m", 3), ("velocity_m_s", 3)))
        if isinstance(self.terms, (str, bytes)):
            raise _err("fourier.terms", self.terms, "must be a sequence of (axis, amplitude_m, omega_rad_s, phase_rad)")
        try:
            raw = list(self.terms)
        except TypeError:
            raise _err("fourier.terms", self.terms, "must be a sequence of (axis, amplitude_m, omega_rad_s, phase_rad)") from None
        if len(raw) > 64:
            raise _err("fourier.terms", len(raw), "at most 64 terms")
        terms = []
        for k, t in enumerate(raw):
            name = f"fourier.terms[{k}]"
            try:
                axis, amp, omega, phase = t
            except (TypeError, ValueError):
                raise _err(name, t, "must be (axis, amplitude_m, omega_rad_s, phase_rad)") from None
            if isinstance(axis, str):
                if axis.lower() not in _AXES:
                    raise _err(f"{name}.axis", axis, 'must be 0, 1, 2 or "x", "y", "z"')
                axis = _AXES[axis.lower()]
            elif isinstance(axis, bool) or axis not in (0, 1, 2):
                raise _err(f"{name}.axis", axis, 'must be 0, 1, 2 or "x", "y", "z"')
            terms.append((float(int(axis)), _real(f"{name}.amplitude_m", amp), _real(f"{name}.omega_rad_s", omega),
                          _real(f"{name}.phase_rad", phase)))
        object.__setattr__(self, "terms", tuple(terms))

    def to_config(self) -> dict:
        return {"kind": "fourier", "offset_m": self.offset_m, "velocity_m_s": self.velocity_m_s, "terms": self.terms}


@dataclass(frozen=True)
class InitialState:
    """Initial plant state: attitude (rad), position (m, NED), body rates (rad/s), body
    velocity (m/s). Defaults: the paper's (docs/model.md section 8)."""

    gamma_rad: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    zeta_m: Tuple[float, float, float] = (-300.0, 0.0, -19800.0)
    omega_rad_s: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    upsilon_m_s: Tuple[float, float, float] = (5.0, 0.0, 0.0)

    def __post_init__(self):
        _coerce(self, "initial", (), (("gamma_rad", 3), ("zeta_m", 3), ("omega_rad_s", 3), ("upsilon_m_s", 3)))

    def to_config(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


@dataclass(frozen=True)
class Limits:
    """Run-time checks; a run stops with a :class:`~stratotrack.errors.SimulationError` when
    one is violated."""

    max_pitch_rad: float = 1.5
    min_airspeed_m_s: float = 0.1
    max_rate_rad_s: float = 10.0
    max_speed_m_s: float = 1000.0
    max_position_error_m: float = 1.0e6

    def __post_init__(self):
        _coerce(self, "limits", [f.name for f in dataclasses.fields(self)])

    def to_config(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


#: Any controller configuration (the registry is ``controllers.CONTROLLER_TYPES``).
Controller = ControllerGains
Trajectory = Union[Helix, Line, Fourier]


@dataclass(frozen=True)
class Scenario:
    """A complete simulation set-up.

    ``plant`` is the true airship; ``model`` is what the controller assumes for aerodynamics
    and the input matrix (``None``: same as the plant). ``theta_hat0`` is the initial
    parameter estimate (and the nominal parameters of the PID acceleration mode); the true
    values are ``plant.theta()``.
    """

    plant: AirshipParams = field(default_factory=AirshipParams)
    model: Optional[AirshipParams] = None
    trajectory: Trajectory = field(default_factory=Helix)
    attitude_mode: str = "frenet"
    controller: Controller = field(default_factory=AdaptiveGains)
    initial: InitialState = field(default_factory=InitialState)
    theta_hat0: Tuple[float, ...] = PAPER_THETA_HAT0
    munk: bool = False
    limits: Limits = field(default_factory=Limits)
    #: Physical actuators (limits, lags, rate limits; docs/model.md section 10); ``None``: ideal.
    actuators: Optional[Actuators] = None
    #: Wind (mean, shear, turbulence; docs/model.md section 11); ``None``: still air. With wind
    #: the initial body velocity ``initial.upsilon_m_s`` is the air-relative one.
    wind: Optional[Wind] = None
    name: str = "custom"

    def __post_init__(self):
        for fname, types in (
            ("plant", AirshipParams),
            ("trajectory", (Helix, Line, Fourier)),
            ("controller", CONTROLLER_TYPES),
            ("initial", InitialState),
            ("limits", Limits),
        ):
            if not isinstance(getattr(self, fname), types):
                raise _err(fname, getattr(self, fname), f"must be a {types}")
        if self.model is not None and not isinstance(self.model, AirshipParams):
            raise _err("model", self.model, "must be an AirshipParams or None")
        if self.attitude_mode not in ATTITUDE_MODES:
            raise _err("attitude_mode", self.attitude_mode, f"must be one of {ATTITUDE_MODES}")
        if self.actuators is not None and not isinstance(self.actuators, Actuators):
            raise _err("actuators", self.actuators, "must be a stratotrack.Actuators or None")
        if self.wind is not None and not isinstance(self.wind, Wind):
            raise _err("wind", self.wind, "must be a stratotrack.Wind or None")
        turb = None if self.wind is None else self.wind.turbulence
        if isinstance(turb, Dryden) and turb.v_ref_m_s is None:
            # the Dryden time scale defaults to the path's nominal speed
            v_ref = _path_speed_m_s(self.trajectory)
            object.__setattr__(self, "wind", dataclasses.replace(
                self.wind, turbulence=dataclasses.replace(turb, v_ref_m_s=v_ref)))
        if not isinstance(self.munk, bool):
            raise _err("munk", self.munk, "must be True or False")
        if not isinstance(self.name, str):
            raise _err("name", self.name, "must be a string")
        object.__setattr__(self, "theta_hat0", _vec("theta_hat0", self.theta_hat0, 8))
        # Whole-scenario validation by the core (ranges, gains, reference at t = 0). The
        # validated core simulator is kept: Simulator(scn) and run_batch reuse it instead of
        # building (and validating) it again.
        object.__setattr__(self, "_core", _core.Simulator(self.to_config()))

    def _core_simulator(self) -> _core.Simulator:
        """The core simulator of this scenario, built once (again after unpickling)."""
        sim = self.__dict__.get("_core")
        if sim is None:
            sim = _core.Simulator(self.to_config())
            object.__setattr__(self, "_core", sim)
        return sim

    def __getstate__(self) -> Dict[str, Any]:
        # the core simulator does not pickle; it is rebuilt on first use
        return {k: v for k, v in self.__dict__.items() if k != "_core"}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self.__dict__.update(state)

    @property
    def controller_kind(self) -> str:
        """The controller's ``kind`` key (``"adaptive"``, ``"pid"``), for display and files;
        code asks the controller's class (``scn.controller.estimates_theta``, ...)."""
        return self.controller.kind

    def theta_true(self) -> Tuple[float, ...]:
        return self.plant.theta()

    def to_toml(self) -> str:
        """This scenario as a TOML scenario file (see :func:`stratotrack.load_scenario`)."""
        from .toml_files import scenario_to_toml

        return scenario_to_toml(self)

    def to_config(self) -> dict:
        """The plain dict the Rust core reads."""
        return {
            "plant": self.plant.to_config(),
            "model": (self.model or self.plant).to_config(),
            "trajectory": self.trajectory.to_config(),
            "attitude_mode": self.attitude_mode,
            "controller": self.controller.to_config(),
            "initial": self.initial.to_config(),
            "theta_hat0": self.theta_hat0,
            "munk": self.munk,
            "limits": self.limits.to_config(),
            "actuators": None if self.actuators is None else self.actuators.to_config(),
            "wind": None if self.wind is None else self.wind.to_config(),
        }


def _path_speed_m_s(traj: Trajectory) -> float:
    """The path's speed at t = 0 (m/s): the default Dryden reference airspeed."""
    if isinstance(traj, Helix):
        return math.hypot(traj.radius_m * traj.rate_rad_s, traj.climb_m_s)
    if isinstance(traj, Line):
        return math.sqrt(sum(v * v for v in traj.velocity_m_s))
    raise _err("wind.turbulence.v_ref_m_s", None,
               "must be given for a Fourier path (the default is the speed of a helix or line path)")


def paper_scenario(controller: str = "A", pid_mode: str = "acceleration") -> Scenario:
    """The paper's helix scenario (docs/model.md section 8).

    ``controller``: ``"A"`` (k_p = 3, k_d = 3, k_z = 10, delta = 100; Figs. 2-7), ``"B"``
    (k_p = 1, k_d = 1, k_z = 3, delta = 10; Figs. 8-9) or ``"pid"`` (Figs. 10-11) with
    ``pid_mode`` one of ``"actuator"``, ``"force"``, ``"acceleration"`` (default), or ``"ce"``
    (the certainty-equivalence baseline of docs/model.md section 13 with the tuned :class:`CEGains`).
    """
    key = str(controller).upper()
    if key == "A":
        ctrl: Controller = AdaptiveGains(3.0, 3.0, 10.0, 100.0)
        name = "adaptive-A"
    elif key == "B":
        ctrl = AdaptiveGains(1.0, 1.0, 3.0, 10.0)
        name = "adaptive-B"
    elif key == "PID":
        ctrl = PidGains(mode=pid_mode)
        name = f"pid-{pid_mode}"
    elif key == "CE":
        ctrl = CEGains()
        name = "ce"
    else:
        raise _err("controller", controller, 'must be "A", "B", "pid" or "ce"')
    return Scenario(controller=ctrl, name=name)
