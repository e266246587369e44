//! A panel's contents: curves, scatter points, segments, marked points, labels, background
//! bands and dashed reference lines in data coordinates ([`Panel`]), the range they span and
//! the margin added around a range ([`padded`]).

use plotters::prelude::*;

/// A polyline in data coordinates.
pub(crate) struct Curve {
    pub label: Option<String>,
    pub colour: RGBColor,
    pub width: u32,
    pub points: Vec<(f64, f64)>,
}

/// Scatter points in data coordinates.
pub(crate) struct Scatter {
    pub label: Option<String>,
    pub colour: RGBColor,
    pub radius: u32,
    pub points: Vec<(f64, f64)>,
    pub cross: bool,
}

/// A straight segment in data coordinates.
pub(crate) struct Segment {
    pub from: (f64, f64),
    pub to: (f64, f64),
    pub colour: RGBColor,
    pub width: u32,
}

/// A marked point with a label beside it.
pub(crate) struct Mark {
    pub at: (f64, f64),
    pub colour: RGBColor,
    pub label: String,
}

/// Text at a data point (left-aligned, just above and right of it).
pub(crate) struct Label {
    pub at: (f64, f64),
    pub colour: RGBColor,
    pub text: String,
}

/// A light background band over an x interval, the chart's full height (a scan's phases:
/// `report/scan_plots.rs`); drawn under everything else, never counted in the data range.
#[derive(Clone, Copy, PartialEq)]
pub(crate) struct Band {
    pub x0: f64,
    pub x1: f64,
    pub colour: RGBColor,
}

/// A dashed reference line across the whole chart.
#[derive(Clone)]
pub(crate) enum RefLine {
    /// Vertical, at x, labelled at its top.
    Vertical(f64, String),
    /// Horizontal, at y, with its colour and label (at the right end).
    Horizontal(f64, RGBColor, String),
}

/// Everything one chart shows.
pub(crate) struct Panel {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub curves: Vec<Curve>,
    pub scatters: Vec<Scatter>,
    pub segments: Vec<Segment>,
    pub marks: Vec<Mark>,
    pub labels: Vec<Label>,
    pub ref_lines: Vec<RefLine>,
    /// Background bands, drawn first.
    pub bands: Vec<Band>,
    /// Fixed ranges; `None` fits the data (with a 5% margin).
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Same scale on both axes (the ranges are widened to the chart's aspect).
    pub equal_aspect: bool,
    /// Where the legend goes; `None` picks the corner or edge that covers the least data.
    pub legend: Option<SeriesLabelPosition>,
    /// The magnitude the curves' values are compared with to call them round-off (for a
    /// figure of one panel of a family, the family's largest value); the largest magnitude
    /// drawn in the figure is always taken too. See [`ROUNDOFF`](super::roundoff::ROUNDOFF).
    pub roundoff_reference: Option<f64>,
}

impl Panel {
    pub fn new(
        title: impl Into<String>,
        x_desc: impl Into<String>,
        y_desc: impl Into<String>,
    ) -> Panel {
        Panel {
            title: title.into(),
            x_desc: x_desc.into(),
            y_desc: y_desc.into(),
            curves: Vec::new(),
            scatters: Vec::new(),
            segments: Vec::new(),
            marks: Vec::new(),
            labels: Vec::new(),
            ref_lines: Vec::new(),
            bands: Vec::new(),
            x_range: None,
            y_range: None,
            equal_aspect: false,
            legend: None,
            roundoff_reference: None,
        }
    }

    /// Adds a dashed limit line at y = `value` (a speed, an angle: the panel's unit), or, when
    /// the limit lies too far from the data for one scale to show both, says so in the title
    /// and draws none. Too far: not finite, or `|value|` beyond [`LIMIT_SCALE`] times the
    /// data's extent (its largest magnitude or span, at least 1) — a limit of 1e308 stands for
    /// "unbounded", and drawing it would flatten the data and overflow the range. Call it after
    /// the panel's data are in.
    pub(crate) fn limit_line(&mut self, value: f64, colour: RGBColor, label: String) {
        if on_scale(value, self.points_range(|p| p.1)) {
            self.ref_lines
                .push(RefLine::Horizontal(value, colour, label));
        } else if self.title.contains(NOT_DRAWN) {
            self.title.push_str(&format!(", {label}"));
        } else {
            self.title.push_str(&format!("{NOT_DRAWN}{label}"));
        }
    }

    /// The range of the panel's data (curves, scatters, segments, marks, labels; not its
    /// reference lines) along `pick`, finite values only.
    fn points_range(&self, pick: impl Fn((f64, f64)) -> f64) -> (f64, f64) {
        self.data_range_with(pick, None)
    }

    pub(super) fn data_range(
        &self,
        pick: impl Fn((f64, f64)) -> f64,
        vertical: bool,
    ) -> (f64, f64) {
        self.data_range_with(pick, Some(vertical))
    }

    /// The data range along `pick`, and the reference lines across that direction when
    /// `lines` is `Some(vertical)`.
    fn data_range_with(&self, pick: impl Fn((f64, f64)) -> f64, lines: Option<bool>) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut take = |v: f64| {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        };
        for c in &self.curves {
            c.points.iter().for_each(|p| take(pick(*p)));
        }
        for s in &self.scatters {
            s.points.iter().for_each(|p| take(pick(*p)));
        }
        for s in &self.segments {
            take(pick(s.from));
            take(pick(s.to));
        }
        for m in &self.marks {
            take(pick(m.at));
        }
        for l in &self.labels {
            take(pick(l.at));
        }
        for r in lines.map_or(&[][..], |_| &self.ref_lines[..]) {
            match r {
                RefLine::Vertical(x, _) if lines == Some(false) => take(*x),
                RefLine::Horizontal(y, _, _) if lines == Some(true) => take(*y),
                _ => {}
            }
        }
        (lo, hi)
    }
}

/// How many times the data's extent a limit line may lie from zero and still be drawn
/// ([`Panel::limit_line`]): beyond it, the data would be a flat line at the foot of the chart.
pub(crate) const LIMIT_SCALE: f64 = 1e6;

/// True when a limit at `value` can share a scale with data spanning `(lo, hi)`: finite, and
/// within [`LIMIT_SCALE`] times the data's extent (its largest magnitude or span, at least 1;
/// 1 for no finite data).
pub(crate) fn on_scale(value: f64, (lo, hi): (f64, f64)) -> bool {
    let extent = if lo.is_finite() && hi.is_finite() {
        lo.abs().max(hi.abs()).max(hi - lo).max(1.0)
    } else {
        1.0
    };
    value.is_finite() && value.abs() <= LIMIT_SCALE * extent
}

/// What a panel's title says of the limits it does not draw.
const NOT_DRAWN: &str = " — beyond the scale, not drawn: ";

/// A range with a margin of `pad` of its span on each side; a degenerate one is widened.
pub(crate) fn padded((lo, hi): (f64, f64), pad: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span > 1e-300 && span > 1e-12 * lo.abs().max(hi.abs()) {
        (lo - pad * span, hi + pad * span)
    } else {
        let w = (lo.abs() * 0.05).max(1e-12);
        (lo - w, hi + w)
    }
}
