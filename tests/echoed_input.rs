//! Text from an input file, quoted in a message: control characters are escaped and the
//! quoted text is cut to 200 characters, so a hostile points file, config or URDF can neither
//! drive the terminal (ESC, BEL) nor make a message megabytes long (docs/hardening.md,
//! "Messages: what is echoed from a file").

use std::fs;
use std::path::PathBuf;

mod common;
use common::{lieplan, scratch, Scratch};
use lieplan::testing::robot::urdf::UrdfArm;

const PLAN: &str =
    "[motion]\nperiod_s = 0.001\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 100.0\n\n\
[path]\npoints = \"points.csv\"\nfit = \"polynomial\"\ndegree = 2\n\n\
[orientation]\nmethod = \"lie-algebra\"\nstart = { euler_xyz_deg = [180.0, 10.0, 0.0] }\n\
end = { euler_xyz_deg = [180.0, 20.0, 30.0] }\n";

/// Writes `points.csv` and `plan.toml` (the config given, or `PLAN`) into a scratch folder and
/// runs `lieplan plan` on them; the run must fail with exit 1. Returns its stderr.
fn refused(name: &str, points: &[u8], config: Option<&str>) -> (Vec<u8>, PathBuf) {
    let dir = scratch(name, Scratch::Empty);
    fs::write(dir.join("points.csv"), points).unwrap();
    fs::write(dir.join("plan.toml"), config.unwrap_or(PLAN)).unwrap();
    let out = dir.join("out");
    let o = lieplan(&[
        "plan",
        dir.join("plan.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    (o.stderr, dir)
}

/// No byte below 0x20 (nor DEL) but the final newline.
fn assert_no_controls(stderr: &[u8]) {
    let body = stderr.strip_suffix(b"\n").unwrap_or(stderr);
    assert!(
        !body.iter().any(|&b| b < 0x20 || b == 0x7f),
        "a control byte reached stderr: {:?}",
        String::from_utf8_lossy(stderr)
    );
}

fn names(stderr: &[u8], file: &str) -> bool {
    String::from_utf8_lossy(stderr).contains(file)
}

#[test]
fn a_points_header_with_esc_and_bel_is_escaped() {
    let (stderr, _) = refused(
        "esc-header",
        b"x,\x1b[2J\x1b]0;owned\x07,q\x1b[31m\n1,2,3\n4,5,6\n7,8,9\n",
        None,
    );
    assert_no_controls(&stderr);
    assert!(
        names(&stderr, "points.csv"),
        "{}",
        String::from_utf8_lossy(&stderr)
    );
    assert!(
        String::from_utf8_lossy(&stderr).contains("\\u{1b}[2J\\u{1b}]0;owned\\u{7}"),
        "{}",
        String::from_utf8_lossy(&stderr)
    );
}

#[test]
fn a_points_field_with_esc_is_escaped() {
    let (stderr, _) = refused("esc-field", b"x,y,z\n1,2,3\n4,\x1b[5m,6\n7,8,9\n", None);
    assert_no_controls(&stderr);
    assert!(
        names(&stderr, "points.csv:3"),
        "{}",
        String::from_utf8_lossy(&stderr)
    );
}

/// A 60 kB header (under the 64 KiB line cap) is quoted cut to 200 characters; a longer line
/// is refused by the cap before it is quoted (`tests/input_bounds.rs`).
#[test]
fn a_long_points_header_is_cut() {
    let mut text = b"x,y,".to_vec();
    text.extend(std::iter::repeat_n(b'q', 60_000));
    text.extend_from_slice(b"\n1,2,3\n4,5,6\n7,8,9\n");
    let (stderr, _) = refused("long-header", &text, None);
    assert!(stderr.len() < 1000, "{} bytes", stderr.len());
    assert!(
        names(&stderr, "points.csv:1"),
        "{}",
        String::from_utf8_lossy(&stderr)
    );
    assert!(
        String::from_utf8_lossy(&stderr).contains("more bytes)"),
        "{}",
        String::from_utf8_lossy(&stderr)
    );
}

#[test]
fn a_megabyte_points_field_is_cut() {
    let mut text = b"x,y,z\n1,2,3\n4,".to_vec();
    text.extend(std::iter::repeat_n(b'7', 1 << 20));
    text.extend_from_slice(b"e,6\n7,8,9\n");
    let (stderr, _) = refused("long-field", &text, None);
    assert!(stderr.len() < 1000, "{} bytes", stderr.len());
    assert!(
        names(&stderr, "points.csv:3"),
        "{}",
        String::from_utf8_lossy(&stderr)
    );
}

#[test]
fn an_unknown_config_key_with_esc_is_escaped() {
    let config = PLAN.replace("degree = 2\n", "degree = 2\n\"\\u001b[2J\\u0007\" = 1\n");
    let (stderr, _) = refused("esc-key", b"x,y,z\n1,2,3\n4,5,6\n7,8,9\n", Some(&config));
    assert_no_controls(&stderr);
    assert!(
        names(&stderr, "plan.toml"),
        "{}",
        String::from_utf8_lossy(&stderr)
    );
}

#[test]
fn a_megabyte_unknown_config_key_is_cut() {
    let key = "k".repeat(1 << 20);
    let config = PLAN.replace("degree = 2\n", &format!("degree = 2\n{key} = 1\n"));
    let (stderr, _) = refused("long-key", b"x,y,z\n1,2,3\n4,5,6\n7,8,9\n", Some(&config));
    assert!(stderr.len() < 1000, "{} bytes", stderr.len());
    assert!(
        names(&stderr, "plan.toml"),
        "{}",
        String::from_utf8_lossy(&stderr)
    );
}

#[test]
fn a_config_string_value_with_esc_or_a_megabyte_is_escaped_and_cut() {
    for (name, value) in [
        ("esc-value", "\\u001b[2J\\u0007".to_string()),
        ("long-value", "m".repeat(1 << 20)),
    ] {
        let config = PLAN.replace("\"lie-algebra\"", &format!("\"{value}\""));
        let (stderr, _) = refused(name, b"x,y,z\n1,2,3\n4,5,6\n7,8,9\n", Some(&config));
        assert_no_controls(&stderr);
        assert!(stderr.len() < 1000, "{} bytes", stderr.len());
        assert!(
            names(&stderr, "plan.toml"),
            "{}",
            String::from_utf8_lossy(&stderr)
        );
        let config = PLAN.replace("\"polynomial\"", &format!("\"{value}\""));
        let (stderr, _) = refused(name, b"x,y,z\n1,2,3\n4,5,6\n7,8,9\n", Some(&config));
        assert_no_controls(&stderr);
        assert!(stderr.len() < 1000, "{} bytes", stderr.len());
    }
}

fn urdf(joint_name: &str) -> String {
    format!(
        "<robot name=\"r\">\n  <link name=\"base\"/>\n  <link name=\"a\"/>\n  \
         <joint name=\"{joint_name}\" type=\"bogus\"><parent link=\"base\"/><child link=\"a\"/></joint>\n</robot>\n"
    )
}

#[test]
fn a_megabyte_urdf_joint_name_is_cut_and_controls_escaped() {
    let e = UrdfArm::parse(&urdf(&"j".repeat(1 << 20)), None).unwrap_err();
    assert!(e.to_string().len() < 1000, "{} bytes", e.to_string().len());
    // XML allows tab, newline and carriage return as character references
    let e = UrdfArm::parse(&urdf("j&#9;&#10;&#13;k"), None).unwrap_err();
    assert!(!e.to_string().bytes().any(|b| b < 0x20), "{e}");
    assert!(e.to_string().contains("\"j\\t\\n\\rk\""), "{e}");
}

/// A file *name* with ESC and BEL — a config path on the command line, a points file named in
/// the config with TOML escapes — is echoed escaped too (issue 35's hostile pass: both reached
/// the terminal raw; only a file's text was escaped).
#[test]
fn file_names_with_esc_and_bel_are_escaped() {
    let dir = scratch("escaped-names", Scratch::Empty);
    let config = dir.join("missing\u{1b}[2J\u{7}.toml");
    let o = lieplan(&[
        "plan",
        config.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_no_controls(&o.stderr);
    assert!(
        names(&o.stderr, "missing\\u{1b}[2J\\u{7}.toml"),
        "{:?}",
        o.stderr
    );
    let text = PLAN.replace("points.csv", "p\\u001b[2J\\u0007.csv");
    let (stderr, dir2) = refused("escaped-points-name", b"x,y,z\n", Some(&text));
    assert_no_controls(&stderr);
    assert!(
        names(&stderr, "p\\u{1b}[2J\\u{7}.csv"),
        "{}",
        String::from_utf8_lossy(&stderr)
    );
    fs::remove_dir_all(&dir).unwrap();
    fs::remove_dir_all(&dir2).unwrap();
}
