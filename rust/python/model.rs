//! `stratotrack._core.model_*`: the airship model's pieces as functions of an airship parameter
//! dict (`AirshipParams.to_config()`), for `stratotrack.model`. Every value is the core's own
//! (`crate::dynamics`, `crate::environment::plant_rhs`, `crate::simulator::Simulator::
//! closed_loop_rhs`): no second implementation.
//!
//! Batches: every array argument has the shape of one value (`(6,)`, `(3,)`, a scalar `Q`) or
//! a leading batch axis (`(n, 6)`, `(n,)`); the batched arguments of one call share `n` and a
//! single value is used for every row. The outputs have the leading axis when any input has
//! it. Rows are computed one by one with the same code as a single call (bit for bit), with the
//! GIL released. Bad shapes and mismatched batch sizes are `ConfigurationError`s naming the
//! argument and its shape; the parameter dict is parsed (and validated) once per call.

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::errors::{internal, panic_text, to_pyerr};
use super::simulator::PySimulator;
use crate::dynamics::{self, AirData, Plant};
use crate::environment::{plant_rhs, Environment, StillAir, Wind};
use crate::error::SimError;
use crate::kinematics::Trig;
use crate::params::AirshipParams;
use crate::{Vec3, Vec6};

pub(super) type Array<'py> = Bound<'py, PyArrayDyn<f64>>;

/// A shape as Python writes it: `()`, `(5,)`, `(2, 3)`.
fn py_shape(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(|n| n.to_string()).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// One array argument: its rows (each `width` numbers) and whether it had a batch axis.
pub(super) struct Arg {
    data: Vec<f64>,
    width: usize,
    n: Option<usize>,
}

impl Arg {
    /// Rows of `width` numbers: shape `(width,)` or `(n, width)` (`width = 0`: a scalar, shape
    /// `()` or `(n,)`).
    pub(super) fn new(
        a: &PyReadonlyArrayDyn<'_, f64>,
        name: &str,
        width: usize,
    ) -> Result<Arg, SimError> {
        let shape = a.shape();
        let one: &[usize] = if width == 0 { &[] } else { &[width] };
        let n = if shape == one {
            None
        } else if shape.len() == one.len() + 1 && &shape[1..] == one {
            Some(shape[0])
        } else {
            let (single, batch) = if width == 0 {
                ("()".to_string(), "(n,)".to_string())
            } else {
                (format!("({width},)"), format!("(n, {width})"))
            };
            return Err(SimError::config(
                name,
                format!("shape {}", py_shape(shape)),
                format!("must have shape {single} or {batch}"),
            ));
        };
        Ok(Arg {
            data: a.as_array().iter().copied().collect(),
            width: width.max(1),
            n,
        })
    }

    fn row(&self, i: usize) -> &[f64] {
        let i = if self.n.is_some() { i } else { 0 };
        &self.data[i * self.width..(i + 1) * self.width]
    }

    pub(super) fn vec6(&self, i: usize) -> Vec6 {
        Vec6::from_column_slice(self.row(i))
    }
}

/// The common batch size of `args` (`None`: no batch axis); batched arguments must agree.
pub(super) fn batch_size(args: &[(&str, &Arg)]) -> Result<Option<usize>, SimError> {
    let mut out: Option<(&str, usize)> = None;
    for (name, a) in args {
        if let Some(n) = a.n {
            match out {
                Some((first, m)) if m != n => {
                    return Err(SimError::config(
                        *name,
                        format!("batch of {n}"),
                        format!("must have the leading axis of {first} ({m} rows)"),
                    ))
                }
                _ => out = Some((name, n)),
            }
        }
    }
    Ok(out.map(|(_, n)| n))
}

/// A numpy array of `n` rows of shape `shape` (no leading axis when `n` is `None`).
pub(super) fn array<'py>(
    py: Python<'py>,
    v: Vec<f64>,
    n: Option<usize>,
    shape: &[usize],
) -> PyResult<Array<'py>> {
    let mut dims: Vec<usize> = n.into_iter().collect();
    dims.extend_from_slice(shape);
    PyArray1::from_vec(py, v).reshape(dims)
}

/// Run `f` without the GIL, core errors and panics as Python exceptions.
pub(super) fn detached<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, SimError> + Send,
) -> PyResult<T> {
    match py.detach(|| catch_unwind(AssertUnwindSafe(f))) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(to_pyerr(py, &e)),
        Err(p) => Err(internal(py, &panic_text(p.as_ref()))),
    }
}

/// Parse the parameter dict and the array arguments (with the GIL), core errors and panics as
/// Python exceptions.
pub(super) fn parsed<T>(py: Python<'_>, f: impl FnOnce() -> Result<T, SimError>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(to_pyerr(py, &e)),
        Err(p) => Err(internal(py, &panic_text(p.as_ref()))),
    }
}

pub(super) fn params(d: &Bound<'_, PyDict>) -> Result<AirshipParams, SimError> {
    super::config::airship(d, "p")
}

/// `n` rows of `f(i)` (each `width` numbers), flattened.
fn rows(n: Option<usize>, width: usize, mut f: impl FnMut(usize, &mut Vec<f64>)) -> Vec<f64> {
    let n = n.unwrap_or(1);
    let mut out = Vec::with_capacity(n * width);
    for i in 0..n {
        f(i, &mut out);
    }
    out
}

/// The mass matrix `M` (6, 6) of docs/model.md section 3.3.
#[pyfunction]
pub fn model_mass_matrix<'py>(
    py: Python<'py>,
    params_dict: &Bound<'py, PyDict>,
) -> PyResult<Array<'py>> {
    let p = parsed(py, || params(params_dict))?;
    let m = dynamics::mass_matrix(&p.theta());
    // row-major for numpy
    array(py, m.transpose().as_slice().to_vec(), None, &[6, 6])
}

/// `T(gamma, y) theta` (n, 6) and `T(gamma, y)` (n, 6, 8) of docs/model.md section 3.4.
#[pyfunction]
pub fn model_coriolis_gravity<'py>(
    py: Python<'py>,
    params_dict: &Bound<'py, PyDict>,
    gamma: PyReadonlyArrayDyn<'py, f64>,
    y: PyReadonlyArrayDyn<'py, f64>,
    munk: bool,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let (p, g, y) = parsed(py, || {
        Ok((
            params(params_dict)?,
            Arg::new(&gamma, "gamma", 3)?,
            Arg::new(&y, "y", 6)?,
        ))
    })?;
    let n = parsed(py, || batch_size(&[("gamma", &g), ("y", &y)]))?;
    let (tt, t) = detached(py, || {
        let th = p.theta();
        let mut mats = Vec::with_capacity(48 * n.unwrap_or(1));
        let tt = rows(n, 6, |i, out| {
            let gm = g.row(i);
            let trig = Trig::new(&Vec3::new(gm[0], gm[1], gm[2]));
            let t = dynamics::coriolis_gravity(&trig, &y.vec6(i), p.g_m_s2, munk);
            mats.extend_from_slice(t.transpose().as_slice());
            out.extend_from_slice((t * th).as_slice());
        });
        Ok((tt, mats))
    })?;
    Ok((array(py, tt, n, &[6])?, array(py, t, n, &[6, 8])?))
}

/// `N3` (n, 6) and `Q` (n,) of docs/model.md section 3.5 at the air-relative body velocity.
#[pyfunction]
pub fn model_aero<'py>(
    py: Python<'py>,
    params_dict: &Bound<'py, PyDict>,
    y_air: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let (p, y) = parsed(py, || {
        Ok((params(params_dict)?, Arg::new(&y_air, "y_air", 6)?))
    })?;
    let n = y.n;
    let (n3, q) = detached(py, || {
        let mut q = Vec::with_capacity(n.unwrap_or(1));
        let n3 = rows(n, 6, |i, out| {
            let ad = AirData::new(&y.vec6(i));
            q.push(ad.q_pa(p.rho_kg_m3));
            out.extend_from_slice(dynamics::aero_forces(&p, &ad).as_slice());
        });
        Ok((n3, q))
    })?;
    Ok((array(py, n3, n, &[6])?, array(py, q, n, &[])?))
}

/// The input matrix `B(Q)` (n, 6, 6) of docs/model.md section 3.6.
#[pyfunction]
pub fn model_input_matrix<'py>(
    py: Python<'py>,
    params_dict: &Bound<'py, PyDict>,
    q_pa: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Array<'py>> {
    let (p, q) = parsed(py, || Ok((params(params_dict)?, Arg::new(&q_pa, "Q", 0)?)))?;
    let out = detached(py, || {
        Ok(rows(q.n, 36, |i, out| {
            let b = dynamics::input_matrix(&p, q.row(i)[0]);
            out.extend_from_slice(b.transpose().as_slice());
        }))
    })?;
    array(py, out, q.n, &[6, 6])
}

/// The physical actuators `[F_1, F_2, mu_1, mu_2, delta_R, delta_E]` of input vectors `u`
/// (Remark 3, docs/model.md sections 3.6 and 10).
#[pyfunction]
pub fn model_u_to_actuators<'py>(
    py: Python<'py>,
    u: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Array<'py>> {
    let u = parsed(py, || Arg::new(&u, "u", 6))?;
    let out = detached(py, || {
        Ok(rows(u.n, 6, |i, out| {
            out.extend_from_slice(dynamics::actuators(&u.vec6(i)).as_slice())
        }))
    })?;
    array(py, out, u.n, &[6])
}

/// The input vectors `u(a)` of physical actuators `a` (docs/model.md section 10).
#[pyfunction]
pub fn model_actuators_to_u<'py>(
    py: Python<'py>,
    a: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Array<'py>> {
    let a = parsed(py, || Arg::new(&a, "a", 6))?;
    let out = detached(py, || {
        Ok(rows(a.n, 6, |i, out| {
            out.extend_from_slice(crate::actuation::input_of(&a.vec6(i)).as_slice())
        }))
    })?;
    array(py, out, a.n, &[6])
}

/// `(xdot, ydot)` of one environment for every row.
fn plant_rows<E: Environment>(
    plant: &Plant,
    env: &E,
    t_s: f64,
    n: Option<usize>,
    (x, y, u): (&Arg, &Arg, &Arg),
) -> (Vec<f64>, Vec<f64>) {
    let stage = env.stage_at(t_s);
    let mut ydot = Vec::with_capacity(6 * n.unwrap_or(1));
    let xdot = rows(n, 6, |i, out| {
        let (xd, yd) = plant_rhs::plant_rhs(plant, env, &stage, &x.vec6(i), &y.vec6(i), &u.vec6(i));
        out.extend_from_slice(xd.as_slice());
        ydot.extend_from_slice(yd.as_slice());
    });
    (xdot, ydot)
}

/// The parsed arguments of a plant function (`model_plant_rhs`, `model_jacobian`).
pub(super) struct PlantArgs {
    pub p: AirshipParams,
    pub x: Arg,
    pub y: Arg,
    pub u: Arg,
    pub w: Option<Wind>,
    /// The batch size (`None`: one value).
    pub n: Option<usize>,
}

/// Parse a plant function's parameters, `x`, `y`, `u` (6 each, batched alike), wind and time.
pub(super) fn plant_args(
    py: Python<'_>,
    params_dict: &Bound<'_, PyDict>,
    x: &PyReadonlyArrayDyn<'_, f64>,
    y: &PyReadonlyArrayDyn<'_, f64>,
    u: &PyReadonlyArrayDyn<'_, f64>,
    wind: Option<&Bound<'_, PyDict>>,
    t_s: f64,
) -> PyResult<PlantArgs> {
    let (p, x, y, u, w) = parsed(py, || {
        let p = params(params_dict)?;
        let args = (
            Arg::new(x, "x", 6)?,
            Arg::new(y, "y", 6)?,
            Arg::new(u, "u", 6)?,
        );
        if !t_s.is_finite() {
            return Err(SimError::config("t", t_s, "must be finite"));
        }
        let w = wind.map(|w| super::realism::wind(w)).transpose()?;
        Ok((p, args.0, args.1, args.2, w))
    })?;
    let n = parsed(py, || batch_size(&[("x", &x), ("y", &y), ("u", &u)]))?;
    Ok(PlantArgs { p, x, y, u, w, n })
}

/// The plant's `(xdot, ydot)` (docs/model.md sections 2, 3 and 11) at state `x`, body velocity
/// `y` (air-relative with a wind) and input `u`, in still air (`wind = None`) or in the wind of
/// a wind dict (`Wind.to_config()`) at time `t_s`.
#[pyfunction]
#[pyo3(signature = (params_dict, x, y, u, wind = None, t_s = 0.0, munk = false))]
#[allow(clippy::too_many_arguments)]
pub fn model_plant_rhs<'py>(
    py: Python<'py>,
    params_dict: &Bound<'py, PyDict>,
    x: PyReadonlyArrayDyn<'py, f64>,
    y: PyReadonlyArrayDyn<'py, f64>,
    u: PyReadonlyArrayDyn<'py, f64>,
    wind: Option<&Bound<'py, PyDict>>,
    t_s: f64,
    munk: bool,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let PlantArgs { p, x, y, u, w, n } = plant_args(py, params_dict, &x, &y, &u, wind, t_s)?;
    let (xdot, ydot) = detached(py, || {
        let plant = Plant::new(p, p, munk)?;
        let a = (&x, &y, &u);
        Ok(match &w {
            None => plant_rows(&plant, &StillAir, t_s, n, a),
            Some(w) => plant_rows(&plant, w, t_s, n, a),
        })
    })?;
    Ok((array(py, xdot, n, &[6])?, array(py, ydot, n, &[6])?))
}

/// The closed loop's `d state / dt` at time `t_s` and `state` (documented layout, shape
/// `(n_states,)` or `(n, n_states)`), the reference heading on the 2 pi branch nearest
/// `psi_c_near` (`None`: the plant's heading of each state).
#[pyfunction]
#[pyo3(signature = (sim, t_s, state, psi_c_near = None))]
pub fn model_closed_loop_rhs<'py>(
    py: Python<'py>,
    sim: &Bound<'py, PySimulator>,
    t_s: f64,
    state: PyReadonlyArrayDyn<'py, f64>,
    psi_c_near: Option<f64>,
) -> PyResult<Array<'py>> {
    let sim = &sim.get().inner;
    let width = sim.n_states();
    let s = parsed(py, || Arg::new(&state, "state", width))?;
    let out = detached(py, || {
        let mut out = Vec::with_capacity(width * s.n.unwrap_or(1));
        for i in 0..s.n.unwrap_or(1) {
            out.extend(sim.closed_loop_rhs(t_s, s.row(i), psi_c_near)?);
        }
        Ok(out)
    })?;
    array(py, out, s.n, &[width])
}

/// Add this file's functions to the extension module (called from its `init`).
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(model_mass_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(model_coriolis_gravity, m)?)?;
    m.add_function(wrap_pyfunction!(model_aero, m)?)?;
    m.add_function(wrap_pyfunction!(model_input_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(model_u_to_actuators, m)?)?;
    m.add_function(wrap_pyfunction!(model_actuators_to_u, m)?)?;
    m.add_function(wrap_pyfunction!(model_plant_rhs, m)?)?;
    m.add_function(wrap_pyfunction!(model_closed_loop_rhs, m)?)?;
    Ok(())
}
