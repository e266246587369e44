//! A scan's memory per line is bounded (docs/hardening.md §12): a line keeps its probe and
//! surface arc tables only within its share of `LIEPLAN_SCAN_TABLES_MIB` (rebuilt from the
//! geometry when its ticks or pulses are needed), a line interpolated at `cscan.index_mm`
//! keeps no stations, and the figure's path has a bounded number of points. The files are the
//! same, byte for byte, whether the tables are kept or rebuilt.
//!
//! The scans are `examples/blade-scan` (50 measured sections, `[cscan]`, an IRB 2400 on a
//! track) with `cscan.index_mm` set. The peak resident memory of each run is read by
//! Python's `resource.getrusage(RUSAGE_CHILDREN)` in a wrapper that runs only that child.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{scratch, Scratch};

/// The example's config with `cscan.index_mm = index_mm`, its points read from the example.
fn config(dir: &Path, index_mm: f64) -> PathBuf {
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan");
    let text = fs::read_to_string(example.join("blade-scan.toml")).expect("the example's config");
    let from = "# index_mm = 3.0 ";
    assert!(text.contains(from), "the example has its index_mm line");
    let points = example.join("blade.csv");
    let text = text
        .replacen(from, &format!("index_mm = {index_mm} "), 1)
        .replacen(
            "points = \"blade.csv\"",
            &format!("points = {:?}", points.to_str().expect("a UTF-8 path")),
            1,
        );
    let path = dir.join(format!("index-{index_mm}.toml"));
    fs::write(&path, text).expect("write the config");
    path
}

/// Runs `lieplan scan <config> --out <out>` with `LIEPLAN_SCAN_TABLES_MIB = tables_mib`;
/// returns its peak resident memory, kB (Linux's ru_maxrss).
fn scan(config: &Path, out: &Path, tables_mib: &str) -> u64 {
    let python = std::env::var("LIEPLAN_PYTHON").unwrap_or_else(|_| "python3".to_string());
    let wrapper = "import resource, subprocess, sys\n\
                   code = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode\n\
                   print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n\
                   sys.exit(code)";
    let o = Command::new(&python)
        .arg("-c")
        .arg(wrapper)
        .arg(env!("CARGO_BIN_EXE_lieplan"))
        .arg("scan")
        .arg(config)
        .arg("--out")
        .arg(out)
        .env("LIEPLAN_SCAN_TABLES_MIB", tables_mib)
        .output()
        .unwrap_or_else(|e| panic!("{python} runs: {e}"));
    assert!(
        o.status.success(),
        "lieplan scan {}: {}",
        config.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout)
        .trim()
        .parse()
        .expect("the wrapper prints ru_maxrss")
}

fn lines(out: &Path) -> u64 {
    let summary: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("summary.json")).expect("summary.json"))
            .expect("JSON");
    summary["per_line"].as_array().expect("per_line").len() as u64
}

/// Kept or rebuilt, the tables give the same files: 62 lines (12 of them interpolated), every
/// line's tables kept under the default budget, none with a budget of 0.
#[test]
fn rebuilt_tables_give_the_same_files_byte_for_byte() {
    let dir = scratch("scan-memory-same", Scratch::Empty);
    let config = config(&dir, 3.0);
    let (kept, rebuilt) = (dir.join("kept"), dir.join("rebuilt"));
    scan(&config, &kept, "64");
    scan(&config, &rebuilt, "0");
    assert_eq!(lines(&kept), 62);
    for file in ["scan.csv", "triggers.csv", "summary.json"] {
        let (a, b) = (
            fs::read(kept.join(file)).expect("kept"),
            fs::read(rebuilt.join(file)).expect("rebuilt"),
        );
        assert!(a.len() > 10_000, "{file}: {} bytes", a.len());
        assert!(a == b, "{file} differs between kept and rebuilt tables");
    }
}

/// The memory a line adds, measured between 904 and 1,807 lines with no table kept, is a few
/// kB (the summary's line entry, its legs, the report's share): it was about 60 kB (every
/// line's tables, its stations and its figure path kept), so 45,000 lines took about 2.7 GB.
#[test]
fn a_lines_memory_is_a_few_kilobytes() {
    let dir = scratch("scan-memory-per-line", Scratch::Empty);
    let (few, many) = (config(&dir, 0.2), config(&dir, 0.1));
    let (few_out, many_out) = (dir.join("few"), dir.join("many"));
    let few_kb = scan(&few, &few_out, "0");
    let many_kb = scan(&many, &many_out, "0");
    let (n_few, n_many) = (lines(&few_out), lines(&many_out));
    assert_eq!((n_few, n_many), (904, 1807));
    let per_line_kb = many_kb.saturating_sub(few_kb) as f64 / (n_many - n_few) as f64;
    eprintln!(
        "peak RSS {few_kb} kB at {n_few} lines, {many_kb} kB at {n_many}: {per_line_kb:.1} kB a line"
    );
    assert!(
        per_line_kb < 20.0,
        "{per_line_kb:.1} kB a line ({few_kb} kB at {n_few} lines, {many_kb} kB at {n_many})"
    );
}
