//! `absrp-map` (default job), `absrp-map generate`, `absrp-map inspect`.

use crate::driver::{Identity, Job, Observe, Outcome, RunOptions, SetJob, Work, Written};
use crate::{plots, JobError};
use absrp_propmap::{generate, map_file_name, MapConfig, PropMap, PropMapError};
use absrp_thermo::ThermoDb;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

impl From<PropMapError> for JobError {
    fn from(e: PropMapError) -> Self {
        match e {
            PropMapError::Config(_) | PropMapError::Exists(_) | PropMapError::Format { .. } => {
                JobError::input(e.to_string())
            }
            PropMapError::Io { .. } => JobError::input(e.to_string()),
            _ => JobError::failed(e.to_string()),
        }
    }
}

/// Options of a generation run.
pub struct GenerateOptions {
    pub config: MapConfig,
    pub out_dir: Option<PathBuf>,
    pub thermo: Option<PathBuf>,
    /// `--shard I/N` (else the Slurm array task, if any): this run makes the maps of every
    /// N-th O/F value only.
    pub shard: Option<String>,
    /// `--resume`: do nothing when the set directory already holds this job's verified set.
    pub resume: bool,
}

/// The set directory a shard's maps record until `merge` names the real one.
const SHARDED_SET_DIR: &str = "(sharded set)";

/// Kind of a map-generation shard directory's `shard.json`.
pub const MAPS_SHARD: &str = "absrp.maps.shard";

#[derive(Serialize)]
struct MapSummary {
    file: String,
    of: f64,
    model: String,
    points_solved: usize,
    failures: usize,
    roundtrip_p_exp_max_rel: f64,
    roundtrip_p_exp_rms_rel: f64,
    roundtrip_mdot_max_rel: f64,
    roundtrip_uncovered: usize,
    failure_examples: Vec<String>,
}

#[derive(Serialize)]
struct Summary {
    tool_version: &'static str,
    out_dir: String,
    grid: absrp_propmap::config::GridConfig,
    maps: Vec<MapSummary>,
    points_solved: usize,
    failures: usize,
    seconds_generate: f64,
    seconds_total: f64,
    plots: Vec<String>,
}

/// The manifest of a map directory ([`crate::outset::MANIFEST_FILE`]): besides every file's
/// size and SHA-256 it lists the maps (`"maps"`: file, O/F, model, bytes, CRC-32).
pub const MANIFEST: &str = crate::outset::MANIFEST_FILE;

/// Read and validate a map config file.
pub fn load_config(path: &Path) -> Result<MapConfig, JobError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| JobError::input(format!("cannot read config {}: {e}", path.display())))?;
    MapConfig::from_toml(&text).map_err(|e| JobError::input(format!("{}: {e}", path.display())))
}

/// Map generation as a job: one item per O/F value (each makes a map per model).
pub struct MapsJob {
    /// The whole set's config (every O/F value; its output directory).
    pub cfg: MapConfig,
    /// The thermo data maps are made from (None for a merge, which makes none).
    db: Option<ThermoDb>,
    /// Its source hash, hex (part of the set's identity).
    thermo_hash: String,
    /// When the job started (None for a merge: its summary reports 0 s).
    t0: Option<Instant>,
}

/// The maps a run made, with their encoded bytes.
pub struct MapsOutput {
    pub maps: Vec<(PropMap, Vec<u8>)>,
    pub seconds_generate: f64,
}

impl MapsJob {
    /// The job of a validated map config, its thermo data from `thermo` (else the embedded
    /// data) and its set directory from `out_dir` (else the config's `output.dir`).
    pub fn new(
        mut cfg: MapConfig,
        out_dir: Option<&Path>,
        thermo: Option<&Path>,
    ) -> Result<Self, JobError> {
        let t0 = Instant::now();
        if let Some(d) = out_dir {
            cfg.output.dir = d.display().to_string();
        }
        cfg.validate()?;
        let db = match thermo {
            Some(p) => ThermoDb::from_path(p)?,
            None => ThermoDb::embedded(),
        };
        Ok(Self {
            cfg,
            thermo_hash: format!("{:016x}", db.source_hash()),
            db: Some(db),
            t0: Some(t0),
        })
    }

    /// The set directory.
    pub fn dir(&self) -> PathBuf {
        PathBuf::from(&self.cfg.output.dir)
    }
}

impl Job for MapsJob {
    type Output = MapsOutput;

    fn name(&self) -> &'static str {
        "solving"
    }

    fn unit(&self) -> &'static str {
        "rows"
    }

    fn items(&self) -> usize {
        self.cfg.propellant.of.len()
    }

    fn progress_total(&self, owned: &[usize]) -> usize {
        owned.len() * self.cfg.grid.n_p_comb
    }

    /// Refuse before any work if a map would be overwritten against the config.
    fn check_out(&self, out: &Path, work: &Work) -> Result<(), JobError> {
        if self.cfg.output.overwrite {
            return Ok(());
        }
        for &k in work.owned {
            for &m in &self.cfg.propellant.models {
                let p = out.join(absrp_propmap::generate::map_file_name_for(
                    self.cfg.propellant.oxidizer,
                    self.cfg.propellant.of[k],
                    m,
                ));
                if p.exists() {
                    return Err(JobError::input(format!(
                        "{} exists and output.overwrite = false; remove it or set overwrite = true",
                        p.display()
                    )));
                }
            }
        }
        Ok(())
    }

    fn run(&self, work: &Work) -> Result<MapsOutput, JobError> {
        let t0 = Instant::now();
        let mut cfg = self.cfg.clone();
        cfg.propellant.of = work
            .owned
            .iter()
            .map(|&k| self.cfg.propellant.of[k])
            .collect();
        let maps = if cfg.propellant.of.is_empty() {
            Vec::new() // more shards than O/F values: this one has nothing to make
        } else {
            let db = self.db.as_ref().ok_or_else(|| {
                JobError::failed("a merged map set has no thermo data to generate maps from")
            })?;
            generate(db, &cfg, &|done, _| (work.progress)(done))?
        };
        let seconds_generate = t0.elapsed().as_secs_f64();
        // a shard's maps record the whole job's config (the set they belong to), as the maps
        // of an unsharded run do; merge fills in the set's directory
        let stamp = work.sharded.then(|| {
            let mut c = self.cfg.clone();
            c.output.dir = SHARDED_SET_DIR.into();
            c
        });
        let maps = maps
            .into_iter()
            .map(|mut m| {
                if let Some(c) = &stamp {
                    m.header.config = c.clone();
                }
                m.to_bytes().map(|b| (m, b))
            })
            .collect::<Result<_, _>>()?;
        Ok(MapsOutput {
            maps,
            seconds_generate,
        })
    }
}

impl SetJob for MapsJob {
    /// The text summary (also the set's summary.txt).
    type Summary = String;

    /// The config's and thermo data's hash (that of its shards); no seed.
    fn identity(&self) -> Identity {
        let config = job_config(&self.cfg);
        let thermo = &self.thermo_hash;
        let mut inputs = std::collections::BTreeMap::new();
        inputs.insert("config".to_string(), config.clone());
        Identity {
            set: MAPS_SET,
            shard_kind: MAPS_SHARD,
            config_hash: crate::shard::inputs_hash(&[&config, thermo]),
            seed: None,
            inputs,
        }
    }

    fn write_set(&self, dir: &Path, out: &MapsOutput) -> Result<Written<String>, JobError> {
        write_set(dir, self, out)
    }

    /// The shard's maps; `shard.json` keeps the thermo data's hash.
    fn write_shard(
        &self,
        dir: &Path,
        out: &MapsOutput,
    ) -> Result<std::collections::BTreeMap<String, String>, JobError> {
        for (m, bytes) in &out.maps {
            crate::write_file(&dir.join(map_file_name(m)), bytes)?;
        }
        let mut extra = std::collections::BTreeMap::new();
        extra.insert("thermo_hash".to_string(), self.thermo_hash.clone());
        Ok(extra)
    }

    fn from_shards(
        shards: &[(PathBuf, crate::shard::ShardInfo)],
        out: &Path,
    ) -> Result<(Self, MapsOutput), JobError> {
        merged_maps(shards, out)
    }
}

/// Generate, write, plot and summarise a map set; returns the text summary.
pub fn run_generate(opts: GenerateOptions, obs: &dyn Observe) -> Result<String, JobError> {
    let job = MapsJob::new(opts.config, opts.out_dir.as_deref(), opts.thermo.as_deref())?;
    let shard = crate::shard::Shard::from_flag_or_env(opts.shard.as_deref())?;
    let run = RunOptions {
        out_dir: job.dir(),
        threads: None,
        shard,
        resume: opts.resume,
    };
    Ok(match crate::driver::run(&job, &run, obs)? {
        Outcome::Set { summary, .. } => summary,
        Outcome::Shard {
            shard,
            owned,
            output,
            seconds,
        } => format!(
            "absrp-map generate: shard {}/{}: {} maps ({} of {} O/F values) in {seconds:.2} s \
             into {}; join the shards with absrp-map merge DIRS... --out DIR\n",
            shard.index,
            shard.count,
            output.maps.len(),
            owned,
            job.items(),
            job.dir().display()
        ),
        Outcome::Resumed { files } => format!(
            "absrp-map: {} already holds this run's verified set ({} files); nothing to do \
             (--resume)\n",
            job.dir().display(),
            files.len()
        ),
    })
}

/// The map set's config as its shards record it (the set directory left to merge).
fn job_config(whole: &MapConfig) -> String {
    let mut job = whole.clone();
    job.output.dir = SHARDED_SET_DIR.into();
    serde_json::to_string(&job).expect("a map config serialises to JSON")
}

/// The job name in a whole map set's manifest.
pub const MAPS_SET: &str = "maps";

/// `absrp-map merge`: the map set, plots, summaries and manifest one unsharded run writes
/// (`seconds_generate`/`seconds_total` are 0: the shards' wall clocks are not summed).
pub fn run_merge(dirs: &[PathBuf], out: &Path) -> Result<String, JobError> {
    let (_, outcome, _) = crate::driver::merge::<MapsJob>(dirs, out, MAPS_SHARD)?;
    Ok(match outcome {
        Outcome::Set { summary, .. } => summary,
        _ => unreachable!("a merge publishes a whole set"),
    })
}

/// The whole set's job and maps from verified shards, every map checked against the set.
/// Its output directory is the one the shards' `merge --out` names.
fn merged_maps(
    shards: &[(PathBuf, crate::shard::ShardInfo)],
    out: &Path,
) -> Result<(MapsJob, MapsOutput), JobError> {
    let info = &shards[0].1;
    let mut cfg: MapConfig = serde_json::from_str(info.inputs.get("config").map_or("", |s| s))
        .map_err(|e| JobError::input(format!("shard config: {e}")))?;
    cfg.output.dir = out.display().to_string();
    cfg.validate()?;
    let mut maps = Vec::new();
    for (k, &of) in cfg.propellant.of.iter().enumerate() {
        let (d, _) = shards
            .iter()
            .find(|(_, s)| s.covers.contains(&k))
            .expect("read_shards checked that every O/F is covered");
        for &model in &cfg.propellant.models {
            let name =
                absrp_propmap::generate::map_file_name_for(cfg.propellant.oxidizer, of, model);
            let p = d.join(&name);
            let bytes = std::fs::read(&p)
                .map_err(|e| JobError::input(format!("shard map {}: {e}", p.display())))?;
            let mut m = PropMap::from_bytes(&bytes, &p.display().to_string())?;
            let mut shard_cfg = cfg.clone();
            shard_cfg.output.dir = SHARDED_SET_DIR.into();
            if m.header.config != shard_cfg {
                return Err(JobError::input(format!(
                    "{}: made for another map set than its shard.json says",
                    p.display()
                )));
            }
            m.header.config = cfg.clone();
            let bytes = m.to_bytes()?;
            maps.push((m, bytes));
        }
    }
    // the maps are kept as made: no thermo data is needed, only its hash for the identity
    let thermo_hash = info.extra.get("thermo_hash").cloned().unwrap_or_default();
    let job = MapsJob {
        cfg,
        db: None,
        thermo_hash,
        t0: None,
    };
    Ok((
        job,
        MapsOutput {
            maps,
            seconds_generate: 0.0,
        },
    ))
}

/// Write a whole map set: the maps, their plots, summary.json and summary.txt into the
/// staging directory, published with the manifest (which also lists the maps with their
/// CRC-32). `shown` is the set's directory as the user named it (what the summaries print).
fn write_set(dir: &Path, job: &MapsJob, out: &MapsOutput) -> Result<Written<String>, JobError> {
    let shown = job.dir();
    let shown = shown.as_path();
    let cfg = &job.cfg;
    let maps = &out.maps;
    let mut summaries = Vec::new();
    let mut manifest_maps = Vec::new();
    for (m, bytes) in maps {
        let name = map_file_name(m);
        let crc = u32::from_le_bytes(bytes[bytes.len() - 4..].try_into().expect("4 bytes"));
        crate::write_file(&dir.join(&name), bytes)?;
        manifest_maps.push(serde_json::json!({
            "file": name,
            "of": m.of_ratio(),
            "model": m.model().name(),
            "bytes": bytes.len(),
            "crc32": format!("{crc:08x}"),
        }));
        let s = &m.header.stats;
        summaries.push(MapSummary {
            file: name,
            of: m.of_ratio(),
            model: m.model().name().into(),
            points_solved: s.points_solved,
            failures: s.failures,
            roundtrip_p_exp_max_rel: s.roundtrip_p_exp_max_rel,
            roundtrip_p_exp_rms_rel: s.roundtrip_p_exp_rms_rel,
            roundtrip_mdot_max_rel: s.roundtrip_mdot_max_rel,
            roundtrip_uncovered: s.roundtrip_uncovered,
            failure_examples: s.failure_examples.clone(),
        });
    }
    let mut plot_files = Vec::new();
    if cfg.output.plots {
        let pdir = dir.join("plots");
        std::fs::create_dir_all(&pdir)
            .map_err(|e| JobError::failed(format!("cannot create {}: {e}", pdir.display())))?;
        for (m, _) in maps {
            let stem = map_file_name(m).trim_end_matches(".map").to_string();
            for p in plots::map_figures(&pdir, &stem, m)? {
                let rel = p.strip_prefix(dir).unwrap_or(&p);
                plot_files.push(shown.join(rel).display().to_string());
            }
        }
    }
    let summary = Summary {
        tool_version: env!("CARGO_PKG_VERSION"),
        out_dir: shown.display().to_string(),
        grid: cfg.grid.clone(),
        points_solved: summaries.iter().map(|s| s.points_solved).sum(),
        failures: summaries.iter().map(|s| s.failures).sum(),
        maps: summaries,
        seconds_generate: out.seconds_generate,
        seconds_total: job.t0.map_or(0.0, |t| t.elapsed().as_secs_f64()),
        plots: plot_files,
    };
    let json = serde_json::to_vec_pretty(&summary).map_err(|e| JobError::failed(e.to_string()))?;
    crate::write_file(&dir.join("summary.json"), &json)?;
    let text = summary_text(&summary);
    crate::write_file(&dir.join("summary.txt"), text.as_bytes())?;
    let mut w = Written::new(text, Vec::new());
    w.manifest_extra
        .insert("complete".into(), serde_json::Value::Bool(true));
    w.manifest_extra
        .insert("maps".into(), serde_json::Value::Array(manifest_maps));
    Ok(w)
}

fn summary_text(s: &Summary) -> String {
    let mut t = String::new();
    let g = &s.grid;
    let _ = writeln!(
        t,
        "absrp-map: {} maps in {} ({:.2} s solving, {:.2} s total)",
        s.maps.len(),
        s.out_dir,
        s.seconds_generate,
        s.seconds_total
    );
    let _ = writeln!(
        t,
        "grid: P_comb {:.3e}-{:.3e} Pa x {} (log), P_exp/P_throat {:.1e}-1 x {}, inverted mdot/A x {}",
        g.p_comb_min_pa, g.p_comb_max_pa, g.n_p_comb, g.p_exp_ratio_min, g.n_p_exp, g.n_mdot
    );
    let _ = writeln!(
        t,
        "points solved: {}, equilibrium failures: {} (left empty, never filled)",
        s.points_solved, s.failures
    );
    let _ = writeln!(
        t,
        "{:<28}{:>9}{:>10}{:>14}{:>14}{:>14}",
        "map", "points", "failures", "rt P_exp max", "rt P_exp rms", "rt mdot max"
    );
    for m in &s.maps {
        let _ = writeln!(
            t,
            "{:<28}{:>9}{:>10}{:>14.2e}{:>14.2e}{:>14.2e}",
            m.file,
            m.points_solved,
            m.failures,
            m.roundtrip_p_exp_max_rel,
            m.roundtrip_p_exp_rms_rel,
            m.roundtrip_mdot_max_rel
        );
        for e in &m.failure_examples {
            let _ = writeln!(t, "    {e}");
        }
    }
    if !s.plots.is_empty() {
        let _ = writeln!(
            t,
            "plots: {} PNG files in {}/plots",
            s.plots.len(),
            s.out_dir
        );
    }
    let _ = writeln!(t, "summary: {0}/summary.json, {0}/summary.txt", s.out_dir);
    t
}

/// `absrp-map inspect FILE`: the header of a map file.
pub fn run_inspect(path: &Path, json: bool) -> Result<String, JobError> {
    let m = PropMap::open(path)?;
    let h = &m.header;
    if json {
        return serde_json::to_string_pretty(h).map_err(|e| JobError::failed(e.to_string()));
    }
    let mut t = String::new();
    let (lo, hi) = m.p_comb_range_pa();
    let _ = writeln!(
        t,
        "{}: {} v{} ({}), tool {}",
        path.display(),
        h.format,
        h.format_version,
        h.kind,
        h.tool_version
    );
    let _ = writeln!(
        t,
        "O/F {}, model {}, temperature {:?}",
        h.of_ratio,
        h.model.name(),
        h.temperature
    );
    let _ = writeln!(
        t,
        "oxidizer {:?}, fuel {:?}, thermo data hash {}",
        h.config.propellant.oxidizer, h.config.propellant.fuel_phase, h.thermo_hash
    );
    let _ = writeln!(
        t,
        "P_comb axis: {lo:.4e}-{hi:.4e} Pa, {} nodes (log-uniform)",
        h.p_comb_axis.n
    );
    let _ = writeln!(
        t,
        "P_exp axis: P_exp/P_throat {:.3e}-1, {} nodes (log-uniform, supersonic branch only)",
        h.p_exp_ratio_axis.value_at(0),
        h.p_exp_ratio_axis.n
    );
    let _ = writeln!(
        t,
        "inverted table: {} nodes in u = w/w_max, w = -ln(1 - sqrt(1 - phi))",
        h.mdot_ratio_axis.n
    );
    for a in &h.arrays {
        let _ = writeln!(
            t,
            "  array {:<22} [{}] {}",
            a.name,
            a.shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(" x "),
            a.units
        );
    }
    let s = &h.stats;
    let _ = writeln!(
        t,
        "points {}, failures {}, round trip P_exp max {:.2e} rms {:.2e}, mdot max {:.2e}, uncovered {}/{}",
        s.points_solved,
        s.failures,
        s.roundtrip_p_exp_max_rel,
        s.roundtrip_p_exp_rms_rel,
        s.roundtrip_mdot_max_rel,
        s.roundtrip_uncovered,
        s.roundtrip_nodes
    );
    Ok(t)
}
