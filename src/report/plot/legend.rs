//! Where a panel's legend and its end-of-curve labels go.

use plotters::prelude::*;

use super::{Panel, RefLine};

/// Whether a label of `text` at data x, left-aligned, ends inside the plot (width `plot_w` px,
/// text of `size` px about 0.6 of its size a character wide).
pub(super) fn label_fits_right(x: f64, xr: (f64, f64), plot_w: f64, text: &str, size: f64) -> bool {
    let at = (x - xr.0) / (xr.1 - xr.0) * plot_w;
    at + 6.0 + 0.6 * size * text.chars().count() as f64 <= plot_w
}

/// The legend position, among the corners and edge middles, whose box covers the fewest
/// drawn points (ties go to the earlier of upper right, upper left, lower right, lower left,
/// upper middle, lower middle, middle right, middle left).
pub(super) fn auto_legend(
    panel: &Panel,
    xr: (f64, f64),
    yr: (f64, f64),
    (w, h): (f64, f64),
) -> SeriesLabelPosition {
    let labels: Vec<usize> = panel
        .curves
        .iter()
        .filter_map(|c| c.label.as_ref())
        .chain(panel.scatters.iter().filter_map(|s| s.label.as_ref()))
        .map(|l| l.chars().count())
        .collect();
    let box_w = 22.0 + 16.0 + 7.2 * labels.iter().copied().max().unwrap_or(0) as f64 + 12.0;
    let box_h = 17.0 * labels.len() as f64 + 12.0;
    let to_px = |(x, y): (f64, f64)| {
        (
            (x - xr.0) / (xr.1 - xr.0) * w,
            (yr.1 - y) / (yr.1 - yr.0) * h,
        )
    };
    let m = 10.0;
    let candidates = [
        (SeriesLabelPosition::UpperRight, w - m - box_w, m),
        (SeriesLabelPosition::UpperLeft, m, m),
        (
            SeriesLabelPosition::LowerRight,
            w - m - box_w,
            h - m - box_h,
        ),
        (SeriesLabelPosition::LowerLeft, m, h - m - box_h),
        (SeriesLabelPosition::UpperMiddle, 0.5 * (w - box_w), m),
        (
            SeriesLabelPosition::LowerMiddle,
            0.5 * (w - box_w),
            h - m - box_h,
        ),
        (
            SeriesLabelPosition::MiddleRight,
            w - m - box_w,
            0.5 * (h - box_h),
        ),
        (SeriesLabelPosition::MiddleLeft, m, 0.5 * (h - box_h)),
    ];
    // each drawn point counted in every candidate box it falls in, as it comes (a scan's
    // raster has hundreds of thousands: not collected first)
    let mut covered = [0usize; 8];
    let mut add = |(x, y): (f64, f64)| {
        for (count, (_, x0, y0)) in covered.iter_mut().zip(&candidates) {
            if x >= *x0 && x <= x0 + box_w && y >= *y0 && y <= y0 + box_h {
                *count += 1;
            }
        }
    };
    let add_line = |add: &mut dyn FnMut((f64, f64)), a: (f64, f64), b: (f64, f64)| {
        for i in 0..=8 {
            let t = f64::from(i) / 8.0;
            add(to_px((a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t)));
        }
    };
    for c in &panel.curves {
        if c.points.len() <= 16 {
            for p in c.points.windows(2) {
                add_line(&mut add, p[0], p[1]);
            }
        }
        c.points.iter().for_each(|p| add(to_px(*p)));
    }
    for s in &panel.scatters {
        s.points.iter().for_each(|p| add(to_px(*p)));
    }
    for s in &panel.segments {
        add_line(&mut add, s.from, s.to);
    }
    for m in &panel.marks {
        let (x, y) = to_px(m.at);
        let len = 7.5 * m.label.chars().count() as f64;
        let dir = if m.at.0 > 0.5 * (xr.0 + xr.1) {
            -1.0
        } else {
            1.0
        };
        for i in 0..=10 {
            add((x + dir * len * f64::from(i) / 10.0, y - 12.0));
        }
    }
    for l in &panel.labels {
        add(to_px(l.at));
    }
    for r in &panel.ref_lines {
        if let RefLine::Vertical(x, label) = r {
            let (px, _) = to_px((*x, yr.1));
            for i in 0..=6 {
                add((
                    px + 7.0 * label.chars().count() as f64 * f64::from(i) / 6.0,
                    12.0,
                ));
            }
            for i in 0..=20 {
                add((px, h * f64::from(i) / 20.0));
            }
        }
    }
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for ((pos, _, _), covered) in candidates.into_iter().zip(covered) {
        if covered < best.0 {
            best = (covered, pos);
        }
    }
    best.1
}
