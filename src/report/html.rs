//! `report.html`: one page, inline CSS, no network; its only script is the 3D view's
//! (`view3d`, with the `report` feature), inlined. Every text that comes from the
//! run (names, warnings, file names, the robot's JSON) is escaped.

use std::fmt::Write as _;

use serde_json::Value;

use super::figures::{sig, Figure};
use super::ReportInput;
use crate::robot::{RobotChecks, RobotReport, RobotSummary};

/// Escapes `&`, `<`, `>`, `"` and `'` for HTML text and attribute values.
pub fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

const CSS: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;max-width:1060px;margin:0 auto;padding:16px 24px 48px;color:#222;line-height:1.45}\
h1{font-size:1.7em;margin-bottom:0.2em}h2{margin-top:1.8em;border-bottom:2px solid #ddd;padding-bottom:4px}\
p.sub{color:#555;margin-top:0}\
table{border-collapse:collapse;margin:8px 0 16px;font-size:0.95em}\
th,td{border:1px solid #ccc;padding:4px 10px;text-align:left;vertical-align:top}\
th{background:#f3f3f3}td.n{text-align:right;font-variant-numeric:tabular-nums}\
.ok{color:#16701f;font-weight:600}.bad{color:#b00000;font-weight:700}\
ul.warn li{color:#8a4b00}\
nav a{margin-right:12px}\
figure{margin:24px 0;padding:0}figure img{width:100%;height:auto;border:1px solid #ddd;background:#fff}\
figcaption{font-size:0.95em;color:#333;margin-top:4px}\
details{margin:8px 0}code{font-size:0.92em}";

fn cell_num(x: f64) -> String {
    format!("<td class=\"n\">{}</td>", escape_html(&sig(x, 6)))
}

fn row(out: &mut String, key: &str, value_html: &str) {
    let _ = writeln!(
        out,
        "<tr><th>{}</th><td>{value_html}</td></tr>",
        escape_html(key)
    );
}

fn yes_no(ok: bool, yes: &str, no: &str) -> String {
    if ok {
        format!("<span class=\"ok\">{}</span>", escape_html(yes))
    } else {
        format!("<span class=\"bad\">{}</span>", escape_html(no))
    }
}

fn vec3(v: &[f64; 3]) -> String {
    format!("({}, {}, {})", sig(v[0], 5), sig(v[1], 5), sig(v[2], 5))
}

/// A JSON value as short text: numbers to 6 significant digits, strings as they are.
fn json_text(v: &Value) -> String {
    match v {
        Value::Null => "—".into(),
        Value::Bool(b) => if *b { "yes" } else { "no" }.into(),
        Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => u.to_string(),
            (_, Some(i), _) => i.to_string(),
            (_, _, Some(f)) => sig(f, 6),
            _ => n.to_string(),
        },
        Value::String(s) => s.clone(),
        Value::Array(a) => format!(
            "[{}]",
            a.iter().map(json_text).collect::<Vec<_>>().join(", ")
        ),
        Value::Object(o) => format!(
            "{{{}}}",
            o.iter()
                .map(|(k, v)| format!("{k}: {}", json_text(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn summary_section(out: &mut String, input: &ReportInput<'_>) {
    let s = input.summary;
    out.push_str("<h2 id=\"summary\">Summary</h2>\n<table>\n");
    row(out, "path length L", &format!("{} mm", sig(s.length_mm, 7)));
    row(
        out,
        "ticks",
        &format!(
            "N = {} (points k = 0…{}); N0 = {} ticks of acceleration, {} of cruise, N1 = {}",
            s.n,
            s.n,
            s.n_accel,
            s.n_cruise,
            s.n_accel + s.n_cruise
        ),
    );
    row(
        out,
        "period T, duration",
        &format!("{} s, {} s", sig(s.period_s, 4), sig(s.duration_s, 7)),
    );
    let scaled = if s.requested.speed_scale < 1.0 {
        format!(
            ", scaled by {} (auto_slow)",
            sig(s.requested.speed_scale, 6)
        )
    } else {
        String::new()
    };
    row(
        out,
        "speed used v'",
        &format!(
            "{} mm/s (limit {} mm/s{scaled})",
            sig(s.velocity_mm_s, 7),
            sig(s.requested.max_velocity_mm_s, 6)
        ),
    );
    row(
        out,
        "acceleration used a'",
        &format!(
            "{} mm/s² (limit {} mm/s²)",
            sig(s.acceleration_mm_s2, 7),
            sig(s.requested.max_acceleration_mm_s2, 6)
        ),
    );
    row(
        out,
        "orientation",
        &escape_html(&format!(
            "plan: {}; planned: {}",
            s.method,
            s.methods_planned
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(", ")
        )),
    );
    match &s.fit {
        Some(f) => {
            row(
                out,
                "fit",
                &escape_html(&format!(
                    "{}{}, {} measured points",
                    f.quality.kind,
                    f.quality
                        .degree
                        .map(|d| format!(" of degree {d}"))
                        .unwrap_or_default(),
                    f.points
                )),
            );
            row(
                out,
                "fit residuals",
                &format!(
                    "RMS {} mm, largest {} mm",
                    sig(f.quality.rms_mm, 4),
                    sig(f.quality.max_mm, 4)
                ),
            );
            row(
                out,
                "section",
                &format!(
                    "X_0 = {} mm to X_N = {} mm; the whole fitted curve is {} mm long",
                    vec3(&f.start_mm),
                    vec3(&f.end_mm),
                    sig(f.curve_length_mm, 7)
                ),
            );
        }
        None => row(out, "fit", "none (a straight line)"),
    }
    out.push_str("</table>\n");
}

fn orientation_section(out: &mut String, input: &ReportInput<'_>) {
    let s = input.summary;
    out.push_str("<h2 id=\"orientation\">Orientation</h2>\n<table>\n");
    for (name, p) in [("A_0", &s.start), ("A_N", &s.end)] {
        row(
            out,
            name,
            &format!(
                "ω = {} rad, θ = {} rad ({}°), K̂ = {}",
                vec3(&p.rotation_vector),
                sig(p.angle_rad, 6),
                sig(p.angle_rad.to_degrees(), 5),
                p.axis
                    .map(|a| vec3(&a))
                    .unwrap_or_else(|| "undefined (identity)".into())
            ),
        );
    }
    row(
        out,
        "geodesic distance d(A_0, A_N)",
        &format!(
            "{} rad ({}°)",
            sig(s.geodesic_distance_rad, 6),
            sig(s.geodesic_distance_rad.to_degrees(), 5)
        ),
    );
    row(
        out,
        "coplanarity residual of the plan",
        &s.coplanarity_residual
            .map(|r| format!("max|K̂_k · n| = {r:.3e}"))
            .unwrap_or_else(|| "undefined: ω_0 ∥ ω_N".into()),
    );
    out.push_str("</table>\n<table>\n<tr><th>method</th><th>rotation travelled (rad)</th><th>÷ geodesic distance</th><th>coplanarity residual</th><th>max angular speed (rad/s)</th><th>max angular acceleration (rad/s²)</th><th>max eq. (28) rate (rad/s)</th></tr>\n");
    for a in &s.analysis {
        let _ = writeln!(
            out,
            "<tr><td>{}</td>{}{}<td class=\"n\">{}</td>{}{}{}</tr>",
            escape_html(a.method),
            cell_num(a.rotation_travelled_rad),
            a.travel_ratio
                .map(cell_num)
                .unwrap_or_else(|| "<td>—</td>".into()),
            a.coplanarity_residual
                .map(|r| format!("{r:.3e}"))
                .unwrap_or_else(|| "—".into()),
            cell_num(a.max_angular_speed_rad_s),
            cell_num(a.max_angular_acceleration_rad_s2),
            cell_num(a.max_paper_rate_rad_s),
        );
    }
    out.push_str("</table>\n");
    if s.comparison.is_empty() {
        out.push_str("<p>No rival method was planned.</p>\n");
    } else {
        let _ = writeln!(
            out,
            "<p>Method-to-method distance (eq. 15) from the plan's method, {}:</p>",
            escape_html(s.method.name())
        );
        out.push_str("<table>\n<tr><th>method</th><th>largest distance (rad)</th><th>(deg)</th><th>at tick k</th><th>at t (s)</th></tr>\n");
        for (name, c) in &s.comparison {
            let _ = writeln!(
                out,
                "<tr><td>{}</td>{}{}<td class=\"n\">{}</td>{}</tr>",
                escape_html(name),
                cell_num(c.max_distance_rad),
                cell_num(c.max_distance_rad.to_degrees()),
                c.at,
                cell_num(c.at as f64 * s.period_s)
            );
        }
        out.push_str("</table>\n");
    }
}

fn robot_section(out: &mut String, report: &RobotReport) {
    out.push_str("<h2 id=\"robot\">Robot</h2>\n<table>\n");
    let (r, c) = (&report.robot, &report.checks);
    row(out, "model", &escape_html(&r.model));
    let reachability = if c.reachable {
        yes_no(true, "every tick reachable", "")
    } else {
        yes_no(
            false,
            "",
            &format!(
                "out of reach at tick {}",
                c.unreachable_tick
                    .map(|t| t.to_string())
                    .unwrap_or_else(|| "?".into())
            ),
        )
    };
    row(out, "reachability", &reachability);
    joint_rate_rows(out, r, c);
    let v = c.violation_ticks;
    let first = c
        .first_violation
        .as_ref()
        .and_then(|f| serde_json::to_value(f).ok())
        .map(|f| format!("; first: {}", json_text(&f)))
        .unwrap_or_default();
    row(
        out,
        "ticks beyond a joint limit",
        &format!(
            "{}{}",
            yes_no(v == 0, "0", &v.to_string()),
            escape_html(&first)
        ),
    );
    let b = c.branch_changes;
    let first = c
        .first_branch_change_tick
        .map(|t| format!(" (first at tick {t})"))
        .unwrap_or_default();
    row(
        out,
        "IK branch changes",
        &format!(
            "{}{}",
            yes_no(b == 0, "0", &b.to_string()),
            escape_html(&first)
        ),
    );
    if let Some(q5) = c.min_abs_q5_deg {
        let mut text = format!("{}°", sig(q5, 4));
        if let Some(t) = c.min_abs_q5_tick {
            let _ = write!(text, " at tick {t}");
        }
        let _ = write!(
            text,
            "; {} ticks below the threshold of {}°",
            c.singular_ticks,
            sig(c.singularity_threshold_deg, 4)
        );
        row(
            out,
            "smallest wrist bend min(|q5|, 180° − |q5|)",
            &escape_html(&text),
        );
    }
    row(
        out,
        "FK round trip of the chosen joints",
        &format!(
            "{} mm, {} rad {}",
            escape_html(&format!("{:.2e}", c.fk_max_position_error_mm)),
            escape_html(&format!("{:.2e}", c.fk_max_rotation_error_rad)),
            yes_no(
                c.fk_within_tolerance,
                "within tolerance",
                "beyond tolerance"
            )
        ),
    );
    row(
        out,
        "ticks solved by the IK fallback",
        &c.ik_fallback_ticks.to_string(),
    );
    row(out, "limits from", &escape_html(&r.limits_source));
    out.push_str("</table>\n");
    every_field_table(out, report);
}

/// The rows of the largest joint speed (against its limit), the largest joint acceleration
/// and the speed scale that keeps every rate limit.
fn joint_rate_rows(out: &mut String, r: &RobotSummary, c: &RobotChecks) {
    let ratio = c.max_joint_speed_ratio;
    let joint = c.max_joint_speed_joint;
    let limit = joint.and_then(|j| r.max_joint_velocity_deg_s.get(j.checked_sub(1)?).copied());
    let mut text = format!("{} of its limit", sig(ratio, 4));
    if let Some(j) = joint {
        let _ = write!(text, ", joint J{j}");
    }
    if let Some(l) = limit {
        let _ = write!(
            text,
            ": {} deg/s against {} deg/s",
            sig(ratio * l, 4),
            sig(l, 4)
        );
    }
    if let Some(t) = c.max_joint_speed_tick {
        let _ = write!(text, ", at tick {t}");
    }
    row(
        out,
        "largest joint speed",
        &format!(
            "{}{}",
            escape_html(&text),
            if ratio > 1.0 {
                " <span class=\"bad\">(beyond)</span>"
            } else {
                ""
            }
        ),
    );
    if let Some(ratio) = c.max_joint_acceleration_ratio {
        row(
            out,
            "largest joint acceleration",
            &format!("{} of its limit", sig(ratio, 4)),
        );
    }
    row(
        out,
        "speed scale that keeps every rate limit",
        &escape_html(&sig(c.speed_scale, 6)),
    );
}

/// Every robot field of summary.json, folded away.
fn every_field_table(out: &mut String, report: &RobotReport) {
    // every field as summary.json spells it, for the reader who wants them all
    if let Ok(Value::Object(map)) = serde_json::to_value(report) {
        out.push_str("<details><summary>Every robot field of summary.json</summary>\n<table>\n");
        for (k, v) in &map {
            row(
                out,
                k,
                &format!("<code>{}</code>", escape_html(&json_text(v))),
            );
        }
        out.push_str("</table></details>\n");
    }
}

fn figures_section(out: &mut String, figures: &[Figure]) {
    out.push_str("<h2 id=\"figures\">Figures</h2>\n");
    for f in figures {
        let id = f
            .file
            .trim_start_matches("figures/")
            .trim_end_matches(".svg");
        let _ = writeln!(
            out,
            "<figure id=\"fig-{id}\"><img src=\"{src}\" alt=\"{alt}\" loading=\"eager\">\n<figcaption><b>{title}.</b> {caption} <a href=\"{src}\">{file}</a></figcaption></figure>",
            id = escape_html(id),
            src = escape_html(&f.file),
            alt = escape_html(&f.title),
            title = escape_html(&f.title),
            caption = escape_html(&f.caption),
            file = escape_html(&f.file),
        );
    }
}

/// The page.
pub(crate) fn page(input: &ReportInput<'_>, figures: &[Figure]) -> String {
    let s = input.summary;
    let mut out = String::with_capacity(32 * 1024);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n",
        escape_html(&input.title)
    );
    let _ = writeln!(
        out,
        "<h1>{}</h1>\n<p class=\"sub\">lieplan {} · method {} · {} mm in {} s · {} ticks of {} s</p>",
        escape_html(&input.title),
        env!("CARGO_PKG_VERSION"),
        escape_html(s.method.name()),
        sig(s.length_mm, 6),
        sig(s.duration_s, 6),
        s.n + 1,
        sig(s.period_s, 4)
    );
    out.push_str(&super::verdict::html(&s.verdict));
    out.push_str("<nav>");
    #[cfg(feature = "report")]
    if input.view.is_some() {
        out.push_str("<a href=\"#view-3d\">3D view</a>");
    }
    out.push_str("<a href=\"#summary\">Summary</a><a href=\"#orientation\">Orientation</a>");
    if s.robot.is_some() {
        out.push_str("<a href=\"#robot\">Robot</a>");
    }
    out.push_str("<a href=\"#warnings\">Warnings</a><a href=\"#figures\">Figures</a>");
    if input.paper_table.is_some() {
        out.push_str("<a href=\"#paper\">Paper</a>");
    }
    out.push_str("<a href=\"#files\">Files</a></nav>\n");

    #[cfg(feature = "report")]
    if let Some(view) = &input.view {
        out.push_str(&super::view3d::section_html(
            view,
            "The plan in 3D: the fitted curve, the measured points, the tool frames of every method, and the arm from its forward kinematics",
        ));
    }
    summary_section(&mut out, input);
    orientation_section(&mut out, input);
    if let Some(robot) = &s.robot {
        robot_section(&mut out, robot);
    }
    let _ = writeln!(
        out,
        "<h2 id=\"warnings\">Warnings ({})</h2>",
        s.warnings.len()
    );
    if s.warnings.is_empty() {
        out.push_str("<p class=\"ok\">No warnings.</p>\n");
    } else {
        out.push_str("<ul class=\"warn\">\n");
        for w in &s.warnings {
            let _ = writeln!(out, "<li>{}</li>", escape_html(w));
        }
        out.push_str("</ul>\n");
    }
    figures_section(&mut out, figures);
    if let Some(rows) = input.paper_table {
        out.push_str("<h2 id=\"paper\">The paper's values beside lieplan's</h2>\n<table>\n<tr><th>quantity</th><th>paper</th><th>lieplan</th><th>agrees</th></tr>\n");
        for r in rows {
            let _ = writeln!(
                out,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                escape_html(&r.quantity),
                escape_html(&r.paper),
                escape_html(&r.lieplan),
                yes_no(r.agrees, "yes", "NO")
            );
        }
        out.push_str("</table>\n");
    }
    out.push_str("<h2 id=\"files\">Files</h2>\n<ul>\n");
    for f in &input.files {
        let _ = writeln!(out, "<li><a href=\"{0}\">{0}</a></li>", escape_html(f));
    }
    for f in figures {
        let _ = writeln!(
            out,
            "<li><a href=\"{0}\">{0}</a></li>",
            escape_html(&f.file)
        );
    }
    out.push_str("</ul>\n</body>\n</html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_covers_markup_and_quotes() {
        assert_eq!(
            escape_html("<script>'x'&\"y\"</script>"),
            "&lt;script&gt;&#39;x&#39;&amp;&quot;y&quot;&lt;/script&gt;"
        );
        assert_eq!(escape_html("ω_k · n"), "ω_k · n");
    }

    #[test]
    fn json_values_read_as_text() {
        let v: Value = serde_json::json!({"a": 1, "b": [0.5, null], "c": true, "d": "x"});
        assert_eq!(json_text(&v), "{a: 1, b: [0.5, —], c: yes, d: x}");
    }
}

#[cfg(test)]
mod examples {
    #[test]
    fn escape_html_escapes_the_five_characters() {
        assert_eq!(
            crate::report::escape_html("a<b & \"c\""),
            "a&lt;b &amp; &quot;c&quot;"
        );
    }
}
