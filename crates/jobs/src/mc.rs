//! `absrp-sweep mc`: Monte Carlo dispersion analysis of one flown design (runs.csv,
//! mc_summary.json, mc.mcap and plots).

use crate::driver::{Counter, Identity, Job, Observe, Outcome, RunOptions, SetJob, Work, Written};
use crate::fly::sanitize;
use crate::shard::{Shard, ShardInfo};
use crate::{plots, JobError};
use absrp_traj::montecarlo::{
    dispersed_inputs, fly_run, replay_run, sample_inputs, summarize, FailureCause, McConfig,
    RunInputs, RunOutcome, Summary, INPUT_NAMES, N_INPUTS,
};
use absrp_traj::MissionConfig;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub struct McOptions {
    pub config: PathBuf,
    pub runs: Option<usize>,
    pub seed: Option<u64>,
    pub out_dir: PathBuf,
    pub threads: Option<usize>,
    /// A directory of maps from `absrp-map generate` (default: the map cache).
    pub maps: Option<PathBuf>,
    /// `--shard I/N` (else the Slurm array task, if any).
    pub shard: Option<String>,
    /// `--replay K`: fly only run K of the set again and write its whole flight.
    pub replay: Option<usize>,
    /// `--resume`: do nothing when `--out` already holds this job's verified set.
    pub resume: bool,
}

/// Kind of an mc shard directory's `shard.json`.
pub const MC_SHARD: &str = "absrp.mc.shard";
/// The job name in a whole Monte Carlo set's manifest.
pub const MC_SET: &str = "mc";

/// What `mc_summary.json` holds: the reduction plus what produced it.
#[derive(Serialize)]
struct SummaryFile<'a> {
    name: &'a str,
    mission: &'a str,
    seed: u64,
    #[serde(flatten)]
    summary: &'a Summary,
    /// The undispersed flight of the same mission.
    nominal: &'a RunOutcome,
    dispersions: &'a absrp_traj::montecarlo::Dispersions,
}

/// A Monte Carlo job: one mission flown `runs` times on seeded draws of its dispersions.
pub struct McJob {
    pub cfg: McConfig,
    config_text: String,
    mission_text: String,
    mission: MissionConfig,
    map: Option<Arc<absrp_propmap::PropMap>>,
}

/// The runs a Monte Carlo job (or shard) flew.
pub struct McRuns {
    /// The undispersed flight of the same mission.
    pub nominal: RunOutcome,
    /// The draws of the runs, in run order.
    pub inputs: Vec<RunInputs>,
    pub runs: Vec<RunOutcome>,
}

impl McJob {
    /// The job of an mc config file: the config with `--runs`/`--seed` applied, its mission
    /// (relative to the config), validated against each other, and the mission's map.
    pub fn load(o: &McOptions) -> Result<Self, JobError> {
        let text = crate::read_text(&o.config)?;
        let ctx = o.config.display().to_string();
        let mut cfg = McConfig::from_toml(&text).map_err(|e| JobError::from(e).context(&ctx))?;
        if let Some(n) = o.runs {
            cfg.runs = n;
        }
        if let Some(s) = o.seed {
            cfg.seed = s;
        }
        cfg.validate()
            .map_err(|e| JobError::from(e).context("--runs"))?;
        if let Some(n) = o.threads {
            crate::driver::check_threads(n)?;
        }
        let mission_path = o
            .config
            .parent()
            .unwrap_or(Path::new("."))
            .join(&cfg.mission);
        let mission_text = crate::read_text(&mission_path)?;
        let mut mission = MissionConfig::from_toml(&mission_text)
            .map_err(|e| JobError::from(e).context(mission_path.display()))?;
        cfg.dispersions
            .validate_for(&mission, true)
            .map_err(|e| JobError::from(e).context(o.config.display()))?;
        if cfg.entry_guidance {
            mission = mission
                .with_guided_entry()
                .map_err(|e| JobError::from(e).context(mission_path.display()))?;
        }
        let map = match mission.engine.as_ref() {
            Some(e) if e.map_file.is_none() => {
                let db = absrp_thermo::ThermoDb::embedded();
                let source = crate::driver::map_source(o.maps.as_deref(), None, None)?;
                let m = source.map(&db, e.of, e.model).map_err(|err| match source {
                    absrp_propmap::MapSource::Dir(_) => JobError::input(err.to_string()),
                    _ => JobError::from(err),
                })?;
                Some(Arc::new(m))
            }
            _ => None,
        };
        Ok(Self {
            cfg,
            config_text: text,
            mission_text,
            mission,
            map,
        })
    }

    fn summary_file<'a>(
        &'a self,
        summary: &'a Summary,
        nominal: &'a RunOutcome,
    ) -> SummaryFile<'a> {
        SummaryFile {
            name: &self.cfg.name,
            mission: &self.cfg.mission,
            seed: self.cfg.seed,
            summary,
            nominal,
            dispersions: &self.cfg.dispersions,
        }
    }
}

impl Job for McJob {
    fn name(&self) -> &'static str {
        "mc"
    }

    type Output = McRuns;

    fn unit(&self) -> &'static str {
        "runs"
    }

    fn items(&self) -> usize {
        self.cfg.runs
    }

    fn run(&self, work: &Work) -> Result<McRuns, JobError> {
        let nominal = fly_run(
            &self.mission,
            self.map.clone(),
            &RunInputs::undispersed(),
            0,
        )?;
        let inputs: Vec<RunInputs> = work
            .owned
            .iter()
            .map(|&k| sample_inputs(&self.cfg.dispersions, self.cfg.seed, k))
            .collect();
        let counter = Counter::new(work);
        let runs = work
            .owned
            .par_iter()
            .zip(&inputs)
            .map(|(&k, x)| {
                let r = fly_run(&self.mission, self.map.clone(), x, k).map_err(JobError::from);
                counter.tick();
                r
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(McRuns {
            nominal,
            inputs,
            runs,
        })
    }
}

impl SetJob for McJob {
    type Summary = Summary;

    fn identity(&self) -> Identity {
        let mut inputs = BTreeMap::new();
        inputs.insert("config".to_string(), self.config_text.clone());
        inputs.insert("mission".to_string(), self.mission_text.clone());
        Identity {
            set: MC_SET,
            shard_kind: MC_SHARD,
            config_hash: crate::shard::inputs_hash(&[&self.config_text, &self.mission_text]),
            seed: Some(self.cfg.seed),
            inputs,
        }
    }

    /// runs.csv, mc_summary.json, mc.mcap and the plots.
    fn write_set(&self, dir: &Path, out: &McRuns) -> Result<Written<Summary>, JobError> {
        let cfg = &self.cfg;
        let dispersed = dispersed_inputs(&cfg.dispersions);
        let summary = summarize(&out.inputs, &out.runs, &dispersed);
        let mut files = Vec::new();
        let put = |name: &str, bytes: &[u8], files: &mut Vec<String>| -> Result<(), JobError> {
            let p = dir.join(name);
            crate::write_file(&p, bytes)?;
            files.push(p.display().to_string());
            Ok(())
        };
        put("runs.csv", &runs_csv(&out.inputs, &out.runs)?, &mut files)?;
        let sf = self.summary_file(&summary, &out.nominal);
        let json = serde_json::to_vec_pretty(&sf).map_err(|e| JobError::failed(e.to_string()))?;
        put("mc_summary.json", &json, &mut files)?;
        put(
            "mc.mcap",
            &mcap_bytes(
                &self.config_text,
                &self.mission_text,
                &out.inputs,
                &out.runs,
                &sf,
            )?,
            &mut files,
        )?;
        for p in mc_plots(dir, &sanitize(&cfg.name), &out.inputs, &out.runs, &summary)? {
            files.push(p.display().to_string());
        }
        Ok(Written::new(summary, files))
    }

    /// The rows of the shard's runs in `runs.csv`'s format; `shard.json` keeps the run count
    /// and the nominal run.
    fn write_shard(&self, dir: &Path, out: &McRuns) -> Result<BTreeMap<String, String>, JobError> {
        crate::write_file(&dir.join("runs.csv"), &runs_csv(&out.inputs, &out.runs)?)?;
        let mut extra = BTreeMap::new();
        extra.insert("runs".to_string(), self.cfg.runs.to_string());
        extra.insert(
            "nominal".to_string(),
            row_of(&RunInputs::undispersed(), &out.nominal).join("\u{1f}"),
        );
        Ok(extra)
    }

    fn from_shards(
        shards: &[(PathBuf, ShardInfo)],
        _out: &Path,
    ) -> Result<(Self, McRuns), JobError> {
        let info = &shards[0].1;
        let text = info.inputs.get("config").cloned().unwrap_or_default();
        let mission_text = info.inputs.get("mission").cloned().unwrap_or_default();
        let mut cfg =
            McConfig::from_toml(&text).map_err(|e| JobError::from(e).context("shard config"))?;
        cfg.seed = info.seed;
        cfg.runs = info.total;
        let mission = MissionConfig::from_toml(&mission_text)
            .map_err(|e| JobError::from(e).context("shard mission"))?;
        let nominal_row: Vec<String> = info
            .extra
            .get("nominal")
            .map(|r| r.split('\u{1f}').map(String::from).collect())
            .unwrap_or_default();
        let (_, nominal) = parse_row(&nominal_row)
            .map_err(|e| JobError::input(format!("shard nominal run: {e}")))?;
        let mut all: Vec<Option<(RunInputs, RunOutcome)>> = vec![None; cfg.runs];
        for (d, _) in shards {
            let p = d.join("runs.csv");
            let body = crate::read_text(&p)?;
            let mut rd = csv::Reader::from_reader(body.as_bytes());
            for rec in rd.records() {
                let rec = rec.map_err(|e| JobError::input(format!("{}: {e}", p.display())))?;
                let row: Vec<String> = rec.iter().map(String::from).collect();
                let (x, r) = parse_row(&row)
                    .map_err(|e| JobError::input(format!("{}: {e}", p.display())))?;
                let k = r.run;
                if k >= cfg.runs || all[k].is_some() {
                    return Err(JobError::input(format!(
                        "{}: run {k} outside the set or given twice",
                        p.display()
                    )));
                }
                all[k] = Some((x, r));
            }
        }
        if let Some(k) = all.iter().position(|v| v.is_none()) {
            return Err(JobError::input(format!("merged shards lack run {k}")));
        }
        let (inputs, runs): (Vec<RunInputs>, Vec<RunOutcome>) = all.into_iter().flatten().unzip();
        let job = McJob {
            cfg,
            config_text: text,
            mission_text,
            mission,
            map: None,
        };
        Ok((
            job,
            McRuns {
                nominal,
                inputs,
                runs,
            },
        ))
    }
}

pub fn run_mc(o: McOptions, obs: &dyn Observe) -> Result<String, JobError> {
    let job = McJob::load(&o)?;
    if let Some(k) = o.replay {
        return replay(&o.out_dir, &job.cfg, &job.mission, job.map.clone(), k);
    }
    let run = RunOptions {
        out_dir: o.out_dir.clone(),
        threads: o.threads,
        shard: Shard::from_flag_or_env(o.shard.as_deref())?,
        resume: o.resume,
    };
    Ok(outcome_text(
        &job,
        &crate::driver::run(&job, &run, obs)?,
        &o.out_dir,
    ))
}

/// The text of an mc run: the summary of a whole set, or what a shard holds.
fn outcome_text(job: &McJob, outcome: &Outcome<McJob>, out: &Path) -> String {
    let cfg = &job.cfg;
    match outcome {
        Outcome::Set {
            summary,
            output,
            files,
            seconds,
        } => summary_text(cfg, summary, &output.nominal, *seconds, files),
        Outcome::Shard {
            shard,
            owned,
            seconds,
            ..
        } => format!(
            "absrp-sweep mc: {} — shard {}/{}: {owned} of {} runs in {seconds:.1} s into {}; \
             join the shards with absrp-sweep merge DIRS... --out DIR\n",
            cfg.name,
            shard.index,
            shard.count,
            cfg.runs,
            out.display()
        ),
        Outcome::Resumed { files } => format!(
            "absrp-sweep mc: {} — {} already holds this run's verified set ({} files); \
             nothing to do (--resume)\n",
            cfg.name,
            out.display(),
            files.len()
        ),
    }
}

/// `--replay K`: run K's inputs, its flight as `run_K.csv` (the trajectory columns of
/// `absrp-sweep fly`) and its events and landing in words.
fn replay(
    out: &Path,
    cfg: &McConfig,
    mission: &MissionConfig,
    map: Option<Arc<absrp_propmap::PropMap>>,
    k: usize,
) -> Result<String, JobError> {
    if k >= cfg.runs {
        return Err(JobError::input(format!(
            "--replay: run {k} is not in the set (valid: 0..{} with runs = {})",
            cfg.runs, cfg.runs
        )));
    }
    let x = sample_inputs(&cfg.dispersions, cfg.seed, k);
    let outcome = fly_run(mission, map.clone(), &x, k)?;
    let (_, res) = replay_run(mission, map, &x)?;
    let name = format!("run_{k}.csv");
    // added to the set in `out` (its manifest lists it), not a new set
    let csv =
        crate::outset::add_file(out, &name, &crate::fly::csv_bytes(&res.trajectory.samples)?)?;
    let mut t = String::new();
    let _ = writeln!(t, "absrp-sweep mc --replay {k} (seed {}):", cfg.seed);
    for (n, v) in INPUT_NAMES.iter().zip(x.values) {
        if v != 0.0 {
            let _ = writeln!(t, "  {n:<28} {v:+.5}");
        }
    }
    for e in &res.trajectory.events {
        let s = res
            .trajectory
            .samples
            .iter()
            .rev()
            .find(|s| s.phase == e.phase)
            .copied();
        let _ = match s {
            Some(s) => writeln!(
                t,
                "  phase {} \"{}\" ended at t = {:.1} s by {}: {:.0} m, Mach {:.2}, {:.1} m/s",
                e.phase, e.phase_name, e.t_s, e.what, s.altitude_m, s.mach, s.speed_m_s
            ),
            None => writeln!(t, "  phase {} ended by {}", e.phase, e.what),
        };
    }
    let _ = if outcome.landed {
        writeln!(
            t,
            "  landed: {:.0} kg propellant, touchdown {:.2} m/s",
            outcome.propellant_kg, outcome.touchdown_speed_m_s
        )
    } else {
        writeln!(
            t,
            "  failed ({}): {}",
            outcome.cause.map_or("-", |c| c.name()),
            outcome.reason
        )
    };
    let _ = write!(t, "  file: {}", csv.display());
    Ok(t)
}

/// `absrp-sweep merge` of mc shards: the files one unsharded run writes.
pub fn merge_mc(dirs: &[PathBuf], out: &Path) -> Result<String, JobError> {
    let (job, outcome, n) = crate::driver::merge::<McJob>(dirs, out, MC_SHARD)?;
    Ok(outcome_text(&job, &outcome, out).replacen(
        &format!("in {:.1} s", 0.0),
        &format!("merged from {n} shards"),
        1,
    ))
}

fn runs_csv(inputs: &[RunInputs], runs: &[RunOutcome]) -> Result<Vec<u8>, JobError> {
    let e = |e: csv::Error| JobError::failed(format!("csv: {e}"));
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<&str> = vec!["run"];
    header.extend(INPUT_NAMES);
    header.extend([
        "landed",
        "reason",
        "touchdown_speed_m_s",
        "propellant_kg",
        "peak_heat_flux_w_cm2",
        "heat_load_j_cm2",
        "peak_deceleration_g",
        "staging_altitude_m",
        "staging_mach",
        "landing_ignition_altitude_m",
        "landing_ignition_mach",
        "oxidizer_stored_max_kg",
        "cause",
        "ignition_rule",
        "full_thrust_plans",
        "fallbacks",
    ]);
    w.write_record(&header).map_err(e)?;
    for (x, r) in inputs.iter().zip(runs) {
        w.write_record(row_of(x, r)).map_err(e)?;
    }
    w.into_inner()
        .map_err(|e| JobError::failed(format!("csv: {e}")))
}

/// One `runs.csv` row. Numbers are written in Rust's shortest round-trip form (NaN and inf
/// included), so a shard's rows parse back to the same bits.
fn row_of(x: &RunInputs, r: &RunOutcome) -> Vec<String> {
    let mut row: Vec<String> = vec![r.run.to_string()];
    row.extend(x.values.iter().map(|v| v.to_string()));
    row.push(r.landed.to_string());
    row.push(r.reason.clone());
    for v in [
        r.touchdown_speed_m_s,
        r.propellant_kg,
        r.peak_heat_flux_w_cm2,
        r.heat_load_j_cm2,
        r.peak_deceleration_g,
        r.staging_altitude_m,
        r.staging_mach,
        r.landing_ignition_altitude_m,
        r.landing_ignition_mach,
        r.oxidizer_stored_max_kg,
    ] {
        row.push(v.to_string());
    }
    row.push(r.cause.map_or(String::new(), |c| c.name().to_string()));
    row.push(r.ignition_rule.clone());
    row.push(r.full_thrust_plans.to_string());
    row.push(r.fallbacks.to_string());
    row
}

/// The inverse of [`row_of`] (the atmosphere profile is not kept: outputs use only the
/// scalar inputs).
fn parse_row(row: &[String]) -> Result<(RunInputs, RunOutcome), String> {
    let n_in = INPUT_NAMES.len();
    if row.len() != 1 + n_in + 2 + 14 {
        return Err(format!(
            "a run row has {} fields, expected {}",
            row.len(),
            n_in + 17
        ));
    }
    let f = |k: usize| -> Result<f64, String> {
        row[k]
            .parse::<f64>()
            .map_err(|_| format!("field {k} = {:?} is not a number", row[k]))
    };
    let run = row[0]
        .parse::<usize>()
        .map_err(|_| format!("bad run index {:?}", row[0]))?;
    let mut values = [0.0; N_INPUTS];
    for (k, v) in values.iter_mut().enumerate() {
        *v = f(1 + k)?;
    }
    let landed = match row[1 + n_in].as_str() {
        "true" => true,
        "false" => false,
        other => return Err(format!("landed = {other:?}")),
    };
    let b = 1 + n_in + 2;
    Ok((
        RunInputs {
            values,
            density_factor: None,
        },
        RunOutcome {
            run,
            landed,
            reason: row[1 + n_in + 1].clone(),
            touchdown_speed_m_s: f(b)?,
            propellant_kg: f(b + 1)?,
            peak_heat_flux_w_cm2: f(b + 2)?,
            heat_load_j_cm2: f(b + 3)?,
            peak_deceleration_g: f(b + 4)?,
            staging_altitude_m: f(b + 5)?,
            staging_mach: f(b + 6)?,
            landing_ignition_altitude_m: f(b + 7)?,
            landing_ignition_mach: f(b + 8)?,
            oxidizer_stored_max_kg: f(b + 9)?,
            cause: match row[b + 10].as_str() {
                "" => None,
                c => {
                    Some(FailureCause::from_name(c).ok_or_else(|| format!("unknown cause {c:?}"))?)
                }
            },
            ignition_rule: row[b + 11].clone(),
            full_thrust_plans: row[b + 12]
                .parse()
                .map_err(|_| format!("full_thrust_plans = {:?}", row[b + 12]))?,
            fallbacks: row[b + 13]
                .parse()
                .map_err(|_| format!("fallbacks = {:?}", row[b + 13]))?,
        },
    ))
}

/// The JSON message of one run: its inputs by name and its outcome.
fn run_message(x: &RunInputs, r: &RunOutcome) -> serde_json::Value {
    let inputs: serde_json::Map<String, serde_json::Value> = INPUT_NAMES
        .iter()
        .zip(x.values)
        .map(|(n, v)| (n.to_string(), serde_json::json!(v)))
        .collect();
    serde_json::json!({ "inputs": inputs, "outcome": r })
}

/// MCAP: both configs as metadata, /mc/run (one message per run, log time = run index µs)
/// and /mc/summary.
fn mcap_bytes(
    config_text: &str,
    mission_text: &str,
    inputs: &[RunInputs],
    runs: &[RunOutcome],
    summary: &SummaryFile,
) -> Result<Vec<u8>, JobError> {
    let mut meta = BTreeMap::new();
    meta.insert("config_toml".to_string(), config_text.to_string());
    meta.insert("mission_toml".to_string(), mission_text.to_string());
    let mut m = crate::mcap_out::JsonMcap::new("mc", meta)?;
    let msgs: Vec<(u64, serde_json::Value)> = inputs
        .iter()
        .zip(runs)
        .enumerate()
        .map(|(k, (x, r))| (k as u64 * 1000, run_message(x, r)))
        .collect();
    m.channel("absrp.McRun", "/mc/run", &msgs)?;
    let s = serde_json::to_value(summary).map_err(|e| JobError::failed(e.to_string()))?;
    m.channel("absrp.McSummary", "/mc/summary", &[(0, s)])?;
    m.finish()
}

/// Histograms of the outputs, the propellant CDF, and scatters of the runs against the two
/// inputs that drive the outcome most.
fn mc_plots(
    dir: &Path,
    stem: &str,
    inputs: &[RunInputs],
    runs: &[RunOutcome],
    summary: &Summary,
) -> Result<Vec<PathBuf>, JobError> {
    let mut out = Vec::new();
    let bins = (runs.len() as f64).sqrt().ceil().clamp(5.0, 40.0) as usize;
    let landed: Vec<&RunOutcome> = runs.iter().filter(|r| r.landed).collect();
    let hist: [(&str, &str, Vec<f64>); 4] = [
        (
            "propellant",
            "carried propellant consumed by landed runs (kg)",
            landed.iter().map(|r| r.propellant_kg).collect(),
        ),
        (
            "peak_heating",
            "peak stagnation heat flux (W/cm^2)",
            runs.iter().map(|r| r.peak_heat_flux_w_cm2).collect(),
        ),
        (
            "peak_g",
            "peak deceleration (Earth g)",
            runs.iter().map(|r| r.peak_deceleration_g).collect(),
        ),
        (
            "touchdown_speed",
            "touchdown speed of landed runs (m/s)",
            landed.iter().map(|r| r.touchdown_speed_m_s).collect(),
        ),
    ];
    for (name, label, v) in hist {
        if !v.iter().any(|x| x.is_finite()) {
            continue;
        }
        let p = dir.join(format!("{stem}_hist_{name}.png"));
        plots::histogram(
            &p,
            &format!("{stem}: {name}, {} runs", runs.len()),
            label,
            &v,
            bins,
        )?;
        out.push(p);
    }
    // empirical CDF of the propellant demand (failed runs demand "infinitely much")
    let mut demand: Vec<f64> = landed.iter().map(|r| r.propellant_kg).collect();
    demand.sort_by(f64::total_cmp);
    if !demand.is_empty() {
        let n = runs.len() as f64;
        let cdf: Vec<(f64, f64)> = demand
            .iter()
            .enumerate()
            .map(|(k, &x)| (x, (k + 1) as f64 / n))
            .collect();
        let (x0, x1) = (demand[0], demand[demand.len() - 1]);
        let p = dir.join(format!("{stem}_cdf_propellant.png"));
        let title = format!("{stem}: landing probability vs carried propellant");
        let mut l = plots::Lines::new(
            &title,
            "carried propellant (kg)",
            "fraction of runs landing",
            vec![("landed within the propellant", cdf)],
        )
        .reference("99 %", vec![(x0, 0.99), (x1, 0.99)]);
        if let Some(need) = summary.propellant_for_99pct_landing_kg {
            l = l.markers_named(
                "propellant for 99 %",
                vec![plots::Marker {
                    x: need,
                    y: 0.99,
                    label: format!("99 % land with {need:.0} kg"),
                }],
            );
        }
        plots::line_plot(&p, &l)?;
        out.push(p);
    }
    // failed runs by cause
    if !summary.failures.is_empty() {
        let p = dir.join(format!("{stem}_failures.png"));
        let title = format!(
            "{stem}: {} of {} runs failed, by cause",
            runs.len() - summary.landed,
            runs.len()
        );
        plots::stacked_bars(
            &p,
            &plots::Bars {
                title: &title,
                x_label: "cause",
                y_label: "failed runs",
                labels: summary
                    .failures
                    .iter()
                    .map(|c| c.cause.name().replace('_', " "))
                    .collect(),
                components: vec![(
                    "failed runs",
                    summary.failures.iter().map(|c| c.count as f64).collect(),
                )],
                secondary: None,
            },
        )?;
        out.push(p);
    }
    // the runs against the two most influential inputs: landed and failed apart
    for s in summary.sensitivity.iter().take(2) {
        let Some(k) = INPUT_NAMES.iter().position(|n| *n == s.input) else {
            continue;
        };
        let pts = |ok: bool| -> Vec<(f64, f64)> {
            inputs
                .iter()
                .zip(runs)
                .filter(|(_, r)| r.landed == ok)
                .map(|(x, r)| (x.values[k], r.propellant_kg))
                .collect()
        };
        let p = dir.join(format!("{stem}_scatter_{}.png", s.input));
        plots::scatter(
            &p,
            &format!("{stem}: runs against {}", s.input),
            s.input.as_str(),
            "carried propellant consumed (kg)",
            &[("landed", pts(true)), ("failed", pts(false))],
        )?;
        out.push(p);
    }
    Ok(out)
}

fn summary_text(
    cfg: &McConfig,
    s: &Summary,
    nominal: &RunOutcome,
    seconds: f64,
    files: &[String],
) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "absrp-sweep mc: {} — {} runs (seed {}) in {:.1} s",
        cfg.name, s.runs, cfg.seed, seconds
    );
    let _ = writeln!(
        t,
        "  nominal: {}, propellant {:.0} kg, peak heating {:.1} W/cm^2, peak {:.2} g",
        if nominal.landed {
            "landed"
        } else {
            "DID NOT LAND"
        },
        nominal.propellant_kg,
        nominal.peak_heat_flux_w_cm2,
        nominal.peak_deceleration_g
    );
    let (lo, hi) = s.landing_probability_ci95;
    let _ = writeln!(
        t,
        "  landed {}/{}: P = {:.3} (95 % CI {:.3}-{:.3}; one-sided 95 % lower bound {:.4}, \
         Clopper-Pearson)",
        s.landed, s.runs, s.landing_probability, lo, hi, s.landing_probability_lower95
    );
    let p = |name: &str, q: &absrp_traj::montecarlo::Percentiles, unit: &str, t: &mut String| {
        let _ = writeln!(
            t,
            "  {name:<22} p01 {:>9.2}  p50 {:>9.2}  p99 {:>9.2} {unit}",
            q.p01, q.p50, q.p99
        );
    };
    p("propellant", &s.propellant_kg, "kg", &mut t);
    p("peak heating", &s.peak_heat_flux_w_cm2, "W/cm^2", &mut t);
    p("peak deceleration", &s.peak_deceleration_g, "g", &mut t);
    p("touchdown speed", &s.touchdown_speed_m_s, "m/s", &mut t);
    let _ = writeln!(
        t,
        "  propellant for 99 % landing: {}",
        match s.propellant_for_99pct_landing_kg {
            Some(v) => format!("{v:.0} kg"),
            None => "not reachable (more than 1 % of the runs fail whatever the propellant)".into(),
        }
    );
    if !s.sensitivity.is_empty() {
        let ranked: Vec<String> = s
            .sensitivity
            .iter()
            .take(4)
            .map(|x| format!("{} ({:.2})", x.input, x.max_abs))
            .collect();
        let _ = writeln!(
            t,
            "  most influential on any output (max |Spearman|): {}",
            ranked.join(", ")
        );
    }
    if let Some((name, r)) = &s.most_influential_on_landing {
        let _ = writeln!(t, "  most influential on landing: {name} (Spearman {r:.2})");
    }
    for c in &s.failures {
        let drivers: Vec<String> = c
            .drivers
            .iter()
            .take(2)
            .map(|(n, r)| format!("{n} {r:+.2}"))
            .collect();
        let _ = writeln!(
            t,
            "  failed: {:<24} {:>5} runs  (driven by {})",
            c.cause.name(),
            c.count,
            if drivers.is_empty() {
                "no dispersed input".into()
            } else {
                drivers.join(", ")
            }
        );
    }
    let _ = writeln!(t, "  files: {}", files.join(", "));
    t
}
