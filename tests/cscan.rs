//! The C-scan grid (docs/cscan.md): closed forms on a cylinder scanned round its circumference —
//! pulses exactly `pitch_mm` apart in surface arc length, the pulse rate v·R/(R + h)/pitch,
//! a gap on every pair of lines 4 mm apart under a 2 mm beam at 25 % overlap and none with
//! `index_mm = 1.2` — every pulse's time and pose against its two ticks, the files, and the
//! refusals by key.

use std::fs;
use std::path::PathBuf;

use lieplan::testing::output::OutputDir;
use lieplan::Trigger;
use lieplan::{Scan, WriteOptions};
use lieplan::{ScanConfig, ScanTick};
use nalgebra::{Matrix3, Rotation3, Vector3};

mod common;
use common::{scratch, Scratch};

const R: f64 = 30.0;
const H: f64 = 20.0;

/// Arcs of radius R about the x axis at the given x, φ from −40° to 40° (0 at +z), every
/// 0.25°, written as points.csv beside `scan.toml` = the base config plus `extra`.
fn case(name: &str, xs: &[f64], extra: &str) -> PathBuf {
    let dir = scratch(name, Scratch::Absent);
    fs::create_dir_all(&dir).unwrap();
    let mut text = String::from("section,x,y,z\n");
    for (i, &x) in xs.iter().enumerate() {
        for j in 0..=320 {
            let phi = (-40.0 + 0.25 * f64::from(j)).to_radians();
            text.push_str(&format!("{i},{x},{},{}\n", R * phi.sin(), R * phi.cos()));
        }
    }
    fs::write(dir.join("points.csv"), text).unwrap();
    let config = format!(
        r#"
[motion]
period_s = 0.001
max_velocity_mm_s = 100.0
max_acceleration_mm_s2 = 1000.0
max_angular_velocity_deg_s = 1000.0

[sections]
points = "points.csv"
fit = "spline"

[probe]
standoff_mm = {H}
outside = {{ direction = [0.0, 0.0, 1.0] }}
x_axis = "line"

[transitions]
retract_mm = 5.0
{extra}
"#
    );
    fs::write(dir.join("scan.toml"), config).unwrap();
    dir.join("scan.toml")
}

fn plan(name: &str, xs: &[f64], cscan: &str) -> Scan {
    let c = ScanConfig::read(case(name, xs, cscan)).unwrap();
    Scan::new(&c).unwrap()
}

fn pulses(scan: &Scan) -> Vec<Trigger> {
    scan.pulses().collect::<Result<_, _>>().unwrap()
}

/// The angle of a surface point about the cylinder's axis, rad.
fn phi(p: &[f64; 3]) -> f64 {
    p[1].atan2(p[2])
}

const GRID: &str = "[cscan]\npitch_mm = 0.5\nbeam_diameter_mm = 2.0\noverlap = 0.25\n";

#[test]
fn on_a_cylinder_pulses_are_a_pitch_apart_on_the_surface_and_the_rate_is_closed_form() {
    let scan = plan("pitch", &[0.0, 4.0, 8.0, 12.0, 16.0], GRID);
    let s = scan.summary();
    let cs = s.cscan.as_ref().unwrap();
    let all = pulses(&scan);
    assert_eq!(all.len() as u64, cs.pulses);
    // the arc R·80° holds floor(R·80°/pitch) + 1 pulses on each of the 5 lines
    let per_line = (R * 80f64.to_radians() / 0.5).floor() as u64 + 1;
    assert_eq!(cs.pulses_per_line, vec![per_line; 5]);
    let mut worst = 0.0f64;
    let mut worst_radius = 0.0f64;
    for w in all.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        assert!(b.t_s > a.t_s, "times strictly increase: {a:?} {b:?}");
        if a.line == b.line {
            assert_eq!(b.i, a.i + 1);
            // the surface arc between them, from the points themselves: R·Δφ. The spline
            // through points 0.13 mm apart on the circle is within ~1e-9 mm of it, so its
            // arc length agrees with R·Δφ to far better than the 1e-6 mm asked
            let d = R * (phi(&b.surface_mm) - phi(&a.surface_mm)).abs();
            worst = worst.max((d - 0.5).abs());
        }
        let radius = (a.surface_mm[1].powi(2) + a.surface_mm[2].powi(2)).sqrt();
        worst_radius = worst_radius.max((radius - R).abs());
        assert_eq!(a.u_mm, a.i as f64 * 0.5);
        // the normal is radial, outwards
        let n = Vector3::from(a.normal);
        let radial = Vector3::new(0.0, a.surface_mm[1], a.surface_mm[2]) / radius;
        assert!((n - radial).norm() < 1e-6, "{n} vs {radial}");
    }
    println!("cylinder: pulse spacing error {worst:e} mm, radius error {worst_radius:e} mm");
    assert!(worst < 1e-6, "{worst} mm");
    assert!(worst_radius < 1e-8, "{worst_radius} mm");
    assert!(
        cs.max_spacing_error_mm < 1e-9,
        "{}",
        cs.max_spacing_error_mm
    );
    // the needed pulse rate: the probe runs on a circle of R + h at the cruise speed v, its
    // beam on the circle R at v·R/(R + h); per tick exactly so on a true circle (a tick's
    // step is an arc of the probe's circle). The fitted spline's curvature errs near its
    // not-a-knot ends, and the ratio 1/(1 + hκ) with it: measured 2.5e-7 relative, bound 1e-6
    for (line, l) in s.per_line.iter().enumerate() {
        let want = l.velocity_mm_s * R / (R + H) / 0.5;
        let got = cs.per_line[line].pulse_rate_hz;
        assert!(
            (got - want).abs() < 1e-6 * want,
            "line {line}: {got} vs {want} Hz"
        );
        assert!((cs.per_line[line].max_surface_speed_ratio - R / (R + H)).abs() < 1e-6);
    }
    let v = s.per_line[0].velocity_mm_s;
    assert!((cs.pulse_rate_hz.max - v * R / (R + H) / 0.5).abs() < 1e-6 * cs.pulse_rate_hz.max);
    assert!(cs.pulse_rate_hz.limit.is_none() && cs.pulse_rate_hz.within);
}

#[test]
fn every_pulse_lies_between_its_two_ticks_on_their_geodesic() {
    let scan = plan("pose", &[0.0, 4.0, 8.0], GRID);
    let ticks: Vec<ScanTick> = scan.ticks().collect();
    let period = scan.summary().period_s;
    let rot =
        |t: &ScanTick| Rotation3::from_matrix_unchecked(Matrix3::from_fn(|i, j| t.rotation[i][j]));
    let mut worst = 0.0f64;
    for p in pulses(&scan) {
        let k = p.k as usize;
        assert_eq!(ticks[k].phase, lieplan::Phase::Scan);
        let tau = p.t_s / period - p.k as f64;
        // k is the tick at or before t (tau in [0, 1), to the round-off of t/T ~ 1e-12)
        assert!((-1e-9..1.0).contains(&tau), "tau {tau} at pulse {p:?}");
        let want = if k + 1 < ticks.len() && ticks[k + 1].phase == lieplan::Phase::Scan {
            lieplan::so3::geodesic(&rot(&ticks[k]), &rot(&ticks[k + 1]), tau.max(0.0))
        } else {
            rot(&ticks[k])
        };
        let got = Rotation3::from_matrix_unchecked(Matrix3::from_fn(|i, j| p.rotation[i][j]));
        worst = worst.max(lieplan::so3::distance(&want, &got));
        // the axes of the line's ticks
        assert_eq!(p.track_mm, ticks[k].track_mm);
        assert_eq!(p.rotary_deg, ticks[k].rotary_deg);
        // the beam meets the surface point: tool point + standoff along the beam, the tool
        // point between the ticks' (the chord of a tick step is within v²T²/(8(R+h)) =
        // 2.5e-5 mm of the arc at 100 mm/s, T = 1 ms)
        let beam = got.matrix().column(2).into_owned();
        let a = Vector3::from(ticks[k].position_mm);
        let b = ticks.get(k + 1).map_or(a, |t| Vector3::from(t.position_mm));
        let tool = a + (b - a) * tau.max(0.0);
        let hit = tool + beam * H;
        assert!(
            (hit - Vector3::from(p.surface_mm)).norm() < 1e-4,
            "{hit} vs {:?}",
            p.surface_mm
        );
    }
    // tau from t/T carries ~1e-12 of round-off, which moves the geodesic by ω·T·1e-12
    assert!(worst < 1e-10, "{worst} rad");
}

#[test]
fn lines_4_mm_apart_under_a_2_mm_beam_leave_a_gap_on_every_pair() {
    let scan = plan("gaps", &[0.0, 4.0, 8.0, 12.0, 16.0], GRID);
    let s = scan.summary();
    let cs = s.cscan.as_ref().unwrap();
    let spacing = cs.line_spacing.unwrap();
    // the lines are generators 4 mm apart: the chord across is exactly 4 mm (to the fit's
    // ~1e-9 mm)
    assert!(
        (spacing.min.spacing_mm - 4.0).abs() < 1e-6 && (spacing.max.spacing_mm - 4.0).abs() < 1e-6
    );
    assert_eq!(spacing.allowed_mm, 1.5);
    assert_eq!(cs.gaps.len(), 4, "{:?}", cs.gaps);
    let length = R * 80f64.to_radians();
    for (i, g) in cs.gaps.iter().enumerate() {
        assert_eq!(g.lines, [i, i + 1]);
        assert!((g.width_mm - 2.5).abs() < 1e-6, "{g:?}");
        assert_eq!(g.u_mm[0], 0.0);
        assert!((g.u_mm[1] - length).abs() < 1e-9, "{g:?}");
    }
    // the footprints see 2 mm of every 4: half the area between the lines
    assert!(
        (cs.covered_fraction - 0.5).abs() < 1e-6,
        "{}",
        cs.covered_fraction
    );
    assert_eq!(
        s.warnings
            .iter()
            .filter(|w| w.contains("further apart"))
            .count(),
        4
    );
    // v_mm steps by the spacing
    for (i, l) in cs.per_line.iter().enumerate() {
        assert!((l.v_mm - 4.0 * i as f64).abs() < 1e-6);
    }
}

#[test]
fn a_pulser_limit_slows_the_line_to_pitch_times_prf_on_the_surface() {
    // at most 100 Hz at 0.5 mm: the beam at 50 mm/s, the probe at 50·(R + h)/R = 83.3 mm/s
    let scan = plan(
        "prf",
        &[0.0, 4.0, 8.0],
        &format!("{GRID}max_prf_hz = 100.0\n"),
    );
    let s = scan.summary();
    let cs = s.cscan.as_ref().unwrap();
    let cap = 0.5 * 100.0 * (R + H) / R;
    for (l, c) in s.per_line.iter().zip(&cs.per_line) {
        // the quantised speed lies below the cap by at most one tick's worth (~1e-3)
        assert!(
            l.velocity_mm_s <= cap && l.velocity_mm_s > cap * (1.0 - 2e-3),
            "{}",
            l.velocity_mm_s
        );
        assert!(c.pulser_speed_scale < 1.0);
        assert!(c.pulse_rate_hz <= 100.0);
    }
    assert!(cs.pulse_rate_hz.within && cs.pulse_rate_hz.limit == Some(100.0));
    assert_eq!(
        s.warnings
            .iter()
            .filter(|w| w.contains("slowed for the pulser"))
            .count(),
        3
    );
}

#[test]
fn the_triggers_file_has_the_issue_header_and_a_row_per_pulse_in_csv_and_parquet() {
    let scan = plan("files", &[0.0, 4.0], GRID);
    let n = scan.summary().cscan.as_ref().unwrap().pulses;
    for format in [lieplan::OutputFormat::Csv, lieplan::OutputFormat::Parquet] {
        let out = scratch(
            &format!("files-out-{}", format.extension()),
            Scratch::Absent,
        );
        let mut dir = OutputDir::new(&out).unwrap();
        let options = WriteOptions {
            format,
            report: false,
            ..WriteOptions::default()
        };
        let files = scan.write_into(&mut dir, &options).unwrap();
        dir.commit().unwrap();
        let name = format.file_name("triggers");
        assert!(files.contains(&name), "{files:?}");
        if format == lieplan::OutputFormat::Csv {
            let text = fs::read_to_string(out.join(&name)).unwrap();
            let mut lines = text.lines();
            assert_eq!(
                lines.next().unwrap(),
                "line,i,u_mm,v_mm,t,k,x,y,z,nx,ny,nz,r11,r12,r13,r21,r22,r23,r31,r32,r33,track_mm,rotary_deg"
            );
            let rows: Vec<&str> = lines.collect();
            assert_eq!(rows.len() as u64, n);
            // the CSV holds the iterator's values exactly (ryu round-trips)
            for (row, p) in rows.iter().zip(scan.pulses()) {
                let p = p.unwrap();
                let c: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
                assert_eq!(c.len(), 23);
                assert_eq!(
                    (c[0], c[1], c[4], c[5]),
                    (p.line as f64, p.i as f64, p.t_s, p.k as f64)
                );
                assert_eq!(&c[6..9], &p.surface_mm);
            }
        } else {
            assert!(fs::metadata(out.join(&name)).unwrap().len() > 0);
            assert!(!out.join("triggers.csv").exists());
        }
        fs::remove_dir_all(&out).unwrap();
    }
}

fn refusal(name: &str, cscan: &str) -> String {
    let c = ScanConfig::read(case(name, &[0.0, 4.0], cscan));
    match c {
        Err(e) => e.to_string(),
        Ok(c) => Scan::new(&c).unwrap_err().to_string(),
    }
}

#[test]
fn invalid_grids_are_refused_by_key() {
    let base = |k: &str, v: &str| GRID.replace(&format!("{k} = "), &format!("{k} = {v}\n# "));
    for (key, value) in [
        ("pitch_mm", "0.0"),
        ("pitch_mm", "-1.0"),
        ("pitch_mm", "nan"),
        ("beam_diameter_mm", "0.0"),
        ("overlap", "0.95"),
        ("overlap", "-0.1"),
    ] {
        let e = refusal(&format!("bad-{key}-{value}"), &base(key, value));
        assert!(e.contains(&format!("cscan.{key}")), "{key} = {value}: {e}");
    }
    let e = refusal("bad-index", &format!("{GRID}index_mm = 0.0\n"));
    assert!(e.contains("cscan.index_mm"), "{e}");
    let e = refusal("bad-prf", &format!("{GRID}max_prf_hz = -5.0\n"));
    assert!(e.contains("cscan.max_prf_hz"), "{e}");
    // a pitch that asks for more pulses than a scan may hold, refused before any is made
    let e = refusal("bad-count", &base("pitch_mm", "1e-9"));
    assert!(e.contains("cscan.pitch_mm") && e.contains("pulses"), "{e}");
    // a pulser so slow that the line it slows needs more ticks than a plan may hold
    let e = refusal("bad-slow", &format!("{GRID}max_prf_hz = 1e-6\n"));
    // (refused before planning, by the line's pulses over the rate: issue 35's estimate)
    assert!(
        e.contains("cscan.max_prf_hz") && e.contains("pulses at most 1e-6 Hz"),
        "{e}"
    );
    let e = refusal("bad-key", &format!("{GRID}pich_mm = 1.0\n"));
    assert!(e.contains("unknown field `pich_mm`"), "{e}");
}

#[test]
fn index_mm_1_2_fills_the_gaps_with_lines_interpolated_on_the_surface() {
    let xs = [0.0, 4.0, 8.0, 12.0, 16.0];
    let scan = plan("index", &xs, &format!("{GRID}index_mm = 1.2\n"));
    let s = scan.summary();
    let cs = s.cscan.as_ref().unwrap();
    // 16 mm across in ⌈16/1.2⌉ = 14 steps of 16/14 = 1.143 mm ≤ 1.2: 15 lines; 4 mm being
    // 3.5 steps, lines 0, 7 and 14 fall on the measured sections 0, 2 and 4, the 12 others
    // are interpolated
    assert_eq!(s.lines, 15);
    assert_eq!(cs.measured_sections, 5);
    assert!(cs.gaps.is_empty(), "{:?}", cs.gaps);
    assert!((cs.covered_fraction - 1.0).abs() < 1e-12);
    let step = 16.0 / 14.0;
    let spacing = cs.line_spacing.unwrap();
    // the interpolated lines lie on the generators' chords: spacing exact to the fits' error
    assert!(
        (spacing.min.spacing_mm - step).abs() < 1e-6
            && (spacing.max.spacing_mm - step).abs() < 1e-6,
        "{spacing:?}"
    );
    assert_eq!(cs.interpolated_lines.len(), 12);
    for l in &cs.interpolated_lines {
        let v = step * l.line as f64;
        let j = (v / 4.0).floor() as i64;
        assert_eq!(l.between_sections, [j, j + 1], "{l:?}");
        assert!((l.fraction - (v - 4.0 * j as f64) / 4.0).abs() < 1e-6);
        assert_eq!(s.per_line[l.line].interpolated_between, Some([j, j + 1]));
        assert_eq!(s.per_line[l.line].section, l.line as i64);
    }
    assert_eq!(s.per_line[0].interpolated_between, None);
    for (line, section) in [(0, 0), (7, 2), (14, 4)] {
        assert_eq!(s.per_line[line].section, section);
        assert_eq!(s.per_line[line].interpolated_between, None);
    }
    // scan.csv's section column holds the line number of an interpolated line, and every
    // pulse of every line lies on the cylinder at its line's x
    let mut seen = std::collections::BTreeSet::new();
    for t in scan.ticks().filter(|t| t.phase == lieplan::Phase::Scan) {
        seen.insert(t.section);
    }
    let want: Vec<i64> = (0..15)
        .map(|l| {
            if l == 7 {
                2
            } else if l == 14 {
                4
            } else {
                l
            }
        })
        .collect();
    let mut want_sorted = want.clone();
    want_sorted.sort_unstable();
    want_sorted.dedup();
    assert_eq!(seen.into_iter().collect::<Vec<_>>(), want_sorted);
    let mut worst = 0.0f64;
    for p in pulses(&scan) {
        let radius = (p.surface_mm[1].powi(2) + p.surface_mm[2].powi(2)).sqrt();
        worst = worst
            .max((radius - R).abs())
            .max((p.surface_mm[0] - step * p.line as f64).abs());
    }
    // splines through points 0.13 mm (measured) and 0.25 mm (interpolated) apart on the
    // circle: ~1e-8 mm off it
    assert!(worst < 1e-6, "{worst} mm");
}

/// Red rectangles of the coverage map (the legend's included).
fn red_rects(scan: &Scan, name: &str) -> usize {
    let out = scratch(name, Scratch::Absent);
    let mut dir = OutputDir::new(&out).unwrap();
    let files = scan.write_into(&mut dir, &WriteOptions::default()).unwrap();
    dir.commit().unwrap();
    assert!(
        files.contains(&"figures/coverage.svg".to_string()),
        "{files:?}"
    );
    let svg = fs::read_to_string(out.join("figures/coverage.svg")).unwrap();
    let page = fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("figures/coverage.svg"));
    fs::remove_dir_all(&out).unwrap();
    svg.split("<rect")
        .filter(|r| r.contains("fill=\"#D62728\""))
        .count()
}

#[test]
fn the_coverage_map_draws_every_gap_in_red_and_none_when_the_index_closes_them() {
    let xs = [0.0, 4.0, 8.0, 12.0, 16.0];
    let gaps = plan("map-gaps", &xs, GRID);
    assert_eq!(red_rects(&gaps, "map-gaps-out"), 4 + 1);
    let closed = plan("map-closed", &xs, &format!("{GRID}index_mm = 1.2\n"));
    assert_eq!(red_rects(&closed, "map-closed-out"), 1);
}
