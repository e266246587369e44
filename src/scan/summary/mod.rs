//! The scan's `summary.json`: its types (`json.rs`) and their building from the lines, legs
//! and stitched ticks in named steps, with the printed summary (`build.rs`); its verdict, the
//! report's banner (`verdict.rs`).

pub(crate) mod build;
pub mod json;
pub(crate) mod verdict;

pub use json::*;
