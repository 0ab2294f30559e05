//! Progress of long commands.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// Progress of a long command: a bar on a terminal; in a log (stderr not a terminal,
/// where the bar would stay hidden) one line per step, unless the command prints its own.
pub struct Progress {
    bar: ProgressBar,
    what: &'static str,
    len: usize,
    start: std::time::Instant,
    log_lines: bool,
}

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
            if !self.log_lines {
                return;
            }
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
