//! One drawing routine for every panel of the report: curves, scatter points, segments,
//! dashed reference lines, marked points and text, on a labelled Cartesian chart drawn by
//! plotters into an SVG string.
//!
//! Files: `mod.rs` the figure of rows of panels, the sizes and colours; `panel.rs` the panel's
//! contents; `roundoff.rs` its round-off rule; `draw.rs` the drawing of one panel; `ticks.rs`
//! the axis ticks and their labels; `overlay.rs` the curves as sub-pixel SVG polylines
//! (plotters rounds to whole pixels); `legend.rs` where the legend and end labels go.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::ReportError;

mod draw;
mod legend;
mod overlay;
mod panel;
mod roundoff;
mod ticks;

use draw::draw_panel;
use overlay::insert_curves;
pub(crate) use panel::{
    on_scale, padded, Band, Curve, Label, Mark, Panel, RefLine, Scatter, Segment,
};
use roundoff::{curve_y_range, roundoff, roundoff_panel};
pub(crate) use ticks::Ticks;

/// A drawing area of an SVG figure.
pub(crate) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Width of every figure, px.
pub(crate) const WIDTH: u32 = 1000;

/// Font family of all text (the SVG names it; the browser picks the face).
pub(crate) const FONT: &str = "sans-serif";

/// Outer margin of a chart, px.
const MARGIN: u32 = 8;
/// Its right margin, px: room for half the last x tick label ("1000000" centred on the edge).
const RIGHT_MARGIN: u32 = 28;
/// Height of the x label area, px.
const X_LABEL_AREA: u32 = 42;
/// Width of the y label area, px.
const Y_LABEL_AREA: u32 = 86;
/// Most tick labels on the x and y axes.
const X_LABELS: usize = 8;
const Y_LABELS: usize = 7;

pub(crate) fn draw_err<E: std::fmt::Display>(e: E) -> ReportError {
    ReportError::Draw(e.to_string())
}

/// Colours: a method's by its index, then the three axes of a frame.
pub(crate) const METHOD_COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// The stroke width of method i: the first drawn widest (underneath), so that curves that
/// coincide still show each colour.
pub(crate) fn method_width(i: usize) -> u32 {
    match i {
        0 => 4,
        1 => 2,
        _ => 1,
    }
}

pub(crate) fn method_colour(i: usize) -> RGBColor {
    METHOD_COLOURS[i % METHOD_COLOURS.len()]
}

/// Colours of a frame's x, y and z axes.
pub(crate) const AXIS_COLOURS: [RGBColor; 3] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
];

/// The colour of limit lines and of the marks of ticks beyond them.
pub(crate) const LIMIT_COLOUR: RGBColor = RGBColor(200, 0, 0);

/// Renders a figure: a title, rows of panels (`rows[i]` panels side by side in row i, rows of
/// equal height) and note lines at the bottom.
pub(crate) fn figure(
    height: u32,
    title: &str,
    rows: &[usize],
    panels: &[Panel],
    notes: &[String],
) -> Result<String, ReportError> {
    let mut svg = String::new();
    let mut overlays = Vec::with_capacity(panels.len());
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let body = root
            .titled(title, (FONT, 21).into_font())
            .map_err(draw_err)?;
        let note_h = 20 * notes.len() as u32 + if notes.is_empty() { 0 } else { 8 };
        let (_, body_h) = body.dim_in_pixel();
        let (charts, foot) = body.split_vertically(body_h.saturating_sub(note_h));
        let mut areas = Vec::with_capacity(panels.len());
        for (row, count) in charts.split_evenly((rows.len().max(1), 1)).iter().zip(rows) {
            areas.extend(row.split_evenly((1, (*count).max(1))));
        }
        let figure_max = panels
            .iter()
            .filter_map(curve_y_range)
            .map(|(lo, hi)| lo.abs().max(hi.abs()))
            .fold(0.0f64, f64::max);
        for (id, (area, panel)) in areas.iter().zip(panels).enumerate() {
            match roundoff(panel, figure_max) {
                Some((note, y_range)) => {
                    let shown = roundoff_panel(panel, &note, y_range);
                    overlays.push(draw_panel(area, &shown, id)?);
                }
                None => overlays.push(draw_panel(area, panel, id)?),
            }
        }
        let style = TextStyle::from((FONT, 14).into_font()).color(&RGBColor(50, 50, 50));
        for (i, note) in notes.iter().enumerate() {
            foot.draw_text(note, &style, (16, 4 + 20 * i as i32))
                .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    insert_curves(&mut svg, &overlays)?;
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(values: &[f64]) -> Curve {
        Curve {
            label: None,
            colour: BLACK,
            width: 1,
            points: values
                .iter()
                .enumerate()
                .map(|(i, v)| (i as f64, *v))
                .collect(),
        }
    }

    /// A panel whose values span less than 1e-9 of the largest magnitude in its figure (or
    /// of its reference) says it is round-off; one with content does not.
    #[test]
    fn round_off_panels_say_so() {
        let mut big = Panel::new("big", "k", "v (1)");
        big.curves.push(line(&[0.0, 1.0, -0.5]));
        let mut tiny = Panel::new("tiny", "k", "v (1)");
        tiny.curves.push(line(&[1.7e-16, -1.5e-16, 0.0]));
        let svg = figure(600, "t", &[1, 1], &[big, tiny], &[]).unwrap();
        assert_eq!(svg.matches("zero to round-off").count(), 1);
        assert!(svg.contains("tiny — zero to round-off"));
        // alone in its figure, against a reference given by the family of panels
        let mut alone = Panel::new("alone", "k", "v (1)");
        alone.curves.push(line(&[1e-12, -1e-12]));
        assert!(!figure(400, "t", &[1], &[alone], &[])
            .unwrap()
            .contains("round-off"));
        let mut alone = Panel::new("alone", "k", "v (1)");
        alone.curves.push(line(&[1e-12, -1e-12]));
        alone.roundoff_reference = Some(0.44);
        assert!(figure(400, "t", &[1], &[alone], &[])
            .unwrap()
            .contains("zero to round-off"));
        // a constant far from zero: constant, not zero
        let mut flat = Panel::new("flat", "k", "q (deg)");
        flat.curves.push(line(&[45.0, 45.0 + 1e-12]));
        let svg = figure(400, "t", &[1], &[flat], &[]).unwrap();
        assert!(svg.contains("constant to round-off at 45.000000"), "{svg}");
    }

    #[test]
    fn padding_widens_degenerate_ranges() {
        assert_eq!(padded((0.0, 10.0), 0.1), (-1.0, 11.0));
        let (lo, hi) = padded((0.0, 0.0), 0.1);
        assert!(lo < 0.0 && hi > 0.0);
        let (lo, hi) = padded((5.0, 5.0), 0.1);
        assert!(lo < 5.0 && hi > 5.0);
        assert_eq!(padded((f64::INFINITY, f64::NEG_INFINITY), 0.1), (-1.0, 1.0));
    }
}
