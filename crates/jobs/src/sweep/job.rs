//! The design sweep as a [`crate::driver::SetJob`]: its items are the sweep's designs; a
//! whole set is written by [`crate::sweep`]'s output functions, a shard keeps its designs in
//! `designs.cbor` ([`crate::sweep_shard`]).

use super::{summary_text, write_outputs, SweepOptions, DEFAULT_SWEEP_TOML, SWEEP_SET};
use crate::driver::{Identity, Job, Observe, Outcome, RunOptions, SetJob, Work, Written};
use crate::shard::{Shard, ShardInfo};
use crate::JobError;
use absrp_propmap::MapSource;
use absrp_sizing::sweep::{DesignResult, Sweep, SweepConfig, SweepResult};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A design sweep as a job: its work items are the sweep's designs (cases).
pub struct SweepJob {
    pub cfg: SweepConfig,
    text: String,
    source: String,
    maps: MapSource,
}

impl SweepJob {
    /// The job of a sweep config (None: the bundled default); `maps` overrides its `[maps]`.
    pub fn load(config: Option<&Path>, maps: Option<&Path>) -> Result<Self, JobError> {
        let (text, source) = crate::driver::config_text(
            config,
            DEFAULT_SWEEP_TOML,
            "bundled default (data/config/sweep_default.toml)",
        )?;
        let cfg = SweepConfig::from_toml(&text).map_err(|e| JobError::from(e).context(&source))?;
        let maps = crate::driver::map_source(maps, cfg.maps.dir.as_deref(), config)?;
        Ok(Self {
            cfg,
            text,
            source,
            maps,
        })
    }
}

impl Job for SweepJob {
    fn name(&self) -> &'static str {
        "sweep"
    }

    type Output = Vec<DesignResult>;

    fn unit(&self) -> &'static str {
        "designs"
    }

    fn items(&self) -> usize {
        self.cfg.cases().len()
    }

    fn run(&self, work: &Work) -> Result<Vec<DesignResult>, JobError> {
        let atm = self
            .cfg
            .atmosphere
            .build()
            .map_err(|e| JobError::input(format!("{}: atmosphere: {e}", self.source)))?;
        let db = absrp_thermo::ThermoDb::embedded();
        let owns = |k: usize| work.owns(k);
        Sweep::new(&self.cfg)
            .atmosphere(atm.as_ref())
            .maps(&self.maps)
            .shard(&owns)
            .progress(&|done, _| (work.progress)(done))
            .run_cases(&db)
            .map_err(JobError::from)
    }
}

impl SetJob for SweepJob {
    type Summary = SweepResult;

    fn identity(&self) -> Identity {
        let mut inputs = BTreeMap::new();
        inputs.insert("config".to_string(), self.text.clone());
        Identity {
            set: SWEEP_SET,
            shard_kind: crate::sweep_shard::SWEEP_SHARD,
            config_hash: crate::shard::inputs_hash(&[&self.text]),
            seed: Some(self.cfg.ga.seed),
            inputs,
        }
    }

    fn write_set(
        &self,
        dir: &Path,
        results: &Vec<DesignResult>,
    ) -> Result<Written<SweepResult>, JobError> {
        let res = SweepResult::assemble(&self.cfg, results.clone());
        let files = write_outputs(dir, &self.text, &res)?;
        Ok(Written::new(res, files))
    }

    /// The shard's designs in `designs.cbor` (every f64 bit kept); `shard.json` keeps the
    /// sweep's name.
    fn write_shard(
        &self,
        dir: &Path,
        results: &Vec<DesignResult>,
    ) -> Result<BTreeMap<String, String>, JobError> {
        crate::sweep_shard::write_designs(dir, results)?;
        let mut extra = BTreeMap::new();
        extra.insert("name".to_string(), self.cfg.name.clone());
        Ok(extra)
    }

    fn from_shards(
        shards: &[(PathBuf, ShardInfo)],
        _out: &Path,
    ) -> Result<(Self, Vec<DesignResult>), JobError> {
        let text = shards[0]
            .1
            .inputs
            .get("config")
            .cloned()
            .unwrap_or_default();
        let cfg =
            SweepConfig::from_toml(&text).map_err(|e| JobError::from(e).context("shard config"))?;
        let results = crate::sweep_shard::read_designs(shards, cfg.cases().len())?;
        let job = SweepJob {
            cfg,
            text,
            source: "shard config".into(),
            maps: MapSource::default_cache(),
        };
        Ok((job, results))
    }
}

/// Run the sweep (or one shard of it), write the files, return the summary text.
pub fn run(o: SweepOptions, obs: &dyn Observe) -> Result<String, JobError> {
    let job = SweepJob::load(o.config.as_deref(), o.maps.as_deref())?;
    let run = RunOptions {
        out_dir: o.out_dir.clone(),
        threads: o.threads,
        shard: Shard::from_flag_or_env(o.shard.as_deref())?,
        resume: o.resume,
    };
    let outcome = crate::driver::run(&job, &run, obs)?;
    Ok(outcome_text(&job, &outcome, &o.out_dir, None))
}

/// `absrp-sweep merge` of sweep shards: the files one unsharded `absrp-sweep run` writes.
pub fn merge_sweep(dirs: &[PathBuf], out: &Path) -> Result<String, JobError> {
    let (job, outcome, n) =
        crate::driver::merge::<SweepJob>(dirs, out, crate::sweep_shard::SWEEP_SHARD)?;
    Ok(outcome_text(&job, &outcome, out, Some(n)))
}

/// The text of a sweep run, a shard or a merge (`merged`: the number of shards).
fn outcome_text(
    job: &SweepJob,
    outcome: &Outcome<SweepJob>,
    out: &Path,
    merged: Option<usize>,
) -> String {
    let cfg = &job.cfg;
    match outcome {
        Outcome::Set {
            summary,
            files,
            seconds,
            ..
        } => {
            let how = match merged {
                Some(n) => format!("merged from {n} shards"),
                None => format!("in {seconds:.1} s"),
            };
            summary_text(cfg, summary, &how, files)
        }
        Outcome::Shard {
            shard,
            owned,
            seconds,
            ..
        } => format!(
            "absrp-sweep: {} — shard {}/{}: {owned} of {} designs in {seconds:.1} s into {}; \
             join the shards with absrp-sweep merge DIRS... --out DIR\n",
            cfg.name,
            shard.index,
            shard.count,
            job.items(),
            out.display()
        ),
        Outcome::Resumed { files } => format!(
            "absrp-sweep: {} — {} already holds this run's verified set ({} files); nothing \
             to do (--resume)\n",
            cfg.name,
            out.display(),
            files.len()
        ),
    }
}
