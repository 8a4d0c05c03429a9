//! `absrp-map kinetics ignition|burn --config ...`: the thesis's finite-rate studies —
//! ignition delay over compression pressure ratio and fuel preheat at trajectory points
//! (Fig 22, §2.4.2) and burning time of an established flame over temperature and pressure
//! (Fig 23, §2.4.3) — as CSV and PNG.

use crate::driver::{Observe, Ticker};
use crate::fly::sanitize;
use crate::{csv_bytes, plots, JobError};
use absrp_kinetics::{
    burn_time, ignition, Feed, Ignition, KineticsError, Magnesium, Mechanism, NoIgnition,
    StudyOptions,
};
use absrp_thermo::ThermoDb;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

impl From<KineticsError> for JobError {
    fn from(e: KineticsError) -> Self {
        match e {
            KineticsError::Integration { .. } | KineticsError::NoConvergence { .. } => {
                JobError::failed(e.to_string())
            }
            KineticsError::Thermo(t) => t.into(),
            _ => JobError::input(e.to_string()),
        }
    }
}

/// `n` nodes from `min` to `max`, geometric or linear.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    pub min: f64,
    pub max: f64,
    pub n: usize,
}

impl Range {
    fn nodes(&self, log: bool) -> Vec<f64> {
        if self.n == 1 {
            return vec![self.min];
        }
        (0..self.n)
            .map(|k| {
                let s = k as f64 / (self.n - 1) as f64;
                if log {
                    self.min * (self.max / self.min).powf(s)
                } else {
                    self.min + (self.max - self.min) * s
                }
            })
            .collect()
    }
    fn check(&self, field: &str, lo: f64, hi: f64) -> Result<(), JobError> {
        if !(self.min >= lo
            && self.max <= hi
            && self.min <= self.max
            && (1..=1000).contains(&self.n))
        {
            return Err(JobError::input(format!(
                "invalid {field} = {{ min = {}, max = {}, n = {} }}: need {lo} <= min <= max <= {hi} and 1 <= n <= 1000",
                self.min, self.max, self.n
            )));
        }
        Ok(())
    }
}

/// A freestream trajectory point (thesis Table 2 or interpolated between its points).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryPoint {
    pub label: String,
    pub mach: f64,
    pub p_pa: f64,
    pub t_k: f64,
    #[serde(default)]
    pub source: String,
}

fn default_gamma() -> f64 {
    1.3
}
fn default_storage() -> f64 {
    298.15
}
fn default_mechanism() -> Option<PathBuf> {
    None
}

/// Ignition study config (thesis Fig 22).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IgnitionConfig {
    pub name: String,
    pub title: String,
    pub of_ratio: f64,
    /// Ratio of specific heats of CO2 for the shock and the compression (thesis: 1.3).
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Fuel storage temperature T_f,1, K (preheat ratio 0).
    #[serde(default = "default_storage")]
    pub fuel_storage_t_k: f64,
    pub magnesium: Vec<Magnesium>,
    /// Isentropic compression pressure ratio P_comb/P_inlet (log-spaced).
    pub pressure_ratio: Range,
    /// Fuel preheat ratio α = (T_f,2 − T_f,1)/(T_ox − T_f,1) (linear).
    pub preheat: Range,
    #[serde(default = "default_mechanism")]
    pub mechanism: Option<PathBuf>,
    #[serde(default)]
    pub options: StudyOptions,
    pub points: Vec<TrajectoryPoint>,
}

/// Burning-time study config (thesis Fig 23).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BurnConfig {
    pub name: String,
    pub title: String,
    pub of_ratio: f64,
    pub magnesium: Magnesium,
    pub temperatures_k: Vec<f64>,
    /// Pressures, Pa (log-spaced).
    pub pressure_pa: Range,
    /// Chamber residence time drawn for comparison, s (thesis §2.5.3: about 3 ms).
    #[serde(default)]
    pub residence_time_s: Option<f64>,
    #[serde(default = "default_mechanism")]
    pub mechanism: Option<PathBuf>,
    #[serde(default)]
    pub options: StudyOptions,
}

pub struct KineticsOptions {
    pub config: PathBuf,
    /// The output set (default: `out/kinetics/<name>`).
    pub out_dir: Option<PathBuf>,
}

/// Where a kinetics study's set goes without `--out`: `<root>/<name>`.
pub const DEFAULT_KINETICS_ROOT: &str = "out/kinetics";

/// The output set `out` (or `out/kinetics/<stem>`) of kinetics study `job`, begun before the
/// work.
fn begin_set(
    out: &Option<PathBuf>,
    stem: &str,
    job: &'static str,
    inputs: &[&str],
) -> Result<crate::outset::Study, JobError> {
    let out = crate::outset::set_dir(out.as_deref(), DEFAULT_KINETICS_ROOT, stem);
    crate::outset::Study::begin(&out, job, inputs)
}

/// A study config's text and what it says.
fn read_config<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<(String, T), JobError> {
    let text = crate::read_text(path)?;
    let cfg = absrp_core::parse_toml(&text)
        .map_err(|e| JobError::input(format!("{}: {e}", path.display())))?;
    Ok((text, cfg))
}

fn load_mechanism(path: &Option<PathBuf>, db: &ThermoDb) -> Result<Mechanism, JobError> {
    Ok(match path {
        Some(p) => Mechanism::from_path(p, db)?,
        None => Mechanism::from_toml(absrp_kinetics::MG_CO2_MECHANISM, db)?,
    })
}

fn check_options(o: &StudyOptions) -> Result<(), JobError> {
    let bad = |f: &str, v: f64, r: &str| {
        JobError::input(format!(
            "invalid options.{f} = {}: {r}",
            absrp_core::display_number(v)
        ))
    };
    if !(o.t_cap_s > 0.0 && o.t_cap_s <= 100.0) {
        return Err(bad("t_cap_s", o.t_cap_s, "must be in (0, 100] s"));
    }
    if !(o.steady_fraction > 0.0 && o.steady_fraction < 1.0) {
        return Err(bad(
            "steady_fraction",
            o.steady_fraction,
            "must be in (0, 1)",
        ));
    }
    if !(o.overshoot_fraction >= 0.0 && o.overshoot_fraction < 1.0) {
        return Err(bad(
            "overshoot_fraction",
            o.overshoot_fraction,
            "must be in [0, 1)",
        ));
    }
    if !(o.rtol >= 1e-10 && o.rtol <= 1e-2) {
        return Err(bad("rtol", o.rtol, "must be in 1e-10..1e-2"));
    }
    if !(o.atol_fraction > 0.0 && o.atol_fraction <= 1e-4) {
        return Err(bad(
            "atol_fraction",
            o.atol_fraction,
            "must be in (0, 1e-4]",
        ));
    }
    Ok(())
}

fn check_of(of: f64) -> Result<(), JobError> {
    let (lo, hi) = absrp_kinetics::combustion::OF_RANGE;
    if !(of >= lo && of <= hi) {
        return Err(JobError::input(format!(
            "invalid of_ratio = {of}: must be in {lo}-{hi}"
        )));
    }
    Ok(())
}

/// The oxidizer state of a trajectory point after the shock and the compressor
/// ([`absrp_traj::shock::compressed_oxidizer`]).
pub fn compressed_oxidizer(pt: &TrajectoryPoint, gamma: f64, pr: f64) -> (f64, f64) {
    absrp_traj::shock::compressed_oxidizer(pt.mach, pt.p_pa, pt.t_k, gamma, pr)
}

#[derive(Debug, Clone, Serialize)]
struct IgnitionRow {
    point: String,
    mach: f64,
    magnesium: String,
    pressure_ratio: f64,
    preheat_ratio: f64,
    p_chamber_pa: f64,
    t_oxidizer_k: f64,
    t_fuel_k: f64,
    t_mixture_k: f64,
    outcome: String,
    delay_s: Option<f64>,
    /// delay clipped at the cap (the thesis's plotted value)
    delay_clipped_s: f64,
    t_max_k: f64,
    t_equilibrium_k: f64,
    steps: usize,
}

fn mg_name(m: Magnesium) -> &'static str {
    match m {
        Magnesium::Gas => "gas",
        Magnesium::Solid => "solid",
    }
}

/// Run the ignition study; write `<name>.csv` and one PNG per point and fuel phase.
pub fn run_ignition(o: KineticsOptions, obs: &dyn Observe) -> Result<String, JobError> {
    let (text, cfg): (String, IgnitionConfig) = read_config(&o.config)?;
    check_of(cfg.of_ratio)?;
    check_options(&cfg.options)?;
    cfg.pressure_ratio.check("pressure_ratio", 1.0, 1.0e4)?;
    cfg.preheat.check("preheat", 0.0, 1.0)?;
    if !(cfg.gamma > 1.0 && cfg.gamma < 2.0) {
        return Err(JobError::input(format!(
            "invalid gamma = {}: must be in (1, 2)",
            cfg.gamma
        )));
    }
    if !(cfg.fuel_storage_t_k >= 150.0 && cfg.fuel_storage_t_k <= 900.0) {
        return Err(JobError::input(format!(
            "invalid fuel_storage_t_k = {}: must be in 150-900 K (solid magnesium)",
            cfg.fuel_storage_t_k
        )));
    }
    if cfg.points.is_empty() || cfg.magnesium.is_empty() {
        return Err(JobError::input(
            "invalid points/magnesium: at least one [[points]] entry and one magnesium phase",
        ));
    }
    for p in &cfg.points {
        if !(p.mach > 0.0 && p.mach < 30.0 && p.p_pa > 0.0 && p.t_k >= 150.0 && p.t_k <= 1000.0) {
            return Err(JobError::input(format!(
                "invalid points `{}`: need 0 < mach < 30, p_pa > 0, 150 <= t_k <= 1000",
                p.label
            )));
        }
    }
    let db = ThermoDb::embedded();
    let mech = load_mechanism(&cfg.mechanism, &db)?;
    let prs = cfg.pressure_ratio.nodes(true);
    let alphas = cfg.preheat.nodes(false);
    let mut jobs = Vec::new();
    for (ip, _) in cfg.points.iter().enumerate() {
        for &mg in &cfg.magnesium {
            for (ia, _) in alphas.iter().enumerate() {
                for (ir, _) in prs.iter().enumerate() {
                    jobs.push((ip, mg, ir, ia));
                }
            }
        }
    }
    let name = sanitize(&cfg.name);
    let mut set = begin_set(&o.out_dir, &name, "kinetics ignition", &[&text])?;
    let t0 = std::time::Instant::now();
    let pb = Ticker::begin(obs, "ignition", "runs", jobs.len());
    let rows = jobs
        .par_iter()
        .map(|&(ip, mg, ir, ia)| {
            let pt = &cfg.points[ip];
            let (p, t_ox) = compressed_oxidizer(pt, cfg.gamma, prs[ir]);
            let t_f = cfg.fuel_storage_t_k + alphas[ia] * (t_ox - cfg.fuel_storage_t_k);
            let feed = Feed {
                of_ratio: cfg.of_ratio,
                p_pa: p,
                t_oxidizer_k: t_ox,
                t_fuel_k: t_f,
                magnesium: mg,
            };
            let r = ignition(&mech, &db, &feed, &cfg.options);
            pb.tick();
            let r = r.map_err(|e| {
                JobError::from(e).context(format!(
                    "point {} Mg({}) pressure ratio {:.3} preheat {:.3}",
                    pt.label,
                    mg_name(mg),
                    prs[ir],
                    alphas[ia]
                ))
            })?;
            let outcome = match &r.outcome {
                Ignition::Ignited { .. } => "ignited",
                Ignition::NotIgnited(NoIgnition::NoRise { .. }) => "no_rise",
                Ignition::NotIgnited(NoIgnition::NoHeatRelease) => "no_heat_release",
                Ignition::NotIgnited(NoIgnition::ColdMixture { .. }) => "cold_mixture",
            };
            let delay = r.delay_s();
            Ok(IgnitionRow {
                point: pt.label.clone(),
                mach: pt.mach,
                magnesium: mg_name(mg).into(),
                pressure_ratio: prs[ir],
                preheat_ratio: alphas[ia],
                p_chamber_pa: p,
                t_oxidizer_k: t_ox,
                t_fuel_k: t_f,
                t_mixture_k: r.t_initial_k,
                outcome: outcome.into(),
                delay_s: delay,
                delay_clipped_s: delay
                    .unwrap_or(cfg.options.t_cap_s)
                    .min(cfg.options.t_cap_s),
                t_max_k: r.t_max_k,
                t_equilibrium_k: r.t_equilibrium_k,
                steps: r.stats.steps,
            })
        })
        .collect::<Result<Vec<_>, JobError>>()?;
    drop(pb);
    let elapsed = t0.elapsed().as_secs_f64();
    // all work done: write outputs
    crate::write_file(&set.path(&format!("{name}.csv")), &csv_bytes(&rows)?)?;
    let mut summary = String::new();
    let _ = writeln!(
        summary,
        "absrp-map kinetics ignition: {} — {} runs in {:.2} s ({} points x {} fuel phases x {} pressure ratios x {} preheat ratios), cap {} s",
        cfg.name,
        rows.len(),
        elapsed,
        cfg.points.len(),
        cfg.magnesium.len(),
        prs.len(),
        alphas.len(),
        cfg.options.t_cap_s
    );
    for pt in &cfg.points {
        for &mg in &cfg.magnesium {
            let mine: Vec<&IgnitionRow> = rows
                .iter()
                .filter(|r| r.point == pt.label && r.magnesium == mg_name(mg))
                .collect();
            let ignited: Vec<&&IgnitionRow> = mine.iter().filter(|r| r.delay_s.is_some()).collect();
            let min_pr = ignited
                .iter()
                .map(|r| r.pressure_ratio)
                .fold(f64::INFINITY, f64::min);
            let fastest = ignited
                .iter()
                .filter_map(|r| r.delay_s)
                .fold(f64::INFINITY, f64::min);
            let _ = writeln!(
                summary,
                "  {:<6} Mach {:.1} Mg({}): ignites in {:>4}/{} runs{}",
                pt.label,
                pt.mach,
                if mg == Magnesium::Gas { "g" } else { "s" },
                ignited.len(),
                mine.len(),
                if ignited.is_empty() {
                    String::from(" (never within the cap)")
                } else {
                    format!(
                        "; lowest igniting pressure ratio {:.1}, fastest delay {:.3e} s",
                        min_pr, fastest
                    )
                }
            );
            // heat map of log10(delay clipped at the cap)
            let values: Vec<Vec<f64>> = (0..prs.len())
                .map(|ir| {
                    (0..alphas.len())
                        .map(|ia| {
                            mine.iter()
                                .find(|r| {
                                    r.pressure_ratio == prs[ir] && r.preheat_ratio == alphas[ia]
                                })
                                .map(|r| r.delay_clipped_s.log10())
                                .unwrap_or(f64::NAN)
                        })
                        .collect()
                })
                .collect();
            // cells that never ignite within the cap are shown apart, not as the longest delay
            let no_ignition: Vec<Vec<bool>> = (0..prs.len())
                .map(|ir| {
                    (0..alphas.len())
                        .map(|ia| {
                            mine.iter().any(|r| {
                                r.pressure_ratio == prs[ir]
                                    && r.preheat_ratio == alphas[ia]
                                    && r.delay_s.is_none()
                            })
                        })
                        .collect()
                })
                .collect();
            if prs.len() >= 2 && alphas.len() >= 2 {
                let png = set.path(&format!(
                    "{name}_{}_mg_{}.png",
                    sanitize(&pt.label),
                    mg_name(mg)
                ));
                plots::grid_heatmap(
                    &png,
                    &plots::GridHeatmap {
                        title: format!(
                            "{} — {} (Mach {}), Mg({})",
                            cfg.title,
                            pt.label,
                            pt.mach,
                            if mg == Magnesium::Gas { "g" } else { "s" }
                        ),
                        x_label: "compression pressure ratio",
                        y_label: "fuel preheat ratio",
                        colorbar_label: "log10 ignition delay (s)".into(),
                        x_nodes: prs.clone(),
                        y_nodes: alphas.clone(),
                        values,
                        value_range: Some((-9.0, cfg.options.t_cap_s.log10())),
                        flagged: Some(plots::FlaggedCells {
                            label: format!(
                                "no ignition within {}",
                                absrp_core::display_number(cfg.options.t_cap_s) + " s"
                            ),
                            cells: no_ignition,
                        }),
                    },
                )?;
            }
        }
    }
    let _ = writeln!(summary, "  files: {}", set.files().join(", "));
    set.publish()?;
    Ok(summary)
}

#[derive(Debug, Clone, Serialize)]
struct BurnRow {
    t_initial_k: f64,
    p_pa: f64,
    p_atm: f64,
    magnesium: String,
    burn_time_s: Option<f64>,
    rule: String,
    t_start_k: f64,
    t_max_k: f64,
    t_end_k: f64,
    t_equilibrium_k: f64,
    steps: usize,
}

/// One standard atmosphere, Pa (for the atm column of the output only).
const ATM_PA: f64 = 101_325.0;

/// Run the burning-time study; write `<name>.csv` and `<name>.png`.
pub fn run_burn(o: KineticsOptions, obs: &dyn Observe) -> Result<String, JobError> {
    let (text, cfg): (String, BurnConfig) = read_config(&o.config)?;
    check_of(cfg.of_ratio)?;
    check_options(&cfg.options)?;
    cfg.pressure_pa.check("pressure_pa", 1.0, 1.0e8)?;
    if cfg.temperatures_k.is_empty()
        || cfg
            .temperatures_k
            .iter()
            .any(|t| !(*t >= 300.0 && *t <= 5000.0))
    {
        return Err(JobError::input(format!(
            "invalid temperatures_k = {:?}: need at least one, each in 300-5000 K",
            cfg.temperatures_k
        )));
    }
    if let Some(t) = cfg.residence_time_s {
        if !(t > 0.0 && t < 10.0) {
            return Err(JobError::input(format!(
                "invalid residence_time_s = {t}: must be in (0, 10) s"
            )));
        }
    }
    let db = ThermoDb::embedded();
    let mech = load_mechanism(&cfg.mechanism, &db)?;
    let ps = cfg.pressure_pa.nodes(true);
    let jobs: Vec<(f64, f64)> = cfg
        .temperatures_k
        .iter()
        .flat_map(|&t| ps.iter().map(move |&p| (t, p)))
        .collect();
    let name = sanitize(&cfg.name);
    let mut set = begin_set(&o.out_dir, &name, "kinetics burn", &[&text])?;
    let t0 = std::time::Instant::now();
    let pb = Ticker::begin(obs, "burn", "runs", jobs.len());
    let rows = jobs
        .par_iter()
        .map(|&(t, p)| {
            let r = burn_time(&mech, &db, t, p, cfg.of_ratio, cfg.magnesium, &cfg.options);
            pb.tick();
            let r = r.map_err(|e| JobError::from(e).context(format!("T {t} K, p {p:.1} Pa")))?;
            Ok(BurnRow {
                t_initial_k: t,
                p_pa: p,
                p_atm: p / ATM_PA,
                magnesium: mg_name(cfg.magnesium).into(),
                burn_time_s: r.burn_time_s,
                rule: format!("{:?}", r.rule).to_lowercase(),
                t_start_k: r.t_start_k,
                t_max_k: r.t_max_k,
                t_end_k: r.t_end_k,
                t_equilibrium_k: r.t_equilibrium_k,
                steps: r.stats.steps,
            })
        })
        .collect::<Result<Vec<_>, JobError>>()?;
    drop(pb);
    let elapsed = t0.elapsed().as_secs_f64();
    crate::write_file(&set.path(&format!("{name}.csv")), &csv_bytes(&rows)?)?;
    let png_path = set.path(&format!("{name}.png"));
    let labels: Vec<String> = cfg
        .temperatures_k
        .iter()
        .map(|t| format!("{t:.0} K"))
        .collect();
    let series: Vec<(&str, Vec<(f64, f64)>)> = cfg
        .temperatures_k
        .iter()
        .zip(&labels)
        .map(|(&t, l)| {
            (
                l.as_str(),
                rows.iter()
                    .filter(|r| r.t_initial_k == t)
                    .filter_map(|r| r.burn_time_s.map(|b| (r.p_atm, b * 1e3)))
                    .collect(),
            )
        })
        .collect();
    let mut lines = plots::Lines::new(&cfg.title, "pressure (atm)", "burning time (ms)", series);
    if let Some(tr) = cfg.residence_time_s {
        lines = lines.reference(
            "chamber residence time",
            vec![
                (ps[0] / ATM_PA, tr * 1e3),
                (ps[ps.len() - 1] / ATM_PA, tr * 1e3),
            ],
        );
    }
    plots::log_log_plot(&png_path, &lines)?;
    let mut summary = String::new();
    let _ = writeln!(
        summary,
        "absrp-map kinetics burn: {} — {} runs in {:.2} s, O/F {}, Mg({})",
        cfg.name,
        rows.len(),
        elapsed,
        cfg.of_ratio,
        if cfg.magnesium == Magnesium::Gas {
            "g"
        } else {
            "s"
        }
    );
    for &t in &cfg.temperatures_k {
        let mine: Vec<&BurnRow> = rows.iter().filter(|r| r.t_initial_k == t).collect();
        let times: Vec<f64> = mine.iter().filter_map(|r| r.burn_time_s).collect();
        let (lo, hi) = times
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
        let over = mine.iter().filter(|r| r.rule == "overshoot").count();
        let _ = writeln!(
            summary,
            "  {:>6.0} K (gas-phase start {:>6.0} K): burning time {:.3e}-{:.3e} s over {:.1e}-{:.1e} atm; {}/{} overshoot, {} did not burn out",
            t,
            mine[0].t_start_k,
            lo,
            hi,
            ps[0] / ATM_PA,
            ps[ps.len() - 1] / ATM_PA,
            over,
            mine.len(),
            mine.len() - times.len()
        );
    }
    let _ = writeln!(summary, "  files: {}", set.files().join(", "));
    set.publish()?;
    Ok(summary)
}

/// One reactor run written as a time history (`absrp-map kinetics profile`).
#[derive(Debug, Clone)]
pub struct ProfileOptions {
    pub feed: Feed,
    pub options: StudyOptions,
    pub mechanism: Option<PathBuf>,
    /// The output set (default: `out/kinetics/<name>`).
    pub out_dir: Option<PathBuf>,
    pub name: String,
}

/// Integrate one feed and write `<name>.csv` (time, T, amounts and gas mole fractions at
/// every accepted step) and `<name>.png` (T against time), with the Eq 21 times.
pub fn run_profile(o: ProfileOptions) -> Result<String, JobError> {
    check_of(o.feed.of_ratio)?;
    check_options(&o.options)?;
    let db = ThermoDb::embedded();
    let mech = load_mechanism(&o.mechanism, &db)?;
    let name = sanitize(&o.name);
    // the run's inputs as given (the feed, the options, the mechanism file)
    let inputs = format!("{:?} {:?} {:?}", o.feed, o.options, o.mechanism);
    let mut set = begin_set(&o.out_dir, &name, "kinetics profile", &[&inputs])?;
    let (st, sol, reactor) =
        absrp_kinetics::combustion::simulate_feed(&mech, &db, &o.feed, &o.options)?;
    let eq = absrp_kinetics::equilibrium_reference(&reactor, &st.n_mol_kg)?;
    let ign = absrp_kinetics::combustion::classify_ignition(&sol, eq.t_k, &o.options);
    let mut header = vec!["t_s".to_string(), "T_K".to_string(), "p_Pa".to_string()];
    for s in &mech.species {
        header.push(format!("n_{}_mol_kg", s.name));
    }
    for s in mech.species.iter().filter(|s| s.gas) {
        header.push(format!("x_{}", s.name));
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    let csv_err = |e: csv::Error| JobError::failed(format!("csv: {e}"));
    w.write_record(&header).map_err(csv_err)?;
    for k in 0..sol.len() {
        let y = sol.state(k);
        let n = &y[1..];
        let ng = reactor.gas_moles(n);
        let mut rec = vec![
            format!("{:e}", sol.t_s[k]),
            format!("{}", y[0]),
            format!("{}", reactor.pressure_pa(y[0], n)),
        ];
        rec.extend(n.iter().map(|v| format!("{v:e}")));
        rec.extend(
            mech.species
                .iter()
                .zip(n)
                .filter(|(s, _)| s.gas)
                .map(|(_, v)| format!("{:e}", v / ng)),
        );
        w.write_record(&rec).map_err(csv_err)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| JobError::failed(format!("csv: {e}")))?;
    crate::write_file(&set.path(&format!("{name}.csv")), &bytes)?;
    let png_path = set.path(&format!("{name}.png"));
    let t_series: Vec<(f64, f64)> = (1..sol.len())
        .map(|k| (sol.t_s[k], sol.temperature(k)))
        .collect();
    let (t_lo, t_hi) = (sol.t_s[1], sol.t_s[sol.len() - 1]);
    let title = format!(
        "Mg({})-CO2 O/F {}, {:.0} Pa, T0 {:.0} K",
        if o.feed.magnesium == Magnesium::Gas {
            "g"
        } else {
            "s"
        },
        o.feed.of_ratio,
        o.feed.p_pa,
        st.t_k
    );
    plots::log_x_plot(
        &png_path,
        &plots::Lines::new(
            &title,
            "time (s)",
            "temperature (K)",
            vec![("reactor temperature", t_series)],
        )
        .reference("equilibrium (H, P)", vec![(t_lo, eq.t_k), (t_hi, eq.t_k)]),
    )?;
    let (k_max, t_max) = absrp_kinetics::combustion::temperature_peak(&sol);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "absrp-map kinetics profile: start {:.1} K (mixture enthalpy {:.4e} J/kg), {} steps ({} rejected, {} Jacobians), max element error {:.1e}, max energy error {:.1e}",
        st.t_k,
        st.h_j_kg,
        sol.stats.steps,
        sol.stats.rejected,
        sol.stats.jacobians,
        sol.stats.max_element_error,
        sol.stats.max_energy_error
    );
    let _ = writeln!(
        s,
        "  peak {:.1} K at {:.4e} s, end {:.1} K at {:.3e} s, equilibrium {:.1} K",
        t_max,
        sol.t_s[k_max],
        sol.temperature(sol.len() - 1),
        sol.t_s[sol.len() - 1],
        eq.t_k
    );
    let _ = writeln!(
        s,
        "  ignition (Eq 21, cap {} s): {}",
        o.options.t_cap_s,
        match ign.outcome {
            Ignition::Ignited { delay_s } => format!("delay {delay_s:.4e} s"),
            Ignition::NotIgnited(r) => format!("did not ignite ({r:?})"),
        }
    );
    let _ = writeln!(s, "  files: {}", set.files().join(", "));
    set.publish()?;
    Ok(s)
}
