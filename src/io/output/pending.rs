//! A file being written: its buffer, and the digest of every byte that reaches the file,
//! computed as it is written (the manifest records it, so that a later run can tell the file
//! is still the one lieplan wrote, without a second read of what may be gigabytes).

use std::fs::File;
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use twox_hash::XxHash3_128;

use super::{io_err, OutputError};

/// The size and XXH3-128 of a file's content. XXH3, not a cryptographic hash: the digest
/// guards against removing a file the user changed, and a change matches by accident with
/// odds of 2⁻¹²⁸. Resistance to a crafted collision buys nothing here: to make lieplan remove
/// a file by one, the manifest must be written, and whoever can write it can remove the file
/// anyway. XXH3 hashes at memory speed; SHA-256 (with the CPU's SHA instructions) added 15-20 %
/// to the CPU time of a write-bound run, XXH3 nothing measurable (docs/hardening.md, section 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Digest {
    /// Bytes.
    pub(super) size: u64,
    /// XXH3-128 (seed 0, the default secret) of the bytes.
    pub(super) xxh3: u128,
}

/// How the manifest names the hash.
const HASH: &str = "xxh3-128:";

impl Digest {
    /// The digest as the manifest writes it: `xxh3-128:` and 32 lower-case hex digits.
    pub(super) fn hex(&self) -> String {
        format!("{HASH}{:032x}", self.xxh3)
    }

    /// The hash of `xxh3-128:<32 hex digits>`, or `None`.
    pub(super) fn parse_hex(text: &str) -> Option<u128> {
        let hex = text.strip_prefix(HASH)?;
        if hex.len() != 32 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        u128::from_str_radix(hex, 16).ok()
    }

    /// The digest of `bytes`.
    pub(super) fn of_bytes(bytes: &[u8]) -> Digest {
        let mut hasher = XxHash3_128::new();
        hasher.write(bytes);
        Digest {
            size: bytes.len() as u64,
            xxh3: hasher.finish_128(),
        }
    }

    /// Reads `file` to its end and returns its digest, or `None` as soon as it has more than
    /// `size` bytes (a file of another size is not the file recorded: no need to read it all).
    pub(super) fn of_file(mut file: File, size: u64) -> io::Result<Option<Digest>> {
        let mut hasher = XxHash3_128::new();
        let mut buf = vec![0u8; 1 << 20];
        let mut read = 0u64;
        loop {
            let n = match file.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            read += n as u64;
            if read > size {
                return Ok(None);
            }
            hasher.write(buf.get(..n).unwrap_or(&buf));
        }
        Ok(Some(Digest {
            size: read,
            xxh3: hasher.finish_128(),
        }))
    }
}

/// The file under its buffer: every byte the buffer hands it is written, then hashed.
pub(super) struct Hashed {
    file: File,
    /// Boxed: a [`PendingFile`] stays small (it is moved about inside `io::sink::Table`).
    hasher: Box<XxHash3_128>,
    size: u64,
}

impl Hashed {
    fn new(file: File) -> Hashed {
        Hashed {
            file,
            hasher: Box::new(XxHash3_128::new()),
            size: 0,
        }
    }

    /// The file and the digest of what was written to it.
    fn finish(self) -> (File, Digest) {
        let digest = Digest {
            size: self.size,
            xxh3: self.hasher.finish_128(),
        };
        (self.file, digest)
    }
}

impl Write for Hashed {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.file.write(buf)?;
        // only what the file took: a short write hashes the bytes written, no more
        let done = buf.get(..n).unwrap_or(buf);
        self.hasher.write(done);
        self.size += done.len() as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

/// A file being written under its temporary name.
pub struct PendingFile {
    writer: BufWriter<Hashed>,
    temp: PathBuf,
    id: u64,
}

impl std::fmt::Debug for PendingFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PendingFile({})", self.temp.display())
    }
}

impl PendingFile {
    pub(super) fn new(file: File, temp: PathBuf, id: u64) -> PendingFile {
        PendingFile {
            writer: BufWriter::with_capacity(1 << 16, Hashed::new(file)),
            temp,
            id,
        }
    }

    /// The writer (buffered; what it writes is hashed on its way to the file).
    pub fn writer(&mut self) -> &mut impl Write {
        &mut self.writer
    }

    /// Writes bytes, naming the file on failure.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), OutputError> {
        let temp = &self.temp;
        self.writer.write_all(bytes).map_err(io_err(temp))
    }

    /// The temporary path (for error messages).
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    /// Flushes the buffer: the file, the digest of its content, and which pending file of its
    /// folder it is.
    pub(super) fn finish(self) -> Result<(File, Digest, u64), OutputError> {
        let PendingFile { writer, temp, id } = self;
        let hashed = writer.into_inner().map_err(|e| OutputError::Io {
            path: temp,
            source: e.into_error(),
        })?;
        let (file, digest) = hashed.finish();
        Ok((file, digest, id))
    }
}

/// The Parquet writer writes through the file's buffer; errors are plain `io::Error`s (the
/// writer names the file in [`OutputError::Parquet`]).
impl Write for PendingFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer.write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_digest_is_of_the_bytes_written_and_reads_back() {
        let path = std::env::temp_dir().join(format!("lieplan-digest-{}", std::process::id()));
        let file = File::create(&path).unwrap();
        let mut p = PendingFile::new(file, path.clone(), 0);
        let mut expected = Vec::new();
        for i in 0..100_000u32 {
            let line = format!("{i},{}\n", i * 7);
            p.write_all(line.as_bytes()).unwrap();
            expected.extend_from_slice(line.as_bytes());
        }
        let (file, digest, _) = p.finish().unwrap();
        drop(file);
        assert_eq!(digest.size, expected.len() as u64);
        let direct = XxHash3_128::oneshot(&expected);
        assert_eq!(digest.xxh3, direct);
        assert_eq!(Digest::parse_hex(&digest.hex()), Some(direct));
        let again = Digest::of_file(File::open(&path).unwrap(), digest.size).unwrap();
        assert_eq!(again, Some(digest));
        let shorter = Digest::of_file(File::open(&path).unwrap(), digest.size - 1).unwrap();
        assert_eq!(shorter, None, "a longer file is not read to its end");
        std::fs::remove_file(&path).unwrap();
        for bad in [
            "",
            "xxh3-128:",
            "md5:00",
            &format!("xxh3-128:{}", "g".repeat(32)),
            &format!("xxh3-128:{}", "0".repeat(33)),
            &format!("sha256:{}", "0".repeat(64)),
        ] {
            assert_eq!(Digest::parse_hex(bad), None, "{bad}");
        }
    }
}
