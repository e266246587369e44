//! A measured maximum or range against its limit: the checks every scan tick is held to, and
//! that `summary.json` reports ([`RateCheck`], [`RangeCheck`]).

use serde::Serialize;

/// Relative slack allowed on a rate limit: the quantised trapezoid's counts are ceilings with
/// a relative tolerance of [`crate::tol::TICK_CEIL_REL`] (1e-9), so a speed may sit above its
/// limit by that fraction; twice it covers the round-off of the differences.
pub const RATE_SLACK_REL: f64 = 2e-9;

/// A quantity with an upper limit.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct RateCheck {
    /// Largest value over the ticks checked.
    pub max: f64,
    /// The limit, or null when none is configured (the value is then only reported).
    pub limit: Option<f64>,
    /// max / limit.
    pub ratio: Option<f64>,
    /// max ≤ limit·(1 + 2e-9), or true without a limit.
    pub within: bool,
}

impl RateCheck {
    /// The check of `max` against `limit`.
    pub fn new(max: f64, limit: Option<f64>) -> RateCheck {
        RateCheck::measured(max, limit, 0.0)
    }

    /// The check of `max`, measured with an absolute round-off of at most `round_off` (same
    /// unit), against `limit`: within when max ≤ limit·(1 + 2e-9) + round_off.
    /// A rate differenced from positions far from zero carries the positions' round-off:
    /// about ε·|x|/T for a speed and 4ε·|x|/T² for an acceleration (tests/scan_limits.rs: a
    /// transit planned exactly at 10 mm/s² with the track 1 m out measured 10.000000429).
    pub fn measured(max: f64, limit: Option<f64>, round_off: f64) -> RateCheck {
        RateCheck {
            max,
            limit,
            ratio: limit.map(|l| max / l),
            within: limit.is_none_or(|l| max <= l * (1.0 + RATE_SLACK_REL) + round_off),
        }
    }
}

/// A position with a range.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct RangeCheck {
    /// Smallest value over the ticks.
    pub min: f64,
    /// Largest value over the ticks.
    pub max: f64,
    /// `[lower, upper]`.
    pub limits: [f64; 2],
    /// Both within the limits.
    pub within: bool,
}
