//! The joints, joint speeds and joint accelerations against their limits (Figs. 9-10).

use super::*;

/// Which joint quantity a figure draws.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum JointKind {
    Angle,
    Velocity,
    Acceleration,
}

pub(super) fn joints(input: &ReportInput<'_>, kind: JointKind) -> Result<Figure, ReportError> {
    let rec = input.recorder;
    let limits = rec.joint_limits();
    let counts = rec.limit_counts();
    let velocity = kind == JointKind::Velocity;
    let (title, file, unit) = match kind {
        JointKind::Velocity => (
            "Joint speeds against their limits (Fig. 10)",
            "figures/joint-velocities.svg",
            "deg/s",
        ),
        JointKind::Angle => (
            "Joint angles against their limits (Fig. 9)",
            "figures/joints.svg",
            "deg",
        ),
        JointKind::Acceleration => (
            "Joint accelerations against their limits",
            "figures/joint-accelerations.svg",
            "deg/s²",
        ),
    };
    let deg = 1f64.to_degrees();
    let mut panels = Vec::new();
    let mut beyond = Vec::new();
    for j in 0..6 {
        let series = match kind {
            JointKind::Angle => Series::Joint(j),
            JointKind::Velocity => Series::JointVelocity(j),
            JointKind::Acceleration => Series::JointAcceleration(j),
        };
        let base = curve(rec, series, X::Time, deg, None, method_colour(0), 2);
        let (lo, hi) = match (limits, kind) {
            (Some(l), JointKind::Velocity) => {
                (-l.velocity_rad_s[j] * deg, l.velocity_rad_s[j] * deg)
            }
            (Some(l), JointKind::Angle) => (l.position_rad[j][0] * deg, l.position_rad[j][1] * deg),
            (Some(l), JointKind::Acceleration) => match l.acceleration_rad_s2 {
                Some(a) => (-a[j] * deg, a[j] * deg),
                None => (f64::NAN, f64::NAN),
            },
            (None, _) => (f64::NAN, f64::NAN),
        };
        let outside: Vec<(f64, f64)> = base
            .points
            .iter()
            .copied()
            .filter(|p| p.1 < lo || p.1 > hi)
            .collect();
        let count = match kind {
            JointKind::Angle => counts.position[j],
            JointKind::Velocity => counts.velocity[j],
            JointKind::Acceleration => counts.acceleration[j],
        };
        if count > 0 {
            beyond.push(format!("J{}: {count} ticks", j + 1));
        }
        let symbol = match kind {
            JointKind::Angle => "q",
            JointKind::Velocity => "q̇",
            JointKind::Acceleration => "q̈",
        };
        // the largest |value| (the envelope keeps every bin's extremes, so it is the run's)
        let peak = base
            .points
            .iter()
            .copied()
            .filter(|p| p.1.is_finite())
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));

        let trace = JointTrace {
            j,
            base,
            lo,
            hi,
            peak,
            outside,
            symbol,
            unit,
        };
        for zoomed in [false, true] {
            panels.push(joint_panel(rec, &trace, zoomed));
        }
    }
    let notes = vec![
        if limits.is_none()
            || (kind == JointKind::Acceleration
                && limits.is_some_and(|l| l.acceleration_rad_s2.is_none()))
        {
            "No limits were given for these.".to_string()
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
        caption: if kind == JointKind::Acceleration {
            "Each joint's acceleration, the backward difference of its speed, with its limits dashed when the robot has them (left) and zoomed (right); the largest is marked; ticks beyond a limit are marked ×.".to_string()
        } else if velocity {
            "Each joint's speed with its limits dashed (left) and zoomed (right): look for smooth curves inside the limits; a spike is a branch change or a wrist singularity; ticks beyond a limit are marked ×.".to_string()
        } else {
            "Each joint's angle with its limits dashed (left) and zoomed (right): look for smooth curves well inside the limits; a jump means a branch change; ticks beyond a limit are marked ×.".to_string()
        },
        svg,
    })
}

/// One joint's recorded trace (deg, deg/s or deg/s² against time) and what its panels mark:
/// its limits `lo`, `hi` (NaN without), its largest |value|, the points beyond a limit.
struct JointTrace {
    j: usize,
    base: Curve,
    lo: f64,
    hi: f64,
    peak: Option<(f64, f64)>,
    outside: Vec<(f64, f64)>,
    symbol: &'static str,
    unit: &'static str,
}

/// The panel of one joint: with its limits, or `zoomed` to its motion.
fn joint_panel(rec: &Recorder, trace: &JointTrace, zoomed: bool) -> Panel {
    let &JointTrace {
        j,
        ref base,
        lo,
        hi,
        peak,
        ref outside,
        symbol,
        unit,
    } = trace;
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
    // a limit beyond the plot's scale (a joint limit of 1e308: unbounded) stays out of the
    // range, and `limit_line` says so in the title instead of drawing it
    if zoomed {
        panel.y_range = Some(padded((dmin, dmax), 0.08));
    } else if on_scale(lo, (dmin, dmax)) && on_scale(hi, (dmin, dmax)) {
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
                panel.limit_line(v, LIMIT_COLOUR, format!("{name} limit {}", sig(v, 4)));
            }
        }
    }
    if let Some((t, v)) = peak {
        panel.marks.push(Mark {
            at: (t, v),
            colour: DARK,
            label: format!(
                "max |{symbol}{}| {} at {} s",
                j + 1,
                sig(v.abs(), 4),
                sig(t, 4)
            ),
        });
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
    panel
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
