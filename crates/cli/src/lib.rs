//! Shared pieces of the ABSRP command-line tools: error reporting and exit codes.
//!
//! Libraries never print or exit; the binaries own printing, progress and exit codes:
//! 0 success, 1 a computation that failed (no convergence), 2 bad input.

pub mod droplet;
pub mod fly;
pub mod kinetics;
pub mod land;
pub mod maps;
pub mod plots;
pub mod point;
pub mod sweep;

use absrp_thermo::ThermoError;

/// Exit code for invalid input (unknown species, malformed value, out-of-range parameter).
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit code for a computation that failed on valid input.
pub const EXIT_FAILED: i32 = 1;

/// An error with the exit code it maps to.
#[derive(Debug)]
pub struct CliError {
    pub code: i32,
    pub message: String,
}

impl CliError {
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            code: EXIT_BAD_INPUT,
            message: message.into(),
        }
    }
    pub fn failed(message: impl Into<String>) -> Self {
        Self {
            code: EXIT_FAILED,
            message: message.into(),
        }
    }
    /// The same error with `prefix: ` before its message (which case failed).
    pub fn context(mut self, prefix: impl std::fmt::Display) -> Self {
        self.message = format!("{prefix}: {}", self.message);
        self
    }
}

impl From<ThermoError> for CliError {
    fn from(e: ThermoError) -> Self {
        let code = match e {
            ThermoError::NoConvergence { .. } | ThermoError::Infeasible(_) => EXIT_FAILED,
            _ => EXIT_BAD_INPUT,
        };
        Self {
            code,
            message: e.to_string(),
        }
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        Self::failed(format!("i/o: {e}"))
    }
}

/// Serialize rows (serde structs) to CSV bytes with a header row.
pub fn csv_bytes<T: serde::Serialize>(
    rows: impl IntoIterator<Item = T>,
) -> Result<Vec<u8>, CliError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)
            .map_err(|e| CliError::failed(format!("csv: {e}")))?;
    }
    w.into_inner()
        .map_err(|e| CliError::failed(format!("csv: {e}")))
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
        Err(e) => exit_with(CliError::failed(format!(
            "cannot write to standard output: {e}"
        ))),
    }
}

/// Print a one-line error and exit with its code.
pub fn exit_with(e: CliError) -> ! {
    let line = e.message.lines().next().unwrap_or("").trim();
    eprintln!("error: {line}");
    std::process::exit(e.code)
}

/// Parse CLI arguments with clap. A usage error keeps all of clap's message (what is wrong,
/// the "did you mean" tip, the valid values, the usage line) joined into one line, exit 2;
/// `--help` and `--version` print normally.
pub fn parse_args<T: clap::Parser>() -> T {
    match T::try_parse() {
        Ok(v) => v,
        Err(e) => match e.kind() {
            clap::error::ErrorKind::DisplayHelp
            | clap::error::ErrorKind::DisplayVersion
            | clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
            _ => exit_with(CliError::input(one_line(&e.render().to_string()))),
        },
    }
}

/// A multi-line message as one line: trimmed non-empty lines joined by "; ", the leading
/// "error:" dropped.
pub fn one_line(text: &str) -> String {
    let parts: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let joined = parts.join("; ");
    let joined = joined.trim_start_matches("error:").trim();
    if joined.is_empty() {
        "invalid arguments".into()
    } else {
        joined.to_string()
    }
}
