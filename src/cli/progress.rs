//! The one progress line of `run`, `eval` and `optimize`: redrawn in place on a terminal's
//! standard error (indicatif, at most 10 times a second), nothing when standard error is not a
//! terminal.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    pub fn new() -> Progress {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr_with_hz(10));
        bar.set_style(ProgressStyle::with_template("{msg}").unwrap_or_else(|_| ProgressStyle::default_spinner()));
        Progress { bar }
    }

    /// Whether the line is drawn (standard error is a terminal).
    pub fn drawn(&self) -> bool {
        !self.bar.is_hidden()
    }

    /// Shows `text` as the line.
    pub fn show(&self, text: String) {
        self.bar.set_message(text);
    }

    /// Prints `line` on standard error above the progress line (which stays).
    pub fn println(&self, line: String) {
        if self.drawn() {
            self.bar.println(line);
        } else {
            super::say(&line);
        }
    }

    /// Removes the line, before anything else is printed.
    pub fn clear(&self) {
        self.bar.finish_and_clear();
    }
}
