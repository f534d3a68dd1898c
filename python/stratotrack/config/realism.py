"""Real-world operation: actuators with limits and lag, and wind (docs/model.md sections 10, 11, 11.1).

Frozen, validated dataclasses; units in the names, angles in rad, vectors NED (north, east,
down). Every option defaults to "off": ``Actuators()`` is the ideal actuator of the paper,
``Wind()`` is still air.

* :class:`Actuators`: limits on thrust ``F_i``, vectoring angles ``mu_i``, rudder and elevator
  deflections; per-channel first-order lags with optional rate limits; what the adaptive law
  does while saturated.
* :class:`Wind`: ``w(t, zeta) = mean + shear (h - h_ref) + turbulence(t)``, ``h = -zeta_D``,
  with turbulence ``None``, explicit :class:`WindSinusoids` (a replayable gust) or the seeded
  :class:`Dryden` realisation (a sum of sinusoids; :meth:`Wind.sinusoids` gives its terms).

Example::

    import stratotrack as st
    act = st.Actuators(thrust_max_n=2000.0, thrust_lag_s=2.0, rudder_max_rad=0.44)
    wind = st.Wind(mean_m_s=(5.0, 0.0, 0.0), turbulence=st.Dryden(sigma_m_s=0.9, v_ref_m_s=12.0))
    gust = wind.sinusoids()          # the same turbulence as explicit NED terms
    w, wdot = wind.eval([0.0, 1.0, 2.0])
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from .._core import dryden_sinusoids, wind_eval
from .checks import finite_real, finite_vector, invalid

__all__ = [
    "Actuators",
    "ADAPT_MODES",
    "Wind",
    "Dryden",
    "WindSinusoids",
    "MAX_WIND_SINUSOIDS",
]

ADAPT_MODES: Tuple[str, ...] = ("continue", "freeze")
#: Most explicit wind sinusoids (all axes together), as in the core.
MAX_WIND_SINUSOIDS = 3 * 1024
#: Most Dryden frequencies per axis, as in the core.
MAX_DRYDEN_PER_AXIS = 1024


def _positive(param: str, v: Any) -> float:
    f = finite_real(param, v)
    if not f > 0.0:
        raise invalid(param, v, "must be > 0")
    return f


def _per_axis(param: str, v: Any) -> Tuple[float, float, float]:
    """A number for all three axes (u, v, w), or three numbers."""
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        f = finite_real(param, v)
        return (f, f, f)
    a, b, c = finite_vector(param, v, 3)
    return (a, b, c)


def _int(param: str, v: Any, lo: int, hi: int) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        raise invalid(param, v, "must be an integer")
    i = int(v)
    if not lo <= i <= hi:
        raise invalid(param, v, f"must be between {lo} and {hi}")
    return i


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


@dataclass(frozen=True)
class Actuators:
    """Physical actuators ``a = [F_1, F_2, mu_1, mu_2, delta_R, delta_E]`` (docs/model.md section 10).

    Every limit is optional (``None`` = unlimited) and must be finite and > 0 when set:
    ``0 <= F_i <= thrust_max_n`` (N); ``mu_i`` in ``vectoring_range_rad = (min, max)``
    (``None`` = the whole circle, angles wrapped; a given range, even ``(-pi, pi)``, is a
    limited arc, and an angle outside goes to the nearer bound); ``|delta_R| <=
    rudder_max_rad``, ``|delta_E| <= elevator_max_rad``. Saturation clamps each component on
    its own (component-wise clamping in physical space).

    Each kind of channel may have a first-order lag ``*_lag_s`` (tau > 0, s) and, only with a
    lag, a rate limit (``thrust_rate_n_s`` in N/s, the others in rad/s). Both propellers share
    the thrust and vectoring settings. ``adapt_when_saturated="freeze"`` holds the adaptive
    estimate ``thetahat`` while any channel is at a limit (``"continue"``: keep adapting).
    """

    thrust_max_n: Optional[float] = None
    thrust_lag_s: Optional[float] = None
    thrust_rate_n_s: Optional[float] = None
    vectoring_range_rad: Optional[Tuple[float, float]] = None
    vectoring_lag_s: Optional[float] = None
    vectoring_rate_rad_s: Optional[float] = None
    rudder_max_rad: Optional[float] = None
    rudder_lag_s: Optional[float] = None
    rudder_rate_rad_s: Optional[float] = None
    elevator_max_rad: Optional[float] = None
    elevator_lag_s: Optional[float] = None
    elevator_rate_rad_s: Optional[float] = None
    adapt_when_saturated: str = "continue"

    _KINDS = (
        ("thrust", "thrust_rate_n_s"),
        ("vectoring", "vectoring_rate_rad_s"),
        ("rudder", "rudder_rate_rad_s"),
        ("elevator", "elevator_rate_rad_s"),
    )

    def __post_init__(self) -> None:
        p = "actuators"
        for name in ("thrust_max_n", "rudder_max_rad", "elevator_max_rad"):
            v = getattr(self, name)
            if v is not None:
                _set(self, name, _positive(f"{p}.{name}", v))
        if self.vectoring_range_rad is not None:
            name = f"{p}.vectoring_range_rad"
            lo, hi = finite_vector(name, self.vectoring_range_rad, 2)
            if not lo <= hi:
                raise invalid(name, self.vectoring_range_rad, "needs min <= max")
            if not hi - lo <= 2.0 * math.pi:
                raise invalid(
                    name,
                    self.vectoring_range_rad,
                    "spans more than 2 pi (use None for the whole circle)",
                )
            if not (lo >= -2.0 * math.pi and hi <= 2.0 * math.pi):
                raise invalid(name, self.vectoring_range_rad, "both bounds must lie in [-2 pi, 2 pi]")
            _set(self, "vectoring_range_rad", (lo, hi))
        for kind, rate_name in self._KINDS:
            lag_name = f"{kind}_lag_s"
            lag = getattr(self, lag_name)
            if lag is not None:
                _set(self, lag_name, _positive(f"{p}.{lag_name}", lag))
            rate = getattr(self, rate_name)
            if rate is not None:
                if lag is None:
                    raise invalid(
                        f"{p}.{rate_name}",
                        rate,
                        f"a rate limit needs a lag: set {p}.{lag_name} too (a rate-limited "
                        "algebraic channel would chatter under RK4)",
                    )
                _set(self, rate_name, _positive(f"{p}.{rate_name}", rate))
        if self.adapt_when_saturated not in ADAPT_MODES:
            raise invalid(
                f"{p}.adapt_when_saturated",
                self.adapt_when_saturated,
                'must be "continue" or "freeze"',
            )

    @property
    def is_ideal(self) -> bool:
        """No limit and no lag (the applied input is the command)."""
        return all(
            getattr(self, f.name) is None
            for f in dataclasses.fields(self)
            if f.name != "adapt_when_saturated"
        )

    @property
    def any_lagged(self) -> bool:
        """Whether any channel has a lag (its state then joins the integrated state)."""
        return any(getattr(self, f"{k}_lag_s") is not None for k, _ in self._KINDS)

    def to_config(self) -> Dict[str, Any]:
        """The dict the core parses (``None`` = unset)."""
        d: Dict[str, Any] = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if self.vectoring_range_rad is not None:
            d["vectoring_range_rad"] = list(self.vectoring_range_rad)
        return d


@dataclass(frozen=True)
class WindSinusoids:
    """Deterministic turbulence as explicit sinusoids on NED axes (like ``Fourier`` paths):
    ``w_turb[axis](t) += amplitude_m_s * sin(omega_rad_s * t + phase_rad)``, each term a tuple
    ``(axis, amplitude_m_s, omega_rad_s, phase_rad)`` with axis 0 (north), 1 (east), 2 (down)."""

    terms: Tuple[Tuple[int, float, float, float], ...] = ()

    def __post_init__(self) -> None:
        p = "wind.turbulence.terms"
        if isinstance(self.terms, (str, bytes)):
            raise invalid(
                p, self.terms, "must be a sequence of (axis, amplitude_m_s, omega_rad_s, phase_rad)"
            )
        try:
            items = list(self.terms)
        except TypeError:
            raise invalid(
                p, self.terms, "must be a sequence of (axis, amplitude_m_s, omega_rad_s, phase_rad)"
            ) from None
        if len(items) > MAX_WIND_SINUSOIDS:
            raise invalid(p, len(items), f"at most {MAX_WIND_SINUSOIDS} terms")
        out = []
        for k, t in enumerate(items):
            name = f"{p}[{k}]"
            if isinstance(t, (str, bytes)):
                raise invalid(name, t, "must be (axis, amplitude_m_s, omega_rad_s, phase_rad)")
            try:
                parts = list(t)
            except TypeError:
                raise invalid(
                    name, t, "must be (axis, amplitude_m_s, omega_rad_s, phase_rad)"
                ) from None
            if len(parts) != 4:
                raise invalid(
                    name, t, "must have 4 entries: (axis, amplitude_m_s, omega_rad_s, phase_rad)"
                )
            axis = parts[0]
            if isinstance(axis, bool) or axis not in (0, 1, 2):
                raise invalid(f"{name}.axis", axis, "must be 0 (north), 1 (east) or 2 (down)")
            out.append(
                (
                    int(axis),
                    finite_real(f"{name}.amplitude_m_s", parts[1]),
                    finite_real(f"{name}.omega_rad_s", parts[2]),
                    finite_real(f"{name}.phase_rad", parts[3]),
                )
            )
        _set(self, "terms", tuple(out))

    def to_config(self) -> Dict[str, Any]:
        return {"kind": "sinusoids", "terms": [list(t) for t in self.terms]}


@dataclass(frozen=True)
class Dryden:
    """Dryden turbulence (MIL-F-8785C spectra) realised as a seeded sum of sinusoids
    (docs/model.md section 11.1).

    ``sigma_m_s`` (>= 0) and ``length_m`` (> 0) are one number for the three axes or a triple
    ``(u, v, w)``: u along the mean wind's horizontal direction (north without one), v across
    it to the right, w down. ``v_ref_m_s`` (> 0) is the airspeed that turns the spatial spectra
    into temporal ones (the scenario's nominal airspeed; ``None`` until it is known).
    ``hull_length_m`` (>= 0, default 230 m, the stratosphere airship's) is where the turbulence
    ends: the hull averages out the gusts shorter than itself, so the band ends at the hull's
    cut ``omega_hull = 2 pi v_ref / hull_length_m`` and the variance above it is not put back.
    ``n_per_axis`` frequencies per axis are spread logarithmically over ``band_v_per_l`` (in
    units of ``v_ref / L``; its upper end applies if it lies below the hull's cut), jittered in
    their bins, with seeded phases; the amplitudes of each axis are rescaled so that its
    variance is ``integral_0^omega_hull Phi`` exactly (about 96 % of ``sigma_u^2`` and 93 % of
    ``sigma_v^2``, ``sigma_w^2`` for the stratosphere scenario). Defaults: the stratosphere
    values of docs/model.md section 11.1 (sigma 0.9 m/s, L = 533 m, N = 64, band [1e-2, 1e2],
    hull 230 m).

    The first edition of section 11.1 (a point hull: the band ``[1e-2, 1e2] v_ref / L``,
    variance ``sigma^2`` on each axis) is ``hull_length_m=0.0``: the same realisation to the
    bit.
    """

    sigma_m_s: Union[float, Tuple[float, float, float]] = 0.9
    length_m: Union[float, Tuple[float, float, float]] = 533.0
    v_ref_m_s: Optional[float] = None
    seed: int = 0
    n_per_axis: int = 64
    band_v_per_l: Tuple[float, float] = (1e-2, 1e2)
    hull_length_m: float = 230.0

    def __post_init__(self) -> None:
        p = "wind.turbulence"
        sigma = _per_axis(f"{p}.sigma_m_s", self.sigma_m_s)
        for i, s in enumerate(sigma):
            if not s >= 0.0:
                raise invalid(f"{p}.sigma_m_s[{i}]", s, "must be >= 0")
        _set(self, "sigma_m_s", sigma)
        length = _per_axis(f"{p}.length_m", self.length_m)
        for i, v in enumerate(length):
            _positive(f"{p}.length_m[{i}]", v)
        _set(self, "length_m", length)
        if self.v_ref_m_s is not None:
            _set(self, "v_ref_m_s", _positive(f"{p}.v_ref_m_s", self.v_ref_m_s))
        _set(self, "seed", _int(f"{p}.seed", self.seed, 0, 2**64 - 1))
        _set(self, "n_per_axis", _int(f"{p}.n_per_axis", self.n_per_axis, 1, MAX_DRYDEN_PER_AXIS))
        lo, hi = finite_vector(f"{p}.band_v_per_l", self.band_v_per_l, 2)
        if not 0.0 < lo < hi:
            raise invalid(f"{p}.band_v_per_l", self.band_v_per_l, "needs 0 < lo < hi")
        _set(self, "band_v_per_l", (lo, hi))
        hull = finite_real(f"{p}.hull_length_m", self.hull_length_m)
        if not hull >= 0.0:
            raise invalid(f"{p}.hull_length_m", self.hull_length_m, "must be >= 0 (0: a point hull, no cut)")
        _set(self, "hull_length_m", hull)

    def to_config(self) -> Dict[str, Any]:
        if self.v_ref_m_s is None:
            raise invalid(
                "wind.turbulence.v_ref_m_s",
                None,
                "is required to realise the turbulence (the scenario's nominal airspeed)",
            )
        return {
            "kind": "dryden",
            "sigma_m_s": list(self.sigma_m_s),  # type: ignore[arg-type]
            "length_m": list(self.length_m),  # type: ignore[arg-type]
            "v_ref_m_s": self.v_ref_m_s,
            "seed": self.seed,
            "n_per_axis": self.n_per_axis,
            "band_v_per_l": list(self.band_v_per_l),
            "hull_length_m": self.hull_length_m,
        }

    def sinusoids(self, mean_m_s: Sequence[float] = (0.0, 0.0, 0.0)) -> WindSinusoids:
        """The realisation for the mean wind ``mean_m_s`` (which fixes the u direction) as
        explicit NED sinusoids."""
        return Wind(mean_m_s=tuple(mean_m_s), turbulence=self).sinusoids()  # type: ignore[arg-type]


@dataclass(frozen=True)
class Wind:
    """The wind ``w(t, zeta) = mean_m_s + shear_per_m * (h - h_ref_m) + turbulence(t)`` (NED,
    m/s) with altitude ``h = -zeta_D`` (m), evaluated at the centre of volume (docs/model.md section 11).

    ``shear_per_m`` is the change of the wind per metre of altitude (m/s per m, NED
    components). ``turbulence``: ``None``, :class:`WindSinusoids` or :class:`Dryden`.
    """

    mean_m_s: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    shear_per_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    h_ref_m: float = 20000.0
    turbulence: Optional[Union[Dryden, WindSinusoids]] = None

    def __post_init__(self) -> None:
        _set(self, "mean_m_s", finite_vector("wind.mean_m_s", self.mean_m_s, 3))
        _set(self, "shear_per_m", finite_vector("wind.shear_per_m", self.shear_per_m, 3))
        _set(self, "h_ref_m", finite_real("wind.h_ref_m", self.h_ref_m))
        if self.turbulence is not None and not isinstance(self.turbulence, (Dryden, WindSinusoids)):
            raise invalid(
                "wind.turbulence",
                self.turbulence,
                "must be None, stratotrack.Dryden or stratotrack.WindSinusoids",
            )

    @property
    def is_still_air(self) -> bool:
        """Zero mean, zero shear and no turbulence (or turbulence of zero intensity)."""
        t = self.turbulence
        quiet = (
            t is None
            or (isinstance(t, WindSinusoids) and not t.terms)
            or (isinstance(t, Dryden) and not any(t.sigma_m_s))  # type: ignore[arg-type]
        )
        return quiet and not any(self.mean_m_s) and not any(self.shear_per_m)

    def to_config(self) -> Dict[str, Any]:
        """The dict the core parses."""
        return {
            "mean_m_s": list(self.mean_m_s),
            "shear_per_m": list(self.shear_per_m),
            "h_ref_m": self.h_ref_m,
            "turbulence": None if self.turbulence is None else self.turbulence.to_config(),
        }

    def sinusoids(self) -> WindSinusoids:
        """The turbulence as explicit NED sinusoids (the Dryden realisation computed by the
        core): ``Wind(mean, shear, h_ref, turbulence=wind.sinusoids())`` is the same wind, to
        round-off."""
        return WindSinusoids(terms=tuple(dryden_sinusoids(self.to_config())))

    def eval(
        self,
        t_s: Union[float, Sequence[float], npt.NDArray[np.float64]],
        zeta_m: Optional[Sequence[float]] = None,
        zetadot_m_s: Sequence[float] = (0.0, 0.0, 0.0),
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """``(w, wdot)``, two ``(n, 3)`` arrays (m/s, m/s^2, NED) at the times ``t_s`` for the
        position ``zeta_m`` (default: at ``h_ref_m``) and the ground velocity
        ``zetadot_m_s`` (``wdot`` is the rate of change along that path)."""
        t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
        if t.ndim != 1 or not np.all(np.isfinite(t)):
            raise invalid("t_s", t_s, "must be finite numbers")
        zeta = (0.0, 0.0, -self.h_ref_m) if zeta_m is None else finite_vector("zeta_m", zeta_m, 3)
        zd = finite_vector("zetadot_m_s", zetadot_m_s, 3)
        return wind_eval(self.to_config(), t.tolist(), list(zeta), list(zd))
