//! Fixed-length arrays in configs, read strictly.
//!
//! serde reads a `[f64; 3]` as the first three values of a sequence and toml does not refuse
//! the rest, so `to_mm = [10, 0, 0, 99]` was accepted as `[10, 0, 0]` without a word (found by
//! fuzzing, tests/regressions.rs). These readers, used with `#[serde(deserialize_with)]`,
//! refuse any other length, naming the expected count; toml adds the file, line and column.

use serde::de::{Deserialize, Deserializer, Error, Expected};
use std::fmt;

struct Count(usize);

impl Expected for Count {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "exactly {} values", self.0)
    }
}

fn exact<T, E: Error, const N: usize>(v: Vec<T>) -> Result<[T; N], E> {
    let len = v.len();
    v.try_into().map_err(|_| E::invalid_length(len, &Count(N)))
}

/// `[T; N]`, refusing any other length.
pub fn array<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    exact(Vec::<T>::deserialize(d)?)
}

/// `Option<[T; N]>` (use with `#[serde(default)]`).
pub fn option_array<'de, D, T, const N: usize>(d: D) -> Result<Option<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    Option::<Vec<T>>::deserialize(d)?.map(exact).transpose()
}

/// `Option<[[T; C]; R]>` (use with `#[serde(default)]`).
pub fn option_matrix<'de, D, T, const R: usize, const C: usize>(
    d: D,
) -> Result<Option<[[T; C]; R]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    match Option::<Vec<Vec<T>>>::deserialize(d)? {
        None => Ok(None),
        Some(rows) => {
            let rows = rows
                .into_iter()
                .map(exact)
                .collect::<Result<Vec<[T; C]>, D::Error>>()?;
            exact(rows).map(Some)
        }
    }
}
