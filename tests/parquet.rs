//! `--format parquet`: the demo, every example plan and the blade scan written as
//! CSV and as Parquet, then read back by pyarrow (tests/oracle/parquet_oracle.py), an
//! independent reader: the same tables, columns and rows, int64 `k` and `section`, a
//! dictionary-encoded string `phase`, every float bit for bit the CSV's, the summary in the
//! file's metadata. The interpreter is `$LIEPLAN_PYTHON` or scripts/test.sh's venv
//! (tests/common, `python`); LIEPLAN_SKIP_PYARROW=1 skips that test visibly. Also: an unknown
//! `--format` is a usage error, and a run that fails while writing Parquet leaves no file.

use std::fs;
use std::path::Path;
use std::process::Command;

use lieplan::testing::output::OutputDir;
use lieplan::{testing::demo, FileNames, OutputFormat, Plan, WriteError, WriteOptions};

mod common;
use common::{scratch, tmpfs_or_skip, Scratch};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the binary with `args` plus `--out out` from the crate's root.
fn run(args: &[&str], out: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .current_dir(root())
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("the lieplan binary runs");
    assert!(
        o.status.success(),
        "lieplan {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every case of tests/golden.rs: the demo, each example folder's config (a scan when it has
/// `[sections]`), as the binary's arguments without `--format` and `--out`.
fn cases() -> Vec<(String, Vec<String>)> {
    let mut cases = vec![(
        "demo".to_string(),
        vec!["demo".to_string(), "--no-report".to_string()],
    )];
    // every config of examples/ (a folder may hold more than one: blade-scan-smoothing)
    let mut configs: Vec<(String, String)> = fs::read_dir(root().join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .flat_map(|dir| fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let folder = p.parent().unwrap().file_name().unwrap().to_string_lossy();
            let stem = p.file_stem().unwrap().to_string_lossy();
            (stem.to_string(), format!("examples/{folder}/{stem}.toml"))
        })
        .collect();
    configs.sort();
    for (name, config) in configs {
        let text = fs::read_to_string(root().join(&config)).unwrap();
        let args = if text
            .lines()
            .any(|l| l.trim_start().starts_with("[sections]"))
        {
            vec!["scan".to_string(), config]
        } else {
            vec!["plan".to_string(), config, "--no-report".to_string()]
        };
        cases.push((name, args));
    }
    cases
}

#[test]
fn pyarrow_reads_every_parquet_file_equal_to_the_csv() {
    let python = match common::python() {
        Ok(p) => p,
        Err(why) => {
            common::skip(
                "pyarrow_reads_every_parquet_file_equal_to_the_csv",
                "LIEPLAN_SKIP_PYARROW",
                &why,
            );
            return;
        }
    };
    let base = scratch("oracle", Scratch::Absent);
    let mut request = Vec::new();
    let cases = cases();
    assert!(cases.len() >= 6, "the demo and every example: {cases:?}");
    assert!(cases.iter().any(|(_, a)| a[0] == "scan"), "the blade scan");
    for (name, args) in &cases {
        let csv_dir = base.join(format!("{name}-csv"));
        let parquet_dir = base.join(format!("{name}-parquet"));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        run(&[&args[..], &["--format", "csv"]].concat(), &csv_dir);
        run(
            &[&args[..], &["--format", "parquet"]].concat(),
            &parquet_dir,
        );
        // the manifest lists the Parquet files, and no CSV
        let manifest = fs::read_to_string(parquet_dir.join(".lieplan-files")).unwrap();
        assert!(
            manifest.lines().any(|l| l.ends_with(".parquet")),
            "{name}: {manifest}"
        );
        assert!(!manifest.contains(".csv"), "{name}: {manifest}");
        request.push(serde_json::json!({
            "name": name,
            "csv_dir": csv_dir,
            "parquet_dir": parquet_dir,
        }));
    }
    let answer = common::run_oracle(
        &python,
        "tests/oracle/parquet_oracle.py",
        &serde_json::json!({ "cases": request }),
    );
    // demo 4 tables, blade-section 2, cubic-unordered 1, leading-edge 1, line-auto-slow 2, scan 1
    // (and the blade scan's C-scan triggers, docs/cscan.md)
    let files = answer["files"].as_u64().unwrap();
    assert!(files >= 11, "{answer}");
    assert!(answer["values"].as_u64().unwrap() > 1_000_000, "{answer}");
    fs::remove_dir_all(&base).unwrap();
}

#[test]
fn an_unknown_format_is_a_usage_error() {
    for args in [
        &["demo", "--format", "bogus"][..],
        &[
            "plan",
            "examples/leading-edge/leading-edge.toml",
            "--out",
            "x",
            "--format",
            "CSV2",
        ],
        &[
            "scan",
            "examples/blade-scan/blade-scan.toml",
            "--out",
            "x",
            "--format",
            "json",
        ],
        &["bench", "--lines", "1", "--format", "arrow"],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
            .current_dir(root())
            .args(args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("invalid value") && err.contains("--format"),
            "{args:?}: {err}"
        );
    }
    assert!(!root().join("x").exists());
}

/// The Parquet bytes do not depend on where the rows were encoded: on writer threads or on the
/// planning thread.
#[test]
fn inline_and_threaded_parquet_are_the_same_bytes() {
    let plan = Plan::new(&demo::plan_config()).unwrap();
    let dir = scratch("threads", Scratch::Absent);
    let mut outputs = Vec::new();
    for threads in [true, false] {
        let folder = dir.join(threads.to_string());
        let options = WriteOptions {
            report: false,
            file_names: FileNames::EveryMethod,
            writer_threads: threads,
            format: OutputFormat::Parquet,
            ..WriteOptions::default()
        };
        let written = plan.write(&folder, &options).unwrap();
        let mut files: Vec<(String, Vec<u8>)> = written
            .iter()
            .map(|p| {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                (name, fs::read(p).unwrap())
            })
            .collect();
        files.sort();
        outputs.push(files);
    }
    let names: Vec<&str> = outputs[0].iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "joints.parquet",
            "summary.json",
            "trajectory-euler-xyz.parquet",
            "trajectory-geodesic.parquet",
            "trajectory-lie-algebra.parquet"
        ]
    );
    assert!(outputs[0] == outputs[1], "the two ways differ");
    fs::remove_dir_all(&dir).unwrap();
}

/// A full disk while writing Parquet, on writer threads and inline: the error names the
/// temporary file and the cause, and the folder is left as it was (here: not even made), so no
/// partial `.parquet` exists. Needs `mount -t tmpfs` (root); fails otherwise unless
/// LIEPLAN_SKIP_TMPFS=1.
#[test]
fn a_failed_parquet_write_leaves_no_file() {
    let dir = scratch("full", Scratch::Absent);
    let Some(tmpfs) = tmpfs_or_skip(
        "a_failed_parquet_write_leaves_no_file",
        &dir.join("disk"),
        1,
    ) else {
        return;
    };
    let disk = tmpfs.path().to_path_buf();
    let plan = Plan::new(&demo::plan_config()).unwrap();
    let mut errors = Vec::new();
    for threads in [true, false] {
        let options = WriteOptions {
            report: false,
            file_names: FileNames::EveryMethod,
            writer_threads: threads,
            format: OutputFormat::Parquet,
            ..WriteOptions::default()
        };
        // the demo's 9 MB of Parquet cannot fit in 1 MiB
        let result: Result<_, WriteError> = plan.write(disk.join("out"), &options);
        errors.push(match result {
            Ok(_) => Err("9 MB fitted in 1 MiB".to_string()),
            Err(e) => Ok(e.to_string()),
        });
        let left: Vec<_> = fs::read_dir(&disk)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        errors.push(if left.is_empty() {
            Ok(String::new())
        } else {
            Err(format!("left behind: {left:?}"))
        });
    }
    // a Parquet table finished into an OutputDir that is then dropped: nothing stays either
    let mut out = OutputDir::new(&disk.join("dropped")).unwrap();
    let options = WriteOptions {
        report: false,
        format: OutputFormat::Parquet,
        ..WriteOptions::default()
    };
    let small = Plan::new(
        &lieplan::PlanConfig::read(root().join("examples/leading-edge/leading-edge.toml")).unwrap(),
    )
    .unwrap();
    let names = small.write_into(&mut out, &options).unwrap();
    drop(out);
    let left_after_drop = disk.join("dropped").exists();
    drop(tmpfs);
    for e in &errors {
        match e {
            Ok(text) if text.is_empty() => {}
            Ok(text) => assert!(
                text.contains("No space left on device") && text.contains(".lieplan-"),
                "{text}"
            ),
            Err(why) => panic!("{why}"),
        }
    }
    assert!(
        names[0] == "trajectory.parquet"
            && names.contains(&"summary.json".to_string())
            && names
                .iter()
                .all(|n| n.ends_with(".parquet") || n == "summary.json" || n == "config.toml"),
        "{names:?}"
    );
    assert!(!left_after_drop, "an uncommitted folder stayed");
    fs::remove_dir_all(&dir).unwrap();
}

/// A plan longer than one row group (about 150,000 ticks, three row groups of at most 65,536
/// rows) read back with the parquet crate's own reader: every value of every row equals
/// `plan.ticks()`, across the row groups' seams, and the summary is in the footer.
#[test]
fn a_long_plan_spans_row_groups_and_reads_back_equal_to_its_ticks() {
    use lieplan::testing::parquet::{ROW_GROUP_ROWS, SUMMARY_KEY};
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;

    let mut setup = lieplan::testing::planner::PlanSetup::new(&demo::plan_config()).unwrap();
    setup.methods.rivals.clear();
    // the demo's 1004.9 mm at 6.7 m/s: about 150,000 ticks of 1 ms
    setup.limits.max_velocity_mm_s = 6.7;
    setup.limits.max_acceleration_mm_s2 = 100.0;
    let plan = Plan::from_setup(setup, "<long>".into()).unwrap();
    assert!(plan.len() > 2 * ROW_GROUP_ROWS, "{} ticks", plan.len());
    let dir = scratch("long", Scratch::Absent);
    let options = WriteOptions {
        report: false,
        writer_threads: false,
        format: OutputFormat::Parquet,
        ..WriteOptions::default()
    };
    plan.write(&dir, &options).unwrap();
    let summary = fs::read_to_string(dir.join("summary.json")).unwrap();
    for (name, columns) in [("trajectory.parquet", 27), ("joints.parquet", 20)] {
        let reader =
            SerializedFileReader::try_from(fs::File::open(dir.join(name)).unwrap()).unwrap();
        let meta = reader.metadata();
        assert_eq!(
            meta.file_metadata().num_rows() as usize,
            plan.len(),
            "{name}"
        );
        assert_eq!(
            meta.num_row_groups(),
            plan.len().div_ceil(ROW_GROUP_ROWS),
            "{name}"
        );
        let kv = meta.file_metadata().key_value_metadata().unwrap();
        let stored = kv.iter().find(|kv| kv.key == SUMMARY_KEY).unwrap();
        assert_eq!(stored.value.as_deref(), Some(summary.as_str()), "{name}");
        let rows = reader.get_row_iter(None).unwrap();
        let mut n = 0;
        for (row, tick) in rows.zip(plan.ticks()) {
            let row = row.unwrap();
            assert_eq!(row.len(), columns);
            assert_eq!(row.get_long(0).unwrap(), tick.k as i64);
            let want: Vec<f64> = if columns == 27 {
                let mut v = vec![tick.t_s, tick.s_mm, tick.v_mm_s, tick.l];
                v.extend(tick.position_mm);
                v.extend(tick.rotation.iter().flatten());
                v.extend(tick.quaternion_wxyz);
                v.extend(tick.rotation_vector_rad);
                v.extend(tick.angular_velocity_rad_s);
                v
            } else {
                let mut v = vec![tick.t_s];
                v.extend(tick.joints_rad.unwrap());
                v.extend(tick.joint_velocities_rad_s.unwrap());
                v.extend(tick.joint_accelerations_rad_s2.unwrap());
                v
            };
            for (i, w) in want.iter().enumerate() {
                let got = row.get_double(i + 1).unwrap();
                assert_eq!(
                    got.to_bits(),
                    w.to_bits(),
                    "{name} k = {} column {}",
                    tick.k,
                    i + 1
                );
            }
            n += 1;
        }
        assert_eq!(n, plan.len(), "{name}");
    }
    fs::remove_dir_all(&dir).unwrap();
}
