//! Reading an input file: a regular file of bounded size in UTF-8, or a clear error.
//!
//! This is the one input policy: every file ridegen reads — a model, a study, the model a
//! study names ([`read_source`]); a road input, a measured profile, a sweep shard or a resumed
//! sweep file ([`read_text`], with its own size cap); an FMU library ([`read_bytes`]) — goes
//! through [`read_bytes`], so a FIFO (which would block forever), a device such as `/dev/zero`
//! (which never ends), a directory, an oversized file or a file in another encoding is refused
//! with a message that says what the path is and what to do, before anything is read. A text
//! that is not UTF-8 is located at its first bad byte (line and column, also as
//! [`SourceError::pos`], so a JSON error carries them; [`SourceError::diagnostics`]).

use std::fmt;
use std::io::Read;
use std::path::Path;

/// The largest input file read: 16 MiB. The bundled 12-DOF model is 20 kB.
pub const MAX_SOURCE_BYTES: u64 = 16 * 1024 * 1024;

/// Why an input file was not read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceError {
    /// What went wrong, for people.
    pub message: String,
    /// What to do about it.
    pub hint: Option<String>,
    /// Where in the file (1-based line and column), when the problem has a place.
    pub pos: Option<(u64, u64)>,
}

impl SourceError {
    /// The error as a located diagnostic in `file`, when it has a place (a text that is not
    /// UTF-8); `None` for a problem of the file as a whole.
    pub fn diagnostics(&self, file: &str) -> Option<crate::diagnostics::Diagnostics> {
        use crate::diagnostics::{Diagnostic, Diagnostics, Severity};
        let (line, column) = self.pos?;
        Some(Diagnostics {
            items: vec![Diagnostic {
                severity: Severity::Error,
                file: file.into(),
                pos: crate::yaml::Pos {
                    line,
                    column,
                    byte: None,
                },
                path: String::new(),
                message: self.message.clone(),
                hint: self.hint.clone(),
                notes: Vec::new(),
            }],
        })
    }
}

impl fmt::Display for SourceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)?;
        if let Some(h) = &self.hint {
            write!(f, " (hint: {h})")?;
        }
        Ok(())
    }
}

impl std::error::Error for SourceError {}

fn error(message: impl Into<String>, hint: Option<&str>) -> SourceError {
    SourceError {
        message: message.into(),
        hint: hint.map(str::to_string),
        pos: None,
    }
}

/// Reads `path` as UTF-8 text: refuses anything but a regular file (after following
/// symbolic links), a file over [`MAX_SOURCE_BYTES`], and text that is not UTF-8 (naming the
/// line, column and byte offset of the first bad byte, or the UTF-16 byte-order mark).
pub fn read_source(path: &Path) -> Result<String, SourceError> {
    read_text(path, MAX_SOURCE_BYTES)
}

/// [`read_source`] with another size cap (`max_bytes`): a road input, a profile, a sweep file.
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String, SourceError> {
    decode(read_bytes(path, max_bytes)?)
}

/// Reads `path` as bytes: refuses anything but a regular file (after following symbolic
/// links: a FIFO is refused from its metadata, never opened) and a file over `max_bytes`
/// (checked before reading, and again while reading, for a file that grows).
pub fn read_bytes(path: &Path, max_bytes: u64) -> Result<Vec<u8>, SourceError> {
    let meta =
        std::fs::metadata(path).map_err(|e| error(format!("cannot read {}: {e}", path.display()), None))?;
    let kind = meta.file_type();
    if !kind.is_file() {
        let what = if kind.is_dir() {
            "a directory"
        } else {
            "not a regular file (a FIFO, socket or device)"
        };
        return Err(error(
            format!("{} is {what}", path.display()),
            Some(
                "give the path of a regular file (ridegen reads inputs whole, never from a pipe or a device)",
            ),
        ));
    }
    if meta.len() > max_bytes {
        return Err(error(
            format!(
                "{} has {} bytes, more than the {max_bytes} this input may have",
                path.display(),
                meta.len()
            ),
            Some("is this the right file?"),
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .and_then(|f| f.take(max_bytes + 1).read_to_end(&mut bytes))
        .map_err(|e| error(format!("cannot read {}: {e}", path.display()), None))?;
    if bytes.len() as u64 > max_bytes {
        return Err(error(
            format!("{} grew past {max_bytes} bytes while it was read", path.display()),
            None,
        ));
    }
    Ok(bytes)
}

/// UTF-8 text from bytes, or where the first byte that is not UTF-8 stands.
pub fn decode(bytes: Vec<u8>) -> Result<String, SourceError> {
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(error(
            "the file is UTF-16 (it starts with a UTF-16 byte-order mark)",
            Some("save it as UTF-8"),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let good = &e.as_bytes()[..at];
        let line = 1 + good.iter().filter(|&&b| b == b'\n').count();
        let start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let column = 1 + String::from_utf8_lossy(&good[start..]).chars().count();
        SourceError {
            pos: Some((line as u64, column as u64)),
            ..error(
                format!(
                    "the file is not UTF-8: line {line}, column {column} (byte {at}) is not a UTF-8 character"
                ),
                Some("save the file as UTF-8"),
            )
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_bad_byte_is_located() {
        let e = decode(b"a: 1\nbc: \xff\n".to_vec()).unwrap_err();
        assert_eq!(
            e.message,
            "the file is not UTF-8: line 2, column 5 (byte 9) is not a UTF-8 character"
        );
        assert_eq!(e.pos, Some((2, 5)));
        let d = e.diagnostics("m.yaml").unwrap();
        assert_eq!((d.items[0].pos.line, d.items[0].pos.column), (2, 5));
        let e = decode(vec![0xFF, 0xFE, b'a', 0]).unwrap_err();
        assert_eq!(e.pos, None);
        assert!(e.message.contains("UTF-16"), "{e}");
        assert_eq!(decode("ok: é\n".as_bytes().to_vec()).unwrap(), "ok: é\n");
    }

    #[test]
    fn a_directory_and_a_fifo_are_refused_without_blocking() {
        let dir = std::env::temp_dir().join(format!("ridegen-source-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = read_source(&dir).unwrap_err();
        assert!(e.message.contains("a directory"), "{e}");
        let fifo = dir.join("model.yaml");
        let _ = std::fs::remove_file(&fifo);
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .map(|s| s.success());
        if matches!(made, Ok(true)) {
            // Opening a FIFO for reading would block until a writer comes: it must be refused
            // from its metadata alone.
            let e = read_source(&fifo).unwrap_err();
            assert!(e.message.contains("not a regular file"), "{e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
