"""Helpers shared by the figure modules: axes, case lists, thinning for drawing, the labels of theta.

The figures take results duck-typed (anything with the attributes of a
:class:`~stratotrack.SimulationResult`): the plot layer sits below the results layer, whose
``SimulationResult.plot()`` draws with it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, List, Mapping, Optional, Sequence, Tuple, Union, cast

import numpy as np

if TYPE_CHECKING:
    from ..results.result import SimulationResult

__all__ = ["THETA_UNITS", "THETA_TEX", "MAX_POINTS", "Results", "pyplot", "new_axes", "mark_stop", "case_items",
           "positive", "thin", "describe_setup", "setups_caption"]

#: Units of the eight entries of theta (docs/model.md section 3.2).
THETA_UNITS: Tuple[str, ...] = ("kg m²", "kg m²", "kg m²", "kg m²", "kg", "kg", "kg m", "kg m")
#: Mathtext names of the eight parameters (the paper's vartheta_1..8).
THETA_TEX: Tuple[str, ...] = tuple(rf"$\vartheta_{i + 1}$" for i in range(8))

Results = Union[Mapping[str, "SimulationResult"], Sequence["SimulationResult"]]


def pyplot():
    """matplotlib.pyplot, imported on first use."""
    import matplotlib.pyplot as plt

    return plt


def new_axes(ax, nrows: int, ncols: int, figsize, sharex: bool = True, **subplot_kw):
    """Return (fig, flat list of nrows*ncols axes), creating a figure when ``ax`` is None."""
    if ax is None:
        plt = pyplot()
        fig, axs = plt.subplots(nrows, ncols, figsize=figsize, sharex=sharex, squeeze=False,
                                layout="constrained", subplot_kw=subplot_kw or None)
        return fig, list(np.asarray(axs).ravel())
    axs = list(np.asarray(ax, dtype=object).ravel())
    if len(axs) != nrows * ncols:
        raise ValueError(f"invalid ax: expected {nrows * ncols} Axes, got {len(axs)}")
    return axs[0].figure, axs


def mark_stop(ax, res: "SimulationResult", y=None) -> None:
    """Mark where a failed run stopped."""
    if res.success or res.n == 0:
        return
    ax.axvline(res.t[-1], color="k", lw=0.8, ls="--", alpha=0.6)


def case_items(results: Union[Results, "SimulationResult"]) -> List[Tuple[str, "SimulationResult"]]:
    """``(name, result)`` pairs of one result, a mapping of them or a sequence of them."""
    if isinstance(results, Mapping):
        return list(results.items())
    if hasattr(results, "z1"):  # one result
        one = cast("SimulationResult", results)
        return [(one.name, one)]
    return [(r.name, r) for r in results]


#: Lines are drawn from at most about this many samples per run (every k-th sample plus the
#: last one), which keeps rendering fast; the data are not changed. ``None``: every sample.
MAX_POINTS: Optional[int] = 2500


def thin(res: "SimulationResult") -> "SimulationResult":
    """The run seen through every k-th sample (and the last), for drawing
    (:meth:`~stratotrack.SimulationResult.thinned` to :data:`MAX_POINTS`)."""
    return res if MAX_POINTS is None else res.thinned(MAX_POINTS)


def positive(a: np.ndarray) -> np.ndarray:
    """|a| with exact zeros replaced by NaN (they cannot be drawn on a log axis)."""
    a = np.abs(np.asarray(a, dtype=float))
    return np.where(a > 0, a, np.nan)


def _describe_path(traj) -> str:
    kind = getattr(traj, "kind", None)
    if kind == "helix":
        shape = "circle" if traj.climb_m_s == 0.0 else f"helix climbing {traj.climb_m_s:g} m/s"
        return f"{shape}, R = {traj.radius_m:g} m, {traj.rate_rad_s:g} rad/s"
    if kind == "line":
        speed = float(np.linalg.norm(traj.velocity_m_s))
        return f"line at {speed:g} m/s"
    if kind == "fourier":
        return f"Fourier path, {len(traj.terms)} terms"
    return str(kind or type(traj).__name__)


def describe_setup(scenario) -> str:
    """One line saying what a scenario flies (duck-typed): the reference path, the actuators
    and the air, e.g. ``"helix climbing 2 m/s, R = 500 m, 0.01 rad/s; ideal actuators; still
    air"``. Figure titles use it instead of fixed text."""
    if scenario is None:
        return "scenario unknown"
    parts = [_describe_path(scenario.trajectory)]
    parts.append("ideal actuators" if getattr(scenario, "actuators", None) is None else "physical actuators")
    wind = getattr(scenario, "wind", None)
    if wind is None:
        parts.append("still air")
    else:
        mean = float(np.linalg.norm(wind.mean_m_s))
        parts.append(f"wind {mean:.3g} m/s" + ("" if getattr(wind, "turbulence", None) is None else " + turbulence"))
    return "; ".join(parts)


def setups_caption(results) -> str:
    """The distinct :func:`describe_setup` lines of the runs' scenarios, joined by `` | ``
    (one line when every run flies the same set-up)."""
    seen: List[str] = []
    for _, r in case_items(results):
        d = describe_setup(getattr(r, "scenario", None))
        if d not in seen:
            seen.append(d)
    return " | ".join(seen)
