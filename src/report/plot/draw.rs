//! Drawing one panel with plotters: its ranges, the grid and bands under everything, the
//! dashed reference lines, the curves' legend entries (the curves themselves go into the
//! sub-pixel overlay, `overlay.rs`), the scatter points, segments, labels and marked points,
//! and the legend; each step one function, called in the order the SVG stacks them.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::legend::{auto_legend, label_fits_right};
use super::overlay::{curve_marker, curves_svg};
use super::ticks::{ticked, TickedAxis};
use super::{
    draw_err, padded, Area, Panel, RefLine, Ticks, FONT, MARGIN, RIGHT_MARGIN, X_LABELS,
    X_LABEL_AREA, Y_LABELS, Y_LABEL_AREA,
};
use crate::report::ReportError;

/// A panel's chart: both axes with the ticks of [`Ticks`].
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<TickedAxis, TickedAxis>>;

/// A data range on one axis, (lowest, highest).
type Range = (f64, f64);

/// Draws a panel on `area` (the panel's title at its top); returns the SVG of its curves,
/// which replaces the marker text drawn under id `id` (see [`super::insert_curves`]).
pub(super) fn draw_panel(
    area: &Area<'_>,
    panel: &Panel,
    id: usize,
) -> Result<(usize, String), ReportError> {
    let area = area
        .titled(&panel.title, (FONT, 17).into_font())
        .map_err(draw_err)?;
    let (w, h) = area.dim_in_pixel();
    let plot_w = f64::from(
        w.saturating_sub(MARGIN + RIGHT_MARGIN + Y_LABEL_AREA)
            .max(10),
    );
    let plot_h = f64::from(h.saturating_sub(2 * MARGIN + X_LABEL_AREA).max(10));
    let (xr, yr) = ranges(panel, plot_w, plot_h);
    let xt = Ticks::new(xr.0, xr.1, X_LABELS);
    let yt = Ticks::new(yr.0, yr.1, Y_LABELS);
    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .margin_right(RIGHT_MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(ticked(xr, &xt), ticked(yr, &yt))
        .map_err(draw_err)?;
    draw_grid(&mut chart, panel, (xr, yr), (&xt, &yt))?;
    draw_ref_lines(&mut chart, panel, (xr, yr), plot_w)?;
    let mut legend = curve_legend(&mut chart, panel, id, (xr, yr))?;
    let overlay = curves_svg(
        id,
        &panel.curves,
        chart.plotting_area().get_pixel_range(),
        xr,
        yr,
    );
    legend |= draw_scatters(&mut chart, panel)?;
    draw_segments(&mut chart, panel)?;
    draw_labels(&mut chart, panel, xr, plot_w)?;
    draw_marks(&mut chart, panel, xr)?;
    if legend {
        draw_legend(&mut chart, panel, (xr, yr), (plot_w, plot_h))?;
    }
    Ok((id, overlay))
}

/// The x and y ranges drawn: the panel's own or the data's with a margin, widened to the
/// chart's aspect (`plot_w` × `plot_h` px) when both axes share a scale.
fn ranges(panel: &Panel, plot_w: f64, plot_h: f64) -> (Range, Range) {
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
    (xr, yr)
}

/// The background bands, then the grid, the tick labels and the axis descriptions.
fn draw_grid(
    chart: &mut Chart<'_, '_>,
    panel: &Panel,
    (xr, yr): (Range, Range),
    (xt, yt): (&Ticks, &Ticks),
) -> Result<(), ReportError> {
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
        .map_err(draw_err)
}

/// The dashed reference lines across the chart, each with its label.
fn draw_ref_lines(
    chart: &mut Chart<'_, '_>,
    panel: &Panel,
    (xr, yr): (Range, Range),
    plot_w: f64,
) -> Result<(), ReportError> {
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
    Ok(())
}

/// The marker where the curves go and the legend entries of the labelled curves; whether
/// there was one.
fn curve_legend(
    chart: &mut Chart<'_, '_>,
    panel: &Panel,
    id: usize,
    (xr, yr): (Range, Range),
) -> Result<bool, ReportError> {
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
    Ok(legend)
}

/// The scatter points (discs or crosses) with their legend entries; whether there was one.
fn draw_scatters(chart: &mut Chart<'_, '_>, panel: &Panel) -> Result<bool, ReportError> {
    let mut legend = false;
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
    Ok(legend)
}

/// The straight segments.
fn draw_segments(chart: &mut Chart<'_, '_>, panel: &Panel) -> Result<(), ReportError> {
    for s in &panel.segments {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![s.from, s.to],
                s.colour.stroke_width(s.width),
            )))
            .map_err(draw_err)?;
    }
    Ok(())
}

/// The text labels at their points.
fn draw_labels(
    chart: &mut Chart<'_, '_>,
    panel: &Panel,
    xr: Range,
    plot_w: f64,
) -> Result<(), ReportError> {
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
    Ok(())
}

/// The marked points, ringed, each with its label.
fn draw_marks(chart: &mut Chart<'_, '_>, panel: &Panel, xr: Range) -> Result<(), ReportError> {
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
    Ok(())
}

/// The legend, where the panel asks for it or where it covers the least data.
fn draw_legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    panel: &Panel,
    (xr, yr): (Range, Range),
    plot: (f64, f64),
) -> Result<(), ReportError> {
    let position = match &panel.legend {
        Some(p) => p.clone(),
        None => auto_legend(panel, xr, yr, plot),
    };
    chart
        .configure_series_labels()
        .position(position)
        .margin(10)
        .background_style(WHITE.mix(0.88))
        .border_style(RGBColor(150, 150, 150))
        .label_font((FONT, 13))
        .draw()
        .map_err(draw_err)
}
