//! Atomic file output: a result file is either absent, the old one, or complete.
//!
//! Every file ridegen writes goes to a temporary file in the destination's own directory
//! (so the rename cannot cross file systems), is flushed and synced, and is then renamed
//! over the destination. A reader never sees a half-written CSV, report or plot, and a
//! failure leaves no partial file behind (the temporary is removed).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A temporary path next to `path`: `.tmp-<pid>-<n>-<name>` in the same directory (the name
/// keeps its extension, which writers that pick the format from it need).
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = format!(".tmp-{}-{n}-{name}", std::process::id());
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(tmp),
        _ => PathBuf::from(tmp),
    }
}

/// Writes `bytes` to `path` atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temporary_path(path);
    let result = (|| {
        let mut file = fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Runs `produce` with a temporary path next to `path` (for writers that need a file name,
/// such as a plotting backend), then renames the temporary over `path`. The temporary is
/// removed if `produce` fails.
pub fn write_atomic_with<E: From<std::io::Error>>(
    path: &Path,
    produce: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    let tmp = temporary_path(path);
    let result = produce(&tmp).and_then(|()| fs::rename(&tmp, path).map_err(E::from));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}
