//! Progress of long computations, reported to whoever shows it.

/// Receives the progress of a sweep, an optimisation, a simulation or a study's time domain. The command line
/// draws a progress bar; a library caller may log, or ignore it ([`NoProgress`]). Calls come
/// from worker threads, so an implementation must be `Sync`.
pub trait Progress: Sync {
    /// A computation of `total` steps starts, `done` of them already done (a resumed run).
    fn start(&self, _what: &str, _total: u64, _done: u64) {}
    /// `steps` more steps are done.
    fn advance(&self, _steps: u64) {}
    /// The computation ended.
    fn finish(&self) {}
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}
