//! The poses of every method where they differ most (the paper's Fig. 12).

use super::*;

pub(super) fn frames_panel(
    title: String,
    proj: &Projection,
    methods: &Methods,
    rotations: &PerMethod<Rotation3<f64>>,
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
    let reference = &rotations.primary;
    for (i, r) in rotations.all().enumerate() {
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
pub(super) fn axis_name(desc: &str) -> String {
    desc.trim_end_matches(" (mm)").to_string()
}

pub(super) fn poses_at_max(input: &ReportInput<'_>) -> Result<Figure, ReportError> {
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
            let own = &pam.rotations.primary;
            let dev = pam
                .rotations
                .rivals
                .iter()
                .flat_map(|r| {
                    (0..3).map(move |a| (r.matrix().column(a) - own.matrix().column(a)).norm())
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
                methods.all().nth(i).map_or("?", Method::name),
            ));
            // rival j is series j + 1 of the recorder
            let rivals = methods.rivals.iter().zip(&pam.rotations.rivals);
            for (j, (method, rotation)) in rivals.enumerate() {
                if let Some((d, k)) = max_of(input, j + 1) {
                    let here = crate::so3::distance(own, rotation);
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
            return nothing_to_compare(
                "figures/poses-at-max.svg",
                "Tool frames of every method at the tick of largest difference (Fig. 12)".into(),
                methods,
                "no tick of largest difference to draw",
            );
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
