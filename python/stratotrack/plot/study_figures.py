"""Plots of study datasets (matplotlib). Every helper takes ``ax=None`` (a new figure) or an
axes to draw into, and returns the :class:`~matplotlib.figure.Figure`.

* :func:`plot_heatmap`: one metric over a 2-D sweep (failed runs hatched);
* :func:`plot_histogram`: the distribution of a metric over the successful runs of a
  Monte-Carlo study, with the success rate in the title;
* :func:`plot_status`: how many runs ended in each status;
* :func:`plot_study`: the usual set for a dataset (what ``stratotrack study`` writes).
"""

from __future__ import annotations

from typing import Dict, Optional, Sequence

import numpy as np

__all__ = ["plot_heatmap", "plot_histogram", "plot_status", "plot_study", "DEFAULT_METRICS"]

DEFAULT_METRICS = ("final_position_error_m", "final_attitude_error_rad", "band_entry_time_s", "energy_u")


def _axes(ax):
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(6.0, 4.5), constrained_layout=True)
        return fig, ax
    return ax.figure, ax


def _run_dims(ds):
    return tuple(d for d in ds["status"].dims)


def _label(ds, name: str) -> str:
    units = ds[name].attrs.get("units") if name in ds.variables else None
    return f"{name} ({units})" if units else name


def plot_heatmap(ds, metric: str = "final_position_error_m", x: Optional[str] = None, y: Optional[str] = None,
                 ax=None, log: bool = False, cmap: str = "viridis"):
    """``metric`` over a 2-D sweep, ``x`` and ``y`` the swept paths (default: the second and
    the first dimension). Cells of runs that failed are hatched and labelled by status."""
    dims = _run_dims(ds)
    if len(dims) != 2:
        raise ValueError(f"plot_heatmap needs a 2-D sweep, got dimensions {dims}")
    if metric not in ds:
        raise ValueError(f"invalid metric = {metric!r}: not in the dataset ({', '.join(ds.data_vars)})")
    y = y or dims[0]
    x = x or dims[1]
    if {x, y} != set(dims):
        raise ValueError(f"x, y = {x!r}, {y!r} must be the dataset's dimensions {dims}")
    from matplotlib.colors import LogNorm

    da = ds[metric].transpose(y, x)
    ok = ds["success"].transpose(y, x).values
    vals = np.where(ok, da.values, np.nan)
    fig, ax = _axes(ax)
    finite = vals[np.isfinite(vals) & (vals > 0)] if log else vals[np.isfinite(vals)]
    norm = LogNorm(vmin=finite.min(), vmax=finite.max()) if log and finite.size else None
    img = ax.imshow(vals, origin="lower", aspect="auto", cmap=cmap, norm=norm,
                    extent=(-0.5, vals.shape[1] - 0.5, -0.5, vals.shape[0] - 0.5))
    ax.set_xticks(range(len(ds[x])), [f"{v:g}" if isinstance(v, float) else str(v) for v in ds[x].values],
                  rotation=45 if len(ds[x]) > 6 else 0)
    ax.set_yticks(range(len(ds[y])), [f"{v:g}" if isinstance(v, float) else str(v) for v in ds[y].values])
    status = ds["status"].transpose(y, x).values
    for i, j in zip(*np.nonzero(~ok)):
        ax.add_patch(__import__("matplotlib.patches", fromlist=["Rectangle"]).Rectangle(
            (j - 0.5, i - 0.5), 1, 1, fill=False, hatch="xx", edgecolor="0.4", lw=0))
        ax.text(j, i, str(status[i, j]).replace("Error", ""), ha="center", va="center", fontsize=7, color="0.2")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(metric)
    fig.colorbar(img, ax=ax, label=_label(ds, metric))
    return fig


def plot_histogram(ds, metric: str = "final_position_error_m", ax=None, bins: int = 30, log: bool = False):
    """Histogram of ``metric`` over the successful runs (all dimensions pooled); the title
    gives the success rate."""
    if metric not in ds:
        raise ValueError(f"invalid metric = {metric!r}: not in the dataset ({', '.join(ds.data_vars)})")
    ok = ds["success"].values.ravel()
    v = ds[metric].values.reshape(ok.size, -1)[ok].ravel()
    v = v[np.isfinite(v)]
    fig, ax = _axes(ax)
    lo, hi = (float(v.min()), float(v.max())) if v.size else (0.0, 0.0)
    if v.size and hi - lo <= 1e-9 * max(abs(lo), abs(hi), 1e-300):
        # a constant metric (every run at a limit, say): one bin around the value, and a note
        # (numpy cannot cut a range narrower than float spacing into bins)
        half = max(abs(lo) * 1e-3, 1e-12)
        ax.hist(v, bins=1, range=(lo - half, hi + half), color="C0", alpha=0.85)
        ax.text(0.5, 0.95, f"every run: {lo:.6g} (one bin)", transform=ax.transAxes, ha="center", va="top",
                fontsize="small")
    elif v.size:
        edges = np.geomspace(v[v > 0].min(), hi, bins + 1) if log and np.any(v > 0) and v[v > 0].min() < hi else bins
        try:
            ax.hist(v, bins=edges, color="C0", alpha=0.85)
        except ValueError:  # a range too narrow for ``bins`` bins
            ax.hist(v, bins=1, color="C0", alpha=0.85)
        if log and not isinstance(edges, int):
            ax.set_xscale("log")
    ax.set_xlabel(_label(ds, metric))
    ax.set_ylabel("runs")
    ax.set_title(f"{metric}: {ok.sum()}/{ok.size} runs succeeded ({100.0 * ok.mean():.1f} %)")
    return fig


def plot_status(ds, ax=None):
    """Bar chart of the number of runs in each status."""
    status = ds["status"].values.ravel()
    names, counts = np.unique(status.astype(str), return_counts=True)
    fig, ax = _axes(ax)
    colors = ["C2" if n == "ok" else "C3" for n in names]
    ax.bar(range(len(names)), counts, color=colors)
    ax.set_xticks(range(len(names)), list(names))
    ax.set_ylabel("runs")
    ax.set_title(f"status of {status.size} runs")
    return fig


def plot_study(ds, metrics: Sequence[str] = DEFAULT_METRICS) -> Dict[str, object]:
    """The usual figures of a study: a heat map per metric for a 2-D sweep, a histogram per
    metric otherwise, and the status counts. Returns ``{name: Figure}``."""
    figs: Dict[str, object] = {"status": plot_status(ds)}
    two_d = len(_run_dims(ds)) == 2
    for m in metrics:
        if m not in ds:
            continue
        figs[m] = plot_heatmap(ds, m) if two_d else plot_histogram(ds, m)
    return figs
