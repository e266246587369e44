//! The `lieplan` binary as a user runs it: the demo, the demo's config through `plan`, every
//! invalid input in tests/data, and what a failed run leaves behind.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lieplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(args)
        .output()
        .expect("the lieplan binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lieplan-cli-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    dir
}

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
    let out = scratch("demo");
    let o = lieplan(&["demo", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        !stdout.contains(" NO\n"),
        "every row of the paper table agrees:\n{stdout}"
    );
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
    // no temporary file left behind
    for e in fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.ends_with(".tmp"), "{name}");
    }
    fs::remove_dir_all(&out).unwrap();
}

#[test]
fn the_written_demo_config_plans_the_same_as_the_demo() {
    let cfg = scratch("democfg");
    let o = lieplan(&["demo", "--write-config", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan_out = scratch("democfg-plan");
    let o = lieplan(&[
        "plan",
        cfg.join("demo.toml").to_str().unwrap(),
        "--out",
        plan_out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let demo_out = scratch("democfg-demo");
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
        let out = scratch(&name);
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
    let out = scratch("keep");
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
    let file = scratch("a-file");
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
    let out = scratch("not-ours");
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
    let ours = scratch("ours");
    assert!(lieplan(&["demo", "--out", ours.to_str().unwrap()])
        .status
        .success());
    assert!(lieplan(&["demo", "--out", ours.to_str().unwrap()])
        .status
        .success());
    for d in [out, ours] {
        fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn temporaries_of_a_killed_run_are_removed_by_the_next() {
    let out = scratch("stale");
    fs::create_dir_all(&out).unwrap();
    // PID 4194304 is above Linux's pid_max: no such process can be alive
    let stale = out.join(".lieplan-4194304-trajectory.csv.tmp");
    fs::write(&stale, "half a row").unwrap();
    let mine = out.join("notes.txt");
    fs::write(&mine, "kept").unwrap();
    assert!(
        lieplan(&["demo", "--no-report", "--out", out.to_str().unwrap()])
            .status
            .success()
    );
    assert!(!stale.exists(), "a dead run's temporary is removed");
    assert_eq!(fs::read_to_string(&mine).unwrap(), "kept");
    fs::remove_dir_all(&out).unwrap();
}
