//! The physical angular velocity and acceleration of the tool.

use super::*;

pub(super) fn angular(input: &ReportInput<'_>, acceleration: bool) -> Result<Figure, ReportError> {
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
            x_desc(X::Time),
            format!("{symbol}_{name} ({unit})"),
        );
        panel.x_range = Some(tick_range(rec, X::Time));
        for i in 0..methods.len() {
            let series = if acceleration {
                Series::AngularAcceleration(i, axis)
            } else {
                Series::AngularVelocity(i, axis)
            };
            panel.curves.push(curve(
                rec,
                series,
                X::Time,
                1.0,
                Some(method_label(methods, i)),
                method_colour(i),
                method_width(i),
            ));
        }
        panel.ref_lines = phase_lines(input, X::Time);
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
