//! `absrp-sweep maps`: the propulsion maps a sweep's ABSRP designs need, generated into one
//! directory that `absrp-sweep run --maps DIR` reads (the map step of a cluster pipeline).

use crate::driver::{Counter, Job, Observe, Work};
use crate::shard::Shard;
use crate::JobError;
use absrp_sizing::sweep::SweepConfig;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// `absrp-sweep maps`: write the propulsion maps a sweep needs into `dir`.
pub struct SweepMapsOptions {
    /// None: the bundled default sweep.
    pub config: Option<PathBuf>,
    pub out_dir: PathBuf,
    pub threads: Option<usize>,
    /// `--shard I/N` (else the Slurm array task, if any): every N-th O/F value.
    pub shard: Option<String>,
}

/// The maps of a sweep's ABSRP designs as a job: one item per O/F value, stored under its
/// cache key in one directory. Not an output set: the array tasks of one job may write the
/// same directory, and a re-run generates only what is missing.
pub struct SweepMapsJob {
    pub cfg: SweepConfig,
    ofs: Vec<f64>,
    dir: PathBuf,
}

impl SweepMapsJob {
    /// The maps of a sweep config (None: the bundled default sweep) into `dir`.
    pub fn load(config: Option<&Path>, dir: &Path) -> Result<Self, JobError> {
        let (text, source) = crate::driver::config_text(
            config,
            crate::sweep::DEFAULT_SWEEP_TOML,
            "bundled default",
        )?;
        let cfg = SweepConfig::from_toml(&text).map_err(|e| JobError::from(e).context(&source))?;
        let ofs = absrp_sizing::sweep::config_map_ofs(&cfg);
        Ok(Self {
            cfg,
            ofs,
            dir: dir.to_path_buf(),
        })
    }
}

impl Job for SweepMapsJob {
    /// Per owned O/F value: whether its map was generated (else it was already there).
    type Output = Vec<bool>;

    fn name(&self) -> &'static str {
        "maps"
    }

    fn unit(&self) -> &'static str {
        "maps"
    }

    fn items(&self) -> usize {
        self.ofs.len()
    }

    fn run(&self, work: &Work) -> Result<Vec<bool>, JobError> {
        let db = absrp_thermo::ThermoDb::embedded();
        let counter = Counter::new(work);
        work.owned
            .par_iter()
            .map(|&k| {
                let of = self.ofs[k];
                let r = absrp_propmap::store_in(
                    &self.dir,
                    &db,
                    of,
                    absrp_sizing::sweep::SWEEP_MAP_MODEL,
                )
                .map(|(_, generated)| generated)
                .map_err(|e| JobError::from(e).context(format!("map at O/F {of}")));
                counter.tick();
                r
            })
            .collect()
    }
}

/// Generate the maps of a sweep's ABSRP designs (mean model, default grid) into one directory
/// that `absrp-sweep run --maps DIR` reads: the map-generation step of a cluster pipeline.
pub fn run_sweep_maps(o: SweepMapsOptions, obs: &dyn Observe) -> Result<String, JobError> {
    let job = SweepMapsJob::load(o.config.as_deref(), &o.out_dir)?;
    if let Some(n) = o.threads {
        crate::driver::check_threads(n)?;
    }
    let shard = Shard::from_flag_or_env(o.shard.as_deref())?;
    let owned: Vec<usize> = (0..job.items())
        .filter(|&k| shard.is_none_or(|s| s.owns(k)))
        .collect();
    let generated =
        crate::driver::execute(&job, &owned, shard.is_some(), &o.out_dir, o.threads, obs)?;
    let n_new = generated.iter().filter(|g| **g).count();
    let dir = &o.out_dir;
    Ok(format!(
        "absrp-sweep maps: {} — {} of the sweep's {} maps{} in {} ({n_new} generated, {} \
         already there); run the sweep with --maps {}\n",
        job.cfg.name,
        owned.len(),
        job.ofs.len(),
        shard.map_or(String::new(), |s| format!(
            " (shard {}/{})",
            s.index, s.count
        )),
        dir.display(),
        owned.len() - n_new,
        dir.display()
    ))
}
