"""Scenario configuration: frozen, documented dataclasses.

Units are SI and in the field names (``mass_kg``, ``rho_kg_m3``, ``dt_s``); angles in rad.
Frames (docs/model.md section 1): Earth frame NED (x north, y east, z down), body frame at the centre of
volume (x forward, y right, z down). Vectors of the plant state use the order of docs/model.md section 1
``x = [phi, theta, psi, x_n, y_e, z_d]``, ``y = [p, q, r, u, v, w]``.

Make variants with :func:`dataclasses.replace`::

    import dataclasses, stratotrack as st
    scn = st.paper_scenario("ii")
    heavy = dataclasses.replace(scn, plant=dataclasses.replace(scn.plant, mass_kg=6.0e4))

Every dataclass checks its own fields when it is built (types, shapes, finiteness, ranges and
the conditions among its own fields: ``AirshipParams(mass_kg=-5.6e4)`` raises at once); a
:class:`Scenario` is also validated as a whole by the Rust core (what needs several parts: the
initial state within the limits, the mass matrix, the reference at t = 0), so a bad
configuration raises :class:`~stratotrack.errors.ConfigurationError` immediately. Errors name
the dotted path of the field in a scenario (``plant.mass_kg``, ``controller.k_p``), the path
sweeps and scenario files use; an :class:`AirshipParams` built on its own is named ``plant``,
and ``model`` where a sweep or a file builds it as the scenario's model.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Dict, Optional, Tuple

from .._core import Simulator as CoreSimulator
from ..errors import ConfigurationError
from . import toml_writer
from .checks import coerce_fields, finite_real, finite_vector, flag, invalid, positive, renamed
from .codec import to_data
from .controllers import CONTROLLER_TYPES, AdaptiveGains, ControllerGains
from .realism import Actuators, Dryden, Wind
from .sensors import Sensors
from .trajectories import TRAJECTORY_TYPES, Helix, Trajectory

__all__ = ["AirshipParams", "InitialState", "Limits", "Scenario", "ATTITUDE_MODES", "PAPER_THETA_HAT0", "THETA_LABELS"]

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
        coerce_fields(self, "plant", self._SCALARS, self._VECTORS)
        # the checks of the core's AirshipParams::validate that need no other part (its last
        # one, a positive definite mass matrix, is left to the core)
        positive(self, "plant", ("mass_kg", "volume_m3", "rho_kg_m3"))
        if abs(self.y_p_m) < 1e-6:
            raise invalid("plant.y_p_m", self.y_p_m,
                          "must be non-zero: the input matrix B is singular for y_p = 0 (det B is proportional to y_p)")
        positive(self, "plant", ("i_x_kg_m2", "i_y_kg_m2", "i_z_kg_m2"))
        if abs(math.cos(self.xi_rad)) < 1e-6:
            raise invalid("plant.xi_rad", self.xi_rad, "cos(xi) must be non-zero: B is singular for cos(xi) = 0")
        for i, k in enumerate(self.k):
            if not 0.0 <= k <= 1.0:
                raise invalid(f"plant.k[{i}]", k, "added-mass factor must lie in [0, 1]")
        th = self.theta()
        if th[0] * th[2] <= th[3] * th[3]:
            raise invalid("plant.i_xz_kg_m2", self.i_xz_kg_m2, "|I_xz| too large: I_x (I_z + rho Vol k3) must exceed "
                          "I_xz^2 for a positive definite mass matrix")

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
class InitialState:
    """Initial plant state: attitude (rad), position (m, NED), body rates (rad/s), body
    velocity (m/s). Defaults: the paper's (docs/model.md section 8)."""

    gamma_rad: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    zeta_m: Tuple[float, float, float] = (-300.0, 0.0, -19800.0)
    omega_rad_s: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    upsilon_m_s: Tuple[float, float, float] = (5.0, 0.0, 0.0)

    def __post_init__(self):
        coerce_fields(self, "initial", (), (("gamma_rad", 3), ("zeta_m", 3), ("omega_rad_s", 3), ("upsilon_m_s", 3)))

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
        names = [f.name for f in dataclasses.fields(self)]
        coerce_fields(self, "limits", names)
        positive(self, "limits", names)
        if self.max_pitch_rad >= math.pi / 2:
            raise invalid("limits.max_pitch_rad", self.max_pitch_rad, "must be < pi/2 (Euler singularity)")

    def to_config(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


#: Any controller configuration (the registry is ``controllers.CONTROLLER_TYPES``).
Controller = ControllerGains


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
    #: Sampled-data control (docs/model.md section 15, sampled-data control): the controller reads the state at
    #: ``t_k = k sample_period_s`` and its command is held until ``t_{k+1}`` (zero-order hold);
    #: with RK4 a whole number of steps ``dt_s``. ``None``: continuous control.
    sample_period_s: Optional[float] = None
    #: Sensors of the sampled controller (noise, bias, delay; docs/model.md section 16);
    #: ``None``: exact measurements. Needs ``sample_period_s``.
    sensors: Optional[Sensors] = None

    def __post_init__(self):
        for fname, types in (
            ("plant", AirshipParams),
            ("trajectory", TRAJECTORY_TYPES),
            ("controller", CONTROLLER_TYPES),
            ("initial", InitialState),
            ("limits", Limits),
        ):
            if not isinstance(getattr(self, fname), types):
                raise invalid(fname, getattr(self, fname), f"must be a {types}")
        if self.model is not None and not isinstance(self.model, AirshipParams):
            raise invalid("model", self.model, "must be an AirshipParams or None")
        if self.attitude_mode not in ATTITUDE_MODES:
            raise invalid("attitude_mode", self.attitude_mode, f"must be one of {ATTITUDE_MODES}")
        if self.actuators is not None and not isinstance(self.actuators, Actuators):
            raise invalid("actuators", self.actuators, "must be a stratotrack.Actuators or None")
        if self.wind is not None and not isinstance(self.wind, Wind):
            raise invalid("wind", self.wind, "must be a stratotrack.Wind or None")
        turb = None if self.wind is None else self.wind.turbulence
        if isinstance(turb, Dryden) and turb.v_ref_m_s is None:
            # the Dryden time scale defaults to the path's nominal speed
            v_ref = self.trajectory.initial_speed_m_s()
            if v_ref is None:
                raise invalid("wind.turbulence.v_ref_m_s", None,
                              "must be given for a Fourier path (the default is the speed of a helix or line path)")
            object.__setattr__(self, "wind", dataclasses.replace(
                self.wind, turbulence=dataclasses.replace(turb, v_ref_m_s=v_ref)))
        if self.sample_period_s is not None:
            ts = finite_real("sample_period_s", self.sample_period_s)
            if not ts > 0.0:
                raise invalid("sample_period_s", ts, "must be > 0 (or None: continuous control)")
            object.__setattr__(self, "sample_period_s", ts)
        if self.sensors is not None:
            if not isinstance(self.sensors, Sensors):
                raise invalid("sensors", self.sensors, "must be a stratotrack.Sensors or None")
            if self.sample_period_s is None:
                raise invalid("sensors", self.sensors,
                              "sensors need a sample period (sample_period_s): noise in a continuous ODE is not defined")
        object.__setattr__(self, "munk", flag("munk", self.munk))
        if not isinstance(self.name, str):
            raise invalid("name", self.name, "must be a string")
        object.__setattr__(self, "theta_hat0", finite_vector("theta_hat0", self.theta_hat0, 8))
        # Whole-scenario validation by the core (ranges, gains, reference at t = 0). The
        # validated core simulator is kept: Simulator(scn) and run_batch reuse it instead of
        # building (and validating) it again.
        try:
            core = CoreSimulator(self.to_config())
        except ConfigurationError as e:
            raise _scenario_path(e)  # noqa: B904 (the same error, its param the scenario's path)
        object.__setattr__(self, "_core", core)

    def _core_simulator(self) -> CoreSimulator:
        """The core simulator of this scenario, built once (again after unpickling)."""
        sim = self.__dict__.get("_core")
        if sim is None:
            sim = CoreSimulator(self.to_config())
            object.__setattr__(self, "_core", sim)
        return sim

    def __getstate__(self) -> Dict[str, Any]:
        # the core simulator does not pickle; it is rebuilt on first use
        return {k: v for k, v in self.__dict__.items() if k != "_core"}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self.__dict__.update(state)

    @property
    def controller_kind(self) -> str:
        """The controller's ``kind`` (``"ii"``, ``"ce"``, ``"pid"``, ``"open_loop"``), for display and files;
        code asks the controller's class (``scn.controller.estimates_theta``, ...)."""
        return self.controller.kind

    def theta_true(self) -> Tuple[float, ...]:
        return self.plant.theta()

    def to_toml(self) -> str:
        """This scenario as a TOML scenario file (see :func:`stratotrack.load_scenario`)."""
        return toml_writer.dumps(to_data(self, Scenario))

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
            "sample_period_s": self.sample_period_s,
            "sensors": None if self.sensors is None else self.sensors.to_config(),
        }


#: The core's names of a part (its Rust type) -> the part's field in a Scenario.
_CORE_PREFIXES = {"gains": "controller", "pid": "controller", "open_loop": "controller", "lqr": "controller", "helix": "trajectory",
                  "line": "trajectory", "fourier": "trajectory"}


def _scenario_path(e: ConfigurationError) -> ConfigurationError:
    """A core error about a part named by its type (``gains.k_p``) named by its path in the
    scenario (``controller.k_p``), the path sweeps and files use; other errors unchanged."""
    param = str(getattr(e, "param", None) or "")
    head = param.split(".")[0].split("[")[0]
    if head not in _CORE_PREFIXES:
        return e
    key = _CORE_PREFIXES[head]
    return renamed(e, key, [param[len(head):].lstrip(".").split("[")[0].split(".")[0]])
