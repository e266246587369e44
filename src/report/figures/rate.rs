//! The paper's rate of eq. (28), one axis a figure (Figs. 13-15).

use super::*;

pub(super) fn rate(input: &ReportInput<'_>, axis: usize) -> Result<Figure, ReportError> {
    let rec = input.recorder;
    let methods = rec.methods();
    let name = ["x", "y", "z"][axis];
    let fig = [13, 14, 15][axis];
    let title = format!(
        "Rate of the rotation vector, {name} component: (ω_k − ω_{{k−1}}) / T (eq. 28, Fig. {fig})"
    );
    let mut panel = Panel::new(
        "the paper's \"angular acceleration\"; not the tool's angular acceleration (ERRATA.md)",
        x_desc(X::Time),
        format!("dω_{name}/dt (rad/s)"),
    );
    panel.x_range = Some(tick_range(rec, X::Time));
    // a component that is round-off is so against the largest of the three
    panel.roundoff_reference = Some(
        (0..methods.len())
            .flat_map(|i| (0..3).map(move |a| Series::PaperRate(i, a)))
            .filter_map(|series| rec.envelope(series))
            .map(|e| e.min.abs().max(e.max.abs()))
            .filter(|m| m.is_finite())
            .fold(0.0, f64::max),
    );
    for i in 0..methods.len() {
        panel.curves.push(curve(
            rec,
            Series::PaperRate(i, axis),
            X::Time,
            1.0,
            Some(method_label(methods, i)),
            method_colour(i),
            method_width(i),
        ));
    }
    panel.ref_lines = phase_lines(input, X::Time);
    let notes = vec![
        "ω_k = vee(log A_k) on the branch continuous from tick to tick (no 2π/T jump at a half turn).".to_string(),
        "Its rate is not the physical angular acceleration (see angular-acceleration.svg).".to_string(),
        binning_note(rec),
    ];
    let svg = figure(520, &title, &[1], &[panel], &notes)?;
    Ok(Figure {
        file: format!("figures/rate-{name}.svg"),
        title,
        caption: if methods.contains(Method::LieAlgebra) {
            format!(
                "The {name} component of the paper's rate of eq. (28): for Algorithm 1 {} in time like the speed. It is the rate of the rotation vector (on its continuous branch), not an angular acceleration.",
                shape(input)
            )
        } else {
            format!(
                "The {name} component of the paper's rate of eq. (28) for {}: the rate of the rotation vector (on its continuous branch), not an angular acceleration.",
                methods.all().map(|m| m.name()).collect::<Vec<_>>().join(", ")
            )
        },
        svg,
    })
}
