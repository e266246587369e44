//! One drawing routine for every panel of the report: curves, scatter points, segments,
//! dashed reference lines, marked points and text, on a labelled Cartesian chart drawn by
//! plotters into an SVG string.
//!
//! Files: `mod.rs` the panel's contents, its round-off rule and the drawing; `ticks.rs` the
//! axis ticks and their labels; `overlay.rs` the curves as sub-pixel SVG polylines (plotters
//! rounds to whole pixels); `legend.rs` where the legend and end labels go.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::ReportError;

mod legend;
mod overlay;
mod ticks;

use legend::{auto_legend, label_fits_right};
use overlay::{curve_marker, curves_svg, insert_curves};
use ticks::ticked;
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
    /// drawn in the figure is always taken too. See [`ROUNDOFF`].
    pub roundoff_reference: Option<f64>,
}

/// A panel whose curves' values span no more than this fraction of the largest magnitude
/// drawn in its figure (or its [`Panel::roundoff_reference`]) shows round-off, not content:
/// [`figure`] says so in its title and draws it on the reference's scale.
pub(crate) const ROUNDOFF: f64 = 1e-9;

/// The finite (smallest, largest) of the curves' values, if any.
fn curve_y_range(panel: &Panel) -> Option<(f64, f64)> {
    let (lo, hi) = panel
        .curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

/// What replaces a round-off panel's title suffix and y range, given the figure's largest
/// magnitude: `None` when the panel has content.
fn roundoff(panel: &Panel, figure_max: f64) -> Option<(String, (f64, f64))> {
    if panel.equal_aspect {
        // a picture to scale (a path, a sphere): a flat line there is geometry, not round-off
        return None;
    }
    let (lo, hi) = curve_y_range(panel)?;
    let reference = panel.roundoff_reference.unwrap_or(0.0).max(figure_max);
    if !(reference > 0.0 && reference.is_finite()) || hi - lo > ROUNDOFF * reference {
        return None;
    }
    let magnitude = lo.abs().max(hi.abs());
    if magnitude <= ROUNDOFF * reference {
        let note = if magnitude == 0.0 {
            " — zero".to_string()
        } else {
            format!(
                " — zero to round-off (every |value| ≤ {magnitude:.1e}, below {ROUNDOFF:.0e} of {reference:.3})"
            )
        };
        Some((note, (-reference, reference)))
    } else {
        let mid = 0.5 * (lo + hi);
        Some((
            format!(
                " — constant to round-off at {mid:.6} (span {:.1e})",
                hi - lo
            ),
            padded((mid, mid), 0.0),
        ))
    }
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

    fn data_range(&self, pick: impl Fn((f64, f64)) -> f64, vertical: bool) -> (f64, f64) {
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
        for r in &self.ref_lines {
            match r {
                RefLine::Vertical(x, _) if !vertical => take(*x),
                RefLine::Horizontal(y, _, _) if vertical => take(*y),
                _ => {}
            }
        }
        (lo, hi)
    }
}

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

/// Draws a panel on `area` (the panel's title at its top); returns the SVG of its curves,
/// which replaces the marker text drawn under id `id` (see [`insert_curves`]).
fn draw_panel(area: &Area<'_>, panel: &Panel, id: usize) -> Result<(usize, String), ReportError> {
    let area = area
        .titled(&panel.title, (FONT, 17).into_font())
        .map_err(draw_err)?;
    let (w, h) = area.dim_in_pixel();
    let plot_w = f64::from(
        w.saturating_sub(MARGIN + RIGHT_MARGIN + Y_LABEL_AREA)
            .max(10),
    );
    let plot_h = f64::from(h.saturating_sub(2 * MARGIN + X_LABEL_AREA).max(10));
    let mut xr = panel
        .x_range
        .unwrap_or_else(|| padded(panel.data_range(|p| p.0, false), 0.02));
    let mut yr = panel
        .y_range
        .unwrap_or_else(|| padded(panel.data_range(|p| p.1, true), 0.06));
    if panel.equal_aspect {
        let sx = (xr.1 - xr.0) / plot_w;
        let sy = (yr.1 - yr.0) / plot_h;
        if sx > sy {
            let c = 0.5 * (yr.0 + yr.1);
            let half = 0.5 * sx * plot_h;
            yr = (c - half, c + half);
        } else {
            let c = 0.5 * (xr.0 + xr.1);
            let half = 0.5 * sy * plot_w;
            xr = (c - half, c + half);
        }
    }
    let xt = Ticks::new(xr.0, xr.1, X_LABELS);
    let yt = Ticks::new(yr.0, yr.1, Y_LABELS);
    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .margin_right(RIGHT_MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(ticked(xr, &xt), ticked(yr, &yt))
        .map_err(draw_err)?;
    // the bands first, clipped to the chart, under the grid and everything else
    let bands = panel.bands.iter().filter_map(|b| {
        let (x0, x1) = (b.x0.max(xr.0), b.x1.min(xr.1));
        (x1 > x0).then(|| Rectangle::new([(x0, yr.0), (x1, yr.1)], b.colour.filled()))
    });
    chart.draw_series(bands).map_err(draw_err)?;
    let fx = |v: &f64| xt.label(*v);
    let fy = |v: &f64| yt.label(*v);
    chart
        .configure_mesh()
        .x_desc(panel.x_desc.as_str())
        .y_desc(panel.y_desc.as_str())
        .x_labels(X_LABELS)
        .y_labels(Y_LABELS)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(TRANSPARENT)
        .draw()
        .map_err(draw_err)?;

    let dash = |points: Vec<(f64, f64)>, colour: RGBColor| {
        DashedLineSeries::new(points, 6, 5, colour.stroke_width(1))
    };
    for r in &panel.ref_lines {
        match r {
            RefLine::Vertical(x, label) => {
                chart
                    .draw_series(dash(vec![(*x, yr.0), (*x, yr.1)], RGBColor(90, 90, 90)))
                    .map_err(draw_err)?;
                // right of the line, or left of it in the right part of the chart, so the
                // label stays inside the figure ("N1 = 1000000" at the right edge)
                let (hpos, dx) = if label_fits_right(*x, xr, plot_w, label, 13.0) {
                    (HPos::Left, 4)
                } else {
                    (HPos::Right, -4)
                };
                let style = TextStyle::from((FONT, 13).into_font())
                    .color(&RGBColor(60, 60, 60))
                    .pos(Pos::new(hpos, VPos::Top));
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((*x, yr.1)) + Text::new(label.clone(), (dx, 3), style),
                    ))
                    .map_err(draw_err)?;
            }
            RefLine::Horizontal(y, colour, label) => {
                chart
                    .draw_series(dash(vec![(xr.0, *y), (xr.1, *y)], *colour))
                    .map_err(draw_err)?;
                let style = TextStyle::from((FONT, 12).into_font())
                    .color(colour)
                    .pos(Pos::new(HPos::Right, VPos::Bottom));
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((xr.1, *y)) + Text::new(label.clone(), (-4, -2), style),
                    ))
                    .map_err(draw_err)?;
            }
        }
    }
    let mut legend = false;
    // the curves go where this marker is drawn, at sub-pixel coordinates; plotters draws only
    // their legend entries
    chart
        .draw_series(std::iter::once(Text::new(
            curve_marker(id),
            (xr.0, yr.0),
            (FONT, 1),
        )))
        .map_err(draw_err)?;
    for c in &panel.curves {
        let style = c.colour.stroke_width(c.width);
        if let Some(label) = &c.label {
            legend = true;
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                .map_err(draw_err)?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
        }
    }
    let overlay = curves_svg(
        id,
        &panel.curves,
        chart.plotting_area().get_pixel_range(),
        xr,
        yr,
    );
    for s in &panel.scatters {
        let colour = s.colour;
        let r = s.radius;
        let anno = if s.cross {
            chart
                .draw_series(
                    s.points
                        .iter()
                        .map(|p| Cross::new(*p, r, colour.stroke_width(2))),
                )
                .map_err(draw_err)?
        } else {
            chart
                .draw_series(s.points.iter().map(|p| Circle::new(*p, r, colour.filled())))
                .map_err(draw_err)?
        };
        if let Some(label) = &s.label {
            legend = true;
            if s.cross {
                anno.label(label.as_str())
                    .legend(move |(x, y)| Cross::new((x + 11, y), 4, colour.stroke_width(2)));
            } else {
                anno.label(label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 11, y), 3, colour.filled()));
            }
        }
    }
    for s in &panel.segments {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![s.from, s.to],
                s.colour.stroke_width(s.width),
            )))
            .map_err(draw_err)?;
    }
    for l in &panel.labels {
        let (hpos, dx) = if label_fits_right(l.at.0, xr, plot_w, &l.text, 13.0) {
            (HPos::Left, 3)
        } else {
            (HPos::Right, -3)
        };
        let style = TextStyle::from((FONT, 13).into_font())
            .color(&l.colour)
            .pos(Pos::new(hpos, VPos::Bottom));
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(l.at) + Text::new(l.text.clone(), (dx, -3), style),
            ))
            .map_err(draw_err)?;
    }
    for m in &panel.marks {
        // the label goes on the side of the point with more room
        let right_half = m.at.0 > 0.5 * (xr.0 + xr.1);
        let (hpos, dx) = if right_half {
            (HPos::Right, -8)
        } else {
            (HPos::Left, 8)
        };
        let style = TextStyle::from((FONT, 14).into_font())
            .color(&m.colour)
            .pos(Pos::new(hpos, VPos::Bottom));
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(m.at)
                    + Circle::new((0, 0), 5, m.colour.filled())
                    + Circle::new((0, 0), 8, BLACK.stroke_width(1))
                    + Text::new(m.label.clone(), (dx, -6), style),
            ))
            .map_err(draw_err)?;
    }
    if legend {
        let position = match &panel.legend {
            Some(p) => p.clone(),
            None => auto_legend(panel, xr, yr, (plot_w, plot_h)),
        };
        chart
            .configure_series_labels()
            .position(position)
            .margin(10)
            .background_style(WHITE.mix(0.88))
            .border_style(RGBColor(150, 150, 150))
            .label_font((FONT, 13))
            .draw()
            .map_err(draw_err)?;
    }
    Ok((id, overlay))
}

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
                    let mut shown = Panel {
                        title: format!("{}{note}", panel.title),
                        y_range: Some(y_range),
                        curves: Vec::new(),
                        ..Panel::new("", "", "")
                    };
                    shown.x_desc.clone_from(&panel.x_desc);
                    shown.y_desc.clone_from(&panel.y_desc);
                    shown.x_range = panel.x_range;
                    shown.legend.clone_from(&panel.legend);
                    shown.bands.clone_from(&panel.bands);
                    // the curves as they are (flat on this scale), with the reference lines
                    shown.curves = panel
                        .curves
                        .iter()
                        .map(|c| Curve {
                            label: c.label.clone(),
                            colour: c.colour,
                            width: c.width,
                            points: c.points.clone(),
                        })
                        .collect();
                    shown.ref_lines = panel
                        .ref_lines
                        .iter()
                        .filter(|r| match r {
                            RefLine::Horizontal(y, _, _) => (y_range.0..=y_range.1).contains(y),
                            RefLine::Vertical(..) => true,
                        })
                        .cloned()
                        .collect();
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
