//! `absrp-sweep` / `absrp-sweep run --config sweep.toml`: design sweeps (thesis Chapter 4)
//! with a summary CSV, convergence CSV, PNG mass breakdowns and best trajectories, one MCAP
//! log, and a text summary. Everything is computed before anything is written; every file is
//! written atomically.

use crate::csv_bytes;
use crate::fly::{sample_parts, trajectory_plots, write_csv};
use crate::{plots, JobError};
use absrp_sizing::design::Architecture;
use absrp_sizing::sweep::{ConvergenceRow, DesignResult, Sweep, SweepConfig, SweepResult};
use absrp_sizing::SizingError;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

mod job;
pub use job::{merge_sweep, run, SweepJob};

/// The bundled default sweep (`data/config/sweep_default.toml`): the favourable designs of
/// thesis Table 10 for every architecture and aeroshell.
pub const DEFAULT_SWEEP_TOML: &str = include_str!("../data/sweep_default.toml");

impl From<SizingError> for JobError {
    fn from(e: SizingError) -> Self {
        match e {
            SizingError::InvalidInput { .. } | SizingError::Config(_) => {
                JobError::input(e.to_string())
            }
            SizingError::Numerical(_) | SizingError::Point { .. } => {
                JobError::failed(e.to_string())
            }
            SizingError::Map { .. } => JobError::failed(e.to_string()),
            // a flight's own error keeps its kind (bad input or a failed computation)
            SizingError::Trajectory(t) => JobError::from(t).context("flight"),
        }
    }
}

pub struct SweepOptions {
    /// None: the bundled default.
    pub config: Option<PathBuf>,
    pub out_dir: PathBuf,
    pub threads: Option<usize>,
    /// A directory of maps from `absrp-map generate` (overrides the config's `[maps] dir`).
    pub maps: Option<PathBuf>,
    /// `--shard I/N` (else the Slurm array task, if any).
    pub shard: Option<String>,
    /// `--resume`: do nothing when `--out` already holds this job's verified set.
    pub resume: bool,
}

/// One CSV row per design.
#[derive(Serialize)]
struct Row<'a> {
    index: usize,
    architecture: Architecture,
    aeroshell: absrp_sizing::design::AeroshellKind,
    label: &'a str,
    inlet_area_m2: f64,
    exit_area_m2: f64,
    expansion_ratio: f64,
    of: f64,
    pressure_ratio: f64,
    impulsive_pressure_ratio: f64,
    descent_thrust_kn: f64,
    impulsive_thrust_kn: f64,
    feasible: bool,
    payload_fraction: f64,
    entry_mass_t: f64,
    payload_t: f64,
    propellant_t: f64,
    propellant_margin_t: f64,
    reserve_t: f64,
    engine_t: f64,
    subsystems_t: f64,
    structure_t: f64,
    backshell_t: f64,
    tps_t: f64,
    rcs_t: f64,
    dry_margin_t: f64,
    verified: bool,
    verified_touchdown_m_s: f64,
    verified_propellant_t: f64,
    closure_iterations: usize,
    closure_residual_kg: f64,
    staging_altitude_km: f64,
    staging_speed_m_s: f64,
    staging_gamma_deg: f64,
    staging_mach: f64,
    oxidizer_stored_t: f64,
    landing_model: &'a str,
    engine_model: &'a str,
    landed: Option<bool>,
    touchdown_speed_m_s: f64,
    touchdown_vertical_m_s: f64,
    touchdown_horizontal_m_s: f64,
    landing_start_altitude_m: f64,
    landing_start_mach: f64,
    landing_duration_s: f64,
    landing_propellant_t: f64,
    landing_altitude_needed_m: f64,
    landing_planned_propellant_t: f64,
    landing_screen_propellant_t: f64,
    landing_ignition_advance_s: f64,
    landing_guidance_solves: usize,
    staging_feasible_states: usize,
    staging_states: usize,
    ga_evaluations: usize,
    ga_payload_fraction: f64,
    verification_attempts: usize,
    /// Worst compressor power required (isentropic, or the constraint's model) over
    /// available along the flown design, and the required power there (§4.8).
    compressor_required_over_available: f64,
    compressor_required_mw: f64,
    /// The subsystems (`[subsystems]`, report or enforce): mode, peak compressor shaft power
    /// and turbine power, the on-board source's energy, the heat rejected at peak, the
    /// subsystem masses, the oxidizer store's state, volume and the aeroshell's usable volume.
    subsystems_mode: &'static str,
    subsystem_compressor_peak_mw: f64,
    subsystem_turbine_peak_mw: f64,
    subsystem_source_energy_mj: f64,
    subsystem_heat_peak_mw: f64,
    subsystem_refrigeration_peak_mw: f64,
    power_source_t: f64,
    /// The source sized for the shortfall (`battery`, `gas_generator`; empty: none) and the
    /// gas generator's drive propellant among its mass.
    power_source_kind: &'static str,
    power_source_propellant_t: f64,
    turbomachinery_t: f64,
    heat_exchanger_t: f64,
    oxidizer_tank_t: f64,
    ingestion_hardware_t: f64,
    oxidizer_store_state: &'static str,
    oxidizer_store_pressure_kpa: f64,
    oxidizer_store_volume_m3: f64,
    usable_volume_m3: f64,
    /// With `[margins]`: the runs, their landing probability, the propellant and payload
    /// fraction of the nominal sizing (payload_fraction and propellant_t are then margined).
    margin_runs: usize,
    margin_landing_probability: f64,
    /// The confidence the reserve covers the target with (`[robust] confidence`; NaN: the
    /// point quantile).
    margin_confidence: f64,
    margin_undispersed_propellant_t: f64,
    nominal_propellant_t: f64,
    nominal_payload_fraction: f64,
    /// `[robust]`: designs compared, the chosen one's staging Mach, the sizings flown and the
    /// fresh verification (runs, landed on the propellant aboard, one-sided 95 %
    /// Clopper–Pearson lower bound).
    robust_candidates: usize,
    /// The entry path floor the chosen design was searched with, m (0: none).
    robust_path_floor_m: f64,
    robust_mass_iterations: usize,
    robust_reserve_flown_t: f64,
    verify_runs: usize,
    verify_landed: usize,
    verify_landing_probability: f64,
    verify_lower95: f64,
    verify_failure: String,
    targeting_iterations: usize,
    reason: &'a str,
}

use absrp_sizing::subsystems::storage::StoredState;
use absrp_sizing::subsystems::{SubsystemsMode, SubsystemsReport};

fn row(r: &DesignResult) -> Row<'_> {
    let m = r.mass;
    let t =
        |f: fn(&absrp_sizing::MassBreakdown) -> f64| m.as_ref().map_or(f64::NAN, |m| 1e-3 * f(m));
    let ev = r.evaluation.as_ref();
    let e = |f: fn(&absrp_sizing::evaluate::Evaluation) -> f64| ev.map_or(f64::NAN, f);
    let verification = r.margin.as_ref().and_then(|m| m.verification.as_ref());
    let st = r.staging;
    let s = |f: fn(&absrp_sizing::evaluate::Staging) -> f64| st.as_ref().map_or(f64::NAN, f);
    let d = &r.design;
    let l = |f: fn(&absrp_sizing::landing::LandingVerification) -> f64| {
        r.landing.as_ref().map_or(f64::NAN, f)
    };
    let sub = ev.and_then(|e| e.subsystems.as_ref());
    let ss = |f: fn(&SubsystemsReport) -> f64| sub.map_or(f64::NAN, f);
    Row {
        index: r.index,
        architecture: r.architecture,
        aeroshell: r.aeroshell,
        label: &r.label,
        inlet_area_m2: d.inlet_area_m2,
        exit_area_m2: d.exit_area_m2,
        expansion_ratio: d.expansion_ratio,
        of: d.of,
        pressure_ratio: d.pressure_ratio,
        impulsive_pressure_ratio: d.impulsive_pressure_ratio,
        descent_thrust_kn: 1e-3 * d.descent_thrust_n,
        impulsive_thrust_kn: 1e-3 * d.impulsive_thrust_n,
        feasible: r.feasible,
        payload_fraction: r.payload_fraction,
        entry_mass_t: t(|m| m.entry_mass_kg),
        payload_t: t(|m| m.payload_kg),
        propellant_t: t(|m| m.propellant_kg),
        propellant_margin_t: t(|m| m.propellant_margin_kg),
        reserve_t: t(|m| m.reserve_kg),
        engine_t: t(|m| m.engine_kg),
        subsystems_t: t(|m| m.subsystems_kg),
        structure_t: t(|m| m.structure_kg),
        backshell_t: t(|m| m.backshell_kg),
        tps_t: t(|m| m.tps_kg),
        rcs_t: t(|m| m.rcs_kg),
        dry_margin_t: t(|m| m.dry_margin_kg),
        verified: r.verified,
        verified_touchdown_m_s: r.verified_touchdown_m_s,
        verified_propellant_t: 1e-3 * r.verified_propellant_kg,
        closure_iterations: r.closure_iterations,
        closure_residual_kg: r.closure_residual_kg,
        staging_altitude_km: s(|s| 1e-3 * s.altitude_m),
        staging_speed_m_s: s(|s| s.speed_m_s),
        staging_gamma_deg: s(|s| s.gamma_rad.to_degrees()),
        staging_mach: r.staging_mach,
        oxidizer_stored_t: e(|e| 1e-3 * e.oxidizer_stored_kg),
        landing_model: ev.map_or("", |e| e.landing_model.as_str()),
        engine_model: ev.map_or("", |e| e.engine_model.as_str()),
        landed: ev.and_then(|e| e.landed),
        touchdown_speed_m_s: e(|e| e.touchdown_speed_m_s),
        touchdown_vertical_m_s: l(|l| l.touchdown_vertical_m_s),
        touchdown_horizontal_m_s: l(|l| l.touchdown_horizontal_m_s),
        landing_start_altitude_m: e(|e| e.impulsive_start_altitude_m),
        landing_start_mach: e(|e| e.landing_start_mach),
        landing_duration_s: e(|e| e.landing_duration_s),
        landing_propellant_t: e(|e| 1e-3 * e.impulsive_m_prop_kg),
        landing_altitude_needed_m: e(|e| e.impulsive_altitude_needed_m),
        landing_planned_propellant_t: l(|l| 1e-3 * l.planned_propellant_kg),
        landing_screen_propellant_t: l(|l| 1e-3 * l.screen_propellant_kg),
        landing_ignition_advance_s: l(|l| l.ignition_advance_s),
        landing_guidance_solves: r.landing.as_ref().map_or(0, |l| l.guidance_solves),
        staging_feasible_states: r.staging_feasible_states,
        staging_states: r.staging_states,
        ga_evaluations: r.ga_evaluations,
        ga_payload_fraction: r.ga_payload_fraction,
        verification_attempts: r.verification_attempts,
        compressor_required_over_available: r.compressor.map_or(f64::NAN, |c| c.ratio),
        compressor_required_mw: r.compressor.map_or(f64::NAN, |c| 1e-6 * c.required_w),
        subsystems_mode: match sub.map(|s| s.mode) {
            None => "thesis",
            Some(SubsystemsMode::Thesis) => "thesis",
            Some(SubsystemsMode::Report) => "report",
            Some(SubsystemsMode::Enforce) => "enforce",
        },
        subsystem_compressor_peak_mw: ss(|s| 1e-6 * s.power.peak_required_w),
        subsystem_turbine_peak_mw: ss(|s| 1e-6 * s.power.peak_turbine_w),
        subsystem_source_energy_mj: ss(|s| 1e-6 * s.power.shortfall_energy_j),
        subsystem_heat_peak_mw: ss(|s| 1e-6 * s.power.peak_heat_w),
        subsystem_refrigeration_peak_mw: ss(|s| 1e-6 * s.power.peak_refrigeration_w),
        power_source_t: ss(|s| 1e-3 * s.masses.power_source_kg),
        power_source_kind: sub
            .and_then(|s| s.power_source)
            .map_or("", |p| p.kind.label()),
        power_source_propellant_t: ss(|s| 1e-3 * s.power_source.map_or(0.0, |p| p.propellant_kg)),
        turbomachinery_t: ss(|s| 1e-3 * s.masses.turbomachinery_kg),
        heat_exchanger_t: ss(|s| 1e-3 * s.masses.heat_exchanger_kg),
        oxidizer_tank_t: ss(|s| 1e-3 * s.masses.tank_kg),
        ingestion_hardware_t: ss(|s| 1e-3 * s.masses.ingestion_kg),
        oxidizer_store_state: match sub.and_then(|s| s.store.as_ref()).map(|s| s.state) {
            None => "",
            Some(StoredState::Gas) => "gas",
            Some(StoredState::Liquid) => "liquid",
        },
        oxidizer_store_pressure_kpa: sub
            .and_then(|s| s.store.as_ref())
            .map_or(f64::NAN, |s| 1e-3 * s.pressure_pa),
        oxidizer_store_volume_m3: sub
            .and_then(|s| s.tank.as_ref())
            .map_or(f64::NAN, |t| t.volume_m3),
        usable_volume_m3: ss(|s| s.usable_volume_m3),
        margin_runs: r.margin.as_ref().map_or(0, |m| m.runs),
        margin_landing_probability: r
            .margin
            .as_ref()
            .map_or(f64::NAN, |m| m.landing_probability),
        margin_confidence: r
            .margin
            .as_ref()
            .and_then(|m| m.confidence)
            .unwrap_or(f64::NAN),
        margin_undispersed_propellant_t: r
            .margin
            .as_ref()
            .map_or(f64::NAN, |m| 1e-3 * m.undispersed.propellant_kg),
        nominal_propellant_t: r
            .margin
            .as_ref()
            .map_or(f64::NAN, |m| 1e-3 * m.nominal_propellant_kg),
        nominal_payload_fraction: r
            .margin
            .as_ref()
            .map_or(f64::NAN, |m| m.nominal_payload_fraction),
        robust_candidates: r.margin.as_ref().map_or(0, |m| m.candidates.len().max(1)),
        robust_path_floor_m: r.margin.as_ref().map_or(f64::NAN, |m| {
            m.candidates
                .iter()
                .find(|c| c.chosen)
                .map_or(f64::NAN, |c| c.path_floor_m)
        }),
        robust_mass_iterations: r.margin.as_ref().map_or(0, |m| m.mass_iterations),
        robust_reserve_flown_t: r
            .margin
            .as_ref()
            .map_or(f64::NAN, |m| 1e-3 * m.reserve_flown_kg),
        verify_runs: verification.map_or(0, |v| v.runs),
        verify_landed: verification.map_or(0, |v| v.landed),
        verify_landing_probability: verification.map_or(f64::NAN, |v| v.landing_probability),
        verify_lower95: verification.map_or(f64::NAN, |v| v.landing_probability_lower95),
        verify_failure: verification
            .and_then(|v| v.failures.first())
            .map_or(String::new(), |(c, n)| format!("{c} ({n})")),
        targeting_iterations: ev.map_or(0, |e| e.targeting_iterations),
        reason: &r.reason,
    }
}

/// The rows of `summary.csv`, as values (one per design, the CSV's columns as keys).
pub fn summary_rows(res: &SweepResult) -> Result<Vec<serde_json::Value>, JobError> {
    res.results
        .iter()
        .map(|r| serde_json::to_value(row(r)).map_err(|e| JobError::failed(e.to_string())))
        .collect()
}

/// Run a sweep from TOML `text` (`config_path`: where a relative `[maps] dir` is found)
/// without writing anything, on `threads` threads (None: all cores).
pub fn sweep_text(
    text: &str,
    source: &str,
    config_path: Option<&Path>,
    maps: Option<&Path>,
    threads: Option<usize>,
) -> Result<SweepResult, JobError> {
    let cfg = SweepConfig::from_toml(text).map_err(|e| JobError::from(e).context(source))?;
    if let Some(n) = threads {
        crate::driver::check_threads(n)?;
    }
    let maps = crate::driver::map_source(maps, cfg.maps.dir.as_deref(), config_path)?;
    let atm = cfg
        .atmosphere
        .build()
        .map_err(|e| JobError::input(format!("{source}: atmosphere: {e}")))?;
    let db = absrp_thermo::ThermoDb::embedded();
    let work = || {
        Sweep::new(&cfg)
            .atmosphere(atm.as_ref())
            .maps(&maps)
            .run(&db)
            .map_err(JobError::from)
    };
    crate::in_pool(threads, work)
}

fn config_key(r: &DesignResult) -> String {
    let a = match r.architecture {
        Architecture::AbsrpOnly => "absrp_only",
        Architecture::RocketImpulsive => "rocket_impulsive",
        Architecture::RocketOnly => "rocket_only",
    };
    let k = match r.aeroshell {
        absrp_sizing::design::AeroshellKind::Blunt => "blunt",
        absrp_sizing::design::AeroshellKind::Slender => "slender",
        absrp_sizing::design::AeroshellKind::Custom => "custom",
    };
    format!("{a}_{k}")
}

/// The job name in a whole sweep set's manifest.
pub const SWEEP_SET: &str = "sweep";

pub(crate) fn write_outputs(
    dir: &Path,
    config_text: &str,
    res: &SweepResult,
) -> Result<Vec<String>, JobError> {
    // render everything into memory / temporary names first, then move into place
    let summary = csv_bytes(res.results.iter().map(row))?;
    let conv = csv_bytes(res.convergence.iter())?;
    let mcap = mcap_bytes(config_text, res)?;
    std::fs::create_dir_all(dir)
        .map_err(|e| JobError::input(format!("cannot create {}: {e}", dir.display())))?;
    let mut files = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), JobError> {
        let p = dir.join(name);
        crate::write_file(&p, bytes)?;
        files.push(p.display().to_string());
        Ok(())
    };
    put("summary.csv", &summary)?;
    put("convergence.csv", &conv)?;
    put("sweep.mcap", &mcap)?;
    // per configuration: mass breakdown (Figs 46-48) and best trajectory (Figs 49-54)
    let mut groups: BTreeMap<String, Vec<&DesignResult>> = BTreeMap::new();
    for r in &res.results {
        groups.entry(config_key(r)).or_default().push(r);
    }
    for (key, mut rs) in groups {
        rs.retain(|r| r.mass.is_some() && r.feasible);
        if rs.is_empty() {
            continue;
        }
        rs.sort_by(|a, b| b.payload_fraction.total_cmp(&a.payload_fraction));
        let comp = |f: fn(&absrp_sizing::MassBreakdown) -> f64| {
            rs.iter()
                .map(|r| r.mass.as_ref().map_or(0.0, |m| 1e-3 * f(m)))
                .collect::<Vec<_>>()
        };
        let p = dir.join(format!("mass_breakdown_{key}.png"));
        let title = format!("{key}: entry mass breakdown per design");
        plots::stacked_bars(
            &p,
            &plots::Bars {
                title: &title,
                x_label: "design (summary.csv index; best payload fraction first)",
                y_label: "mass (t)",
                labels: rs.iter().map(|r| format!("#{}", r.index)).collect(),
                components: vec![
                    ("payload", comp(|m| m.payload_kg)),
                    ("propellant", comp(|m| m.propellant_kg)),
                    ("propellant margin", comp(|m| m.propellant_margin_kg)),
                    ("Monte Carlo reserve", comp(|m| m.reserve_kg)),
                    ("engine", comp(|m| m.engine_kg)),
                    ("engine subsystems", comp(|m| m.subsystems_kg)),
                    ("structure", comp(|m| m.structure_kg)),
                    ("backshell", comp(|m| m.backshell_kg)),
                    ("TPS", comp(|m| m.tps_kg)),
                    ("RCS", comp(|m| m.rcs_kg)),
                    ("dry margin", comp(|m| m.dry_margin_kg)),
                ],
                secondary: Some((
                    "payload fraction",
                    "payload fraction (%)",
                    rs.iter().map(|r| 100.0 * r.payload_fraction).collect(),
                )),
            },
        )?;
        files.push(p.display().to_string());
        if let Some(m) = rs[0].mission.as_ref() {
            let p = dir.join(format!("fly_{key}.toml"));
            crate::write_file(&p, fly_toml(m)?.as_bytes())?;
            files.push(p.display().to_string());
        }
        if let Some(tr) = rs[0].trajectory.as_ref() {
            let stem = format!("best_{key}");
            let csv_path = dir.join(format!("{stem}.csv"));
            write_csv(&csv_path, &tr.samples)?;
            files.push(csv_path.display().to_string());
            let names: Vec<String> = rs[0]
                .mission
                .as_ref()
                .map(|m| m.phases.iter().map(|p| p.name.clone()).collect())
                .unwrap_or_default();
            for p in trajectory_plots(dir, &stem, &key, &names, tr)? {
                files.push(p.display().to_string());
            }
            let sub = rs[0]
                .evaluation
                .as_ref()
                .and_then(|e| e.subsystems.as_ref());
            if let Some(p) = compressor_power_plot(dir, &stem, &key, tr, sub)? {
                files.push(p.display().to_string());
            }
        }
    }
    Ok(files)
}

/// Thesis Figure 55 against time for a kept design (`fly`'s `_compressor_power.png` is Eqs
/// 81–83 against Mach): compressor power required and available
/// along its verification flight: the subsystem model's shaft power (real CO2, polytropic, every
/// duty, with the refrigerator's share drawn apart) and turbine on the spilled flow, beside the thesis's Eq 81 (required) and Eq 83
/// (available). None when nothing is compressed on board.
fn compressor_power_plot(
    dir: &std::path::Path,
    stem: &str,
    key: &str,
    tr: &absrp_traj::sim::Trajectory,
    sub: Option<&SubsystemsReport>,
) -> Result<Option<std::path::PathBuf>, JobError> {
    let mw = 1e-6;
    let eq81: Vec<(f64, f64)> = tr
        .samples
        .iter()
        .filter(|s| s.compressor_isentropic_w > 0.0)
        .map(|s| (s.t_s, mw * s.compressor_isentropic_w))
        .collect();
    let eq83: Vec<(f64, f64)> = tr
        .samples
        .iter()
        .filter(|s| s.compressor_isentropic_w > 0.0)
        .map(|s| (s.t_s, mw * s.compressor_available_w))
        .collect();
    type Series = Vec<(f64, f64)>;
    let (shaft, turbine): (Series, Series) = sub
        .map(|r| {
            r.power
                .samples
                .iter()
                .map(|p| ((p.t_s, mw * p.required_w), (p.t_s, mw * p.turbine_w)))
                .unzip()
        })
        .unwrap_or_default();
    let refrigerator: Series = sub
        .filter(|r| r.power.peak_refrigeration_w > 0.0)
        .map(|r| {
            r.power
                .samples
                .iter()
                .map(|p| (p.t_s, mw * p.refrigeration_w))
                .collect()
        })
        .unwrap_or_default();
    if eq81.is_empty() && shaft.is_empty() {
        return Ok(None);
    }
    let title = format!("{key}: compressor power along the verification flight (subsystems)");
    let mut series = Vec::new();
    if !shaft.is_empty() {
        series.push(("required: shaft power, real CO2, every duty", shaft));
        series.push(("available: turbine on the spilled flow", turbine));
    }
    if !refrigerator.is_empty() {
        series.push((
            "of the shaft power: refrigerator chilling the store",
            refrigerator,
        ));
    }
    let mut lines = crate::plots::Lines::new(&title, "time (s)", "power (MW)", series);
    if !eq81.is_empty() {
        lines = lines
            .reference("required, Eq 81 (descent only)", eq81)
            .reference("available, Eq 83", eq83);
    }
    let p = dir.join(format!("{stem}_subsystem_power.png"));
    crate::plots::line_plot(&p, &lines)?;
    Ok(Some(p))
}

/// The verification flight of a design as an `absrp-sweep fly` config.
pub fn fly_toml(m: &absrp_traj::mission::MissionConfig) -> Result<String, JobError> {
    let body = toml::to_string(m).map_err(|e| JobError::failed(format!("fly config: {e}")))?;
    Ok(format!(
        "# The verification flight of sweep design \"{}\": entry interface to touchdown at the\n\
         # design's own entry mass, flown by the design's triggers (staging Mach, stored-oxidizer\n\
         # target, ignition altitude). Written by absrp-sweep; fly it with\n\
         #   absrp-sweep fly --config <this file>\n{body}",
        m.name
    ))
}

/// MCAP: config as metadata; /sweep/design (one message per design, log time = index µs),
/// /sweep/convergence, and /best/<configuration>/{state,forces,engine,events} for every kept
/// trajectory (log time = trajectory time).
fn mcap_bytes(config_text: &str, res: &SweepResult) -> Result<Vec<u8>, JobError> {
    let mut meta = BTreeMap::new();
    meta.insert("config_toml".to_string(), config_text.to_string());
    let mut m = crate::mcap_out::JsonMcap::new("sweep", meta)?;
    let designs: Vec<(u64, serde_json::Value)> = res
        .results
        .iter()
        .enumerate()
        .map(|(i, r)| (1000 * i as u64, serde_json::to_value(r).unwrap_or_default()))
        .collect();
    m.channel("absrp.DesignResult", "/sweep/design", &designs)?;
    let conv: Vec<(u64, serde_json::Value)> = res
        .convergence
        .iter()
        .enumerate()
        .map(|(i, c): (usize, &ConvergenceRow)| {
            (1000 * i as u64, serde_json::to_value(c).unwrap_or_default())
        })
        .collect();
    m.channel("absrp.Convergence", "/sweep/convergence", &conv)?;
    for r in &res.results {
        let Some(tr) = &r.trajectory else { continue };
        let key = config_key(r);
        for (k, (schema, part)) in [
            ("absrp.State", "state"),
            ("absrp.Forces", "forces"),
            ("absrp.Engine", "engine"),
        ]
        .iter()
        .enumerate()
        {
            let msgs: Vec<(u64, serde_json::Value)> = tr
                .samples
                .iter()
                .map(|s| {
                    let [a, b, c] = sample_parts(s);
                    ((s.t_s * 1e9).max(0.0) as u64, [a, b, c][k].clone())
                })
                .collect();
            m.channel(schema, &format!("/best/{key}/{part}"), &msgs)?;
        }
        // the same events channel as `fly` writes
        let events: Vec<(u64, serde_json::Value)> = tr
            .events
            .iter()
            .map(|e| {
                (
                    (e.t_s * 1e9).max(0.0) as u64,
                    serde_json::to_value(e).unwrap_or_default(),
                )
            })
            .collect();
        m.channel("absrp.Event", &format!("/best/{key}/events"), &events)?;
    }
    m.finish()
}

pub(crate) fn summary_text(
    cfg: &SweepConfig,
    res: &SweepResult,
    how: &str,
    files: &[String],
) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "absrp-sweep: {} — {} designs {how}",
        cfg.name,
        res.results.len(),
    );
    let mut groups: BTreeMap<String, Vec<&DesignResult>> = BTreeMap::new();
    for r in &res.results {
        groups.entry(config_key(r)).or_default().push(r);
    }
    for (key, rs) in &groups {
        let ok = rs.iter().filter(|r| r.feasible).count();
        let best = rs
            .iter()
            .filter(|r| r.feasible)
            .max_by(|a, b| a.payload_fraction.total_cmp(&b.payload_fraction));
        match best {
            Some(b) => {
                let m = b.mass.as_ref();
                let _ = writeln!(
                    t,
                    "  {key:<26} {ok:>3}/{:<3} closed; best {:>5.1} % payload ({}, entry {:.1} t, propellant {:.2} t, staging Mach {:.2}, {} Mach {:.2}{})",
                    rs.len(),
                    100.0 * b.payload_fraction,
                    b.label,
                    m.map_or(f64::NAN, |m| 1e-3 * m.entry_mass_kg),
                    m.map_or(f64::NAN, |m| 1e-3 * m.propellant_kg),
                    b.staging_mach,
                    if b.landing.is_some() { "landing" } else { "impulsive (idealized)" },
                    b.impulsive_mach,
                    match &b.landing {
                        Some(l) => format!(
                            " at {:.0} m, touchdown {:.2} m/s",
                            l.start_altitude_m,
                            l.touchdown_vertical_m_s.hypot(l.touchdown_horizontal_m_s)
                        ),
                        None => String::new(),
                    }
                );
                if let Some(m) = &b.margin {
                    let _ = writeln!(
                        t,
                        "  {:<26} sized for {:.1} % landing{}: {}/{} runs land{} ({:.1} %); nominal sizing {:.1} % payload, {:.2} t propellant",
                        "",
                        100.0 * m.target_probability,
                        m.confidence.map_or(String::new(), |c| format!(
                            " at {:.0} % confidence",
                            100.0 * c
                        )),
                        m.landed,
                        m.runs,
                        if m.stopped_early {
                            ", stopped early"
                        } else {
                            ""
                        },
                        100.0 * m.landing_probability,
                        100.0 * m.nominal_payload_fraction,
                        1e-3 * m.nominal_propellant_kg
                    );
                    for c in &m.candidates {
                        let _ = writeln!(
                            t,
                            "  {:<26} {} staging Mach {:.2} at {:.0} m{}: nominal {:.1} %, {}/{} land, {}",
                            "",
                            if c.chosen { "chosen   " } else { "candidate" },
                            c.staging_mach,
                            c.staging_altitude_m,
                            if c.path_floor_m > 0.0 {
                                format!(" (entry path floor {:.0} m)", c.path_floor_m)
                            } else {
                                String::new()
                            },
                            100.0 * c.nominal_payload_fraction,
                            c.landed,
                            c.runs,
                            if c.failed_sizing {
                                format!(
                                    "{:.1} % at the probability on the screening draws, \
                                     not sizable on the larger sample",
                                    100.0 * c.payload_fraction
                                )
                            } else if c.payload_fraction.is_finite() {
                                format!("{:.1} % at the probability", 100.0 * c.payload_fraction)
                            } else if c.stopped_early {
                                "cannot be sized (stopped early: more failures than the \
                                 probability allows)"
                                    .into()
                            } else {
                                "cannot be sized".into()
                            }
                        );
                    }
                    if let Some(v) = &m.verification {
                        let _ = writeln!(
                            t,
                            "  {:<26} verified by {} fresh runs (seed {}): {} land on the {:.2} t aboard ({:.1} %, 95 % lower bound {:.1} %)",
                            "",
                            v.runs,
                            v.seed,
                            v.landed,
                            1e-3 * v.usable_propellant_kg,
                            100.0 * v.landing_probability,
                            100.0 * v.landing_probability_lower95
                        );
                    }
                }
            }
            None => {
                let why = rs.first().map_or("", |r| r.reason.as_str());
                let _ = writeln!(t, "  {key:<26}   0/{:<3} closed ({why})", rs.len());
            }
        }
    }
    let _ = writeln!(t, "  files: {}", files.join(", "));
    t
}
