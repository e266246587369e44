//! Work within bounds: a scan's size is estimated before its lines are planned and refused
//! past a cap (its ticks, its lines, its tables' bytes: `LIEPLAN_MAX_SCAN_TICKS`,
//! `LIEPLAN_MAX_SCAN_LINES`, `LIEPLAN_MAX_SCAN_OUTPUT_MIB`), and a plan, line or leg past the
//! tick limit is refused by the config keys that make it so. Each case runs the binary under a
//! deadline (killed past it, so that a case that would spin cannot hang CI): exit 1, one line
//! on stderr naming the config file and the key(s), no output folder.
//!
//! The scans are `examples/blade-scan` (50 lines, 20,476 ticks) with one value changed.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{scratch, Scratch};

/// What a run did: its exit code (None when killed at the deadline), stderr, seconds taken.
struct Run {
    code: Option<i32>,
    stderr: String,
    seconds: f64,
}

/// Runs `lieplan args` with `env`, killed after `deadline_s`.
fn run(args: &[&Path], env: &[(&str, &str)], deadline_s: f64) -> Run {
    let started = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(args)
        .env_remove("LIEPLAN_MAX_SCAN_TICKS")
        .env_remove("LIEPLAN_MAX_SCAN_LINES")
        .env_remove("LIEPLAN_MAX_SCAN_OUTPUT_MIB")
        .env_remove("LIEPLAN_MAX_PLAN_OUTPUT_MIB")
        .envs(env.iter().copied())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut stderr_pipe = child.stderr.take().expect("stderr piped");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr_pipe.read_to_string(&mut s);
        s
    });
    let code = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status.code();
        }
        if started.elapsed() > Duration::from_secs_f64(deadline_s) {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Run {
        code,
        stderr: reader.join().unwrap_or_default(),
        seconds: started.elapsed().as_secs_f64(),
    }
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// The example's scan config with `from` replaced by `to` (each must occur), its points
/// read from the example's folder.
fn scan_config(from: &[&str], to: &[&str]) -> String {
    example_config("blade-scan", "blade.csv", from, to)
}

/// The config of `examples/<name>/<name>.toml` with `from` replaced by `to`, its points file
/// `points` read from its folder.
fn example_config(name: &str, points: &str, from: &[&str], to: &[&str]) -> String {
    let dir = example(name);
    let file = if name == "blade-scan" {
        dir.join("blade-scan.toml")
    } else {
        dir.join(format!("{name}.toml"))
    };
    let mut text = fs::read_to_string(file).expect("the example's config");
    for (f, t) in from.iter().zip(to) {
        assert!(text.contains(f), "the example has {f:?}");
        text = text.replacen(f, t, 1);
    }
    let path = dir.join(points);
    let written = format!("points = \"{points}\"");
    assert!(text.contains(&written), "the example reads {points}");
    text.replacen(
        &written,
        &format!("points = {:?}", path.to_str().expect("a UTF-8 path")),
        1,
    )
}

/// Runs `lieplan <command> <config> --out <dir>/out` on `text` written as `name.toml`.
fn lieplan_on(
    command: &str,
    name: &str,
    text: &str,
    env: &[(&str, &str)],
    deadline_s: f64,
) -> (Run, PathBuf, PathBuf) {
    let dir = scratch(name, Scratch::Empty);
    let config = dir.join(format!("{name}.toml"));
    fs::write(&config, text).expect("write the config");
    let out = dir.join("out");
    let r = run(
        &[Path::new(command), &config, Path::new("--out"), &out],
        env,
        deadline_s,
    );
    (r, config, out)
}

/// Asserts a refusal: exit 1 within the deadline, one line naming the config and every key
/// of `keys`, nothing written; returns stderr.
fn refused(command: &str, name: &str, text: &str, env: &[(&str, &str)], keys: &[&str]) -> String {
    let (r, config, out) = lieplan_on(command, name, text, env, 60.0);
    let e = r.stderr.trim_end().to_string();
    assert_eq!(
        r.code,
        Some(1),
        "{name}: exit {:?} after {:.1} s: {e}",
        r.code,
        r.seconds
    );
    let error: Vec<&str> = e.lines().filter(|l| !l.starts_with("warning")).collect();
    assert_eq!(error.len(), 1, "{name}: one line: {e}");
    let line = error[0];
    assert!(
        line.starts_with(&format!("error: {}: ", config.display())),
        "{name}: names the file: {line}"
    );
    for k in keys {
        assert!(line.contains(k), "{name}: names {k}: {line}");
    }
    assert!(!out.exists(), "{name}: nothing written");
    line.to_string()
}

/// A scan case: its name, the example's text replaced and by what, the keys its refusal names.
type Case = (
    &'static str,
    &'static [&'static str],
    &'static [&'static str],
    &'static [&'static str],
);

/// The ten inputs the tick limit refused with "the plan needs N ticks, beyond the limit" and
/// no key: each now names the keys that make it so (and the tick counts as before).
#[test]
fn the_tick_limit_names_the_keys_that_reach_it() {
    let scans: &[Case] = &[
        (
            "rotary_speed",
            &["max_velocity_deg_s = 30.0"],
            &["max_velocity_deg_s = 1e-9"],
            &[
                "rotary.max_velocity_deg_s",
                "motion.period_s",
                "transit to line 1",
            ],
        ),
        (
            "rotary_acceleration",
            &["max_acceleration_deg_s2 = 90.0"],
            &["max_acceleration_deg_s2 = 1e-12"],
            &["rotary.max_acceleration_deg_s2"],
        ),
        (
            "track_speed",
            &["max_velocity_mm_s = 250.0"],
            &["max_velocity_mm_s = 1e-9"],
            &["track.max_velocity_mm_s"],
        ),
        (
            "probe_speed",
            &["max_velocity_mm_s = 100.0 "],
            &["max_velocity_mm_s = 1e-6 "],
            &[
                "motion.max_velocity_mm_s",
                "motion.period_s",
                "line 0 (section 0)",
            ],
        ),
        (
            "scan_period",
            &["period_s = 0.004 "],
            &["period_s = 1e-9 "],
            &["motion.period_s", "1e-9 s"],
        ),
        (
            "retract",
            &["retract_mm = 15.0"],
            &["retract_mm = 1e8"],
            &["transitions.retract_mm", "transitions.max_velocity_mm_s"],
        ),
        (
            "transition_speed",
            &["max_velocity_mm_s = 200.0"],
            &["max_velocity_mm_s = 1e-6"],
            &["transitions.max_velocity_mm_s"],
        ),
    ];
    for (name, from, to, keys) in scans {
        let line = refused("scan", name, &scan_config(from, to), &[], keys);
        assert!(
            line.contains("beyond the limit of 100000000 ticks"),
            "{line}"
        );
    }
    // a long probe path by its standoff: 1e12 mm is refused by its range now (refused_ranges.rs)
    // and any standoff beyond the arm by its reach (scan/reach.rs), so 1e9 mm without the robot
    let text = scan_config(&["standoff_mm = 20.0"], &["standoff_mm = 1e9"]);
    let (robot, cscan) = (text.find("[robot]").unwrap(), text.find("[cscan]").unwrap());
    let text = format!("{}{}", &text[..robot], &text[cscan..]);
    let keys = ["probe.standoff_mm", "motion.max_velocity_mm_s"];
    let line = refused("scan", "standoff", &text, &[], &keys);
    assert!(
        line.contains("beyond the limit of 100000000 ticks"),
        "{line}"
    );
    // plans: a tiny probe speed, a tiny jerk, a tiny period
    let plan = |motion: &str| {
        format!(
            "[motion]\n{motion}\n[path]\nline = {{ from_mm = [0.0, 0.0, 0.0], to_mm = [100.0, 0.0, 0.0] }}\n\
             [orientation]\nmethod = \"geodesic\"\nstart = {{ euler_xyz_deg = [180.0, 10.0, 0.0] }}\n\
             end = {{ euler_xyz_deg = [170.0, 30.0, 40.0] }}\n"
        )
    };
    let plans: &[(&str, &str, &[&str])] = &[
        ("plan_speed", "period_s = 0.001\nmax_velocity_mm_s = 1e-6\nmax_acceleration_mm_s2 = 100.0", &["motion.max_velocity_mm_s", "motion.period_s"]),
        ("plan_jerk", "period_s = 0.001\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 100.0\nprofile = \"s-curve\"\nmax_jerk_mm_s3 = 1e-15", &["motion.max_jerk_mm_s3", "motion.period_s"]),
        ("plan_period", "period_s = 1e-9\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 100.0", &["motion.period_s", "motion.max_velocity_mm_s"]),
    ];
    for (name, motion, keys) in plans {
        let line = refused("plan", name, &plan(motion), &[], keys);
        assert!(
            line.contains("the plan needs") && line.contains("beyond the limit of 100000000 ticks"),
            "{line}"
        );
    }
}

/// `probe.standoff_mm = 1e6` (without the robot, whose reach refuses it first) makes each
/// line's probe path ~1e6 mm: under a line's tick cap but past the scan's bytes cap, which
/// named only `motion.max_velocity_mm_s, motion.period_s` ("the lines' probe paths of
/// 2.733e7 mm"), though the standoff made them long. It names `probe.standoff_mm` now, by the
/// rule the line's tick cap uses (probe paths more than 10 times the surface they cover).
#[test]
fn a_scan_past_the_bytes_cap_by_its_standoff_names_the_standoff() {
    let text = scan_config(&["standoff_mm = 20.0"], &["standoff_mm = 1e6"]);
    let (robot, cscan) = (text.find("[robot]").unwrap(), text.find("[cscan]").unwrap());
    let text = format!("{}{}", &text[..robot], &text[cscan..]);
    let keys = [
        "probe.standoff_mm",
        "motion.max_velocity_mm_s",
        "motion.period_s",
    ];
    let line = refused("scan", "standoff_bytes", &text, &[], &keys);
    assert!(
        line.contains("the scan's tables would take about")
            && line.contains("the lines' probe paths (standoff included) of"),
        "{line}"
    );
}

/// `max_angular_velocity_deg_s = 1e-6` (and 1e-2) spun in the line's slowdown for more than
/// 600 s: each line's turning over the limit says at once how many ticks it needs at least.
#[test]
fn a_tiny_angular_speed_limit_is_refused_at_once() {
    for (name, w, keys) in [
        (
            "angular_1e-6",
            "1e-6",
            &[
                "motion.max_angular_velocity_deg_s",
                "line 0 (section 0)",
                "beyond the limit of 100000000 ticks of a line",
            ][..],
        ),
        (
            "angular_1e-2",
            "1e-2",
            &[
                "motion.max_angular_velocity_deg_s",
                "LIEPLAN_MAX_SCAN_OUTPUT_MIB",
            ][..],
        ),
    ] {
        let text = scan_config(
            &["max_angular_velocity_deg_s = 60.0"],
            &[&format!("max_angular_velocity_deg_s = {w}")],
        );
        refused("scan", name, &text, &[], keys);
    }
    // linked axes: the limit is on the tool relative to the robot base, which the rotary
    // turns during the line (examples/blade-wrap); spun as long before
    let text = example_config(
        "blade-wrap",
        "blade-wrap.csv",
        &["max_angular_velocity_deg_s = 60.0"],
        &["max_angular_velocity_deg_s = 1e-6"],
    );
    refused(
        "scan",
        "linked_1e-6",
        &text,
        &[],
        &["motion.max_angular_velocity_deg_s", "line 0 (section 0)"],
    );
}

/// A linked line's axes' laws sample its probe path every 0.1 mm: `examples/blade-wrap`
/// without its robot (`rotary.beam_direction` given) and `probe.standoff_mm = 1e6` sampled
/// 10⁷ points a line for minutes past 1.3 GB before the estimate was reached, and 1e4 took
/// 15 s to be refused by `track.limits_mm` under a cap it is far beyond. The estimate now
/// reads the probe tables before the laws are built, and names the standoff.
#[test]
fn a_huge_standoff_of_a_linked_scan_is_refused_before_its_axes_are_sampled() {
    let text = |standoff: &str| {
        let text = example_config(
            "blade-wrap",
            "blade-wrap.csv",
            &[
                "standoff_mm = 20.0",
                "# beam_direction: the default, from the robot base towards the rotary axis",
            ],
            &[
                &format!("standoff_mm = {standoff}"),
                "beam_direction = [0.0, 1.0, 0.0]",
            ],
        );
        let robot = text.find("\n[robot]").expect("the example has a robot");
        text[..robot].to_string()
    };
    for (name, standoff, env, keys) in [
        (
            "linked_standoff_1e4",
            "1e4",
            &[("LIEPLAN_MAX_SCAN_TICKS", "1000000")][..],
            &[
                "probe.standoff_mm",
                "the lines' probe paths (standoff included)",
                "more than the 1000000 a scan may have",
            ][..],
        ),
        (
            "linked_standoff_1e6",
            "1e6",
            &[],
            &[
                "probe.standoff_mm",
                "more than the 100000000 a scan may have",
            ][..],
        ),
        (
            "linked_standoff_1e9",
            "1e9",
            &[],
            &[
                "probe.standoff_mm",
                "line 0 (section 0)",
                "beyond the limit of 100000000 ticks of a line",
            ][..],
        ),
    ] {
        let started = Instant::now();
        refused("scan", name, &text(standoff), env, keys);
        let seconds = started.elapsed().as_secs_f64();
        assert!(
            seconds < 10.0,
            "{name}: refused at once, not in {seconds:.1} s"
        );
    }
}

/// `examples/blade-wrap` without its robot at `probe.standoff_mm = 3e4` or `1e5`: line 0's
/// linked track is beyond `track.limits_mm` at its start, but was refused only after every
/// line's laws had sampled its probe path every 0.1 mm (42 s, 142 MB at 3e4; 46-103 s and up
/// to 555 MB at 1e5). Each line's linked axes are checked at its start before any law is
/// sampled (`line/link.rs`, `check_ends`): the same key and message, in 0.2 s.
#[test]
fn a_track_limit_broken_at_a_linked_lines_start_is_refused_before_its_laws() {
    let text = |standoff: &str| {
        let text = example_config(
            "blade-wrap",
            "blade-wrap.csv",
            &[
                "standoff_mm = 20.0",
                "# beam_direction: the default, from the robot base towards the rotary axis",
            ],
            &[
                &format!("standoff_mm = {standoff}"),
                "beam_direction = [0.0, 1.0, 0.0]",
            ],
        );
        let robot = text.find("\n[robot]").expect("the example has a robot");
        text[..robot].to_string()
    };
    for (name, standoff, needs) in [
        ("track_start_3e4", "3e4", "1522.977"),
        ("track_start_1e5", "1e5", "5076.591"),
    ] {
        let started = Instant::now();
        let line = refused(
            "scan",
            name,
            &text(standoff),
            &[],
            &[&format!(
                "track.limits_mm: line 0 (section 0) at 0.000 mm along its probe path: the linked track needs {needs} mm, outside [-100, 1000] mm"
            )],
        );
        let seconds = started.elapsed().as_secs_f64();
        assert!(
            seconds < 20.0,
            "{name}: refused at once, not in {seconds:.1} s: {line}"
        );
    }
}

/// `cscan.max_prf_hz = 1e-3` made every line 5e7 ticks (under a line's limit): 2.5e9 ticks
/// and about 1 TB of output for the scan. Refused by the scan's tick cap, naming the key.
#[test]
fn a_tiny_pulse_rate_is_refused_by_the_scans_tick_cap() {
    let text = scan_config(&["max_prf_hz = 2000.0"], &["max_prf_hz = 1e-3"]);
    let line = refused(
        "scan",
        "prf",
        &text,
        &[],
        &[
            "cscan.max_prf_hz",
            "LIEPLAN_MAX_SCAN_TICKS",
            "more than the 100000000 a scan may have",
        ],
    );
    assert!(line.contains("8079 pulses"), "{line}");
}

/// auto_slow with joint limits near the bottom of the floats (the third hostile pass: 5e-324
/// deg/s read "max_velocity_mm_s must be a finite number > 0, got 0", no config file and a key
/// the config does not have; 1e-310 "duration of the profile (s) … got inf"): the slowing is
/// refused by auto_slow and the joints' keys, with the config file.
#[test]
fn auto_slow_with_vanishing_joint_limits_names_its_keys() {
    let text = fs::read_to_string(example("line-auto-slow").join("line-auto-slow.toml"))
        .expect("the example's config");
    for v in ["5e-324", "1e-310"] {
        // the [robot] table's key, at the start of its line (a comment above mentions it too)
        let limited = text.replacen(
            "\nauto_slow = true",
            &format!(
                "\nauto_slow = true\nmax_joint_velocity_deg_s = [{v}, {v}, {v}, {v}, {v}, {v}]"
            ),
            1,
        );
        assert_ne!(limited, text);
        let line = refused(
            "plan",
            &format!("vanishing_{v}"),
            &limited,
            &[],
            &[
                "robot.auto_slow, robot.max_joint_velocity_deg_s",
                "the plan has no profile",
            ],
        );
        assert!(line.contains(".toml: robot.auto_slow"), "{v}: {line}");
    }
}

/// Joint limits near the bottom of the floats without auto_slow (the third hostile pass):
/// 5e-324 deg/s is 0 in rad/s and was printed from it, "against 0.0000 deg/s", with "scaling
/// the speed by 0.000000" (the rate over the limit overflowed); 1e-5 deg/s read
/// "scaling the speed by 0.000000 (acceleration by 0.000000)". A limit is printed as given now
/// (5e-324, 1e-310, 1e-5), a small scale in scientific notation, and an overflowed one says so.
#[test]
fn vanishing_joint_limits_are_never_printed_as_zero() {
    let text = fs::read_to_string(example("line-auto-slow").join("line-auto-slow.toml"))
        .expect("the example's config");
    for (key, v, expected) in [
        (
            "max_joint_velocity_deg_s",
            "5e-324",
            "-0.4888 deg/s against 5e-324 deg/s, over by 0.4888 deg/s; the joint's rate is more than 1e308 times its limit",
        ),
        (
            "max_joint_acceleration_deg_s2",
            "1e-310",
            "-488.7519 deg/s^2 against 1e-310 deg/s^2, over by 488.7519 deg/s^2; the joint's rate is more than 1e308 times its limit",
        ),
        (
            "max_joint_velocity_deg_s",
            "1e-5",
            "-0.4888 deg/s against 1e-5 deg/s, over by 0.4887 deg/s; scaling the speed by 1.006e-8 (acceleration by 1.012e-16) keeps every joint",
        ),
    ] {
        let limited = text.replacen(
            "\nauto_slow = true",
            &format!("\nauto_slow = false\n{key} = [{v}, {v}, {v}, {v}, {v}, {v}]"),
            1,
        );
        assert_ne!(limited, text);
        let line = refused(
            "plan",
            &format!("printed_{v}"),
            &limited,
            &[],
            &[&format!("robot.{key}[0]: joint 1 exceeds its"), expected],
        );
        assert!(!line.contains(" 0.0000 ") && !line.contains("0.000000"), "{v}: {line}");
    }
}

/// The lines cap raised past what the machine can hold (the third hostile pass: with
/// `LIEPLAN_MAX_SCAN_LINES=2e8`, `index_mm = 1e-6` asked for 180,504,494 lines' sections at
/// once, 144 GB, and aborted with SIGABRT after 4.6 s and 2.85 GB): lines are refused first by
/// the ticks cap (every line takes a tick), and with that raised too by the memory their
/// sections need at once, before anything is allocated.
#[test]
fn a_raised_lines_cap_is_refused_by_ticks_or_memory_not_an_abort() {
    let text = scan_config(&["# index_mm = 3.0"], &["index_mm = 1e-6"]);
    refused(
        "scan",
        "lines_past_ticks",
        &text,
        &[("LIEPLAN_MAX_SCAN_LINES", "200000000")],
        &[
            "cscan.index_mm",
            "asks for 180504494 lines, of at least one tick each: more than the 100000000 ticks",
            "LIEPLAN_MAX_SCAN_TICKS",
        ],
    );
    let huge = "18446744073709551615";
    let line = refused(
        "scan",
        "lines_past_memory",
        &text,
        &[
            ("LIEPLAN_MAX_SCAN_LINES", huge),
            ("LIEPLAN_MAX_SCAN_TICKS", huge),
        ],
        &["cscan.index_mm", "180504494 lines' sections need at least"],
    );
    assert!(
        line.contains("GiB of memory at once, more than the machine has"),
        "{line}"
    );
}

/// `LIEPLAN_MAX_SCAN_LINES=2000000` and `cscan.index_mm = 1e-4`: 1.8e6 lines, whose pulses
/// (2.9e8 at `pitch_mm = 0.5`) the pitch's refusal counted on the fitted lines, after every
/// line was fitted: 105 s and 1.93 GB. They are counted from the pairs' stations before any
/// line is fitted (`index.rs`, `estimated_length`): refused in 0.1 s, by the same key.
#[test]
fn too_many_pulses_of_interpolated_lines_are_refused_before_they_are_fitted() {
    let text = scan_config(&["# index_mm = 3.0"], &["index_mm = 1e-4"]);
    let (r, config, out) = lieplan_on(
        "scan",
        "pulses_before_fits",
        &text,
        &[("LIEPLAN_MAX_SCAN_LINES", "2000000")],
        20.0,
    );
    let e = r.stderr.trim_end();
    assert_eq!(
        r.code,
        Some(1),
        "exit {:?} after {:.1} s: {e}",
        r.code,
        r.seconds
    );
    assert!(
        e.starts_with(&format!(
            "error: {}: cscan.pitch_mm: 0.5 mm gives about 2.898",
            config.display()
        )) && e.contains("pulses over 144008")
            && e.ends_with("more than the 100000000 allowed: give a larger pitch"),
        "{e}"
    );
    assert!(!out.exists(), "nothing written");
    assert!(
        r.seconds < 10.0,
        "refused at once, not in {:.1} s",
        r.seconds
    );
}

/// `cscan.index_mm = 0.002` on the example: 90,254 lines, refused by their 18.6 GiB of tables
/// (16 GiB allowed), but only after every line's probe table was built: 93-133 s. A scan
/// whose tables would have more than 2·10⁶ panels is estimated first on 17 points of each
/// line (`budget::sketched`, a lower bound): refused in 12.5 s, most of it fitting the lines.
/// Here 9,027 lines (`index_mm = 0.02`, 3.6·10⁶ panels) under a cap of 1 GiB: 1.3 s, 14.2 s
/// before; the rows the refusal counts are the sketch's (2,819,152, where the tables give
/// 3,283,822), which says no table was built first.
#[test]
fn a_scan_of_many_lines_past_the_bytes_cap_is_refused_before_its_tables() {
    let text = scan_config(&["# index_mm = 3.0"], &["index_mm = 0.02"]);
    let started = Instant::now();
    let line = refused(
        "scan",
        "many_lines_bytes",
        &text,
        &[("LIEPLAN_MAX_SCAN_OUTPUT_MIB", "1024")],
        &[
            "cscan.index_mm, motion.max_velocity_mm_s, motion.period_s: the scan's tables would take about 1.9 GiB (2819152 rows of scan.csv",
            "9027 lines: ",
            "more than the 1024 MiB allowed",
            "LIEPLAN_MAX_SCAN_OUTPUT_MIB=<MiB>",
        ],
    );
    let seconds = started.elapsed().as_secs_f64();
    assert!(
        seconds < 20.0,
        "refused at once, not in {seconds:.1} s: {line}"
    );
}

/// The lines' cap: `cscan.index_mm` asking for more lines than the cap (by default 100,000;
/// lowered by `LIEPLAN_MAX_SCAN_LINES`), and a value of the variable that is no number.
#[test]
fn the_lines_cap_is_named_and_can_be_set() {
    let text = scan_config(&["# index_mm = 3.0"], &["index_mm = 0.001"]);
    refused(
        "scan",
        "index_tiny",
        &text,
        &[],
        &[
            "cscan.index_mm",
            "180",
            "more than the 100000 a scan may have",
            "LIEPLAN_MAX_SCAN_LINES",
        ],
    );
    let text = scan_config(&["# index_mm = 3.0"], &["index_mm = 3.0"]);
    refused(
        "scan",
        "index_capped",
        &text,
        &[("LIEPLAN_MAX_SCAN_LINES", "40")],
        &["cscan.index_mm", "62 lines, more than the 40"],
    );
    let text = scan_config(&[], &[]);
    refused(
        "scan",
        "sections_capped",
        &text,
        &[("LIEPLAN_MAX_SCAN_LINES", "10")],
        &["[sections]", "50 sections make 50 lines, more than the 10"],
    );
    refused(
        "scan",
        "bad_variable",
        &text,
        &[("LIEPLAN_MAX_SCAN_TICKS", "many")],
        &[
            "LIEPLAN_MAX_SCAN_TICKS",
            "\"many\" is not a whole number > 0",
        ],
    );
}

/// The estimate is a lower bound close to the ticks planned: the example (20,476 ticks) plans
/// under a cap of exactly its ticks and is refused under 80 % of them; its tables (13.5 MB)
/// are refused under a cap of 1 MiB, their estimate printed in MiB (it read "about 0.0 GiB").
#[test]
fn the_estimate_is_a_close_lower_bound() {
    let text = scan_config(&[], &[]);
    let (r, _, out) = lieplan_on(
        "scan",
        "at_cap",
        &text,
        &[("LIEPLAN_MAX_SCAN_TICKS", "20476")],
        300.0,
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let summary = fs::read_to_string(out.join("summary.json")).expect("summary.json");
    assert!(
        summary.contains("\"ticks\": 20476,"),
        "the example's ticks changed"
    );
    let line = refused(
        "scan",
        "under_cap",
        &text,
        &[("LIEPLAN_MAX_SCAN_TICKS", "16380")],
        &[
            "LIEPLAN_MAX_SCAN_TICKS=<ticks>",
            "motion.max_velocity_mm_s",
            "the scan needs at least",
        ],
    );
    assert!(
        line.contains("more than the 16380 a scan may have"),
        "{line}"
    );
    refused(
        "scan",
        "bytes_cap",
        &text,
        &[("LIEPLAN_MAX_SCAN_OUTPUT_MIB", "1")],
        &[
            "LIEPLAN_MAX_SCAN_OUTPUT_MIB=<MiB>",
            // in the unit that shows it (it read "about 0.0 GiB", issue 35)
            "the scan's tables would take about 11.9 MiB (18308 rows of scan.csv",
            "more than the 1 MiB allowed",
        ],
    );
}

/// `lieplan --help` names the caps, their defaults (`scan::caps`) and their variables.
#[test]
fn the_help_names_the_scan_caps() {
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .arg("--help")
        .output()
        .expect("the binary runs");
    let help = String::from_utf8_lossy(&o.stdout);
    for want in [
        "100000000 ticks",
        "100000 lines",
        "16384 MiB of tables",
        "LIEPLAN_MAX_SCAN_TICKS",
        "LIEPLAN_MAX_SCAN_LINES",
        "LIEPLAN_MAX_SCAN_OUTPUT_MIB",
        "LIEPLAN_SCAN_TABLES_MIB (64)",
        "LIEPLAN_MAX_PLAN_OUTPUT_MIB",
    ] {
        assert!(help.contains(want), "{want}: {help}");
    }
}

/// A plan of 100 mm at `motion` (a line, no robot).
fn line_plan(motion: &str) -> String {
    format!(
        "[motion]\n{motion}\n[path]\nline = {{ from_mm = [0.0, 0.0, 0.0], to_mm = [100.0, 0.0, 0.0] }}\n\
         [orientation]\nmethod = \"geodesic\"\nstart = {{ euler_xyz_deg = [180.0, 10.0, 0.0] }}\n\
         end = {{ euler_xyz_deg = [170.0, 30.0, 40.0] }}\n"
    )
}

/// A plan stays under the tick limit but `motion.period_s = 1e-6` wrote 905 MB of
/// `trajectory.csv` (and `max_acceleration_mm_s2 = 1e-6` 9.3 GB): past
/// `LIEPLAN_MAX_PLAN_OUTPUT_MIB` it is refused by the keys that make it long, before any file
/// is created. A value of the variable that is not a whole number > 0 is refused naming it.
#[test]
fn a_plan_past_the_bytes_cap_is_refused_before_anything_is_written() {
    let text =
        line_plan("period_s = 1e-6\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 100.0");
    let line = refused(
        "plan",
        "plan_bytes",
        &text,
        &[("LIEPLAN_MAX_PLAN_OUTPUT_MIB", "100")],
        &["motion.max_velocity_mm_s", "motion.period_s"],
    );
    assert!(
        line.contains("the plan's tables would take about 907.9 MiB as CSV (2000001 rows in each of trajectory.csv")
            && line.contains("more than the 100 MiB allowed (raise it with the environment variable LIEPLAN_MAX_PLAN_OUTPUT_MIB=<MiB>)"),
        "{line}"
    );
    refused(
        "plan",
        "plan_bytes_variable",
        &text,
        &[("LIEPLAN_MAX_PLAN_OUTPUT_MIB", "lots")],
        &["the environment variable LIEPLAN_MAX_PLAN_OUTPUT_MIB: \"lots\" is not a whole number > 0"],
    );
    // a whole number too large for the bytes is said so, not "not a whole number"
    refused(
        "plan",
        "plan_bytes_too_large",
        &text,
        &[("LIEPLAN_MAX_PLAN_OUTPUT_MIB", "18446744073709551615")],
        &["LIEPLAN_MAX_PLAN_OUTPUT_MIB: 18446744073709551615 is more than the largest value it takes, 17592186044415"],
    );
    // within the cap: planned
    let small =
        line_plan("period_s = 1e-3\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 100.0");
    let (r, _, out) = lieplan_on(
        "plan",
        "plan_bytes_ok",
        &small,
        &[("LIEPLAN_MAX_PLAN_OUTPUT_MIB", "1")],
        60.0,
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(out.join("trajectory.csv").exists());
}

/// `examples/line-auto-slow` with joint limits so low that `robot.auto_slow` slows the plan
/// past `LIEPLAN_MAX_PLAN_OUTPUT_MIB`: refused by the joint limit keys as soon as a slowed
/// profile's tick count is known, before the slowed passes over its ticks. The bytes were
/// checked at full speed and then only after those passes: 0.01 deg/s on every joint took
/// 2 min 16 s to be refused ("about 7.6 GiB"); the cases here (0.1 deg/s with either
/// slowdown, 1e-4 deg/s² with the whole-line one) took 7.4, 4.2 and 4.2 s, and now a few
/// milliseconds.
#[test]
fn an_auto_slow_plan_past_the_bytes_cap_is_refused_before_the_slowed_passes() {
    let example = fs::read_to_string(example("line-auto-slow").join("line-auto-slow.toml"))
        .expect("the example's config");
    assert!(example.contains("auto_slow = true\n"), "the example slows");
    for (name, motion, joints) in [
        (
            "slow_local",
            "",
            "max_joint_velocity_deg_s = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]",
        ),
        (
            "slow_whole_line",
            "slowdown = \"whole-line\"\n",
            "max_joint_velocity_deg_s = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]",
        ),
        (
            "slow_acceleration",
            "slowdown = \"whole-line\"\n",
            "max_joint_acceleration_deg_s2 = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4]",
        ),
    ] {
        let text = example
            .replacen("[path]", &format!("{motion}[path]"), 1)
            .replacen(
                "auto_slow = true\n",
                &format!("auto_slow = true\n{joints}\n"),
                1,
            );
        let line = refused(
            "plan",
            name,
            &text,
            &[("LIEPLAN_MAX_PLAN_OUTPUT_MIB", "10")],
            &[
                "robot.auto_slow",
                "robot.max_joint_velocity_deg_s",
                "robot.max_joint_acceleration_deg_s2",
                "more than the 10 MiB allowed",
                "refused before the slowed passes over its ticks",
            ],
        );
        assert!(
            line.contains("the plan's tables would take about "),
            "{line}"
        );
    }
}

/// An s-curve's refusal says how many ticks it needs: jerks of 1e-12 and 1e-300 mm/s³ had
/// both been "262144000 ticks" (where the search stopped), and 5e-324 a rise of "inf s". The
/// counts are 4·∛(L/2j)/T ticks, the profile being all jerk phases.
#[test]
fn an_s_curve_refusal_counts_the_ticks_it_needs() {
    for (jerk, ticks) in [
        ("1e-12", "147361260 ticks"),
        ("1e-300", "1.474e104 ticks"),
        ("5e-324", "8.652e111 ticks"),
    ] {
        let text = line_plan(&format!("period_s = 0.001\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 100.0\nprofile = \"s-curve\"\nmax_jerk_mm_s3 = {jerk}"));
        let line = refused(
            "plan",
            &format!("jerk_{jerk}"),
            &text,
            &[],
            &["motion.max_jerk_mm_s3", "motion.period_s"],
        );
        assert!(
            line.contains(&format!("the plan needs {ticks}, beyond the limit")),
            "{line}"
        );
        assert!(!line.contains("inf s"), "{line}");
    }
    // a speed so small that the count overflows f64
    let text =
        line_plan("period_s = 0.001\nmax_velocity_mm_s = 5e-324\nmax_acceleration_mm_s2 = 100.0");
    let line = refused(
        "plan",
        "speed_5e-324",
        &text,
        &[],
        &["motion.max_velocity_mm_s"],
    );
    assert!(
        line.contains("the plan needs more than 1e308 ticks"),
        "{line}"
    );
    assert!(!line.contains("inf s"), "{line}");
}
