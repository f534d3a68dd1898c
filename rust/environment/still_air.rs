//! Still air (the paper's): no wind; the plant of docs/model.md section 3 as it is.

use super::Environment;
use crate::dynamics::rows::Rows;
use crate::dynamics::Plant;
use crate::error::SimError;
use crate::kinematics::Kinematics;
use crate::simd::Lane4;
use crate::Vec6;

/// Still air: no wind.
#[derive(Debug, Clone, Copy, Default)]
pub struct StillAir;

impl Environment for StillAir {
    type Stage = ();
    type Stepper = ();
    type Local = ();

    #[inline(always)]
    fn stage_at(&self, _t_s: f64) {}

    fn stepper(&self, _dt_s: f64) -> Result<(), SimError> {
        Ok(())
    }

    #[inline(always)]
    fn advance(&self, _st: &mut (), _k: usize) -> ((), ()) {
        ((), ())
    }

    fn seek(&self, _dt_s: f64, k: usize) -> Result<((), Option<()>), SimError> {
        Ok(((), (k > 0).then_some(())))
    }

    #[inline(always)]
    fn ground_velocity(&self, _: &(), _x: &Vec6, y_air: &Vec6, _kin: &Kinematics) -> (Vec6, ()) {
        (*y_air, ())
    }

    #[inline(always)]
    fn plant_ydot<V: Lane4>(
        &self,
        plant: &Plant,
        _local: &(),
        _kin: &Kinematics,
        t_rows: &Rows<V>,
        _y_air: &Vec6,
        _xdot: &Vec6,
        wrench: &Vec6,
    ) -> Vec6 {
        plant.ydot(t_rows, wrench)
    }
}
