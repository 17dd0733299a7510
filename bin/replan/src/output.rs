//! Where human and machine output go.

use std::io::Write;

/// Prints one JSON value on stdout.
pub fn print_json(v: &impl serde::Serialize) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    serde_json::to_writer(&mut out, v)?;
    writeln!(out)?;
    Ok(())
}

/// Writes text to stdout.
pub fn print_text(s: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(s.as_bytes())?;
    if !s.ends_with('\n') {
        writeln!(out)?;
    }
    Ok(())
}

/// A progress bar on a terminal; hidden when stderr is not a terminal (CI) or when `quiet`.
pub fn progress(len: u64, msg: &str, quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg:>24} [{elapsed_precise}] {wide_bar} {pos}/{len} ({eta})",
    ) {
        pb.set_style(style);
    }
    pb.set_message(msg.to_owned());
    pb
}

/// A library's text with its setting references spelled as flags.
fn spell(text: &str) -> String {
    replan_pomdp::spell_refs(text, &crate::failure::flag)
}

/// Progress of replan-run's job runners: one bar per phase, lines on stdout.
pub struct Bars {
    quiet: bool,
    bar: std::sync::Mutex<Option<indicatif::ProgressBar>>,
}

impl Bars {
    /// Bars unless `quiet` (or stderr is not a terminal).
    pub fn new(quiet: bool) -> Self {
        Self {
            quiet,
            bar: std::sync::Mutex::new(None),
        }
    }

    fn with(&self, f: impl FnOnce(&mut Option<indicatif::ProgressBar>)) {
        // A poisoned lock only loses a progress bar.
        if let Ok(mut b) = self.bar.lock() {
            f(&mut b);
        }
    }
}

impl replan_run::Reporter for Bars {
    fn begin(&self, total: u64, label: &str) {
        let quiet = self.quiet;
        self.with(|b| *b = Some(progress(total, label, quiet)));
    }

    fn tick(&self) {
        self.with(|b| {
            if let Some(b) = b {
                b.inc(1);
            }
        });
    }

    fn advance(&self, n: u64) {
        self.with(|b| {
            if let Some(b) = b {
                b.inc(n);
            }
        });
    }

    fn message(&self, text: &str) {
        self.with(|b| {
            if let Some(b) = b {
                b.set_message(text.to_owned());
            }
        });
    }

    fn end(&self) {
        self.with(|b| {
            if let Some(b) = b.take() {
                b.finish_and_clear();
            }
        });
    }

    fn line(&self, text: &str) {
        let text = &spell(text);
        // Stdout closed (e.g. a pipe to head) only loses the line.
        let mut printed = false;
        // Above a visible bar, not through it.
        self.with(|b| {
            if let Some(b) = b.as_ref().filter(|b| !b.is_hidden()) {
                b.suspend(|| drop(print_text(text)));
                printed = true;
            }
        });
        if !printed {
            let _ = print_text(text);
        }
    }

    #[allow(clippy::print_stderr)] // warnings go to stderr, quiet or not
    fn note(&self, text: &str) {
        eprintln!("{}", spell(text));
    }
}
