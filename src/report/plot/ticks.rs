//! The ticks of an axis: 1, 2 or 5 × 10ⁿ, labels with the digits their spacing needs.

use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// The ticks of an axis over [lo, hi]: the integer multiples of the finest step of 1, 2 or
/// 5 × 10ⁿ that gives at most `max` of them inside the range, with labels of as many digits as
/// the step needs (exponent notation for very large or very small numbers), so that no two
/// labels of an axis are equal. Never prints "-0".
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ticks {
    /// The tick values, increasing, all within [lo, hi].
    pub values: Vec<f64>,
    /// Their spacing.
    pub step: f64,
    /// Decimals of the fixed notation, or `None` for exponent notation.
    decimals: Option<usize>,
}

impl Ticks {
    pub(crate) fn new(lo: f64, hi: f64, max: usize) -> Ticks {
        let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        let max = max.max(2);
        let span = (hi - lo).max(f64::MIN_POSITIVE);
        let base = 10f64.powf((span / max as f64).log10().floor());
        let count = |step: f64| ((hi / step).floor() - (lo / step).ceil() + 1.0).max(0.0);
        let step = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0]
            .iter()
            .map(|m| m * base)
            .find(|&c| count(c) <= max as f64)
            .unwrap_or(100.0 * base);
        let first = (lo / step).ceil() as i64;
        let last = (hi / step).floor() as i64;
        let values: Vec<f64> = (first..=last.max(first - 1))
            .map(|i| i as f64 * step)
            .filter(|v| *v >= lo - 1e-9 * step && *v <= hi + 1e-9 * step)
            .collect();
        let magnitude = lo.abs().max(hi.abs());
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        let scientific = magnitude >= 1e5 || decimals > 3;
        Ticks {
            values,
            step,
            decimals: (!scientific).then_some(decimals),
        }
    }

    /// The label of tick value v.
    pub(crate) fn label(&self, v: f64) -> String {
        let v = if v.abs() < self.step * 1e-6 { 0.0 } else { v };
        if v == 0.0 {
            return "0".to_string();
        }
        match self.decimals {
            Some(d) => format!("{v:.d$}"),
            None => {
                // mantissa digits down to the step's decade, so neighbours differ
                let digits = (v.abs().log10().floor() - self.step.log10().floor()).max(0.0);
                format!("{:.*e}", digits as usize, v)
            }
        }
    }
}

/// A linear f64 axis whose grid lines and labels are exactly the given [`Ticks`] (plotters'
/// own key points on a tiny range fall outside it and cross the panels above).
pub(super) struct TickedAxis {
    inner: RangedCoordf64,
    ticks: Vec<f64>,
}

impl Ranged for TickedAxis {
    type FormatOption = plotters::coord::ranged1d::NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: plotters::coord::ranged1d::KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

impl ValueFormatter<f64> for TickedAxis {
    fn format_ext(&self, value: &f64) -> String {
        format!("{value}")
    }
}

pub(super) fn ticked(range: (f64, f64), ticks: &Ticks) -> TickedAxis {
    TickedAxis {
        inner: (range.0..range.1).into(),
        ticks: ticks.values.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_have_the_digits_their_spacing_needs() {
        let l = |lo: f64, hi: f64, n: usize, v: f64| Ticks::new(lo, hi, n).label(v);
        assert_eq!(l(0.0, 100.0, 8, 20.0), "20");
        assert_eq!(l(0.0, 0.006, 7, 0.0), "0");
        assert_eq!(l(0.0, 0.006, 7, 0.001), "0.001");
        assert_eq!(l(0.0, 11.05, 8, 2.0), "2");
        assert_eq!(l(0.0, 0.6, 8, 0.1), "0.1");
        assert_eq!(l(0.0, 1.2, 7, 0.2), "0.2");
        assert_eq!(l(-1.0, 1.0, 7, -1e-17), "0");
        assert_eq!(l(-1.0, 1.0, 7, -0.5), "-0.5");
        assert_eq!(l(0.0, 2e6, 8, 1e6), "1.0e6");
        assert_eq!(l(0.0, 2e6, 8, 1.5e6), "1.5e6");
        // the angular-velocity panel of the review: −0.1, −0.1, −0.2, −0.2, … before
        let t = Ticks::new(-0.33, 0.02, 7);
        assert_eq!(t.step, 0.05);
        let labels: Vec<String> = t.values.iter().map(|v| t.label(*v)).collect();
        assert_eq!(
            labels,
            ["-0.30", "-0.25", "-0.20", "-0.15", "-0.10", "-0.05", "0"]
        );
    }

    /// No two tick labels of an axis are equal, every tick is inside the range (so no grid
    /// line leaves its panel), and there are at most as many as asked, at least two, over
    /// ranges of any size and place.
    #[test]
    fn tick_labels_are_distinct_and_inside_the_range() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..20_000 {
            let scale = 10f64.powf(next() * 40.0 - 20.0);
            let centre = (next() - 0.5) * scale * 10f64.powf(next() * 8.0 - 4.0);
            let span = scale * (0.1 + next());
            let (lo, hi) = (centre - 0.5 * span, centre + 0.5 * span);
            for max in [5, 7, 8] {
                let t = Ticks::new(lo, hi, max);
                assert!(
                    t.values.len() >= 2 && t.values.len() <= max,
                    "[{lo}, {hi}] max {max}: {:?}",
                    t.values
                );
                let labels: Vec<String> = t.values.iter().map(|v| t.label(*v)).collect();
                let mut sorted = labels.clone();
                sorted.sort();
                sorted.dedup();
                assert_eq!(sorted.len(), labels.len(), "[{lo}, {hi}]: {labels:?}");
                for v in &t.values {
                    assert!(*v >= lo - 1e-9 * span && *v <= hi + 1e-9 * span);
                }
            }
        }
    }
}
