//! The bins' statistics: the first, last, smallest and largest value of one series over one
//! bin ([`Stat`]), and the envelope a figure draws from them in tick order ([`Envelope`]).
//! Shared by the plan's recorder and the scan's (`scan_recorder.rs`).

/// The recorded first, last, smallest and largest value of one series over one bin (shared
/// with the scan's recorder, `scan_recorder.rs`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stat {
    first: f64,
    first_k: u64,
    last: f64,
    last_k: u64,
    min: f64,
    min_k: u64,
    max: f64,
    max_k: u64,
}

impl Stat {
    pub(crate) const EMPTY: Stat = Stat {
        first: f64::NAN,
        first_k: 0,
        last: f64::NAN,
        last_k: 0,
        min: f64::INFINITY,
        min_k: 0,
        max: f64::NEG_INFINITY,
        max_k: 0,
    };

    #[inline]
    pub(crate) fn push(&mut self, k: u64, v: f64) {
        if self.first.is_nan() {
            self.first = v;
            self.first_k = k;
        }
        self.last = v;
        self.last_k = k;
        if v < self.min {
            self.min = v;
            self.min_k = k;
        }
        if v > self.max {
            self.max = v;
            self.max_k = k;
        }
    }

    fn is_empty(&self) -> bool {
        self.first.is_nan()
    }
}

/// The envelope of one series from its bins in order: each non-empty bin's first, smallest,
/// largest and last value in tick order (a tick given once), the whole range, and the count of
/// values that were not drawn.
pub(crate) fn envelope_of<'a>(bins: impl Iterator<Item = &'a Stat>, non_finite: u64) -> Envelope {
    let mut points = Vec::new();
    let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
    for st in bins.filter(|st| !st.is_empty()) {
        min = min.min(st.min);
        max = max.max(st.max);
        let mut bin_points = [
            (st.first_k, st.first),
            (st.min_k, st.min),
            (st.max_k, st.max),
            (st.last_k, st.last),
        ];
        bin_points.sort_by_key(|p| p.0);
        let mut prev: Option<u64> = None;
        for p in bin_points {
            if prev != Some(p.0) {
                points.push(p);
                prev = Some(p.0);
            }
        }
    }
    Envelope {
        points,
        min,
        max,
        non_finite,
    }
}

/// A series as a figure draws it: the envelope points in tick order and the range.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// (k, value) in increasing k: every tick when each bin holds one tick, otherwise the
    /// first, smallest, largest and last value of each bin (duplicates of one tick dropped).
    pub points: Vec<(u64, f64)>,
    /// Smallest finite value of the whole series (+∞ when empty).
    pub min: f64,
    /// Largest finite value (−∞ when empty).
    pub max: f64,
    /// How many values were NaN or infinite and are not drawn.
    pub non_finite: u64,
}
