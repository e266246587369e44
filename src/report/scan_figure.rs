//! `figures/raster.svg`: the whole raster over the measured points, projected on the blade's
//! best plane (the plane of the two largest principal directions of all measured points, as
//! seen from the side the normals face).

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use plotters::prelude::*;

use crate::tick::Phase;

/// Most measured points drawn (an evenly strided subset beyond it), to keep the SVG small.
pub const MAX_FIGURE_POINTS: usize = 6000;

const WIDTH: u32 = 1100;
const FONT: &str = "sans-serif";

/// The best plane of `points`: centroid and the two largest principal directions (e1, e2),
/// with e1 × e2 turned to face `outside` (so the figure shows the scanned side).
pub fn best_plane(
    points: &[Vector3<f64>],
    outside: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let n = points.len().max(1) as f64;
    let c = points.iter().sum::<Vector3<f64>>() / n;
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = p - c;
        cov += d * d.transpose();
    }
    let eig = SymmetricEigen::new(cov / n);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let e1 = eig.eigenvectors.column(order[0]).into_owned();
    let mut e2 = eig.eigenvectors.column(order[1]).into_owned();
    if e1.cross(&e2).dot(outside) < 0.0 {
        e2 = -e2;
    }
    (c, e1, e2)
}

fn colour(phase: Phase) -> RGBColor {
    match phase {
        Phase::Scan => RGBColor(31, 119, 180),
        Phase::Retract | Phase::Approach => RGBColor(255, 127, 14),
        Phase::Transit => RGBColor(44, 160, 44),
    }
}

/// The SVG text of the figure. `outside`: the direction the scanned side faces (for the
/// plane's orientation); `speed_scales`: each scan line's factor on the speed limit, in line
/// order (a line below 1 was slowed for the angular limit and is labelled so, in red).
pub fn raster_svg(
    measured: &[Vector3<f64>],
    path: &[(Phase, Vec<Vector3<f64>>)],
    outside: &Vector3<f64>,
    speed_scales: &[f64],
    title: &str,
) -> Result<String, String> {
    let (c, e1, e2) = best_plane(measured, outside);
    let project = |p: &Vector3<f64>| ((p - c).dot(&e1), (p - c).dot(&e2));
    let stride = measured.len().div_ceil(MAX_FIGURE_POINTS).max(1);
    let dots: Vec<(f64, f64)> = measured.iter().step_by(stride).map(project).collect();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    let mut take = |(x, y): (f64, f64)| {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    };
    dots.iter().for_each(|p| take(*p));
    for (_, pts) in path {
        pts.iter().for_each(|p| take(project(p)));
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err("nothing to draw".to_string());
    }
    let pad = 0.04 * (x1 - x0).max(y1 - y0).max(1.0);
    // headroom above the data for the legend
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad + 0.16 * (y1 - y0));
    // equal scales: the height follows from the width
    let plot_w = f64::from(WIDTH - 120);
    let height = ((plot_w * (y1 - y0) / (x1 - x0)) as u32 + 130).clamp(300, 2400);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let plot_h = f64::from(height - 130);
        // widen the shorter range so that 1 mm is as long across as down
        let sx = (x1 - x0) / plot_w;
        let sy = (y1 - y0) / plot_h;
        let (x0, x1, y0, y1) = if sx > sy {
            let m = 0.5 * (y0 + y1);
            let h = 0.5 * sx * plot_h;
            (x0, x1, m - h, m + h)
        } else {
            let m = 0.5 * (x0 + x1);
            let h = 0.5 * sy * plot_w;
            (m - h, m + h, y0, y1)
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FONT, 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("first principal direction, mm")
            .y_desc("second principal direction, mm")
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 14))
            .bold_line_style(RGBColor(230, 230, 230))
            .light_line_style(TRANSPARENT)
            .draw()
            .map_err(|e| e.to_string())?;
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(dots.iter().map(|p| Circle::new(*p, 1, grey.filled())))
            .map_err(|e| e.to_string())?
            .label("measured points")
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, grey.filled()));
        let mut labelled = [false; 3];
        for (phase, pts) in path {
            let style = colour(*phase).stroke_width(1);
            let anno = chart
                .draw_series(LineSeries::new(pts.iter().map(project), style))
                .map_err(|e| e.to_string())?;
            let (slot, label) = match phase {
                Phase::Scan => (0, "probe on a line (scan)"),
                Phase::Retract | Phase::Approach => (1, "retract / approach"),
                Phase::Transit => (2, "transit"),
            };
            if !labelled[slot] {
                labelled[slot] = true;
                anno.label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
        }
        // each scan line numbered at its start as in the table of lines (from 0)
        let dark = RGBColor(20, 60, 110);
        for (line, pts) in path
            .iter()
            .filter(|(phase, _)| *phase == Phase::Scan)
            .map(|(_, pts)| pts)
            .enumerate()
        {
            if let Some(first) = pts.first() {
                let scale = speed_scales.get(line).copied().unwrap_or(1.0);
                let (text, colour) = if scale < 1.0 {
                    (format!("L{line} slowed ×{scale:.2}"), RGBColor(190, 0, 0))
                } else {
                    (format!("L{line}"), dark)
                };
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at(project(first))
                            + Text::new(text, (3, -12), (FONT, 11).into_font().color(&colour)),
                    ))
                    .map_err(|e| e.to_string())?;
            }
        }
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
    Ok(svg)
}
