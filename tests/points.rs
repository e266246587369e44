//! Point files (docs/conventions.md, "Files read"): CSV with a header naming x, y, z,
//! whitespace `.xyz`/`.txt`, comments, and every refusal naming the file and the line.
//! Inputs in tests/data/points/, each with a comment saying what it holds.

mod common;
use std::io::Write;
use std::path::{Path, PathBuf};

use lieplan::testing::path::fit_polynomial;
use lieplan::testing::points::{
    parse_points, read_points, read_points_as, PointFormat, PointSet, PointsError,
};
use nalgebra::Vector3;
use proptest::prelude::*;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/points")
        .join(name)
}

fn read(name: &str) -> Result<PointSet, PointsError> {
    read_points(&data(name))
}

/// The error and its message, which must name the file and, if given, the line.
fn refused(name: &str, line: Option<usize>) -> (PointsError, String) {
    let e = read(name).expect_err(name);
    let msg = e.to_string();
    let file = data(name).display().to_string();
    match line {
        Some(l) => assert!(msg.starts_with(&format!("{file}:{l}: ")), "{msg}"),
        None => assert!(msg.contains(&file), "{msg}"),
    }
    (e, msg)
}

/// The five points of section.csv / section.xyz: y = 0.01x², z = 5.
fn expected_section() -> Vec<Vector3<f64>> {
    [-2.0, -1.0, 0.0, 1.0, 2.0]
        .iter()
        .map(|&x| Vector3::new(x, 0.01 * x * x, 5.0))
        .collect()
}

#[test]
fn csv_with_header_units_extra_columns_and_sections() {
    let set = read("section.csv").unwrap();
    assert_eq!(set.points, expected_section());
    assert_eq!(set.lines, vec![4, 6, 8, 9, 10]);
    assert_eq!(set.sections, Some(vec![1, 1, 1, 2, 2]));
    assert_eq!(set.source, data("section.csv").display().to_string());
    assert_eq!(set.first_point(), Some(Vector3::new(-2.0, 0.04, 5.0)));
}

#[test]
fn whitespace_with_tabs_comments_crlf_and_extra_columns() {
    let set = read("section.xyz").unwrap();
    assert_eq!(set.points, expected_section());
    assert_eq!(set.lines, vec![3, 4, 6, 7, 8]);
    assert_eq!(set.sections, None);
}

#[test]
fn txt_with_commas_and_a_header_line() {
    let set = read("commas.txt").unwrap();
    assert_eq!(set.points, expected_section()[..3].to_vec());
    let set = read("header.txt").unwrap();
    assert_eq!(set.points, expected_section()[..2].to_vec());
    assert_eq!(set.lines, vec![3, 4]);
}

#[test]
fn format_can_be_forced_and_sniffed() {
    // A .csv read as whitespace: one field per line, which the message points out.
    let e = read_points_as(&data("section.csv"), PointFormat::Whitespace).unwrap_err();
    assert!(matches!(e, PointsError::BadHeader { line: 3, .. }), "{e}");
    let csv = "# note\nX,Y,Z\n1,2,3\n4,5,6\n";
    assert_eq!(
        parse_points(csv, "<memory>", PointFormat::Auto)
            .unwrap()
            .len(),
        2
    );
    let ws = "1 2 3\n4 5 6\n";
    let set = parse_points(ws, "<memory>", PointFormat::Auto).unwrap();
    assert_eq!(set.points[1], Vector3::new(4.0, 5.0, 6.0));
    // Headerless CSV: the first three columns.
    let set = parse_points("1,2,3,9\n4,5,6,9\n", "<memory>", PointFormat::Csv).unwrap();
    assert_eq!(set.points[0], Vector3::new(1.0, 2.0, 3.0));
    let e = parse_points("1 2 3\n4 5 6\n", "<memory>", PointFormat::Csv).unwrap_err();
    assert!(e.to_string().contains("separated by commas"), "{e}");
}

#[test]
fn non_number_names_file_line_column_and_text() {
    let (e, msg) = refused("invalid_text.csv", Some(5));
    assert!(
        matches!(&e, PointsError::NotANumber { column, text, .. } if column == "y" && text == "abc")
    );
    assert!(msg.ends_with("y value \"abc\" is not a number"), "{msg}");
}

#[test]
fn nan_infinity_and_overflow_are_refused() {
    let (e, _) = refused("invalid_nan.xyz", Some(4));
    assert!(
        matches!(&e, PointsError::NonFinite { column, text, .. } if column == "z" && text == "NaN"),
        "{e}"
    );
    let (e, _) = refused("invalid_inf.csv", Some(4));
    assert!(
        matches!(&e, PointsError::NonFinite { column, .. } if column == "x"),
        "{e}"
    );
    let (e, msg) = refused("invalid_overflow.xyz", Some(3));
    assert!(matches!(&e, PointsError::NonFinite { .. }), "{e}");
    assert!(msg.contains("1e400"), "{msg}");
}

#[test]
fn missing_column_and_bad_header() {
    let (e, msg) = refused("invalid_missing.csv", Some(5));
    assert!(
        matches!(&e, PointsError::MissingColumn { column, found: 2, .. } if column == "z"),
        "{e}"
    );
    assert!(msg.contains("missing z value"), "{msg}");
    let (e, msg) = refused("invalid_header.csv", Some(2));
    assert!(matches!(&e, PointsError::BadHeader { .. }), "{e}");
    assert!(msg.contains("no column named z"), "{msg}");
    let e = parse_points("x,y,z,X\n1,2,3,4\n", "f.csv", PointFormat::Csv).unwrap_err();
    assert!(e.to_string().contains("column x appears twice"), "{e}");
    let (e, _) = refused("invalid_section.csv", Some(4));
    assert!(
        matches!(&e, PointsError::NotAnInteger { text, .. } if text == "1.5"),
        "{e}"
    );
}

#[test]
fn too_few_distinct_points_names_the_repeated_lines() {
    let (e, msg) = refused("invalid_duplicates.xyz", None);
    assert!(
        matches!(
            e,
            PointsError::TooFewPoints {
                needed: 2,
                got: 4,
                distinct: 1,
                repeat: Some((3, 2)),
                ..
            }
        ),
        "{e}"
    );
    assert!(
        msg.contains("4 point(s) but only 1 distinct (line 3 repeats line 2)"),
        "{msg}"
    );
    // Enough to read, too few for a quadratic: the caller asks, naming what needs them.
    let set = read("two_distinct.csv").unwrap();
    let e = set
        .require_distinct(3, "a degree-2 polynomial")
        .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.ends_with("two_distinct.csv: 5 point(s) but only 2 distinct (line 6 repeats line 4); a degree-2 polynomial needs at least 3 distinct points"),
        "{msg}"
    );
    // The fit itself refuses too, with counts.
    let e = fit_polynomial(&set.points, 2, None).unwrap_err();
    assert!(
        e.to_string().contains("got 5 point(s) of which 2 distinct"),
        "{e}"
    );
    // Too few points at all: the last point's line is named.
    let e = parse_points("x,y,z\n0,0,0\n", "one.csv", PointFormat::Auto).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("one.csv: 1 point(s) (the last on line 2)"),
        "{e}"
    );
    let e = parse_points("# only a comment\n\n", "empty.xyz", PointFormat::Auto).unwrap_err();
    assert!(matches!(e, PointsError::TooFewPoints { got: 0, .. }), "{e}");
}

#[test]
fn unreadable_file_names_the_path() {
    let missing = data("no_such_file.csv");
    let e = read_points(&missing).unwrap_err();
    assert!(matches!(e, PointsError::Io { .. }));
    assert!(
        e.to_string()
            .starts_with(&format!("cannot read point file {}", missing.display())),
        "{e}"
    );
    // A directory is unreadable as a file, too.
    assert!(matches!(
        read_points(&data("")),
        Err(PointsError::Io { .. })
    ));
}

#[test]
fn invalid_utf8_is_refused_as_not_a_number() {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("latin1.xyz");
    std::fs::write(&path, b"0 0 0\n1 \xe9 0\n").unwrap();
    let e = read_points(&path).unwrap_err();
    assert!(matches!(e, PointsError::NotANumber { line: 2, .. }), "{e}");
}

/// Writes n points on a helix as whitespace or CSV text.
fn write_points(path: &Path, n: usize, csv: bool) {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    if csv {
        writeln!(w, "x,y,z,section").unwrap();
    }
    for i in 0..n {
        let t = i as f64 * 1e-3;
        let (x, y, z) = (100.0 * t.cos(), 100.0 * t.sin(), 0.5 * i as f64);
        if csv {
            writeln!(w, "{x},{y},{z},{}", i / 1000).unwrap();
        } else {
            writeln!(w, "{x} {y} {z}").unwrap();
        }
    }
}

#[test]
fn two_hundred_thousand_points_stream_in_linear_time() {
    let n = 200_000;
    for csv in [false, true] {
        let path =
            Path::new(env!("CARGO_TARGET_TMPDIR")).join(if csv { "big.csv" } else { "big.xyz" });
        write_points(&path, n, csv);
        let start = std::time::Instant::now();
        let set = read_points(&path).unwrap();
        let elapsed = start.elapsed();
        assert_eq!(set.len(), n);
        assert_eq!(set.points[n - 1].z, 0.5 * (n - 1) as f64);
        assert_eq!(set.lines[n - 1], if csv { n + 1 } else { n });
        assert_eq!(set.sections.as_ref().map(|s| s[n - 1]), csv.then_some(199));
        println!(
            "{n} points ({}): {elapsed:?}",
            if csv { "csv" } else { "xyz" }
        );
    }
}

/// Timing for the 5 million points, in release:
/// `cargo test --release --test points -- --ignored --nocapture five_million`.
#[test]
#[ignore]
fn five_million_points() {
    let n = 5_000_000;
    for csv in [false, true] {
        let path =
            Path::new(env!("CARGO_TARGET_TMPDIR")).join(if csv { "huge.csv" } else { "huge.xyz" });
        write_points(&path, n, csv);
        let start = std::time::Instant::now();
        let set = read_points(&path).unwrap();
        let read = start.elapsed();
        assert_eq!(set.len(), n);
        let start = std::time::Instant::now();
        let fit = fit_polynomial(&set.points, 2, None).unwrap();
        let fitted = start.elapsed();
        println!(
            "{n} points ({}, {} MB): read {read:?}, quadratic fit {fitted:?} (rms {:.3} mm)",
            if csv { "csv" } else { "xyz" },
            std::fs::metadata(&path).unwrap().len() / 1_000_000,
            fit.fit_report().rms_mm
        );
        std::fs::remove_file(&path).unwrap();
    }
}

proptest! {
    #![proptest_config(common::proptest_config(512))]

    /// parse_points never panics: arbitrary text, and text built from the characters that
    /// matter (digits, separators, quotes, comments, names, NaN, line ends, a BOM).
    #[test]
    fn parse_never_panics(
        any_text in ".{0,200}",
        tokens in prop::collection::vec(prop::sample::select(vec![
            "1", "-2.5", "1e400", "nan", "inf", ",", ";", " ", "\t", "\n", "\r\n", "#", "\"",
            "x", "y", "z", "section", "X (mm)", "\u{feff}", "é", "", "3.0", "0",
        ]), 0..60),
    ) {
        let built: String = tokens.concat();
        for text in [any_text.as_str(), built.as_str()] {
            for format in [PointFormat::Auto, PointFormat::Csv, PointFormat::Whitespace] {
                if let Ok(set) = parse_points(text, "<memory>", format) {
                    prop_assert!(set.len() >= 2);
                    prop_assert_eq!(set.len(), set.lines.len());
                    prop_assert!(set.points.iter().all(|p| p.iter().all(|c| c.is_finite())));
                }
            }
        }
    }

    /// Points written with full precision read back exactly, in both formats.
    #[test]
    fn round_trip(pts in prop::collection::vec((-1e4..1e4f64, -1e4..1e4f64, -1e4..1e4f64), 2..40)) {
        prop_assume!(pts.iter().any(|p| *p != pts[0]));
        let ws: String = pts.iter().map(|(x, y, z)| format!("{x} {y} {z}\n")).collect();
        let csv = format!("x,y,z\n{}", pts.iter().map(|(x, y, z)| format!("{x},{y},{z}\n")).collect::<String>());
        for (text, format) in [(ws, PointFormat::Whitespace), (csv, PointFormat::Auto)] {
            let set = parse_points(&text, "<memory>", format).unwrap();
            let back: Vec<_> = set.points.iter().map(|p| (p.x, p.y, p.z)).collect();
            prop_assert_eq!(&back, &pts);
        }
    }
}
