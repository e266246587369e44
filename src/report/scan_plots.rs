//! A scan's time plots, drawn from its [`ScanRecorder`] with the plan report's chart routine
//! (`plot/`: sub-pixel curves, limit lines, distinct tick labels, the round-off rule), the
//! phases shaded behind every panel:
//!
//! - `figures/scan-speeds.svg`: the probe speed relative to the part against
//!   `motion.max_velocity_mm_s` (lines) and `transitions.max_velocity_mm_s` (between lines),
//!   the tool speed relative to the robot base (no limit: reported), the angular speed
//!   relative to the part and to the base against `motion.max_angular_velocity_deg_s`;
//! - `figures/scan-axes.svg` (with a track or a rotary): the track position against
//!   `track.limits_mm` and its speed against ±`track.max_velocity_mm_s`, the rotary angle
//!   against `rotary.limits_deg` and its speed against ±`rotary.max_velocity_deg_s`, whatever
//!   the ticks say (constant on a line or moving during it);
//! - `figures/scan-joints.svg` (with a robot): each joint's angle against its limits and its
//!   speed against ±its limit.
//!
//! Each panel marks its largest |value| (the envelope keeps every bin's extremes, so it is
//! the scan's, and the summary's check).

use plotters::prelude::RGBColor;

use super::figures::{sig, Figure};
use super::plot::{figure, method_colour, padded, Band, Curve, Mark, Panel, RefLine, LIMIT_COLOUR};
use super::scan_recorder::{ScanRecorder, ScanSeries};
use super::ReportError;
use crate::tick::Phase;

/// The time plots' files, in page order (the axes and joints figures only when the scan has
/// a track or rotary, and a robot).
pub const SCAN_PLOT_FILES: [&str; 3] = [
    "figures/scan-speeds.svg",
    "figures/scan-axes.svg",
    "figures/scan-joints.svg",
];

/// The background colour of each phase's bands (light: the curves and limits stay legible).
pub fn phase_colour(phase: Phase) -> RGBColor {
    match phase {
        Phase::Scan => RGBColor(222, 235, 247),
        Phase::Retract => RGBColor(253, 228, 200),
        Phase::Transit => RGBColor(222, 242, 214),
        Phase::Approach => RGBColor(238, 228, 246),
    }
}

/// [`phase_colour`] as `#RRGGBB`, as the SVG writes it (tests find the bands by it).
pub fn phase_colour_hex(phase: Phase) -> String {
    let RGBColor(r, g, b) = phase_colour(phase);
    format!("#{r:02X}{g:02X}{b:02X}")
}

const DARK: RGBColor = RGBColor(30, 30, 30);

/// The phase bands in seconds: each run of ticks first..=last spans [first·T, (last + 1)·T],
/// so neighbouring bands meet.
fn bands(rec: &ScanRecorder<'_>) -> Vec<Band> {
    let t = rec.period_s();
    rec.phase_runs()
        .into_iter()
        .map(|r| Band {
            x0: r.first as f64 * t,
            x1: (r.last + 1) as f64 * t,
            colour: phase_colour(r.phase),
        })
        .collect()
}

/// What the background and the drawing mean, for every figure's foot.
fn notes(rec: &ScanRecorder<'_>) -> Vec<String> {
    let runs = rec.phase_runs();
    let count = |p: Phase| runs.iter().filter(|r| r.phase == p).count();
    let ticks = rec.ticks();
    vec![
        format!(
            "Background: on a line (blue, {} runs), retract (orange, {}), transit (green, {}), approach (purple, {}).",
            count(Phase::Scan),
            count(Phase::Retract),
            count(Phase::Transit),
            count(Phase::Approach)
        ),
        if ticks <= rec.columns() as u64 {
            format!("Every one of the {ticks} ticks is drawn.")
        } else {
            format!(
                "{ticks} ticks in {} columns: each column is drawn through its first, smallest, largest and last value, so no peak is lost.",
                rec.columns()
            )
        },
    ]
}

/// A panel of one series against time, the phases behind it and its largest |value| marked.
fn series_panel(
    rec: &ScanRecorder<'_>,
    bands: &[Band],
    series: ScanSeries,
    title: String,
    (symbol, unit): (&str, &str),
) -> Panel {
    let mut panel = Panel::new(title, "time t (s)", format!("{symbol} ({unit})"));
    let t = rec.period_s();
    let points: Vec<(f64, f64)> = rec
        .envelope(series)
        .map(|e| e.points.iter().map(|&(k, v)| (k as f64 * t, v)).collect())
        .unwrap_or_default();
    let peak = points
        .iter()
        .copied()
        .filter(|p| p.1.is_finite())
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
    if let Some((at, v)) = peak {
        panel.marks.push(Mark {
            at: (at, v),
            colour: DARK,
            label: format!(
                "max |{symbol}| {} {unit} at {} s",
                sig(v.abs(), 5),
                sig(at, 5)
            ),
        });
    }
    panel.curves.push(Curve {
        label: None,
        colour: method_colour(0),
        width: 2,
        points,
    });
    panel.x_range = Some((0.0, (rec.ticks().max(2) - 1) as f64 * t));
    panel.bands = bands.to_vec();
    panel
}

/// A limit line, or the title's note that it is beyond the scale ([`Panel::limit_line`]).
fn limit(panel: &mut Panel, value: f64, label: String) {
    panel.limit_line(value, LIMIT_COLOUR, label);
}

/// Limits at ±`v` (a speed that may run either way).
fn symmetric_limits(panel: &mut Panel, v: f64, unit: &str) {
    limit(panel, v, format!("limit {} {unit}", sig(v, 5)));
    limit(panel, -v, format!("limit −{} {unit}", sig(v, 5)));
}

/// The y range of a panel: its data and its limit lines, with a margin.
fn fit_y(panel: &mut Panel) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in panel
        .curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .chain(panel.ref_lines.iter().filter_map(|r| match r {
            RefLine::Horizontal(y, _, _) => Some(*y),
            RefLine::Vertical(..) => None,
        }))
        .filter(|v| v.is_finite())
    {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    panel.y_range = Some(padded((lo, hi), 0.08));
}

/// `figures/scan-speeds.svg`.
fn speeds(rec: &ScanRecorder<'_>, bands: &[Band]) -> Result<Figure, ReportError> {
    let setup = rec.setup();
    let mut probe = series_panel(
        rec,
        bands,
        ScanSeries::ProbeSpeed,
        "Probe speed relative to the part".to_string(),
        ("|Δp|/T", "mm/s"),
    );
    // the two limits and the peak of each: lines and between lines are checked apart
    let [on_lines, between] = rec.probe_peaks();
    probe.marks.clear();
    let t = rec.period_s();
    for (peak, name) in [(on_lines, "on lines"), (between, "between lines")] {
        if let Some(p) = peak {
            probe.marks.push(Mark {
                at: (p.k as f64 * t, p.value),
                colour: DARK,
                label: format!(
                    "max {name} {} mm/s at {} s",
                    sig(p.value, 5),
                    sig(p.k as f64 * t, 5)
                ),
            });
        }
    }
    limit(
        &mut probe,
        setup.limits.max_velocity_mm_s,
        format!(
            "limit on lines {} mm/s",
            sig(setup.limits.max_velocity_mm_s, 5)
        ),
    );
    limit(
        &mut probe,
        setup.transit_limits.max_velocity_mm_s,
        format!(
            "limit between lines {} mm/s",
            sig(setup.transit_limits.max_velocity_mm_s, 5)
        ),
    );
    let base = series_panel(
        rec,
        bands,
        ScanSeries::ToolSpeedBase,
        "Tool speed relative to the robot base (track and rotary included): no limit, reported"
            .to_string(),
        ("|Δp_base|/T", "mm/s"),
    );
    let w = setup.max_angular_velocity_deg_s;
    let mut panels = vec![probe, base];
    for (series, title) in [
        (
            ScanSeries::AngularPart,
            "Tool angular speed relative to the part",
        ),
        (
            ScanSeries::AngularBase,
            "Tool angular speed relative to the robot base",
        ),
    ] {
        let mut p = series_panel(rec, bands, series, title.to_string(), ("θ/T", "deg/s"));
        limit(&mut p, w, format!("limit {} deg/s", sig(w, 5)));
        panels.push(p);
    }
    panels.iter_mut().for_each(fit_y);
    let title = "Scan speeds against their limits, over time";
    let svg = figure(1240, title, &[1; 4], &panels, &notes(rec))?;
    Ok(Figure {
        file: SCAN_PLOT_FILES[0].into(),
        title: title.into(),
        caption: "The probe's speed relative to the part (limits on lines and between lines dashed red), the tool's speed relative to the robot base (no limit), and the tool's angular speed relative to the part and to the base against motion.max_angular_velocity_deg_s, each tick's backward difference; the phases shaded. Look for: the probe at its speed on the lines, every curve below its limit, the peaks where the summary says.".into(),
        svg,
    })
}

/// `figures/scan-axes.svg`, or `None` without a track and a rotary.
fn axes(rec: &ScanRecorder<'_>, bands: &[Band]) -> Result<Option<Figure>, ReportError> {
    let setup = rec.setup();
    let mut panels = Vec::new();
    if let Some(track) = &setup.track {
        let [lo, hi] = track.limits_mm;
        let mut p = series_panel(
            rec,
            bands,
            ScanSeries::Track,
            format!(
                "Track position and its limits [{}, {}] mm",
                sig(lo, 5),
                sig(hi, 5)
            ),
            ("track", "mm"),
        );
        limit(&mut p, lo, format!("lower limit {} mm", sig(lo, 5)));
        limit(&mut p, hi, format!("upper limit {} mm", sig(hi, 5)));
        panels.push(p);
        let mut v = series_panel(
            rec,
            bands,
            ScanSeries::TrackSpeed,
            "Track speed".to_string(),
            ("track speed", "mm/s"),
        );
        symmetric_limits(&mut v, track.max_velocity_mm_s, "mm/s");
        panels.push(v);
    }
    if let Some(rotary) = &setup.rotary {
        let [lo, hi] = rotary.limits_deg;
        let mut p = series_panel(
            rec,
            bands,
            ScanSeries::Rotary,
            format!(
                "Rotary angle and its limits [{}, {}] deg",
                sig(lo, 5),
                sig(hi, 5)
            ),
            ("rotary", "deg"),
        );
        limit(&mut p, lo, format!("lower limit {} deg", sig(lo, 5)));
        limit(&mut p, hi, format!("upper limit {} deg", sig(hi, 5)));
        panels.push(p);
        let mut v = series_panel(
            rec,
            bands,
            ScanSeries::RotarySpeed,
            "Rotary speed".to_string(),
            ("rotary speed", "deg/s"),
        );
        symmetric_limits(&mut v, rotary.max_velocity_deg_s, "deg/s");
        panels.push(v);
    }
    if panels.is_empty() {
        return Ok(None);
    }
    panels.iter_mut().for_each(fit_y);
    let title = "External axes against their limits, over time";
    let rows = vec![1; panels.len()];
    let svg = figure(
        120 + 280 * panels.len() as u32,
        title,
        &rows,
        &panels,
        &notes(rec),
    )?;
    Ok(Some(Figure {
        file: SCAN_PLOT_FILES[1].into(),
        title: title.into(),
        caption: "The track's position and speed, the rotary's angle and speed, as the ticks have them (each line's axes, and their moves), against their limits dashed red; the phases shaded. Look for: the moves between lines, well inside the limits.".into(),
        svg,
    }))
}

/// `figures/scan-joints.svg`, or `None` without a robot.
fn joints(rec: &ScanRecorder<'_>, bands: &[Band]) -> Result<Option<Figure>, ReportError> {
    let Some(robot) = rec.setup().robot.as_ref().filter(|_| rec.has_joints()) else {
        return Ok(None);
    };
    let deg = 1f64.to_degrees();
    let mut panels = Vec::with_capacity(12);
    for j in 0..6 {
        let [lo, hi] = robot.joint_limits_rad()[j].map(|v| v * deg);
        let mut q = series_panel(
            rec,
            bands,
            ScanSeries::Joint(j),
            format!(
                "J{} and its limits [{}, {}] deg",
                j + 1,
                sig(lo, 4),
                sig(hi, 4)
            ),
            (&format!("q{}", j + 1), "deg"),
        );
        limit(&mut q, lo, format!("lower limit {}", sig(lo, 4)));
        limit(&mut q, hi, format!("upper limit {}", sig(hi, 4)));
        let v = robot.max_joint_velocity_rad_s()[j] * deg;
        let mut qd = series_panel(
            rec,
            bands,
            ScanSeries::JointSpeed(j),
            format!("J{} speed and its limit ±{} deg/s", j + 1, sig(v, 4)),
            (&format!("q̇{}", j + 1), "deg/s"),
        );
        symmetric_limits(&mut qd, v, "deg/s");
        panels.push(q);
        panels.push(qd);
    }
    panels.iter_mut().for_each(fit_y);
    let title = "Joint angles and speeds against their limits, over time";
    let svg = figure(1500, title, &[2; 6], &panels, &notes(rec))?;
    Ok(Some(Figure {
        file: SCAN_PLOT_FILES[2].into(),
        title: title.into(),
        caption: "Each joint's angle against its limits (left) and its speed, the backward difference (q_k − q_{k−1})/T, against ±its limit (right), the largest |value| marked; the phases shaded. Look for: smooth curves inside the limits; a jump is a branch change.".into(),
        svg,
    }))
}

/// Every time plot of the scan, in page order.
///
/// # Errors
/// [`ReportError::NoTicks`] before any tick, or a drawing failure.
pub fn scan_plots(rec: &ScanRecorder<'_>) -> Result<Vec<Figure>, ReportError> {
    if rec.ticks() == 0 {
        return Err(ReportError::NoTicks);
    }
    let bands = bands(rec);
    let mut out = vec![speeds(rec, &bands)?];
    out.extend(axes(rec, &bands)?);
    out.extend(joints(rec, &bands)?);
    Ok(out)
}
