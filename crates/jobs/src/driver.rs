//! The one driver every study runs through: threads, shards, output sets, merge, resume and
//! progress.
//!
//! A study (sweep, Monte Carlo, exploration, map generation) is a [`Job`]: a number of work
//! items, a way to run the ones a shard owns, and a way to write a whole set or one shard's
//! data. [`run`] does the rest the same way for every job:
//!
//! 1. locks the output set (`--out`) before any work, so a concurrent run is refused at once;
//! 2. with `resume`, returns at once when `--out` already holds a verified set of the same
//!    job, inputs, seed and shard;
//! 3. picks the items the shard owns (every `count`-th one; all without a shard);
//! 4. runs them on a pool of `threads` workers, reporting progress to an [`Observe`];
//! 5. writes a whole set (its files, then the manifest) or a shard's data and `shard.json`,
//!    and publishes it in one atomic step ([`crate::outset`]).
//!
//! [`merge`] joins shards: it verifies every shard ([`crate::shard::read_shards`]), rebuilds
//! the job and its whole output from them ([`SetJob::from_shards`]) and writes the set an
//! unsharded run writes, byte for byte.
//!
//! Libraries never print: progress goes to the caller's [`Observe`] (the command-line tools
//! draw a bar; [`Quiet`] draws nothing).

use crate::outset::{OutputSet, SetInfo, MANIFEST_FILE};
use crate::shard::{read_shards, Shard, ShardInfo, SHARD_FILE};
use crate::JobError;
use absrp_propmap::MapSource;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Receives a job's progress. Every method has an empty default; implementations must be
/// cheap and thread-safe (items finish on any worker).
pub trait Observe: Sync {
    /// Work starts: `total` units (`unit`: "runs", "designs", …) of job `job`.
    fn begin(&self, job: &str, unit: &str, total: usize) {
        let _ = (job, unit, total);
    }
    /// `done` units of the total are finished (non-decreasing).
    fn progress(&self, done: usize) {
        let _ = done;
    }
    /// Work ended, successfully or not.
    fn end(&self) {}
}

/// An observer that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct Quiet;

impl Observe for Quiet {}

/// What a job's set and shards are: the manifest's job names, the hash of its inputs, its
/// seed, and the input texts a shard stores for `merge`.
#[derive(Debug, Clone)]
pub struct Identity {
    /// The manifest job name of a whole set ("mc").
    pub set: &'static str,
    /// The kind in a shard's `shard.json` (and its manifest's job name).
    pub shard_kind: &'static str,
    /// FNV-1a of the job's input texts ([`crate::shard::inputs_hash`]).
    pub config_hash: String,
    /// The seed of its random draws, if it has any.
    pub seed: Option<u64>,
    /// Input texts a shard keeps, by name ("config", "mission").
    pub inputs: BTreeMap<String, String>,
}

impl Identity {
    fn set_info(&self, job: &str) -> SetInfo {
        SetInfo::new(job, self.config_hash.clone(), self.seed)
    }
}

/// What [`Job::run`] is given besides the job.
pub struct Work<'a> {
    /// The items to run, ascending.
    pub owned: &'a [usize],
    /// Whether this is a shard (a 1/1 shard too): its outputs are merged later.
    pub sharded: bool,
    /// Report `done` progress units (of [`Job::progress_total`]).
    pub progress: &'a (dyn Fn(usize) + Sync),
}

impl Work<'_> {
    /// Whether item `k` is one of this run's.
    pub fn owns(&self, k: usize) -> bool {
        self.owned.binary_search(&k).is_ok()
    }
}

/// A whole set as its job wrote it into the staging directory.
pub struct Written<S> {
    /// The job's reduction (what its text summary reports).
    pub summary: S,
    /// Every file written, as staged paths (the manifest lists all files in the set anyway).
    pub files: Vec<String>,
    /// Job-specific manifest fields (a map set's map list).
    pub manifest_extra: serde_json::Map<String, serde_json::Value>,
}

impl<S> Written<S> {
    pub fn new(summary: S, files: Vec<String>) -> Self {
        Self {
            summary,
            files,
            manifest_extra: Default::default(),
        }
    }
}

/// Work split into items: run the ones a shard owns, on the pool, with progress.
pub trait Job: Sync {
    /// The results of the owned items.
    type Output: Send + Sync;
    /// The job's name in progress reports ("mc").
    fn name(&self) -> &'static str;
    /// What one progress unit is ("runs").
    fn unit(&self) -> &'static str;
    /// How many work items the whole job has (what shards split).
    fn items(&self) -> usize;
    /// Progress units for these items (default: one per item).
    fn progress_total(&self, owned: &[usize]) -> usize {
        owned.len()
    }
    /// Checks against what `out` already holds, before any work (default: none).
    fn check_out(&self, out: &Path, work: &Work) -> Result<(), JobError> {
        let _ = (out, work);
        Ok(())
    }
    /// Run the owned items.
    fn run(&self, work: &Work) -> Result<Self::Output, JobError>;
}

/// A job whose results are an output set: a whole set, or shards that merge into one.
pub trait SetJob: Job + Sized {
    /// A whole set's reduction, for the text summary.
    type Summary: Send;
    /// The job's names, inputs hash, seed and stored inputs.
    fn identity(&self) -> Identity;
    /// Write a whole set's files into `dir` (the staging directory).
    fn write_set(&self, dir: &Path, out: &Self::Output)
        -> Result<Written<Self::Summary>, JobError>;
    /// Write a shard's data files into `dir`; returns extra `shard.json` fields.
    fn write_shard(
        &self,
        dir: &Path,
        out: &Self::Output,
    ) -> Result<BTreeMap<String, String>, JobError>;
    /// The job and its whole output from verified shards (ascending shard index), to be
    /// written as the set `out`.
    fn from_shards(
        shards: &[(PathBuf, ShardInfo)],
        out: &Path,
    ) -> Result<(Self, Self::Output), JobError>;
}

/// Where and how to run a job.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// The output set's directory.
    pub out_dir: PathBuf,
    /// Worker threads (None: all cores).
    pub threads: Option<usize>,
    /// Run only this shard's items, into a shard directory for `merge`.
    pub shard: Option<Shard>,
    /// Skip the work when `out_dir` already holds this job's verified set (or shard).
    pub resume: bool,
}

/// What a run produced.
pub enum Outcome<J: SetJob> {
    /// A whole set, published.
    Set {
        summary: J::Summary,
        output: J::Output,
        /// The published files (the paths the user named).
        files: Vec<String>,
        seconds: f64,
    },
    /// A shard's data, published.
    Shard {
        shard: Shard,
        /// Items run, of [`Job::items`].
        owned: usize,
        output: J::Output,
        seconds: f64,
    },
    /// `resume`: the set was already there, verified; nothing was run.
    Resumed { files: Vec<String> },
}

/// Run a job: lock `--out`, run the owned items on the pool, write and publish the set or
/// the shard (see the module docs).
pub fn run<J: SetJob>(job: &J, o: &RunOptions, obs: &dyn Observe) -> Result<Outcome<J>, JobError> {
    if let Some(n) = o.threads {
        check_threads(n)?;
    }
    let id = job.identity();
    // the output set is locked before the work: a concurrent run into it is refused now
    let set = OutputSet::begin(&o.out_dir)?;
    if o.resume {
        if let Some(files) = already_done(&o.out_dir, &id, o.shard)? {
            return Ok(Outcome::Resumed { files });
        }
    }
    let owned: Vec<usize> = (0..job.items())
        .filter(|&k| o.shard.is_none_or(|s| s.owns(k)))
        .collect();
    let t0 = std::time::Instant::now();
    let output = execute(job, &owned, o.shard.is_some(), &o.out_dir, o.threads, obs)?;
    let seconds = t0.elapsed().as_secs_f64();
    match o.shard {
        Some(s) => {
            let extra = job.write_shard(set.dir(), &output)?;
            let info = ShardInfo {
                kind: id.shard_kind.into(),
                tool_version: env!("CARGO_PKG_VERSION").into(),
                config_hash: id.config_hash.clone(),
                seed: id.seed.unwrap_or(0),
                shard: s,
                total: job.items(),
                covers: owned.clone(),
                inputs: id.inputs.clone(),
                extra,
            };
            let json =
                serde_json::to_vec_pretty(&info).map_err(|e| JobError::failed(e.to_string()))?;
            crate::write_file(&set.dir().join(SHARD_FILE), &json)?;
            set.commit(id.set_info(id.shard_kind), &[])?;
            Ok(Outcome::Shard {
                shard: s,
                owned: owned.len(),
                output,
                seconds,
            })
        }
        None => {
            let w = crate::in_pool(o.threads, || job.write_set(set.dir(), &output))?;
            let mut info = id.set_info(id.set);
            info.extra = w.manifest_extra;
            let files = set.commit(info, &w.files)?;
            Ok(Outcome::Set {
                summary: w.summary,
                output,
                files,
                seconds,
            })
        }
    }
}

/// Run the owned items on the pool with progress, outside any output set (what
/// [`run`] does between locking and writing; `absrp-sweep maps` uses it on its own).
pub fn execute<J: Job>(
    job: &J,
    owned: &[usize],
    sharded: bool,
    out: &Path,
    threads: Option<usize>,
    obs: &dyn Observe,
) -> Result<J::Output, JobError> {
    let progress = |done: usize| obs.progress(done);
    let work = Work {
        owned,
        sharded,
        progress: &progress,
    };
    job.check_out(out, &work)?;
    obs.begin(job.name(), job.unit(), job.progress_total(owned));
    let r = crate::in_pool(threads, || job.run(&work));
    obs.end();
    r
}

/// Count finished items from any worker: `tick()` reports the new total to `progress`.
pub struct Counter<'a> {
    done: AtomicUsize,
    progress: &'a (dyn Fn(usize) + Sync),
}

impl<'a> Counter<'a> {
    pub fn new(work: &'a Work) -> Self {
        Self {
            done: AtomicUsize::new(0),
            progress: work.progress,
        }
    }
    /// One more item finished.
    pub fn tick(&self) {
        (self.progress)(self.done.fetch_add(1, Ordering::Relaxed) + 1);
    }
}

/// `merge DIRS... --out OUT`: verify the shards of kind `J`, rebuild the whole output and
/// write the set an unsharded run writes.
pub fn merge<J: SetJob>(
    dirs: &[PathBuf],
    out: &Path,
    kind: &str,
) -> Result<(J, Outcome<J>, usize), JobError> {
    let shards = read_shards(dirs, kind, out)?;
    let (job, output) = J::from_shards(&shards, out)?;
    let id = job.identity();
    let set = OutputSet::begin(out)?;
    let w = job.write_set(set.dir(), &output)?;
    let mut info = id.set_info(id.set);
    info.extra = w.manifest_extra;
    let files = set.commit(info, &w.files)?;
    Ok((
        job,
        Outcome::Set {
            summary: w.summary,
            output,
            files,
            seconds: 0.0,
        },
        shards.len(),
    ))
}

/// With `resume`: the files of `out` when it already holds a verified set of this job (the
/// same job name, inputs hash and seed, and for a shard the same shard).
fn already_done(
    out: &Path,
    id: &Identity,
    shard: Option<Shard>,
) -> Result<Option<Vec<String>>, JobError> {
    if !out.join(MANIFEST_FILE).is_file() {
        return Ok(None);
    }
    let Ok(m) = crate::outset::verify(out) else {
        return Ok(None); // damaged: run again
    };
    let job = if shard.is_some() {
        id.shard_kind
    } else {
        id.set
    };
    if m.job != job || m.config_hash != id.config_hash || m.seed != id.seed {
        return Ok(None);
    }
    if let Some(s) = shard {
        let text = crate::read_text(&out.join(SHARD_FILE))?;
        let info: ShardInfo = serde_json::from_str(&text)
            .map_err(|e| JobError::input(format!("{}: {e}", out.join(SHARD_FILE).display())))?;
        if info.shard != s {
            return Ok(None);
        }
    }
    Ok(Some(
        m.files
            .iter()
            .map(|f| out.join(&f.path).display().to_string())
            .collect(),
    ))
}

/// Most worker threads a run accepts.
pub const MAX_THREADS: usize = 256;

/// `--threads` must be in 1..=[`MAX_THREADS`].
pub fn check_threads(n: usize) -> Result<(), JobError> {
    if (1..=MAX_THREADS).contains(&n) {
        Ok(())
    } else {
        Err(JobError::input(format!(
            "invalid --threads = {n}: must be in 1..={MAX_THREADS} (this machine has {} cores)",
            std::thread::available_parallelism().map_or(1, |n| n.get())
        )))
    }
}

/// The map source of a run: `--maps DIR`, else the config's `dir` (relative to the config
/// file), else the content-addressed cache ([`MapSource::default_cache`]).
pub fn map_source(
    flag: Option<&Path>,
    config_dir: Option<&str>,
    config_path: Option<&Path>,
) -> Result<MapSource, JobError> {
    let dir = match (flag, config_dir) {
        (Some(d), _) => Some(d.to_path_buf()),
        (None, Some(d)) => Some(
            config_path
                .and_then(|p| p.parent())
                .unwrap_or(Path::new("."))
                .join(d),
        ),
        (None, None) => None,
    };
    match dir {
        Some(d) if d.is_dir() => Ok(MapSource::Dir(d)),
        Some(d) => Err(JobError::input(format!(
            "invalid maps dir {}: not a directory (write one with absrp-map generate --out DIR)",
            d.display()
        ))),
        None => Ok(MapSource::default_cache()),
    }
}

/// A job's config text and where it came from: the file at `path`, else the bundled text.
pub fn config_text(
    path: Option<&Path>,
    bundled: &str,
    bundled_name: &str,
) -> Result<(String, String), JobError> {
    match path {
        Some(p) => Ok((crate::read_text(p)?, p.display().to_string())),
        None => Ok((bundled.to_string(), bundled_name.to_string())),
    }
}

/// Progress of work that is not a [`Job`] (a kinetics study's runs): `begin` on creation,
/// [`Ticker::tick`] per finished unit, `end` when dropped.
pub struct Ticker<'a> {
    obs: &'a dyn Observe,
    done: AtomicUsize,
}

impl<'a> Ticker<'a> {
    pub fn begin(obs: &'a dyn Observe, job: &str, unit: &str, total: usize) -> Self {
        obs.begin(job, unit, total);
        Self {
            obs,
            done: AtomicUsize::new(0),
        }
    }
    /// One more unit finished.
    pub fn tick(&self) {
        self.obs
            .progress(self.done.fetch_add(1, Ordering::Relaxed) + 1);
    }
}

impl Drop for Ticker<'_> {
    fn drop(&mut self) {
        self.obs.end();
    }
}
