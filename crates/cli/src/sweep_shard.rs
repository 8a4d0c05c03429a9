//! Shards of `absrp-sweep run` and their merge. A shard directory holds `designs.cbor` (the
//! results of its designs, and the trajectories of its best ones, losslessly: CBOR keeps
//! every f64 bit, the −∞ payload fraction of an unclosed design included) and `shard.json`,
//! written last.

use crate::shard::{read_shards, Shard, ShardInfo, SHARD_FILE};
use crate::sweep::{summary_text, write_outputs};
use crate::CliError;
use absrp_sizing::sweep::{DesignResult, SweepConfig, SweepResult};
use absrp_traj::sim::{EventRecord, Sample, State, Trajectory};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Kind of a sweep shard directory's `shard.json`.
pub const SWEEP_SHARD: &str = "absrp.sweep.shard";
/// The shard's results.
const DESIGNS_FILE: &str = "designs.cbor";

/// A kept trajectory as stored (the state vector as a list).
#[derive(Serialize, Deserialize)]
struct StoredTrajectory {
    samples: Vec<Sample>,
    events: Vec<EventRecord>,
    final_state: Vec<f64>,
    final_time_s: f64,
    steps: usize,
    rejected: usize,
}

#[derive(Serialize, Deserialize)]
struct StoredDesign {
    result: DesignResult,
    trajectory: Option<StoredTrajectory>,
}

impl StoredDesign {
    fn new(r: &DesignResult) -> Self {
        Self {
            result: r.clone(),
            trajectory: r.trajectory.as_ref().map(|t| StoredTrajectory {
                samples: t.samples.clone(),
                events: t.events.clone(),
                final_state: t.final_state.iter().copied().collect(),
                final_time_s: t.final_time_s,
                steps: t.steps,
                rejected: t.rejected,
            }),
        }
    }

    fn into_result(self) -> Result<DesignResult, String> {
        let mut r = self.result;
        r.trajectory = match self.trajectory {
            None => None,
            Some(t) => {
                if t.final_state.len() != absrp_traj::sim::NS {
                    return Err(format!(
                        "design {}: a trajectory state of {} values, expected {}",
                        r.index,
                        t.final_state.len(),
                        absrp_traj::sim::NS
                    ));
                }
                Some(Trajectory {
                    samples: t.samples,
                    events: t.events,
                    final_state: State::from_column_slice(&t.final_state),
                    final_time_s: t.final_time_s,
                    steps: t.steps,
                    rejected: t.rejected,
                })
            }
        };
        Ok(r)
    }
}

/// Write one shard of a sweep: its designs' results into `dir`, `shard.json` last.
/// Returns the directory as text.
pub fn write_shard(
    set: crate::outset::OutputSet,
    cfg: &SweepConfig,
    config_text: &str,
    shard: Shard,
    total: usize,
    results: &[DesignResult],
) -> Result<String, CliError> {
    let stored: Vec<StoredDesign> = results.iter().map(StoredDesign::new).collect();
    let mut cbor = Vec::new();
    ciborium::into_writer(&stored, &mut cbor)
        .map_err(|e| CliError::failed(format!("cannot encode the shard's designs: {e}")))?;
    let mut inputs = BTreeMap::new();
    inputs.insert("config".to_string(), config_text.to_string());
    let mut extra = BTreeMap::new();
    extra.insert("name".to_string(), cfg.name.clone());
    let info = ShardInfo {
        kind: SWEEP_SHARD.into(),
        tool_version: env!("CARGO_PKG_VERSION").into(),
        config_hash: crate::shard::inputs_hash(&[config_text]),
        seed: cfg.ga.seed,
        shard,
        total,
        covers: results.iter().map(|r| r.index).collect(),
        inputs,
        extra,
    };
    let json = serde_json::to_vec_pretty(&info).map_err(|e| CliError::failed(e.to_string()))?;
    crate::write_file(&set.dir().join(DESIGNS_FILE), &cbor)?;
    crate::write_file(&set.dir().join(SHARD_FILE), &json)?;
    let out = set.out().display().to_string();
    set.commit(crate::sweep::set_info(SWEEP_SHARD, cfg, config_text), &[])?;
    Ok(out)
}

/// `absrp-sweep merge` of sweep shards: the files one unsharded `absrp-sweep run` writes.
pub fn merge_sweep(dirs: &[PathBuf], out: &Path) -> Result<String, CliError> {
    let shards = read_shards(dirs, SWEEP_SHARD, out)?;
    let info = &shards[0].1;
    let text = info.inputs.get("config").cloned().unwrap_or_default();
    let cfg =
        SweepConfig::from_toml(&text).map_err(|e| CliError::from(e).context("shard config"))?;
    let mut results = Vec::with_capacity(info.total);
    for (d, s) in &shards {
        let p = d.join(DESIGNS_FILE);
        let bytes = std::fs::read(&p)
            .map_err(|e| CliError::input(format!("cannot read {}: {e}", p.display())))?;
        let stored: Vec<StoredDesign> = ciborium::from_reader(bytes.as_slice())
            .map_err(|e| CliError::input(format!("{}: corrupt shard results: {e}", p.display())))?;
        let got: Vec<usize> = stored.iter().map(|d| d.result.index).collect();
        if got != s.covers {
            return Err(CliError::input(format!(
                "{}: holds designs {got:?}, its shard.json says {:?}",
                p.display(),
                s.covers
            )));
        }
        for d in stored {
            results.push(
                d.into_result()
                    .map_err(|e| CliError::input(format!("{}: {e}", p.display())))?,
            );
        }
    }
    let res = SweepResult::assemble(&cfg, results);
    let set = crate::outset::OutputSet::begin(out)?;
    let files = write_outputs(set.dir(), &text, &res)?;
    let files = set.commit(
        crate::sweep::set_info(crate::sweep::SWEEP_SET, &cfg, &text),
        &files,
    )?;
    Ok(summary_text(
        &cfg,
        &res,
        &format!("merged from {} shards", shards.len()),
        &files,
    ))
}

/// `absrp-sweep merge DIRS...`: the shard kind of the first directory picks the merge.
pub fn merge_any(dirs: &[PathBuf], out: &Path) -> Result<String, CliError> {
    let first = dirs
        .first()
        .ok_or_else(|| CliError::input("merge needs at least one shard directory"))?;
    let p = first.join(SHARD_FILE);
    let text = crate::read_text(&p)?;
    let kind = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v.get("kind").and_then(|k| k.as_str()).map(String::from))
        .ok_or_else(|| CliError::input(format!("{}: not a shard file (no kind)", p.display())))?;
    match kind.as_str() {
        SWEEP_SHARD => merge_sweep(dirs, out),
        crate::mc::MC_SHARD => crate::mc::merge_mc(dirs, out),
        crate::explore::EXPLORE_SHARD => crate::explore::merge_explore(dirs, out),
        k => Err(CliError::input(format!(
            "{}: a {k} shard; absrp-sweep merge joins {SWEEP_SHARD}, {} and {} shards \
             (map shards: absrp-map merge)",
            p.display(),
            crate::mc::MC_SHARD,
            crate::explore::EXPLORE_SHARD
        ))),
    }
}

/// `absrp-sweep maps`: write the propulsion maps a sweep needs into `dir`.
pub struct SweepMapsOptions {
    /// None: the bundled default sweep.
    pub config: Option<PathBuf>,
    pub out_dir: PathBuf,
    pub threads: Option<usize>,
    pub quiet: bool,
    /// `--shard I/N` (else the Slurm array task, if any): every N-th O/F value.
    pub shard: Option<String>,
}

/// Generate the maps of a sweep's ABSRP designs (mean model, default grid) into one directory
/// that `absrp-sweep run --maps DIR` reads: the map-generation step of a cluster pipeline.
/// Maps are stored under their cache keys, so the array tasks of one job may write the same
/// directory and a re-run generates only what is missing.
pub fn run_sweep_maps(o: SweepMapsOptions) -> Result<String, CliError> {
    use rayon::prelude::*;
    let (text, source) = match &o.config {
        Some(p) => (crate::read_text(p)?, p.display().to_string()),
        None => (
            crate::sweep::DEFAULT_SWEEP_TOML.to_string(),
            "bundled default".into(),
        ),
    };
    let cfg = SweepConfig::from_toml(&text).map_err(|e| CliError::from(e).context(&source))?;
    if let Some(n) = o.threads {
        crate::sweep::check_threads(n)?;
    }
    let shard = Shard::from_flag_or_env(o.shard.as_deref())?;
    let ofs = absrp_sizing::sweep::config_map_ofs(&cfg);
    let mine: Vec<f64> = ofs
        .iter()
        .enumerate()
        .filter(|(k, _)| shard.is_none_or(|s| s.owns(*k)))
        .map(|(_, &of)| of)
        .collect();
    let bar = if o.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(mine.len() as u64)
    };
    bar.set_message("maps");
    let db = absrp_thermo::ThermoDb::embedded();
    let dir = &o.out_dir;
    let work = || -> Result<Vec<bool>, CliError> {
        mine.par_iter()
            .map(|&of| {
                let r = absrp_propmap::store_in(dir, &db, of, absrp_sizing::sweep::SWEEP_MAP_MODEL)
                    .map(|(_, generated)| generated)
                    .map_err(|e| CliError::from(e).context(format!("map at O/F {of}")));
                bar.inc(1);
                r
            })
            .collect()
    };
    let generated = crate::in_pool(o.threads, work)?;
    bar.finish_and_clear();
    let n_new = generated.iter().filter(|g| **g).count();
    Ok(format!(
        "absrp-sweep maps: {} — {} of the sweep's {} maps{} in {} ({n_new} generated, {} \
         already there); run the sweep with --maps {}\n",
        cfg.name,
        mine.len(),
        ofs.len(),
        shard.map_or(String::new(), |s| format!(
            " (shard {}/{})",
            s.index, s.count
        )),
        dir.display(),
        mine.len() - n_new,
        dir.display()
    ))
}
