//! The profile figure: speed and acceleration of the quantised trapezoid (eqs. 16-21).

use super::*;
use crate::io::summary::{RequestedLimits, Summary};

pub(super) fn profile(input: &ReportInput<'_>) -> Result<Figure, ReportError> {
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
    limit_lines(&mut speed, &mut accel, &s.requested);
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
    let mut panels = vec![speed, accel];
    let mut rows = vec![1, 1];
    let mut notes = notes;
    ramp_insets(input, &mut panels, &mut rows, &mut notes);
    let height = 360 * rows.len() as u32;
    let svg = figure(height, &title, &rows, &panels, &notes)?;
    Ok(Figure {
        file: "figures/profile.svg".into(),
        title,
        caption: caption(s),
        svg,
    })
}

/// The speed and acceleration limits asked for, dashed red, and, when auto_slow scaled them
/// (`r.speed_scale` < 1), the ones planned to, grey.
fn limit_lines(speed: &mut Panel, accel: &mut Panel, r: &RequestedLimits) {
    // the limits asked for and, when auto_slow scaled them, the ones planned to
    let scaled = r.speed_scale < 1.0;
    speed.limit_line(
        r.max_velocity_mm_s,
        LIMIT_COLOUR,
        format!("limit v = {} mm/s", sig(r.max_velocity_mm_s, 6)),
    );
    for sign in [1.0, -1.0] {
        accel.limit_line(
            sign * r.max_acceleration_mm_s2,
            LIMIT_COLOUR,
            format!(
                "limit a = {} mm/s²",
                sig(sign * r.max_acceleration_mm_s2, 6)
            ),
        );
    }
    if scaled {
        let v = r.max_velocity_mm_s * r.speed_scale;
        let a = r.max_acceleration_mm_s2 * r.speed_scale * r.speed_scale;
        speed.limit_line(
            v,
            GREY,
            format!("slowed to {} mm/s (× {})", sig(v, 6), sig(r.speed_scale, 4)),
        );
        for sign in [1.0, -1.0] {
            accel.limit_line(
                sign * a,
                GREY,
                format!("slowed to {} mm/s²", sig(sign * a, 6)),
            );
        }
    }
}

/// The ramps drawn tick by tick in insets (a row of two panels and a note) when they are too
/// narrow to see on the whole run.
fn ramp_insets(
    input: &ReportInput<'_>,
    panels: &mut Vec<Panel>,
    rows: &mut Vec<usize>,
    notes: &mut Vec<String>,
) {
    let rec = input.recorder;
    let s = input.summary;
    let blue = method_colour(0);
    // a ramp narrower than about 25 px of the 900 px plot is invisible: draw both ramps
    // tick by tick beside each other
    if s.n_accel > 0 && s.n_accel.saturating_mul(40) < s.n {
        let (head, tail) = rec.ramps();
        let span = (2 * s.n_accel).min(crate::report::recorder::RAMP_TICKS - 1);
        let t = rec.period_s();
        for (name, ticks, from) in [("start", head, 0), ("end", tail, s.n.saturating_sub(span))] {
            let mut inset = Panel::new(
                format!("Inset: the {name} ramp, ticks {from} to {}", from + span),
                x_desc(X::Time),
                "v (mm/s)",
            );
            inset.curves.push(Curve {
                label: None,
                colour: blue,
                width: 2,
                points: ticks
                    .iter()
                    .filter(|p| p.0 >= from && p.0 <= from + span)
                    .map(|p| (p.0 as f64 * t, p.1))
                    .collect(),
            });
            inset.x_range = Some((from as f64 * t, (from + span) as f64 * t));
            inset.ref_lines = phase_lines(input, X::Time)
                .into_iter()
                .filter(|r| matches!(r, RefLine::Vertical(x, _) if *x >= from as f64 * t && *x <= (from + span) as f64 * t))
                .collect();
            panels.push(inset);
        }
        rows.push(2);
        notes.push(format!(
            "The ramps last {} of the {} ticks: the insets draw each tick of them.",
            s.n_accel, s.n
        ));
    }
}

/// The figure's caption: what the profile's shape should look like.
fn caption(s: &Summary) -> String {
    if let Some(slow) = &s.slowdown {
        let slowest = slow
            .stretches
            .iter()
            .min_by(|a, b| a.speed_mm_s.total_cmp(&b.speed_mm_s));
        format!(
            "Slowed only where needed (slowdown = \"local\"): {} stretch{} of the path below the speed limit{}, at the highest speed the limits allow elsewhere (up to {} mm/s), changing speed at up to ±{} mm/s²; the limits are dashed red.",
            slow.stretches.len(),
            if slow.stretches.len() == 1 { "" } else { "es" },
            slowest.map_or(String::new(), |st| format!(
                " (the slowest at {} mm/s from {} to {} mm, {} binding)",
                sig(st.speed_mm_s, 6),
                sig(st.from_mm, 6),
                sig(st.to_mm, 6),
                st.binding.name()
            )),
            sig(s.velocity_mm_s, 6),
            sig(s.acceleration_mm_s2, 6)
        )
    } else if s.s_curve.is_some() {
        format!(
            "The s-curve: speed rising smoothly for N0 = {} ticks to {} mm/s, {}falling symmetrically; the acceleration ramps at the jerk limit up to ±{} mm/s²; the limits are dashed red.",
            s.n_accel,
            sig(s.velocity_mm_s, 6),
            if s.n_cruise > 0 { format!("flat for {} ticks, ", s.n_cruise) } else { "with no cruise, ".to_string() },
            sig(s.acceleration_mm_s2, 6)
        )
    } else if s.n_cruise == 0 {
        format!(
            "A triangle, no cruise (the path is too short to reach the speed limit): speed rising linearly for N0 = {} ticks to {} mm/s and falling symmetrically; the acceleration is a step of ±{} mm/s²; the limits are dashed red.",
            s.n_accel,
            sig(s.velocity_mm_s, 6),
            sig(s.acceleration_mm_s2, 6)
        )
    } else {
        format!(
            "Look for a clean trapezoid: speed rising linearly for N0 = {} ticks, flat at {} mm/s, falling symmetrically from N1 = {}; the acceleration is a step of ±{} mm/s² and zero during the cruise; the limits are dashed red.",
            s.n_accel,
            sig(s.velocity_mm_s, 6),
            s.n_accel + s.n_cruise,
            sig(s.acceleration_mm_s2, 6)
        )
    }
}
