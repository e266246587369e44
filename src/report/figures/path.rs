//! The path figure: the fitted curve, the measured points and the tool frames in the plane that shows them best.

use super::*;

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
    pub(super) fn at(&self, p: &Vector3<f64>) -> (f64, f64) {
        (p.dot(&self.u), p.dot(&self.w))
    }
}

pub(super) fn fmt_vec(v: &Vector3<f64>) -> String {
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
pub(super) fn distinct_cells(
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

pub(super) fn path_points(input: &ReportInput<'_>) -> Vec<Vector3<f64>> {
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

pub(super) fn path(input: &ReportInput<'_>) -> Result<Figure, ReportError> {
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
    let step = rec.n().div_ceil(crate::report::TRIADS).max(1);
    let notes = vec![
        format!(
            "Tool frame every {step} ticks and at the last: x axis red, y green, z blue, {} mm long; projected on {}.",
            sig(triad_len, 3),
            proj.name
        ),
        match input.summary.fit.as_ref() {
            Some(f) => format!(
                "Fit: {}{}, {} points, RMS residual {} mm, largest {} mm.",
                f.quality.kind,
                f.quality.degree.map(|d| format!(" of degree {d}")).unwrap_or_default(),
                f.points,
                sig(f.quality.rms_mm, 3),
                sig(f.quality.max_mm, 3)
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

pub(super) fn unit_or(v: &Vector3<f64>, fallback: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n > 1e-12 && n.is_finite() {
        v / n
    } else {
        fallback
    }
}

pub(super) fn any_perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    let a = if v.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    unit_or(&v.cross(&a), Vector3::z())
}
