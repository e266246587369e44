//! Input and output: point files, the TOML config, trajectory CSV and summary JSON.
//! Units are converted only here.

pub mod points;
