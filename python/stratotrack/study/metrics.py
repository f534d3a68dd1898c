"""Per-run metrics of a study, extracted from a :class:`~stratotrack.SimulationResult`.

Each metric is a :class:`Metric` in a registry: a name, units, a description, the result
attributes it ``requires`` and a function ``f(result, settings) -> value``. A metric is computed
for a run only when every attribute it requires exists on the result and is not ``None``, so
a new result field (commanded input, saturation flags, wind, ...) adds its metrics by one
:func:`register_metric` call and studies pick them up, with NaN for runs that lack it.

Errors (rad, m) are those of the paper's figures: position error ``|z1[3:6]|`` (m), attitude
error ``max_i |z1[i]|`` over phi, theta, psi (rad). RMS values are time averages by the
trapezoidal rule over the recorded samples, ``sqrt(int e^2 dt / T)``; the band-entry time is
the first recorded time after which the error stays inside the band until the end (NaN if the
last sample is outside, or the run failed). With ``rms_window_start_s`` set, also the RMS
position error over the window from that time to the end of the horizon
(``rms_position_error_window_m``: NaN when the run did not complete the horizon, so a failed
run never passes a threshold on it). Energy ``E = int_0^T |u|^2 dt`` over
``T = min(energy_t_s, t_end)``, as :meth:`SimulationResult.energy`. With physical actuators,
the fraction of steps each channel spent at its position limit and rate-limited. Units are
suffixed to the names in lower case (``_m``, ``_rad``, ``_s``, ``_n`` for newtons).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

from ..results.metrics import attitude_error, band_entry_time, position_error

__all__ = ["Metric", "MetricSettings", "register_metric", "registered_metrics", "extract", "STATUS_OK"]

STATUS_OK = "ok"
_ACTUATORS = ("F_1", "F_2", "mu_1", "mu_2", "delta_R", "delta_E")


@dataclass(frozen=True)
class MetricSettings:
    """Thresholds of the metrics: the band of the band-entry time (finite, > 0) and the energy
    horizon (> 0 s; ``inf``: the whole run). Checked when built."""

    position_band_m: float = 1.0
    attitude_band_rad: float = 0.01
    energy_t_s: float = 10.0
    #: Start (s) of the window of ``rms_position_error_window_m`` (``None``: no such metric).
    rms_window_start_s: Optional[float] = None

    def __post_init__(self) -> None:
        from ..config.checks import finite_real, invalid

        if self.rms_window_start_s is not None:
            w = finite_real("rms_window_start_s", self.rms_window_start_s)
            if not w >= 0.0:
                raise invalid("rms_window_start_s", self.rms_window_start_s, "must be >= 0 s (the window's start)")
            object.__setattr__(self, "rms_window_start_s", w)

        for name in ("position_band_m", "attitude_band_rad"):
            v = finite_real(name, getattr(self, name))
            if not v > 0.0:
                raise invalid(name, getattr(self, name), "must be > 0 (the half-width of the band)")
            object.__setattr__(self, name, v)
        v = self.energy_t_s
        if isinstance(v, (int, float)) and not isinstance(v, bool) and v == math.inf:
            object.__setattr__(self, "energy_t_s", math.inf)
        else:
            v = finite_real("energy_t_s", v)
            if not v > 0.0:
                raise invalid("energy_t_s", self.energy_t_s, "must be > 0 s (the energy horizon; inf: the whole run)")
            object.__setattr__(self, "energy_t_s", v)


@dataclass(frozen=True)
class Metric:
    """One per-run metric. ``dims``/``labels``: extra dimensions of a vector metric (e.g. one
    value per actuator channel)."""

    name: str
    func: Callable[[Any, MetricSettings], Any]
    units: str
    description: str
    requires: Tuple[str, ...] = ("t", "z1")
    dims: Tuple[str, ...] = ()
    labels: Tuple[Tuple[str, ...], ...] = ()

    @property
    def shape(self) -> Tuple[int, ...]:
        return tuple(len(lab) for lab in self.labels)

    def applies(self, res: Any) -> bool:
        return all(getattr(res, a, None) is not None for a in self.requires)

    def empty(self) -> np.ndarray:
        return np.full(self.shape, np.nan)


_METRICS: Dict[str, Metric] = {}


def register_metric(metric: Metric) -> None:
    """Add (or replace) a metric of every study."""
    if not isinstance(metric, Metric):
        raise TypeError("register_metric takes a Metric")
    _METRICS[metric.name] = metric


def registered_metrics() -> List[Metric]:
    """The registered metrics, in registration order."""
    return list(_METRICS.values())


def _n(res) -> int:
    return int(res.t.shape[0])


def _final(f):
    def g(res, s):
        return float(f(res)[-1]) if _n(res) else math.nan
    return g


def _rms(f):
    def g(res, s):
        t = res.t
        if t.shape[0] < 2 or t[-1] <= t[0]:
            return math.nan
        e2 = f(res) ** 2
        return float(math.sqrt(np.sum(0.5 * (e2[1:] + e2[:-1]) * np.diff(t)) / (t[-1] - t[0])))
    return g


def _rms_window(res, s):
    """RMS of the position error over ``[rms_window_start_s, t_final]`` (trapezoidal, the recorded
    samples in the window); ``None`` (no metric) without a window, NaN for a run that did not
    complete or a window with fewer than two samples."""
    t0 = s.rms_window_start_s
    if t0 is None:
        return None
    t = res.t
    if res.status != STATUS_OK or t.shape[0] < 2:
        return math.nan
    m = t >= t0
    if m.sum() < 2:
        return math.nan
    tw, e2 = t[m], position_error(res)[m] ** 2
    return float(math.sqrt(np.sum(0.5 * (e2[1:] + e2[:-1]) * np.diff(tw)) / (tw[-1] - tw[0])))


def _band(f, band_attr):
    def g(res, s):
        if res.status != STATUS_OK or not _n(res):
            return math.nan
        tb = band_entry_time(res.t, f(res), getattr(s, band_attr))
        return math.nan if tb is None else tb
    return g


def _band_both(res, s):
    a = _band(position_error, "position_band_m")(res, s)
    b = _band(attitude_error, "attitude_band_rad")(res, s)
    return max(a, b) if not (math.isnan(a) or math.isnan(b)) else math.nan


def _energy(res, s):
    if _n(res) < 2:
        return math.nan
    return res.energy(min(float(s.energy_t_s), float(res.t[-1])), "u")


def _peak_u(res, s):
    return float(np.max(np.linalg.norm(res.u, axis=1))) if _n(res) else math.nan


def _peak_thrust(i):
    def g(res, s):
        return float(np.max(np.abs(res.actuators[:, i]))) if _n(res) else math.nan
    return g


def _failure_time(res, s):
    if res.status == STATUS_OK:
        return math.nan
    t = getattr(res.error, "t_s", None)
    return float(t) if t is not None else (float(res.t[-1]) if _n(res) else math.nan)


def _limited(attr):
    def g(res, s):
        steps = float(res.steps)
        counts = np.asarray(getattr(res, attr), dtype=float)
        return counts / steps if steps > 0 else np.full(counts.shape, np.nan)
    return g


def _t_end(res, s):
    return float(res.t[-1]) if _n(res) else math.nan


for _m in (
    Metric("t_end_s", _t_end, "s", "last recorded time", ("t",)),
    Metric("failure_time_s", _failure_time, "s", "simulated time at which the run stopped (NaN: it completed)",
           ("t",)),
    Metric("band_entry_time_s", _band_both, "s",
           "first time after which both errors stay inside their bands (NaN: never, or the run failed)"),
    Metric("band_entry_position_s", _band(position_error, "position_band_m"), "s",
           "band-entry time of the position error"),
    Metric("band_entry_attitude_s", _band(attitude_error, "attitude_band_rad"), "s",
           "band-entry time of the attitude error"),
    Metric("final_position_error_m", _final(position_error), "m", "|z1[3:6]| at the last sample"),
    Metric("final_attitude_error_rad", _final(attitude_error), "rad", "max |z1[0:3]| at the last sample"),
    Metric("rms_position_error_m", _rms(position_error), "m", "time-RMS of |z1[3:6]| over the run"),
    Metric("rms_attitude_error_rad", _rms(attitude_error), "rad", "time-RMS of max |z1[0:3]| over the run"),
    Metric("rms_position_error_window_m", _rms_window, "m",
           "time-RMS of |z1[3:6]| from rms_window_start_s to the end (NaN: the run did not complete)"),
    Metric("energy_u", _energy, "N^2 s", "int_0^T |u|^2 dt, T = min(energy_t_s, t_end)", ("t", "u")),
    Metric("peak_u", _peak_u, "N", "max over samples of |u|_2", ("t", "u")),
    Metric("peak_thrust_1_n", _peak_thrust(0), "N", "max |F_1| (Remark 3 actuators)", ("t", "u")),
    Metric("peak_thrust_2_n", _peak_thrust(1), "N", "max |F_2| (Remark 3 actuators)", ("t", "u")),
    # the former names (units are suffixed in lower case everywhere: _n, _m, _s), for one release
    Metric("peak_thrust_1_N", _peak_thrust(0), "N", "deprecated: the same as peak_thrust_1_n (removed in the next "
           "release)", ("t", "u")),
    Metric("peak_thrust_2_N", _peak_thrust(1), "N", "deprecated: the same as peak_thrust_2_n (removed in the next "
           "release)", ("t", "u")),
    # Physical actuators (docs/model.md section 10): the run's counts of steps that started with
    # a channel at its position limit / rate-limited, next to the number of steps. They appear
    # for results that carry those counts (attributes named as in the core's record).
    Metric("position_limited_fraction", _limited("position_limited_steps"), "1",
           "fraction of steps that started with the channel's command clipped at a position limit",
           ("steps", "position_limited_steps"), ("actuator",), (_ACTUATORS,)),
    Metric("rate_limited_fraction", _limited("rate_limited_steps"), "1",
           "fraction of steps that started with the channel's lag rate-limited",
           ("steps", "rate_limited_steps"), ("actuator",), (_ACTUATORS,)),
):
    register_metric(_m)


def status_name(res: Any) -> str:
    """``"ok"``, or the class name of the error that stopped the run (e.g. ``DivergenceError``)."""
    if res.status == STATUS_OK:
        return STATUS_OK
    return type(res.error).__name__ if res.error is not None else "error"


def extract(res: Any, settings: MetricSettings) -> Dict[str, Any]:
    """Every applicable metric of one result, plus ``status``, ``message`` and ``wall_time_s``."""
    out: Dict[str, Any] = {
        "status": status_name(res),
        "message": "" if res.status == STATUS_OK else str(res.status),
        "wall_time_s": float(res.wall_time_s),
    }
    for m in registered_metrics():
        if m.applies(res):
            v = m.func(res, settings)
            if v is not None:  # None: the metric is not asked for (e.g. no RMS window)
                out[m.name] = np.asarray(v, dtype=float)
    return out


def metric_settings_fields() -> Tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(MetricSettings))
