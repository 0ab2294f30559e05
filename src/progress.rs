//! Progress of long commands.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// Progress of a long command: a bar on a terminal; in a log (stderr not a terminal,
/// where the bar would stay hidden) a line every few seconds and at the last step, unless
/// the command prints its own (a line per step made a 384-run check 384 lines).
pub struct Progress {
    bar: ProgressBar,
    what: &'static str,
    len: usize,
    start: std::time::Instant,
    log_lines: bool,
    /// When the last log line was printed.
    logged: std::cell::Cell<Option<std::time::Instant>>,
}

/// The least time between two log lines.
const LOG_EVERY: std::time::Duration = std::time::Duration::from_secs(5);

impl Progress {
    pub fn new(len: usize, what: &'static str) -> Self {
        let bar = if std::io::stderr().is_terminal() {
            ProgressBar::new(len as u64)
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(
            ProgressStyle::with_template(&format!(
                "{{bar:40}} {{pos}}/{{len}} {what}, {{elapsed}} elapsed, eta {{eta}}"
            ))
            .unwrap(),
        );
        Progress {
            bar,
            what,
            len,
            start: std::time::Instant::now(),
            log_lines: true,
            logged: std::cell::Cell::new(None),
        }
    }
    /// For a command that prints a line per step itself.
    pub fn without_log_lines(mut self) -> Self {
        self.log_lines = false;
        self
    }
    /// Prints a line to stdout without tearing the bar.
    pub fn println(&self, line: &str) {
        self.bar.suspend(|| println!("{line}"));
    }
    pub fn set(&self, done: usize) {
        if self.bar.is_hidden() {
            let due = self.logged.get().is_none_or(|t| t.elapsed() >= LOG_EVERY);
            if !self.log_lines || !(due || done >= self.len) {
                return;
            }
            self.logged.set(Some(std::time::Instant::now()));
            eprintln!(
                "{done}/{} {}, {:.0} s elapsed",
                self.len,
                self.what,
                self.start.elapsed().as_secs_f64()
            );
        } else {
            self.bar.set_position(done as u64);
        }
    }
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
