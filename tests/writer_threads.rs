//! `Plan::write` without writer threads (`WriteOptions::writer_threads = false`, what parallel lines
//! use): the same bytes as with them, and a write error reported as such.

use std::fs;
use std::path::Path;

use lieplan::testing::output::OutputDir;
use lieplan::{testing::demo, FileNames, Plan, WriteError, WriteOptions};

mod common;
use common::{scratch, tmpfs_or_skip, Scratch};

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            let bytes = common::manifest::comparable(&name, &fs::read(e.path()).unwrap());
            (name, bytes)
        })
        .collect();
    v.sort();
    v
}

/// The demo (3 methods, the robot, 4 CSVs and the summary) written both ways: every file
/// byte-identical, so the inline lanes format the same rows in the same order.
#[test]
fn inline_writing_gives_the_same_bytes_as_writer_threads() {
    let plan = Plan::new(&demo::plan_config()).unwrap();
    let dir = scratch("same", Scratch::Empty);
    let mut outputs = Vec::new();
    for threads in [true, false] {
        let folder = dir.join(threads.to_string());
        let options = WriteOptions {
            report: false,
            file_names: FileNames::EveryMethod,
            writer_threads: threads,
            ..WriteOptions::default()
        };
        plan.write(&folder, &options).unwrap();
        outputs.push(files(&folder));
    }
    let names: Vec<_> = outputs[0].iter().map(|(n, _)| n.as_str()).collect();
    assert!(
        names.contains(&"joints.csv") && names.len() >= 5,
        "{names:?}"
    );
    assert!(outputs[0] == outputs[1], "the two ways differ");
    fs::remove_dir_all(&dir).unwrap();
}

/// A full disk while writing inline: the error names the file and the cause (not "writer
/// stopped"). Needs `mount -t tmpfs` (root); fails otherwise unless LIEPLAN_SKIP_TMPFS=1.
#[test]
fn an_inline_write_error_is_reported_with_its_file() {
    let dir = scratch("full", Scratch::Empty);
    let Some(tmpfs) = tmpfs_or_skip(
        "an_inline_write_error_is_reported_with_its_file",
        &dir.join("disk"),
        1,
    ) else {
        return;
    };
    let disk = tmpfs.path().to_path_buf();
    let plan = Plan::new(&demo::plan_config()).unwrap();
    let options = WriteOptions {
        report: false,
        file_names: FileNames::EveryMethod,
        writer_threads: false,
        ..WriteOptions::default()
    };
    let mut out = OutputDir::new(&disk.join("out")).unwrap();
    // the demo's 20 MB of CSV cannot fit in 1 MiB
    let result = plan.write_into(&mut out, &options);
    drop(out);
    drop(tmpfs);
    let e: WriteError = match result {
        Ok(_) => panic!("20 MB fitted in 1 MiB"),
        Err(e) => e,
    };
    let text = e.to_string();
    assert!(
        text.contains("No space left on device") && text.contains(".lieplan-"),
        "{text}"
    );
    fs::remove_dir_all(&dir).unwrap();
}
