//! `figures/coverage.svg` (docs/cscan.md): the C-scan's coverage map — the surface unrolled, u
//! (surface arc length along the lines, counted from the first line's start side) across and
//! v (the lines' place across the part, docs/cscan.md) up; each line's footprint a band of
//! the beam's diameter, every gap (neighbouring lines further apart than the overlap allows)
//! in red over the u range where it was found, centred between the two lines and as tall as
//! the excess spacing (at least a tenth of the spacing, so that a small one shows).

use plotters::prelude::*;

use crate::scan::summary::ScanSummary;

const WIDTH: u32 = 1100;
const FONT: &str = "sans-serif";

/// The figure's title line.
pub const CAPTION: &str = "Coverage map: the surface unrolled (u along the lines, v across), each line's beam footprint in blue, gaps in red";

/// The SVG of the coverage map, or `None` without a `cscan` block.
///
/// # Errors
/// The drawing failed (a message).
pub fn coverage_svg(summary: &ScanSummary, title: &str) -> Result<Option<String>, String> {
    let Some(cs) = &summary.cscan else {
        return Ok(None);
    };
    if cs.per_line.is_empty() {
        return Ok(None);
    }
    let radius = 0.5 * cs.beam_diameter_mm;
    let travel = |line: usize| summary.per_line.get(line).map_or(1, |l| l.travel);
    // u on the map: along the first line's direction, whichever way the line ran
    let map_u = |line: usize, u: f64| {
        let l = cs.per_line[line].surface_length_mm;
        if travel(line) >= 0 {
            u
        } else {
            l - u
        }
    };
    let u1 = cs
        .per_line
        .iter()
        .map(|l| l.surface_length_mm)
        .fold(0.0, f64::max)
        .max(1e-3);
    let v0 = cs
        .per_line
        .iter()
        .map(|l| l.v_mm)
        .fold(f64::INFINITY, f64::min)
        - radius;
    let v1 = cs
        .per_line
        .iter()
        .map(|l| l.v_mm)
        .fold(f64::NEG_INFINITY, f64::max)
        + radius;
    let pad_u = 0.03 * u1;
    let pad_v = 0.03 * (v1 - v0).max(1e-3);
    let height: u32 = 640;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FONT, 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-pad_u..u1 + pad_u, v0 - pad_v..v1 + 4.0 * pad_v)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("u: surface arc length along the lines, mm")
            .y_desc("v: across the part, mm")
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 14))
            .bold_line_style(RGBColor(230, 230, 230))
            .light_line_style(TRANSPARENT)
            .draw()
            .map_err(|e| e.to_string())?;
        let blue = RGBColor(31, 119, 180);
        let red = RGBColor(214, 39, 40);
        chart
            .draw_series(cs.per_line.iter().map(|l| {
                Rectangle::new(
                    [
                        (0.0, l.v_mm - radius),
                        (l.surface_length_mm, l.v_mm + radius),
                    ],
                    blue.mix(0.3).filled(),
                )
            }))
            .map_err(|e| e.to_string())?
            .label("beam footprint of a line")
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 4), (x + 20, y + 4)], blue.mix(0.3).filled())
            });
        chart
            .draw_series(cs.per_line.iter().map(|l| {
                PathElement::new(
                    vec![(0.0, l.v_mm), (l.surface_length_mm, l.v_mm)],
                    blue.stroke_width(1),
                )
            }))
            .map_err(|e| e.to_string())?;
        // a gap seen at one station still shows: at least a pitch wide
        let gaps = cs.gaps.iter().filter_map(|g| {
            let (a, b) = (g.lines[0], g.lines[1]);
            let (la, lb) = (cs.per_line.get(a)?, cs.per_line.get(b)?);
            let (x0, x1) = (map_u(a, g.u_mm[0]), map_u(a, g.u_mm[1]));
            let (x0, x1) = (x0.min(x1), x0.max(x1).max(x0.min(x1) + cs.pitch_mm));
            // centred between the lines, as tall as the excess (a tenth of the spacing at least)
            let mid = 0.5 * (la.v_mm + lb.v_mm);
            let half = (0.5 * g.width_mm).max(0.05 * (lb.v_mm - la.v_mm).abs());
            Some(Rectangle::new(
                [(x0, mid - half), (x1, mid + half)],
                red.mix(0.7).filled(),
            ))
        });
        chart
            .draw_series(gaps)
            .map_err(|e| e.to_string())?
            .label(format!(
                "gap: lines more than {:.3} mm apart ({} in all)",
                cs.beam_diameter_mm * (1.0 - cs.overlap),
                cs.gaps.len()
            ))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 4), (x + 20, y + 4)], red.mix(0.7).filled())
            });
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font((FONT, 12))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(Some(svg))
}
