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
