//! Scale: point files of millions of points are read in linear time, and a plan beyond the
//! tick limit is refused before anything is allocated. The big-file test writes 150 MB to the
//! temporary folder (and removes it), so it is ignored by default:
//!
//! ```sh
//! cargo test --release --test large_inputs -- --ignored --nocapture
//! ```
//!
//! The 10⁷-tick plan's memory is measured on the binary with `/usr/bin/time -v`
//! (docs/hardening.md, "Scale").

use std::fs;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

use lieplan::testing::points::read_points;

mod common;
use common::{scratch, Scratch};

/// A CSV of `n` points on a gentle curve, x = 0.001·i mm (every point distinct).
fn write_points(path: &Path, n: usize) {
    let mut w = BufWriter::new(fs::File::create(path).expect("create"));
    writeln!(w, "x,y,z").expect("write");
    for i in 0..n {
        let x = 0.001 * i as f64;
        writeln!(w, "{x},{},{}", 1e-4 * x * x, 0.5 * x).expect("write");
    }
    w.flush().expect("flush");
}

/// Seconds to read `path`, the best of `runs`.
fn best_read_s(path: &Path, n: usize, runs: usize) -> f64 {
    (0..runs)
        .map(|_| {
            let t = Instant::now();
            let set = read_points(path).expect("the file reads");
            let s = t.elapsed().as_secs_f64();
            assert_eq!(set.len(), n);
            s
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
#[ignore = "writes 150 MB; run with --ignored"]
fn five_million_points_read_in_linear_time() {
    let dir = scratch("points", Scratch::Empty);
    let (small, big) = (1_000_000, 5_000_000);
    let (p1, p5) = (dir.join("1m.csv"), dir.join("5m.csv"));
    write_points(&p1, small);
    write_points(&p5, big);
    let t1 = best_read_s(&p1, small, 3);
    let t5 = best_read_s(&p5, big, 2);
    let mb = fs::metadata(&p5).map(|m| m.len()).unwrap_or(0) as f64 / 1e6;
    println!(
        "read 1M points in {t1:.3} s, 5M points ({mb:.0} MB) in {t5:.3} s: ratio {:.2} (linear: 5)",
        t5 / t1
    );
    fs::remove_dir_all(&dir).expect("clean up");
    // linear is a ratio of 5; quadratic would be 25. 10 leaves room for a noisy shared machine.
    assert!(t5 / t1 < 10.0, "t(5M)/t(1M) = {:.2}", t5 / t1);
}

/// The same complexity check at a size that runs by default: 10 000 and 80 000 points
/// (< 3 MB), best of five reads each. Linear reading gives a ratio of ~8 (less, with fixed
/// costs), quadratic 64; 3 × 8 leaves room for a loaded machine and still catches it.
#[test]
fn point_files_read_in_linear_time_at_a_small_size() {
    let dir = scratch("points-small", Scratch::Empty);
    let (small, big) = (10_000, 80_000);
    let (p1, p8) = (dir.join("10k.csv"), dir.join("80k.csv"));
    write_points(&p1, small);
    write_points(&p8, big);
    let t1 = best_read_s(&p1, small, 5);
    let t8 = best_read_s(&p8, big, 5);
    println!(
        "read 10k points in {t1:.2e} s, 80k in {t8:.2e} s: ratio {:.2} (linear: 8)",
        t8 / t1
    );
    fs::remove_dir_all(&dir).expect("clean up");
    assert!(t8 / t1 < 8.0 * 3.0, "t(80k)/t(10k) = {:.2}", t8 / t1);
}

/// A plan of 10⁹ ticks (1 km at 1 mm/s with T = 1 ms) is
/// refused at once by the binary, naming the limit and the ticks asked for, with exit 1 and
/// no output folder.
#[test]
fn a_plan_beyond_the_tick_limit_is_refused_at_once() {
    let dir = scratch("ticks", Scratch::Empty);
    let config = dir.join("huge.toml");
    fs::write(
        &config,
        "[motion]\nperiod_s = 0.001\nmax_velocity_mm_s = 1.0\nmax_acceleration_mm_s2 = 1.0\n\
         [path]\nline = { from_mm = [0.0, 0.0, 0.0], to_mm = [1000000.0, 0.0, 0.0] }\n\
         [orientation]\nmethod = \"geodesic\"\nstart = { euler_xyz_deg = [180.0, 10.0, 0.0] }\n\
         end = { euler_xyz_deg = [170.0, 30.0, 40.0] }\n",
    )
    .expect("write the config");
    let out = dir.join("out");
    let started = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args([
            "plan",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("the binary runs");
    let took = started.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    // N = 10⁹ + 1000 ticks against the limit of 10⁸
    assert!(
        stderr.contains("1000001000 ticks") && stderr.contains("limit of 100000000 ticks"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing written");
    // a refusal before any allocation takes milliseconds; 2 s allows a loaded machine
    assert!(took < 2.0, "took {took:.2} s");
    fs::remove_dir_all(&dir).expect("clean up");
}
