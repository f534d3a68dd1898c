"""The Gymnasium environment of airship trajectory tracking: :class:`AirshipTrackingEnv`,
registered as ``"stratotrack/AirshipTracking-v0"``.

One ``step`` is one control period ``Ts = control_period_s``: the action is held (zero-order
hold) while the core integrates the closed loop from ``t_k`` to ``t_k + Ts`` with RK4 of
``dt_s`` (a stepped run, :meth:`stratotrack.Simulator.start`; the scenario's controller is
:class:`~stratotrack.External`).

**Scenario.** Default: :func:`~stratotrack.stratosphere_scenario` (a 3 km circle at 20 km,
physical actuators with limits, lags and rate limits, mean wind, shear and Dryden turbulence);
any scenario may be given, its controller is replaced.

**Action** (``Box(-1, 1, (6,))``), by ``action``:

* ``"actuators"`` (default): the actuator set-points ``[F_1, F_2, mu_1, mu_2, delta_R,
  delta_E]`` scaled to the limits: ``F_i = (a_i + 1) / 2 thrust_max_n`` (N), ``mu_i`` from
  ``a_i = -1 .. 1`` onto the vectoring range (``(-pi, pi)`` when unlimited), ``delta = a
  delta_max`` (rad). A scenario without those limits needs ``action_scale`` (six numbers: the
  set-points at ``a = 1``; thrusts then span ``[0, scale]``, the others ``[-scale, scale]``);
* ``"tau"``: the body wrench ``N3 + B u = a * tau_scale`` (N m, N; docs/model.md section 5),
  realised through the model's ``B`` and ``N3``. ``tau_scale`` defaults to the wrench the
  thrust limit can give: forces ``2 thrust_max_n``, moments ``2 thrust_max_n`` times the
  largest propeller arm ``max(|x_p|, |y_p|, |z_p|)``.

**Observation** (``Box(-inf, inf, (21,), float64)``, :data:`OBS_LABELS`): the tracking errors
``z1 = x - x_c`` (rad, m) and ``z2 = R y - xdot_c`` (rad/s, m/s) of docs/model.md section 5,
the body rates and the ground-relative body velocity ``y = [p, q, r, u, v, w]`` (rad/s, m/s),
and the attitude ``[phi, theta, psi]`` (rad; a law in the body frame needs it to rotate the
errors), from the measurement (with the scenario's sensors, if any).

**Reward** per step, with ``e_pos = |z1[3:6]|`` (m) and ``e_att = max |z1[0:3]|`` (rad) after
the step, and the action ``a``::

    r = -Ts (e_pos / position_scale_m + e_att / attitude_scale_rad + effort_weight |a|^2 / 6)

(defaults 100 m, 0.1 rad, 0.1), and ``-failure_penalty`` (default 100) more on the step that
ends in a simulation error.

**Episodes.** ``reset(seed=...)`` seeds the environment's generator, which draws the
turbulence seed of the episode (``wind.turbulence.seed``) and, with ``monte_carlo`` (a spread
``{AirshipParams field: relative sigma}`` as :func:`~stratotrack.monte_carlo` takes, or
``True`` for its default spread), a plant; the same seed gives the same episode bit for bit.
An episode *terminates* on a simulation error (divergence, singularity, a degenerate
reference): ``info["reason"]`` is its message, ``info["error"]`` its class name; it is
*truncated* at ``t_final_s``. ``info`` always has ``t_s``, ``position_error_m`` and
``attitude_error_rad``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..config.checks import invalid as _err
from ..config.presets import stratosphere_scenario
from ..config.scenario import Scenario
from ..errors import SimulationError
from ..run.simulator import Simulator
from .observation import observe

__all__ = ["AirshipTrackingEnv", "ENV_ID", "OBS_LABELS"]

ENV_ID = "stratotrack/AirshipTracking-v0"

#: The observation's entries.
OBS_LABELS: Tuple[str, ...] = tuple(
    [f"z1_{n}" for n in ("phi", "theta", "psi", "x_n", "y_e", "z_d")]
    + [f"z2_{n}" for n in ("phi", "theta", "psi", "x_n", "y_e", "z_d")]
    + ["p", "q", "r", "u", "v", "w", "phi", "theta", "psi"])


def _positive(name: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise _err(name, v, "must be a finite number > 0")
    return float(v)


class AirshipTrackingEnv(gym.Env):
    """Airship trajectory tracking as a Gymnasium environment (see the module documentation
    for the action, observation, reward and episodes)."""

    metadata = {"render_modes": []}

    def __init__(self, scenario: Optional[Scenario] = None, control_period_s: float = 0.1, dt_s: float = 0.02,
                 t_final_s: float = 300.0, action: str = "actuators", action_scale: Optional[Sequence[float]] = None,
                 tau_scale: Optional[Sequence[float]] = None, monte_carlo: Union[bool, Dict[str, float], None] = None,
                 position_scale_m: float = 100.0, attitude_scale_rad: float = 0.1, effort_weight: float = 0.1,
                 failure_penalty: float = 100.0):
        from ..config.controllers import External

        base = stratosphere_scenario("pid") if scenario is None else scenario
        if not isinstance(base, Scenario):
            raise _err("scenario", scenario, "must be a stratotrack.Scenario or None (the stratosphere scenario)")
        if action not in ("actuators", "tau"):
            raise _err("action", action, 'must be "actuators" or "tau"')
        self.control_period_s = _positive("control_period_s", control_period_s)
        self.dt_s = _positive("dt_s", dt_s)
        self.t_final_s = _positive("t_final_s", t_final_s)
        self.n_steps = int(round(self.t_final_s / self.control_period_s))
        if abs(self.n_steps * self.control_period_s - self.t_final_s) > 1e-9 * self.t_final_s:
            raise _err("t_final_s", t_final_s, f"must be a whole number of control periods {control_period_s!r} s")
        self.action_kind = action
        self.position_scale_m = _positive("position_scale_m", position_scale_m)
        self.attitude_scale_rad = _positive("attitude_scale_rad", attitude_scale_rad)
        self.effort_weight = float(effort_weight)
        self.failure_penalty = float(failure_penalty)
        output = "actuators" if action == "actuators" else "tau"
        self.base = dataclasses.replace(base, controller=External(output=output),
                                        sample_period_s=self.control_period_s)
        self._offset, self._gain = self._scaling(self.base, action, action_scale, tau_scale)
        self.monte_carlo = monte_carlo
        self.action_space = spaces.Box(-1.0, 1.0, (6,), dtype=np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (len(OBS_LABELS),), dtype=np.float64)
        self.scenario = self.base
        self._run: Any = None
        self._k = 0
        self._last: Tuple[np.ndarray, float, float] = (np.zeros(len(OBS_LABELS)), 0.0, 0.0)

    # ------------------------------------------------------------------ scaling
    @staticmethod
    def _scaling(scn: Scenario, action: str, action_scale, tau_scale) -> Tuple[np.ndarray, np.ndarray]:
        """``command = offset + gain * a``."""
        if action == "tau":
            if tau_scale is None:
                thrust = getattr(scn.actuators, "thrust_max_n", None)
                if thrust is None:
                    raise _err("tau_scale", None, "must be given for a scenario without a thrust limit")
                arm = max(abs(scn.plant.x_p_m), abs(scn.plant.y_p_m), abs(scn.plant.z_p_m))
                tau_scale = [2.0 * thrust * arm] * 3 + [2.0 * thrust] * 3
            g = np.asarray(tau_scale, dtype=float)
            if g.shape != (6,) or not np.all(np.isfinite(g)) or np.any(g <= 0):
                raise _err("tau_scale", tau_scale, "must be 6 finite numbers > 0 (N m, N)")
            return np.zeros(6), g
        act = scn.actuators
        r_max: float
        e_max: float
        if action_scale is None:
            if act is None or act.thrust_max_n is None or act.rudder_max_rad is None or act.elevator_max_rad is None:
                raise _err("action_scale", None, "must be given for a scenario without thrust and surface limits")
            f_max, r_max, e_max = act.thrust_max_n, act.rudder_max_rad, act.elevator_max_rad
            lo, hi = act.vectoring_range_rad if act.vectoring_range_rad is not None else (-math.pi, math.pi)
        else:
            s = np.asarray(action_scale, dtype=float)
            if s.shape != (6,) or not np.all(np.isfinite(s)) or np.any(s <= 0):
                raise _err("action_scale", action_scale, "must be 6 finite numbers > 0 (N, rad)")
            f_max, r_max, e_max = float(s[0]), float(s[4]), float(s[5])
            lo, hi = -float(s[2]), float(s[2])
        offset = np.array([0.5 * f_max, 0.5 * f_max, 0.5 * (lo + hi), 0.5 * (lo + hi), 0.0, 0.0])
        gain = np.array([0.5 * f_max, 0.5 * f_max, 0.5 * (hi - lo), 0.5 * (hi - lo), r_max, e_max])
        return offset, gain

    def command(self, action: Any) -> np.ndarray:
        """The command the core receives for ``action`` (clipped to [-1, 1])."""
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(6), -1.0, 1.0)
        return self._offset + self._gain * a

    # ------------------------------------------------------------------ episodes
    def _episode_scenario(self) -> Scenario:
        scn = self.base
        if self.monte_carlo:
            from ..run.batch import monte_carlo

            spread = None if self.monte_carlo is True else dict(self.monte_carlo)
            scn = monte_carlo(scn, 1, seed=int(self.np_random.integers(2**63)), spread=spread)[0]
        wind = scn.wind
        turb: Any = None if wind is None else wind.turbulence
        if wind is not None and turb is not None and hasattr(turb, "seed"):
            seed = int(self.np_random.integers(2**63))
            scn = dataclasses.replace(scn, wind=dataclasses.replace(wind, turbulence=dataclasses.replace(turb, seed=seed)))
        return scn

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        self.scenario = self._episode_scenario()
        self._run = Simulator(self.scenario).start(t0_s=0.0, dt_s=self.dt_s,
                                                   record_every=max(1, int(round(self.control_period_s / self.dt_s))))
        self._k = 0
        self._last = obs, pos, att = observe(self._run.measure())
        return obs, {"t_s": self._run.t, "position_error_m": pos, "attitude_error_rad": att}

    def step(self, action):
        if self._run is None:
            raise RuntimeError("call reset() before step()")
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(6), -1.0, 1.0)
        cmd = self._offset + self._gain * a
        t_next = (self._k + 1) * self.control_period_s
        try:
            self._run.advance(t_next, cmd)
        except SimulationError as e:
            obs, pos, att = self._last
            info = {"t_s": float(getattr(e, "t_s", None) or self._run.t), "position_error_m": pos,
                    "attitude_error_rad": att, "reason": str(e), "error": type(e).__name__}
            return obs, -self.failure_penalty, True, False, info
        self._k += 1
        self._last = obs, pos, att = observe(self._run.measure())
        effort = float(a @ a) / 6.0
        reward = -self.control_period_s * (pos / self.position_scale_m + att / self.attitude_scale_rad
                                           + self.effort_weight * effort)
        info = {"t_s": self._run.t, "position_error_m": pos, "attitude_error_rad": att}
        return obs, float(reward), False, self._k >= self.n_steps, info

    def result(self):
        """The episode so far as a :class:`~stratotrack.SimulationResult` (one sample per
        control period)."""
        if self._run is None:
            raise RuntimeError("call reset() first")
        return self._run.result()
