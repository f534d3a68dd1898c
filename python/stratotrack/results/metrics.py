"""Metrics of a run's tracking errors: the position and attitude error norms and the time a
signal enters a band for good (the paper's settling measure, used by the paper's summary and by
the study metrics)."""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

__all__ = ["position_error", "attitude_error", "band_entry_time"]


def position_error(res: Any) -> np.ndarray:
    """Euclidean position error ``|z1[3:6]|`` (m), (n,)."""
    return np.linalg.norm(res.z1[:, 3:6], axis=1)


def attitude_error(res: Any) -> np.ndarray:
    """Largest attitude error ``max_i |z1[i]|``, i = phi, theta, psi (rad), (n,)."""
    return np.max(np.abs(res.z1[:, 0:3]), axis=1)


def band_entry_time(t: np.ndarray, err: np.ndarray, band: float) -> Optional[float]:
    """First recorded time after which ``err <= band`` holds at every later sample (up to the
    end); ``None`` if the last sample is outside the band (or not finite)."""
    inside = np.isfinite(err) & (err <= band)
    if inside.size == 0 or not inside[-1]:
        return None
    outside = np.flatnonzero(~inside)
    return float(t[0]) if outside.size == 0 else float(t[outside[-1] + 1])
