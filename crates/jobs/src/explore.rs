//! `absrp-sweep explore`: the propulsion-system exploration study of thesis §4.3 — the
//! factorial's points (CSV, MCAP), the exact variance shares per factor and metric beside
//! thesis Table 9, the response surfaces' R², and Fig 41-style plots; sharded over the engine
//! designs like the other studies.

use crate::driver::{Identity, Job, Observe, Outcome, RunOptions, SetJob, Work, Written};
use crate::shard::{Shard, ShardInfo};
use crate::{plots, JobError};
use absrp_sizing::explore::{
    analyze_variance, fit_surfaces, run_points, EngineSurrogate, ExploreConfig, FitRow,
    MetricAnova, Point, DESIGN_VARIABLES, FACTORS, METRICS,
};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The bundled study (`data/config/explore_43.toml`).
pub const DEFAULT_EXPLORE_TOML: &str = include_str!("../data/explore_43.toml");
/// Kind of an explore shard directory's `shard.json`.
pub const EXPLORE_SHARD: &str = "absrp.explore.shard";

pub struct ExploreOptions {
    /// None: the bundled study.
    pub config: Option<PathBuf>,
    pub out_dir: PathBuf,
    pub threads: Option<usize>,
    pub maps: Option<PathBuf>,
    pub shard: Option<String>,
    /// `--resume`: do nothing when `--out` already holds this job's verified set.
    pub resume: bool,
}

/// The job name in a whole explore set's manifest.
pub const EXPLORE_SET: &str = "explore";

/// The §4.3 exploration as a job: its work items are the engine designs (each flown over
/// every flight state of the factorial).
pub struct ExploreJob {
    pub cfg: ExploreConfig,
    text: String,
    source: String,
    maps: absrp_propmap::MapSource,
}

impl ExploreJob {
    /// The job of an explore config (None: the bundled study); `maps` overrides its `[maps]`.
    pub fn load(config: Option<&Path>, maps: Option<&Path>) -> Result<Self, JobError> {
        let (text, source) =
            crate::driver::config_text(config, DEFAULT_EXPLORE_TOML, "bundled explore_43.toml")?;
        let cfg =
            ExploreConfig::from_toml(&text).map_err(|e| JobError::from(e).context(&source))?;
        let maps = crate::driver::map_source(maps, cfg.maps.dir.as_deref(), config)?;
        Ok(Self {
            cfg,
            text,
            source,
            maps,
        })
    }
}

impl Job for ExploreJob {
    fn name(&self) -> &'static str {
        "explore"
    }

    type Output = Vec<Point>;

    fn unit(&self) -> &'static str {
        "engine designs"
    }

    fn items(&self) -> usize {
        self.cfg.designs()
    }

    fn run(&self, work: &Work) -> Result<Vec<Point>, JobError> {
        let atm = self
            .cfg
            .atmosphere
            .build()
            .map_err(|e| JobError::input(format!("{}: atmosphere: {e}", self.source)))?;
        let db = absrp_thermo::ThermoDb::embedded();
        run_points(
            &self.cfg,
            atm.as_ref(),
            &db,
            &self.maps,
            &|d| work.owns(d),
            &|d, _| (work.progress)(d),
        )
        .map_err(JobError::from)
    }
}

impl SetJob for ExploreJob {
    /// The text block of the variance shares and fits.
    type Summary = String;

    fn identity(&self) -> Identity {
        let mut inputs = BTreeMap::new();
        inputs.insert("config".to_string(), self.text.clone());
        Identity {
            set: EXPLORE_SET,
            shard_kind: EXPLORE_SHARD,
            config_hash: crate::shard::inputs_hash(&[&self.text]),
            seed: Some(self.cfg.seed),
            inputs,
        }
    }

    fn write_set(&self, dir: &Path, points: &Vec<Point>) -> Result<Written<String>, JobError> {
        let (text, files) = write_outputs(dir, &self.cfg, &self.text, points)?;
        Ok(Written::new(text, files))
    }

    /// The shard's points in `points.csv`.
    fn write_shard(
        &self,
        dir: &Path,
        points: &Vec<Point>,
    ) -> Result<BTreeMap<String, String>, JobError> {
        crate::write_file(&dir.join("points.csv"), &crate::csv_bytes(points.iter())?)?;
        Ok(BTreeMap::new())
    }

    fn from_shards(
        shards: &[(PathBuf, ShardInfo)],
        _out: &Path,
    ) -> Result<(Self, Vec<Point>), JobError> {
        let text = shards[0]
            .1
            .inputs
            .get("config")
            .cloned()
            .unwrap_or_default();
        let cfg = ExploreConfig::from_toml(&text)
            .map_err(|e| JobError::from(e).context("shard config"))?;
        let mut points: Vec<Point> = Vec::with_capacity(cfg.points());
        for (d, s) in shards {
            let p = d.join("points.csv");
            let body = crate::read_text(&p)?;
            let mut rd = csv::Reader::from_reader(body.as_bytes());
            let before = points.len();
            for rec in rd.deserialize::<Point>() {
                points.push(rec.map_err(|e| JobError::input(format!("{}: {e}", p.display())))?);
            }
            let designs: Vec<usize> = {
                let mut v: Vec<usize> = points[before..]
                    .iter()
                    .map(|q| q.index / cfg.states())
                    .collect();
                v.dedup();
                v
            };
            if designs != s.covers || points.len() - before != s.covers.len() * cfg.states() {
                return Err(JobError::input(format!(
                    "{}: its points do not cover the designs its shard.json lists",
                    p.display()
                )));
            }
        }
        points.sort_by_key(|p| p.index);
        if points.iter().enumerate().any(|(i, p)| p.index != i) {
            return Err(JobError::input(
                "merged explore shards: a point is missing or duplicated",
            ));
        }
        let job = ExploreJob {
            cfg,
            text,
            source: "shard config".into(),
            maps: absrp_propmap::MapSource::default_cache(),
        };
        Ok((job, points))
    }
}

pub fn run_explore(o: ExploreOptions, obs: &dyn Observe) -> Result<String, JobError> {
    let job = ExploreJob::load(o.config.as_deref(), o.maps.as_deref())?;
    let run = RunOptions {
        out_dir: o.out_dir.clone(),
        threads: o.threads,
        shard: Shard::from_flag_or_env(o.shard.as_deref())?,
        resume: o.resume,
    };
    let outcome = crate::driver::run(&job, &run, obs)?;
    Ok(outcome_text(&job, &outcome, &o.out_dir, None))
}

/// The text of an explore run, a shard or a merge (`merged`: the number of shards).
fn outcome_text(
    job: &ExploreJob,
    outcome: &Outcome<ExploreJob>,
    out: &Path,
    merged: Option<usize>,
) -> String {
    let cfg = &job.cfg;
    match outcome {
        Outcome::Set {
            summary,
            output,
            files,
            seconds,
        } => {
            let how = match merged {
                Some(n) => format!("merged from {n} shards"),
                None => format!("in {seconds:.1} s"),
            };
            format!(
                "absrp-sweep explore: {} — {} points {how}\n{summary}  files: {}\n",
                cfg.name,
                output.len(),
                files.join(", ")
            )
        }
        Outcome::Shard { shard, output, .. } => {
            let mut designs: Vec<usize> = output.iter().map(|p| p.index / cfg.states()).collect();
            designs.dedup();
            format!(
                "absrp-sweep explore: {} — shard {}/{}: {} of {} engine designs ({} points) \
                 into {}; join the shards with absrp-sweep merge DIRS... --out DIR\n",
                cfg.name,
                shard.index,
                shard.count,
                designs.len(),
                cfg.designs(),
                output.len(),
                out.display()
            )
        }
        Outcome::Resumed { files } => format!(
            "absrp-sweep explore: {} — {} already holds this run's verified set ({} files); \
             nothing to do (--resume)\n",
            cfg.name,
            out.display(),
            files.len()
        ),
    }
}

/// The study's reduction, as `explore_summary.json` holds it.
#[derive(Serialize)]
struct Summary<'a> {
    name: &'a str,
    points: usize,
    factors: [&'a str; 6],
    dims: [usize; 6],
    choke_limited_points: usize,
    clamped_points: usize,
    variance: &'a [MetricAnova],
    fits: &'a [FitRow],
    /// The log surfaces flown as an engine on the study's own points (the regime predicted,
    /// not given): what `[surrogate]` in a sweep config would fly.
    surrogates: Vec<SurrogateCheckOrError>,
}

#[derive(Serialize)]
struct SurrogateCheckOrError {
    basis: &'static str,
    #[serde(flatten)]
    check: Option<absrp_sizing::explore::SurrogateCheck>,
    error: String,
}

#[derive(Serialize)]
struct AnovaRow<'a> {
    metric: &'a str,
    factor: &'a str,
    main_share: f64,
    total_share: f64,
    /// Rank among the design variables by total share (1 = most), 0 for flight factors.
    level: usize,
    /// Thesis Table 9's level, 0 where it gives none.
    thesis_level: usize,
}

#[derive(Serialize)]
struct FitCsvRow<'a> {
    metric: &'a str,
    basis: &'a str,
    terms: usize,
    dependent_terms: usize,
    r2: f64,
    r2_target: f64,
    cv_r2: f64,
    folds: usize,
    median_rel_error: f64,
    max_rel_error: f64,
    error: &'a str,
}

fn write_outputs(
    dir: &Path,
    cfg: &ExploreConfig,
    config_text: &str,
    points: &[Point],
) -> Result<(String, Vec<String>), JobError> {
    if points.len() != cfg.points() {
        return Err(JobError::failed(format!(
            "explore: {} of {} points",
            points.len(),
            cfg.points()
        )));
    }
    let variance = analyze_variance(cfg, points);
    let fits = fit_surfaces(cfg, points);
    let mut anova_rows = Vec::new();
    for m in &variance {
        let Some(a) = &m.anova else { continue };
        for (i, f) in FACTORS.iter().enumerate() {
            let rank = |r: &[String]| r.iter().position(|x| x == f).map_or(0, |k| k + 1);
            anova_rows.push(AnovaRow {
                metric: &m.metric,
                factor: f,
                main_share: a.main[i],
                total_share: a.total[i],
                level: if i < DESIGN_VARIABLES {
                    rank(&m.ranking)
                } else {
                    0
                },
                thesis_level: rank(&m.thesis_ranking),
            });
        }
        anova_rows.push(AnovaRow {
            metric: &m.metric,
            factor: "interactions",
            main_share: a.interactions,
            total_share: f64::NAN,
            level: 0,
            thesis_level: 0,
        });
    }
    let fit_rows: Vec<FitCsvRow> = fits
        .iter()
        .map(|f| {
            let q = f.quality.as_ref();
            let g = |h: fn(&absrp_sizing::explore::fit::FitQuality) -> f64| q.map_or(f64::NAN, h);
            FitCsvRow {
                metric: &f.metric,
                basis: &f.basis,
                terms: q.map_or(0, |q| q.terms),
                dependent_terms: q.map_or(0, |q| q.dependent_terms),
                r2: g(|q| q.r2),
                r2_target: g(|q| q.r2_target),
                cv_r2: g(|q| q.cv_r2),
                folds: q.map_or(0, |q| q.folds),
                median_rel_error: g(|q| q.median_rel_error),
                max_rel_error: g(|q| q.max_rel_error),
                error: &f.error,
            }
        })
        .collect();
    let summary = Summary {
        name: &cfg.name,
        points: points.len(),
        factors: FACTORS,
        dims: cfg.dims(),
        choke_limited_points: points.iter().filter(|p| p.choke_limited).count(),
        clamped_points: points.iter().filter(|p| p.clamped).count(),
        variance: &variance,
        fits: &fits,
        surrogates: ["log_by_regime", "log_quadratic_by_regime"]
            .into_iter()
            .map(|b| match EngineSurrogate::fit(cfg, b, points) {
                Ok(s) => SurrogateCheckOrError {
                    basis: b,
                    check: Some(s.check(points, cfg.inlet_area_m2)),
                    error: String::new(),
                },
                Err(e) => SurrogateCheckOrError {
                    basis: b,
                    check: None,
                    error: e.to_string(),
                },
            })
            .collect(),
    };
    let points_csv = crate::csv_bytes(points.iter())?;
    let anova_csv = crate::csv_bytes(anova_rows.iter())?;
    let fits_csv = crate::csv_bytes(fit_rows.iter())?;
    let json = serde_json::to_vec_pretty(&summary).map_err(|e| JobError::failed(e.to_string()))?;
    let mcap = mcap_bytes(config_text, points, &variance, &fits)?;
    std::fs::create_dir_all(dir)
        .map_err(|e| JobError::input(format!("cannot create {}: {e}", dir.display())))?;
    let mut files = Vec::new();
    for (name, bytes) in [
        ("points.csv", &points_csv),
        ("anova.csv", &anova_csv),
        ("fits.csv", &fits_csv),
        ("explore_summary.json", &json),
        ("explore.mcap", &mcap),
    ] {
        let p = dir.join(name);
        crate::write_file(&p, bytes)?;
        files.push(p.display().to_string());
    }
    files.extend(fig41_plots(dir, cfg, points)?);
    Ok((summary_text(&summary), files))
}

/// Fig 41 (thesis §4.3): each of ṁ, I_SP and P_exp against a random abscissa in [0, 1),
/// coloured by the level of one design variable; one plot per metric and design variable.
fn fig41_plots(dir: &Path, cfg: &ExploreConfig, points: &[Point]) -> Result<Vec<String>, JobError> {
    let labels = [
        ("mdot_kg_s", "propellant flow (kg/s)"),
        ("isp_s", "I_SP (s)"),
        ("p_exp_pa", "expansion pressure P_exp (Pa)"),
    ];
    let level_lists = [
        &cfg.levels.of,
        &cfg.levels.expansion_ratio,
        &cfg.levels.exit_area_m2,
        &cfg.levels.pressure_ratio,
    ];
    let mut out = Vec::new();
    for (metric, y_label) in labels {
        let k = METRICS.iter().position(|m| *m == metric).unwrap_or(0);
        for (i, levels) in level_lists.iter().enumerate() {
            let names: Vec<String> = levels
                .iter()
                .map(|l| format!("{} = {l}", FACTORS[i]))
                .collect();
            let mut groups: Vec<(&str, Vec<(f64, f64)>)> =
                names.iter().map(|n| (n.as_str(), Vec::new())).collect();
            for p in points {
                let g = levels.iter().position(|l| *l == p.factor(i)).unwrap_or(0);
                groups[g].1.push((abscissa(cfg.seed, p.index), p.metric(k)));
            }
            let path = dir.join(format!("fig41_{metric}_by_{}.png", FACTORS[i]));
            plots::scatter(
                &path,
                &format!("{metric} over the factorial, coloured by {}", FACTORS[i]),
                "random abscissa (separates the points)",
                y_label,
                &groups,
            )?;
            out.push(path.display().to_string());
        }
    }
    Ok(out)
}

/// The random abscissa of point `index`: a SplitMix64 hash of the seed and the index, so it
/// does not depend on sharding or threads.
fn abscissa(seed: u64, index: usize) -> f64 {
    let mut z = seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

fn mcap_bytes(
    config_text: &str,
    points: &[Point],
    variance: &[MetricAnova],
    fits: &[FitRow],
) -> Result<Vec<u8>, JobError> {
    let mut meta = BTreeMap::new();
    meta.insert("config_toml".to_string(), config_text.to_string());
    let mut m = crate::mcap_out::JsonMcap::new("explore", meta)?;
    let msgs = |v: Vec<serde_json::Value>| -> Vec<(u64, serde_json::Value)> {
        v.into_iter()
            .enumerate()
            .map(|(i, x)| (1000 * i as u64, x))
            .collect()
    };
    let j = |x: serde_json::Result<serde_json::Value>| x.unwrap_or_default();
    m.channel(
        "absrp.ExplorePoint",
        "/explore/point",
        &msgs(points.iter().map(|p| j(serde_json::to_value(p))).collect()),
    )?;
    m.channel(
        "absrp.ExploreVariance",
        "/explore/variance",
        &msgs(
            variance
                .iter()
                .map(|v| j(serde_json::to_value(v)))
                .collect(),
        ),
    )?;
    m.channel(
        "absrp.ExploreFit",
        "/explore/fit",
        &msgs(fits.iter().map(|f| j(serde_json::to_value(f))).collect()),
    )?;
    m.finish()
}

fn summary_text(s: &Summary) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "  {} choke-limited, {} with a clamped map lookup",
        s.choke_limited_points, s.clamped_points
    );
    let _ = writeln!(
        t,
        "  design variables by total variance share (Level 1 first; thesis Table 9 after |):"
    );
    for m in s.variance {
        let Some(a) = &m.anova else {
            let _ = writeln!(
                t,
                "    {:<20} no decomposition (a non-finite value)",
                m.metric
            );
            continue;
        };
        let ranked: Vec<String> = m
            .ranking
            .iter()
            .map(|f| {
                let i = FACTORS.iter().position(|x| x == f).unwrap_or(0);
                format!("{f} {:.0} %", 100.0 * a.total[i])
            })
            .collect();
        let _ = writeln!(
            t,
            "    {:<20} {}{}",
            m.metric,
            ranked.join(", "),
            if m.thesis_ranking.is_empty() {
                String::new()
            } else {
                format!(" | {}", m.thesis_ranking.join(", "))
            }
        );
    }
    let _ = writeln!(t, "  response surfaces, R² (5-fold cross-validated R²):");
    for metric in METRICS {
        let cells: Vec<String> = s
            .fits
            .iter()
            .filter(|f| f.metric == metric)
            .map(|f| match &f.quality {
                Some(q) => format!("{} {:.3} ({:.3})", f.basis, q.r2, q.cv_r2),
                None => format!("{} -", f.basis),
            })
            .collect();
        let _ = writeln!(t, "    {metric:<20} {}", cells.join(", "));
    }
    let _ = writeln!(
        t,
        "  surrogate engines (regime predicted), median / 99th-percentile relative error:"
    );
    for c in &s.surrogates {
        match &c.check {
            Some(k) => {
                let cells: Vec<String> = k
                    .metrics
                    .iter()
                    .map(|m| {
                        format!(
                            "{} {:.2} / {:.1} %",
                            m.metric,
                            100.0 * m.median_rel_error,
                            100.0 * m.p99_rel_error
                        )
                    })
                    .collect();
                let _ = writeln!(
                    t,
                    "    {:<24} regime right at {:.1} %; {}",
                    c.basis,
                    100.0 * k.regime_agreement,
                    cells.join(", ")
                );
            }
            None => {
                let _ = writeln!(t, "    {:<24} not fitted: {}", c.basis, c.error);
            }
        }
    }
    t
}

/// `absrp-sweep merge` of explore shards: the files one unsharded run writes.
pub fn merge_explore(dirs: &[PathBuf], out: &Path) -> Result<String, JobError> {
    let (job, outcome, n) = crate::driver::merge::<ExploreJob>(dirs, out, EXPLORE_SHARD)?;
    Ok(outcome_text(&job, &outcome, out, Some(n)))
}
