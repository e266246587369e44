//! `[path]`: the plan's scan curve, from a point file fitted by the shared fit keys
//! ([`super::fit`]) or from a straight line.

use serde::{Deserialize, Serialize};

/// A straight path given by its ends.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LineConfig {
    /// X_0, mm.
    #[serde(deserialize_with = "crate::exact::array")]
    pub from_mm: [f64; 3],
    /// X_N, mm.
    #[serde(deserialize_with = "crate::exact::array")]
    pub to_mm: [f64; 3],
}

super::fit::fit_table! {
    /// `[path]`: the scan curve, from a point file or a line.
    #[derive(Debug, Clone, Deserialize, Serialize, PartialEq, Default)]
    #[serde(deny_unknown_fields)]
    pub struct PathConfig in "path" {
        /// The point file, relative to the config file.
        pub points: Option<String>,
        ..fit_keys,
        /// The curve point nearest this becomes X_0, mm.
        #[serde(default, deserialize_with = "crate::exact::option_array")]
        pub start_mm: Option<[f64; 3]>,
        /// The curve point nearest this becomes X_N, mm.
        #[serde(default, deserialize_with = "crate::exact::option_array")]
        pub end_mm: Option<[f64; 3]>,
        /// Instead of points: a straight line.
        pub line: Option<LineConfig>,
    }
}
