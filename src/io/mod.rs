//! Input and output: point files, the TOML config, trajectory CSV or Parquet tables (`sink`)
//! and summary JSON, and output files that appear whole or not at all. Units are converted only here.

pub mod config;
pub mod csv;
pub mod output;
pub mod parquet;
pub mod points;
pub mod sink;
pub mod summary;
pub mod verdict;
