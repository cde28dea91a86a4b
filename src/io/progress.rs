//! A progress bar with ETA on a terminal (stderr), and nothing when stderr is not a terminal.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

pub struct Progress {
    label: String,
    enabled: bool,
    started: Instant,
    last: Instant,
}

impl Progress {
    pub fn new(label: &str) -> Progress {
        let now = Instant::now();
        Progress {
            label: label.to_string(),
            enabled: std::io::stderr().is_terminal(),
            started: now,
            last: now - Duration::from_secs(1),
        }
    }

    /// Show `fraction` done (0..1) and a short note; at most a few times a second.
    pub fn update(&mut self, fraction: f64, note: &str) {
        if !self.enabled || self.last.elapsed() < Duration::from_millis(250) {
            return;
        }
        self.last = Instant::now();
        let f = fraction.clamp(0.0, 1.0);
        let elapsed = self.started.elapsed().as_secs_f64();
        let eta = if f > 1e-6 {
            elapsed * (1.0 - f) / f
        } else {
            f64::NAN
        };
        let width = 30;
        let filled = (f * width as f64) as usize;
        let bar: String = (0..width)
            .map(|i| if i < filled { '#' } else { '.' })
            .collect();
        eprint!(
            "\r{} [{bar}] {:5.1}% {note} ETA {:.0} s   ",
            self.label,
            100.0 * f,
            eta
        );
        let _ = std::io::stderr().flush();
    }

    pub fn finish(&mut self) {
        if self.enabled {
            eprintln!();
        }
    }
}
