"""The sensors of a sampled controller (docs/model.md section 16): :class:`Sensors`.

Each measured quantity (attitude, position, body rates, ground-relative body velocity,
airspeed, and the air data: air-relative body velocity, angle of attack, sideslip) has its
own noise standard deviation, bias and delay in whole samples. At sample ``j`` channel ``c``
reads the truth ``delay`` samples earlier (the first sample's before the start) plus the bias
plus ``sigma`` times a standard normal drawn from the counter ``(seed, j, c)`` alone, so a run
is reproducible for every thread count and split. Every channel is measured on its own (the
measured airspeed is not the norm of the measured air-relative velocity). The built-in sampled
controllers run on these measurements, and ``Run.measure()`` returns them (the last sample's);
the desired state is never noisy. Sensors need ``Scenario.sample_period_s``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Tuple

from .checks import finite_vector, invalid

__all__ = ["Sensors", "SENSOR_QUANTITIES"]

#: The measured quantities: (name, axes, unit).
#: In the core's channel order (the first 13 channels as before the air data were added, so
#: that their noise draws ``n(seed, j, c)`` are unchanged).
SENSOR_QUANTITIES: Tuple[Tuple[str, int, str], ...] = (
    ("attitude", 3, "rad"), ("position", 3, "m"), ("rates", 3, "rad/s"), ("velocity", 3, "m/s"), ("airspeed", 1, "m/s"),
    ("air_velocity", 3, "m/s"), ("alpha", 1, "rad"), ("beta", 1, "rad"))

_MAX_DELAY = 100_000


def _axes(prefix: str, v: Any, n: int) -> Tuple[float, ...]:
    if n == 3 and isinstance(v, (int, float)) and not isinstance(v, bool):
        v = (v, v, v)
    return finite_vector(prefix, v if n == 3 else (v,), n)


def _delay(name: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= _MAX_DELAY:
        raise invalid(name, v, f"must be a whole number of samples in [0, {_MAX_DELAY}]")
    return int(v)


@dataclass(frozen=True)
class Sensors:
    """Noise standard deviation (``*_sigma``, >= 0), bias (``*_bias``) and delay in whole
    samples (``*_delay``) of each measured quantity, and the noise seed. A three-axis
    quantity takes one number (every axis) or three; units are SI (rad, m, rad/s, m/s).
    ``air_velocity_*``: the air-relative body velocity ``[u_r, v_r, w_r]``; ``alpha_*``,
    ``beta_*``: the angle of attack and the sideslip."""

    attitude_sigma_rad: Any = 0.0
    attitude_bias_rad: Any = 0.0
    attitude_delay: int = 0
    position_sigma_m: Any = 0.0
    position_bias_m: Any = 0.0
    position_delay: int = 0
    rates_sigma_rad_s: Any = 0.0
    rates_bias_rad_s: Any = 0.0
    rates_delay: int = 0
    velocity_sigma_m_s: Any = 0.0
    velocity_bias_m_s: Any = 0.0
    velocity_delay: int = 0
    airspeed_sigma_m_s: float = 0.0
    airspeed_bias_m_s: float = 0.0
    airspeed_delay: int = 0
    air_velocity_sigma_m_s: Any = 0.0
    air_velocity_bias_m_s: Any = 0.0
    air_velocity_delay: int = 0
    alpha_sigma_rad: float = 0.0
    alpha_bias_rad: float = 0.0
    alpha_delay: int = 0
    beta_sigma_rad: float = 0.0
    beta_bias_rad: float = 0.0
    beta_delay: int = 0
    seed: int = 0

    def __post_init__(self) -> None:
        for name, n, unit in SENSOR_QUANTITIES:
            u = unit.replace("/", "_")
            for part in ("sigma", "bias"):
                field = f"{name}_{part}_{u}"
                v = _axes(f"sensors.{field}", getattr(self, field), n)
                if part == "sigma" and any(x < 0.0 for x in v):
                    raise invalid(f"sensors.{field}", v, "must be >= 0")
                object.__setattr__(self, field, v if n == 3 else v[0])
            _delay(f"sensors.{name}_delay", getattr(self, f"{name}_delay"))
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not 0 <= self.seed < 2**64:
            raise invalid("sensors.seed", self.seed, "must be an integer in [0, 2**64)")

    def _per_channel(self, part: str) -> List[float]:
        out: List[float] = []
        for name, n, unit in SENSOR_QUANTITIES:
            v = getattr(self, f"{name}_{part}_{unit.replace('/', '_')}")
            out.extend(v if n == 3 else (v,))
        return out

    def to_config(self) -> Dict[str, Any]:
        """The plain dict the Rust core reads: 18 channels
        ``[phi, theta, psi, x_n, y_e, z_d, p, q, r, u, v, w, airspeed, u_r, v_r, w_r, alpha, beta]``."""
        delays = [float(getattr(self, f"{name}_delay")) for name, n, _ in SENSOR_QUANTITIES for _ in range(n)]
        return {"sigma": self._per_channel("sigma"), "bias": self._per_channel("bias"), "delay": delays, "seed": self.seed}
