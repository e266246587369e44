//! The output folder's manifest, `.lieplan-files` (src/io/output/manifest.rs): after its
//! comment lines, `file<TAB>size<TAB>xxh3-128:hex<TAB>name` (each followed by
//! `inode<TAB>device<TAB>inode<TAB>name`), `temp<TAB>pid<TAB>name`, or an older lieplan's name
//! alone.

use std::fs;
use std::path::Path;

/// The manifest's lines after its comments, `None` if there is no manifest.
pub fn lines(dir: &Path) -> Option<Vec<String>> {
    let text = fs::read_to_string(dir.join(".lieplan-files")).ok()?;
    Some(
        text.lines()
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .map(str::to_string)
            .collect(),
    )
}

/// The names of the files the manifest lists (with a digest, or an older lieplan's).
pub fn files(dir: &Path) -> Vec<String> {
    lines(dir)
        .unwrap_or_default()
        .iter()
        .filter_map(|l| match l.split('\t').collect::<Vec<_>>().as_slice() {
            ["file", _, _, name] => Some(name.to_string()),
            [name] => Some(name.to_string()),
            _ => None,
        })
        .collect()
}

/// The temporary files the manifest records.
pub fn temps(dir: &Path) -> Vec<String> {
    lines(dir)
        .unwrap_or_default()
        .iter()
        .filter_map(|l| match l.split('\t').collect::<Vec<_>>().as_slice() {
            ["temp", _, name] => Some(name.to_string()),
            _ => None,
        })
        .collect()
}

/// A file's bytes as two folders written alike share them: the manifest's `inode` lines with
/// their device and inode put as `-` (each folder's files have inodes of their own); any other
/// file as it is.
pub fn comparable(name: impl AsRef<Path>, bytes: &[u8]) -> Vec<u8> {
    if name.as_ref().file_name() != Some(".lieplan-files".as_ref()) {
        return bytes.to_vec();
    }
    let text = String::from_utf8_lossy(bytes);
    let mut out = String::new();
    for line in text.split_inclusive('\n') {
        match line.splitn(4, '\t').collect::<Vec<_>>().as_slice() {
            ["inode", _, _, name] => out.push_str(&format!("inode\t-\t-\t{name}")),
            _ => out.push_str(line),
        }
    }
    out.into_bytes()
}

/// Replaces the run's file `name` in `dir` by `new`, and its `file` line to match (size and
/// XXH3-128): the folder stays one whole run, with only what was changed wrong.
pub fn rewrite(dir: &Path, name: &str, new: &[u8]) {
    fs::write(dir.join(name), new).expect("the file written");
    let mut hasher = twox_hash::XxHash3_128::new();
    hasher.write(new);
    let line = format!(
        "file\t{}\txxh3-128:{:032x}\t{name}",
        new.len(),
        hasher.finish_128()
    );
    let path = dir.join(".lieplan-files");
    let text = fs::read_to_string(&path).expect("the manifest");
    let tail = format!("\t{name}");
    let edited: String = text
        .lines()
        .map(|l| {
            if l.starts_with("file\t") && l.ends_with(&tail) {
                format!("{line}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    fs::write(&path, edited).expect("the manifest written");
}
