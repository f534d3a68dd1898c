//! The closed loop's right-hand side at one time and state, in the documented layout
//! ([`layout`], docs/model.md section 1.1): what the step loop integrates, as a function, for
//! linearisation and tests (Python `stratotrack.model.closed_loop_rhs`).
//!
//! The state comes in the documented layout (80 numbers for the adaptive loop, `Yf` as a full
//! 6x8 matrix); the integrated state is gathered from it by [`ClosedLoop::full_index`], and the
//! derivative is scattered back (the 12 structurally zero entries of `Yf` have derivative 0
//! and must be 0). The stage context is the reference at `t` (its heading on the 2 pi branch
//! nearest `psi_hint_rad`) and the environment's time part evaluated exactly at `t`
//! ([`crate::environment::Environment::stage_at`]).

use nalgebra::SVector;

use super::{layout, ClosedLoop, Simulator, StageCtx};
use crate::environment::Environment;
use crate::error::SimError;
use crate::reference::ReferenceGenerator;
use crate::simd::isa::Baseline;

/// `d state / dt` of loop `l` at time `t_s` and `state` (documented layout, `n_full` numbers).
pub(crate) fn rhs_full<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    refgen: &ReferenceGenerator,
    n_full: usize,
    t_s: f64,
    psi_hint_rad: f64,
    state: &[f64],
) -> Result<Vec<f64>, SimError> {
    if state.len() != n_full {
        return Err(SimError::config(
            "state",
            format!("{} numbers", state.len()),
            format!("must have the loop's {n_full} states (documented layout)"),
        ));
    }
    let mut s = SVector::<f64, N>::zeros();
    let mut used = vec![false; n_full];
    for i in 0..N {
        let k = l.full_index(i);
        s[i] = state[k];
        used[k] = true;
    }
    if let Some(k) = (0..n_full).find(|&k| !used[k] && state[k] != 0.0) {
        return Err(SimError::config(
            format!("state[{k}]"),
            state[k],
            "is a structurally zero entry of Yf (docs/model.md section 1.1) and must be 0",
        ));
    }
    let c = StageCtx {
        t_s,
        xref: refgen.eval_x(t_s, psi_hint_rad)?,
        env: l.environment().stage_at(t_s),
    };
    let mut ds = SVector::<f64, N>::zeros();
    l.rhs::<Baseline>(&c, &s, &mut ds)?;
    let mut out = vec![0.0; n_full];
    for i in 0..N {
        out[l.full_index(i)] = ds[i];
    }
    Ok(out)
}

impl Simulator {
    /// The closed loop's `d state / dt` at time `t_s` and `state` in the documented layout
    /// ([`Simulator::n_states`] numbers, as [`Simulator::trajectory_states`] gives them), the
    /// reference heading on the 2 pi branch nearest `psi_hint_rad` (`None`: the plant's
    /// heading `state[2]`). The derivative of a run's state is this at its time and state up
    /// to the branch of the reference heading, which the run keeps continuous.
    pub fn closed_loop_rhs(
        &self,
        t_s: f64,
        state: &[f64],
        psi_hint_rad: Option<f64>,
    ) -> Result<Vec<f64>, SimError> {
        if !t_s.is_finite() {
            return Err(SimError::config("t", t_s, "must be finite"));
        }
        let hint = match psi_hint_rad {
            Some(h) if !h.is_finite() => {
                return Err(SimError::config("psi_c_near", h, "must be finite"))
            }
            Some(h) => h,
            None => state.get(layout::PSI).copied().unwrap_or(0.0),
        };
        self.kind.rhs(&self.refgen, t_s, hint, state)
    }
}
