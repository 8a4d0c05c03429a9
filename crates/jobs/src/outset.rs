//! Transactional output sets: a job's files are whole or absent.
//!
//! A job that owns its `--out` directory (mc, sweep, explore, map generation, their shards and
//! merges) writes every file into a staging directory beside it
//! (`<parent>/.<name>.staging-<pid>`), adds `manifest.json` (every file's size and SHA-256, the
//! job, its config hash and seed, the tool version) and publishes the set in one step: on
//! Linux an atomic exchange of the staging and the old directory (`renameat2`
//! `RENAME_EXCHANGE`), elsewhere two renames (the old set moved aside, the new one moved in:
//! between them `--out` is absent, never mixed). The old set is then deleted.
//!
//! A run killed at any instant leaves either the old set or the new one (plus a hidden
//! staging directory that the next run into the same `--out` removes). A lock beside the
//! directory (`<parent>/.<name>.lock`, holding the writer's pid) refuses a second concurrent
//! run up front. A directory that holds files but no manifest is not replaced (it may be the
//! user's), and readers ([`verify`], `merge`) check every file against its manifest.

use crate::JobError;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The manifest's file name, at the root of every output set.
pub const MANIFEST_FILE: &str = "manifest.json";
/// The manifest format this tool writes and reads.
pub const FORMAT: &str = "absrp-output-set/1";

/// One file of a set.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileEntry {
    /// Path inside the set, `/`-separated.
    pub path: String,
    pub bytes: u64,
    /// SHA-256, hex.
    pub sha256: String,
}

/// `manifest.json`: what a set is and what it holds. No clock, host or pid: two runs of the
/// same job on the same inputs (or a merge and the unsharded run) write identical manifests.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub format: String,
    /// The job that wrote it ("mc", "mc-shard", "sweep", …).
    pub job: String,
    pub tool_version: String,
    /// FNV-1a of the job's input texts (the `config_hash` of its shards), hex.
    pub config_hash: String,
    pub seed: Option<u64>,
    /// Every file of the set but the manifest, sorted by path.
    pub files: Vec<FileEntry>,
    /// Job-specific fields (e.g. a map set's map list).
    #[serde(flatten)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

/// What a job states about its set when it publishes it.
#[derive(Debug, Clone, Default)]
pub struct SetInfo {
    pub job: String,
    pub config_hash: String,
    pub seed: Option<u64>,
    pub extra: serde_json::Map<String, serde_json::Value>,
}

impl SetInfo {
    pub fn new(job: &str, config_hash: String, seed: Option<u64>) -> Self {
        Self {
            job: job.into(),
            config_hash,
            seed,
            extra: Default::default(),
        }
    }
}

/// An output set being written: files go into [`OutputSet::dir`], [`OutputSet::commit`]
/// publishes them. Dropped without a commit (an error), it removes its staging directory and
/// lock and leaves the old set untouched.
#[derive(Debug)]
pub struct OutputSet {
    out: PathBuf,
    staging: PathBuf,
    lock: PathBuf,
    done: bool,
}

/// `out` made absolute and its parent created; `(parent, name)`.
fn split_out(out: &Path) -> Result<(PathBuf, String), JobError> {
    let bad = |why: &str| JobError::input(format!("--out {}: {why}", out.display()));
    let abs = if out.is_absolute() {
        out.to_path_buf()
    } else {
        std::env::current_dir()
            .map_err(|e| bad(&format!("no current directory: {e}")))?
            .join(out)
    };
    // resolve `.`/`..` and symbolic links as far as the path exists
    let mut existing = abs.as_path();
    let mut tail = Vec::new();
    let resolved = loop {
        match existing.canonicalize() {
            Ok(p) => break p,
            Err(_) => match (existing.parent(), existing.file_name()) {
                (Some(parent), Some(name)) => {
                    tail.push(name.to_os_string());
                    existing = parent;
                }
                _ => return Err(bad("cannot be resolved")),
            },
        }
    };
    let mut full = resolved;
    for t in tail.iter().rev() {
        if t == ".." || t == "." {
            return Err(bad(
                "names a directory through '..' that does not exist yet",
            ));
        }
        full.push(t);
    }
    let cwd = std::env::current_dir()
        .ok()
        .and_then(|c| c.canonicalize().ok());
    if cwd.as_deref() == Some(full.as_path()) {
        return Err(bad(
            "is the current directory; name a directory of its own (e.g. out/run)",
        ));
    }
    let (Some(parent), Some(name)) = (full.parent(), full.file_name()) else {
        return Err(bad(
            "needs a directory of its own, not the file system root",
        ));
    };
    std::fs::create_dir_all(parent)
        .map_err(|e| JobError::input(format!("cannot create {}: {e}", parent.display())))?;
    Ok((parent.to_path_buf(), name.to_string_lossy().into_owned()))
}

/// Whether process `pid` still runs (without a process table: assumed so).
fn alive(pid: u32) -> bool {
    let proc_dir = Path::new("/proc");
    !proc_dir.is_dir() || proc_dir.join(pid.to_string()).exists()
}

/// The pid in `.<name>.<what>-<pid>`.
fn marked_pid(entry: &str, name: &str, what: &str) -> Option<u32> {
    entry
        .strip_prefix(&format!(".{name}.{what}-"))?
        .parse()
        .ok()
}

impl OutputSet {
    /// Start a set that will replace `out`: take the lock (refused while another live run
    /// holds it), clear what killed runs left (their staging directories; a set moved aside
    /// and never replaced is moved back), refuse an `out` that holds files but is no set, and
    /// create an empty staging directory.
    pub fn begin(out: &Path) -> Result<Self, JobError> {
        let (parent, name) = split_out(out)?;
        let target = parent.join(&name);
        let lock = parent.join(format!(".{name}.lock"));
        take_lock(&lock, out)?;
        let set = OutputSet {
            out: target.clone(),
            staging: parent.join(format!(".{name}.staging-{}", std::process::id())),
            lock,
            done: false,
        };
        set.recover(&parent, &name);
        if target.exists() {
            if !target.is_dir() {
                return Err(JobError::input(format!(
                    "--out {}: is a file, not a directory",
                    out.display()
                )));
            }
            if !target.join(MANIFEST_FILE).is_file() && has_user_files(&target) {
                return Err(JobError::input(format!(
                    "--out {}: holds files but no {MANIFEST_FILE}, so it is not an output set \
                     this tool wrote (or one from before sets had manifests); it is not \
                     replaced: name a new or empty directory, or remove it",
                    out.display()
                )));
            }
        }
        if set.staging.exists() {
            let _ = std::fs::remove_dir_all(&set.staging);
        }
        std::fs::create_dir(&set.staging).map_err(|e| {
            JobError::failed(format!("cannot create {}: {e}", set.staging.display()))
        })?;
        Ok(set)
    }

    /// Where the job writes its files.
    pub fn dir(&self) -> &Path {
        &self.staging
    }

    /// Where the set will be (absolute).
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// The path a file written at `staged` (inside [`Self::dir`]) has once published.
    pub fn published(&self, staged: &str) -> String {
        match Path::new(staged).strip_prefix(&self.staging) {
            Ok(rel) => self.out.join(rel).display().to_string(),
            Err(_) => staged.to_string(),
        }
    }

    /// Write the manifest and publish the set; returns `files` (staged paths) as published.
    pub fn commit(mut self, info: SetInfo, files: &[String]) -> Result<Vec<String>, JobError> {
        let manifest = Manifest {
            format: FORMAT.into(),
            job: info.job,
            tool_version: env!("CARGO_PKG_VERSION").into(),
            config_hash: info.config_hash,
            seed: info.seed,
            files: entries(&self.staging)?,
            extra: info.extra,
        };
        let json = serde_json::to_vec_pretty(&manifest)
            .map_err(|e| JobError::failed(format!("cannot encode the manifest: {e}")))?;
        crate::write_file(&self.staging.join(MANIFEST_FILE), &json)?;
        self.publish()?;
        self.done = true;
        let _ = std::fs::remove_file(&self.lock);
        Ok(files.iter().map(|f| self.published(f)).collect())
    }

    /// Swap the staging directory in for `out` and delete the old set.
    fn publish(&self) -> Result<(), JobError> {
        let fail = |e: std::io::Error| {
            JobError::failed(format!("cannot publish {}: {e}", self.out.display()))
        };
        fault_point("staged");
        if !self.out.exists() {
            return std::fs::rename(&self.staging, &self.out).map_err(fail);
        }
        if !fault_armed("aside") && exchange(&self.staging, &self.out).is_ok() {
            // the staging path now holds the old set
            let _ = std::fs::remove_dir_all(&self.staging);
            return Ok(());
        }
        let aside = self.aside();
        std::fs::rename(&self.out, &aside).map_err(fail)?;
        fault_point("aside");
        if let Err(e) = std::fs::rename(&self.staging, &self.out) {
            let _ = std::fs::rename(&aside, &self.out);
            return Err(fail(e));
        }
        let _ = std::fs::remove_dir_all(&aside);
        Ok(())
    }

    fn aside(&self) -> PathBuf {
        let name = self
            .out
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        self.out
            .with_file_name(format!(".{name}.old-{}", std::process::id()))
    }

    /// Remove what dead runs left beside `out`: staging directories, and a set moved aside
    /// (moved back when `out` is missing, i.e. the run died between its two renames).
    fn recover(&self, parent: &Path, name: &str) {
        let Ok(entries) = std::fs::read_dir(parent) else {
            return;
        };
        for e in entries.flatten() {
            let entry = e.file_name().to_string_lossy().into_owned();
            if let Some(pid) = marked_pid(&entry, name, "staging") {
                if !alive(pid) {
                    let _ = std::fs::remove_dir_all(e.path());
                }
            } else if let Some(pid) = marked_pid(&entry, name, "old") {
                if !alive(pid) {
                    if !self.out.exists() {
                        let _ = std::fs::rename(e.path(), &self.out);
                    } else {
                        let _ = std::fs::remove_dir_all(e.path());
                    }
                }
            }
        }
    }
}

/// The set directory `out`, or `<root>/<stem>` without one (the default of a flight and of a
/// droplet or kinetics study).
pub fn set_dir(out: Option<&Path>, root: &str, stem: &str) -> PathBuf {
    out.map_or_else(|| Path::new(root).join(stem), Path::to_path_buf)
}

/// A one-shot study's output set (`absrp-map droplet`, `kinetics ignition|burn|profile`):
/// begun before the work, so a concurrent run into the same `--out` is refused at once; its
/// files are written into the staging directory ([`Study::path`]) and published whole, with
/// the manifest, by [`Study::publish`]. Dropped without publishing (an error), the old set
/// stays as it was.
pub struct Study {
    set: OutputSet,
    out: PathBuf,
    job: &'static str,
    config_hash: String,
    files: Vec<String>,
}

/// The identity of a job's inputs: FNV-1a over the texts, in order (each after its length),
/// as 16 hex digits.
pub fn inputs_hash(texts: &[&str]) -> String {
    let mut all = Vec::new();
    for t in texts {
        all.extend_from_slice(&(t.len() as u64).to_le_bytes());
        all.extend_from_slice(t.as_bytes());
    }
    format!("{:016x}", absrp_thermo::db::fnv1a64(&all))
}

impl Study {
    /// Begin the set `out` of study `job`, whose inputs (config text, options) are `inputs`.
    pub fn begin(out: &Path, job: &'static str, inputs: &[&str]) -> Result<Self, JobError> {
        Ok(Self {
            set: OutputSet::begin(out)?,
            out: out.to_path_buf(),
            job,
            config_hash: inputs_hash(inputs),
            files: Vec::new(),
        })
    }

    /// Where file `name` is written (in the staging directory); it is listed as published.
    pub fn path(&mut self, name: &str) -> PathBuf {
        self.files.push(self.out.join(name).display().to_string());
        self.set.dir().join(name)
    }

    /// The files as they are named once published, in the order they were asked for.
    pub fn files(&self) -> &[String] {
        &self.files
    }

    /// Publish the set with its manifest.
    pub fn publish(self) -> Result<(), JobError> {
        self.set
            .commit(SetInfo::new(self.job, self.config_hash, None), &[])?;
        Ok(())
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.staging);
            let _ = std::fs::remove_file(&self.lock);
        }
    }
}

/// Environment variable of the kill tests: `staged` aborts the process once the set is staged
/// with its manifest (before publishing), `aside` takes the two-rename path and aborts between
/// its renames. Never set in normal use.
pub const FAULT_ENV: &str = "ABSRP_FAULT_AT";

fn fault_armed(at: &str) -> bool {
    std::env::var(FAULT_ENV).is_ok_and(|v| v == at)
}

/// Abort here (no destructors, as a kill) when [`FAULT_ENV`] names `at`.
fn fault_point(at: &str) {
    if fault_armed(at) {
        std::process::abort();
    }
}

/// Create the lock file holding this pid; a lock of a dead process is taken over.
fn take_lock(lock: &Path, out: &Path) -> Result<(), JobError> {
    use std::io::Write;
    for _ in 0..3 {
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(lock)
        {
            Ok(mut f) => {
                let _ = write!(f, "{}", std::process::id());
                return Ok(());
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                let holder = std::fs::read_to_string(lock)
                    .ok()
                    .and_then(|s| s.trim().parse::<u32>().ok());
                match holder {
                    Some(pid) if alive(pid) && pid != std::process::id() => {
                        return Err(JobError::input(format!(
                            "--out {}: another run (pid {pid}) is writing it; wait for it or \
                             choose another --out",
                            out.display()
                        )))
                    }
                    // a dead writer's lock (or one being written this instant: retried)
                    _ => {
                        if holder.is_some() {
                            let _ = std::fs::remove_file(lock);
                        } else {
                            std::thread::sleep(std::time::Duration::from_millis(50));
                            if std::fs::read_to_string(lock).is_ok_and(|s| s.trim().is_empty()) {
                                let _ = std::fs::remove_file(lock);
                            }
                        }
                    }
                }
            }
            Err(e) => {
                return Err(JobError::input(format!(
                    "--out {}: cannot create the lock {}: {e}",
                    out.display(),
                    lock.display()
                )))
            }
        }
    }
    Err(JobError::input(format!(
        "--out {}: its lock {} could not be taken",
        out.display(),
        lock.display()
    )))
}

/// Whether `dir` holds anything but the temporary files of killed writes.
fn has_user_files(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|entries| {
        entries.flatten().any(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            crate::temp_pid(&n).is_none()
        })
    })
}

/// Atomic exchange of two directories (Linux `renameat2(RENAME_EXCHANGE)`).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).map_err(std::io::Error::from)
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}

fn sha256_hex(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// Every file under `root` (the manifest and temporary files excepted), sorted by path.
fn entries(root: &Path) -> Result<Vec<FileEntry>, JobError> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(d) = stack.pop() {
        let rd = std::fs::read_dir(&d)
            .map_err(|e| JobError::failed(format!("cannot list {}: {e}", d.display())))?;
        for e in rd.flatten() {
            let p = e.path();
            let ft = e
                .file_type()
                .map_err(|err| JobError::failed(format!("{}: {err}", p.display())))?;
            if ft.is_dir() {
                stack.push(p);
                continue;
            }
            let rel = rel_path(root, &p);
            let n = e.file_name().to_string_lossy().into_owned();
            if rel == MANIFEST_FILE || crate::temp_pid(&n).is_some() {
                continue;
            }
            let bytes = std::fs::read(&p)
                .map_err(|err| JobError::failed(format!("cannot read {}: {err}", p.display())))?;
            out.push(FileEntry {
                path: rel,
                bytes: bytes.len() as u64,
                sha256: sha256_hex(&bytes),
            });
        }
    }
    out.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(out)
}

fn rel_path(root: &Path, p: &Path) -> String {
    p.strip_prefix(root)
        .unwrap_or(p)
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// Most bytes a manifest may have (a corrupt one must not be read without bound).
const MAX_MANIFEST_BYTES: u64 = 64 << 20;

/// Read `dir`'s manifest and check every file it lists: present, of its size and SHA-256,
/// inside the set. Files the manifest does not list are allowed (e.g. `mc --replay` output).
pub fn verify(dir: &Path) -> Result<Manifest, JobError> {
    let p = dir.join(MANIFEST_FILE);
    let meta = std::fs::metadata(&p).map_err(|e| {
        JobError::input(format!(
            "{}: no {MANIFEST_FILE} ({e}): not a whole output set (its run was killed, or it \
             predates manifests)",
            dir.display()
        ))
    })?;
    if meta.len() > MAX_MANIFEST_BYTES {
        return Err(JobError::input(format!(
            "{}: {} bytes: needs <= {MAX_MANIFEST_BYTES} (a corrupt manifest)",
            p.display(),
            meta.len()
        )));
    }
    let text = crate::read_text(&p)?;
    let m: Manifest = serde_json::from_str(&text).map_err(|e| {
        JobError::input(format!(
            "{}: not a manifest: {}",
            p.display(),
            crate::one_line(&e.to_string())
        ))
    })?;
    if m.format != FORMAT {
        return Err(JobError::input(format!(
            "{}: format {:?}: this tool reads {FORMAT:?}",
            p.display(),
            crate::one_line(&m.format)
        )));
    }
    for f in &m.files {
        let rel = Path::new(&f.path);
        if f.path.is_empty()
            || rel.is_absolute()
            || rel
                .components()
                .any(|c| !matches!(c, std::path::Component::Normal(_)))
        {
            return Err(JobError::input(format!(
                "{}: lists {:?}, a path outside the set",
                p.display(),
                crate::one_line(&f.path)
            )));
        }
        let fp = dir.join(rel);
        let bytes = std::fs::read(&fp).map_err(|e| {
            JobError::input(format!(
                "{}: listed in its manifest but unreadable: {e}",
                fp.display()
            ))
        })?;
        let sha = sha256_hex(&bytes);
        if bytes.len() as u64 != f.bytes || sha != f.sha256 {
            return Err(JobError::input(format!(
                "{}: {} bytes, SHA-256 {}…; its manifest says {} bytes, {}…: the file changed \
                 after its run wrote it",
                fp.display(),
                bytes.len(),
                &sha[..12],
                f.bytes,
                f.sha256.get(..12).unwrap_or(&f.sha256)
            )));
        }
    }
    Ok(m)
}

/// `absrp-sweep verify DIRS...`: one line per whole set; the first set that is not whole is
/// the error.
pub fn verify_text(dirs: &[PathBuf]) -> Result<String, JobError> {
    let mut t = String::new();
    for d in dirs {
        let m = verify(d)?;
        let bytes: u64 = m.files.iter().map(|f| f.bytes).sum();
        t.push_str(&format!(
            "{}: whole {} set of {} files ({bytes} bytes), inputs {}, seed {}, tool {}\n",
            d.display(),
            crate::one_line(&m.job),
            m.files.len(),
            crate::one_line(&m.config_hash),
            m.seed.map_or("none".into(), |s| s.to_string()),
            crate::one_line(&m.tool_version)
        ));
    }
    Ok(t)
}

/// Add `name` with `bytes` to the published set `dir` (e.g. `mc --replay K`'s `run_K.csv`):
/// the file is written atomically and, when `dir` is a set, its manifest re-written to list
/// it (under the set's lock).
pub fn add_file(dir: &Path, name: &str, bytes: &[u8]) -> Result<PathBuf, JobError> {
    let (parent, dname) = split_out(dir)?;
    let lock = parent.join(format!(".{dname}.lock"));
    take_lock(&lock, dir)?;
    let res = (|| {
        std::fs::create_dir_all(dir)
            .map_err(|e| JobError::input(format!("cannot create {}: {e}", dir.display())))?;
        let p = dir.join(name);
        crate::write_file(&p, bytes)?;
        let mp = dir.join(MANIFEST_FILE);
        if mp.is_file() {
            let mut m = verify(dir)?;
            m.files.retain(|f| f.path != name);
            m.files.push(FileEntry {
                path: name.into(),
                bytes: bytes.len() as u64,
                sha256: sha256_hex(bytes),
            });
            m.files.sort_by(|a, b| a.path.cmp(&b.path));
            let json = serde_json::to_vec_pretty(&m)
                .map_err(|e| JobError::failed(format!("cannot encode the manifest: {e}")))?;
            crate::write_file(&mp, &json)?;
        }
        Ok(p)
    })();
    let _ = std::fs::remove_file(&lock);
    res
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("absrp-outset-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn write_set(out: &Path, files: &[(&str, &str)]) -> Vec<String> {
        let set = OutputSet::begin(out).unwrap();
        let mut staged = Vec::new();
        for (n, body) in files {
            let p = set.dir().join(n);
            crate::write_file(&p, body.as_bytes()).unwrap();
            staged.push(p.display().to_string());
        }
        set.commit(SetInfo::new("test", "00".into(), Some(7)), &staged)
            .unwrap()
    }

    #[test]
    fn a_new_set_replaces_the_old_one_whole() {
        let d = tmp("replace");
        let out = d.join("set");
        let published = write_set(&out, &[("a.csv", "1"), ("sub/b.txt", "two")]);
        assert_eq!(published[1], out.join("sub/b.txt").display().to_string());
        let m = verify(&out).unwrap();
        assert_eq!(m.seed, Some(7));
        assert_eq!(
            m.files.iter().map(|f| f.path.as_str()).collect::<Vec<_>>(),
            ["a.csv", "sub/b.txt"]
        );
        // the second set has no b.txt: none of the first set's files survive
        write_set(&out, &[("a.csv", "3")]);
        assert_eq!(std::fs::read_to_string(out.join("a.csv")).unwrap(), "3");
        assert!(!out.join("sub").exists());
        assert_eq!(verify(&out).unwrap().files.len(), 1);
        // nothing left beside it
        let beside: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(beside, ["set"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_abandoned_set_leaves_the_old_one_untouched() {
        let d = tmp("abandon");
        let out = d.join("set");
        write_set(&out, &[("a.csv", "old")]);
        {
            let set = OutputSet::begin(&out).unwrap();
            crate::write_file(&set.dir().join("a.csv"), b"new").unwrap();
            // dropped: an error before the commit
        }
        assert_eq!(std::fs::read_to_string(out.join("a.csv")).unwrap(), "old");
        verify(&out).unwrap();
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_live_lock_refuses_and_a_dead_one_is_taken_over() {
        let d = tmp("lock");
        let out = d.join("set");
        // pid 1 is alive on every Linux system
        if Path::new("/proc/1").exists() {
            std::fs::write(d.join(".set.lock"), "1").unwrap();
            let e = OutputSet::begin(&out).unwrap_err();
            assert!(e.is_input());
            assert!(e.message.contains("another run (pid 1)"), "{}", e.message);
        }
        // a pid that cannot be running
        std::fs::write(d.join(".set.lock"), "4294967294").unwrap();
        std::fs::create_dir_all(d.join(".set.staging-4294967294")).unwrap();
        write_set(&out, &[("a.csv", "1")]);
        assert!(!d.join(".set.lock").exists());
        assert!(!d.join(".set.staging-4294967294").exists());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_set_moved_aside_by_a_killed_run_is_restored() {
        let d = tmp("aside");
        let out = d.join("set");
        write_set(&out, &[("a.csv", "old")]);
        std::fs::rename(&out, d.join(".set.old-4294967294")).unwrap();
        let set = OutputSet::begin(&out).unwrap();
        assert_eq!(std::fs::read_to_string(out.join("a.csv")).unwrap(), "old");
        drop(set);
        verify(&out).unwrap();
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_directory_of_other_files_is_not_replaced() {
        let d = tmp("foreign");
        let out = d.join("mine");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("thesis.tex"), "keep me").unwrap();
        let e = OutputSet::begin(&out).unwrap_err();
        assert!(e.message.contains("no manifest.json"), "{}", e.message);
        assert_eq!(
            std::fs::read_to_string(out.join("thesis.tex")).unwrap(),
            "keep me"
        );
        // temporary files of killed writes do not count as the user's
        let empty = d.join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        std::fs::write(empty.join(".runs.csv.tmp-4294967294"), "x").unwrap();
        write_set(&empty, &[("a.csv", "1")]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn verify_catches_every_edit() {
        let d = tmp("verify");
        let out = d.join("set");
        write_set(&out, &[("a.csv", "1,2,3"), ("b.bin", "xyz")]);
        std::fs::write(out.join("a.csv"), "1,2,4").unwrap();
        let e = verify(&out).unwrap_err();
        assert!(e.message.contains("a.csv") && e.message.contains("changed"));
        std::fs::write(out.join("a.csv"), "1,2,3").unwrap();
        std::fs::remove_file(out.join("b.bin")).unwrap();
        assert!(verify(&out).unwrap_err().message.contains("b.bin"));
        std::fs::write(out.join("b.bin"), "xyz").unwrap();
        verify(&out).unwrap();
        // a manifest pointing outside the set
        let mp = out.join(MANIFEST_FILE);
        let text = std::fs::read_to_string(&mp).unwrap();
        std::fs::write(&mp, text.replace("\"b.bin\"", "\"../b.bin\"")).unwrap();
        assert!(verify(&out)
            .unwrap_err()
            .message
            .contains("outside the set"));
        std::fs::remove_file(&mp).unwrap();
        assert!(verify(&out)
            .unwrap_err()
            .message
            .contains("no manifest.json"));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_added_file_joins_the_manifest() {
        let d = tmp("add");
        let out = d.join("set");
        write_set(&out, &[("a.csv", "1")]);
        add_file(&out, "run_3.csv", b"t,h\n").unwrap();
        let m = verify(&out).unwrap();
        assert_eq!(m.files.len(), 2);
        assert!(m.files.iter().any(|f| f.path == "run_3.csv"));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn the_current_directory_and_the_root_are_refused() {
        assert!(OutputSet::begin(Path::new(".")).is_err());
        assert!(OutputSet::begin(Path::new("/")).is_err());
    }
}
