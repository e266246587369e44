//! The equivalent-axes figure (section 3.3.1): K̂_k of every method and the plane of ω_0 and ω_N.

use super::*;

pub(super) fn axes(input: &ReportInput<'_>) -> Result<Figure, ReportError> {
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

    let mut sphere = sphere_panel(normal.is_some(), (m, p, view), &screen);
    // the zoom: seen from outside the sphere along the mean axis m, so the plane of ω_0 and
    // ω_N is the horizontal line and leaving it shows as height
    let mut zoom = Panel::new(
        "Zoom along the mean axis: the plane is the horizontal line",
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
    zoom_range(&mut zoom, normal.is_some());

    let off = off_plane_panel(rec, normal.is_some());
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
        caption: if methods.contains(Method::LieAlgebra) {
            format!(
                "Algorithm 1 keeps K̂_k in the plane of ω_0 and ω_N (zoom and lower panel: K̂·n = 0 to round-off); a rival that leaves the plane shows as height. Coplanarity residual: {}.",
                residuals.join(", ")
            )
        } else {
            format!(
                "K̂_k of {} against the plane of ω_0 and ω_N: leaving the plane shows as height in the zoom and the lower panel. Coplanarity residual: {}.",
                methods.all().map(|m| m.name()).collect::<Vec<_>>().join(", "),
                residuals.join(", ")
            )
        },
        svg,
    })
}

/// The unit sphere seen along `view` (orthographic, `screen` its projection): its outline, the
/// plane of ω_0 and ω_N (or, without one, a great circle through K̂_0) spanned by `m` and `p`,
/// its hidden half dotted, and the frame's axes.
fn sphere_panel(
    has_plane: bool,
    (m, p, view): (Vector3<f64>, Vector3<f64>, Vector3<f64>),
    screen: &impl Fn(&Vector3<f64>) -> (f64, f64),
) -> Panel {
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
        label: Some(if has_plane {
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
    sphere
}

/// K̂_k · n of every method along the plan, or a note that ω_0 ∥ ω_N span no plane.
fn off_plane_panel(rec: &Recorder, has_plane: bool) -> Panel {
    let methods = rec.methods();
    let mut off = Panel::new("Out of the plane: K̂_k · n", x_desc(X::Time), "K̂ · n (1)");
    off.x_range = Some(tick_range(rec, X::Time));
    if has_plane {
        for i in 0..methods.len() {
            off.curves.push(curve(
                rec,
                Series::OutOfPlane(i),
                X::Time,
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
    off
}

/// The zoom's x range, its curves' with a margin, and the plane's line when there is a plane.
fn zoom_range(zoom: &mut Panel, has_plane: bool) {
    let (lo, hi) = zoom
        .curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    let (lo, hi) = padded((lo, hi), 0.12);
    zoom.x_range = Some((lo, hi));
    if has_plane {
        zoom.ref_lines
            .push(RefLine::Horizontal(0.0, GREY, String::new()));
    }
}
