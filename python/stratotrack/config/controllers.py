"""Controller configurations: one frozen dataclass per controller kind, and their registry.

The *type* of ``Scenario.controller`` is the controller kind: code that must know what a
controller does asks its class (``controller.estimates_theta``, ``controller.describe()``,
``controller.label()``), never compares a kind string.

Adding a controller kind is a local change:

1. a frozen dataclass here that subclasses :class:`ControllerGains`: its fields (checked in
   ``__post_init__`` with the :mod:`~stratotrack.config.checks` helpers), the class attributes
   ``kind`` (its one name: in code, scenario files, the CLI and summaries; also the key the
   Rust core's configuration parser reads, ``rust/python/config.rs``) and
   ``estimates_theta``, and the methods ``to_config()``, ``describe()`` and ``label()``;
2. its entry in :data:`CONTROLLER_TYPES` (and the export in ``stratotrack/__init__.py``).

``Scenario``, the plots, the paper summary and the CLI need no change.

The kinds: ``"ii"`` (immersion and invariance, the paper's adaptive controller), ``"ce"``
(certainty equivalence), ``"pid"``, ``"open_loop"``, ``"external"`` (a held command from
outside, :class:`External`) and ``"lqr"`` (the LQR baseline, :class:`LQR`). The I&I controller's former kind
``"adaptive"`` is read for one more release (with a DeprecationWarning).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar, Dict, Tuple, Type

from .checks import coerce_fields, finite_vector, invalid, non_negative, positive, warn_renamed

__all__ = [
    "ControllerGains",
    "AdaptiveGains",
    "PidGains",
    "CEGains",
    "OpenLoop",
    "External",
    "EXTERNAL_OUTPUTS",
    "LQR",
    "PID_MODES",
    "CE_DAMPINGS",
    "CONTROLLER_TYPES",
    "CONTROLLERS",
    "controller_type",
]

PID_MODES: Tuple[str, ...] = ("actuator", "force", "acceleration")
CE_DAMPINGS: Tuple[str, ...] = ("inertial", "diagonal")


class ControllerGains:
    """Base class of the controller configurations (not instantiated itself)."""

    #: The controller's one name (the ``kind`` of its ``[controller]`` table in a scenario file).
    kind: ClassVar[str]
    #: Former names of ``kind``, read for one more release with a DeprecationWarning.
    deprecated_kinds: ClassVar[Tuple[str, ...]] = ()
    #: Whether the controller adapts a parameter estimate (``theta_est`` moves); a controller
    #: that does not holds the nominal ``theta_hat0``.
    estimates_theta: ClassVar[bool]

    def to_config(self) -> Dict[str, Any]:
        """The plain dict the Rust core reads (with ``"kind"``)."""
        raise NotImplementedError

    def describe(self) -> Dict[str, Any]:
        """JSON-ready description: ``kind``, ``adaptive`` (= ``estimates_theta``), ``label``
        and the gains."""
        raise NotImplementedError

    def label(self, math: bool = False) -> str:
        """One-line description of the controller and its gains (``math``: matplotlib
        mathtext symbols, for figure titles)."""
        raise NotImplementedError


@dataclass(frozen=True)
class AdaptiveGains(ControllerGains):
    """Gains of the immersion-and-invariance adaptive controller (docs/model.md section 6):
    ``k_p, k_d, k_z > 0``, ``delta >= 1/k_d`` and ``k_z^2 - k_z k_d + k_p != 0``.
    Defaults: the paper's set A."""

    kind: ClassVar[str] = "ii"
    deprecated_kinds: ClassVar[Tuple[str, ...]] = ("adaptive",)
    estimates_theta: ClassVar[bool] = True

    k_p: float = 3.0
    k_d: float = 3.0
    k_z: float = 10.0
    delta: float = 100.0

    def __post_init__(self) -> None:
        coerce_fields(self, "controller", ("k_p", "k_d", "k_z", "delta"))
        positive(self, "controller", ("k_p", "k_d", "k_z", "delta"))
        if self.delta < 1.0 / self.k_d:
            raise invalid("controller.delta", self.delta,
                          f"must satisfy delta >= 1/k_d = {1.0 / self.k_d!r} (Lyapunov condition of Theorem 1)")
        d = self.k_z * (self.k_z - self.k_d) + self.k_p
        if abs(d) <= 1e-9 * max(self.k_z * self.k_z, self.k_z * self.k_d, self.k_p):
            raise invalid("controller.k_z", self.k_z,
                          f"k_z^2 - k_z k_d + k_p = {d:e} must be non-zero (initial conditions (16) divide by it)")

    def to_config(self) -> Dict[str, Any]:
        # "adaptive": the core's key of this kind (rust/python/config.rs) until the binding reads "ii"
        return {"kind": "adaptive", "k_p": self.k_p, "k_d": self.k_d, "k_z": self.k_z, "delta": self.delta}

    def describe(self) -> Dict[str, Any]:
        return {"kind": self.kind, "adaptive": self.estimates_theta, "label": self.label(),
                "k_p": self.k_p, "k_d": self.k_d, "k_z": self.k_z, "delta": self.delta}

    def label(self, math: bool = False) -> str:
        if math:
            return rf"$k_p$ = {self.k_p:g}, $k_d$ = {self.k_d:g}, $k_z$ = {self.k_z:g}, $\delta$ = {self.delta:g}"
        return f"ii (I&I adaptive), k_p = {self.k_p:g}, k_d = {self.k_d:g}, k_z = {self.k_z:g}, delta = {self.delta:g}"


@dataclass(frozen=True)
class PidGains(ControllerGains):
    """PID baseline (docs/model.md section 7), diagonal gains (attitude block first), the
    paper's values.

    ``mode`` says how u_pid drives the airship: ``"actuator"`` (u = u_pid, the paper read
    literally), ``"force"`` (body wrench ``R^T u_pid``) or ``"acceleration"`` (computed torque
    with the nominal parameters thetahat(0); the default, and the mode that converges)."""

    kind: ClassVar[str] = "pid"
    estimates_theta: ClassVar[bool] = False

    k_p: Tuple[float, ...] = (15.0, 15.0, 15.0, 2.4, 2.4, 2.4)
    k_i: Tuple[float, ...] = (7.2, 7.2, 7.2, 5.6, 5.6, 5.6)
    k_d: Tuple[float, ...] = (212.0, 212.0, 212.0, 16.0, 16.0, 16.0)
    mode: str = "acceleration"

    def __post_init__(self) -> None:
        coerce_fields(self, "controller", (), (("k_p", 6), ("k_i", 6), ("k_d", 6)))
        for name in ("k_p", "k_i", "k_d"):
            non_negative(f"controller.{name}", getattr(self, name), "PID gains must be >= 0")
        if not isinstance(self.mode, str) or self.mode not in PID_MODES:
            raise invalid("controller.mode", self.mode, f"must be one of {PID_MODES}")

    def to_config(self) -> Dict[str, Any]:
        return {"kind": self.kind, "k_p": self.k_p, "k_i": self.k_i, "k_d": self.k_d, "mode": self.mode}

    def describe(self) -> Dict[str, Any]:
        return {"kind": self.kind, "adaptive": self.estimates_theta, "label": self.label(), "mode": self.mode,
                "K_p": list(self.k_p), "K_i": list(self.k_i), "K_d": list(self.k_d)}

    def label(self, math: bool = False) -> str:
        return f"PID, output mode '{self.mode}'" if math else f"PID, output mode `{self.mode}`"


@dataclass(frozen=True)
class CEGains(ControllerGains):
    """Certainty-equivalence (Slotine-Li) adaptive baseline (docs/model.md section 13).

    Sliding variable ``s = z2 + lambda_per_s z1``; control ``tau = -W thetahat - K s`` and
    adaptive law ``thetahat_dot = Gamma W^T s`` with ``Gamma = gamma_per_j diag(thetahat(0))^2``;
    ``lambda_per_s > 0`` and ``k_s_per_s > 0`` in 1/s, ``gamma_per_j >= 0`` in 1/J (0: no
    adaptation). ``damping``: ``"inertial"`` (``K = k_s_per_s P^T M(thetahat(0)) P``, s decays at
    about k_s on every axis) or ``"diagonal"`` (``K = k_s_per_s diag(M(thetahat(0)))``).
    Defaults: the gains chosen by the tuning protocol of ``docs/comparison.md``."""

    kind: ClassVar[str] = "ce"
    estimates_theta: ClassVar[bool] = True

    lambda_per_s: float = 1.5
    k_s_per_s: float = 2.0
    gamma_per_j: float = 1e-12
    damping: str = "inertial"

    def __post_init__(self) -> None:
        coerce_fields(self, "controller", ("lambda_per_s", "k_s_per_s", "gamma_per_j"))
        positive(self, "controller", ("lambda_per_s", "k_s_per_s"))
        if not self.gamma_per_j >= 0.0:
            raise invalid("controller.gamma_per_j", self.gamma_per_j, "must be >= 0 (Gamma must be positive semi-definite)")
        if not isinstance(self.damping, str) or self.damping not in CE_DAMPINGS:
            raise invalid("controller.damping", self.damping, f"must be one of {CE_DAMPINGS}")

    def to_config(self) -> Dict[str, Any]:
        return {"kind": self.kind, "lambda_per_s": self.lambda_per_s, "k_s_per_s": self.k_s_per_s,
                "gamma_per_j": self.gamma_per_j, "damping": self.damping}

    def describe(self) -> Dict[str, Any]:
        return {"kind": self.kind, "adaptive": self.estimates_theta, "label": self.label(),
                "lambda_per_s": self.lambda_per_s, "k_s_per_s": self.k_s_per_s,
                "gamma_per_j": self.gamma_per_j, "damping": self.damping}

    def label(self, math: bool = False) -> str:
        if math:
            return (rf"certainty equivalence, $\lambda$ = {self.lambda_per_s:g}/s, $k_s$ = {self.k_s_per_s:g}/s, "
                    rf"$\gamma$ = {self.gamma_per_j:g}/J, {self.damping} K")
        return (f"certainty equivalence (Slotine-Li), lambda = {self.lambda_per_s:g}/s, "
                f"k_s = {self.k_s_per_s:g}/s, gamma = {self.gamma_per_j:g}/J, {self.damping} K")


@dataclass(frozen=True)
class OpenLoop(ControllerGains):
    """The open loop (docs/model.md section 3.6): the input vector held at ``u_trim``
    (``[F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]``, N and rad;
    zero: the passive airship)."""

    kind: ClassVar[str] = "open_loop"
    estimates_theta: ClassVar[bool] = False

    u_trim: Tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        coerce_fields(self, "controller", (), (("u_trim", 6),))

    def to_config(self) -> Dict[str, Any]:
        return {"kind": self.kind, "u_trim": self.u_trim}

    def describe(self) -> Dict[str, Any]:
        return {"kind": self.kind, "adaptive": self.estimates_theta, "label": self.label(),
                "u_trim": list(self.u_trim)}

    def label(self, math: bool = False) -> str:
        return f"open loop, u = {list(self.u_trim)}"


EXTERNAL_OUTPUTS: Tuple[str, ...] = ("tau", "u", "actuators")


@dataclass(frozen=True)
class External(ControllerGains):
    """A command from outside the loop, held between updates (zero-order hold): a Python
    controller, a policy, or ``Run.advance(t_s, command)`` (docs/stepping.md).

    ``output`` says what the six numbers are: ``"tau"``, a body wrench ``N3 + B u`` (N m and
    N, realised through the model's ``B`` and ``N3`` as the built-in laws' wrench commands
    are); ``"u"``, the input vector (docs/model.md section 3.6); ``"actuators"``, the
    set-points ``[F_1, F_2, mu_1, mu_2, delta_R, delta_E]`` (N and rad, converted by ``u(a)``).
    ``initial`` is the command held before the first update.
    """

    kind: ClassVar[str] = "external"
    estimates_theta: ClassVar[bool] = False

    output: str = "u"
    initial: Tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.output not in EXTERNAL_OUTPUTS:
            raise invalid("controller.output", self.output, f"must be one of {EXTERNAL_OUTPUTS}")
        coerce_fields(self, "controller", (), (("initial", 6),))

    def to_config(self) -> Dict[str, Any]:
        return {"kind": self.kind, "output": self.output, "initial": self.initial}

    def describe(self) -> Dict[str, Any]:
        return {"kind": self.kind, "adaptive": self.estimates_theta, "label": self.label(),
                "output": self.output, "initial": list(self.initial)}

    def label(self, math: bool = False) -> str:
        return f"external ({self.output})"


def _matrix(param: str, v: Any, rows: int, cols: int) -> Tuple[Tuple[float, ...], ...]:
    """``v`` as ``rows`` tuples of ``cols`` finite floats (a nested sequence or a 2-d array);
    a bad entry is named ``param[i][j]``."""
    if isinstance(v, (str, bytes)):
        raise invalid(param, v, f"must be a {rows} x {cols} matrix of numbers")
    try:
        items = list(v)
    except TypeError:
        raise invalid(param, v, f"must be a {rows} x {cols} matrix of numbers") from None
    if len(items) != rows:
        raise invalid(param, v, f"must have exactly {rows} rows ({rows} x {cols}), got {len(items)}")
    return tuple(finite_vector(f"{param}[{i}]", row, cols) for i, row in enumerate(items))


@dataclass(frozen=True)
class LQR(ControllerGains):
    """The LQR baseline (docs/model.md section 18): the linear state-feedback tracking law
    ``u = u_ff - K e - K_i int e_x dt`` on the input vector ``u`` (docs/model.md section 3.6:
    ``[F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]``, N and rad).

    ``e = [e_gamma; e_zeta; e_y]`` (12): the attitude error ``gamma - gamma_c - gamma_0``
    (rad), the position error in the reference's heading frame (along track, cross track,
    down; m) and the body-rate and body-velocity error ``y - y_c`` (rad/s, m/s, ``y_c`` the
    reference's velocity in the attitude ``gamma_c + gamma_0``); ``e_x = [e_gamma; e_zeta]`` is
    integrated. ``k`` is ``K`` (6 x 12), ``k_i`` is ``K_i`` (6 x 6, zero: no integral action),
    ``u_ff`` the feed-forward input (the trim input of the design point) and ``gamma_0`` the
    trim attitude ``[phi_0, theta_0, psi_0]`` relative to the reference's (rad, ``|theta_0| <
    pi/2``). The gains come from
    :func:`stratotrack.lqr_design`; the defaults (all zero) are the passive airship."""

    kind: ClassVar[str] = "lqr"
    estimates_theta: ClassVar[bool] = False

    k: Tuple[Tuple[float, ...], ...] = ((0.0,) * 12,) * 6
    k_i: Tuple[Tuple[float, ...], ...] = ((0.0,) * 6,) * 6
    u_ff: Tuple[float, ...] = (0.0,) * 6
    gamma_0: Tuple[float, ...] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "k", _matrix("controller.k", self.k, 6, 12))
        object.__setattr__(self, "k_i", _matrix("controller.k_i", self.k_i, 6, 6))
        coerce_fields(self, "controller", (), (("u_ff", 6), ("gamma_0", 3)))
        if not abs(self.gamma_0[1]) < math.pi / 2:
            raise invalid("controller.gamma_0[1]", self.gamma_0[1], "the trim pitch must be within (-pi/2, pi/2)")

    def to_config(self) -> Dict[str, Any]:
        return {"kind": self.kind, "k": self.k, "k_i": self.k_i, "u_ff": self.u_ff, "gamma_0": self.gamma_0}

    def describe(self) -> Dict[str, Any]:
        return {"kind": self.kind, "adaptive": self.estimates_theta, "label": self.label(),
                "K": [list(r) for r in self.k], "K_i": [list(r) for r in self.k_i], "u_ff": list(self.u_ff),
                "gamma_0": list(self.gamma_0)}

    def label(self, math: bool = False) -> str:
        integral = any(v != 0.0 for r in self.k_i for v in r)
        return "LQR" + (" with integral action" if integral else "")


#: The registry: every controller kind a Scenario accepts.
CONTROLLER_TYPES: Tuple[Type[ControllerGains], ...] = (AdaptiveGains, PidGains, CEGains, OpenLoop, External, LQR)
#: Controller class by its ``kind`` key.
CONTROLLERS: Dict[str, Type[ControllerGains]] = {c.kind: c for c in CONTROLLER_TYPES}


def controller_type(kind: str) -> Type[ControllerGains]:
    """The controller class of ``kind`` (a former name warns with a DeprecationWarning)."""
    if kind in CONTROLLERS:
        return CONTROLLERS[kind]
    for cls in CONTROLLER_TYPES:
        if kind in cls.deprecated_kinds:
            warn_renamed(f"controller kind {kind!r}", repr(cls.kind))
            return cls
    raise invalid("controller.kind", kind, f"must be one of {sorted(CONTROLLERS)}")
