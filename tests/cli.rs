//! The `lieplan` binary as a user runs it: the demo, the demo's config through `plan`, every
//! invalid input in tests/data, and what a failed run leaves behind.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

mod common;
use common::{lieplan, scratch, Scratch};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_demo_writes_every_file_with_the_documented_headers() {
    let out = scratch("demo", Scratch::Absent);
    let o = lieplan(&["demo", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        !stdout.contains(" NO\n"),
        "every row of the paper table agrees:\n{stdout}"
    );
    let table = paper_table(&stdout);
    let names: Vec<&str> = table.iter().map(|r| r.quantity.as_str()).collect();
    assert_eq!(
        names, PAPER_ROWS,
        "the rows of demo::paper_table, in order:\n{stdout}"
    );
    for r in &table {
        assert_eq!(r.agrees, "yes", "{}: {r:?}", r.quantity);
    }
    for m in ["lie-algebra", "geodesic", "euler-xyz"] {
        let text = fs::read_to_string(out.join(format!("trajectory-{m}.csv"))).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            "k,t,s,v,l,x,y,z,r11,r12,r13,r21,r22,r23,r31,r32,r33,qw,qx,qy,qz,rx,ry,rz,wx,wy,wz"
        );
        let rows: Vec<&str> = lines.collect();
        assert_eq!(rows.len(), 11050, "k = 0..=11049");
        let last: Vec<f64> = rows[11049].split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(last[0], 11049.0);
        assert_eq!(last[4], 1.0, "l_N = 1 exactly");
        assert!((last[2] - 1004.9).abs() < 1e-9, "s_N = L");
    }
    let joints = fs::read_to_string(out.join("joints.csv")).unwrap();
    assert!(joints.starts_with(
        "k,t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6\n"
    ));
    assert_eq!(joints.lines().count(), 11051);
    let s = read_json(&out.join("summary.json"));
    for key in [
        "n",
        "n_accel",
        "n_cruise",
        "period_s",
        "length_mm",
        "duration_s",
        "velocity_mm_s",
        "acceleration_mm_s2",
        "method",
        "start",
        "end",
        "coplanarity_residual",
        "rotation_travelled_rad",
        "comparison",
        "fit",
        "robot",
    ] {
        assert!(s.get(key).is_some(), "summary.json has {key}");
    }
    assert_eq!(s["n"], 11049);
    assert_eq!(s["n_accel"], 1000);
    let c = &s["comparison"]["geodesic"];
    assert!(c["max_distance_rad"].as_f64().unwrap() < 0.025);
    demo_summary_values_hold(&s, &out);
    paper_table_shows_the_summary(&table, &s);
    // no temporary file left behind
    for e in fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.ends_with(".tmp"), "{name}");
    }
    fs::remove_dir_all(&out).unwrap();
}

#[test]
fn the_written_demo_config_plans_the_same_as_the_demo() {
    let cfg = scratch("democfg", Scratch::Absent);
    let o = lieplan(&["demo", "--write-config", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan_out = scratch("democfg-plan", Scratch::Absent);
    let o = lieplan(&[
        "plan",
        cfg.join("demo.toml").to_str().unwrap(),
        "--out",
        plan_out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let demo_out = scratch("democfg-demo", Scratch::Absent);
    assert!(lieplan(&["demo", "--out", demo_out.to_str().unwrap()])
        .status
        .success());
    let (a, b) = (
        read_json(&plan_out.join("summary.json")),
        read_json(&demo_out.join("summary.json")),
    );
    for key in [
        "n",
        "length_mm",
        "comparison",
        "rotation_travelled_rad",
        "coplanarity_residual",
    ] {
        assert_eq!(a[key], b[key], "{key}");
    }
    // the plan's own trajectory is the demo's Algorithm 1 file, to the last digit
    assert_eq!(
        fs::read_to_string(plan_out.join("trajectory.csv")).unwrap(),
        fs::read_to_string(demo_out.join("trajectory-lie-algebra.csv")).unwrap()
    );
    for d in [cfg, plan_out, demo_out] {
        fs::remove_dir_all(d).unwrap();
    }
}

/// Every `tests/data/invalid_*` config is refused with exit status 1, one line on stderr that
/// names the culprit (the `# expect:` text of its first line), no panic, and no output folder.
#[test]
fn every_invalid_input_is_refused_by_name() {
    let mut seen = 0;
    for entry in fs::read_dir(data("")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        if !name.starts_with("invalid_") {
            continue;
        }
        seen += 1;
        let text = fs::read_to_string(&path).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{name} starts with '# expect: <text>'"));
        let out = scratch(&name, Scratch::Absent);
        let o = lieplan(&[
            "plan",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {stderr}");
        assert!(
            stderr.contains(expect),
            "{name}: expected {expect:?} in {stderr:?}"
        );
        assert_eq!(
            stderr.trim_end().lines().count(),
            1,
            "{name}: one line: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{name}");
        assert!(
            !out.exists(),
            "{name}: nothing is written when planning fails"
        );
    }
    assert!(seen >= 14, "found {seen} invalid inputs");
}

/// Every file of a folder (recursively) with its bytes, sorted by path.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let bytes = fs::read(&p).unwrap();
                files.push((p, bytes));
            }
        }
    }
    files.sort();
    files
}

#[test]
fn a_failed_run_leaves_earlier_results_whole() {
    let out = scratch("keep", Scratch::Absent);
    assert!(lieplan(&["demo", "--out", out.to_str().unwrap()])
        .status
        .success());
    let before = snapshot(&out);
    let bad = data("invalid_nan_in_points.toml");
    let o = lieplan(&[
        "plan",
        bad.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let after = snapshot(&out);
    assert_eq!(before, after, "the folder is exactly as it was");
    fs::remove_dir_all(&out).unwrap();
}

#[test]
fn an_output_path_that_is_a_file_is_refused() {
    let file = scratch("a-file", Scratch::Absent);
    fs::write(&file, "not lieplan's").unwrap();
    let o = lieplan(&["demo", "--out", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a folder"));
    assert_eq!(fs::read_to_string(&file).unwrap(), "not lieplan's");
    fs::remove_file(&file).unwrap();
}

#[test]
fn usage_errors_exit_with_2() {
    assert_eq!(lieplan(&["plan"]).status.code(), Some(2));
    assert_eq!(lieplan(&["no-such-command"]).status.code(), Some(2));
    assert_eq!(lieplan(&["demo", "--bogus"]).status.code(), Some(2));
    assert_eq!(lieplan(&["--help"]).status.code(), Some(0));
}

#[test]
fn a_file_lieplan_did_not_write_is_never_replaced() {
    let out = scratch("not-ours", Scratch::Absent);
    fs::create_dir_all(&out).unwrap();
    fs::write(out.join("summary.json"), "the user's own notes").unwrap();
    let o = lieplan(&["demo", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("summary.json") && stderr.contains("not written by lieplan"),
        "{stderr}"
    );
    // nothing else appeared either
    assert_eq!(snapshot(&out).len(), 1);
    assert_eq!(
        fs::read_to_string(out.join("summary.json")).unwrap(),
        "the user's own notes"
    );
    // a folder lieplan wrote is replaced run after run
    let ours = scratch("ours", Scratch::Absent);
    assert!(lieplan(&["demo", "--out", ours.to_str().unwrap()])
        .status
        .success());
    // spoil two of lieplan's own files: the next run must write them again, whole
    fs::write(ours.join("summary.json"), "spoilt").unwrap();
    fs::write(ours.join("figures/path.svg"), "").unwrap();
    assert!(lieplan(&["demo", "--out", ours.to_str().unwrap()])
        .status
        .success());
    let fresh = scratch("ours-fresh", Scratch::Absent);
    assert!(lieplan(&["demo", "--out", fresh.to_str().unwrap()])
        .status
        .success());
    let (second, first_time) = (relative_snapshot(&ours), relative_snapshot(&fresh));
    assert_eq!(
        second.iter().map(|(p, _)| p).collect::<Vec<_>>(),
        first_time.iter().map(|(p, _)| p).collect::<Vec<_>>(),
        "the same files"
    );
    for ((path, a), (_, b)) in second.iter().zip(&first_time) {
        let same = common::manifest::comparable(path, a) == common::manifest::comparable(path, b);
        assert!(same, "{} differs from a fresh run's", path.display());
    }
    manifest_lists_exactly_the_files(&ours);
    for d in [out, ours, fresh] {
        fs::remove_dir_all(d).unwrap();
    }
}

/// Every file of a folder with its bytes, by path relative to the folder, sorted.
fn relative_snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files: Vec<_> = snapshot(dir)
        .into_iter()
        .map(|(p, b)| (p.strip_prefix(dir).unwrap().to_path_buf(), b))
        .collect();
    files.sort();
    files
}

/// The folder's `.lieplan-files` manifest (comment lines, then a line a file:
/// `tests/common/manifest.rs`) names exactly the files in the folder other than itself, and
/// records no temporary file.
fn manifest_lists_exactly_the_files(dir: &Path) -> Vec<String> {
    let text = fs::read_to_string(dir.join(".lieplan-files")).unwrap();
    let mut listed = common::manifest::files(dir);
    assert!(text.starts_with("# "), "{text}");
    assert!(common::manifest::temps(dir).is_empty(), "{text}");
    let n = listed.len();
    listed.sort();
    listed.dedup();
    assert_eq!(listed.len(), n, "no file listed twice: {text}");
    let present: Vec<String> = relative_snapshot(dir)
        .into_iter()
        .map(|(p, _)| p.to_str().unwrap().to_string())
        .filter(|p| p != ".lieplan-files")
        .collect();
    assert_eq!(listed, present, "{}", dir.display());
    listed
}

#[test]
fn temporaries_of_a_killed_run_are_removed_by_the_next() {
    let out = scratch("stale", Scratch::Absent);
    fs::create_dir_all(&out).unwrap();
    // a killed run's temporary, recorded in the manifest before it was made, by a process
    // that is gone (PID 4194304 is above Linux's pid_max: no such process can be alive)
    let name = format!(".lieplan-{}-trajectory.csv.tmp", "5e".repeat(16));
    let stale = out.join(&name);
    fs::write(&stale, "half a row").unwrap();
    fs::write(
        out.join(".lieplan-files"),
        format!("# files written by lieplan\ntemp\t4194304\t{name}\n"),
    )
    .unwrap();
    // a file named like a temporary that the manifest does not record is not lieplan's
    let look_alike = out.join(".lieplan-4194304-trajectory.csv.tmp");
    fs::write(&look_alike, "the user's").unwrap();
    let mine = out.join("notes.txt");
    fs::write(&mine, "kept").unwrap();
    assert!(
        lieplan(&["demo", "--no-report", "--out", out.to_str().unwrap()])
            .status
            .success()
    );
    assert!(!stale.exists(), "a dead run's temporary is removed");
    assert_eq!(fs::read_to_string(&look_alike).unwrap(), "the user's");
    assert_eq!(fs::read_to_string(&mine).unwrap(), "kept");
    assert!(common::manifest::temps(&out).is_empty());
    fs::remove_dir_all(&out).unwrap();
}

// ---------------------------------------------------------------------------------------------
// The demo's printed paper table and its summary.json, checked against the paper's printed
// values, the trapezoid of eq. (19) (docs/paper.md), and orientations recomputed from the
// trajectory CSVs by nalgebra's quaternion routines, which share no code with lieplan's so3.

/// The rows of the demo's paper table (src/demo.rs `paper_table`), in order. The demo always
/// has a robot and both rivals, so every optional row is there.
const PAPER_ROWS: [&str; 15] = [
    "U_0 (33): u12, u13, u23",
    "U_N (34): u12, u13, u23",
    "omega_0 (35)",
    "omega_N (35)",
    "K_0 (36)",
    "K_N (36)",
    "N",
    "N0",
    "coplanarity residual max|K_k.n| (3.3.1)",
    "max d(Alg. 1, quaternion) (15), at k",
    "max d(Alg. 1, Euler angle) (15), at k",
    "joints continuous, within limits (Figs. 9-10)",
    "smallest |q5|, wrist singularity at 0",
    "FK poses' axes coplanar (Fig. 16)",
    "FK round trip (position, rotation)",
];

/// One printed row of the paper table.
#[derive(Debug)]
struct TableRow {
    quantity: String,
    paper: String,
    lieplan: String,
    agrees: String,
}

/// The table `demo::format_table` prints: a header "quantity  paper  lieplan  agrees" whose
/// words start the four columns, then one line per row up to the first blank line.
fn paper_table(stdout: &str) -> Vec<TableRow> {
    let mut lines = stdout.lines().skip_while(|l| !l.starts_with("quantity "));
    let header = lines.next().expect("the paper table's header");
    let col = |w: &str| {
        header
            .find(w)
            .unwrap_or_else(|| panic!("{w} in {header:?}"))
    };
    let (c1, c2, c3) = (col("paper"), col("lieplan"), col("agrees"));
    assert!(2 <= c1 && c1 < c2 && c2 < c3, "{header}");
    assert_eq!(&header[c3..], "agrees", "{header}");
    lines
        .take_while(|l| !l.trim().is_empty())
        .map(|l| {
            assert!(l.is_ascii() && l.len() > c3, "{l:?}");
            // the columns are aligned: two spaces at least before each
            for c in [c1, c2, c3] {
                assert_eq!(&l[c - 2..c], "  ", "misaligned: {l:?}");
            }
            TableRow {
                quantity: l[..c1].trim().to_string(),
                paper: l[c1..c2].trim().to_string(),
                lieplan: l[c2..c3].trim().to_string(),
                agrees: l[c3..].trim().to_string(),
            }
        })
        .collect()
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

fn vec3(v: &serde_json::Value) -> Vector3<f64> {
    Vector3::new(num(&v[0]), num(&v[1]), num(&v[2]))
}

fn mat3(v: &serde_json::Value) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| num(&v[r][c]))
}

fn fmt4(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("({})", parts.join(", "))
}

/// Each row shows summary.json's value and the paper's printed one, and its "yes" is
/// recomputed here from the summary's full-precision values.
fn paper_table_shows_the_summary(table: &[TableRow], s: &serde_json::Value) {
    let row = |name: &str| {
        table
            .iter()
            .find(|r| r.quantity == name)
            .unwrap_or_else(|| panic!("row {name}"))
    };
    let (w0, wn) = (
        vec3(&s["start"]["rotation_vector"]),
        vec3(&s["end"]["rotation_vector"]),
    );
    let (k0, kn) = (vec3(&s["start"]["axis"]), vec3(&s["end"]["axis"]));
    // The paper's printed values (eqs. 33-36). Agreement is within one unit of the 4th decimal:
    // the paper's inputs (eqs. 31-32) are themselves rounded to 4 decimals (docs/demo.md).
    for (name, paper, ours) in [
        (
            PAPER_ROWS[0],
            [-0.0439, 2.8753, -0.3553],
            [-w0.z, w0.y, -w0.x],
        ),
        (
            PAPER_ROWS[1],
            [-0.1587, 2.5877, -0.6408],
            [-wn.z, wn.y, -wn.x],
        ),
        (PAPER_ROWS[2], [0.3553, 2.8753, 0.0439], [w0.x, w0.y, w0.z]),
        (PAPER_ROWS[3], [0.6408, 2.5877, 0.1587], [wn.x, wn.y, wn.z]),
        (PAPER_ROWS[4], [0.1226, 0.9923, 0.0151], [k0.x, k0.y, k0.z]),
        (PAPER_ROWS[5], [0.2399, 0.9689, 0.0594], [kn.x, kn.y, kn.z]),
    ] {
        let r = row(name);
        assert_eq!(r.paper, fmt4(&paper), "{name}");
        assert_eq!(r.lieplan, fmt4(&ours), "{name}");
        for (p, o) in paper.iter().zip(&ours) {
            assert!((p - o).abs() <= 1e-4 * (1.0 + 1e-9), "{name}: {o} vs {p}");
        }
    }
    // the axes are the unit rotation vectors
    assert!((k0 - w0.normalize()).norm() < 1e-15 && (kn - wn.normalize()).norm() < 1e-15);
    assert_eq!(
        (row("N").paper.as_str(), row("N").lieplan.as_str()),
        ("11049", "11049")
    );
    assert_eq!(
        (row("N0").paper.as_str(), row("N0").lieplan.as_str()),
        ("1000", "1000")
    );
    let cop = num(&s["coplanarity_residual"]);
    assert!(cop < 1e-12, "{cop}");
    assert_eq!(row(PAPER_ROWS[8]).lieplan, format!("{cop:.1e}"));
    for (name, rival) in [(PAPER_ROWS[9], "geodesic"), (PAPER_ROWS[10], "euler-xyz")] {
        let c = &s["comparison"][rival];
        let (d, at) = (num(&c["max_distance_rad"]), c["at"].as_u64().unwrap());
        assert_eq!(row(name).paper, "< 0.025, near 5500");
        assert_eq!(row(name).lieplan, format!("{d:.4}, at {at}"));
        assert!(
            d < 0.025 && (at as i64 - 5500).abs() <= 300,
            "{name}: {d} at {at}"
        );
    }
    let r = &s["robot"];
    assert_eq!(r["reachable"], true);
    assert_eq!(r["branch_changes"], 0);
    let ratio = num(&r["max_joint_speed_ratio"]);
    assert!(ratio <= 1.0, "{ratio}");
    assert!(row(PAPER_ROWS[11])
        .lieplan
        .starts_with(&format!("max |qd|/limit {ratio:.4}, 0 branch changes")));
    let q5 = num(&r["min_abs_q5_deg"]);
    assert!(q5 > num(&r["singularity_threshold_deg"]));
    assert_eq!(row(PAPER_ROWS[12]).lieplan, format!("{q5:.2} deg"));
    assert!(num(&r["fk_coplanarity_residual"]) < 1e-9);
    assert!(num(&r["fk_max_position_error_mm"]) < 1e-6);
    assert!(num(&r["fk_max_rotation_error_rad"]) < 1e-9);
}

/// A CSV of numbers: its header and rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap_or_else(|_| panic!("{c:?} in {l}")))
                .collect()
        })
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("column {name}"))
}

/// The rotation of a trajectory row, from its r11..r33 columns, as nalgebra's unit quaternion.
fn row_rotation(header: &[String], row: &[f64]) -> UnitQuaternion<f64> {
    let r11 = column(header, "r11");
    let m = Matrix3::from_fn(|r, c| row[r11 + 3 * r + c]);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m))
}

/// The angle between two rotations as 2·atan2(|v|, |w|) of q1⁻¹q2: well conditioned at every
/// angle (nalgebra's `angle_to` takes acos(w), which near the identity turns a 1e-16 error of
/// w into ~1e-8 rad).
fn small_angle(q1: &UnitQuaternion<f64>, q2: &UnitQuaternion<f64>) -> f64 {
    let d = q1.inverse() * q2;
    2.0 * d.imag().norm().atan2(d.w.abs())
}

/// ceil(x), where values within 1e-9 relative of an integer count as that integer: the
/// quantisation of src/profile.rs (tol::TICK_CEIL_REL).
fn ceil_tol(x: f64) -> f64 {
    let r = x.round();
    if (x - r).abs() <= 1e-9 * r.abs().max(1.0) {
        r
    } else {
        x.ceil()
    }
}

/// summary.json against the trapezoid of eq. (19) and the CSVs, and the comparison of the
/// methods recomputed by an independent route.
fn demo_summary_values_hold(s: &serde_json::Value, out: &Path) {
    let (t, v, a) = (0.001, 100.0, 100.0); // the paper's Section 3 (docs/paper.md, units)
    assert_eq!(num(&s["period_s"]), t);
    let req = &s["requested"];
    assert_eq!(
        (
            num(&req["period_s"]),
            num(&req["max_velocity_mm_s"]),
            num(&req["max_acceleration_mm_s2"])
        ),
        (t, v, a)
    );
    let length = num(&s["length_mm"]);
    // the fit is exact to ~1e-13 mm and its arc length integrated to ~1e-13 relative
    assert!((length - 1004.9).abs() < 1e-9, "{length}");
    assert_eq!(num(&s["fit"]["length_mm"]), length);
    // eq. (19) with the errata's ranges: N0 = t0/T whole ticks of acceleration (v/(aT)
    // rounded up), N1 = L/(vT) rounded up, N = N1 + N0
    let n0 = ceil_tol(v / (a * t));
    let n1 = ceil_tol(length / (v * t));
    let n = n1 + n0;
    assert_eq!((n0, n1, n), (1000.0, 10049.0, 11049.0));
    assert_eq!(num(&s["n_accel"]), n0);
    assert_eq!(num(&s["n_cruise"]), n1 - n0);
    assert_eq!(num(&s["n"]), n);
    // N·T to the round-off of one product
    assert!((num(&s["duration_s"]) - n * t).abs() < 1e-12);
    // the speed and acceleration actually used: v' = L/(N1·T), a' = v'/(N0·T), never above
    // the limits (1e-12 relative: a division or two of round-off)
    let v_used = num(&s["velocity_mm_s"]);
    let a_used = num(&s["acceleration_mm_s2"]);
    assert!((v_used - length / (n1 * t)).abs() < 1e-12 * v);
    assert!((a_used - v_used / (n0 * t)).abs() < 1e-12 * a);
    assert!(v_used <= v && a_used <= a);
    assert_eq!(s["method"], "lie-algebra");

    // the trajectory's s column follows eq. (19) tick by tick: S_k of ~1e3 mm carries ~2e-13
    // of round-off, so a difference of two is good to 1e-12
    let (h_lie, lie) = read_csv(&out.join("trajectory-lie-algebra.csv"));
    let (h_geo, geo) = read_csv(&out.join("trajectory-geodesic.csv"));
    let (h_eul, eul) = read_csv(&out.join("trajectory-euler-xyz.csv"));
    let (cs, cv, cl) = (
        column(&h_lie, "s"),
        column(&h_lie, "v"),
        column(&h_lie, "l"),
    );
    let n = n as usize;
    let (n0, n1) = (n0 as usize, n1 as usize);
    assert_eq!(lie.len(), n + 1);
    let half_at2 = 0.5 * a_used * t * t;
    for k in 1..=n {
        let expect = if k <= n0 {
            half_at2 * (2 * k - 1) as f64
        } else if k <= n1 {
            v_used * t
        } else {
            half_at2 * (2 * (n + 1 - k) - 1) as f64
        };
        let step = lie[k][cs] - lie[k - 1][cs];
        assert!((step - expect).abs() < 1e-12, "s_{k} = {step} vs {expect}");
        assert!((lie[k][cv] * t - expect).abs() < 1e-15, "v_{k}");
    }
    // S_N = L exactly in the CSV; serde_json's default float parser (no `float_roundtrip`)
    // may read summary.json's shortest digits 1 ulp off, hence 2 ulp
    assert!(
        (lie[n][cs] - length).abs() <= 2.0 * f64::EPSILON * length,
        "S_N = {} vs L = {length}",
        lie[n][cs]
    );
    assert_eq!((lie[0][cl], lie[n][cl]), (0.0, 1.0));

    // Orientations by nalgebra's quaternions from the end matrices of summary.json: Algorithm 1
    // is exp((1 − l)ω_0 + l·ω_N) with ω by UnitQuaternion::scaled_axis and exp by
    // from_scaled_axis; the geodesic is UnitQuaternion::slerp; X-Y-Z Euler angles are read off
    // the matrices (A = Rx(α)Ry(β)Rz(γ): r13 = sβ, r12 = −cβ·sγ, r23 = −sα·cβ) and
    // interpolated, α and γ the short way.
    let a0 = mat3(&s["start"]["matrix"]);
    let an = mat3(&s["end"]["matrix"]);
    for m in [a0, an] {
        assert!((m * m.transpose() - Matrix3::identity()).amax() < 1e-14);
        assert!((m.determinant() - 1.0).abs() < 1e-14);
    }
    let q0 = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(a0));
    let qn = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(an));
    let (w0, wn) = (q0.scaled_axis(), qn.scaled_axis());
    // θ ≈ 2.9 rad: 2·acos(w) is well conditioned there (w ≈ 0.12), so 1e-13 is 100× margin
    assert!((w0 - vec3(&s["start"]["rotation_vector"])).norm() < 1e-13);
    assert!((wn - vec3(&s["end"]["rotation_vector"])).norm() < 1e-13);
    let geodesic = q0.angle_to(&qn);
    assert!((num(&s["geodesic_distance_rad"]) - geodesic).abs() < 1e-13);
    let euler = |m: &Matrix3<f64>| {
        Vector3::new(
            (-m[(1, 2)]).atan2(m[(2, 2)]),
            m[(0, 2)].atan2(m[(0, 0)].hypot(m[(0, 1)])),
            (-m[(0, 1)]).atan2(m[(0, 0)]),
        )
    };
    let (e0, mut en) = (euler(&a0), euler(&an));
    for i in [0, 2] {
        en[i] -=
            (2.0 * std::f64::consts::PI) * ((en[i] - e0[i]) / (2.0 * std::f64::consts::PI)).round();
    }
    let from_euler = |e: Vector3<f64>| {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), e.x)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), e.y)
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), e.z)
    };
    let mut worst = [0.0f64; 3];
    let mut max = [(0.0f64, 0usize); 2];
    let mut dist = [vec![0.0; n + 1], vec![0.0; n + 1]];
    let mut travelled = [0.0f64; 3];
    let mut prev: Option<[UnitQuaternion<f64>; 3]> = None;
    for k in 0..=n {
        let l = lie[k][cl];
        let ours = [
            UnitQuaternion::from_scaled_axis(w0 + (wn - w0) * l),
            q0.slerp(&qn, l),
            from_euler(e0 + (en - e0) * l),
        ];
        let csv = [
            row_rotation(&h_lie, &lie[k]),
            row_rotation(&h_geo, &geo[k]),
            row_rotation(&h_eul, &eul[k]),
        ];
        for i in 0..3 {
            worst[i] = worst[i].max(small_angle(&ours[i], &csv[i]));
        }
        for i in 0..2 {
            // nalgebra's angle_to, 2·acos(w): near 0.006 rad its error is ~2ε/sin(θ/2) ≈ 1e-13
            let d = ours[0].angle_to(&ours[i + 1]);
            dist[i][k] = d;
            if d > max[i].0 {
                max[i] = (d, k);
            }
        }
        if let Some(p) = prev {
            for i in 0..3 {
                travelled[i] += small_angle(&p[i], &csv[i]);
            }
        }
        prev = Some(csv);
    }
    // each route rounds to ~1e-16 per operation on O(1) numbers: 1e-12 rad is 1000× margin
    for (i, m) in ["lie-algebra", "geodesic", "euler-xyz"].iter().enumerate() {
        assert!(worst[i] < 1e-12, "{m}: CSV vs nalgebra {:e} rad", worst[i]);
    }
    for (i, rival) in ["geodesic", "euler-xyz"].iter().enumerate() {
        let c = &s["comparison"][rival];
        let (d, at) = (
            num(&c["max_distance_rad"]),
            c["at"].as_u64().unwrap() as usize,
        );
        // both routes resolve the 0.006-0.008 rad distances to ~1e-13; neighbouring ticks
        // near the maximum differ by ~1e-10, so the reported tick is a maximiser to 1e-12
        assert!((d - max[i].0).abs() < 1e-12, "{rival}: {d} vs {}", max[i].0);
        assert!(
            (dist[i][at] - max[i].0).abs() < 1e-12,
            "{rival}: at {at}, we {}",
            max[i].1
        );
    }
    // docs/paper.md: about 0.006 rad (slerp) and 0.008 rad (Euler), both near point 5,500
    assert!((max[0].0 - 0.006).abs() < 5e-4 && (max[1].0 - 0.008).abs() < 5e-4);
    // rotation travelled Σ d(A_{k−1}, A_k) over 11049 steps, each resolved to ~2e-16 rad
    for (i, m) in ["lie-algebra", "geodesic", "euler-xyz"].iter().enumerate() {
        let reported = num(&s["rotation_travelled_rad"][m]);
        assert!(
            (reported - travelled[i]).abs() < 1e-11,
            "{m}: {reported} vs {}",
            travelled[i]
        );
        let a = s["analysis"].as_array().unwrap();
        let entry = a.iter().find(|e| e["method"] == *m).unwrap();
        assert_eq!(num(&entry["rotation_travelled_rad"]), reported);
    }
    assert!(
        (travelled[1] - geodesic).abs() < 1e-11,
        "the geodesic turns no further"
    );
    assert_eq!(
        s["coplanarity_residual"],
        s["analysis"][0]["coplanarity_residual"]
    );
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
        .join(format!("{name}.toml"))
}

/// `--no-report` writes the CSVs and summary.json and neither report.html nor figures/, for
/// `demo` and for `plan`, and the manifest lists only what was written.
#[test]
fn no_report_writes_no_report_and_no_figures() {
    let demo = scratch("no-report-demo", Scratch::Absent);
    let o = lieplan(&["demo", "--no-report", "--out", demo.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("report:"));
    let plan = scratch("no-report-plan", Scratch::Absent);
    let o = lieplan(&[
        "plan",
        example("blade-section").to_str().unwrap(),
        "--no-report",
        "--out",
        plan.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("report:"));
    // the plan's config.toml too (the demo's points are built in: it has no config to write)
    for (dir, trajectories) in [
        (
            &demo,
            &[
                "trajectory-lie-algebra.csv",
                "trajectory-geodesic.csv",
                "trajectory-euler-xyz.csv",
            ][..],
        ),
        (
            &plan,
            &[
                "trajectory.csv",
                "trajectory-geodesic.csv",
                "trajectory-euler-xyz.csv",
                "config.toml",
            ][..],
        ),
    ] {
        assert!(!dir.join("report.html").exists(), "{}", dir.display());
        assert!(!dir.join("figures").exists(), "{}", dir.display());
        let mut expect: Vec<String> = ["joints.csv", "summary.json"]
            .iter()
            .chain(trajectories.iter())
            .map(|s| s.to_string())
            .collect();
        expect.sort();
        assert_eq!(manifest_lists_exactly_the_files(dir), expect);
    }
    // and without the flag both are there, the figures listed in the manifest
    let with = scratch("with-report-plan", Scratch::Absent);
    let o = lieplan(&[
        "plan",
        example("blade-section").to_str().unwrap(),
        "--out",
        with.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(with.join("report.html").is_file() && with.join("figures").is_dir());
    let listed = manifest_lists_exactly_the_files(&with);
    assert!(
        listed.iter().any(|f| f.starts_with("figures/")),
        "{listed:?}"
    );
    for d in [demo, plan, with] {
        fs::remove_dir_all(d).unwrap();
    }
}

/// The whole-blade raster scan of examples/blade-scan through the binary.
#[test]
fn the_blade_scan_example_scans() {
    let out = scratch("scan", Scratch::Absent);
    let o = lieplan(&[
        "scan",
        example("blade-scan").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (header, rows) = {
        let text = fs::read_to_string(out.join("scan.csv")).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap().to_string();
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        (header, rows)
    };
    assert_eq!(
        header,
        "k,t,section,phase,x,y,z,r11,r12,r13,r21,r22,r23,r31,r32,r33,qw,qx,qy,qz,\
         track_mm,track_mm_s,rotary_deg,rotary_deg_s,q1,q2,q3,q4,q5,q6"
    );
    let s = read_json(&out.join("summary.json"));
    let ticks = s["ticks"].as_u64().expect("ticks") as usize;
    assert_eq!(ticks, rows.len(), "one row per tick");
    let period = num(&s["period_s"]);
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 30, "row {k}");
        assert_eq!(r[0], k.to_string(), "k runs 0, 1, 2, ...");
        let t: f64 = r[1].parse().unwrap();
        // t = k·T: t ≤ 84 s, so one product rounds to ~1e-14 s
        assert!((t - k as f64 * period).abs() < 1e-12, "row {k}: t = {t}");
    }
    // the duration is that of the last tick, (ticks − 1)·T
    assert!((num(&s["duration_s"]) - (ticks - 1) as f64 * period).abs() < 1e-12);
    assert_eq!(s["lines"], 50);
    assert!(out.join("report.html").is_file());
    manifest_lists_exactly_the_files(&out);
    fs::remove_dir_all(&out).unwrap();
}

#[test]
fn scan_usage_errors_exit_with_2() {
    let cfg = example("blade-scan");
    let out = scratch("scan-usage", Scratch::Absent);
    for args in [
        vec!["scan"],
        vec!["scan", cfg.to_str().unwrap()],
        vec![
            "scan",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--bogus",
        ],
        vec!["scan", cfg.to_str().unwrap(), "--out"],
    ] {
        let o = lieplan(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(!String::from_utf8_lossy(&o.stderr).is_empty(), "{args:?}");
        assert!(!out.exists(), "{args:?}: nothing written");
    }
}

/// `lieplan bench` with small sizes: the table, the JSON object, and the parallel lines.
#[test]
fn bench_runs_at_small_sizes() {
    let stages = [
        "profile_ns",
        "lie_algebra_ns",
        "geodesic_ns",
        "euler_xyz_ns",
        "polynomial_ns",
        "spline_ns",
        "ik_ns",
        "csv_ns",
        "plan_ns",
        "one_line_one_thread_s",
        "two_lines_two_threads_s",
    ];
    let o = lieplan(&["bench", "--ticks", "2000", "--repetitions", "1"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("minimum of 1 runs"), "{table}");
    for stage in [
        "profile",
        "lie-algebra pose",
        "IK, continuing",
        "whole plan",
    ] {
        assert!(
            table
                .lines()
                .any(|l| l.starts_with(stage) && l.ends_with(" ns/tick")),
            "{stage}: {table}"
        );
    }
    let o = lieplan(&["bench", "--ticks", "2000", "--repetitions", "1", "--json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(j["repetitions"], 1);
    // the ticks asked for, give or take the quantisation of the profile to whole ticks
    let ticks = j["ticks"].as_u64().unwrap();
    assert!((2000..2100).contains(&ticks), "{ticks}");
    assert!(j["cpu"].is_string());
    for key in stages {
        let v = j[key].as_f64().unwrap_or_else(|| panic!("{key}: {j}"));
        assert!(v.is_finite() && v > 0.0, "{key} = {v}");
    }
    // the scan stage times the example scan: its tick count is the scan's own
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan/blade-scan.toml");
    let scan = lieplan::Scan::new(&lieplan::ScanConfig::read(&example).unwrap()).unwrap();
    assert_eq!(
        j["scan"]["ticks"].as_u64(),
        Some(scan.summary().ticks),
        "{j}"
    );
    for key in ["plan_s", "write_s"] {
        let v = j["scan"][key].as_f64().unwrap();
        assert!(v.is_finite() && v > 0.0, "scan {key} = {v}");
    }
    // Linux reports the peak resident memory; a bench this small stays well under a GiB
    let rss = j["peak_rss_mib"].as_f64().expect("VmHWM on Linux");
    assert!(rss > 1.0 && rss < 1024.0, "{rss} MiB");
    // a missing scan config skips the stage and says so
    let o = lieplan(&[
        "bench",
        "--ticks",
        "1000",
        "--repetitions",
        "1",
        "--scan",
        "no-such-scan.toml",
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout)
        .contains("scan stage skipped: no-such-scan.toml not found"));
    let child = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["bench", "--lines", "2", "--ticks", "1000"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id();
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let line = String::from_utf8_lossy(&o.stdout);
    assert!(line.starts_with("2 lines of 1000 ticks"), "{line}");
    // its scratch folder (src/bench.rs parallel_lines) is removed
    let scratch = std::env::temp_dir().join(format!("lieplan-bench-lines-{pid}"));
    assert!(!scratch.exists(), "{}", scratch.display());
}

/// bench refuses what means nothing (exit 2, a usage error) and honours --json with
/// --lines.
#[test]
fn bench_refuses_meaningless_sizes_and_honours_json_everywhere() {
    for args in [
        ["bench", "--ticks", "0"],
        ["bench", "--ticks", "999"],
        ["bench", "--repetitions", "0"],
        ["bench", "--lines", "0"],
    ] {
        let o = lieplan(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("invalid value"));
    }
    let o = lieplan(&["bench", "--lines", "2", "--ticks", "1000", "--json"]);
    assert_eq!(o.status.code(), Some(0));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(j["lines"], 2);
    assert_eq!(j["ticks_per_line"], 1000);
    let (wall, per_tick) = (
        j["wall_s"].as_f64().unwrap(),
        j["ns_per_tick"].as_f64().unwrap(),
    );
    assert!(wall > 0.0 && wall.is_finite());
    // ns per tick is the wall time over lines × ticks, to round-off
    assert!((per_tick - wall * 1e9 / 2000.0).abs() <= 1e-9 * per_tick);
}

/// The demo's first line says what happens to the printed A_N and where it is
/// explained, instead of a bare "is refused" on a successful run.
#[test]
fn the_demo_says_which_a_n_it_plans_with() {
    let out = std::env::temp_dir().join(format!("lieplan-cli-demo-first-{}", std::process::id()));
    let o = lieplan(&["demo", "--no-report", "--out", out.to_str().unwrap()]);
    assert!(o.status.success());
    let stdout = String::from_utf8_lossy(&o.stdout);
    let first = stdout.lines().next().unwrap();
    assert!(
        first.starts_with("eq. (32)'s A_N as printed is not a rotation (")
            && first.ends_with("planning with the corrected A_N (docs/paper.md)"),
        "{first}"
    );
    assert!(Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs/paper.md")
        .is_file());
    let _ = std::fs::remove_dir_all(&out);
}

/// Refusals the library cannot place name the config and key, or `--out`.
#[test]
fn refusals_name_the_config_key_or_the_out_argument() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("lieplan-cli-blame-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // an unreachable tick: the config and its [robot]
    let unreachable = root.join("tests/data/invalid_unreachable.toml");
    let o = lieplan(&[
        "plan",
        unreachable.to_str().unwrap(),
        "--out",
        dir.join("a").to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        e.starts_with(&format!(
            "error: {}: [robot]: tick 0 ",
            unreachable.display()
        )),
        "{e}"
    );
    // a joint speed limit: the key and the joint's index in it
    let text = std::fs::read_to_string(root.join("examples/line-auto-slow/line-auto-slow.toml"))
        .unwrap()
        .replace("auto_slow = true", "auto_slow = false");
    let config = dir.join("fast.toml");
    std::fs::write(&config, text).unwrap();
    let o = lieplan(&[
        "plan",
        config.to_str().unwrap(),
        "--out",
        dir.join("b").to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        e.starts_with(&format!(
            "error: {}: robot.max_joint_velocity_deg_s[5]: joint 6 exceeds its velocity limit",
            config.display()
        )),
        "{e}"
    );
    // an --out that is a file: the argument and the path
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let o = lieplan(&[
        "plan",
        config.to_str().unwrap(),
        "--out",
        file.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        e.starts_with(&format!("error: --out {}: ", file.display())),
        "{e}"
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `demo --write-config` writes demo.toml as a person would: each matrix and each
/// list on one line, and it cites the repository's own errata.
#[test]
fn the_written_demo_config_reads_as_a_person_writes_it() {
    let dir = std::env::temp_dir().join(format!("lieplan-cli-wc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = lieplan(&["demo", "--write-config", dir.to_str().unwrap()]);
    assert!(o.status.success());
    let text = std::fs::read_to_string(dir.join("demo.toml")).unwrap();
    assert!(text.contains(
        "matrix = [[-0.9407, 0.2361, 0.2434], [0.2434, 0.9699, 0.0], [-0.2361, 0.0593, -0.9699]]\n"
    ));
    assert!(text.contains("initial_joints_deg = [29.0, 23.0, -8.0, -12.0, 82.0, 16.0]\n"));
    assert!(text.contains("docs/paper.md") && !text.contains("ERRATA.md"));
    // no line is a lone number: nothing is broken over lines
    assert!(
        text.lines().all(|l| l.trim().parse::<f64>().is_err()),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
