//! The library's layers (docs/architecture.md, "Layers"): every `crate::` path in library code
//! names a module of the same layer or one below. Unit tests (`#[cfg(test)]` to the end of a
//! file, or a `tests.rs` of a module) may borrow from above; comments and doc comments are not
//! code. A new top-level module must be given its layer here, or this test fails.

use std::fs;
use std::path::{Path, PathBuf};

/// The top-level modules of `src/`, bottom first, as docs/architecture.md lists them.
const LAYERS: &[&[&str]] = &[
    &["tol", "so3", "exact"],
    &["profile", "orientation", "path"],
    &["analysis", "robot"],
    &["tick"],
    &["io"],
    &["planner"],
    &["scan"],
    &["report"],
    &["write"],
    &["demo"],
    &["error"],
];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).expect("src/ is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Every `crate::name` in `code`, in order.
fn crate_paths(code: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let before = rest[..i].chars().last();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // e.g. `mycrate::`
        }
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if !name.is_empty() {
            found.push(name);
        }
        // `use crate::{a, b}` names several
        if rest.starts_with('{') {
            let group = &rest[1..rest.find('}').unwrap_or(rest.len())];
            for part in group.split(',') {
                let n: String = part
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !n.is_empty() {
                    found.push(n);
                }
            }
        }
    }
    found
}

/// The library code of a file: up to its `#[cfg(test)]`, without comments.
fn library_code(text: &str) -> String {
    let code = match text.find("#[cfg(test)]") {
        Some(i) => &text[..i],
        None => text,
    };
    code.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn no_library_module_imports_from_a_layer_above_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut checked = 0;
    let mut upward = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&src).expect("under src/");
        let top = rel
            .components()
            .next()
            .and_then(|c| c.as_os_str().to_str())
            .expect("a file name");
        let top = top.trim_end_matches(".rs");
        if top == "bin" || top == "lib" || rel.ends_with("tests.rs") {
            continue;
        }
        let own = layer(top).unwrap_or_else(|| panic!("src/{top}: no layer in LAYERS"));
        let text = fs::read_to_string(file).expect("a source file");
        for name in crate_paths(&library_code(&text)) {
            let Some(theirs) = layer(&name) else {
                continue; // a re-export of the crate root (crate::Plan, crate::Error, ...)
            };
            checked += 1;
            if theirs > own {
                upward.push(format!("src/{}: crate::{name}", rel.display()));
            }
        }
    }
    // the scan alone names the planner, io and the robot a few dozen times
    assert!(checked > 300, "only {checked} crate:: paths found");
    assert!(
        upward.is_empty(),
        "imports from a layer above:\n{}",
        upward.join("\n")
    );
}

#[test]
fn the_checker_sees_grouped_and_nested_paths() {
    let code =
        "use crate::{so3, report::X};\nlet a = crate::write::f(); // crate::demo\nmycrate::io";
    assert_eq!(
        crate_paths(&library_code(code)),
        vec!["so3", "report", "write"]
    );
}
