#![doc = include_str!("../README.md")]

pub mod driver;
pub mod droplet;
pub mod explore;
pub mod fly;
pub mod kinetics;
pub mod land;
pub mod maps;
pub mod mc;
mod mcap_out;
pub mod merge;
pub mod outset;
pub mod plots;
pub mod point;
pub mod shard;
pub mod subsystems;
pub mod sweep;
pub mod sweep_maps;
pub mod sweep_shard;

pub use driver::{Observe, Quiet};

use absrp_thermo::ThermoError;

/// Whose fault a failed job is: the caller's input, or a computation (or the file system)
/// that failed on valid input. The command-line tools map them to exit codes 2 and 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// Invalid input: unknown species, malformed value, out-of-range parameter, a corrupt
    /// file given as input.
    Input,
    /// A computation that failed on valid input (no convergence), or an output that could
    /// not be written.
    Failed,
}

/// A job's error: its kind and a one-line message naming the field, file or case.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct JobError {
    pub kind: ErrorKind,
    pub message: String,
}

impl JobError {
    /// An input error.
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            kind: ErrorKind::Input,
            message: message.into(),
        }
    }
    /// A failed computation or output.
    pub fn failed(message: impl Into<String>) -> Self {
        Self {
            kind: ErrorKind::Failed,
            message: message.into(),
        }
    }
    /// Whether the input was at fault.
    pub fn is_input(&self) -> bool {
        self.kind == ErrorKind::Input
    }
    /// The same error with `prefix: ` before its message (which case failed).
    pub fn context(mut self, prefix: impl std::fmt::Display) -> Self {
        self.message = format!("{prefix}: {}", self.message);
        self
    }
}

impl From<ThermoError> for JobError {
    fn from(e: ThermoError) -> Self {
        match e {
            ThermoError::NoConvergence { .. } | ThermoError::Infeasible(_) => {
                Self::failed(e.to_string())
            }
            _ => Self::input(e.to_string()),
        }
    }
}

impl From<std::io::Error> for JobError {
    fn from(e: std::io::Error) -> Self {
        Self::failed(format!("i/o: {e}"))
    }
}

/// Read a TOML config file into `T`: unreadable file, malformed TOML, unknown keys, wrong
/// types and non-finite numbers are one-line input errors naming the file and the field.
pub fn read_toml<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> Result<T, JobError> {
    let text = read_text(path)?;
    absrp_core::parse_toml(&text).map_err(|e| JobError::input(format!("{}: {e}", path.display())))
}

/// A config file's text (an unreadable file is an input error).
pub fn read_text(path: &std::path::Path) -> Result<String, JobError> {
    std::fs::read_to_string(path)
        .map_err(|e| JobError::input(format!("cannot read config {}: {e}", path.display())))
}

/// The mark in the names of temporary output files: `.<name>.tmp-<pid>` (and `.png` after
/// it for plots), renamed to `<name>` when whole.
pub const TEMP_MARK: &str = ".tmp-";

/// Write an output file atomically (temporary name, then rename); a failure (full disk,
/// read-only directory) is a one-line error naming the file, exit 1.
pub fn write_file(path: &std::path::Path, bytes: &[u8]) -> Result<(), JobError> {
    absrp_core::write_atomic(path, bytes, true).map_err(|e| match e {
        absrp_core::WriteError::Io { source, .. } => {
            JobError::failed(format!("cannot write {}: {source}", path.display()))
        }
        other => JobError::failed(other.to_string()),
    })
}

/// Remove the temporary files that killed runs left in `dir` (those whose process is gone;
/// without a process table, those older than a day). Errors are ignored: cleaning is a
/// courtesy, never a reason to fail.
pub fn clean_stale_temps(dir: &std::path::Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let me = std::process::id();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = temp_pid(&name) else {
            continue;
        };
        let proc_dir = std::path::Path::new("/proc");
        let gone = if proc_dir.is_dir() {
            pid != me && !proc_dir.join(pid.to_string()).exists()
        } else {
            e.metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age.as_secs() > 86_400)
        };
        if gone {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// The process id in a temporary file's name `.<name>.tmp-<pid>[.png|.svg]`.
pub(crate) fn temp_pid(name: &str) -> Option<u32> {
    if !name.starts_with('.') {
        return None;
    }
    let (_, tail) = name.rsplit_once(TEMP_MARK)?;
    let digits = tail
        .strip_suffix(".png")
        .or_else(|| tail.strip_suffix(".svg"))
        .unwrap_or(tail);
    digits.parse().ok()
}

/// Run `work` on a rayon pool of `threads` workers (None: the global pool, all cores).
pub fn in_pool<T: Send>(
    threads: Option<usize>,
    work: impl FnOnce() -> Result<T, JobError> + Send,
) -> Result<T, JobError> {
    match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| JobError::failed(format!("thread pool: {e}")))?
            .install(work),
        None => work(),
    }
}

/// Serialize rows (serde structs) to CSV bytes with a header row.
pub fn csv_bytes<T: serde::Serialize>(
    rows: impl IntoIterator<Item = T>,
) -> Result<Vec<u8>, JobError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)
            .map_err(|e| JobError::failed(format!("csv: {e}")))?;
    }
    w.into_inner()
        .map_err(|e| JobError::failed(format!("csv: {e}")))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_are_recognised() {
        assert_eq!(temp_pid(".summary.csv.tmp-123"), Some(123));
        assert_eq!(temp_pid(".plot.png.tmp-77.png"), Some(77));
        assert_eq!(temp_pid("summary.csv"), None);
        assert_eq!(temp_pid(".hidden"), None);
        assert_eq!(temp_pid(".a.tmp-x"), None);
    }

    #[test]
    fn stale_temporaries_are_removed_live_ones_kept() {
        let d = std::env::temp_dir().join(format!("absrp-clean-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        // a pid far above any pid_max is never alive
        let stale = d.join(".a.csv.tmp-4294967");
        let mine = d.join(format!(".b.csv.tmp-{}", std::process::id()));
        let keep = d.join("a.csv");
        for f in [&stale, &mine, &keep] {
            std::fs::write(f, b"x").unwrap();
        }
        clean_stale_temps(&d);
        assert!(!stale.exists() && mine.exists() && keep.exists());
        let _ = std::fs::remove_dir_all(&d);
    }
}
