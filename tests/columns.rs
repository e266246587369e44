//! The column lists of README.md and docs/*.md are the library's tables
//! (`lieplan::testing::tick::columns`), so that the documentation cannot drift from the files: each
//! header line quoted exactly, each abbreviated list (`r11..r33`, `q1..q6`) once expanded, and
//! the first cells of each column table, with the unit of every column named in its row.

use std::fs;
use std::path::Path;

use lieplan::testing::tick::columns::{
    Column, Table, JOINTS, SCAN, SCAN_JOINTS, TRAJECTORY, TRIGGERS,
};

fn doc(path: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The text of `text` after the first `anchor`.
fn after<'a>(text: &'a str, anchor: &str, file: &str) -> &'a str {
    let i = text
        .find(anchor)
        .unwrap_or_else(|| panic!("{file} no longer says {anchor:?}"));
    &text[i + anchor.len()..]
}

/// The first span in backticks of `text`.
fn first_quoted(text: &str) -> &str {
    let start = text.find('`').expect("a quoted span") + 1;
    let len = text[start..].find('`').expect("a closing backtick");
    &text[start..start + len]
}

/// Every span in backticks of `text`.
fn quoted(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

/// The names a comma list of the docs stands for, `a..b` spelled out from `columns`.
fn expand(list: &str, columns: &[Column]) -> Vec<&'static str> {
    let index = |name: &str| {
        columns
            .iter()
            .position(|c| c.name == name)
            .unwrap_or_else(|| panic!("the docs name a column {name:?} the tables do not have"))
    };
    let mut names = Vec::new();
    for part in list.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        match part.split_once("..") {
            Some((a, b)) => names.extend(columns[index(a)..=index(b)].iter().map(|c| c.name)),
            None => names.push(columns[index(part)].name),
        }
    }
    names
}

fn names(tables: &[Table]) -> Vec<&'static str> {
    tables.iter().flat_map(|t| t.names()).collect()
}

/// The column table (`| column | meaning |`) that follows `anchor`: the names of its first
/// cells, expanded, in order; and every column's unit is named in its row.
fn check_column_table(text: &str, anchor: &str, file: &str, tables: &[Table]) {
    let columns: Vec<Column> = tables
        .iter()
        .flat_map(|t| t.columns.iter().copied())
        .collect();
    let body = after(after(text, anchor, file), "| --- | --- |\n", file);
    let mut listed = Vec::new();
    for row in body.lines().take_while(|l| l.starts_with('|')) {
        let mut cells = row.trim_matches('|').splitn(2, '|');
        let (first, meaning) = (cells.next().unwrap_or(""), cells.next().unwrap_or(""));
        let row_names: Vec<&str> = quoted(first)
            .iter()
            .flat_map(|list| expand(list, &columns))
            .collect();
        for name in &row_names {
            let unit = columns.iter().find(|c| c.name == *name).map(|c| c.unit);
            if let Some(unit) = unit.filter(|u| !u.is_empty()) {
                assert!(
                    meaning.contains(unit),
                    "{file}: the row of `{name}` does not give its unit {unit}: {row}"
                );
            }
        }
        listed.extend(row_names);
    }
    assert_eq!(
        listed,
        names(tables),
        "{file}: the column table after {anchor:?}"
    );
}

#[test]
fn the_readme_lists_the_trajectory_columns() {
    let (text, file) = (doc("README.md"), "README.md");
    let section = after(&text, "## Trajectory CSV\nHeader, exactly:\n", file);
    assert_eq!(first_quoted(section), TRAJECTORY.header, "{file}");
    check_column_table(&text, "## Trajectory CSV", file, &[TRAJECTORY]);
}

#[test]
fn the_readme_lists_the_joint_columns() {
    let (text, file) = (doc("README.md"), "README.md");
    let line = after(&text, "`joints.csv`, one row per tick:\n", file);
    assert_eq!(first_quoted(line), JOINTS.header, "{file}");
}

#[test]
fn the_readme_lists_the_scan_columns() {
    let (text, file) = (doc("README.md"), "README.md");
    let rest = after(&text, "It writes `scan.csv`\n", file);
    let spans = quoted(rest);
    assert_eq!(expand(spans[0], SCAN.columns), names(&[SCAN]), "{file}");
    assert!(rest.contains(&format!("then `{}` with a robot", spans[1])));
    assert_eq!(
        expand(spans[1], SCAN_JOINTS.columns),
        names(&[SCAN_JOINTS]),
        "{file}"
    );
}

#[test]
fn docs_scan_md_lists_the_scan_columns() {
    let (text, file) = (doc("docs/scan.md"), "docs/scan.md");
    let anchor = "Header, exactly (`SCAN_HEADER`, then `SCAN_JOINT_COLUMNS` with a robot):\n";
    let header = first_quoted(after(&text, anchor, file));
    assert_eq!(
        header,
        format!("{}[{}]", SCAN.header, SCAN_JOINTS.appended),
        "{file}"
    );
    check_column_table(&text, anchor, file, &[SCAN, SCAN_JOINTS]);
}

#[test]
fn docs_cscan_md_lists_the_trigger_columns() {
    let (text, file) = (doc("docs/cscan.md"), "docs/cscan.md");
    let line = after(&text, "One row per pulse, header exactly\n", file);
    assert_eq!(first_quoted(line), TRIGGERS.header, "{file}");
}
