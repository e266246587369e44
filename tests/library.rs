//! The library as a value: `Plan::ticks` and `Plan::rival_ticks` equal the CSV files that
//! `Plan::write` writes, value for value (the CSV's floats are ryu's shortest round-trip text,
//! so they parse back to the same f64), on the demo and every plan example; `Scan::ticks`
//! equals scan.csv on every scan example; iterating twice yields the same ticks; plans and
//! scans are `Send + Sync`. The examples are listed from examples/, not named here.

use std::fs;
use std::path::{Path, PathBuf};

use lieplan::{
    testing::demo, FileNames, Method, Plan, PlanConfig, Scan, ScanConfig, ScanTick, Tick,
    WriteOptions,
};

mod common;
use common::{scratch, Scratch};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The rows of a CSV file as numbers (the header checked and dropped); a text column (the
/// scan's phase) is returned as NaN and compared separately.
fn rows(path: &Path) -> Vec<Vec<f64>> {
    let text = fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}

fn trajectory_row(t: &Tick) -> Vec<f64> {
    let mut v = vec![t.k as f64, t.t_s, t.s_mm, t.v_mm_s, t.l];
    v.extend(t.position_mm);
    v.extend(t.rotation.iter().flatten());
    v.extend(t.quaternion_wxyz);
    v.extend(t.rotation_vector_rad);
    v.extend(t.angular_velocity_rad_s);
    v
}

fn joints_row(t: &Tick) -> Vec<f64> {
    let mut v = vec![t.k as f64, t.t_s];
    v.extend(t.joints_rad.unwrap());
    v.extend(t.joint_velocities_rad_s.unwrap());
    v.extend(t.joint_accelerations_rad_s2.unwrap());
    v
}

/// Bitwise equality (so that -0.0 and 0.0 differ, as their texts do).
fn assert_rows_equal(what: &str, got: &[Vec<f64>], want: &[Vec<f64>]) {
    assert_eq!(got.len(), want.len(), "{what}: row count");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        let same = g.len() == w.len() && g.iter().zip(w).all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "{what}: row {k} differs:\n ticks {g:?}\n csv   {w:?}");
    }
}

fn check_plan(name: &str, config: &PlanConfig, file_names: FileNames) {
    let plan = Plan::new(config).unwrap();
    let dir = scratch(name, Scratch::Absent);
    let options = WriteOptions {
        report: false,
        file_names,
        ..WriteOptions::default()
    };
    plan.write(&dir, &options).unwrap();
    let methods: Vec<Method> = plan.methods().all().collect();
    for (i, m) in methods.iter().enumerate() {
        let ticks: Vec<Tick> = if i == 0 {
            plan.ticks().collect()
        } else {
            plan.rival_ticks(*m).unwrap().collect()
        };
        assert_eq!(ticks.len(), plan.len(), "{name}: len()");
        assert_eq!(ticks.len() as u64, plan.summary().n + 1);
        let got: Vec<Vec<f64>> = ticks.iter().map(trajectory_row).collect();
        let file = file_names.trajectory(*m, i == 0);
        assert_rows_equal(&format!("{name} {file}"), &got, &rows(&dir.join(&file)));
        if i > 0 {
            assert!(ticks.iter().all(|t| t.joints_rad.is_none()));
        }
    }
    let ticks: Vec<Tick> = plan.ticks().collect();
    if plan.setup().robot.is_some() {
        let got: Vec<Vec<f64>> = ticks.iter().map(joints_row).collect();
        assert_rows_equal(
            &format!("{name} joints.csv"),
            &got,
            &rows(&dir.join("joints.csv")),
        );
    } else {
        assert!(ticks.iter().all(|t| t.joints_rad.is_none()));
    }
    // a second iteration yields the same ticks
    assert!(
        plan.ticks().eq(ticks.iter().copied()),
        "{name}: ticks() twice"
    );
    // the summary serialises to exactly summary.json
    let json = serde_json::to_vec_pretty(plan.summary()).unwrap();
    assert_eq!(json, fs::read(dir.join("summary.json")).unwrap(), "{name}");
    // one pass (new_and_write, the CLI's route) writes the same bytes and the same summary
    let one = scratch(&format!("{name}-one-pass"), Scratch::Absent);
    let single = Plan::new_and_write(config, &one, &options).unwrap();
    assert_eq!(
        serde_json::to_vec_pretty(single.summary()).unwrap(),
        json,
        "{name}: one pass"
    );
    let mut names: Vec<_> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    for n in &names {
        assert_eq!(
            common::manifest::comparable(n, &fs::read(dir.join(n)).unwrap()),
            common::manifest::comparable(n, &fs::read(one.join(n)).unwrap()),
            "{name}: {n:?} differs between the two routes"
        );
    }
    fs::remove_dir_all(&one).unwrap();
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_demo_ticks_are_its_csv_files() {
    check_plan("demo", &demo::plan_config(), FileNames::EveryMethod);
}

/// What a config of examples/ configures: a plan has a `[path]`, a scan its `[sections]`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Plan,
    Scan,
}

/// Every `examples/*/*.toml`, sorted, with its kind, read from the folder (so an example added
/// later is checked without editing this file). A config that is neither a plan nor a scan
/// fails here rather than being passed over.
fn example_configs() -> Vec<(PathBuf, Kind)> {
    let mut configs: Vec<PathBuf> = fs::read_dir(root().join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .flat_map(|dir| fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    configs.sort();
    configs
        .into_iter()
        .map(|p| {
            let table: toml::Table = fs::read_to_string(&p).unwrap().parse().unwrap();
            let kind = match (table.contains_key("path"), table.contains_key("sections")) {
                (true, false) => Kind::Plan,
                (false, true) => Kind::Scan,
                _ => panic!(
                    "{}: neither a plan ([path]) nor a scan ([sections])",
                    p.display()
                ),
            };
            (p, kind)
        })
        .collect()
}

fn example_name(config: &Path) -> String {
    config.file_stem().unwrap().to_string_lossy().into_owned()
}

#[test]
fn every_example_plan_ticks_are_its_csv_files() {
    let plans: Vec<PathBuf> = example_configs()
        .into_iter()
        .filter(|(_, kind)| *kind == Kind::Plan)
        .map(|(p, _)| p)
        .collect();
    // the examples of today, at least: a listing that lost some would pass over them
    for name in [
        "blade-section",
        "blade-section-closed",
        "blade-section-spikes",
        "cubic-unordered",
        "leading-edge",
        "line-auto-slow",
    ] {
        assert!(
            plans.iter().any(|p| example_name(p) == name),
            "{name} not found among {plans:?}"
        );
    }
    for config in &plans {
        let name = example_name(config);
        check_plan(&name, &PlanConfig::read(config).unwrap(), FileNames::Plan);
    }
}

#[test]
fn a_method_not_compared_is_refused_by_name() {
    let config = root().join("examples/line-auto-slow/line-auto-slow.toml");
    let plan = Plan::new(&PlanConfig::read(config).unwrap()).unwrap();
    assert!(plan.methods().rivals.is_empty());
    let e = plan.rival_ticks(Method::EulerXyz).err().unwrap();
    assert_eq!(
        e.to_string(),
        "euler-xyz is not compared in this plan (add it to orientation.compare)"
    );
    // the plan's own method through rival_ticks: its poses, without joints
    let own: Vec<Tick> = plan.rival_ticks(plan.methods().primary).unwrap().collect();
    let with_joints: Vec<Tick> = plan.ticks().collect();
    assert_eq!(own.len(), with_joints.len());
    for (a, b) in own.iter().zip(&with_joints) {
        assert_eq!(a.rotation, b.rotation);
        assert!(a.joints_rad.is_none() && b.joints_rad.is_some());
    }
}

fn scan_row(t: &ScanTick) -> Vec<f64> {
    let mut v = vec![t.k as f64, t.t_s, t.section as f64, f64::NAN];
    v.extend(t.position_mm);
    v.extend(t.rotation.iter().flatten());
    v.extend(t.quaternion_wxyz);
    v.extend([t.track_mm, t.track_mm_s, t.rotary_deg, t.rotary_deg_s]);
    if let Some(q) = t.joints_rad {
        v.extend(q);
    }
    v
}

fn check_scan(name: &str, config: &ScanConfig) {
    let scan = Scan::new(config).unwrap();
    let dir = scratch(name, Scratch::Absent);
    scan.write(&dir, &WriteOptions::default()).unwrap();
    let ticks: Vec<ScanTick> = scan.ticks().collect();
    assert_eq!(ticks.len(), scan.len(), "{name}");
    assert_eq!(ticks.len() as u64, scan.summary().ticks, "{name}");
    let got: Vec<Vec<f64>> = ticks.iter().map(scan_row).collect();
    // the phase column is text: NaN on both sides, compared here by name
    assert_rows_equal(
        &format!("{name} scan.csv"),
        &got,
        &rows(&dir.join("scan.csv")),
    );
    let text = fs::read_to_string(dir.join("scan.csv")).unwrap();
    for (t, line) in ticks.iter().zip(text.lines().skip(1)) {
        assert_eq!(
            line.split(',').nth(3),
            Some(t.phase.name()),
            "{name}: tick {}",
            t.k
        );
    }
    assert!(
        scan.ticks().eq(ticks.iter().copied()),
        "{name}: ticks() twice"
    );
    let json = serde_json::to_vec_pretty(scan.summary()).unwrap();
    assert_eq!(json, fs::read(dir.join("summary.json")).unwrap(), "{name}");
    fs::remove_dir_all(&dir).unwrap();
}

/// Every scan config of examples/ (a folder may hold several, as blade-scan does, or none).
#[test]
fn every_example_scan_ticks_are_its_csv() {
    let scans: Vec<PathBuf> = example_configs()
        .into_iter()
        .filter(|(_, kind)| *kind == Kind::Scan)
        .map(|(p, _)| p)
        .collect();
    for name in ["blade-scan", "blade-scan-smoothing"] {
        assert!(
            scans.iter().any(|p| example_name(p) == name),
            "{name} not found among {scans:?}"
        );
    }
    for config in &scans {
        check_scan(&example_name(config), &ScanConfig::read(config).unwrap());
    }
}

#[test]
fn plans_and_scans_cross_threads() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Plan>();
    send_sync::<Scan>();
    send_sync::<Tick>();
    send_sync::<ScanTick>();
}

#[test]
fn a_plan_from_text_resolves_points_against_its_folder() {
    let dir = root().join("examples/blade-section");
    let text = fs::read_to_string(dir.join("blade-section.toml")).unwrap();
    let from_text = Plan::new(&PlanConfig::from_toml_str(&text, &dir).unwrap()).unwrap();
    let from_file = Plan::new(&PlanConfig::read(dir.join("blade-section.toml")).unwrap()).unwrap();
    assert!(from_text.ticks().eq(from_file.ticks()));
    // and a bad key in text is named with the text's line
    let e = PlanConfig::from_toml_str(&text.replace("[motion]", "[motion]\nspeed = 1"), &dir)
        .err()
        .unwrap();
    assert!(e.to_string().contains("unknown field `speed`"), "{e}");
}

/// The warning about the principal log near π concerns Algorithm 1 only: a plan
/// that does not plan it is not warned.
#[test]
fn the_near_pi_warning_is_given_only_when_algorithm_1_is_planned() {
    let text = |method: &str, compare: &str| {
        format!(
            "[motion]\nperiod_s = 0.001\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 100.0\n\
             [path]\nline = {{ from_mm = [0.0, 0.0, 0.0], to_mm = [20.0, 0.0, 0.0] }}\n\
             [orientation]\nmethod = \"{method}\"\ncompare = {compare}\n\
             start = {{ euler_xyz_deg = [180.0, 0.0, 0.0] }}\nend = {{ euler_xyz_deg = [170.0, 10.0, 0.0] }}\n"
        )
    };
    let warned = |method: &str, compare: &str| {
        let plan =
            Plan::new(&PlanConfig::from_toml_str(&text(method, compare), ".").unwrap()).unwrap();
        plan.summary()
            .warnings
            .iter()
            .any(|w| w.contains("from a rotation by pi"))
    };
    assert!(!warned("euler-xyz", "[]"));
    assert!(!warned("geodesic", "[\"euler-xyz\"]"));
    assert!(warned("lie-algebra", "[]"));
    assert!(warned("euler-xyz", "[\"lie-algebra\"]"));
}
