//! `absrp-map droplet --config droplet.toml`: particle burn times against diameter for a set
//! of cases (thesis Figs 26–27), as CSV and PNG, with the chamber-residence-time comparison
//! of §2.5.3.

use crate::fly::sanitize;
use crate::{plots, JobError};
use absrp_droplet::{
    burn, Ambient, DropletError, FlameModel, Problem, Properties, SurfaceReaction,
};
use absrp_propmap::config::{EQ27_A, EQ27_B};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;

impl From<DropletError> for JobError {
    fn from(e: DropletError) -> Self {
        match e {
            DropletError::NoConvergence { .. } => JobError::failed(e.to_string()),
            _ => JobError::input(e.to_string()),
        }
    }
}

/// Ambient temperature: a number (K) or "eq27" (T = 29.3995 P^0.3189, thesis Eq 27).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Temperature {
    Kelvin(f64),
    Relation(TemperatureRelation),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TemperatureRelation {
    Eq27,
}

impl Temperature {
    fn at(&self, p_pa: f64) -> f64 {
        match self {
            Temperature::Kelvin(t) => *t,
            Temperature::Relation(TemperatureRelation::Eq27) => EQ27_A * p_pa.powf(EQ27_B),
        }
    }
}

/// One curve: a surface-reaction model, emissivity and pressure.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub label: String,
    pub p_pa: f64,
    pub emissivity: f64,
    pub surface: SurfaceReaction,
    #[serde(default)]
    pub flame: FlameModel,
}

/// Chamber residence time t = L / (M a) (thesis §2.5.3: L about a tenth of the 10 m vehicle,
/// heat release near Mach 0.5, sound speed about 700 m/s: about 3 ms).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Residence {
    pub chamber_length_m: f64,
    pub mach: f64,
    pub sound_speed_m_s: f64,
}

impl Default for Residence {
    fn default() -> Self {
        Self {
            chamber_length_m: 1.0,
            mach: 0.5,
            sound_speed_m_s: 700.0,
        }
    }
}

/// Diameters from `min_um` to `max_um`, `n` nodes.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Diameters {
    pub min_um: f64,
    pub max_um: f64,
    pub n: usize,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropletConfig {
    pub name: String,
    pub title: String,
    pub diameters: Diameters,
    pub t_ambient: Temperature,
    #[serde(default = "one")]
    pub y_co2: f64,
    #[serde(default)]
    pub residence: Residence,
    #[serde(default = "default_steps")]
    pub steps: usize,
    pub cases: Vec<Case>,
}

fn one() -> f64 {
    1.0
}
fn default_steps() -> usize {
    absrp_droplet::burn::DEFAULT_STEPS
}

#[derive(Serialize)]
struct Row<'a> {
    case_index: usize,
    case: &'a str,
    p_pa: f64,
    t_ambient_k: f64,
    emissivity: f64,
    surface: String,
    diameter_um: f64,
    burn_time_ms: f64,
    initial_flame_temperature_k: f64,
    initial_surface_temperature_k: f64,
    initial_flame_radius_ratio: f64,
}

fn surface_name(s: &SurfaceReaction) -> String {
    match s {
        SurfaceReaction::None {} => "none".into(),
        SurfaceReaction::TransportLimited {} => "transport_limited".into(),
        SurfaceReaction::Arrhenius { activation_cal_mol } => {
            format!("arrhenius E={activation_cal_mol} cal/mol")
        }
    }
}

pub struct DropletOptions {
    pub config: PathBuf,
    /// The output set (default: `out/droplet/<name>`).
    pub out_dir: Option<PathBuf>,
}

/// Where a droplet study's set goes without `--out`: `<root>/<name>`.
pub const DEFAULT_DROPLET_ROOT: &str = "out/droplet";

impl DropletConfig {
    fn validate(&self) -> Result<(), JobError> {
        let d = self.diameters;
        if !(d.min_um > 0.0
            && d.max_um >= d.min_um
            && d.max_um <= 10_000.0
            && (1..=10_000).contains(&d.n))
        {
            return Err(JobError::input(format!(
                "invalid diameters = {{ min_um = {}, max_um = {}, n = {} }}: need 0 < min_um <= max_um <= 10000 and n in 1..=10000",
                d.min_um, d.max_um, d.n
            )));
        }
        if self.cases.is_empty() {
            return Err(JobError::input(
                "invalid cases: at least one [[cases]] entry",
            ));
        }
        let r = self.residence;
        if !(r.chamber_length_m > 0.0 && r.mach > 0.0 && r.sound_speed_m_s > 0.0) {
            return Err(JobError::input(
                "invalid residence: chamber_length_m, mach and sound_speed_m_s must be > 0",
            ));
        }
        if !(2..=10_000).contains(&self.steps) {
            return Err(JobError::input(format!(
                "invalid steps = {}: must be in 2..=10000",
                self.steps
            )));
        }
        Ok(())
    }
}

/// Run the burn-time study into its output set (`<name>.csv` and `<name>.png`), return the
/// summary.
pub fn run(o: DropletOptions) -> Result<String, JobError> {
    let text = crate::read_text(&o.config)?;
    let cfg: DropletConfig = absrp_core::parse_toml(&text)
        .map_err(|e| JobError::input(format!("{}: {e}", o.config.display())))?;
    cfg.validate()?;
    let props = Properties::embedded();
    let d = cfg.diameters;
    let diam: Vec<f64> = (0..d.n)
        .map(|k| {
            if d.n == 1 {
                d.min_um
            } else {
                d.min_um + (d.max_um - d.min_um) * k as f64 / (d.n - 1) as f64
            }
        })
        .collect();
    // validate every case's problem before the work
    let problems: Vec<Problem> = cfg
        .cases
        .iter()
        .map(|c| Problem {
            surface_radius_m: 0.5e-6 * diam[0],
            ambient: Ambient {
                p_pa: c.p_pa,
                t_k: cfg.t_ambient.at(c.p_pa),
                y_co2: cfg.y_co2,
            },
            emissivity: c.emissivity,
            surface: c.surface,
            flame: c.flame,
        })
        .collect();
    for pr in &problems {
        absrp_droplet::solve(&props, pr, None)?;
    }
    let stem = sanitize(&cfg.name);
    let out = crate::outset::set_dir(o.out_dir.as_deref(), DEFAULT_DROPLET_ROOT, &stem);
    let mut set = crate::outset::Study::begin(&out, "droplet", &[&text])?;
    let jobs: Vec<(usize, f64)> = (0..cfg.cases.len())
        .flat_map(|i| diam.iter().map(move |&x| (i, x)))
        .collect();
    let results = jobs
        .par_iter()
        .map(|&(i, d_um)| burn(&props, &problems[i], d_um * 1e-6, cfg.steps).map(|b| (i, d_um, b)))
        .collect::<Result<Vec<_>, _>>()?;
    let rows: Vec<Row> = results
        .iter()
        .map(|(i, d_um, b)| {
            let c = &cfg.cases[*i];
            let h0 = b.history[0];
            Row {
                case_index: *i,
                case: &c.label,
                p_pa: c.p_pa,
                t_ambient_k: problems[*i].ambient.t_k,
                emissivity: c.emissivity,
                surface: surface_name(&c.surface),
                diameter_um: *d_um,
                burn_time_ms: b.burn_time_s * 1e3,
                initial_flame_temperature_k: h0.flame_temperature_k,
                initial_surface_temperature_k: h0.surface_temperature_k,
                initial_flame_radius_ratio: h0.flame_radius_m / h0.surface_radius_m,
            }
        })
        .collect();
    let csv_bytes = crate::csv_bytes(&rows)?;
    crate::write_file(&set.path(&format!("{stem}.csv")), &csv_bytes)?;
    let png_path = set.path(&format!("{stem}.png"));
    let res = cfg.residence;
    let t_res_ms = 1e3 * res.chamber_length_m / (res.mach * res.sound_speed_m_s);
    let series: Vec<(&str, Vec<(f64, f64)>)> = cfg
        .cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            (
                c.label.as_str(),
                rows.iter()
                    .filter(|r| r.case_index == i)
                    .map(|r| (r.diameter_um, r.burn_time_ms))
                    .collect(),
            )
        })
        .collect();
    let lines = plots::Lines::new(
        &cfg.title,
        "initial diameter (µm)",
        "burn time (ms)",
        series,
    )
    .reference(
        "chamber residence time",
        vec![
            (diam[0], t_res_ms),
            (*diam.last().expect("n >= 1"), t_res_ms),
        ],
    );
    plots::line_plot(&png_path, &lines)?;
    // summary: burn time of the largest particle and the largest diameter that burns out
    // within the residence time, per case
    let mut t = String::new();
    let _ = writeln!(
        t,
        "absrp-map droplet: {} — {} cases x {} diameters; chamber residence time {:.2} ms (L {} m, Mach {}, a {} m/s)",
        cfg.name,
        cfg.cases.len(),
        diam.len(),
        t_res_ms,
        res.chamber_length_m,
        res.mach,
        res.sound_speed_m_s
    );
    for (i, c) in cfg.cases.iter().enumerate() {
        let mine: Vec<&Row> = rows.iter().filter(|r| r.case_index == i).collect();
        let last = mine.last().expect("n >= 1");
        // burn time ∝ d² within the model: the diameter that burns out in t_res
        let k = last.burn_time_ms / (last.diameter_um * last.diameter_um);
        let d_res = (t_res_ms / k).sqrt();
        let _ = writeln!(
            t,
            "  {:<34} P {:>9.0} Pa, T {:>6.0} K: {:>6.0} µm burns in {:>7.2} ms (K = {:.3} s/mm²); burns out within the residence time up to {:.0} µm",
            c.label,
            c.p_pa,
            problems[i].ambient.t_k,
            last.diameter_um,
            last.burn_time_ms,
            k * 1e3,
            d_res
        );
    }
    let _ = writeln!(t, "  files: {}", set.files().join(", "));
    set.publish()?;
    Ok(t)
}
