//! One function per figure, named as its file. Each returns the SVG with its title and the
//! one-line caption the page shows under it.

use std::collections::HashSet;

use nalgebra::{Rotation3, SymmetricEigen, Vector3};
use plotters::prelude::RGBColor;

use super::plot::{
    figure, method_colour, method_width, padded, Curve, Label, Mark, Panel, RefLine, Scatter,
    Segment, AXIS_COLOURS, LIMIT_COLOUR,
};
use super::recorder::{Recorder, Series};
use super::{ReportError, ReportInput};
use crate::plan::Method;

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
pub const ROBOT_FIGURE_FILES: [&str; 2] = ["figures/joints.svg", "figures/joint-velocities.svg"];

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
        out.push(joints(input, false)?);
        out.push(joints(input, true)?);
    }
    Ok(out)
}

#[derive(Clone, Copy)]
enum X {
    Tick,
    Time,
}

fn x_of(rec: &Recorder, x: X, k: u64) -> f64 {
    match x {
        X::Tick => k as f64,
        X::Time => k as f64 * rec.period_s(),
    }
}

fn x_desc(x: X) -> &'static str {
    match x {
        X::Tick => "tick k",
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

/// The name of method i in legends; the first is the reference the rivals are measured from.
fn method_label(methods: &[Method], i: usize) -> String {
    match (i, methods.get(i)) {
        (0, Some(Method::LieAlgebra)) => "lie-algebra (Algorithm 1)".to_string(),
        (0, Some(m)) => format!("{} (reference)", m.name()),
        (_, Some(m)) => m.name().to_string(),
        (_, None) => format!("method {i}"),
    }
}

fn reference_name(methods: &[Method]) -> String {
    match methods.first() {
        Some(Method::LieAlgebra) | None => "Algorithm 1".to_string(),
        Some(m) => m.name().to_string(),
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

/// A number to `sig` significant digits, trailing zeros dropped: fixed notation between 1e-3
/// and 1e6, exponent notation outside (`6.12e-9`).
pub(crate) fn sig(x: f64, sig: usize) -> String {
    fn trim(s: &str) -> &str {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.')
        } else {
            s
        }
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let a = x.abs();
    if (1e-3..1e6).contains(&a) {
        let decimals = (sig as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
        trim(&format!("{x:.decimals$}")).to_string()
    } else {
        let s = format!("{:.*e}", sig.saturating_sub(1), x);
        match s.split_once('e') {
            Some((mantissa, exponent)) => format!("{}e{exponent}", trim(mantissa)),
            None => s,
        }
    }
}

fn profile(input: &ReportInput<'_>) -> Result<Figure, ReportError> {
    let rec = input.recorder;
    let s = input.summary;
    let title = "Speed and acceleration along the path (Fig. 3)".to_string();
    let blue = method_colour(0);
    let mut speed = Panel::new("Speed v_k = s_k / T", x_desc(X::Time), "v (mm/s)");
    speed
        .curves
        .push(curve(rec, Series::Speed, X::Time, 1.0, None, blue, 2));
    speed.ref_lines = phase_lines(input, X::Time);
    speed.x_range = Some(tick_range(rec, X::Time));
    let mut accel = Panel::new(
        "Path acceleration (v_k − v_{k−1}) / T",
        x_desc(X::Time),
        "a (mm/s²)",
    );
    accel.curves.push(curve(
        rec,
        Series::PathAcceleration,
        X::Time,
        1.0,
        None,
        RGBColor(214, 39, 40),
        2,
    ));
    accel.ref_lines = phase_lines(input, X::Time);
    accel.x_range = Some(tick_range(rec, X::Time));
    let notes = vec![
        format!(
            "Used: v' = {} mm/s, a' = {} mm/s², T = {} s; N = {}, duration {} s, path {} mm.",
            sig(s.velocity_mm_s, 6),
            sig(s.acceleration_mm_s2, 6),
            sig(s.period_s, 4),
            s.n,
            sig(s.duration_s, 6),
            sig(s.length_mm, 6)
        ),
        binning_note(rec),
    ];
    let svg = figure(720, &title, &[1, 1], &[speed, accel], &notes)?;
    Ok(Figure {
        file: "figures/profile.svg".into(),
        title,
        caption: format!(
            "Look for a clean trapezoid: speed rising linearly for N0 = {} ticks, flat at {} mm/s, falling symmetrically from N1 = {}; the acceleration is a step of ±{} mm/s² and zero during the cruise.",
            s.n_accel,
            sig(s.velocity_mm_s, 6),
            s.n_accel + s.n_cruise,
            sig(s.acceleration_mm_s2, 6)
        ),
        svg,
    })
}

/// A projection of 3-D points onto a plane, for path.svg and poses-at-max.svg.
pub(crate) struct Projection {
    /// Screen right and screen up, unit vectors in the platform frame.
    pub u: Vector3<f64>,
    pub w: Vector3<f64>,
    pub u_desc: String,
    pub w_desc: String,
    /// "the x-z plane (y constant)" or "the best-fit plane of the section, normal (…)".
    pub name: String,
}

impl Projection {
    fn at(&self, p: &Vector3<f64>) -> (f64, f64) {
        (p.dot(&self.u), p.dot(&self.w))
    }
}

fn fmt_vec(v: &Vector3<f64>) -> String {
    format!("({:.3}, {:.3}, {:.3})", v.x + 0.0, v.y + 0.0, v.z + 0.0)
}

/// The plane the section lies in (or nearly): a coordinate plane when the best-fit plane is
/// one (the x-z plane when y is constant), else the best-fit plane by the points' covariance.
pub(crate) fn projection(points: &[Vector3<f64>]) -> Projection {
    let coordinate = |normal: usize| -> Projection {
        let names = ["x", "y", "z"];
        let (a, b) = match normal {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        Projection {
            u: Vector3::ith(a, 1.0),
            w: Vector3::ith(b, 1.0),
            u_desc: format!("{} (mm)", names[a]),
            w_desc: format!("{} (mm)", names[b]),
            name: format!(
                "the {}-{} plane ({} constant)",
                names[a], names[b], names[normal]
            ),
        }
    };
    let finite: Vec<&Vector3<f64>> = points
        .iter()
        .filter(|p| p.iter().all(|c| c.is_finite()))
        .collect();
    if finite.len() < 2 {
        return coordinate(1);
    }
    let centre = finite.iter().fold(Vector3::zeros(), |a, p| a + **p) / finite.len() as f64;
    let cov = finite.iter().fold(nalgebra::Matrix3::zeros(), |a, p| {
        let d = **p - centre;
        a + d * d.transpose()
    });
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let l1 = eig.eigenvalues[order[0]];
    let l2 = eig.eigenvalues[order[1]];
    if l1 <= 0.0 {
        return coordinate(1);
    }
    let e1: Vector3<f64> = eig.eigenvectors.column(order[0]).into_owned();
    let normal: Vector3<f64> = if l2 <= 1e-12 * l1 {
        // a straight line: the coordinate plane containing it best, y first
        let best = [1usize, 0, 2]
            .into_iter()
            .min_by(|&a, &b| e1[a].abs().total_cmp(&e1[b].abs()))
            .unwrap_or(1);
        let a = Vector3::ith(best, 1.0);
        let n = a - e1 * e1.dot(&a);
        if n.norm() < 1e-9 {
            return coordinate(best);
        }
        n.normalize()
    } else {
        eig.eigenvectors.column(order[2]).into_owned()
    };
    for axis in [1usize, 0, 2] {
        if normal[axis].abs() > 1.0 - 1e-9 {
            return coordinate(axis);
        }
    }
    // screen right along the main direction, with its largest component positive
    let big = e1.iamax();
    let u = if e1[big] < 0.0 { -e1 } else { e1 };
    let w = normal.cross(&u).normalize();
    Projection {
        name: format!(
            "the best-fit plane of the section (normal {})",
            fmt_vec(&normal)
        ),
        u_desc: format!("along {} (mm)", fmt_vec(&u)),
        w_desc: format!("along {} (mm)", fmt_vec(&w)),
        u,
        w,
    }
}

/// Points whose pixel is already drawn are dropped: a grid of about a pixel per cell, so the
/// picture is the same and a file with a million points stays small.
fn distinct_cells(
    points: impl Iterator<Item = (f64, f64)>,
    cell: f64,
    consecutive_only: bool,
) -> Vec<(f64, f64)> {
    let mut seen = HashSet::new();
    let mut last = None;
    let mut out = Vec::new();
    for p in points {
        if !(p.0.is_finite() && p.1.is_finite()) {
            continue;
        }
        let key = ((p.0 / cell).round() as i64, (p.1 / cell).round() as i64);
        let new = if consecutive_only {
            last != Some(key)
        } else {
            seen.insert(key)
        };
        last = Some(key);
        if new {
            out.push(p);
        }
    }
    out
}

fn path_points(input: &ReportInput<'_>) -> Vec<Vector3<f64>> {
    let mut all: Vec<Vector3<f64>> = input
        .recorder
        .tool_path()
        .into_iter()
        .map(|p| p.1)
        .collect();
    all.extend(input.points.iter().copied());
    all.extend(input.curve_samples.iter().copied());
    all
}

fn path(input: &ReportInput<'_>) -> Result<Figure, ReportError> {
    let rec = input.recorder;
    let proj = projection(&path_points(input));
    let tool: Vec<(f64, f64)> = rec.tool_path().iter().map(|p| proj.at(&p.1)).collect();
    let mut extent: Vec<(f64, f64)> = tool.clone();
    extent.extend(input.points.iter().map(|p| proj.at(p)));
    extent.extend(input.curve_samples.iter().map(|p| proj.at(p)));
    let range = |f: fn(&(f64, f64)) -> f64| {
        extent
            .iter()
            .map(f)
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    };
    let (ur, wr) = (range(|p| p.0), range(|p| p.1));
    let span = (ur.1 - ur.0).max(wr.1 - wr.0);
    let span = if span.is_finite() && span > 0.0 {
        span
    } else {
        1.0
    };
    let triad_len = 0.06 * span;
    let cell = span / 1500.0;

    let title = "Scan path, measured points and tool frames (Figs. 4, 7)".to_string();
    let mut panel = Panel::new(
        format!("projected on {}", proj.name),
        proj.u_desc.clone(),
        proj.w_desc.clone(),
    );
    panel.equal_aspect = true;
    if !input.curve_samples.is_empty() {
        panel.curves.push(Curve {
            label: Some("fitted curve".into()),
            colour: GREY,
            width: 1,
            points: distinct_cells(input.curve_samples.iter().map(|p| proj.at(p)), cell, true),
        });
    }
    panel.curves.push(Curve {
        label: Some("planned section X_0 → X_N".into()),
        colour: method_colour(0),
        width: 3,
        points: distinct_cells(tool.iter().copied(), cell, true),
    });
    if !input.points.is_empty() {
        panel.scatters.push(Scatter {
            label: Some(format!("measured points ({})", input.points.len())),
            colour: DARK,
            radius: 1,
            points: distinct_cells(input.points.iter().map(|p| proj.at(p)), cell, false),
            cross: false,
        });
    }
    let triads = rec.triads();
    for t in &triads {
        let o = proj.at(&t.position_mm);
        for (a, colour) in AXIS_COLOURS.iter().enumerate() {
            let tip = t.position_mm + t.rotation.matrix().column(a) * triad_len;
            panel.segments.push(Segment {
                from: o,
                to: proj.at(&tip),
                colour: *colour,
                width: 2,
            });
        }
    }
    if let (Some(first), Some(last)) = (tool.first(), tool.last()) {
        panel.labels.push(Label {
            at: *first,
            colour: DARK,
            text: "X_0".into(),
        });
        panel.labels.push(Label {
            at: *last,
            colour: DARK,
            text: "X_N".into(),
        });
    }
    // widen so the triads and labels fit
    panel.x_range = Some(padded((ur.0 - triad_len, ur.1 + triad_len), 0.03));
    panel.y_range = Some(padded((wr.0 - triad_len, wr.1 + triad_len), 0.08));
    let step = rec.n().div_ceil(super::TRIADS).max(1);
    let notes = vec![
        format!(
            "Tool frame every {step} ticks and at the last: x axis red, y green, z blue, {} mm long; projected on {}.",
            sig(triad_len, 3),
            proj.name
        ),
        match input.summary.fit.as_ref() {
            Some(f) => format!(
                "Fit: {}{}, {} points, RMS residual {} mm, largest {} mm.",
                f.kind,
                f.degree.map(|d| format!(" of degree {d}")).unwrap_or_default(),
                f.points,
                sig(f.rms_mm, 3),
                sig(f.max_mm, 3)
            ),
            None => "A straight line: no measured points.".to_string(),
        },
    ];
    // height from the data's aspect (equal scales), within reason
    let aspect =
        ((wr.1 - wr.0 + 2.0 * triad_len) / (ur.1 - ur.0 + 2.0 * triad_len)).clamp(0.0, 10.0);
    let aspect = if aspect.is_finite() { aspect } else { 0.5 };
    let height = (130.0 + 880.0 * aspect).clamp(480.0, 900.0) as u32;
    let svg = figure(height, &title, &[1], &[panel], &notes)?;
    Ok(Figure {
        file: "figures/path.svg".into(),
        title,
        caption: format!(
            "The fitted curve should pass through the measured points and the frames should turn smoothly from A_0 to A_N (projected on {}).",
            proj.name
        ),
        svg,
    })
}

fn unit_or(v: &Vector3<f64>, fallback: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n > 1e-12 && n.is_finite() {
        v / n
    } else {
        fallback
    }
}

fn any_perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    let a = if v.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    unit_or(&v.cross(&a), Vector3::z())
}

fn axes(input: &ReportInput<'_>) -> Result<Figure, ReportError> {
    let rec = input.recorder;
    let methods = rec.methods();
    let (w0, wn) = rec.end_logs();
    let k0 = unit_or(&w0, unit_or(&wn, Vector3::z()));
    let kn = unit_or(&wn, k0);
    let mean = unit_or(&(k0 + kn), k0);
    let normal = rec.plane_normal();
    let n = normal.unwrap_or_else(|| any_perpendicular(&mean));
    let m = unit_or(&(mean - n * mean.dot(&n)), any_perpendicular(&n));
    let p = n.cross(&m);
    let beta = 30f64.to_radians();
    let view = m * beta.cos() + n * beta.sin();
    let up = n * beta.cos() - m * beta.sin();
    let screen = |v: &Vector3<f64>| (v.dot(&p), v.dot(&up));

    let mut sphere = Panel::new(
        "On the unit sphere (orthographic view)",
        "screen right (1)",
        "screen up (1)",
    );
    sphere.equal_aspect = true;
    sphere.x_range = Some((-1.15, 1.15));
    sphere.y_range = Some((-1.15, 1.15));
    let outline: Vec<(f64, f64)> = (0..=180)
        .map(|i| {
            let a = i as f64 / 180.0 * std::f64::consts::TAU;
            (a.cos(), a.sin())
        })
        .collect();
    sphere.curves.push(Curve {
        label: None,
        colour: LIGHT_GREY,
        width: 1,
        points: outline,
    });
    let mut front = Vec::new();
    let mut back = Vec::new();
    // from -90° so that the visible half (around m) is one piece
    for i in 0..=360 {
        let a = (i as f64 / 360.0 - 0.25) * std::f64::consts::TAU;
        let v = m * a.cos() + p * a.sin();
        if v.dot(&view) >= 0.0 {
            front.push(screen(&v));
        } else {
            back.push(screen(&v));
        }
    }
    sphere.scatters.push(Scatter {
        label: None,
        colour: LIGHT_GREY,
        radius: 1,
        points: back.into_iter().step_by(4).collect(),
        cross: false,
    });
    sphere.curves.push(Curve {
        label: Some(if normal.is_some() {
            "plane of ω_0, ω_N".into()
        } else {
            "a great circle through K̂_0".into()
        }),
        colour: GREY,
        width: 1,
        points: front,
    });
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        let e = Vector3::ith(a, 0.35);
        sphere.segments.push(Segment {
            from: (0.0, 0.0),
            to: screen(&e),
            colour: LIGHT_GREY,
            width: 1,
        });
        sphere.labels.push(Label {
            at: screen(&e),
            colour: GREY,
            text: (*name).to_string(),
        });
    }
    // the zoom: seen from outside the sphere along the mean axis m, so the plane of ω_0 and
    // ω_N is the horizontal line and leaving it shows as height
    let mut zoom = Panel::new(
        "Zoom, seen along the mean axis: the plane is the horizontal line",
        "in the plane, K̂ · (n × m) (1)",
        "out of the plane, K̂ · n (1)",
    );
    zoom.equal_aspect = true;
    let side = |v: &Vector3<f64>| (v.dot(&p), v.dot(&n));
    for i in (0..methods.len()).rev() {
        let axes: Vec<Vector3<f64>> = rec
            .rotation_vectors(i)
            .iter()
            .filter(|(_, w)| w.norm() > 0.0)
            .map(|(_, w)| w / w.norm())
            .collect();
        sphere.curves.push(Curve {
            label: Some(method_label(methods, i)),
            colour: method_colour(i),
            width: method_width(i),
            points: axes.iter().map(&screen).collect(),
        });
        zoom.curves.push(Curve {
            label: Some(method_label(methods, i)),
            colour: method_colour(i),
            width: method_width(i),
            points: axes.iter().map(&side).collect(),
        });
    }
    let mid = unit_or(&(k0 + kn), k0);
    sphere.labels.push(Label {
        at: screen(&mid),
        colour: DARK,
        text: "K̂_0 → K̂_N".into(),
    });
    for (k, name) in [(k0, "K̂_0"), (kn, "K̂_N")] {
        zoom.marks.push(Mark {
            at: side(&k),
            colour: DARK,
            label: name.into(),
        });
    }
    {
        let (lo, hi) = zoom
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        let (lo, hi) = padded((lo, hi), 0.12);
        zoom.x_range = Some((lo, hi));
        if normal.is_some() {
            zoom.ref_lines
                .push(RefLine::Horizontal(0.0, GREY, String::new()));
        }
    }

    let mut off = Panel::new("Out of the plane: K̂_k · n", x_desc(X::Tick), "K̂ · n (1)");
    off.x_range = Some(tick_range(rec, X::Tick));
    if normal.is_some() {
        for i in 0..methods.len() {
            off.curves.push(curve(
                rec,
                Series::OutOfPlane(i),
                X::Tick,
                1.0,
                Some(method_label(methods, i)),
                method_colour(i),
                method_width(i),
            ));
        }
        off.ref_lines
            .push(RefLine::Horizontal(0.0, GREY, "in the plane".into()));
    } else {
        off.title = "ω_0 ∥ ω_N: they span no plane".into();
        off.y_range = Some((-1.0, 1.0));
    }
    let residuals: Vec<String> = input
        .summary
        .analysis
        .iter()
        .map(|a| {
            format!(
                "{} {}",
                a.method,
                a.coplanarity_residual
                    .map(|r| format!("{r:.2e}"))
                    .unwrap_or_else(|| "n/a".into())
            )
        })
        .collect();
    let notes = vec![
        format!(
            "Coplanarity residual max|K̂_k · n|: {}.",
            residuals.join(", ")
        ),
        format!(
            "n = {}, the unit normal of the plane of ω_0 = {} and ω_N = {} (rad).",
            normal
                .map(|n| fmt_vec(&n))
                .unwrap_or_else(|| "undefined".into()),
            fmt_vec(&w0),
            fmt_vec(&wn)
        ),
        binning_note(rec),
    ];
    let title = "Equivalent axes K̂_k = ω_k / |ω_k| of each method (eq. 25, Fig. 8)".to_string();
    let svg = figure(1000, &title, &[2, 1], &[sphere, zoom, off], &notes)?;
    Ok(Figure {
        file: "figures/axes.svg".into(),
        title,
        caption: format!(
            "Algorithm 1 keeps K̂_k in the plane of ω_0 and ω_N (zoom and lower panel: K̂·n = 0 to round-off); a rival that leaves the plane shows as height. Coplanarity residual: {}.",
            residuals.join(", ")
        ),
        svg,
    })
}

/// The largest distance of rival i: the summary's when it has the rival, else the recorder's.
fn max_of(input: &ReportInput<'_>, i: usize) -> Option<(f64, u64)> {
    let rec = input.recorder;
    let name = rec.methods().get(i)?.name();
    if let Some(c) = input.summary.comparison.get(name) {
        return Some((c.max_distance_rad, c.at));
    }
    rec.poses_at_max(i).map(|p| (p.distance_rad, p.k))
}

/// The label of a marked maximum: `max 6.1240e-3 rad at k = 5524`.
pub(crate) fn max_label(d: f64, k: u64) -> String {
    format!("max {d:.4e} rad at k = {k}")
}

fn distance(input: &ReportInput<'_>) -> Result<Figure, ReportError> {
    let rec = input.recorder;
    let methods = rec.methods();
    let reference = reference_name(methods);
    let title = format!("Geodesic distance of each method from {reference} (eq. 15, Fig. 11)");
    let mut panel = Panel::new(
        format!("d(A_k of {reference}, A_k of the method) = |log(A_kᵀ A'_k)|"),
        x_desc(X::Tick),
        "distance (rad)",
    );
    panel.x_range = Some(tick_range(rec, X::Tick));
    let mut maxima = Vec::new();
    for (i, method) in methods.iter().enumerate().skip(1) {
        panel.curves.push(curve(
            rec,
            Series::Distance(i),
            X::Tick,
            1.0,
            Some(method.name().to_string()),
            method_colour(i),
            2,
        ));
        if let Some((d, k)) = max_of(input, i) {
            panel.marks.push(Mark {
                at: (k as f64, d),
                colour: method_colour(i),
                label: max_label(d, k),
            });
            maxima.push(format!("{}: {}", method.name(), max_label(d, k)));
        }
    }
    if methods.len() < 2 {
        panel.title = "No rival method was planned".into();
        panel.y_range = Some((0.0, 1.0));
    } else {
        // room above the highest mark for its label
        let top = panel.marks.iter().map(|m| m.at.1).fold(0.0f64, f64::max);
        let top = if top > 0.0 { top } else { 1e-12 };
        panel.y_range = Some((0.0, top * 1.22));
    }
    let notes = vec![
        if maxima.is_empty() {
            "No rival.".to_string()
        } else {
            format!("Largest: {}.", maxima.join("; "))
        },
        binning_note(rec),
    ];
    let svg = figure(500, &title, &[1], &[panel], &notes)?;
    Ok(Figure {
        file: "figures/distance.svg".into(),
        title,
        caption: format!(
            "Zero at both ends (every method starts at A_0 and ends at A_N); the largest difference is marked. {}",
            if maxima.is_empty() { "No rival was planned.".to_string() } else { format!("{}.", maxima.join("; ")) }
        ),
        svg,
    })
}

/// 1, 2 or 5 times a power of ten, at most x (at least 1).
fn nice_floor(x: f64) -> f64 {
    if !(x.is_finite() && x > 1.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    let f = x / p;
    let m = if f >= 5.0 {
        5.0
    } else if f >= 2.0 {
        2.0
    } else {
        1.0
    };
    m * p
}

fn frames_panel(
    title: String,
    proj: &Projection,
    methods: &[Method],
    rotations: &[Rotation3<f64>],
    magnify: f64,
) -> Panel {
    let mut panel = Panel::new(
        title,
        format!("{} direction (1)", axis_name(&proj.u_desc)),
        format!("{} direction (1)", axis_name(&proj.w_desc)),
    );
    panel.equal_aspect = true;
    panel.x_range = Some((-1.25, 1.25));
    panel.y_range = Some((-1.25, 1.25));
    let Some(reference) = rotations.first() else {
        return panel;
    };
    for (i, r) in rotations.iter().enumerate() {
        for a in 0..3 {
            let e0 = reference.matrix().column(a).into_owned();
            let e = r.matrix().column(a).into_owned();
            let tip = e0 + (e - e0) * magnify;
            let (from, to) = ((0.0, 0.0), proj.at(&tip));
            if a == 0 {
                panel.curves.push(Curve {
                    label: Some(method_label(methods, i)),
                    colour: method_colour(i),
                    width: method_width(i) + 1,
                    points: vec![from, to],
                });
            } else {
                panel.segments.push(Segment {
                    from,
                    to,
                    colour: method_colour(i),
                    width: method_width(i) + 1,
                });
            }
        }
    }
    for (a, name) in ["x", "y", "z"].iter().enumerate() {
        let e0 = reference.matrix().column(a).into_owned();
        panel.labels.push(Label {
            at: proj.at(&(e0 * 1.06)),
            colour: DARK,
            text: format!("tool {name}"),
        });
    }
    panel
}

/// "x" from "x (mm)"; the direction text otherwise.
fn axis_name(desc: &str) -> String {
    desc.trim_end_matches(" (mm)").to_string()
}

fn poses_at_max(input: &ReportInput<'_>) -> Result<Figure, ReportError> {
    let rec = input.recorder;
    let methods = rec.methods();
    let reference = reference_name(methods);
    let proj = projection(&path_points(input));
    // the rival with the largest difference; its tick is the one drawn
    let worst = (1..methods.len())
        .filter_map(|i| max_of(input, i).map(|(d, _)| (i, d)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i);
    let mut notes = Vec::new();
    let mut panels = Vec::new();
    match worst.and_then(|i| rec.poses_at_max(i).map(|p| (i, p))) {
        Some((i, pam)) => {
            let dev = pam
                .rotations
                .iter()
                .skip(1)
                .flat_map(|r| {
                    (0..3).map(move |a| {
                        (r.matrix().column(a) - pam.rotations[0].matrix().column(a)).norm()
                    })
                })
                .fold(0.0f64, f64::max);
            let magnify = nice_floor(0.3 / dev.max(1e-300));
            let t = pam.k as f64 * rec.period_s();
            panels.push(frames_panel(
                format!("k = {}, true scale", pam.k),
                &proj,
                methods,
                &pam.rotations,
                1.0,
            ));
            panels.push(frames_panel(
                format!("k = {}, deviations from {reference} × {magnify}", pam.k),
                &proj,
                methods,
                &pam.rotations,
                magnify,
            ));
            notes.push(format!(
                "k = {} (t = {} s) is where {} differs most from {reference}; on the right the deviations are magnified {magnify} times.",
                pam.k,
                sig(t, 6),
                methods[i].name(),
            ));
            for (j, method) in methods.iter().enumerate().skip(1) {
                if let Some((d, k)) = max_of(input, j) {
                    let here = so3_distance(&pam.rotations, 0, j);
                    notes.push(format!(
                        "d({reference}, {}) = {} rad ({}°) here; its own largest is {} rad at k = {k}.",
                        method.name(),
                        sig(here, 4),
                        sig(here.to_degrees(), 3),
                        sig(d, 4),
                    ));
                }
            }
        }
        None => {
            let mut p = Panel::new("No rival method was planned", "", "");
            p.x_range = Some((-1.0, 1.0));
            p.y_range = Some((-1.0, 1.0));
            panels.push(p);
            notes.push("Only one method: nothing to compare.".into());
        }
    }
    notes.push(format!(
        "Tool axes from one origin, projected on {}.",
        proj.name
    ));
    let title =
        "Tool frames of every method at the tick of largest difference (Fig. 12)".to_string();
    let height = 540 + 20 * notes.len() as u32;
    let rows = [panels.len()];
    let svg = figure(height, &title, &rows, &panels, &notes)?;
    Ok(Figure {
        file: "figures/poses-at-max.svg".into(),
        title,
        caption: "The frames of all methods at the tick where they differ most, from one origin: at true scale they coincide; the right panel magnifies the deviations so their direction shows.".to_string(),
        svg,
    })
}

fn so3_distance(rotations: &[Rotation3<f64>], a: usize, b: usize) -> f64 {
    match (rotations.get(a), rotations.get(b)) {
        (Some(x), Some(y)) => crate::so3::distance(x, y),
        _ => f64::NAN,
    }
}

fn rate(input: &ReportInput<'_>, axis: usize) -> Result<Figure, ReportError> {
    let rec = input.recorder;
    let methods = rec.methods();
    let name = ["x", "y", "z"][axis];
    let fig = [13, 14, 15][axis];
    let title = format!(
        "Rate of the rotation vector, {name} component: (ω_k − ω_{{k−1}}) / T (eq. 28, Fig. {fig})"
    );
    let mut panel = Panel::new(
        "the paper's \"angular acceleration\"; not the tool's angular acceleration (ERRATA.md)",
        x_desc(X::Tick),
        format!("dω_{name}/dt (rad/s)"),
    );
    panel.x_range = Some(tick_range(rec, X::Tick));
    for i in 0..methods.len() {
        panel.curves.push(curve(
            rec,
            Series::PaperRate(i, axis),
            X::Tick,
            1.0,
            Some(method_label(methods, i)),
            method_colour(i),
            method_width(i),
        ));
    }
    panel.ref_lines = phase_lines(input, X::Tick);
    let notes = vec![
        "ω_k = vee(log A_k) is the principal rotation vector; its rate is not the physical angular acceleration (see angular-acceleration.svg).".to_string(),
        binning_note(rec),
    ];
    let svg = figure(500, &title, &[1], &[panel], &notes)?;
    Ok(Figure {
        file: format!("figures/rate-{name}.svg"),
        title,
        caption: format!(
            "The {name} component of the paper's rate of eq. (28): for Algorithm 1 a trapezoid in time like the speed (rise to N0, flat, fall after N1). It is the rate of the rotation vector, not an angular acceleration."
        ),
        svg,
    })
}

fn angular(input: &ReportInput<'_>, acceleration: bool) -> Result<Figure, ReportError> {
    let rec = input.recorder;
    let methods = rec.methods();
    let (title, file, unit, symbol) = if acceleration {
        (
            "Physical angular acceleration of the tool in the platform frame",
            "figures/angular-acceleration.svg",
            "rad/s²",
            "α",
        )
    } else {
        (
            "Physical angular velocity of the tool in the platform frame",
            "figures/angular-velocity.svg",
            "rad/s",
            "Ω",
        )
    };
    let mut panels = Vec::new();
    for (axis, name) in ["x", "y", "z"].iter().enumerate() {
        let mut panel = Panel::new(
            format!("{name} component"),
            x_desc(X::Tick),
            format!("{symbol}_{name} ({unit})"),
        );
        panel.x_range = Some(tick_range(rec, X::Tick));
        for i in 0..methods.len() {
            let series = if acceleration {
                Series::AngularAcceleration(i, axis)
            } else {
                Series::AngularVelocity(i, axis)
            };
            panel.curves.push(curve(
                rec,
                series,
                X::Tick,
                1.0,
                Some(method_label(methods, i)),
                method_colour(i),
                method_width(i),
            ));
        }
        panel.ref_lines = phase_lines(input, X::Tick);
        panels.push(panel);
    }
    let notes = vec![
        if acceleration {
            "α_k = (Ω_k − Ω_{k−1}) / T, the backward difference of the angular velocity."
                .to_string()
        } else {
            "Ω_k = vee(log(A_k A_{k−1}ᵀ)) / T, the tool's angular velocity in the platform frame."
                .to_string()
        },
        binning_note(rec),
    ];
    let svg = figure(960, title, &[1, 1, 1], &panels, &notes)?;
    Ok(Figure {
        file: file.into(),
        title: title.into(),
        caption: if acceleration {
            "Backward difference of the angular velocity, per axis: steps at N0 and N1 are the profile's; a spike anywhere else is a jump in orientation.".to_string()
        } else {
            "The tool's real angular velocity, per axis: smooth curves that follow the speed profile, no jumps, and close agreement between methods.".to_string()
        },
        svg,
    })
}

fn joints(input: &ReportInput<'_>, velocity: bool) -> Result<Figure, ReportError> {
    let rec = input.recorder;
    let limits = rec.joint_limits();
    let counts = rec.limit_counts();
    let (title, file, unit) = if velocity {
        (
            "Joint speeds against their limits (Fig. 10)",
            "figures/joint-velocities.svg",
            "deg/s",
        )
    } else {
        (
            "Joint angles against their limits (Fig. 9)",
            "figures/joints.svg",
            "deg",
        )
    };
    let deg = 1f64.to_degrees();
    let mut panels = Vec::new();
    let mut beyond = Vec::new();
    for j in 0..6 {
        let series = if velocity {
            Series::JointVelocity(j)
        } else {
            Series::Joint(j)
        };
        let base = curve(rec, series, X::Time, deg, None, method_colour(0), 2);
        let (lo, hi) = match limits {
            Some(l) if velocity => (-l.velocity_rad_s[j] * deg, l.velocity_rad_s[j] * deg),
            Some(l) => (l.position_rad[j][0] * deg, l.position_rad[j][1] * deg),
            None => (f64::NAN, f64::NAN),
        };
        let outside: Vec<(f64, f64)> = base
            .points
            .iter()
            .copied()
            .filter(|p| p.1 < lo || p.1 > hi)
            .collect();
        let count = if velocity {
            counts.velocity[j]
        } else {
            counts.position[j]
        };
        if count > 0 {
            beyond.push(format!("J{}: {count} ticks", j + 1));
        }
        let symbol = if velocity { "q̇" } else { "q" };
        for zoomed in [false, true] {
            let mut panel = Panel::new(
                if zoomed {
                    format!("J{}, zoomed to its motion", j + 1)
                } else if lo.is_finite() {
                    format!(
                        "J{} and its limits [{}, {}] {unit}",
                        j + 1,
                        sig(lo, 4),
                        sig(hi, 4)
                    )
                } else {
                    format!("J{} (no limits given)", j + 1)
                },
                x_desc(X::Time),
                format!("{symbol}{} ({unit})", j + 1),
            );
            panel.x_range = Some(tick_range(rec, X::Time));
            let (dmin, dmax) = base
                .points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.1), b.max(p.1))
                });
            if zoomed {
                panel.y_range = Some(padded((dmin, dmax), 0.08));
            } else if lo.is_finite() && hi.is_finite() {
                panel.y_range = Some(padded((dmin.min(lo), dmax.max(hi)), 0.08));
            }
            panel.curves.push(Curve {
                label: None,
                colour: base.colour,
                width: base.width,
                points: base.points.clone(),
            });
            if lo.is_finite() && hi.is_finite() {
                let (ylo, yhi) = panel.y_range.unwrap_or((lo, hi));
                for (v, name) in [(lo, "lower"), (hi, "upper")] {
                    if !zoomed || (ylo..=yhi).contains(&v) {
                        panel.ref_lines.push(RefLine::Horizontal(
                            v,
                            LIMIT_COLOUR,
                            format!("{name} limit {}", sig(v, 4)),
                        ));
                    }
                }
            }
            if !outside.is_empty() {
                panel.scatters.push(Scatter {
                    label: Some("beyond the limit".into()),
                    colour: LIMIT_COLOUR,
                    radius: 4,
                    points: outside.clone(),
                    cross: true,
                });
            }
            panels.push(panel);
        }
    }
    let notes = vec![
        if limits.is_none() {
            "No joint limits were given.".to_string()
        } else if beyond.is_empty() {
            "No tick beyond a limit.".to_string()
        } else {
            format!("Ticks beyond a limit (marked ×): {}.", beyond.join(", "))
        },
        binning_note(rec),
    ];
    let svg = figure(1260, title, &[2; 6], &panels, &notes)?;
    Ok(Figure {
        file: file.into(),
        title: title.into(),
        caption: if velocity {
            "Each joint's speed with its limits dashed (left) and zoomed (right): look for smooth curves inside the limits; a spike is a branch change or a wrist singularity; ticks beyond a limit are marked ×.".to_string()
        } else {
            "Each joint's angle with its limits dashed (left) and zoomed (right): look for smooth curves well inside the limits; a jump means a branch change; ticks beyond a limit are marked ×.".to_string()
        },
        svg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_section_in_y_constant_is_drawn_in_the_x_z_plane() {
        let pts: Vec<_> = (0..50)
            .map(|i| {
                let x = i as f64;
                Vector3::new(x, 3.0, 0.01 * x * x)
            })
            .collect();
        let p = projection(&pts);
        assert_eq!(p.name, "the x-z plane (y constant)");
        assert_eq!((p.u, p.w), (Vector3::x(), Vector3::z()));
        // a straight line along x: also the x-z plane
        let line: Vec<_> = (0..5).map(|i| Vector3::new(i as f64, 1.0, 2.0)).collect();
        assert_eq!(projection(&line).name, "the x-z plane (y constant)");
        // a tilted plane: the best-fit one, with unit, orthogonal screen axes
        let tilted: Vec<_> = (0..50)
            .map(|i| {
                let x = i as f64;
                Vector3::new(x, x, 0.01 * x * x)
            })
            .collect();
        let p = projection(&tilted);
        assert!(p.name.starts_with("the best-fit plane"));
        assert!((p.u.norm() - 1.0).abs() < 1e-12 && (p.w.norm() - 1.0).abs() < 1e-12);
        assert!(p.u.dot(&p.w).abs() < 1e-12);
    }

    #[test]
    fn numbers_keep_their_significant_digits() {
        assert_eq!(sig(100.0, 6), "100");
        assert_eq!(sig(0.001, 4), "0.001");
        assert_eq!(sig(1004.9, 7), "1004.9");
        assert_eq!(sig(0.338499123, 6), "0.338499");
        assert_eq!(sig(6.1234e-9, 3), "6.12e-9");
        assert_eq!(sig(1e-9, 3), "1e-9");
        assert_eq!(sig(0.0, 3), "0");
        assert_eq!(nice_floor(437.0), 200.0);
        assert_eq!(nice_floor(0.2), 1.0);
        assert_eq!(nice_floor(55.0), 50.0);
        assert_eq!(max_label(6.124e-3, 5524), "max 6.1240e-3 rad at k = 5524");
    }

    #[test]
    fn distinct_cells_drop_only_repeated_pixels() {
        let pts = vec![(0.0, 0.0), (0.1, 0.0), (1.0, 0.0), (0.0, 0.0)];
        assert_eq!(distinct_cells(pts.clone().into_iter(), 1.0, true).len(), 3);
        assert_eq!(distinct_cells(pts.into_iter(), 1.0, false).len(), 2);
    }
}
