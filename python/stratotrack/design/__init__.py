"""Model-based controller design on the linearised plant (docs/model.md section 18)."""

from .lqr import E_MAX, S_MAX, LqrDesign, lqr_design, lqr_synthesis

__all__ = ["lqr_design", "lqr_synthesis", "LqrDesign", "E_MAX", "S_MAX"]
