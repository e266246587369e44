//! Temporary names no one can guess, and small files (the manifest) written whole: a
//! temporary file of their own, registered for the signal handler, renamed over the name.

use std::io::Write;
use std::sync::Arc;

use super::dir::Dir;
use super::manifest::{self, MANIFEST};
use super::signals::Registry;

/// 128 random bits in hex, for a temporary name no one can guess.
fn token() -> std::io::Result<String> {
    use std::fmt::Write as _;
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes).map_err(|e| std::io::Error::other(e.to_string()))?;
    let mut s = String::with_capacity(32);
    for b in bytes {
        let _ = write!(s, "{b:02x}");
    }
    Ok(s)
}

/// `.lieplan-<32 hex>-<name>.tmp`.
pub(super) fn temp_name(name: &str) -> std::io::Result<String> {
    Ok(format!(
        "{}{}-{name}{}",
        manifest::TEMP_PREFIX,
        token()?,
        manifest::TEMP_SUFFIX
    ))
}

/// How many random names to try when one is taken (only a file planted at a name no one could
/// guess takes one).
pub(super) const NAME_TRIES: usize = 8;

/// Writes `bytes` to `name` in `dir` atomically (a temporary file of its own, registered for
/// the signal handler, renamed over `name`), with the registry already locked.
pub(super) fn write_locked(
    reg: &mut Registry,
    dir: &Arc<Dir>,
    name: &str,
    bytes: &[u8],
    sync: bool,
) -> std::io::Result<()> {
    for _ in 0..NAME_TRIES {
        let temp = temp_name(name)?;
        let mut file = match dir.create_new(&temp) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        };
        let ticket = reg.temp(dir, &temp);
        let written = file
            .write_all(bytes)
            .and_then(|()| if sync { file.sync_all() } else { Ok(()) })
            .and_then(|()| dir.rename(&temp, name));
        if written.is_err() {
            let _ = dir.remove_file(&temp);
        }
        reg.done(ticket);
        return written;
    }
    Err(std::io::Error::other("no free temporary name"))
}

/// Puts the manifest back as it was before the run: its bytes, or none.
pub(super) fn restore_manifest(reg: &mut Registry, root: &Arc<Dir>, earlier: &Option<Vec<u8>>) {
    let _ = match earlier {
        Some(bytes) => write_locked(reg, root, MANIFEST, bytes, false),
        None => root.remove_file(MANIFEST),
    };
}
