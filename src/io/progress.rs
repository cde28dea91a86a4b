//! Progress on a terminal (stderr) with `indicatif`: one bar for a run, for settling or for
//! a whole study with its ETA, and one more per running item of a parallel study (a sweep's
//! frequencies). When stderr is not a terminal (a log under nohup, CI, Slurm) no bar is drawn;
//! instead a plain line with the same numbers is written at most once a minute, so a log of a
//! long run still says how far it is.

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// How often a log (stderr not a terminal) gets a progress line.
const LOG_EVERY: Duration = Duration::from_secs(60);

/// Plain progress lines for a log: `due()` is true at most once every [`LOG_EVERY`], and never
/// on a terminal, where the bars are drawn.
struct LogLines {
    last: Option<Instant>,
}

impl LogLines {
    fn new() -> LogLines {
        let last = (!std::io::stderr().is_terminal()).then(Instant::now);
        LogLines { last }
    }

    fn due(&mut self) -> bool {
        match self.last {
            Some(t) if t.elapsed() >= LOG_EVERY => {
                self.last = Some(Instant::now());
                true
            }
            _ => false,
        }
    }
}

/// Bars count in thousandths: the callers know fractions, not items.
const SCALE: u64 = 1000;

fn style() -> ProgressStyle {
    ProgressStyle::with_template("{prefix:>14} [{bar:30}] {percent:>3}% {msg} ETA {eta}")
        .expect("a valid template")
        .progress_chars("#>.")
}

fn bar(label: &str) -> ProgressBar {
    let b = ProgressBar::with_draw_target(Some(SCALE), ProgressDrawTarget::hidden());
    b.set_style(style());
    b.set_prefix(label.to_string());
    b
}

/// One bar (a run, settling).
pub struct Progress {
    bar: ProgressBar,
    label: String,
    log: LogLines,
}

impl Progress {
    pub fn new(label: &str) -> Progress {
        let b = bar(label);
        // indicatif draws on stderr only when it is a terminal.
        b.set_draw_target(ProgressDrawTarget::stderr());
        Progress {
            bar: b,
            label: label.to_string(),
            log: LogLines::new(),
        }
    }

    /// Show `fraction` done (0..1) and a short note.
    pub fn update(&mut self, fraction: f64, note: &str) {
        self.bar
            .set_position((fraction.clamp(0.0, 1.0) * SCALE as f64) as u64);
        self.bar.set_message(note.to_string());
        if self.log.due() {
            eprintln!(
                "{}: {:.1} % {note}",
                self.label,
                100.0 * fraction.clamp(0.0, 1.0)
            );
        }
    }

    pub fn finish(&mut self) {
        self.bar.finish();
    }
}

/// A whole study's bar and one per running item, e.g. "14.500 Hz".
pub struct StudyProgress {
    multi: MultiProgress,
    total: ProgressBar,
    items: Vec<ProgressBar>,
    label: String,
    log: LogLines,
}

impl StudyProgress {
    /// `label` for the whole; `slots` bars for the items that run at once.
    pub fn new(label: &str, slots: usize) -> StudyProgress {
        let multi = MultiProgress::with_draw_target(ProgressDrawTarget::stderr());
        let total = multi.add(bar(label));
        let items = (0..slots).map(|_| multi.add(bar(""))).collect();
        StudyProgress {
            multi,
            total,
            items,
            label: label.to_string(),
            log: LogLines::new(),
        }
    }

    /// The whole at `fraction`, and slot `k` running `running[k]` = (name, fraction) or idle.
    pub fn update(&mut self, fraction: f64, running: &[Option<(String, f64)>]) {
        self.total
            .set_position((fraction.clamp(0.0, 1.0) * SCALE as f64) as u64);
        for (b, r) in self.items.iter().zip(running) {
            match r {
                Some((name, f)) => {
                    b.set_prefix(name.clone());
                    b.set_position((f.clamp(0.0, 1.0) * SCALE as f64) as u64);
                }
                None => {
                    b.set_prefix("idle");
                    b.set_position(0);
                }
            }
        }
        if self.log.due() {
            let items: Vec<String> = running
                .iter()
                .flatten()
                .map(|(name, f)| format!("{name} {:.1} %", 100.0 * f.clamp(0.0, 1.0)))
                .collect();
            let running = if items.is_empty() {
                String::new()
            } else {
                format!(" ({})", items.join(", "))
            };
            eprintln!(
                "{}: {:.1} %{running}",
                self.label,
                100.0 * fraction.clamp(0.0, 1.0)
            );
        }
    }

    /// A line on stderr above the bars (a finished item's report), without breaking them.
    pub fn println(&self, line: &str) {
        if self.total.is_hidden() || self.multi.println(line).is_err() {
            eprintln!("{line}");
        }
    }

    pub fn finish(&mut self) {
        for b in &self.items {
            b.finish_and_clear();
        }
        self.total.finish();
    }
}
