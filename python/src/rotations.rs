//! `lieplan.so3`: exp, log, distance, Euler angles and interpolation over batches of poses,
//! each pose computed by the library's own function (`lieplan::so3`, `lieplan::plan`).

use nalgebra::{Matrix3, Rotation3, Vector3};
use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rayon::prelude::*;

use lieplan::so3::{self, So3Error};
use lieplan::{tol, Method};

use crate::{detached, Refusal};

/// Batches at least this long are split over rayon's threads; shorter ones stay on the
/// calling thread (the split costs more than it gains).
const PARALLEL_FROM: usize = 4096;

/// Applies `f` to every pose of `input` (`I` floats each), writing `O` floats each. The first
/// pose refused (by index, whatever the threads did) names the error.
fn batch<const I: usize, const O: usize>(
    input: &[f64],
    f: impl Fn(&[f64; I]) -> Result<[f64; O], So3Error> + Sync,
) -> Result<Vec<f64>, (usize, So3Error)> {
    let n = input.len() / I;
    let mut out = vec![0.0; n * O];
    let one = |(i, (x, y)): (usize, (&[f64], &mut [f64]))| -> Result<(), (usize, So3Error)> {
        let x: &[f64; I] = x
            .try_into()
            .map_err(|_| (i, So3Error::NonFiniteInput { what: "pose" }))?;
        y.copy_from_slice(&f(x).map_err(|e| (i, e))?);
        Ok(())
    };
    if n >= PARALLEL_FROM {
        let parallel = input
            .par_chunks_exact(I)
            .zip(out.par_chunks_exact_mut(O))
            .enumerate()
            .try_for_each(one);
        if parallel.is_err() {
            // report the first refused pose, not whichever thread failed first
            let mut scratch = vec![0.0; O];
            for (i, x) in input.chunks_exact(I).enumerate() {
                one((i, (x, &mut scratch)))?;
            }
        }
    } else {
        input
            .chunks_exact(I)
            .zip(out.chunks_exact_mut(O))
            .enumerate()
            .try_for_each(one)?;
    }
    Ok(out)
}

fn matrix(m: &[f64; 9]) -> Matrix3<f64> {
    Matrix3::new(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8])
}

/// A matrix given by the caller, checked and projected as the config's matrices are.
fn rotation(m: &[f64; 9]) -> Result<Rotation3<f64>, So3Error> {
    so3::try_from_matrix(&matrix(m), tol::USER_MATRIX_ORTHOGONALITY)
}

fn rows(r: &Rotation3<f64>) -> [f64; 9] {
    let m = r.matrix();
    [
        m[(0, 0)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 0)],
        m[(1, 1)],
        m[(1, 2)],
        m[(2, 0)],
        m[(2, 1)],
        m[(2, 2)],
    ]
}

fn finite<const N: usize>(x: &[f64; N], what: &'static str) -> Result<(), So3Error> {
    if x.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(So3Error::NonFiniteInput { what })
    }
}

/// The array's data with its last `tail` dimensions checked: (leading shape, data).
fn poses<'a>(
    a: &'a PyReadonlyArrayDyn<'_, f64>,
    tail: &[usize],
    name: &str,
) -> PyResult<(Vec<usize>, &'a [f64])> {
    let shape = a.shape();
    let lead = shape.len().checked_sub(tail.len());
    let ok = lead.is_some_and(|l| shape[l..] == *tail);
    let (Some(lead), true) = (lead, ok) else {
        return Err(crate::Error::new_err(format!(
            "{name} must have shape (...,{}), got {shape:?}",
            tail.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(",")
        )));
    };
    let data = a
        .as_slice()
        .map_err(|e| crate::Error::new_err(format!("{name}: {e}")))?;
    Ok((shape[..lead].to_vec(), data))
}

/// The refusal of pose `i` of a batch (no index for a single pose).
fn refused(single: bool, name: &str) -> impl Fn((usize, So3Error)) -> Refusal + '_ {
    move |(i, e)| {
        if single {
            e.to_string()
        } else {
            format!("{name}[{i}]: {e}")
        }
    }
}

fn array<'py>(
    py: Python<'py>,
    mut shape: Vec<usize>,
    tail: &[usize],
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    shape.extend_from_slice(tail);
    numpy::PyArray1::from_vec(py, data).reshape(shape)
}

#[pyfunction]
fn exp<'py>(
    py: Python<'py>,
    omega: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (lead, data) = poses(&omega, &[3], "omega")?;
    let single = lead.is_empty();
    let out = detached(py, || {
        batch::<3, 9>(data, |w| {
            finite(w, "rotation vector")?;
            Ok(rows(&so3::exp(&Vector3::from(*w))))
        })
        .map_err(refused(single, "omega"))
    })?;
    array(py, lead, &[3, 3], out)
}

#[pyfunction]
fn log<'py>(
    py: Python<'py>,
    r: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (lead, data) = poses(&r, &[3, 3], "R")?;
    let single = lead.is_empty();
    let out = detached(py, || {
        batch::<9, 3>(data, |m| Ok(so3::log(&rotation(m)?).into())).map_err(refused(single, "R"))
    })?;
    array(py, lead, &[3], out)
}

/// Both matrices of a pair side by side: (R1 row by row, R2 row by row).
#[pyfunction]
fn distance<'py>(
    py: Python<'py>,
    pairs: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (lead, data) = poses(&pairs, &[2, 3, 3], "R1, R2")?;
    let single = lead.is_empty();
    let out = detached(py, || {
        batch::<18, 1>(data, |p| {
            let (a, b) = p.split_at(9);
            let a = rotation(
                a.try_into()
                    .map_err(|_| So3Error::NonFiniteInput { what: "R1" })?,
            )?;
            let b = rotation(
                b.try_into()
                    .map_err(|_| So3Error::NonFiniteInput { what: "R2" })?,
            )?;
            Ok([so3::distance(&a, &b)])
        })
        .map_err(refused(single, "R1, R2"))
    })?;
    array(py, lead, &[], out)
}

#[pyfunction]
fn from_euler_xyz<'py>(
    py: Python<'py>,
    angles: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (lead, data) = poses(&angles, &[3], "angles_rad")?;
    let single = lead.is_empty();
    let out = detached(py, || {
        batch::<3, 9>(data, |a| {
            finite(a, "Euler angles")?;
            Ok(rows(&so3::from_euler_xyz(a[0], a[1], a[2])))
        })
        .map_err(refused(single, "angles_rad"))
    })?;
    array(py, lead, &[3, 3], out)
}

#[pyfunction]
fn to_euler_xyz<'py>(
    py: Python<'py>,
    r: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (lead, data) = poses(&r, &[3, 3], "R")?;
    let single = lead.is_empty();
    let out = detached(py, || {
        batch::<9, 3>(data, |m| {
            let (a, b, c) = so3::to_euler_xyz(&rotation(m)?);
            Ok([a, b, c])
        })
        .map_err(refused(single, "R"))
    })?;
    array(py, lead, &[3], out)
}

#[pyfunction]
fn interpolate<'py>(
    py: Python<'py>,
    r0: PyReadonlyArrayDyn<'py, f64>,
    rn: PyReadonlyArrayDyn<'py, f64>,
    l: PyReadonlyArrayDyn<'py, f64>,
    method: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let method: Method = method
        .parse()
        .map_err(|e: lieplan::plan::UnknownMethod| crate::Error::new_err(e.to_string()))?;
    let end = |a: &PyReadonlyArrayDyn<'py, f64>, name: &str| -> PyResult<Rotation3<f64>> {
        let (lead, data) = poses(a, &[3, 3], name)?;
        if !lead.is_empty() {
            return Err(crate::Error::new_err(format!(
                "{name} must be one matrix of shape (3,3)"
            )));
        }
        let m: &[f64; 9] = data
            .try_into()
            .map_err(|_| crate::Error::new_err(format!("{name} must have 9 entries")))?;
        rotation(m).map_err(|e| crate::Error::new_err(format!("{name}: {e}")))
    };
    let (start, stop) = (end(&r0, "R0")?, end(&rn, "RN")?);
    let (lead, data) = poses(&l, &[], "l")?;
    if lead.len() != 1 {
        return Err(crate::Error::new_err(format!(
            "l must have shape (n,), got {lead:?}"
        )));
    }
    let out = detached(py, || {
        let interpolator = method.interpolator(&start, &stop);
        batch::<1, 9>(data, |l| {
            finite(l, "l")?;
            Ok(rows(&interpolator.pose(l[0])))
        })
        .map_err(refused(false, "l"))
    })?;
    array(py, lead, &[3, 3], out)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(exp, m)?)?;
    m.add_function(wrap_pyfunction!(log, m)?)?;
    m.add_function(wrap_pyfunction!(distance, m)?)?;
    m.add_function(wrap_pyfunction!(from_euler_xyz, m)?)?;
    m.add_function(wrap_pyfunction!(to_euler_xyz, m)?)?;
    m.add_function(wrap_pyfunction!(interpolate, m)?)?;
    Ok(())
}
