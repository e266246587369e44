//! `lieplan.so3`: exp, log, distance, Euler angles and interpolation over batches of poses,
//! each pose computed by the library's own function (`lieplan::so3`, `lieplan::testing::orientation`).

use nalgebra::{Matrix3, Rotation3, Vector3};
use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rayon::prelude::*;

use lieplan::so3::{self, So3Error};
use lieplan::{testing::tol, Method};

use crate::{detached, Refusal};

/// Poses per rayon task: batches longer than one block are split over rayon's threads, a
/// block at a time (each block a plain loop); shorter ones stay on the calling thread.
const BLOCK: usize = 4096;

/// Applies `f` to every pose of `input` (`I` floats each), writing `O` floats each into `out`.
/// The first pose refused (by index, whatever the threads did) names the error.
fn batch<const I: usize, const O: usize>(
    input: &[f64],
    out: &mut [f64],
    f: impl Fn(&[f64; I]) -> Result<[f64; O], So3Error> + Sync,
) -> Result<(), (usize, So3Error)> {
    // poses first..: a plain loop over one block
    let block = |first: usize, x: &[f64], y: &mut [f64]| -> Result<(), (usize, So3Error)> {
        for (i, (x, y)) in x.chunks_exact(I).zip(y.chunks_exact_mut(O)).enumerate() {
            let x: &[f64; I] = x
                .try_into()
                .map_err(|_| (first + i, So3Error::NonFiniteInput { what: "pose" }))?;
            y.copy_from_slice(&f(x).map_err(|e| (first + i, e))?);
        }
        Ok(())
    };
    if input.len() / I <= BLOCK {
        return block(0, input, out);
    }
    let parallel = input
        .par_chunks(I * BLOCK)
        .zip(out.par_chunks_mut(O * BLOCK))
        .enumerate()
        .try_for_each(|(b, (x, y))| block(b * BLOCK, x, y));
    if parallel.is_err() {
        // report the first refused pose, not whichever thread failed first
        for (b, (x, y)) in input
            .chunks(I * BLOCK)
            .zip(out.chunks_mut(O * BLOCK))
            .enumerate()
        {
            block(b * BLOCK, x, y)?;
        }
    }
    Ok(())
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

/// Fills a new array of shape `lead + tail` by `fill` with the GIL released. The array is
/// numpy's own allocation: numpy asks for huge pages on large arrays, which makes the first
/// touch of 10^6 matrices several times cheaper than a Vec's fresh pages.
fn filled<'py>(
    py: Python<'py>,
    mut shape: Vec<usize>,
    tail: &[usize],
    fill: impl FnOnce(&mut [f64]) -> Result<(), Refusal> + Send,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    shape.extend_from_slice(tail);
    let array = PyArrayDyn::<f64>::zeros(py, shape, false);
    {
        let mut rw = array.readwrite();
        let out = rw
            .as_slice_mut()
            .map_err(|e| crate::Error::new_err(e.to_string()))?;
        detached(py, || fill(out))?;
    }
    Ok(array)
}

/// The array `a` of poses of shape (…, *tail_in) mapped pose by pose through `f` into a new
/// array of shape (…, *tail_out): the one path of exp, log, distance and the Euler maps
/// (shape checks, the GIL released, rayon blocks, the first refusal named by its index).
fn map_poses<'py, const I: usize, const O: usize>(
    py: Python<'py>,
    a: &PyReadonlyArrayDyn<'py, f64>,
    tail_in: &[usize],
    tail_out: &[usize],
    name: &str,
    f: impl Fn(&[f64; I]) -> Result<[f64; O], So3Error> + Sync + Send,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (lead, data) = poses(a, tail_in, name)?;
    let single = lead.is_empty();
    filled(py, lead, tail_out, |out| {
        batch::<I, O>(data, out, f).map_err(refused(single, name))
    })
}

#[pyfunction]
fn exp<'py>(
    py: Python<'py>,
    omega: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    map_poses::<3, 9>(py, &omega, &[3], &[3, 3], "omega", |w| {
        finite(w, "rotation vector")?;
        Ok(rows(&so3::exp(&Vector3::from(*w))))
    })
}

#[pyfunction]
fn log<'py>(
    py: Python<'py>,
    r: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    map_poses::<9, 3>(py, &r, &[3, 3], &[3], "R", |m| {
        Ok(so3::log(&rotation(m)?).into())
    })
}

/// Both matrices of a pair side by side: (R1 row by row, R2 row by row).
#[pyfunction]
fn distance<'py>(
    py: Python<'py>,
    pairs: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    map_poses::<18, 1>(py, &pairs, &[2, 3, 3], &[], "R1, R2", |p| {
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
}

#[pyfunction]
fn from_euler_xyz<'py>(
    py: Python<'py>,
    angles: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    map_poses::<3, 9>(py, &angles, &[3], &[3, 3], "angles_rad", |a| {
        finite(a, "Euler angles")?;
        Ok(rows(&so3::from_euler_xyz(a[0], a[1], a[2])))
    })
}

#[pyfunction]
fn to_euler_xyz<'py>(
    py: Python<'py>,
    r: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    map_poses::<9, 3>(py, &r, &[3, 3], &[3], "R", |m| {
        let (a, b, c) = so3::to_euler_xyz(&rotation(m)?);
        Ok([a, b, c])
    })
}

#[pyfunction]
fn interpolate<'py>(
    py: Python<'py>,
    r0: PyReadonlyArrayDyn<'py, f64>,
    rn: PyReadonlyArrayDyn<'py, f64>,
    l: PyReadonlyArrayDyn<'py, f64>,
    method: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let method: Method =
        method
            .parse()
            .map_err(|e: lieplan::testing::orientation::UnknownMethod| {
                crate::Error::new_err(e.to_string())
            })?;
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
    let interpolator = method.interpolator(&start, &stop);
    filled(py, lead, &[3, 3], |out| {
        batch::<1, 9>(data, out, |l| {
            finite(l, "l")?;
            Ok(rows(&interpolator.pose(l[0])))
        })
        .map_err(refused(false, "l"))
    })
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
