//! The terminal progress bar behind [`ridegen_analysis::variation::Progress`].

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use ridegen_analysis::variation::Progress;
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// An indicatif bar on stderr, drawn only when stderr is a terminal and only once the work has
/// run for a second (short runs and logs stay quiet).
#[derive(Debug)]
pub struct TerminalProgress {
    bar: ProgressBar,
    show: bool,
    began: Mutex<Instant>,
}

impl TerminalProgress {
    /// A bar that shows on a terminal.
    pub fn new() -> Self {
        TerminalProgress {
            bar: ProgressBar::hidden(),
            show: std::io::stderr().is_terminal(),
            began: Mutex::new(Instant::now()),
        }
    }
}

impl Default for TerminalProgress {
    fn default() -> Self {
        Self::new()
    }
}

impl Progress for TerminalProgress {
    fn start(&self, what: &str, total: u64, done: u64) {
        self.bar.set_draw_target(ProgressDrawTarget::hidden());
        self.bar.reset();
        self.bar.set_length(total);
        self.bar.set_position(done);
        if let Ok(style) = ProgressStyle::with_template(&format!(
            "{what}: {{wide_bar}} {{pos}}/{{len}}  {{per_sec}}  ETA {{eta}}"
        )) {
            self.bar.set_style(style);
        }
        if let Ok(mut t) = self.began.lock() {
            *t = Instant::now();
        }
    }

    fn advance(&self, steps: u64) {
        self.bar.inc(steps);
        let late = self
            .began
            .lock()
            .map(|t| t.elapsed() > Duration::from_secs(1))
            .unwrap_or(false);
        if self.show && late && self.bar.is_hidden() {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
