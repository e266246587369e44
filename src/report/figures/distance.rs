//! The method-to-method distance figure (eq. 15).

use super::*;

/// The largest distance of rival i: the summary's when it has the rival, else the recorder's.
pub(super) fn max_of(input: &ReportInput<'_>, i: usize) -> Option<(f64, u64)> {
    let rec = input.recorder;
    let name = rec.methods().all().nth(i)?.name();
    if let Some(c) = input.summary.comparison.get(name) {
        return Some((c.max_distance_rad, c.at));
    }
    rec.poses_at_max(i).map(|p| (p.distance_rad, p.k))
}

/// The label of a marked maximum: `max 6.1240e-3 rad at k = 5524`.
pub(crate) fn max_label(d: f64, k: u64) -> String {
    format!("max {d:.4e} rad at k = {k}")
}

pub(super) fn distance(input: &ReportInput<'_>) -> Result<Figure, ReportError> {
    let rec = input.recorder;
    let methods = rec.methods();
    let reference = reference_name(methods);
    let title = format!("Geodesic distance of each method from {reference} (eq. 15, Fig. 11)");
    if methods.len() < 2 {
        return nothing_to_compare(
            "figures/distance.svg",
            title,
            methods,
            "no distance between methods to draw",
        );
    }
    let mut panel = Panel::new(
        format!("d(A_k of {reference}, A_k of the method) = |log(A_kᵀ A'_k)|"),
        x_desc(X::Time),
        "distance (rad)",
    );
    panel.x_range = Some(tick_range(rec, X::Time));
    let mut maxima = Vec::new();
    for (i, method) in methods.all().enumerate().skip(1) {
        panel.curves.push(curve(
            rec,
            Series::Distance(i),
            X::Time,
            1.0,
            Some(method.name().to_string()),
            method_colour(i),
            2,
        ));
        if let Some((d, k)) = max_of(input, i) {
            panel.marks.push(Mark {
                at: (k as f64 * rec.period_s(), d),
                colour: method_colour(i),
                label: max_label(d, k),
            });
            maxima.push(format!("{}: {}", method.name(), max_label(d, k)));
        }
    }
    {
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

/// A figure of one method's plan, where a comparison has nothing to draw: its title and a
/// line saying so, no empty axes.
pub(super) fn nothing_to_compare(
    file: &str,
    title: String,
    methods: &Methods,
    what: &str,
) -> Result<Figure, ReportError> {
    let only = methods.primary.name();
    let note = format!(
        "Only one method was planned ({only}): {what}. List more under orientation.compare to compare them."
    );
    let svg = figure(90, &title, &[], &[], std::slice::from_ref(&note))?;
    Ok(Figure {
        file: file.into(),
        title,
        caption: note,
        svg,
    })
}

/// 1, 2 or 5 times a power of ten, at most x (at least 1).
pub(super) fn nice_floor(x: f64) -> f64 {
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
