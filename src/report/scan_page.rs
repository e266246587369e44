//! `report.html` of a scan: one offline page (inline CSS; its only script the inlined 3D view)
//! with the verdict, the 3D view, the totals and limit checks, the raster figure over the
//! measured points, a table per line and every warning.

use std::fmt::Write;

use super::escape_html;
use super::view3d::ViewData;
use super::Figure;
use crate::scan::checks::{RangeCheck, RateCheck};
use crate::scan::summary::{Checks, ScanSummary};

/// A row of the limits table; a value with no limit configured is reported, not called
/// "within" anything.
fn rate_row(out: &mut String, name: &str, unit: &str, c: &RateCheck) {
    let (limit, ratio) = match (c.limit, c.ratio) {
        (Some(l), Some(r)) => (format!("{l:.4} {unit}"), format!("{:.1} %", 100.0 * r)),
        _ => ("-".to_string(), "-".to_string()),
    };
    let (class, status) = match (c.limit, c.within) {
        (None, _) => ("n", "no limit (reported)"),
        (Some(_), true) => ("ok", "within"),
        (Some(_), false) => ("bad", "EXCEEDED"),
    };
    let _ = writeln!(
        out,
        "<tr><td>{}</td><td class=n>{:.4} {unit}</td><td class=n>{limit}</td><td class=n>{ratio}</td><td class={class}>{status}</td></tr>",
        escape_html(name),
        c.max,
    );
}

fn range_row(out: &mut String, name: &str, unit: &str, c: &RangeCheck) {
    let _ = writeln!(
        out,
        "<tr><td>{}</td><td class=n>{:.3} .. {:.3} {unit}</td><td class=n>[{}, {}] {unit}</td><td></td><td class={}>{}</td></tr>",
        escape_html(name),
        c.min,
        c.max,
        c.limits[0],
        c.limits[1],
        if c.within { "ok" } else { "bad" },
        if c.within { "within" } else { "EXCEEDED" }
    );
}

/// The page, given the summary and the human summary text (`ScanSummary`'s `Display`),
/// without the 3D view.
pub fn page(summary: &ScanSummary, title: &str) -> String {
    page_with_view(summary, title, None)
}

/// The page with the 3D view of `view` (drawn with the `report` feature only).
pub fn page_with_view(summary: &ScanSummary, title: &str, view: Option<&ViewData>) -> String {
    page_with_figures(summary, title, view, &[])
}

/// The page with the 3D view and the time plots `figures` (`scan_plots.rs`, each shown with
/// its caption after the raster and coverage figures).
pub fn page_with_figures(
    summary: &ScanSummary,
    title: &str,
    view: Option<&ViewData>,
    figures: &[Figure],
) -> String {
    let mut o = String::with_capacity(64 * 1024);
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=en><head><meta charset=utf-8><title>{t}</title><style>\
         body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}\
         table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:3px 8px}}\
         th{{background:#f2f2f2}}td.n{{text-align:right;font-variant-numeric:tabular-nums}}\
         .ok{{color:#070}}.bad{{color:#b00;font-weight:bold}}.warn{{background:#fff4e0;padding:4px 8px;margin:3px 0}}\
         img{{max-width:100%;border:1px solid #ddd}}pre{{background:#f8f8f8;padding:1em;overflow-x:auto}}</style></head><body>\n\
         <h1>{t}</h1>\n<p><a href=\"scan.csv\">scan.csv</a> · <a href=\"summary.json\">summary.json</a></p>\n",
        t = escape_html(title)
    );
    o.push_str(&super::verdict::html(&summary.verdict));
    #[cfg(feature = "report")]
    if let Some(view) = view {
        o.push_str(&super::view3d::section_html(
            view,
            "The scan in 3D: the blade surface from its sections, the measured points, the probe path and beam, and the arm on its track with the blade turning on the rotary",
        ));
    }
    #[cfg(not(feature = "report"))]
    let _ = view;
    // the human summary without its warnings, which have their own section below
    let text: String = summary
        .to_string()
        .lines()
        .filter(|l| !l.starts_with("warning:"))
        .map(|l| format!("{l}\n"))
        .collect();
    let _ = writeln!(o, "<h2>Summary</h2>\n<pre>{}</pre>", escape_html(&text));
    limits_table(&mut o, &summary.checks);
    if !summary.warnings.is_empty() {
        o.push_str("<h2>Warnings</h2>\n");
        for w in &summary.warnings {
            let _ = writeln!(o, "<div class=warn>{}</div>", escape_html(w));
        }
    }
    o.push_str(
        "<h2>Raster</h2>\n<img src=\"figures/raster.svg\" alt=\"the probe path over the measured points\">\n\
         <p>The probe's path in part coordinates (the measured points' frame), each line numbered at its start, \
         a slowed line in red. Look for: one scan line (blue) per section, alternating direction, joined by retract, transit \
         and approach legs; no line missing or cut short.</p>\n",
    );
    if let Some(cs) = &summary.cscan {
        let _ = writeln!(
            o,
            "<h2>Coverage</h2>\n<img src=\"figures/coverage.svg\" alt=\"the C-scan coverage map\">\n\
             <p>{} pulses every {} mm, pulse rate {:.1} Hz; {:.2} % of the area between the first and last lines seen by a footprint; {} gap(s). \
             Look for: no red (neighbouring lines further apart than the overlap allows). <a href=\"triggers.csv\">triggers.csv</a></p>",
            cs.pulses,
            cs.pitch_mm,
            cs.pulse_rate_hz.max,
            100.0 * cs.covered_fraction,
            cs.gaps.len()
        );
    }
    if !figures.is_empty() {
        o.push_str("<h2>Over time</h2>\n");
        for f in figures {
            let _ = writeln!(
                o,
                "<h3>{t}</h3>\n<img src=\"{file}\" alt=\"{t}\">\n<p>{c}</p>",
                t = escape_html(&f.title),
                file = escape_html(&f.file),
                c = escape_html(&f.caption)
            );
        }
    }
    lines_tables(&mut o, summary);
    o.push_str("</body></html>\n");
    o
}

/// The limits table: the largest rate or range of every axis against its limit, then the
/// largest normal and standoff errors and the longest tool step.
fn limits_table(o: &mut String, c: &Checks) {
    o.push_str("<h2>Limits</h2>\n<table><tr><th>axis</th><th>largest</th><th>limit</th><th>of limit</th><th></th></tr>\n");
    rate_row(o, "probe speed on lines", "mm/s", &c.probe_speed_scan_mm_s);
    rate_row(
        o,
        "probe speed between lines",
        "mm/s",
        &c.probe_speed_transitions_mm_s,
    );
    rate_row(
        o,
        "tool speed relative to the base",
        "mm/s",
        &c.tool_speed_base_mm_s,
    );
    rate_row(
        o,
        "angular speed relative to the part",
        "deg/s",
        &c.angular_velocity_part_deg_s,
    );
    rate_row(
        o,
        "angular speed relative to the base",
        "deg/s",
        &c.angular_velocity_base_deg_s,
    );
    if let Some(r) = &c.track_position_mm {
        range_row(o, "track position", "mm", r);
    }
    if let Some(r) = &c.track_velocity_mm_s {
        rate_row(o, "track speed", "mm/s", r);
    }
    if let Some(r) = &c.track_acceleration_mm_s2 {
        rate_row(o, "track acceleration", "mm/s²", r);
    }
    if let Some(r) = &c.rotary_position_deg {
        range_row(o, "rotary position", "deg", r);
    }
    if let Some(r) = &c.rotary_velocity_deg_s {
        rate_row(o, "rotary speed", "deg/s", r);
    }
    if let Some(r) = &c.rotary_acceleration_deg_s2 {
        rate_row(o, "rotary acceleration", "deg/s²", r);
    }
    // linked axes: their rates on the scan ticks alone
    for (name, unit, r) in [
        (
            "track speed on lines (linked)",
            "mm/s",
            &c.track_velocity_scan_mm_s,
        ),
        (
            "track acceleration on lines (linked)",
            "mm/s²",
            &c.track_acceleration_scan_mm_s2,
        ),
        (
            "rotary speed on lines (linked)",
            "deg/s",
            &c.rotary_velocity_scan_deg_s,
        ),
        (
            "rotary acceleration on lines (linked)",
            "deg/s²",
            &c.rotary_acceleration_scan_deg_s2,
        ),
    ] {
        if let Some(r) = r {
            rate_row(o, name, unit, r);
        }
    }
    let _ = writeln!(
        o,
        "</table>\n<p>Largest normal error on scan ticks {:.3e}°, largest standoff error {:.3e} mm, longest tool step {:.4} mm.</p>",
        c.max_normal_error_deg, c.max_standoff_error_mm, c.max_tool_step_mm
    );
}

/// The per-line table, and the linked axes' table when a line moved the rotary or the track.
fn lines_tables(o: &mut String, summary: &ScanSummary) {
    o.push_str(
        "<h2>Lines</h2>\n<table><tr><th>line</th><th>section</th><th>direction</th><th>surface mm</th>\
         <th>probe path mm</th><th>coverage</th><th>ticks</th><th>s</th><th>mm/s</th><th>speed scale</th>\
         <th>max deg/s</th><th>track mm</th><th>rotary deg</th></tr>\n",
    );
    for l in &summary.per_line {
        let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
        let _ = writeln!(
            o,
            "<tr><td class=n>{}</td><td class=n>{}</td><td>{}</td><td class=n>{:.3}</td><td class=n>{:.3}</td>\
             <td class=n>{:.6}</td><td class=n>{}</td><td class=n>{:.3}</td><td class=n>{:.3}</td>\
             <td class=n>{:.4}</td><td class=n>{:.3}</td><td class=n>{}</td><td class=n>{}</td></tr>",
            l.line,
            l.section,
            if l.travel > 0 { "forward" } else { "reverse" },
            l.surface_length_mm,
            l.probe_path_length_mm,
            l.coverage,
            l.ticks,
            l.duration_s,
            l.velocity_mm_s,
            l.speed_scale,
            l.max_angular_velocity_deg_s,
            opt(l.track_mm),
            opt(l.rotary_deg)
        );
    }
    o.push_str("</table>\n");
    if summary.per_line.iter().any(|l| l.linked.is_some()) {
        o.push_str(
            "<h2>Linked axes</h2>\n<p>The rotary and the track moving during each line (the seven-axis \
             linkage), measured on the line's ticks.</p>\n<table><tr><th>line</th><th>rotary from deg</th>\
             <th>rotary to deg</th><th>rotary peak deg/s</th><th>rotary peak deg/s²</th>\
             <th>beam off its direction deg</th><th>track from mm</th><th>track to mm</th>\
             <th>track peak mm/s</th><th>track peak mm/s²</th></tr>\n",
        );
        let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
        for l in &summary.per_line {
            let Some(k) = &l.linked else { continue };
            let _ = writeln!(
                o,
                "<tr><td class=n>{}</td><td class=n>{}</td><td class=n>{}</td><td class=n>{}</td>\
                 <td class=n>{}</td><td class=n>{}</td><td class=n>{}</td><td class=n>{}</td>\
                 <td class=n>{}</td><td class=n>{}</td></tr>",
                l.line,
                opt(k.rotary_range_deg.map(|r| r[0])),
                opt(k.rotary_range_deg.map(|r| r[1])),
                opt(k.rotary_peak_velocity_deg_s),
                opt(k.rotary_peak_acceleration_deg_s2),
                k.beam_max_angle_deg
                    .map_or("-".to_string(), |v| format!("{v:.3e}")),
                opt(k.track_range_mm.map(|r| r[0])),
                opt(k.track_range_mm.map(|r| r[1])),
                opt(k.track_peak_velocity_mm_s),
                opt(k.track_peak_acceleration_mm_s2),
            );
        }
        o.push_str("</table>\n");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The review: "tool speed relative to the base" has no limit but said "within".
    #[test]
    fn a_value_without_a_limit_is_not_called_within() {
        let mut out = String::new();
        rate_row(
            &mut out,
            "tool speed relative to the base",
            "mm/s",
            &RateCheck::new(12.0, None),
        );
        assert!(
            out.contains("no limit (reported)") && !out.contains("within"),
            "{out}"
        );
        let mut out = String::new();
        rate_row(
            &mut out,
            "probe speed",
            "mm/s",
            &RateCheck::new(12.0, Some(20.0)),
        );
        assert!(out.contains(">within<") && out.contains("60.0 %"), "{out}");
        let mut out = String::new();
        rate_row(
            &mut out,
            "probe speed",
            "mm/s",
            &RateCheck::new(30.0, Some(20.0)),
        );
        assert!(out.contains(">EXCEEDED<"), "{out}");
    }
}
