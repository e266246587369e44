//! The point-file parser on arbitrary bytes, in every format: it must never panic, and what it
//! accepts must be a usable point set (finite points, 1-based increasing lines, at least two
//! distinct points, one section per point when the file has a section column).
#![no_main]

use libfuzzer_sys::fuzz_target;
use lieplan::testing::points::{parse_points, parse_reader, PointFormat, PointSet, MIN_POINTS};

fn check(set: &PointSet) {
    assert!(set.points.len() >= MIN_POINTS);
    assert_eq!(set.points.len(), set.lines.len());
    assert!(set.points.iter().all(|p| p.iter().all(|v| v.is_finite())));
    assert!(set.lines.windows(2).all(|w| w[0] < w[1]), "lines increase");
    assert!(
        set.lines.first().is_some_and(|&l| l >= 1),
        "lines are 1-based"
    );
    if let Some(sections) = &set.sections {
        assert_eq!(sections.len(), set.points.len());
    }
    assert!(set.require_distinct(MIN_POINTS, "any curve").is_ok());
}

fuzz_target!(|data: &[u8]| {
    for format in [PointFormat::Auto, PointFormat::Csv, PointFormat::Whitespace] {
        // bytes as a file delivers them (invalid UTF-8 included)
        if let Ok(set) = parse_reader(data, "<fuzz>", format) {
            check(&set);
        }
        if let Ok(text) = std::str::from_utf8(data) {
            let from_text = parse_points(text, "<fuzz>", format);
            let from_bytes = parse_reader(data, "<fuzz>", format);
            // the two entries are one parser: same verdict, same points
            match (&from_text, &from_bytes) {
                (Ok(a), Ok(b)) => assert_eq!(a, b),
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                _ => panic!("parse_points and parse_reader disagree"),
            }
            if let Err(e) = from_text {
                // every refusal names the source
                assert!(e.to_string().contains("<fuzz>"), "{e}");
            }
        }
    }
});
