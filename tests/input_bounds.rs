//! Bad input files: what is not a regular file (a FIFO, `/dev/zero`) and files over the size
//! cap are refused in one line with exit 1, quickly (a FIFO with no writer must not block);
//! `LIEPLAN_MAX_INPUT_MIB` raises the cap; a URDF whose `<origin>` overflows the OPW model is
//! refused naming the file and the joint instead of panicking inside rs-opw-kinematics.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{scratch, Scratch};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Runs lieplan with `args` (and `env`), killed and failed after 10 s; (exit code, stderr).
fn run(args: &[&str], env: &[(&str, &str)]) -> (Option<i32>, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_lieplan"));
    cmd.args(args)
        .env_remove("LIEPLAN_MAX_INPUT_MIB")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    for (k, v) in env {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().expect("the lieplan binary runs");
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            use std::io::Read;
            child
                .stderr
                .take()
                .unwrap()
                .read_to_string(&mut err)
                .unwrap();
            return (status.code(), err);
        }
        if t0.elapsed() > Duration::from_secs(10) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("lieplan {args:?} still running after 10 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn refused(args: &[&str], env: &[(&str, &str)], wants: &[&str]) -> String {
    let (code, err) = run(args, env);
    assert_eq!(code, Some(1), "lieplan {args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    for w in wants {
        assert!(err.contains(w), "{w:?} not in {err}");
    }
    err
}

fn mkfifo(path: &Path) {
    let ok = Command::new("mkfifo").arg(path).status().unwrap().success();
    assert!(ok, "mkfifo {}", path.display());
}

/// The blade-section example in `dir`, its points file left for the test to make.
fn blade_section(dir: &Path) -> PathBuf {
    let config = dir.join("blade-section.toml");
    std::fs::copy(repo("examples/blade-section/blade-section.toml"), &config).unwrap();
    config
}

#[test]
fn a_fifo_as_points_file_or_config_is_refused_without_blocking() {
    let dir = scratch("fifo", Scratch::Empty);
    let config = blade_section(&dir);
    mkfifo(&dir.join("section.csv"));
    let out = dir.join("out");
    refused(
        &[
            "plan",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
        &["section.csv", "not a regular file (a FIFO)"],
    );
    let fifo_config = dir.join("fifo.toml");
    mkfifo(&fifo_config);
    for command in ["plan", "scan"] {
        refused(
            &[
                command,
                fifo_config.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            &[],
            &["fifo.toml", "not a regular file (a FIFO)"],
        );
    }
    assert!(!out.exists(), "nothing is written");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dev_zero_is_refused_as_config_and_points() {
    let dir = scratch("zero", Scratch::Empty);
    let out = dir.join("out");
    refused(
        &["plan", "/dev/zero", "--out", out.to_str().unwrap()],
        &[],
        &["/dev/zero", "not a regular file (a character device)"],
    );
    let config = dir.join("zero.toml");
    let text = std::fs::read_to_string(repo("examples/blade-section/blade-section.toml"))
        .unwrap()
        .replace("points = \"section.csv\"", "points = \"/dev/zero\"");
    std::fs::write(&config, text).unwrap();
    refused(
        &[
            "plan",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
        &["/dev/zero", "not a regular file (a character device)"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_refuses_a_scan_config_that_is_not_a_regular_file() {
    refused(
        &[
            "bench",
            "--ticks",
            "1000",
            "--repetitions",
            "1",
            "--scan",
            "/dev/zero",
        ],
        &[],
        &["/dev/zero", "not a regular file (a character device)"],
    );
}

/// A sparse config of 17 MiB is refused naming its size and the 16 MiB cap; with the cap
/// raised to 32 MiB it is read (and then refused as TOML, not for its size).
#[test]
fn a_sparse_file_over_the_cap_is_refused_and_the_env_var_raises_the_cap() {
    let dir = scratch("sparse", Scratch::Empty);
    let out = dir.join("out");
    let config = dir.join("big.toml");
    let f = std::fs::File::create(&config).unwrap();
    f.set_len(17 << 20).unwrap();
    drop(f);
    let args = [
        "plan",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    refused(
        &args,
        &[],
        &[
            "big.toml",
            "17825792 bytes (17 MiB)",
            "over the 16 MiB cap for config files",
            "LIEPLAN_MAX_INPUT_MIB",
        ],
    );
    let err = refused(&args, &[("LIEPLAN_MAX_INPUT_MIB", "32")], &["big.toml"]);
    assert!(!err.contains("cap"), "{err}");
    refused(
        &args,
        &[("LIEPLAN_MAX_INPUT_MIB", "lots")],
        &["LIEPLAN_MAX_INPUT_MIB = \"lots\" is not a whole number of MiB > 0"],
    );
    // a points file over the (lowered) cap
    let section = blade_section(&dir);
    let points = dir.join("section.csv");
    let f = std::fs::File::create(&points).unwrap();
    f.set_len(3 << 20).unwrap();
    drop(f);
    refused(
        &[
            "plan",
            section.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[("LIEPLAN_MAX_INPUT_MIB", "2")],
        &["section.csv", "over the 2 MiB cap for point files"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `xyz="0 0 1e308"` on a joint's origin made rs-opw-kinematics' assert on the offsets (finite,
/// within ±2π) panic with exit 101; it is refused naming the URDF file and the joint.
#[test]
fn a_urdf_origin_that_overflows_is_refused_naming_file_and_joint() {
    let dir = scratch("urdf-1e308", Scratch::Empty);
    let text = std::fs::read_to_string(repo("tests/data/urdf/irb2400_10.urdf")).unwrap();
    let from = "<origin xyz=\"0 0 0.705\" rpy=\"0 0 0\"/>";
    assert_eq!(text.matches(from).count(), 1);
    std::fs::write(
        dir.join("huge.urdf"),
        text.replace(from, "<origin xyz=\"0 0 1e308\" rpy=\"0 0 0\"/>"),
    )
    .unwrap();
    let config = dir.join("huge.toml");
    let toml = std::fs::read_to_string(repo("examples/blade-section/blade-section.toml"))
        .unwrap()
        .replace("model = \"irb2400_10\"", "urdf = \"huge.urdf\"");
    std::fs::write(&config, toml).unwrap();
    std::fs::copy(
        repo("examples/blade-section/section.csv"),
        dir.join("section.csv"),
    )
    .unwrap();
    let out = dir.join("out");
    refused(
        &[
            "plan",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
        &["huge.urdf", "joint \"joint_3\" (J3)"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A points file under the size cap whose one data line is 300 kB (or a file of NUL bytes,
/// one endless "line") is refused at that line with exit 1, not read whole into memory (the
/// hostile pass: a 300 MB line took 2.1 GB and aborted). Lines of a real file are far below
/// the 64 KiB cap.
#[test]
fn a_points_line_longer_than_the_cap_is_refused_at_its_line() {
    let dir = common::scratch("long-line", common::Scratch::Empty);
    let mut text = String::from("x,y,z\n0,0,0\n");
    text.push_str(&"1.0,".repeat(75_000));
    text.push_str("1.0\n");
    std::fs::write(dir.join("points.csv"), &text).unwrap();
    let e = lieplan::testing::points::read_points(&dir.join("points.csv")).unwrap_err();
    assert!(
        e.to_string().ends_with(
            "points.csv:3: the line is longer than 65536 bytes: a point's line holds a few numbers"
        ),
        "{e}"
    );
    std::fs::write(dir.join("zeros.csv"), vec![0u8; 200_000]).unwrap();
    let e = lieplan::testing::points::read_points(&dir.join("zeros.csv")).unwrap_err();
    assert!(
        e.to_string()
            .contains("zeros.csv:1: the line is longer than"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
