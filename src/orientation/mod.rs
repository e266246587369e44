//! Orientation methods: how the pose A_k at each detected point is obtained from the start and
//! end poses A_0, A_N and the path fraction l_k (eq. 21).
//!
//! File-name grammar: one file per method, named as the method (`lie_algebra.rs`,
//! `geodesic.rs`, `euler_xyz.rs`). Each method precomputes what its ticks share (logs, relative
//! rotation, end angles) once per plan in its constructor; [`Interpolator::pose`] is then one
//! closed-form evaluation per tick.

mod euler_xyz;
mod geodesic;
mod lie_algebra;

pub use euler_xyz::EulerXyz;
pub use geodesic::{slerp, Geodesic};
pub use lie_algebra::LieAlgebra;

use nalgebra::Rotation3;
use std::fmt;
use std::str::FromStr;

/// The three ways of interpolating orientation that the paper compares (section 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    /// Algorithm 1: linear interpolation of the principal logs, A_k = exp(U_k) (eqs. 22-24).
    LieAlgebra,
    /// The geodesic of eq. (14), A_k = A_0·exp(l_k·log(A_0ᵀA_N)); the same curve as quaternion
    /// slerp along the shorter arc.
    Geodesic,
    /// Linear interpolation of X-Y-Z Euler angles (eq. 18), end angles unwrapped to within π
    /// of the start's.
    EulerXyz,
}

impl Method {
    /// All methods, Algorithm 1 first.
    pub const ALL: [Method; 3] = [Method::LieAlgebra, Method::Geodesic, Method::EulerXyz];

    /// The name used in configs, on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Method::LieAlgebra => "lie-algebra",
            Method::Geodesic => "geodesic",
            Method::EulerXyz => "euler-xyz",
        }
    }

    /// Precomputes the method for one plan from A_0 to A_N.
    #[doc(hidden)]
    pub fn interpolator(self, start: &Rotation3<f64>, end: &Rotation3<f64>) -> Interpolator {
        match self {
            Method::LieAlgebra => Interpolator::LieAlgebra(LieAlgebra::new(start, end)),
            Method::Geodesic => Interpolator::Geodesic(Geodesic::new(start, end)),
            Method::EulerXyz => Interpolator::EulerXyz(EulerXyz::new(start, end)),
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for Method {
    /// As its [`name`](Method::name), the way configs and `summary.json` spell it.
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// The methods of one plan: the plan's own (whose poses the robot follows and
/// `trajectory.csv` holds) and the rivals planned on the same ticks and compared with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Methods {
    /// The plan's method.
    pub primary: Method,
    /// The rivals, in the order given, without repeats and without the primary.
    pub rivals: Vec<Method>,
}

impl Methods {
    /// `primary` and `rivals`, dropping repeats and the primary from the rivals.
    pub fn new(primary: Method, rivals: impl IntoIterator<Item = Method>) -> Methods {
        let mut kept = Vec::new();
        for m in rivals {
            if m != primary && !kept.contains(&m) {
                kept.push(m);
            }
        }
        Methods {
            primary,
            rivals: kept,
        }
    }

    /// The primary, then every rival: the order of files, analyses and report series.
    pub fn all(&self) -> impl Iterator<Item = Method> + '_ {
        std::iter::once(self.primary).chain(self.rivals.iter().copied())
    }

    /// How many methods are planned (1 + rivals).
    pub fn len(&self) -> usize {
        1 + self.rivals.len()
    }

    /// Never empty: the primary is always planned.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// `f` of each method, the primary's apart from the rivals'.
    pub fn each<T>(&self, mut f: impl FnMut(Method) -> T) -> PerMethod<T> {
        PerMethod {
            primary: f(self.primary),
            rivals: self.rivals.iter().map(|&m| f(m)).collect(),
        }
    }

    /// Whether `method` is planned: the primary or a rival.
    pub fn contains(&self, method: Method) -> bool {
        self.primary == method || self.rivals.contains(&method)
    }
}

/// One value per method of a plan ([`Methods`]): the primary's, and the rivals' in
/// [`Methods::rivals`] order. Where a list is needed (files, analyses, report series),
/// [`PerMethod::all`] gives the primary first.
#[derive(Debug, Clone, PartialEq)]
pub struct PerMethod<T> {
    /// The plan's own method's value.
    pub primary: T,
    /// Each rival's value, in the order of [`Methods::rivals`].
    pub rivals: Vec<T>,
}

impl<T> PerMethod<T> {
    /// The primary's value, then every rival's.
    pub fn all(&self) -> impl Iterator<Item = &T> + '_ {
        std::iter::once(&self.primary).chain(&self.rivals)
    }

    /// The values as a list, the primary's first.
    pub fn into_vec(self) -> Vec<T> {
        let mut all = Vec::with_capacity(self.len());
        all.push(self.primary);
        all.extend(self.rivals);
        all
    }

    /// `f` of each value, keeping which is the primary's.
    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> PerMethod<U> {
        PerMethod {
            primary: f(&self.primary),
            rivals: self.rivals.iter().map(f).collect(),
        }
    }

    /// How many values (1 + rivals).
    pub fn len(&self) -> usize {
        1 + self.rivals.len()
    }

    /// Never empty: the primary always has its value.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// An unknown method name.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown orientation method \"{0}\" (known: lie-algebra, geodesic, euler-xyz)")]
pub struct UnknownMethod(pub String);

impl FromStr for Method {
    type Err = UnknownMethod;
    fn from_str(s: &str) -> Result<Method, UnknownMethod> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownMethod(s.to_string()))
    }
}

/// A method prepared for one plan.
#[derive(Debug, Clone)]
pub enum Interpolator {
    /// Linear interpolation in so(3), the paper's method (Algorithm 1, eqs. 22-24).
    LieAlgebra(LieAlgebra),
    /// The geodesic A_0·exp(l·log(A_0ᵀA_N)) (eq. 14).
    Geodesic(Geodesic),
    /// Linear interpolation of X-Y-Z Euler angles, the classical rival of section 4.
    EulerXyz(EulerXyz),
}

impl Interpolator {
    /// A_k for the fraction l ∈ [0, 1]: A_0 at l = 0 and A_N at l = 1, to round-off.
    #[inline]
    pub fn pose(&self, l: f64) -> Rotation3<f64> {
        match self {
            Interpolator::LieAlgebra(m) => m.pose(l),
            Interpolator::Geodesic(m) => m.pose(l),
            Interpolator::EulerXyz(m) => m.pose(l),
        }
    }

    /// Which method this is.
    pub fn method(&self) -> Method {
        match self {
            Interpolator::LieAlgebra(_) => Method::LieAlgebra,
            Interpolator::Geodesic(_) => Method::Geodesic,
            Interpolator::EulerXyz(_) => Method::EulerXyz,
        }
    }
}
