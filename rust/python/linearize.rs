//! `stratotrack._core.model_jacobian`: the plant's exact Jacobians (`crate::linearize`, dual
//! numbers), vectorised like the other model functions of [`super::model`] (one value or a
//! leading batch axis per argument; bad shapes are `ConfigurationError`s naming the argument).

use numpy::PyReadonlyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::model::{array, detached, plant_args, Array, PlantArgs};
use crate::dynamics::Plant;
use crate::linearize::{plant_jacobian, GenericPlant};

/// `(f, A, B)` of the plant at `x`, `y` (air-relative with a wind) and `u`: `f = [xdot; ydot]`
/// (n, 12), `A = df/d[x; y]` (n, 12, 12), `B = df/du` (n, 12, 6), row-major, in still air
/// (`wind = None`) or in the wind of a wind dict (`Wind.to_config()`) at time `t_s`.
#[pyfunction]
#[pyo3(signature = (params_dict, x, y, u, wind = None, t_s = 0.0, munk = false))]
#[allow(clippy::too_many_arguments)]
pub fn model_jacobian<'py>(
    py: Python<'py>,
    params_dict: &Bound<'py, PyDict>,
    x: PyReadonlyArrayDyn<'py, f64>,
    y: PyReadonlyArrayDyn<'py, f64>,
    u: PyReadonlyArrayDyn<'py, f64>,
    wind: Option<&Bound<'py, PyDict>>,
    t_s: f64,
    munk: bool,
) -> PyResult<(Array<'py>, Array<'py>, Array<'py>)> {
    let PlantArgs { p, x, y, u, w, n } = plant_args(py, params_dict, &x, &y, &u, wind, t_s)?;
    let (f, a, b) = detached(py, || {
        let plant = Plant::new(p, p, munk)?;
        let g = GenericPlant::new(&plant, w.as_ref(), t_s);
        let rows = n.unwrap_or(1);
        let (mut f, mut a, mut b) = (
            Vec::with_capacity(12 * rows),
            Vec::with_capacity(144 * rows),
            Vec::with_capacity(72 * rows),
        );
        for i in 0..rows {
            let j = plant_jacobian(&g, &x.vec6(i), &y.vec6(i), &u.vec6(i));
            f.extend_from_slice(j.f.as_slice());
            // row-major for numpy
            a.extend_from_slice(j.a.transpose().as_slice());
            b.extend_from_slice(j.b.transpose().as_slice());
        }
        Ok((f, a, b))
    })?;
    Ok((
        array(py, f, n, &[12])?,
        array(py, a, n, &[12, 12])?,
        array(py, b, n, &[12, 6])?,
    ))
}

/// Add this file's functions to the extension module (called from its `init`).
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(model_jacobian, m)?)?;
    Ok(())
}
