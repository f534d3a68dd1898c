"""The figure of a one-call comparison (:func:`stratotrack.compare`): every entry overlaid.

Six panels on a shared time axis (s): the position error ``|z1[3:6]|`` (m) and the largest
attitude error ``max |z1[0:3]|`` (rad) on log scales (docs/model.md section 5), the input
vector ``|u|`` (docs/model.md section 3.6), the largest thrust ``max(|F_1|, |F_2|)`` (N) and
the largest surface deflection ``max(|delta_R|, |delta_E|)`` (rad) applied (Remark 3, or the
physical actuators' outputs, section 10), and the cumulative control energy
``int_0^t |u|^2 dt`` (trapezoidal rule over the recorded samples, as
:meth:`~stratotrack.SimulationResult.energy`). A run that stopped early ends with an ``x``.
The title names the entries and says what they fly, never fixed text.
"""

from __future__ import annotations

from typing import Callable, List, Tuple

import numpy as np

from .common import Results, case_items, new_axes, positive, thin
from .figures import comparison_title

__all__ = ["plot_compare"]


def _energy(r) -> np.ndarray:
    p = np.einsum("ij,ij->i", r.u, r.u)
    return np.concatenate(([0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(r.t))))


_PANELS: List[Tuple[Callable, str]] = [
    (lambda r: np.linalg.norm(r.z1[:, 3:], axis=1), r"position error $\|z_{1,xyz}\|$ (m)"),
    (lambda r: np.max(np.abs(r.z1[:, :3]), axis=1), r"attitude error $\max|z_{1,\phi\theta\psi}|$ (rad)"),
    (lambda r: np.linalg.norm(r.u, axis=1), r"input vector $\|u\|$ (N, model units)"),
    (lambda r: np.max(np.abs(r.actuators[:, 0:2]), axis=1), r"thrust $\max(|F_1|, |F_2|)$ (N)"),
    (lambda r: np.max(np.abs(r.actuators[:, 4:6]), axis=1), r"deflection $\max(|\delta_R|, |\delta_E|)$ (rad)"),
    (_energy, r"energy $\int_0^t \|u\|^2\,dt$ (N$^2$ s)"),
]


def plot_compare(results: Results, ax=None, time_range=None, title: str = ""):
    """Every run of ``results`` (a mapping name -> result, or a sequence of results) overlaid
    in the six panels of this module. ``ax``: 6 Axes (2 x 3, row-major) or None. ``title``:
    the figure's title (default: :func:`~stratotrack.plot.figures.comparison_title`, the
    names and the set-ups they fly)."""
    items = [(n, thin(r)) for n, r in case_items(results)]
    if not items:
        raise ValueError("invalid results: nothing to compare")
    fig, axs = new_axes(ax, 2, 3, (14, 7.5))
    for a, (f, ylabel) in zip(axs, _PANELS):
        for i, (name, r) in enumerate(items):
            if not r.n:
                continue
            v = positive(f(r))
            label = name + ("" if r.success else f" (stopped at {r.t[-1]:.3g} s)")
            a.semilogy(r.t, v, color=f"C{i % 10}", lw=1.3, label=label)
            if not r.success:
                a.plot(r.t[-1], v[-1], marker="x", ms=9, mew=2, color=f"C{i % 10}", ls="none")
        a.set_ylabel(ylabel)
        a.grid(True, which="major", alpha=0.3)
    for a in axs:
        a.set_xlabel("time t (s)")
        a.xaxis.set_tick_params(labelbottom=True)
        if time_range is not None:
            a.set_xlim(*time_range)
    axs[0].legend(loc="upper right", fontsize="small")
    fig.suptitle(title or comparison_title(dict(items)), fontsize="medium")
    return fig
