"""Figures of real-world operation (docs/model.md sections 10-14): the path over the ground
with the wind, error norms of several runs, actuators against their limits (commanded against
applied), air data (airspeed, sideslip) and estimates relative to the true values.

Every helper takes one :class:`~stratotrack.SimulationResult` or several (a mapping
``{label: result}`` or a sequence), an optional ``ax`` (one Axes, or a sequence of Axes for a
multi-panel figure; ``None`` creates a new Figure) and returns the
:class:`matplotlib.figure.Figure`. Horizontal positions are north ``x_n`` and east ``y_e`` (m,
NED); angles are drawn in degrees.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, List, Optional, Sequence, Tuple

import numpy as np

from .common import THETA_TEX, THETA_UNITS, Results, case_items, mark_stop, new_axes, positive, thin

from .angles import wrapped_degrees_for_plot

if TYPE_CHECKING:
    from ..results.result import SimulationResult

__all__ = ["plot_ground_track", "plot_error_norms", "plot_actuator_limits", "plot_air_data", "plot_estimate_ratios"]

_ACT_NAMES = ("thrust $F_1$", "thrust $F_2$", r"vectoring $\mu_1$", r"vectoring $\mu_2$", r"rudder $\delta_R$",
              r"elevator $\delta_E$")


def _items(results: Results) -> List[Tuple[str, "SimulationResult"]]:
    return [(name, thin(r)) for name, r in case_items(results)]


def plot_ground_track(results: Results, ax=None, wind_m_s: Optional[Sequence[float]] = None):
    """Paths over the ground (east right, north up, m) against the reference, the start marked,
    and an arrow of the mean wind ``wind_m_s`` (NED m/s; default: the first run's scenario's
    mean wind) at the centre of the reference path."""
    fig, (a,) = new_axes(ax, 1, 1, (6.4, 6.0))
    items = _items(results)
    if not items:
        raise ValueError("invalid results: nothing to plot")
    ref = items[0][1]
    a.plot(ref.x_ref[:, 4], ref.x_ref[:, 3], color="k", ls="--", lw=1.0, label="reference")
    for i, (name, r) in enumerate(items):
        a.plot(r.x[:, 4], r.x[:, 3], lw=1.2, color=f"C{i}", label=name)
        a.plot(r.x[-1, 4], r.x[-1, 3], "o", ms=4, color=f"C{i}")
    a.plot(ref.x[0, 4], ref.x[0, 3], "k^", ms=7, label="start")
    if wind_m_s is None and ref.scenario is not None and ref.scenario.wind is not None:
        wind_m_s = ref.scenario.wind.mean_m_s
    if wind_m_s is not None and np.hypot(wind_m_s[0], wind_m_s[1]) > 0.0:
        cx, cy = float(np.mean(ref.x_ref[:, 4])), float(np.mean(ref.x_ref[:, 3]))
        span = float(np.ptp(ref.x_ref[:, 3:5])) or 1.0
        s = 0.25 * span / float(np.hypot(wind_m_s[0], wind_m_s[1]))
        a.annotate("", xy=(cx + s * wind_m_s[1], cy + s * wind_m_s[0]), xytext=(cx, cy),
                   arrowprops=dict(arrowstyle="-|>", color="C7", lw=2.0))
        a.text(cx, cy, f"  mean wind {np.hypot(wind_m_s[0], wind_m_s[1]):.3g} m/s", color="C7", fontsize="small",
               va="bottom")
    a.set_xlabel("east $y_e$ (m)")
    a.set_ylabel("north $x_n$ (m)")
    a.set_aspect("equal", adjustable="datalim")
    a.grid(True, alpha=0.3)
    a.legend(loc="upper right", fontsize="small")
    a.set_title("path over the ground", fontsize="medium")
    return fig


def plot_error_norms(results: Results, ax=None, title: str = ""):
    """Position error ``|z1[3:6]|`` (m) and attitude error ``max |z1[0:3]|`` (rad) of every run
    on log scales. ``ax``: 2 Axes or None."""
    fig, axs = new_axes(ax, 2, 1, (8, 5.5))
    for i, (name, r) in enumerate(_items(results)):
        axs[0].semilogy(r.t, positive(np.linalg.norm(r.z1[:, 3:], axis=1)), lw=1.2, color=f"C{i}", label=name)
        axs[1].semilogy(r.t, positive(np.abs(r.z1[:, :3]).max(axis=1)), lw=1.2, color=f"C{i}", label=name)
        for a in axs:
            mark_stop(a, r)
    axs[0].set_ylabel("position error (m)")
    axs[1].set_ylabel("attitude error (rad)")
    axs[1].set_xlabel("time t (s)")
    for a in axs:
        a.grid(True, which="major", alpha=0.3)
        a.legend(loc="upper right", fontsize="small")
    if title:
        axs[0].set_title(title, fontsize="medium")
    return fig


def plot_actuator_limits(res: "SimulationResult", ax=None):
    """The six physical actuators, commanded (dashed) against applied (solid), with the
    scenario's limits (dotted): thrusts (kN), vectoring angles and surface deflections (deg).
    The thrust and surface axes show up to 1.5 times the limit; the largest commanded value is
    given in the panel's legend. ``ax``: 6 Axes or None."""
    fig, axs = new_axes(ax, 3, 2, (11, 7.5))
    r = thin(res)
    act = None if res.scenario is None else res.scenario.actuators
    limits = [getattr(act, "thrust_max_n", None)] * 2 + [None, None] + \
        [getattr(act, "rudder_max_rad", None), getattr(act, "elevator_max_rad", None)]
    for j, a in enumerate(axs):
        scale, unit = (1e-3, "kN") if j < 2 else (180.0 / np.pi, "deg")
        t_cmd = t_app = r.t
        cmd, app = r.actuators_cmd[:, j] * scale, r.actuators[:, j] * scale
        if 2 <= j < 4:  # angles on the circle: (-180, 180], the line broken where it wraps
            t_cmd, cmd = wrapped_degrees_for_plot(r.t, r.actuators_cmd[:, j])
            t_app, app = wrapped_degrees_for_plot(r.t, r.actuators[:, j])
        peak = float(np.max(np.abs(res.actuators_cmd[:, j]))) * scale if res.n else 0.0
        a.plot(t_cmd, cmd, color="C1", ls="--", lw=1.0, label=f"commanded (largest |value| {peak:.3g} {unit})")
        a.plot(t_app, app, color="C0", lw=1.3, label="applied")
        lim = limits[j]
        if lim is not None:
            lo = 0.0 if j < 2 else -lim * scale
            for v in (lo, lim * scale):
                a.axhline(v, color="C3", ls=":", lw=1.2)
            a.plot([], [], color="C3", ls=":", label=f"limit {lim * scale:.3g} {unit}")
            a.set_ylim(-0.5 * lim * scale if j < 2 else -1.5 * lim * scale, 1.5 * lim * scale)
        a.set_ylabel(f"{_ACT_NAMES[j]} ({unit})")
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize="x-small")
        mark_stop(a, res)
    for a in axs[-2:]:
        a.set_xlabel("time t (s)")
    frac = res.position_limited_fraction
    fig.suptitle(f"actuators, commanded vs applied: {res.name}\nsteps at a position limit: "
                 + ", ".join(f"{n} {100 * f:.0f} %" for n, f in zip(("F1", "F2", "mu1", "mu2", "dR", "dE"), frac)),
                 fontsize="medium")
    return fig


def plot_air_data(results: Results, ax=None):
    """Airspeed (m/s) and sideslip (deg) of every run. ``ax``: 2 Axes or None."""
    fig, axs = new_axes(ax, 2, 1, (8, 5.5))
    for i, (name, r) in enumerate(_items(results)):
        axs[0].plot(r.t, r.airspeed_m_s, lw=1.1, color=f"C{i}", label=name)
        axs[1].plot(r.t, np.degrees(r.beta_rad), lw=1.1, color=f"C{i}", label=name)
    axs[0].set_ylabel("airspeed (m/s)")
    axs[1].set_ylabel(r"sideslip $\beta$ (deg)")
    axs[1].axhline(0.0, color="0.6", lw=0.6)
    axs[1].set_xlabel("time t (s)")
    for a in axs:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize="small")
    return fig


def plot_estimate_ratios(results: Results, ax=None):
    """Estimates relative to the true values, ``theta_est / theta`` (-), one panel per run;
    a parameter whose true value is 0 (``theta_7 = m x_g`` with ``x_g = 0``) has no ratio: the
    panel's title gives its first and last estimate instead.
    ``ax``: one Axes per run or None."""
    items = _items(results)
    if not items:
        raise ValueError("invalid results: nothing to plot")
    fig, axs = new_axes(ax, len(items), 1, (8, 2.8 * len(items) + 0.6))
    for a, (name, r) in zip(axs, items):
        true = r.theta_true
        notes = []
        for i in range(8):
            if true[i] != 0.0:
                a.plot(r.t, r.theta_est[:, i] / true[i], lw=1.0, label=THETA_TEX[i])
            else:
                notes.append(f"{THETA_TEX[i]}: true 0, estimate {r.theta_est[0, i]:.3g} -> {r.theta_est[-1, i]:.3g} "
                             f"({THETA_UNITS[i]})")
        a.axhline(1.0, color="k", ls="--", lw=1.0, label="true")
        a.set_ylabel("estimate / true (-)")
        a.set_title("; ".join([name] + notes), fontsize="small", loc="left")
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize="x-small", ncol=5)
        mark_stop(a, r)
    axs[-1].set_xlabel("time t (s)")
    return fig
