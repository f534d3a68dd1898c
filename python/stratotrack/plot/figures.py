"""Figure helpers, one per figure of the paper's simulation section (Figs. 2-11), plus a
comparison of several runs, the actuator outputs and an overview.

Every helper takes a :class:`~stratotrack.SimulationResult` (or several), an optional ``ax``
(one Axes, or a sequence of Axes for multi-panel figures; ``None`` creates a new Figure) and
returns the :class:`matplotlib.figure.Figure`. Axes carry labels with units and legends.

=================================  ==========================================================
helper                             paper figure
=================================  ==========================================================
:func:`plot_path_3d`               Fig. 2: 3-D path against the reference path
:func:`plot_attitude_errors`       Figs. 3, 8, 10: attitude errors phi/theta/psi and rate
                                   errors p/q/r
:func:`plot_position_errors`       Figs. 4, 9, 11: position errors x/y/z and velocity errors
                                   u/v/w
:func:`plot_estimates`             Figs. 5-7: estimates thetahat + kappa (solid) against the
                                   true values (dashed)
:func:`plot_comparison`            ii-A vs ii-B vs PID: error norms on log scales, |u|
:func:`plot_actuators`             Remark 3 actuator outputs F_1, F_2, mu_1, mu_2, delta_R/E
:func:`plot_overview`              ``res.plot()``: path, error norms, estimates, |u|
=================================  ==========================================================

Rate errors: ``rates="body"`` (default) plots ``y - y_ref`` (body rates p, q, r and body
velocities u, v, w against the desired ones, as the paper's figures are labelled);
``rates="z2"`` plots the error-coordinate derivative ``z2 = R y - R_c y_c`` (Euler-angle rates
and NED velocity). ``log=True`` plots ``|error|`` on logarithmic axes instead of the signed
error, which shows the decades between the transient and the residual.

The plot uses altitude ``h = -z_D`` as the vertical axis of the 3-D path (the model is NED).
matplotlib is imported lazily; install it with ``pip install stratotrack[plot]``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable, Mapping, Optional, Tuple

import numpy as np

from .common import (MAX_POINTS, THETA_TEX, THETA_UNITS, Results, case_items, describe_setup, mark_stop, new_axes, positive,
                     pyplot, setups_caption, thin)

from .angles import wrapped_degrees_for_plot

if TYPE_CHECKING:
    from ..results.result import SimulationResult

__all__ = [
    "plot_path_3d",
    "plot_attitude_errors",
    "plot_position_errors",
    "plot_estimates",
    "plot_comparison",
    "comparison_title",
    "plot_actuators",
    "plot_overview",
    "THETA_UNITS",
    "THETA_TEX",
    "MAX_POINTS",
]

#: Mathtext form of THETA_LABELS.
THETA_NAMES_TEX: Tuple[str, ...] = (
    "$I_x$", r"$I_y + \rho V k_3$", r"$I_z + \rho V k_3$", "$I_{xz}$",
    r"$m + \rho V k_1$", r"$m + \rho V k_2$", "$m x_g$", "$m z_g$",
)

_ATT_TEX = (r"$\phi$", r"$\theta$", r"$\psi$")
_RATE_TEX = ("$p$", "$q$", "$r$")
_POS_TEX = ("$x$", "$y$", "$z$")
_VEL_TEX = ("$u$", "$v$", "$w$")
_Z2_ATT_TEX = (r"$\dot\phi$", r"$\dot\theta$", r"$\dot\psi$")
_Z2_POS_TEX = (r"$\dot x$", r"$\dot y$", r"$\dot z$")
_ACT_TEX = ("$F_1$", "$F_2$", r"$\mu_1$", r"$\mu_2$", r"$\delta_R$", r"$\delta_E$")

#: Colours and styles by case name (others cycle through matplotlib's defaults).
_CASE_STYLE = {
    "ii-A": dict(color="C0", lw=1.6),
    "ii-B": dict(color="C2", lw=1.4),
    "pid-acceleration": dict(color="C3", lw=1.4),
    "pid-force": dict(color="C1", lw=1.0, ls="--"),
    "pid-actuator": dict(color="C4", lw=1.0, ls=":"),
    "ce": dict(color="C9", lw=1.5, ls="-."),
}

# ---------------------------------------------------------------------------- helpers
def _title(res: "SimulationResult") -> str:
    s = res.scenario
    gains = "" if s is None else ": " + s.controller.label(math=True)
    tail = "" if res.success else f"  [stopped at t = {res.t[-1]:.3g} s]"
    return f"{res.name}{gains}{tail}"


def _style(name: str, i: int) -> dict:
    return dict(_CASE_STYLE.get(name, dict(color=f"C{(i + 5) % 10}", lw=1.2)))


#: Smallest y-range of an estimate panel, relative to the value (see plot_estimates).
ESTIMATE_MIN_SPAN = 0.05

def _error_panels(res: "SimulationResult", ax, first: str, log: bool, rates: str, title: str,
                  time_range=None):
    """Shared body of the attitude (first = 'attitude') and position figures: 3 rows x 2
    columns, left the z1 components, right the rate/velocity components."""
    if rates not in ("body", "z2"):
        raise ValueError(f"invalid rates = {rates!r}: must be 'body' or 'z2'")
    res = thin(res)
    fig, axs = new_axes(ax, 3, 2, (10, 7))
    sl = slice(0, 3) if first == "attitude" else slice(3, 6)
    left = res.z1[:, sl]
    if rates == "body":
        right = (res.y - res.y_ref)[:, sl]
    else:
        right = res.z2[:, sl]
    if first == "attitude":
        ltex, lunit = _ATT_TEX, "rad"
        rtex, runit = (_RATE_TEX if rates == "body" else _Z2_ATT_TEX), "rad/s"
    else:
        ltex, lunit = _POS_TEX, "m"
        rtex, runit = (_VEL_TEX if rates == "body" else _Z2_POS_TEX), "m/s"
    t = res.t
    for row in range(3):
        for col, (data, tex, unit) in enumerate(((left, ltex, lunit), (right, rtex, runit))):
            a = axs[2 * row + col]
            if log:
                a.semilogy(t, positive(data[:, row]), color="C0", lw=1.2, label=f"|{tex[row]} error|")
                a.set_ylabel(f"|{tex[row]} error| ({unit})")
            else:
                a.plot(t, data[:, row], color="C0", lw=1.2, label=f"{tex[row]} error")
                a.axhline(0.0, color="0.6", lw=0.6)
                a.set_ylabel(f"{tex[row]} error ({unit})")
            mark_stop(a, res)
            a.grid(True, which="major", alpha=0.3)
            a.legend(loc="upper right", fontsize="small")
            if time_range is not None:
                a.set_xlim(*time_range)
    for a in axs[-2:]:
        a.set_xlabel("time t (s)")
    fig.suptitle(f"{title}\n{_title(res)}", fontsize="medium")
    return fig


#: Smallest altitude span of the 3-D view, as a fraction of its horizontal span (and at least
#: PATH_MIN_Z_SPAN_M): a level path is drawn flat, its millimetre errors not blown up.
PATH_MIN_Z_FRACTION = 0.1
PATH_MIN_Z_SPAN_M = 1.0


def _sane_z_span(results, ax, reference: bool) -> None:
    """At least a sane altitude span (a level path autoscales z to about 1 mm otherwise, and a
    5 mm error looks like a separate path), and plain tick labels (no offset text over the
    axis label)."""
    pts = [r.x[:, 3:6] for r in results if r.n] + ([r.x_ref[:, 3:6] for r in results if r.n] if reference else [])
    if pts:
        p = np.concatenate(pts)
        p = p[np.all(np.isfinite(p), axis=1)]
        if p.size:
            h = -p[:, 2]
            horiz = max(float(np.ptp(p[:, 0])), float(np.ptp(p[:, 1])))
            span = max(float(np.ptp(h)), PATH_MIN_Z_FRACTION * horiz, PATH_MIN_Z_SPAN_M)
            mid = 0.5 * (float(h.min()) + float(h.max()))
            ax.set_zlim(mid - 0.5 * span, mid + 0.5 * span)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        fmt = axis.get_major_formatter()
        if hasattr(fmt, "set_useOffset"):
            fmt.set_useOffset(False)


# ---------------------------------------------------------------------------- paper figures
def plot_path_3d(res: "SimulationResult", ax=None, label: Optional[str] = None, reference: bool = True,
                 others: Optional[Results] = None):
    """Fig. 2: the 3-D position of the airship against the reference path.

    Axes: north ``x_N`` (m), east ``y_E`` (m) and altitude ``h = -z_D`` (m). ``ax`` must be a
    3-D Axes (``projection="3d"``) or None. ``others``: further results drawn in the same
    axes (e.g. the PID run)."""
    if ax is None:
        plt = pyplot()
        fig = plt.figure(figsize=(7.5, 6.5), layout="constrained")
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure
        if getattr(ax, "name", "") != "3d":
            raise ValueError("invalid ax: plot_path_3d needs a 3-D Axes (projection='3d')")
    res = thin(res)
    items = [(label or res.name, res)] + [(n, thin(r)) for n, r in
                                                   (case_items(others) if others is not None else [])]
    for i, (name, r) in enumerate(items):
        st = _style(r.name, i)
        st["lw"] = st.get("lw", 1.2) + 0.8
        ax.plot(r.x[:, 3], r.x[:, 4], -r.x[:, 5], label=f"airship ({name})", **st)
        if i == 0:
            ax.scatter([r.x[0, 3]], [r.x[0, 4]], [-r.x[0, 5]], color=st["color"], marker="o", s=30,
                       label="airship at t = 0")
        if not r.success:
            ax.scatter([r.x[-1, 3]], [r.x[-1, 4]], [-r.x[-1, 5]], color=st["color"], marker="x", s=40)
    if reference:
        ax.plot(res.x_ref[:, 3], res.x_ref[:, 4], -res.x_ref[:, 5], color="k", ls="--", lw=1.1,
                label="reference")
        ax.scatter([res.x_ref[0, 3]], [res.x_ref[0, 4]], [-res.x_ref[0, 5]], color="k", marker="s", s=25,
                   label="reference at t = 0")
    _sane_z_span([r for _, r in items] + ([res] if reference else []), ax, reference)
    ax.set_xlabel("north $x_N$ (m)", labelpad=8)
    ax.set_ylabel("east $y_E$ (m)", labelpad=8)
    ax.set_zlabel("altitude $h = -z_D$ (m)", labelpad=14)
    ax.legend(loc="upper left", fontsize="small")
    ax.set_title(f"3-D path: {describe_setup(res.scenario)}\n{_title(res)}", fontsize="medium")
    return fig


def plot_attitude_errors(res: "SimulationResult", ax=None, log: bool = False, rates: str = "body",
                         time_range=None):
    """Figs. 3, 8, 10: attitude errors ``z1[0:3]`` (phi, theta, psi, rad; left column) and
    angular-rate errors (p, q, r, rad/s; right column). ``ax``: 6 Axes (3 x 2, row-major) or
    None."""
    return _error_panels(res, ax, "attitude", log, rates, "Attitude errors and angular velocity errors",
                         time_range)


def plot_position_errors(res: "SimulationResult", ax=None, log: bool = False, rates: str = "body",
                         time_range=None):
    """Figs. 4, 9, 11: position errors ``z1[3:6]`` (x, y, z, m; left column) and linear
    velocity errors (u, v, w, m/s; right column). ``ax``: 6 Axes (3 x 2) or None."""
    return _error_panels(res, ax, "position", log, rates, "Position errors and linear velocity errors",
                         time_range)


def plot_estimates(res: "SimulationResult", ax=None, indices: Optional[Iterable[int]] = None,
                   time_range=None, ncols: Optional[int] = None):
    """Figs. 5-7: the estimates ``thetahat + kappa`` (solid) against the true values
    (dashed), one panel per parameter. ``indices``: which of the 8 parameters (0-based;
    default all; the paper's Fig. 5 is ``(0, 1, 2)``, Fig. 6 ``(3, 4, 5)``, Fig. 7 ``(6, 7)``).
    ``ax``: one Axes per index, or None."""
    idx = list(range(8)) if indices is None else [int(i) for i in indices]
    if not idx or any(i < 0 or i > 7 for i in idx):
        raise ValueError(f"invalid indices = {indices!r}: must be a non-empty subset of 0..7")
    n = len(idx)
    if ncols is None:
        ncols = 1 if n <= 3 else 2
    nrows = -(-n // ncols)
    if ax is None:
        fig, axs = new_axes(None, nrows, ncols, (5.2 * ncols, 2.3 * nrows + 0.8))
        for a in axs[n:]:
            a.set_visible(False)
        axs = axs[:n]
    else:
        fig, axs = new_axes(ax, n, 1, None)
    res = thin(res)
    true = res.theta_true
    for a, i in zip(axs, idx):
        a.plot(res.t, res.theta_est[:, i], color="C0", lw=1.3, label=f"estimate {THETA_TEX[i]}")
        a.axhline(true[i], color="C3", ls="--", lw=1.2, label="true value")
        a.set_ylabel(f"{THETA_TEX[i]} ({THETA_UNITS[i]})")
        a.set_title(f"{THETA_TEX[i]} = {THETA_NAMES_TEX[i]}", fontsize="small", loc="left")
        mark_stop(a, res)
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize="small")
        # Show the estimate and the true value on a common, not-too-narrow range (at least
        # ESTIMATE_MIN_SPAN of the value), so that a tiny drift is not blown up by an offset.
        v = np.concatenate([res.theta_est[:, i][np.isfinite(res.theta_est[:, i])], [true[i]]])
        lo, hi = float(np.min(v)), float(np.max(v))
        span = max(hi - lo, ESTIMATE_MIN_SPAN * max(abs(lo), abs(hi)))
        mid = 0.5 * (lo + hi)
        a.set_ylim(mid - 0.6 * span, mid + 0.6 * span)
        a.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useMathText=True, useOffset=False)
        if time_range is not None:
            a.set_xlim(*time_range)
    last_row = [a for k, a in enumerate(axs) if k + ncols >= n] if ax is None else axs[-1:]
    for a in last_row:
        a.set_xlabel("time t (s)")
        a.xaxis.set_tick_params(labelbottom=True)
    names = ", ".join(THETA_TEX[i] for i in idx)
    fig.suptitle(f"Estimations of parameters {names}\n{_title(res)}", fontsize="medium")
    return fig


# ---------------------------------------------------------------------------- extra figures
def plot_comparison(results: Results, ax=None, time_range=None,
                    paper_energy: Optional[Mapping[str, float]] = None, energy_t_s: float = 10.0):
    """Several runs overlaid (the paper's ii-A vs ii-B vs PID, or any others): position error
    norm ``|z1[3:6]|`` (m), largest attitude error ``max |z1[0:3]|`` (rad) and ``|u|`` on
    logarithmic axes, plus the cumulative control energy ``int_0^t |u|^2 dt`` with reference
    values of E at T = ``energy_t_s`` (``paper_energy``: label -> value; default: the paper's
    4.334e9 ii and 4.385e9 PID when every run flies the paper's set-up, none otherwise). Runs
    that stopped early end with an 'x'. The title names the runs and says what they fly
    (:func:`~stratotrack.plot.common.setups_caption`). ``results``: a mapping name -> result or
    a sequence of results. ``ax``: 4 Axes (2 x 2) or None."""
    items = [(n, thin(r)) for n, r in case_items(results)]
    if paper_energy is None:
        paper = items and all(_is_paper_setup(getattr(r, "scenario", None)) for _, r in items)
        paper_energy = {"paper E, ii": 4.334e9, "paper E, PID": 4.385e9} if paper else {}
    fig, axs = new_axes(ax, 2, 2, (11, 7.5))
    panels = (
        (axs[0], lambda r: np.linalg.norm(r.z1[:, 3:], axis=1), r"position error $\|z_{1,xyz}\|$ (m)", 1.0, "m"),
        (axs[1], lambda r: np.max(np.abs(r.z1[:, :3]), axis=1), r"attitude error $\max|z_{1,\phi\theta\psi}|$ (rad)",
         0.01, "rad"),
        (axs[2], lambda r: np.linalg.norm(r.u, axis=1), r"actuator vector $\|u\|$ (N, model units)", None, ""),
    )
    for a, f, ylabel, band, unit in panels:
        for i, (name, r) in enumerate(items):
            st = _style(name, i)
            v = positive(f(r))
            a.semilogy(r.t, v, label=name + ("" if r.success else f" (diverged at {r.t[-1]:.3g} s)"), **st)
            if not r.success and r.n:
                a.plot(r.t[-1], v[-1], marker="x", ms=9, mew=2, color=st["color"], ls="none")
        if band is not None:
            a.axhline(band, color="0.35", lw=0.9, ls="-.")
            a.annotate(f"{band:g} {unit} band", xy=(1.0, band), xycoords=("axes fraction", "data"),
                       xytext=(-4, 3), textcoords="offset points", ha="right", va="bottom",
                       fontsize="small", color="0.25",
                       bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))
        a.set_ylabel(ylabel)
        a.grid(True, which="major", alpha=0.3)
    a = axs[3]
    for i, (name, r) in enumerate(items):
        p = np.einsum("ij,ij->i", r.u, r.u)
        e = np.concatenate(([0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(r.t))))
        a.semilogy(r.t, positive(e), **_style(name, i))
    # the paper's two figures are nearly equal: a large open marker under a small filled one
    for k, (lab, val) in reversed(list(enumerate(paper_energy.items()))):
        a.plot([energy_t_s], [val], marker="*" if k == 0 else "o", ms=9 if k == 0 else 15, ls="none",
               color="k", mfc="gold" if k == 0 else "none", mew=1.2, zorder=5 + (k == 0),
               label=f"{lab} = {val:.4g} at t = {energy_t_s:g} s")
    if paper_energy:
        a.axvline(energy_t_s, color="0.5", lw=0.8, ls=":")
    a.set_ylabel(r"energy $\int_0^t \|u\|^2\,dt$")
    a.grid(True, which="major", alpha=0.3)
    if paper_energy:
        a.legend(loc="lower right", fontsize="small")
    for a in axs:
        a.set_xlabel("time t (s)")
        a.xaxis.set_tick_params(labelbottom=True)
        if time_range is not None:
            a.set_xlim(*time_range)
    axs[0].legend(loc="upper right", fontsize="small")
    fig.suptitle(comparison_title(results), fontsize="medium")
    return fig


def comparison_title(results: Results) -> str:
    """The title of a figure of several runs: their names, then what they fly (one line per
    distinct set-up, :func:`~stratotrack.plot.common.setups_caption`)."""
    items = case_items(results)
    names = ", ".join(n for n, _ in items) or "no runs"
    return f"{names}\n{setups_caption(dict(items))}" if items else names


def _is_paper_setup(s) -> bool:
    """Whether a scenario flies the paper's set-up (helix, Table 1 airship, initial state,
    ideal actuators, still air): where the paper's energy figures mean something."""
    from ..config.scenario import AirshipParams, InitialState
    from ..config.trajectories import Helix

    return (s is not None and s.trajectory == Helix() and s.plant == AirshipParams() and s.initial == InitialState()
            and getattr(s, "actuators", None) is None and getattr(s, "wind", None) is None)


def plot_actuators(res: "SimulationResult", ax=None, time_range=None):
    """Remark 3 actuator outputs: thrusts F_1, F_2 (N, log scale), vectoring angles mu_1,
    mu_2 (deg, wrapped into (-180, 180], the line broken where it wraps; ``res.actuators``
    holds them unwrapped, see :mod:`stratotrack.plot.angles`) and |rudder/elevator
    deflections| delta_R, delta_E (rad, log scale). ``ax``: 3 Axes or None."""
    res = thin(res)
    fig, axs = new_axes(ax, 3, 1, (8, 7))
    act = res.actuators
    for j in (0, 1):
        axs[0].semilogy(res.t, positive(act[:, j]), lw=1.2, label=_ACT_TEX[j])
    axs[0].set_ylabel("thrust (N)")
    for j in (2, 3):
        axs[1].plot(*wrapped_degrees_for_plot(res.t, act[:, j]), lw=1.2, label=_ACT_TEX[j])
    axs[1].set_ylabel("vectoring angle (deg)")
    for j in (4, 5):
        axs[2].semilogy(res.t, positive(act[:, j]), lw=1.2, label=f"|{_ACT_TEX[j]}|")
    axs[2].set_ylabel("|deflection| (rad)")
    axs[2].set_xlabel("time t (s)")
    for a in axs:
        mark_stop(a, res)
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize="small")
        if time_range is not None:
            a.set_xlim(*time_range)
    fig.suptitle(f"Actuator outputs (Remark 3)\n{_title(res)}", fontsize="medium")
    return fig


def plot_overview(res: "SimulationResult", fig=None, time_range=None):
    """``res.plot()``: 3-D path, position / attitude error norms and velocity error norms
    (log), estimates relative to the true values, ``|u|`` with the thrusts, and the signed
    position errors. ``fig``: an empty Figure to draw in, or None."""
    plt = pyplot()
    if fig is None:
        fig = plt.figure(figsize=(14, 8), layout="constrained")
    res = thin(res)
    gs = fig.add_gridspec(2, 3, width_ratios=(1.15, 1.0, 1.0))
    ax3 = fig.add_subplot(gs[0, 0], projection="3d")
    plot_path_3d(res, ax=ax3)
    ax3.set_title("3-D path", fontsize="medium")
    ax3.set_zlabel("altitude $h$ (m)", labelpad=12)
    ax3.set_box_aspect(None, zoom=0.82)  # room for the axis labels inside the panel
    ax3.legend(loc="upper left", fontsize="x-small")
    a = fig.add_subplot(gs[0, 1])
    a.semilogy(res.t, positive(np.linalg.norm(res.z1[:, 3:], axis=1)), label=r"$\|z_{1,xyz}\|$ (m)")
    a.semilogy(res.t, positive(np.max(np.abs(res.z1[:, :3]), axis=1)), label=r"$\max|z_{1,\phi\theta\psi}|$ (rad)")
    a.set_ylabel("tracking error (m, rad)")
    a.set_title("tracking errors", fontsize="medium")
    b = fig.add_subplot(gs[0, 2])
    dv = res.y - res.y_ref
    b.semilogy(res.t, positive(np.linalg.norm(dv[:, 3:], axis=1)), label=r"$\|v - v_c\|$ (m/s)")
    b.semilogy(res.t, positive(np.linalg.norm(dv[:, :3], axis=1)), label=r"$\|\omega - \omega_c\|$ (rad/s)")
    b.set_ylabel("velocity error (m/s, rad/s)")
    b.set_title("velocity errors", fontsize="medium")
    e = fig.add_subplot(gs[1, 0])
    for j, tex in enumerate(_POS_TEX):
        e.plot(res.t, res.z1[:, 3 + j], label=f"{tex} error (m)")
    e.axhline(0.0, color="0.6", lw=0.6)
    e.set_ylabel("position error (m)")
    e.set_title("position errors", fontsize="medium")
    c = fig.add_subplot(gs[1, 1])
    true = res.theta_true
    zero = []
    for i in range(8):
        if true[i] != 0.0:
            c.plot(res.t, res.theta_est[:, i] / true[i], lw=1.0, label=THETA_TEX[i])
        else:  # no ratio to a true value of 0 (theta_7 = m x_g with x_g = 0)
            zero.append(THETA_TEX[i])
    c.axhline(1.0, color="k", ls="--", lw=1.0, label="true")
    if zero:
        c.text(0.01, 0.02, f"true value 0, not shown: {', '.join(zero)}", transform=c.transAxes,
               fontsize="x-small", va="bottom")
    c.set_ylabel("estimate / true value (-)")
    c.set_title("parameter estimates", fontsize="medium")
    d = fig.add_subplot(gs[1, 2])
    d.semilogy(res.t, positive(np.linalg.norm(res.u, axis=1)), label=r"$\|u\|$")
    act = res.actuators
    d.semilogy(res.t, positive(act[:, 0]), lw=0.9, label="$F_1$ (N)")
    d.semilogy(res.t, positive(act[:, 1]), lw=0.9, label="$F_2$ (N)")
    d.set_ylabel("actuator vector, thrust (N)")
    d.set_title("control effort", fontsize="medium")
    for ax_ in (a, b, c, d, e):
        ax_.set_xlabel("time t (s)")
        ax_.grid(True, which="major", alpha=0.3)
        ax_.legend(loc="upper right", fontsize="x-small", ncol=3 if ax_ is c else 1)
        mark_stop(ax_, res)
        if time_range is not None:
            ax_.set_xlim(*time_range)
    fig.suptitle(_title(res), fontsize="medium")
    return fig
