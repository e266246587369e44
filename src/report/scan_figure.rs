//! `figures/raster.svg`: the whole raster over the measured points in part coordinates (the
//! frame the points are given in), on the coordinate plane most nearly facing the scanned
//! side, seen from that side, at equal scales. Drawn with the report's chart routine
//! (`plot/`: sub-pixel polylines, distinct tick labels).

use nalgebra::Vector3;
use plotters::prelude::RGBColor;

use super::plot::{figure, Curve, Label, Panel, Scatter};
use crate::tick::Phase;

/// Most measured points drawn (an evenly strided subset beyond it), to keep the SVG small.
pub const MAX_FIGURE_POINTS: usize = 6000;

/// Width of the plotting area of a one-panel figure, px (`plot/`: 1000 less the margins
/// and the y label area), for the figure's height at equal scales.
const PLOT_WIDTH_PX: f64 = 878.0;

/// The view of the raster: two part-frame axes across and up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PartView {
    /// The part axis drawn across (0 = x, 1 = y, 2 = z).
    pub across: usize,
    /// The part axis drawn up.
    pub up: usize,
    /// The axis looked along, and the side it is seen from (+1: from its positive side).
    pub along: (usize, i8),
}

const NAMES: [&str; 3] = ["x", "y", "z"];

impl PartView {
    /// The coordinate plane most nearly facing `outside` (part frame: the side the normals
    /// face), seen from that side without mirroring: across × up = ±the axis looked along. A
    /// zero or non-finite `outside` is seen from +z.
    pub fn facing(outside: &Vector3<f64>) -> PartView {
        let finite = outside.iter().all(|c| c.is_finite()) && outside.norm() > 0.0;
        let o = if finite { *outside } else { Vector3::z() };
        let along = (0..3)
            .max_by(|&a, &b| o[a].abs().total_cmp(&o[b].abs()))
            .unwrap_or(2);
        let positive = o[along] >= 0.0;
        // (across, up) with across × up = +e_along: the cyclic order x → y → z
        let (a, b) = ((along + 1) % 3, (along + 2) % 3);
        let (across, up) = if positive { (a, b) } else { (b, a) };
        PartView {
            across,
            up,
            along: (along, if positive { 1 } else { -1 }),
        }
    }

    /// (across, up) of a part-frame point, mm.
    pub fn project(&self, p: &Vector3<f64>) -> (f64, f64) {
        (p[self.across], p[self.up])
    }

    /// The axis labels, e.g. `part x (mm)`.
    pub fn descriptions(&self) -> (String, String) {
        (
            format!("part {} (mm)", NAMES[self.across]),
            format!("part {} (mm)", NAMES[self.up]),
        )
    }

    /// Where it is seen from, e.g. `seen from +z`.
    pub fn name(&self) -> String {
        let (axis, sign) = self.along;
        format!(
            "seen from {}{}",
            if sign > 0 { "+" } else { "−" },
            NAMES[axis]
        )
    }
}

fn colour(phase: Phase) -> RGBColor {
    match phase {
        Phase::Scan => RGBColor(31, 119, 180),
        Phase::Retract | Phase::Approach => RGBColor(255, 127, 14),
        Phase::Transit => RGBColor(44, 160, 44),
    }
}

/// The SVG text of the figure. `outside`: the direction the scanned side faces (part frame,
/// for the view, [`PartView::facing`]); `path`: the tool point (part frame) by phase, each
/// scan line's polyline from the tick before it to its last tick; `speed_scales`: each scan
/// line's factor on the speed limit, in line order (a line below 1 was slowed and is labelled
/// so, in red). The title gets the view's name appended.
pub fn raster_svg(
    measured: &[Vector3<f64>],
    path: &[(Phase, Vec<Vector3<f64>>)],
    outside: &Vector3<f64>,
    speed_scales: &[f64],
    title: &str,
) -> Result<String, String> {
    let view = PartView::facing(outside);
    let (x_desc, y_desc) = view.descriptions();
    let mut panel = Panel::new(
        "the probe's path (tool point) over the measured points",
        x_desc,
        y_desc,
    );
    panel.equal_aspect = true;
    let stride = measured.len().div_ceil(MAX_FIGURE_POINTS).max(1);
    let dots: Vec<(f64, f64)> = measured
        .iter()
        .step_by(stride)
        .map(|p| view.project(p))
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    let mut take = |(x, y): (f64, f64)| {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    };
    dots.iter().for_each(|p| take(*p));
    for (_, pts) in path {
        pts.iter().for_each(|p| take(view.project(p)));
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err("nothing to draw".to_string());
    }
    panel.scatters.push(Scatter {
        label: Some("measured points".into()),
        colour: RGBColor(150, 150, 150),
        radius: 1,
        points: dots,
        cross: false,
    });
    let mut labelled = [false; 3];
    for (phase, pts) in path {
        let (slot, label) = match phase {
            Phase::Scan => (0, "probe on a line (scan)"),
            Phase::Retract | Phase::Approach => (1, "retract / approach"),
            Phase::Transit => (2, "transit"),
        };
        panel.curves.push(Curve {
            label: (!labelled[slot]).then(|| label.to_string()),
            colour: colour(*phase),
            width: 1,
            points: pts.iter().map(|p| view.project(p)).collect(),
        });
        labelled[slot] = true;
    }
    // each scan line numbered at its start as in the table of lines (from 0)
    for (line, pts) in path
        .iter()
        .filter(|(phase, _)| *phase == Phase::Scan)
        .map(|(_, pts)| pts)
        .enumerate()
    {
        // the polyline's first point is the tick before the line (joining it to its approach)
        if let Some(first) = pts.get(1).or(pts.first()) {
            let scale = speed_scales.get(line).copied().unwrap_or(1.0);
            let (text, colour) = if scale < 1.0 {
                (format!("L{line} slowed ×{scale:.2}"), RGBColor(190, 0, 0))
            } else {
                (format!("L{line}"), RGBColor(20, 60, 110))
            };
            panel.labels.push(Label {
                at: view.project(first),
                colour,
                text,
            });
        }
    }
    // equal scales: the height follows the data's aspect (headroom for the legend)
    let (w, h) = ((x1 - x0).max(1e-9), (y1 - y0).max(1e-9));
    let plot_h = PLOT_WIDTH_PX * 1.3 * h / w;
    let height = (plot_h + 150.0).clamp(360.0, 2400.0) as u32;
    let title = format!("{title}, {}", view.name());
    let notes = vec![format!(
        "Part coordinates (the measured points' frame, the rotary at 0), {}; {} lines, each labelled at its start, a slowed line in red with its speed factor.",
        view.name(),
        speed_scales.len()
    )];
    figure(height, &title, &[1], &[panel], &notes).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The view looks along the axis nearest the outside, from that side, never mirrored:
    /// across × up is the direction it is seen from.
    #[test]
    fn the_view_faces_the_outside_without_mirroring() {
        for (outside, along) in [
            (Vector3::new(0.1, -0.2, 0.9), (2, 1)),
            (Vector3::new(0.1, -0.2, -0.9), (2, -1)),
            (Vector3::new(-3.0, 1.0, 0.5), (0, -1)),
            (Vector3::new(0.0, 2.0, 0.5), (1, 1)),
            (Vector3::new(0.0, -2.0, 0.5), (1, -1)),
        ] {
            let v = PartView::facing(&outside);
            assert_eq!(v.along, along, "{outside:?}");
            let e = |i: usize| Vector3::ith(i, 1.0);
            let normal = e(v.across).cross(&e(v.up));
            assert_eq!(normal, e(along.0) * f64::from(along.1), "{outside:?}");
        }
        let up = PartView::facing(&Vector3::z());
        assert_eq!((up.across, up.up), (0, 1));
        assert_eq!(up.descriptions().0, "part x (mm)");
        assert_eq!(up.name(), "seen from +z");
        assert_eq!(PartView::facing(&Vector3::zeros()), up);
    }
}
