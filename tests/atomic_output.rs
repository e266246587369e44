//! Nothing lost: a run that fails for any reason — an unreachable pose, a joint limit, a full
//! disk, a killed process — leaves the output folder as it was: earlier results stay whole,
//! files lieplan did not write are never touched, and new files appear only complete.
//! (`tests/cli.rs` covers bad input over earlier results and an output path that is a file.)
//!
//! Each test first plans a good run into the folder (with the report, so that `figures/` is
//! there too), snapshots every entry with its bytes, runs the failing plan, and compares.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

mod common;
use common::{lieplan, scratch, tmpfs_or_skip, Scratch};
use lieplan::testing::output::OutputDir;
use std::time::{Duration, Instant};

/// Every entry under `dir` (relative path → bytes; folders as `None`).
fn snapshot(dir: &Path) -> BTreeMap<String, Option<Vec<u8>>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).expect("read the folder") {
            let p = e.expect("an entry").path();
            let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                out.insert(rel, None);
                stack.push(p);
            } else {
                out.insert(rel, Some(fs::read(&p).expect("read a file")));
            }
        }
    }
    out
}

fn names(s: &BTreeMap<String, Option<Vec<u8>>>) -> Vec<&str> {
    s.keys().map(String::as_str).collect()
}

const MOTION: &str =
    "[motion]\nperiod_s = 0.001\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 1000.0\n";

const POSES: &str = "[orientation]\nmethod = \"lie-algebra\"\ncompare = [\"geodesic\"]\n\
    start = { matrix = [[-0.9407, 0.2361, 0.2434], [0.2434, 0.9699, 0.0], [-0.2361, 0.0593, -0.9699]] }\n\
    end = { matrix = [[-0.7822, 0.4127, 0.4667], [0.4667, 0.8844, 0.0], [-0.4127, 0.2178, -0.8844]] }\n";

/// The demo robot (`robot::demo_robot_config`) as TOML.
const ROBOT: &str =
    "[robot]\nmodel = \"irb2400_10\"\ninitial_joints_deg = [29.0, 23.0, -8.0, -12.0, 82.0, 16.0]\n\
    base = { position_mm = [0.0, -1000.0, -800.0], euler_xyz_deg = [0.0, 0.0, 90.0] }\n\
    tool = { position_mm = [0.0, 0.0, 200.0], euler_xyz_deg = [0.0, 0.0, 120.0] }\n";

/// A config along the demo's first few millimetres (x from −484 mm on z = 5e-4 x²), as a
/// line from `from` to `to` (mm), with or without the robot.
fn config(dir: &Path, name: &str, from: [f64; 3], to: [f64; 3], robot: bool) -> PathBuf {
    let path = dir.join(name);
    let line = format!(
        "[path]\nline = {{ from_mm = [{}, {}, {}], to_mm = [{}, {}, {}] }}\n",
        from[0], from[1], from[2], to[0], to[1], to[2]
    );
    let text = format!("{MOTION}{line}{POSES}{}", if robot { ROBOT } else { "" });
    fs::write(&path, text).expect("write the config");
    path
}

const X0: [f64; 3] = [-484.15, 0.0, 117.2006];

/// A good run into `out` (with the report) and a file of the user's beside it.
fn good_run(dir: &Path, out: &Path) -> BTreeMap<String, Option<Vec<u8>>> {
    let good = config(dir, "good.toml", X0, [-464.15, 0.0, 107.7], true);
    let o = lieplan(&[
        "plan",
        good.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    fs::write(out.join("notes.txt"), "the user's own file").expect("write");
    let before = snapshot(out);
    for f in [
        "trajectory.csv",
        "trajectory-geodesic.csv",
        "joints.csv",
        "summary.json",
        "report.html",
        "figures",
    ] {
        assert!(before.contains_key(f), "{f} in {:?}", names(&before));
    }
    before
}

#[test]
fn an_unreachable_pose_leaves_earlier_results_whole() {
    let dir = scratch("unreachable", Scratch::Empty);
    let out = dir.join("out");
    let before = good_run(&dir, &out);
    // from the demo's start 3 m along x: the arm (reach 1.55 m) loses the tool part-way
    let far = config(&dir, "far.toml", X0, [2515.85, 0.0, 117.2], true);
    let o = lieplan(&[
        "plan",
        far.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("out of reach") && stderr.contains("tick "),
        "{stderr}"
    );
    assert!(
        !stderr.contains("tick 0 "),
        "reachable at first, lost later: {stderr}"
    );
    println!("{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(snapshot(&out) == before, "the folder is exactly as it was");
    fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn a_joint_limit_leaves_earlier_results_whole() {
    let dir = scratch("limit", Scratch::Empty);
    let out = dir.join("out");
    let before = good_run(&dir, &out);
    // the same start, 20 m/s: every joint speed limit is far exceeded, auto_slow is off
    let fast = config(&dir, "fast.toml", X0, [-464.15, 0.0, 107.7], true);
    let text = fs::read_to_string(&fast)
        .unwrap()
        .replace("max_velocity_mm_s = 100.0", "max_velocity_mm_s = 20000.0")
        .replace(
            "max_acceleration_mm_s2 = 1000.0",
            "max_acceleration_mm_s2 = 1000000.0",
        );
    fs::write(&fast, text).unwrap();
    let o = lieplan(&[
        "plan",
        fast.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("exceeds its") && stderr.contains("limit first at tick"),
        "{stderr}"
    );
    println!("{stderr}");
    assert!(snapshot(&out) == before, "the folder is exactly as it was");
    fs::remove_dir_all(&dir).expect("clean up");
}

/// kill -9 in the middle of a long plan: the earlier results stay whole, the only new
/// entries are hidden `.lieplan-*.tmp` files, which the manifest records, and the next run
/// removes them.
#[test]
fn a_killed_run_leaves_earlier_results_whole() {
    let dir = scratch("killed", Scratch::Empty);
    let out = dir.join("out");
    let before = good_run(&dir, &out);
    // 10 km at 100 mm/s: 10⁶ ticks, seconds of work, killed as soon as its first file grows
    let long = config(&dir, "long.toml", [0.0; 3], [100_000.0, 0.0, 0.0], false);
    let mut child = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args([
            "plan",
            long.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary starts");
    let started = Instant::now();
    let mut seen_temp = false;
    while started.elapsed() < Duration::from_secs(30) {
        let temp = fs::read_dir(&out).unwrap().filter_map(|e| e.ok()).any(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with(".lieplan-")
                && e.metadata().map(|m| m.len() > 1 << 20).unwrap_or(false)
        });
        if temp {
            seen_temp = true;
            break;
        }
        if child.try_wait().expect("poll").is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().expect("SIGKILL");
    let status = child.wait().expect("reap");
    assert!(
        seen_temp,
        "the run was killed while writing (status {status:?})"
    );
    let after = snapshot(&out);
    // the manifest records the temporary files before they are made: its other lines stay
    let lines = |s: &BTreeMap<String, Option<Vec<u8>>>, temps: bool| -> Vec<String> {
        let text = String::from_utf8(s[".lieplan-files"].clone().unwrap()).unwrap();
        text.lines()
            .filter(|l| l.starts_with("temp\t") == temps)
            .map(str::to_string)
            .collect()
    };
    assert_eq!(lines(&after, false), lines(&before, false));
    let recorded: Vec<String> = lines(&after, true)
        .iter()
        .map(|l| l.rsplit('\t').next().unwrap().to_string())
        .collect();
    for (name, bytes) in &after {
        if name == ".lieplan-files" {
            continue;
        }
        if before.contains_key(name) {
            assert!(before[name] == *bytes, "{name} changed");
        } else {
            let file = Path::new(name)
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned();
            assert!(
                file.starts_with(".lieplan-") && file.ends_with(".tmp"),
                "new entry {name}"
            );
            assert!(recorded.contains(name), "{name} recorded in {recorded:?}");
        }
    }
    assert!(
        before.keys().all(|k| after.contains_key(k)),
        "nothing removed"
    );
    // the next run into the folder removes them: the folder is then exactly as it was
    drop(OutputDir::new(&out).expect("the folder opens"));
    assert!(snapshot(&out) == before, "the killed run's files are gone");
    fs::remove_dir_all(&dir).expect("clean up");
}

/// A full disk at every stage (a trajectory, a figure, the summary): exit 1, the file named,
/// and the folder exactly as it was. Needs `mount -t tmpfs` (root); fails otherwise unless LIEPLAN_SKIP_TMPFS=1.
#[test]
fn a_full_disk_leaves_earlier_results_whole() {
    let dir = scratch("full", Scratch::Empty);
    // 4 MiB: a report with its 3D view is about 1.4 MB, and a run writes its files beside
    // the earlier ones before it replaces them
    let Some(disk) = tmpfs_or_skip(
        "a_full_disk_leaves_earlier_results_whole",
        &dir.join("disk"),
        4,
    ) else {
        return;
    };
    let out = disk.path().join("out");
    // 20 mm without the robot fits in 4 MiB with its report (~1.4 MB with the 3D view)
    let good = config(&dir, "good.toml", [0.0; 3], [20.0, 0.0, 0.0], false);
    let o = lieplan(&[
        "plan",
        good.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut failures = 0;
    // longer lines fill the disk later or earlier: in the figures, or in a trajectory
    for length in [30.0, 40.0, 60.0, 80.0, 120.0, 300.0] {
        let before = snapshot(&out);
        let c = config(&dir, "longer.toml", [0.0; 3], [length, 0.0, 0.0], false);
        let o = lieplan(&["plan", c.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        if o.status.success() {
            continue; // it fitted: the new results are the next baseline
        }
        failures += 1;
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains("No space left on device") && stderr.contains(".lieplan-"),
            "{stderr}"
        );
        assert!(
            snapshot(&out) == before,
            "{length} mm: the folder is exactly as it was"
        );
    }
    assert!(failures >= 2, "the disk filled up only {failures} times");
    drop(disk);
    fs::remove_dir_all(&dir).expect("clean up");
}
