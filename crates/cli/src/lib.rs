#![doc = include_str!("../README.md")]

pub use absrp_jobs::{one_line, ErrorKind, JobError};

/// Exit code for invalid input (unknown species, malformed value, out-of-range parameter).
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit code for a computation that failed on valid input.
pub const EXIT_FAILED: i32 = 1;

/// The exit code of a job's error: [`EXIT_BAD_INPUT`] for input errors, else [`EXIT_FAILED`].
pub fn exit_code(e: &JobError) -> i32 {
    match e.kind {
        ErrorKind::Input => EXIT_BAD_INPUT,
        ErrorKind::Failed => EXIT_FAILED,
    }
}

/// A progress bar on standard error for a job's [`absrp_jobs::Observe`] reports (hidden with
/// `--quiet`). The bar shows the job's name, the units done of the total and the time left.
pub struct Bar {
    bar: indicatif::ProgressBar,
    shown: bool,
}

impl Bar {
    /// A bar (`shown = false`: nothing is drawn).
    pub fn new(shown: bool) -> Self {
        Self {
            bar: indicatif::ProgressBar::hidden(),
            shown,
        }
    }
}

impl absrp_jobs::Observe for Bar {
    fn begin(&self, job: &str, unit: &str, total: usize) {
        if self.shown {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
        self.bar.set_length(total as u64);
        self.bar.set_position(0);
        let template =
            format!("{{msg:>10}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{elapsed}}, {{eta}} left)");
        self.bar.set_style(
            indicatif::ProgressStyle::with_template(&template)
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        self.bar.set_message(job.to_string());
    }
    fn progress(&self, done: usize) {
        self.bar.set_position(done as u64);
    }
    fn end(&self) {
        self.bar.finish_and_clear();
    }
}

/// Print a command's text result on standard output. A closed pipe (`| head`) ends the
/// program quietly with success, as for other command-line tools; any other write error
/// (a full disk, `> /dev/full`) is a one-line error with exit code 1. Never panics.
pub fn print_out(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let r = writeln!(out, "{}", text.trim_end()).and_then(|_| out.flush());
    match r {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => exit_with(JobError::failed(format!(
            "cannot write to standard output: {e}"
        ))),
    }
}

/// Print a one-line error and exit with its code.
pub fn exit_with(e: JobError) -> ! {
    let line = e.message.lines().next().unwrap_or("").trim();
    eprintln!("error: {line}");
    std::process::exit(exit_code(&e))
}

/// Parse CLI arguments with clap. A usage error keeps all of clap's message (what is wrong,
/// the "did you mean" tip, the valid values, the usage line) joined into one line, exit 2;
/// `--help` and `--version` print normally.
pub fn parse_args<T: clap::Parser>() -> T {
    match T::try_parse() {
        Ok(v) => v,
        Err(e) => match e.kind() {
            clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion => {
                e.exit()
            }
            // a missing subcommand: one line naming the choices, not the whole help
            clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                let help = e.render().to_string();
                let usage = help
                    .lines()
                    .find(|l| l.trim_start().starts_with("Usage:"))
                    .unwrap_or("")
                    .trim();
                let commands: Vec<&str> = help
                    .lines()
                    .skip_while(|l| !l.starts_with("Commands:"))
                    .skip(1)
                    .take_while(|l| !l.trim().is_empty())
                    .filter_map(|l| l.split_whitespace().next())
                    .filter(|c| *c != "help")
                    .collect();
                exit_with(JobError::input(format!(
                    "a subcommand is required: {}; {usage}; more with --help",
                    commands.join(", ")
                )))
            }
            _ => exit_with(JobError::input(one_line(&e.render().to_string()))),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn multi_line_messages_become_one() {
        assert_eq!(
            one_line("error: bad\n\n  tip: x\nUsage: y\n"),
            "bad; tip: x; Usage: y"
        );
    }
}
