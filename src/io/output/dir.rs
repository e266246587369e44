//! A folder opened once and worked on through its handle: every name is looked up relative
//! to the handle (`openat`, `renameat`, `unlinkat`, `fstatat`), and none of them follows a
//! symbolic link. Checking each component of a path first and then opening the path is
//! racy (a link can be put in its place in between); opening relative to a handle with
//! `O_NOFOLLOW` is not: the kernel refuses the link at the moment of the open.

use std::fs::File;
use std::io;
use std::os::fd::OwnedFd;
use std::path::Path;

use rustix::fs::{self as rfs, AtFlags, FileType, Mode, OFlags, Stat};

/// What stands at a name in a folder, the name itself (a link is a link, never its target).
#[derive(Debug, Clone, Copy)]
pub(super) enum Entry {
    /// Nothing.
    Missing,
    /// A regular file.
    File(Stat),
    /// A folder.
    Dir,
    /// A symbolic link.
    Link,
    /// A FIFO, a socket, a device.
    Other,
}

/// An open folder.
#[derive(Debug)]
pub(super) struct Dir {
    fd: OwnedFd,
}

/// `O_CLOEXEC`, and `O_NOFOLLOW`: a link at the name is refused (`ELOOP`), not followed.
fn nofollow() -> OFlags {
    OFlags::CLOEXEC | OFlags::NOFOLLOW
}

impl Dir {
    /// Opens the folder at `path` (the output folder the caller named: the links in *its*
    /// path are followed, as any program follows the path it is given).
    pub(super) fn open_path(path: &Path) -> io::Result<Dir> {
        let flags = OFlags::RDONLY | OFlags::DIRECTORY | OFlags::CLOEXEC;
        let fd = rfs::openat(rfs::CWD, path, flags, Mode::empty())?;
        Ok(Dir { fd })
    }

    /// Opens the folder `name` inside this one; a link there is refused.
    pub(super) fn open_dir(&self, name: &str) -> io::Result<Dir> {
        let flags = OFlags::RDONLY | OFlags::DIRECTORY | nofollow();
        let fd = rfs::openat(&self.fd, name, flags, Mode::empty())?;
        Ok(Dir { fd })
    }

    /// Makes the folder `name` inside this one (`EEXIST` if anything is there).
    pub(super) fn make_dir(&self, name: &str) -> io::Result<()> {
        Ok(rfs::mkdirat(&self.fd, name, Mode::from_raw_mode(0o777))?)
    }

    /// The `stat` of what stands at `name`, a link itself.
    pub(super) fn stat(&self, name: &str) -> io::Result<Stat> {
        Ok(rfs::statat(&self.fd, name, AtFlags::SYMLINK_NOFOLLOW)?)
    }

    /// What stands at `name`, without following a link.
    pub(super) fn entry(&self, name: &str) -> io::Result<Entry> {
        match rfs::statat(&self.fd, name, AtFlags::SYMLINK_NOFOLLOW) {
            Ok(st) => Ok(match FileType::from_raw_mode(st.st_mode) {
                FileType::RegularFile => Entry::File(st),
                FileType::Directory => Entry::Dir,
                FileType::Symlink => Entry::Link,
                _ => Entry::Other,
            }),
            Err(rustix::io::Errno::NOENT) => Ok(Entry::Missing),
            Err(e) => Err(e.into()),
        }
    }

    /// Creates the file `name`, which must not exist (`O_CREAT | O_EXCL`: not even as a link,
    /// which `O_EXCL` refuses rather than follows), for writing.
    pub(super) fn create_new(&self, name: &str) -> io::Result<File> {
        let flags = OFlags::WRONLY | OFlags::CREATE | OFlags::EXCL | nofollow();
        let fd = rfs::openat(&self.fd, name, flags, Mode::from_raw_mode(0o666))?;
        Ok(File::from(fd))
    }

    /// Opens the regular file `name` for reading; a link, a FIFO or a device is refused
    /// (`O_NONBLOCK` so that a FIFO put there in a race does not block the open).
    pub(super) fn open_file(&self, name: &str) -> io::Result<File> {
        let flags = OFlags::RDONLY | OFlags::NONBLOCK | nofollow();
        let fd = rfs::openat(&self.fd, name, flags, Mode::empty())?;
        let st = rfs::fstat(&fd)?;
        if FileType::from_raw_mode(st.st_mode) != FileType::RegularFile {
            return Err(io::Error::other("not a regular file"));
        }
        Ok(File::from(fd))
    }

    /// Renames `from` to `to`, both in this folder. A link at `to` is replaced itself, its
    /// target untouched.
    pub(super) fn rename(&self, from: &str, to: &str) -> io::Result<()> {
        Ok(rfs::renameat(&self.fd, from, &self.fd, to)?)
    }

    /// Swaps the files at `a` and `b`, both in this folder, in one step: each name then holds
    /// the other's file, and neither name is ever empty. `Unsupported` where the kernel or the
    /// file system cannot (`renameat2` with `RENAME_EXCHANGE` is Linux's).
    pub(super) fn exchange(&self, a: &str, b: &str) -> io::Result<()> {
        #[cfg(any(target_os = "linux", target_os = "android"))]
        {
            match rfs::renameat_with(&self.fd, a, &self.fd, b, rfs::RenameFlags::EXCHANGE) {
                Ok(()) => Ok(()),
                Err(e) if flag_unsupported(e) => Err(io::ErrorKind::Unsupported.into()),
                Err(e) => Err(e.into()),
            }
        }
        #[cfg(not(any(target_os = "linux", target_os = "android")))]
        {
            let _ = (a, b);
            Err(io::ErrorKind::Unsupported.into())
        }
    }

    /// Renames `from` to `to`, both in this folder, unless anything stands at `to`
    /// (`AlreadyExists`, and nothing renamed). Where the kernel or the file system cannot
    /// refuse in the same step (`RENAME_NOREPLACE`), `to` is looked at just before.
    pub(super) fn rename_noreplace(&self, from: &str, to: &str) -> io::Result<()> {
        #[cfg(any(target_os = "linux", target_os = "android"))]
        match rfs::renameat_with(&self.fd, from, &self.fd, to, rfs::RenameFlags::NOREPLACE) {
            Ok(()) => return Ok(()),
            Err(e) if flag_unsupported(e) => {}
            Err(e) => return Err(e.into()),
        }
        match self.entry(to)? {
            Entry::Missing => self.rename(from, to),
            _ => Err(io::ErrorKind::AlreadyExists.into()),
        }
    }

    /// Removes the entry `name` (a link is removed itself, never its target).
    pub(super) fn remove_file(&self, name: &str) -> io::Result<()> {
        Ok(rfs::unlinkat(&self.fd, name, AtFlags::empty())?)
    }

    /// Removes the folder `name` if it is empty.
    pub(super) fn remove_dir(&self, name: &str) -> io::Result<()> {
        Ok(rfs::unlinkat(&self.fd, name, AtFlags::REMOVEDIR)?)
    }

    /// Puts the folder's entries (its renames) on disk.
    pub(super) fn sync(&self) -> io::Result<()> {
        Ok(rfs::fsync(&self.fd)?)
    }
}

/// Whether `renameat2` failed for its flag alone: a kernel without it, or a file system that
/// does not do it (NFS, some FUSE).
#[cfg(any(target_os = "linux", target_os = "android"))]
fn flag_unsupported(e: rustix::io::Errno) -> bool {
    use rustix::io::Errno;
    matches!(e, Errno::INVAL | Errno::NOSYS | Errno::OPNOTSUPP)
}

/// The size of a file from its `Stat`.
pub(super) fn size_of(st: &Stat) -> u64 {
    u64::try_from(st.st_size).unwrap_or(0)
}
