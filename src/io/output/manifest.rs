//! The folder's manifest, [`MANIFEST`]: what lieplan wrote there, and the temporary files it
//! is writing. A text file: two comment lines, then one line a file, the name last:
//!
//! ```text
//! file<TAB><size><TAB>xxh3-128:<32 hex digits><TAB><relative name>
//! inode<TAB><device><TAB><inode><TAB><relative name>
//! temp<TAB><pid><TAB><relative name>
//! <relative name>
//! ```
//!
//! A `file` line is a file lieplan wrote, with the size and the XXH3-128 digest of the bytes it
//! wrote; the `inode` line after it says where: the device and inode of the file lieplan
//! created (a byte-identical copy has the digest, never the inode). A `temp` line is a
//! temporary file that process `<pid>` is writing, recorded before it was created. A name
//! alone is a file of an older lieplan, which recorded no digest: it may be replaced by a file
//! of the same name, and is never removed; nor is a `file` line without its `inode` line (a
//! lieplan before inodes were recorded).
//!
//! The `inode` lines are lines of their own so that the `file` lines read as before: a reader
//! that knows no `inode` line (the lieplan before) ignores them, as it ignores any line it
//! cannot parse, and keeps reading the files with their digests.
//!
//! The manifest is read back, so it is untrusted: a name is taken only if it is a plain
//! relative path inside the folder (no `..`, no `.`, not absolute, not the manifest itself,
//! no control character), a temp only if its file name has the shape of lieplan's temporary
//! names; anything else is ignored, and left out when lieplan writes the manifest again.

use std::collections::BTreeMap;
use std::path::{Component, Path};

use rustix::fs::Stat;

use super::pending::Digest;

/// The file in an output folder that lists what lieplan wrote there.
pub const MANIFEST: &str = ".lieplan-files";

/// The manifest's first lines.
const HEADER: &str = "# files written by lieplan in this folder; lieplan replaces only these\n\
    # file<TAB>size<TAB>xxh3-128:hex<TAB>name and inode<TAB>device<TAB>inode<TAB>name: removed when \
    stale only while it is that file with that content; temp<TAB>pid<TAB>name: a temporary file; \
    a name alone, or a file line without its inode line: an older lieplan's, never removed\n";

/// The most of a manifest that is read (a manifest of lieplan's is a few kB).
pub(super) const MAX_BYTES: u64 = 16 << 20;

/// The device and inode of a file: which file it is, not what it holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct FileId {
    pub(super) dev: u64,
    pub(super) ino: u64,
}

impl FileId {
    /// The file `st` describes.
    #[allow(clippy::unnecessary_cast)] // u64 on Linux, other widths elsewhere
    pub(super) fn of(st: &Stat) -> FileId {
        FileId {
            dev: st.st_dev as u64,
            ino: st.st_ino as u64,
        }
    }
}

/// How a file is listed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Listed {
    /// Written by lieplan, with the digest of what it wrote and the file it wrote it to
    /// (`None`: listed by a lieplan that recorded no inode).
    Written(Digest, Option<FileId>),
    /// Listed by an older lieplan, without a digest.
    Older,
}

/// The manifest, parsed.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(super) struct Manifest {
    /// Files by relative name.
    pub(super) files: BTreeMap<String, Listed>,
    /// Temporary files (relative name, the pid of the process writing it), in the order
    /// they were recorded.
    pub(super) temps: Vec<(String, u32)>,
}

/// Whether `rel` is a plain relative path inside the folder: normal components only, valid
/// as a manifest line (no control character), and not the manifest.
pub(super) fn plain(rel: &str) -> bool {
    !rel.is_empty()
        && rel != MANIFEST
        && !rel.chars().any(char::is_control)
        && !rel.ends_with('/')
        && Path::new(rel)
            .components()
            .all(|c| matches!(c, Component::Normal(_)))
}

/// The prefix and suffix of lieplan's temporary names: `.lieplan-<32 hex digits>-<name>.tmp`.
pub(super) const TEMP_PREFIX: &str = ".lieplan-";
pub(super) const TEMP_SUFFIX: &str = ".tmp";

/// Whether a file name has the shape of lieplan's temporary names, with their 128 random bits.
pub(super) fn temp_shaped(file_name: &str) -> bool {
    let Some(rest) = file_name.strip_prefix(TEMP_PREFIX) else {
        return false;
    };
    let Some(token) = rest.get(..32) else {
        return false;
    };
    token
        .bytes()
        .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
        && rest.get(32..33) == Some("-")
        && rest.len() > 33 + TEMP_SUFFIX.len()
        && rest.ends_with(TEMP_SUFFIX)
}

/// The manifest's bytes in `root`, at most [`MAX_BYTES`] of them (the caller has checked that
/// a regular file stands at its name).
pub(super) fn read_bytes(root: &super::dir::Dir) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let mut bytes = Vec::new();
    root.open_file(MANIFEST)?
        .take(MAX_BYTES)
        .read_to_end(&mut bytes)?;
    Ok(bytes)
}

impl Manifest {
    /// Parses a manifest's text; what does not parse is ignored.
    pub(super) fn parse(text: &str) -> Manifest {
        let mut m = Manifest::default();
        let mut ids: BTreeMap<String, FileId> = BTreeMap::new();
        for line in text.lines() {
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if !line.contains('\t') {
                if plain(line) {
                    m.files.entry(line.to_string()).or_insert(Listed::Older);
                }
                continue;
            }
            let fields: Vec<&str> = line.splitn(4, '\t').collect();
            match fields.as_slice() {
                ["file", size, hash, name] if plain(name) => {
                    let (Ok(size), Some(xxh3)) = (size.parse::<u64>(), Digest::parse_hex(hash))
                    else {
                        continue;
                    };
                    let listed = Listed::Written(Digest { size, xxh3 }, None);
                    m.files.entry(name.to_string()).or_insert(listed);
                }
                ["inode", dev, ino, name] if plain(name) => {
                    if let (Ok(dev), Ok(ino)) = (dev.parse::<u64>(), ino.parse::<u64>()) {
                        ids.entry(name.to_string()).or_insert(FileId { dev, ino });
                    }
                }
                ["temp", pid, rest @ ..] => {
                    let name = rest.join("\t");
                    let shaped = Path::new(&name)
                        .file_name()
                        .and_then(|f| f.to_str())
                        .is_some_and(temp_shaped);
                    if let (Ok(pid), true, true) = (pid.parse::<u32>(), plain(&name), shaped) {
                        if !m.temps.iter().any(|(n, _)| n == &name) {
                            m.temps.push((name, pid));
                        }
                    }
                }
                _ => {}
            }
        }
        // an inode line belongs to the file line of its name, wherever it stands
        for (name, listed) in &mut m.files {
            if let Listed::Written(_, at) = listed {
                *at = ids.get(name).copied();
            }
        }
        m
    }

    /// Parses a manifest's bytes (`None`: no manifest, an empty one).
    pub(super) fn of_bytes(bytes: Option<&[u8]>) -> Manifest {
        bytes
            .map(|b| Manifest::parse(&String::from_utf8_lossy(b)))
            .unwrap_or_default()
    }

    /// The manifest's text.
    pub(super) fn render(&self) -> String {
        let mut text = String::from(HEADER);
        for (name, listed) in &self.files {
            match listed {
                Listed::Written(d, at) => {
                    text.push_str(&format!("file\t{}\t{}\t{name}\n", d.size, d.hex()));
                    if let Some(FileId { dev, ino }) = at {
                        text.push_str(&format!("inode\t{dev}\t{ino}\t{name}\n"));
                    }
                }
                Listed::Older => {
                    text.push_str(name);
                    text.push('\n');
                }
            }
        }
        for (name, pid) in &self.temps {
            text.push_str(&format!("temp\t{pid}\t{name}\n"));
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn digest(size: u64, byte: u8) -> Digest {
        Digest {
            size,
            xxh3: u128::from_le_bytes([byte; 16]),
        }
    }

    #[test]
    fn a_manifest_reads_back_as_written() {
        let mut m = Manifest::default();
        let at = Some(FileId {
            dev: 2049,
            ino: u64::MAX,
        });
        m.files.insert(
            "trajectory.csv".into(),
            Listed::Written(digest(12, 0xab), at),
        );
        m.files
            .insert("joints.csv".into(), Listed::Written(digest(7, 0xcd), None));
        m.files.insert("figures/path.svg".into(), Listed::Older);
        let temp = format!("figures/.lieplan-{}-raster.svg.tmp", "0f".repeat(16));
        m.temps.push((temp, 4242));
        let text = m.render();
        assert!(text.starts_with("# "), "{text}");
        assert_eq!(Manifest::parse(&text), m);
    }

    #[test]
    fn inode_lines_belong_to_their_file_line_and_nothing_else() {
        let hash = format!("xxh3-128:{}", "11".repeat(16));
        let text = [
            "inode\t5\t6\ta.csv".to_string(), // before its file line: still its own
            format!("file\t3\t{hash}\ta.csv"),
            "inode\t7\t8\ta.csv".to_string(), // a second one: the first stands
            format!("file\t3\t{hash}\tb.csv"), // no inode line: a lieplan before inodes
            "inode\t1\t2\tc.csv".to_string(), // no file line: nothing listed
            "inode\tx\t2\tb.csv".to_string(),
            "inode\t1\t-2\tb.csv".to_string(),
            "inode\t1\t2\t../b.csv".to_string(),
            "c.csv".to_string(), // an older name: an inode does not make it lieplan's
        ]
        .join("\n");
        let m = Manifest::parse(&text);
        let d = Digest {
            size: 3,
            xxh3: u128::from_le_bytes([0x11; 16]),
        };
        let id = FileId { dev: 5, ino: 6 };
        assert_eq!(m.files["a.csv"], Listed::Written(d, Some(id)));
        assert_eq!(m.files["b.csv"], Listed::Written(d, None));
        assert_eq!(m.files["c.csv"], Listed::Older);
        assert_eq!(m.files.len(), 3);
    }

    /// A file's `file` line is as the lieplan before inodes wrote it, and its inode a line of
    /// its own, which that lieplan ignores (a line of an unknown kind): it reads a new
    /// manifest's files with their digests.
    #[test]
    fn the_file_line_is_as_before_and_the_inode_a_line_of_its_own() {
        let mut m = Manifest::default();
        let d = digest(4, 0x22);
        let at = Some(FileId { dev: 1, ino: 2 });
        m.files.insert("a.csv".into(), Listed::Written(d, at));
        let text = m.render();
        let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
        let file = format!("file\t4\t{}\ta.csv", d.hex());
        assert_eq!(lines, [file.as_str(), "inode\t1\t2\ta.csv"]);
    }

    #[test]
    fn an_older_manifest_of_names_reads_as_older_entries() {
        let m = Manifest::parse("# files written by lieplan\njoints.csv\nfigures/path.svg\n");
        assert_eq!(m.files.len(), 2);
        assert!(m.files.values().all(|l| *l == Listed::Older));
    }

    #[test]
    fn what_does_not_parse_or_leaves_the_folder_is_ignored() {
        let hash = format!("xxh3-128:{}", "00".repeat(16));
        let token = "a".repeat(32);
        let text = [
            "../outside.txt".to_string(),
            "/etc/passwd".to_string(),
            "./a.csv".to_string(),
            "a/../b.csv".to_string(),
            ".lieplan-files".to_string(),
            format!("file\tx\t{hash}\tbad-size.csv"),
            "file\t3\txxh3-128:00\tshort-hash.csv".to_string(),
            format!("file\t3\tmd5:{}\tother-hash.csv", "00".repeat(16)),
            format!("file\t3\t{hash}\t../up.csv"),
            "temp\t12\tnotes.txt".to_string(),
            "temp\t12\t.lieplan-999999-mydata.tmp".to_string(),
            format!("temp\tpid\t.lieplan-{token}-x.tmp"),
            format!("temp\t12\t../.lieplan-{token}-x.tmp"),
            format!("temp\t12\t.lieplan-{}-x.tmp", "A".repeat(32)),
            format!("what\t12\t.lieplan-{token}-x.tmp"),
            "inode\t1\t2\tlonely.csv".to_string(),
        ]
        .join("\n");
        let m = Manifest::parse(&text);
        assert_eq!(m, Manifest::default(), "{m:?}");
    }

    #[test]
    fn only_lieplans_temporary_names_are_temp_shaped() {
        let token = "0123456789abcdef".repeat(2);
        assert!(temp_shaped(&format!(".lieplan-{token}-summary.json.tmp")));
        for name in [
            ".lieplan-999999-mydata.tmp".to_string(),
            format!(".lieplan-{token}-.tmp"),
            format!(".lieplan-{token}summary.json.tmp"),
            format!(".lieplan-{token}-summary.json"),
            format!("lieplan-{token}-summary.json.tmp"),
        ] {
            assert!(!temp_shaped(&name), "{name}");
        }
    }
}
