//! One function per figure, named as its file. Each returns the SVG with its title and the
//! one-line caption the page shows under it.
//!
//! One file per figure, named as the figure; this file holds what they share.

mod angular;
mod axes;
mod distance;
mod joints;
mod path;
mod poses_at_max;
mod profile;
mod rate;

use angular::*;
use axes::*;
use distance::*;
use joints::*;
use path::*;
use poses_at_max::*;
use profile::*;
use rate::*;

use std::collections::HashSet;

use nalgebra::{Rotation3, SymmetricEigen, Vector3};
use plotters::prelude::RGBColor;

use super::plot::{
    figure, method_colour, method_width, on_scale, padded, Curve, Label, Mark, Panel, RefLine,
    Scatter, Segment, AXIS_COLOURS, LIMIT_COLOUR,
};
use super::recorder::{Recorder, Series};
use super::{ReportError, ReportInput};
use crate::orientation::{Method, Methods, PerMethod};

/// The figures of every report, in page order (paths relative to the output folder).
pub const FIGURE_FILES: [&str; 10] = [
    "figures/profile.svg",
    "figures/path.svg",
    "figures/axes.svg",
    "figures/distance.svg",
    "figures/poses-at-max.svg",
    "figures/rate-x.svg",
    "figures/rate-y.svg",
    "figures/rate-z.svg",
    "figures/angular-velocity.svg",
    "figures/angular-acceleration.svg",
];

/// The figures added when a robot follows the plan.
pub const ROBOT_FIGURE_FILES: [&str; 3] = [
    "figures/joints.svg",
    "figures/joint-velocities.svg",
    "figures/joint-accelerations.svg",
];

/// A drawn figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Path relative to the output folder, `figures/<name>.svg`.
    pub file: String,
    /// The figure's title (also drawn in it).
    pub title: String,
    /// One line for the page: what the figure shows and what to look for.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

const GREY: RGBColor = RGBColor(120, 120, 120);
const LIGHT_GREY: RGBColor = RGBColor(200, 200, 200);
const DARK: RGBColor = RGBColor(30, 30, 30);

/// Every figure for `input`, in page order.
pub(crate) fn all(input: &ReportInput<'_>) -> Result<Vec<Figure>, ReportError> {
    let rec = input.recorder;
    let mut out = vec![
        profile(input)?,
        path(input)?,
        axes(input)?,
        distance(input)?,
    ];
    out.push(poses_at_max(input)?);
    for axis in 0..3 {
        out.push(rate(input, axis)?);
    }
    out.push(angular(input, false)?);
    out.push(angular(input, true)?);
    if rec.has_joints() {
        out.push(joints(input, JointKind::Angle)?);
        out.push(joints(input, JointKind::Velocity)?);
        out.push(joints(input, JointKind::Acceleration)?);
    }
    Ok(out)
}

/// The x axis of every figure against the plan's progress: time t = k·T in seconds (the
/// ticks k are named where they matter: the phase lines N0, N1 and the marked maxima).
#[derive(Clone, Copy)]
enum X {
    Time,
}

fn x_of(rec: &Recorder, x: X, k: u64) -> f64 {
    match x {
        X::Time => k as f64 * rec.period_s(),
    }
}

fn x_desc(x: X) -> &'static str {
    match x {
        X::Time => "time t (s)",
    }
}

fn curve(
    rec: &Recorder,
    series: Series,
    x: X,
    scale: f64,
    label: Option<String>,
    colour: RGBColor,
    width: u32,
) -> Curve {
    let points = rec
        .envelope(series)
        .map(|e| {
            e.points
                .iter()
                .map(|&(k, v)| (x_of(rec, x, k), v * scale))
                .collect()
        })
        .unwrap_or_default();
    Curve {
        label,
        colour,
        width,
        points,
    }
}

/// The name in legends of the method of series i (the i-th of [`Methods::all`]); the primary
/// is the reference the rivals are measured from.
fn method_label(methods: &Methods, i: usize) -> String {
    match methods.all().nth(i) {
        Some(Method::LieAlgebra) if methods.primary == Method::LieAlgebra => {
            "lie-algebra (Algorithm 1)".to_string()
        }
        Some(m) if m == methods.primary => format!("{} (reference)", m.name()),
        Some(m) => m.name().to_string(),
        None => format!("method {i}"),
    }
}

/// The primary, the method the rivals are measured from, as captions name it.
fn reference_name(methods: &Methods) -> String {
    match methods.primary {
        Method::LieAlgebra => "Algorithm 1".to_string(),
        m => m.name().to_string(),
    }
}

/// The speed profile's shape in words, for captions.
fn shape(input: &ReportInput<'_>) -> &'static str {
    let s = input.summary;
    match (s.s_curve.is_some(), s.n_cruise > 0) {
        (false, true) => "a trapezoid (rise to N0, flat, fall after N1)",
        (false, false) => "a triangle (rise to N0, then fall; no cruise)",
        (true, true) => "an s-curve (smooth rise, flat, smooth fall)",
        (true, false) => "an s-curve with no cruise (smooth rise, then fall)",
    }
}

/// How the ticks were drawn, for the foot of every figure against k or t.
fn binning_note(rec: &Recorder) -> String {
    let ticks = rec.ticks();
    if ticks <= rec.columns() as u64 {
        format!("Every one of the {ticks} ticks is drawn.")
    } else {
        format!(
            "{ticks} ticks in {} columns: each column is drawn through its first, smallest, largest and last value, so no spike is lost.",
            rec.columns()
        )
    }
}

/// The phase boundaries N0 and N1 as vertical lines.
fn phase_lines(input: &ReportInput<'_>, x: X) -> Vec<RefLine> {
    let s = input.summary;
    let n0 = s.n_accel;
    let n1 = s.n_accel + s.n_cruise;
    let rec = input.recorder;
    if n0 == n1 {
        vec![RefLine::Vertical(
            x_of(rec, x, n0),
            format!("N0 = N1 = {n0}"),
        )]
    } else {
        vec![
            RefLine::Vertical(x_of(rec, x, n0), format!("N0 = {n0}")),
            RefLine::Vertical(x_of(rec, x, n1), format!("N1 = {n1}")),
        ]
    }
}

fn tick_range(rec: &Recorder, x: X) -> (f64, f64) {
    let hi = x_of(rec, x, rec.n()).max(x_of(rec, x, 1));
    (0.0, hi)
}

/// A number to `sig` significant digits (`quote::significant`).
pub(crate) use crate::quote::significant as sig;
