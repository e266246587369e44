//! A panel's curves as SVG polylines at sub-pixel coordinates, put where plotters drew a
//! marker (its SVG backend rounds every point to a whole pixel: staircases).

use plotters::prelude::*;

use super::{Curve, ReportError};

/// Sub-pixel coordinates in the SVG: one decimal (1/10 px, finer than any screen draws a
/// stroke, and smaller files than two decimals).
fn px(v: f64) -> String {
    let r = (v * 10.0).round() / 10.0;
    let s = format!("{r:.1}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// The text plotters is asked to draw where panel `id`'s curves go; replaced by them.
pub(super) fn curve_marker(id: usize) -> String {
    format!("@@lieplan-curves-{id}@@")
}

/// The SVG of a panel's curves as polylines at sub-pixel coordinates (plotters' SVG backend
/// rounds every point to a whole pixel, which turns a smooth curve into a staircase), clipped
/// to the plotting area.
pub(super) fn curves_svg(
    id: usize,
    curves: &[Curve],
    (px_x, px_y): (std::ops::Range<i32>, std::ops::Range<i32>),
    xr: (f64, f64),
    yr: (f64, f64),
) -> String {
    use std::fmt::Write;
    // plotters maps [lo, hi] onto [start, end − 1], the y axis upwards
    let (x0, x1) = (f64::from(px_x.start), f64::from(px_x.end - 1));
    let (y0, y1) = (f64::from(px_y.end - 1), f64::from(px_y.start));
    let map = |(x, y): (f64, f64)| {
        (
            x0 + (x - xr.0) / (xr.1 - xr.0) * (x1 - x0),
            y0 + (y - yr.0) / (yr.1 - yr.0) * (y1 - y0),
        )
    };
    let mut out = format!(
        r#"<clipPath id="lieplan-clip-{id}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath><g clip-path="url(#lieplan-clip-{id})">"#,
        px_x.start,
        px_y.start,
        px_x.end - px_x.start,
        px_y.end - px_y.start
    );
    for c in curves {
        let mut points = String::new();
        let mut last: Option<(String, String)> = None;
        for p in c.points.iter().copied() {
            if !(p.0.is_finite() && p.1.is_finite()) {
                continue;
            }
            let (x, y) = map(p);
            let here = (px(x), px(y));
            if last.as_ref() != Some(&here) {
                if !points.is_empty() {
                    points.push(' ');
                }
                let _ = write!(points, "{},{}", here.0, here.1);
                last = Some(here);
            }
        }
        if points.is_empty() {
            continue;
        }
        let RGBColor(r, g, b) = c.colour;
        let _ = write!(
            out,
            r##"<polyline fill="none" opacity="1" stroke="#{r:02X}{g:02X}{b:02X}" stroke-width="{}" stroke-linejoin="round" points="{points}"/>"##,
            c.width
        );
    }
    out.push_str("</g>");
    out
}

/// Replaces each curve marker's `<text>` element by its curves.
pub(super) fn insert_curves(
    svg: &mut String,
    overlays: &[(usize, String)],
) -> Result<(), ReportError> {
    for (id, body) in overlays {
        let marker = curve_marker(*id);
        let at = svg
            .find(&marker)
            .ok_or_else(|| ReportError::Draw(format!("curve marker {id} not drawn")))?;
        let start = svg[..at]
            .rfind("<text")
            .ok_or_else(|| ReportError::Draw(format!("curve marker {id} not in a text")))?;
        let end = svg[at..]
            .find("</text>")
            .map(|e| at + e + "</text>".len())
            .ok_or_else(|| ReportError::Draw(format!("curve marker {id} not closed")))?;
        svg.replace_range(start..end, body);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sub_pixel_coordinates_keep_one_decimal() {
        assert_eq!(px(12.345_6), "12.3");
        assert_eq!(px(12.0), "12");
        assert_eq!(px(-0.001), "0");
        assert_eq!(px(7.96), "8");
        assert_eq!(px(3.5), "3.5");
    }
}
