//! Located problems in a model file.
//!
//! Loading and validation never stop at the first problem: every check runs, every problem is
//! collected as a [`Diagnostic`] with the file, line, column, key path and, where we can offer
//! one, a hint. The same diagnostics become compile errors in the proc macro.

use crate::yaml::Pos;
use std::fmt;
use std::sync::Arc;

/// How serious a diagnostic is. Errors make the model unusable; warnings do not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    /// The model cannot be derived.
    Error,
    /// Suspicious but usable.
    Warning,
}

/// One problem, located in the source file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// The file as the user named it (or `<inline>`).
    pub file: Arc<str>,
    /// Line and column (1-based) where the offending key or value starts.
    pub pos: Pos,
    /// Key path in the document, e.g. `bodies.trailer.mass`.
    pub path: String,
    /// What is wrong.
    pub message: String,
    /// How to fix it, when we know.
    pub hint: Option<String>,
    /// Other places in the same file that explain it (rustc's `note:`), e.g. the declaration
    /// of a parameter used with the wrong unit.
    pub notes: Vec<Note>,
}

/// A secondary location of a [`Diagnostic`], in the same file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Note {
    /// Where.
    pub pos: Pos,
    /// What is there.
    pub message: String,
}

impl fmt::Display for Diagnostic {
    /// rustc-like, e.g.
    ///
    /// ```text
    /// error: unknown body 'trailr'
    ///   --> models/x.yaml:12:11
    ///    = at: axles.axle_4.body
    ///    = hint: did you mean 'trailer'?
    /// ```
    ///
    /// and each note below, with its own location:
    ///
    /// ```text
    ///    = note: 'k_s' is declared here with unit N*s/mm (a damping coefficient)
    ///      --> models/x.yaml:15:3
    /// ```
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let level = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        write!(
            f,
            "{level}: {}\n  --> {}:{}:{}",
            self.message, self.file, self.pos.line, self.pos.column
        )?;
        if !self.path.is_empty() {
            write!(f, "\n   = at: {}", self.path)?;
        }
        if let Some(hint) = &self.hint {
            write!(f, "\n   = hint: {hint}")?;
        }
        for n in &self.notes {
            write!(
                f,
                "\n   = note: {}\n     --> {}:{}:{}",
                n.message, self.file, n.pos.line, n.pos.column
            )?;
        }
        Ok(())
    }
}

/// All the problems found in one model, errors first in file order.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Diagnostics {
    /// The problems, sorted by severity, then position.
    pub items: Vec<Diagnostic>,
}

impl Diagnostics {
    /// Whether any item is an error.
    pub fn has_errors(&self) -> bool {
        self.items.iter().any(|d| d.severity == Severity::Error)
    }

    /// Only the errors.
    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.items.iter().filter(|d| d.severity == Severity::Error)
    }

    /// Only the warnings.
    pub fn warnings(&self) -> impl Iterator<Item = &Diagnostic> {
        self.items.iter().filter(|d| d.severity == Severity::Warning)
    }

    pub(crate) fn sort(&mut self) {
        self.items.sort_by(|a, b| {
            (a.severity, a.pos.line, a.pos.column).cmp(&(b.severity, b.pos.line, b.pos.column))
        });
        self.items.dedup();
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let errors = self.errors().count();
        for (i, d) in self.items.iter().enumerate() {
            if i > 0 {
                f.write_str("\n")?;
            }
            write!(f, "{d}")?;
        }
        if errors > 0 {
            write!(
                f,
                "\n{errors} error{} in {}",
                if errors == 1 { "" } else { "s" },
                self.items.first().map_or("the model", |d| &*d.file)
            )?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}
