//! Atomic file output: a result file is either absent, the old one, or complete.
//!
//! Every file ridegen writes goes to a temporary file in the destination's own directory
//! (created by [`tempfile`], so the name cannot clash and the rename cannot cross file
//! systems). The data is written and synced to disk, the temporary is renamed over the
//! destination, and then the directory is synced (on Unix), so after a crash the destination
//! is the old file or the complete new one. A reader never sees a half-written CSV, report or
//! plot, and a failure leaves no partial file behind (the temporary is removed).
//!
//! Temporaries are named `.ridegen-tmp-<pid>-<random>-<file name>`. A run that is killed
//! leaves its temporary behind; the next write into the same folder removes such leftovers
//! ([`remove_stale_temporaries`]): a temporary whose process is gone (on Linux, no
//! `/proc/<pid>`) and that has not been touched for [`STALE_AFTER_DEAD`], or any of ridegen's
//! temporaries untouched for [`STALE_AFTER`] (also the `.tmp-<random>-<name>` ones of earlier
//! versions). A live run's temporary is never removed: its process exists, and a file that is
//! being written is fresh.
//!
//! # The file-safety policy
//!
//! This module is the one place that decides whether a path may be written; every writer of
//! every command goes through it:
//!
//! - **never an input**: [`check_output`] refuses a destination that is the same file (same
//!   device and inode, or the same canonical path) as any file the command reads;
//! - **never through a link**: a symbolic link at the destination — dangling or not — is
//!   refused, as is a directory, FIFO, device node or socket ([`check_target`]); only a regular
//!   file (or nothing) is replaced, and a file that is appended to ([`open_append`]) must be a
//!   regular file, not a link;
//! - **never a file ridegen did not write**, in a folder it owns: a [`Manifest`] records the
//!   name and SHA-256 of every file a run wrote, and a later run replaces or removes only the
//!   files whose content still has that hash ([`Manifest::proves`]); a folder holding anything
//!   else is refused unless the user says so ([`claim_folder`]);
//! - **one run at a time**: [`lock`] takes an advisory lock (`flock`) on a lock file per
//!   output folder or shard, so a second run at the same place refuses at once instead of
//!   interleaving; the lock is released when the run ends, however it ends (the kernel drops
//!   it with the process).

use sha2::{Digest, Sha256};
use std::fs::{self, File};
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};
use tempfile::NamedTempFile;

/// The start of every temporary's name.
pub const TEMPORARY_PREFIX: &str = ".ridegen-tmp-";

/// A temporary of a process that is gone is removed once untouched this long (so that a run
/// in another PID namespace sharing the folder, whose process this one cannot see, is still
/// writing fresh data, and its file is kept).
pub const STALE_AFTER_DEAD: Duration = Duration::from_secs(10 * 60);

/// Any temporary of ridegen untouched this long is removed (where process ids cannot be
/// checked, and for the unnamed temporaries of earlier versions).
pub const STALE_AFTER: Duration = Duration::from_secs(24 * 60 * 60);

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_to(path, |w| w.write_all(bytes))
}

/// Runs `produce` on a buffered writer into a temporary file next to `path`, then syncs it and
/// renames it over `path` (for output streamed in pieces, such as a CSV, which so never has to
/// be held whole in memory). The temporary is removed if `produce` fails.
pub fn write_atomic_to<E: From<io::Error>>(
    path: &Path,
    produce: impl FnOnce(&mut BufWriter<&File>) -> Result<(), E>,
) -> Result<(), E> {
    check_target(path)?;
    let tmp = temporary(path)?;
    let mut writer = BufWriter::new(tmp.as_file());
    produce(&mut writer)?;
    writer.flush()?;
    drop(writer);
    tmp.as_file().sync_all()?;
    commit(tmp, path)?;
    Ok(())
}

/// Runs `produce` with the path of a temporary file next to `path` (for writers that need a
/// file name, such as a plotting backend; the name ends in `path`'s file name, so a writer that
/// picks the format from the extension sees the right one), then syncs the file and renames it
/// over `path`. The temporary is removed if `produce` fails.
pub fn write_atomic_with<E: From<io::Error>>(
    path: &Path,
    produce: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    check_target(path)?;
    let tmp = temporary(path)?;
    produce(tmp.path())?;
    // `produce` wrote through its own handle, which may have replaced the file: sync what is
    // at the path now.
    File::open(tmp.path())?.sync_all()?;
    commit(tmp, path)?;
    Ok(())
}

/// An empty temporary file in `path`'s directory, named
/// `.ridegen-tmp-<pid>-<random>-<file name>`; stale temporaries of killed runs in that folder
/// are removed first.
fn temporary(path: &Path) -> io::Result<NamedTempFile> {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    remove_stale_temporaries(directory(path), SystemTime::now());
    let suffix = format!("-{name}");
    let prefix = format!("{TEMPORARY_PREFIX}{}-", std::process::id());
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(&suffix);
    // tempfile makes its files private (0600); a result file gets the permissions any newly
    // created file gets (0666 less the umask), as `File::create` gives.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(directory(path))
}

/// Why a temporary's file in a folder may be removed, if it may.
fn stale(name: &str, age: Duration) -> bool {
    if let Some(rest) = name.strip_prefix(TEMPORARY_PREFIX) {
        let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
        let Some(pid) = pid else { return false };
        if pid == std::process::id() {
            return false; // this process's own (another thread may be writing it)
        }
        if age >= STALE_AFTER {
            return true;
        }
        return process_gone(pid) == Some(true) && age >= STALE_AFTER_DEAD;
    }
    // Earlier versions: `.tmp-` + six random characters + `-<file name>` (tempfile's names).
    if let Some(rest) = name.strip_prefix(".tmp-") {
        let random = rest.get(..6).unwrap_or("");
        let shaped = random.len() == 6
            && random.chars().all(|c| c.is_ascii_alphanumeric())
            && rest[6..].starts_with('-')
            && rest.len() > 7;
        return shaped && age >= STALE_AFTER;
    }
    false
}

/// Whether process `pid` no longer exists; `None` where that cannot be told (no `/proc`).
fn process_gone(pid: u32) -> Option<bool> {
    if !Path::new("/proc/self").exists() {
        return None;
    }
    Some(!Path::new(&format!("/proc/{pid}")).exists())
}

/// Removes the stale temporaries of killed runs from `dir` (see the module documentation);
/// returns how many were removed. Problems (an unreadable folder, a file removed meanwhile)
/// are ignored: cleaning up is a courtesy, never a reason for a write to fail.
pub fn remove_stale_temporaries(dir: &Path, now: SystemTime) -> usize {
    let Ok(entries) = fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if !(name.starts_with(TEMPORARY_PREFIX) || name.starts_with(".tmp-")) {
            continue;
        }
        // Only regular files (never follow a link or descend into a folder).
        let Ok(meta) = fs::symlink_metadata(entry.path()) else {
            continue;
        };
        if !meta.is_file() {
            continue;
        }
        let age = meta
            .modified()
            .ok()
            .and_then(|m| now.duration_since(m).ok())
            .unwrap_or(Duration::ZERO);
        if stale(name, age) && fs::remove_file(entry.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// The directory `path` is in (`.` for a bare file name).
fn directory(path: &Path) -> &Path {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

/// Renames the (synced) temporary over `path`, then syncs the directory so the rename itself
/// is on disk.
fn commit(tmp: NamedTempFile, path: &Path) -> io::Result<()> {
    tmp.persist(path).map_err(|e| e.error)?;
    sync_directory(directory(path))
}

#[cfg(unix)]
fn sync_directory(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

/// Elsewhere a directory cannot be opened as a file to be synced; the rename is as durable as
/// the platform makes it.
#[cfg(not(unix))]
fn sync_directory(_dir: &Path) -> io::Result<()> {
    Ok(())
}

/// Checks, before any work, that `path` may be written: it is not an existing symbolic link
/// or non-regular file (FIFO, device, directory), its folder exists, and it is none of
/// `inputs` (every file the command reads: the same device and inode, or the same canonical
/// path). Commands call this first, so a long run never ends in an error that was known at its
/// start, and never overwrites what it read.
pub fn check_output(path: &Path, inputs: &[&Path]) -> io::Result<()> {
    check_target(path)?;
    if let Some(input) = inputs.iter().find(|i| same_file(path, i)) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{} is an input of this command ({}); write the output elsewhere",
                path.display(),
                input.display()
            ),
        ));
    }
    let parent = directory(path);
    if !parent.is_dir() {
        return Err(io::Error::new(
            io::ErrorKind::NotFound,
            format!(
                "the folder {} of {} does not exist",
                parent.display(),
                path.display()
            ),
        ));
    }
    Ok(())
}

/// Whether `a` and `b` are the same existing file (after following links): the same device
/// and inode on Unix, the same canonical path elsewhere.
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (fs::metadata(a), fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    match (fs::canonicalize(a), fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Refuses a destination that exists and is not a regular file: a symbolic link (to
/// anything, or dangling: ridegen never writes through a link), a directory, FIFO, device or
/// socket.
pub fn check_target(path: &Path) -> io::Result<()> {
    let link = match fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e),
    };
    if link.file_type().is_symlink() {
        let to = match fs::metadata(path) {
            Ok(m) => format!("a link to a {}", kind_name(&m.file_type())),
            Err(_) => "a dangling symbolic link".into(),
        };
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{} exists and is {to}; ridegen never writes through a symbolic link (remove the link, or give the path of its target)",
                path.display()
            ),
        ));
    }
    if link.is_file() {
        return Ok(());
    }
    Err(io::Error::new(
        io::ErrorKind::InvalidInput,
        format!(
            "{} exists and is a {}, not a regular file; ridegen replaces only regular files",
            path.display(),
            kind_name(&link.file_type())
        ),
    ))
}

/// Refuses an output folder (given as `flag`, e.g. `--out`) that cannot be one: a path that
/// exists and is not a folder — a file, a FIFO, a device — or a symbolic link that does not
/// lead to a folder (dangling, or to a file: creating the folder would write through it).
/// A link to a folder is a folder (a results folder on another disk); the files in it are
/// checked one by one. Checked before any work, so a bad `--out` costs nothing.
pub fn check_folder(dir: &Path, flag: &str) -> io::Result<()> {
    let link = match fs::symlink_metadata(dir) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(io::Error::new(e.kind(), format!("{flag} {}: {e}", dir.display()))),
    };
    let what = if link.file_type().is_symlink() {
        match fs::metadata(dir) {
            Ok(m) if m.is_dir() => return Ok(()),
            Ok(m) => format!("a link to a {}", kind_name(&m.file_type())),
            Err(_) => "a dangling symbolic link".into(),
        }
    } else if link.is_dir() {
        return Ok(());
    } else {
        format!("a {}", kind_name(&link.file_type()))
    };
    Err(io::Error::new(
        io::ErrorKind::InvalidInput,
        format!(
            "{flag} {} exists and is {what}, not a folder; nothing was written (hint: give the path of a folder, new or ridegen's)",
            dir.display()
        ),
    ))
}

/// Opens `path` to append to it (a resumed sweep): it must exist and be a regular file, not a
/// symbolic link.
pub fn open_append(path: &Path) -> io::Result<File> {
    match fs::symlink_metadata(path) {
        Ok(m) if m.is_file() => {}
        Ok(_) => check_target(path)?,
        Err(e) => return Err(e),
    }
    let f = fs::OpenOptions::new().append(true).open(path)?;
    // The file opened must be the one checked (not swapped for a link meanwhile).
    if !same_file_handle(&f, path) {
        return Err(io::Error::other(format!(
            "{} changed while it was opened",
            path.display()
        )));
    }
    Ok(f)
}

/// Creates `path`, which must not exist (not even as a dangling link: the creation is
/// exclusive, so it never follows one).
pub fn create_new(path: &Path) -> io::Result<File> {
    check_target(path)?;
    fs::OpenOptions::new().write(true).create_new(true).open(path)
}

/// Whether the open file `f` is the file now at `path` (not a link).
fn same_file_handle(f: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (f.metadata(), fs::symlink_metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino() && b.is_file(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = f;
        fs::symlink_metadata(path).is_ok_and(|m| m.is_file())
    }
}

/// An advisory lock on an output folder or shard, held until dropped (or the process ends).
#[derive(Debug)]
pub struct Lock {
    _file: File,
    /// The lock file.
    pub path: PathBuf,
}

/// The start of every lock file's name.
pub const LOCK_PREFIX: &str = ".ridegen-lock-";

/// Takes the lock `dir/.ridegen-lock-<name>` (created if needed; never through a link) for
/// `what` (the output it guards, for the message), or refuses at once if another run holds
/// it. The lock file stays in the folder (removing it would race with a run taking it).
pub fn lock(dir: &Path, name: &str, what: &str) -> io::Result<Lock> {
    let path = dir.join(format!("{LOCK_PREFIX}{name}"));
    check_target(&path)?;
    let file = fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)?;
    match file.try_lock() {
        Ok(()) => {}
        Err(fs::TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = (&file).take(32).read_to_string(&mut holder);
            let holder = holder.trim();
            let by = if holder.chars().all(|c| c.is_ascii_digit()) && !holder.is_empty() {
                format!(" (process {holder})")
            } else {
                String::new()
            };
            return Err(io::Error::new(
                io::ErrorKind::WouldBlock,
                format!(
                    "another ridegen run{by} is writing {what} (it holds the lock {}); wait for it to finish, or use another --out (nothing was written)",
                    path.display()
                ),
            ));
        }
        Err(fs::TryLockError::Error(e)) => {
            return Err(io::Error::new(
                e.kind(),
                format!("cannot lock {}: {e}", path.display()),
            ));
        }
    }
    // Who holds it, for the message of a run that is refused.
    let _ = file.set_len(0);
    let _ = (&file).write_all(std::process::id().to_string().as_bytes());
    Ok(Lock { _file: file, path })
}

/// The SHA-256 of a file's content, in lower-case hex (the file read in pieces).
pub fn sha256_file(path: &Path) -> io::Result<String> {
    let mut f = File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 64 * 1024];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(hasher.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// The record of what a run wrote into a folder: a first line `<head><owner>`, then one line
/// per file, `<sha256>  <name>` (the form `sha256sum` writes and checks). Only a file whose
/// content still has the recorded hash counts as ridegen's ([`Manifest::proves`]): a planted
/// or edited manifest cannot make ridegen replace or remove anything else.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Manifest {
    /// Who wrote the folder (for a study: its name).
    pub owner: String,
    /// The files and their hashes.
    pub files: Vec<(String, String)>,
}

/// The largest manifest read.
const MAX_MANIFEST_BYTES: u64 = 1024 * 1024;

/// Whether `name` is a plain file name (no folder, not `.`/`..`, no control character).
fn plain_name(name: &str) -> bool {
    !name.is_empty()
        && name != "."
        && name != ".."
        && !name.contains(['/', '\\'])
        && !name.chars().any(char::is_control)
}

impl Manifest {
    /// Reads the manifest at `path` whose first line starts with `head`; `None` if there is
    /// none. Lines that are not `<64 hex>  <plain name>` (earlier versions listed bare names)
    /// prove nothing and are dropped.
    pub fn read(path: &Path, head: &str) -> io::Result<Option<Manifest>> {
        match fs::symlink_metadata(path) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(e),
            Ok(m) if !m.is_file() => {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!(
                        "{} is not a regular file (ridegen writes its manifests as files)",
                        path.display()
                    ),
                ));
            }
            Ok(m) if m.len() > MAX_MANIFEST_BYTES => {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("{} is too large to be ridegen's manifest", path.display()),
                ));
            }
            Ok(_) => {}
        }
        let bytes = fs::read(path)?;
        let text = String::from_utf8_lossy(&bytes);
        let mut lines = text.lines();
        let owner = lines
            .next()
            .and_then(|l| l.strip_prefix(head))
            .unwrap_or("")
            .to_string();
        let files = lines
            .filter_map(|l| {
                let (hash, name) = l.split_once("  ")?;
                let hex = hash.len() == 64 && hash.bytes().all(|b| b.is_ascii_hexdigit());
                (hex && plain_name(name)).then(|| (name.to_string(), hash.to_ascii_lowercase()))
            })
            .collect();
        Ok(Some(Manifest { owner, files }))
    }

    /// The manifest of `names` in `dir` as written now: each file's hash.
    pub fn of(dir: &Path, owner: &str, names: &[String]) -> io::Result<Manifest> {
        let files = names
            .iter()
            .map(|n| Ok((n.clone(), sha256_file(&dir.join(n))?)))
            .collect::<io::Result<_>>()?;
        Ok(Manifest {
            owner: owner.into(),
            files,
        })
    }

    /// The manifest's text, its first line `<head><owner>`.
    pub fn render(&self, head: &str) -> String {
        let mut s = format!("{head}{}\n", self.owner);
        for (name, hash) in &self.files {
            s.push_str(&format!("{hash}  {name}\n"));
        }
        s
    }

    /// Whether `dir/name` is a file this manifest proves ridegen wrote: listed, a regular file
    /// (not a link), and its content has the recorded hash.
    pub fn proves(&self, dir: &Path, name: &str) -> bool {
        let Some((_, hash)) = self.files.iter().find(|(n, _)| n == name) else {
            return false;
        };
        let path = dir.join(name);
        fs::symlink_metadata(&path).is_ok_and(|m| m.is_file()) && sha256_file(&path).is_ok_and(|h| &h == hash)
    }
}

/// Checks that a run may write into folder `dir`: every entry in it that a run could replace
/// — anything but a subfolder or a hidden (`.`) file, which ridegen never writes there — must
/// be proven ridegen's by `manifest`; otherwise, unless `force`, the folder is refused, naming
/// the files and `flag`. A symbolic link is refused even with `force`.
pub fn claim_folder(dir: &Path, manifest: Option<&Manifest>, force: bool, flag: &str) -> io::Result<()> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Ok(()); // created by the run
    };
    let mut foreign = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') {
            continue;
        }
        let Ok(meta) = fs::symlink_metadata(entry.path()) else {
            continue;
        };
        if meta.is_dir() {
            continue;
        }
        if meta.file_type().is_symlink() && !force {
            foreign.push(name);
            continue;
        }
        if !manifest.is_some_and(|m| m.proves(dir, &name)) {
            foreign.push(name);
        }
    }
    if foreign.is_empty() || force {
        return Ok(());
    }
    foreign.sort();
    let shown: Vec<String> = foreign.iter().take(5).map(|n| escape_control(n)).collect();
    let more = if foreign.len() > 5 {
        format!(" and {} more", foreign.len() - 5)
    } else {
        String::new()
    };
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!(
            "{} holds files ridegen did not write (or that were changed since): {}{more}; nothing was written (hint: choose an empty folder, or pass {flag} to replace them)",
            dir.display(),
            shown.join(", ")
        ),
    ))
}

/// `text` with control characters (NUL, ESC, …) escaped, so a message quoting a file's content
/// or name never sends them to the terminal.
pub fn escape_control(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() && c != '\t' {
            s.extend(c.escape_default());
        } else {
            s.push(c);
        }
    }
    s
}

/// What a file that is not a regular file is, for the error message.
fn kind_name(t: &fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "FIFO";
        }
        if t.is_char_device() {
            return "character device";
        }
        if t.is_block_device() {
            return "block device";
        }
        if t.is_socket() {
            return "socket";
        }
    }
    if t.is_dir() { "directory" } else { "special file" }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh directory for one test, removed when dropped.
    fn dir() -> tempfile::TempDir {
        tempfile::tempdir().expect("temporary directory")
    }

    /// The names in `dir`, sorted.
    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn writes_and_replaces_leaving_no_temporary() {
        let d = dir();
        let p = d.path().join("a.csv");
        write_atomic(&p, b"one").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"one");
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        write_atomic_to(&p, |w| {
            w.write_all(b"th")?;
            w.write_all(b"ree")
        })
        .unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"three");
        assert_eq!(entries(d.path()), ["a.csv"]);
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_removes_the_temporary() {
        let d = dir();
        let p = d.path().join("a.csv");
        write_atomic(&p, b"old").unwrap();
        let r = write_atomic_to(&p, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("boom"))
        });
        assert_eq!(r.unwrap_err().to_string(), "boom");
        let r = write_atomic_with(&p, |tmp| {
            fs::write(tmp, b"half")?;
            Err(io::Error::other("boom"))
        });
        assert!(r.is_err());
        assert_eq!(fs::read(&p).unwrap(), b"old");
        assert_eq!(entries(d.path()), ["a.csv"]);
    }

    #[test]
    fn the_producer_sees_the_extension_and_its_file_is_renamed() {
        let d = dir();
        let p = d.path().join("plot.png");
        write_atomic_with(&p, |tmp: &Path| {
            assert_eq!(tmp.parent(), Some(d.path()));
            assert!(tmp.to_string_lossy().ends_with("-plot.png"), "{}", tmp.display());
            // A writer that replaces the file by its own rename, as some backends do.
            let other = d.path().join("other");
            fs::write(&other, b"png")?;
            fs::rename(&other, tmp)
        })
        .unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"png");
        assert_eq!(entries(d.path()), ["plot.png"]);
    }

    #[test]
    fn refuses_a_directory() {
        let d = dir();
        let p = d.path().join("out");
        fs::create_dir(&p).unwrap();
        let e = write_atomic(&p, b"x").unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(
            e.to_string().contains("is a directory, not a regular file"),
            "{e}"
        );
        assert!(p.is_dir());
        assert_eq!(entries(d.path()), ["out"]);
    }

    #[cfg(unix)]
    #[test]
    fn refuses_a_fifo_a_dangling_link_and_a_link_to_a_file() {
        let d = dir();
        let fifo = d.path().join("fifo.csv");
        let status = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .expect("mkfifo");
        assert!(status.success());
        // Opening the FIFO to write would block; the check must come first.
        let e = write_atomic(&fifo, b"x").unwrap_err();
        assert!(e.to_string().contains("is a FIFO, not a regular file"), "{e}");
        let e = write_atomic_with(&fifo, |_: &Path| Ok::<(), io::Error>(())).unwrap_err();
        assert!(e.to_string().contains("FIFO"), "{e}");

        let dangling = d.path().join("dangling.csv");
        std::os::unix::fs::symlink(d.path().join("missing"), &dangling).unwrap();
        let e = write_atomic(&dangling, b"x").unwrap_err();
        assert!(e.to_string().contains("is a dangling symbolic link"), "{e}");
        let e = create_new(&dangling).unwrap_err();
        assert!(e.to_string().contains("dangling symbolic link"), "{e}");
        assert!(!d.path().join("missing").exists());

        let to_dir = d.path().join("to_dir");
        std::os::unix::fs::symlink(d.path(), &to_dir).unwrap();
        let e = write_atomic(&to_dir, b"x").unwrap_err();
        assert!(e.to_string().contains("a link to a directory"), "{e}");

        let target = d.path().join("target.csv");
        fs::write(&target, b"old").unwrap();
        let link = d.path().join("link.csv");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let e = write_atomic(&link, b"new").unwrap_err();
        assert!(
            e.to_string().contains("never writes through a symbolic link"),
            "{e}"
        );
        let e = open_append(&link).unwrap_err();
        assert!(
            e.to_string().contains("never writes through a symbolic link"),
            "{e}"
        );
        assert_eq!(fs::read(&target).unwrap(), b"old");
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(
            entries(d.path()),
            ["dangling.csv", "fifo.csv", "link.csv", "target.csv", "to_dir"]
        );
    }

    #[cfg(unix)]
    #[test]
    fn a_result_file_gets_the_permissions_of_a_created_file() {
        use std::os::unix::fs::PermissionsExt;
        let d = dir();
        let reference = d.path().join("reference");
        File::create(&reference).unwrap();
        let p = d.path().join("a.csv");
        write_atomic(&p, b"x").unwrap();
        let mode = |p: &Path| fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&p), mode(&reference));
    }

    /// A temporary named as process `pid` would name it, last touched `age` ago.
    fn leftover(dir: &Path, name: &str, age: Duration) {
        let p = dir.join(name);
        fs::write(&p, b"half").unwrap();
        let f = File::options().write(true).open(&p).unwrap();
        f.set_modified(SystemTime::now() - age).unwrap();
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_later_write_removes_the_stale_temporaries_of_killed_runs_only() {
        let d = dir();
        // A process that is gone: a child that has exited and been reaped.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        // A live one.
        let mut live = std::process::Command::new("sleep").arg("30").spawn().unwrap();
        let old = STALE_AFTER_DEAD + Duration::from_secs(60);
        let name = |pid: u32, rest: &str| format!("{TEMPORARY_PREFIX}{pid}-{rest}");
        leftover(d.path(), &name(dead, "aB3dE9-a.csv"), old); // killed: removed
        leftover(d.path(), &name(dead, "fresh1-a.csv"), Duration::ZERO); // just written: kept
        leftover(d.path(), &name(live.id(), "live01-a.csv"), old); // live run: kept
        leftover(d.path(), &name(std::process::id(), "mine01-b.csv"), old); // ours: kept
        leftover(d.path(), &name(dead, "older1-c.csv"), STALE_AFTER * 2); // ancient: removed
        leftover(d.path(), ".tmp-Xy12Zq-sweep.csv", STALE_AFTER * 2); // earlier version: removed
        leftover(d.path(), ".tmp-Xy12Zq-new.csv", Duration::from_secs(5)); // may be live: kept
        leftover(d.path(), ".tmp-notes", STALE_AFTER * 2); // not ours: kept
        leftover(d.path(), ".ridegen-tmp-x-y", STALE_AFTER * 2); // not ours: kept
        fs::create_dir(d.path().join(name(dead, "folder-a.csv"))).unwrap(); // not a file: kept

        write_atomic(&d.path().join("a.csv"), b"new").unwrap();
        live.kill().unwrap();
        live.wait().unwrap();
        let mut expected = vec![
            ".ridegen-tmp-x-y".to_string(),
            ".tmp-Xy12Zq-new.csv".into(),
            ".tmp-notes".into(),
            name(dead, "folder-a.csv"),
            name(dead, "fresh1-a.csv"),
            name(live.id(), "live01-a.csv"),
            name(std::process::id(), "mine01-b.csv"),
            "a.csv".into(),
        ];
        expected.sort();
        assert_eq!(entries(d.path()), expected);
    }

    #[test]
    fn temporaries_are_named_recognisably_with_the_process_id() {
        let d = dir();
        let p = d.path().join("a.csv");
        write_atomic_with(&p, |tmp: &Path| {
            let name = tmp.file_name().unwrap().to_string_lossy().into_owned();
            let own = format!("{TEMPORARY_PREFIX}{}-", std::process::id());
            assert!(name.starts_with(&own) && name.ends_with("-a.csv"), "{name}");
            fs::write(tmp, b"x")
        })
        .unwrap();
    }

    #[test]
    fn an_input_is_recognised_by_its_file_not_its_spelling() {
        let d = dir();
        let a = d.path().join("m.yaml");
        fs::write(&a, b"x").unwrap();
        let again = d.path().join(".").join("m.yaml");
        let e = check_output(&again, &[&a]).unwrap_err();
        assert!(e.to_string().contains("is an input of this command"), "{e}");
        #[cfg(unix)]
        {
            let hard = d.path().join("hard.yaml");
            fs::hard_link(&a, &hard).unwrap();
            assert!(check_output(&hard, &[&a]).is_err());
        }
        check_output(&d.path().join("other.svg"), &[&a]).unwrap();
    }

    #[test]
    fn a_second_lock_on_the_same_place_is_refused_until_the_first_is_dropped() {
        let d = dir();
        let first = lock(d.path(), "sweep.csv", "sweep.csv").unwrap();
        let e = lock(d.path(), "sweep.csv", "sweep.csv").unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::WouldBlock);
        let own = format!("process {}", std::process::id());
        assert!(
            e.to_string().contains("another ridegen run") && e.to_string().contains(&own),
            "{e}"
        );
        // Another shard is another lock.
        let _other = lock(d.path(), "sweep.shard-1-of-2.csv", "x").unwrap();
        drop(first);
        lock(d.path(), "sweep.csv", "sweep.csv").unwrap();
    }

    #[test]
    fn a_manifest_proves_only_files_with_their_recorded_content() {
        let d = dir();
        fs::write(d.path().join("report.md"), b"ridegen's").unwrap();
        let m = Manifest::of(d.path(), "s", &["report.md".into()]).unwrap();
        let text = m.render("head: ");
        assert!(text.starts_with("head: s\n"), "{text}");
        let p = d.path().join(".manifest");
        fs::write(&p, format!("{text}notes.txt\n{}  ../escape\n", "0".repeat(64))).unwrap();
        let read = Manifest::read(&p, "head: ").unwrap().unwrap();
        assert_eq!(read, m, "bare names and paths prove nothing");
        assert!(read.proves(d.path(), "report.md"));
        fs::write(d.path().join("report.md"), b"the user's").unwrap();
        assert!(!read.proves(d.path(), "report.md"));
        assert!(!read.proves(d.path(), "notes.txt"));
        let e = claim_folder(d.path(), Some(&read), false, "--force").unwrap_err();
        assert!(
            e.to_string().contains("report.md") && e.to_string().contains("--force"),
            "{e}"
        );
        claim_folder(d.path(), Some(&read), true, "--force").unwrap();
    }

    #[test]
    fn control_characters_are_escaped() {
        assert_eq!(escape_control("a\u{0}b\u{1b}[31m"), "a\\u{0}b\\u{1b}[31m");
        assert_eq!(escape_control("é\tok"), "é\tok");
    }

    #[test]
    fn a_bare_file_name_goes_to_the_current_directory() {
        assert_eq!(directory(Path::new("a.csv")), Path::new("."));
        assert_eq!(directory(Path::new("out/a.csv")), Path::new("out"));
    }
}
