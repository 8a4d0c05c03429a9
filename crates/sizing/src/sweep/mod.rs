//! Design runs and sweeps (thesis §4.4–4.7).
//!
//! One design run ([`crate::run::run_design`]) is the whole per-design chain of Figs 31–32: the staging
//! map over (h, V, γ), the hypersonic bank GA with its propellant-mass loop, and then a
//! verification the thesis did not need to state: the GA's best staging point (read from an
//! interpolated map) is flown directly with [`crate::evaluate::evaluate_flown`] from the state the entry
//! reached, with its heat load and peak dynamic pressure, and that flown result is what is
//! reported: the best points of the best members of the last generation (the GA's best and
//! the next-best along each entry, [`crate::sweep::VERIFY_PER_MEMBER`] per member, [`crate::sweep::VERIFY_ATTEMPTS`] in
//! all) are flown and the best flown result that closes is kept; then the staging instant is
//! refined along that member's entry (re-flown at the verified entry mass) by flying every
//! [`crate::run::REFINE_STRIDE`]-th logged state inside the staging grid and the neighbours of the best.
//! With the flown landing, the chosen design's guided landing is then flown closed loop to
//! touchdown and the design re-sized with it ([`crate::evaluate::landing::verify_landing`]). The run
//! itself lives in [`crate::run`].
//!
//! Studies ([`crate::sweep::Study`]): the favourable designs of Table 10, a Latin hypercube over Table 10's
//! ranges (§4.4.1: 10 samples per design variable; the exit area is the complement of the
//! inlet area within 85 % of the frontal area, as in §4.2), the one-at-a-time sensitivity
//! study of §4.5.1 (nominal at range midpoints with O/F 4; each variable to min, max and
//! 1.5 × max; areas decoupled on 0..A_ref with 10 m² as their low value, or on
//! 0.5–1 × A_ref in the expanded study; O/F 2, 8, 12), or a user list.

use crate::design::{
    AeroshellKind, Architecture, Design, RANGES, REFERENCE_AREA_M2, USABLE_AREA_FRACTION,
};
use crate::error::{Result, SizingError};
use crate::evaluate::{LandingModel, Setup, TankPressure, THESIS_DRY_MASS_KG};
use crate::hypersonic::{EntryState, GaSettings};
use crate::mass::MassParams;
use crate::staging::StagingGrid;
use absrp_propmap::{MapSource, PropMap};
use absrp_traj::landing::LandingOptions;
use absrp_traj::mission::AtmosphereConfig;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

pub use crate::design::Case;
pub use crate::maps::{MapsConfig, SWEEP_MAP_MODEL};
pub use crate::run::{VERIFY_ATTEMPTS, VERIFY_PER_MEMBER};

/// Most nodes on one staging-map axis.
pub const MAX_STAGING_AXIS: usize = 200;
/// Most staging states of a sweep's grid (each is one flown trajectory per design).
pub const MAX_STAGING_STATES: usize = 20_000;

/// Which designs a sweep runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Study {
    /// The favourable designs of thesis Table 10 (the default).
    Table10 {},
    /// Latin hypercube over Table 10's ranges (§4.4.1).
    Lhs {
        #[serde(default = "ten")]
        samples_per_variable: usize,
        #[serde(default)]
        seed: u64,
    },
    /// One-at-a-time sensitivity study (§4.5.1), nominal or expanded areas.
    Sensitivity {
        #[serde(default)]
        expanded: bool,
    },
    /// The designs listed in the config.
    Designs {},
}

impl Default for Study {
    fn default() -> Self {
        Study::Table10 {}
    }
}

fn ten() -> usize {
    10
}

/// One axis of the staging grid: `n` nodes from `min` to `max`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    pub min: f64,
    pub max: f64,
    pub n: usize,
}

impl Axis {
    fn nodes(&self, scale: f64) -> Vec<f64> {
        (0..self.n)
            .map(|k| {
                scale * (self.min + (self.max - self.min) * k as f64 / (self.n - 1).max(1) as f64)
            })
            .collect()
    }
}

/// Staging grid in user units (km, m/s, degrees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StagingAxes {
    pub altitude_km: Axis,
    pub speed_m_s: Axis,
    pub gamma_deg: Axis,
}

impl Default for StagingAxes {
    /// The 600-state default grid of [`StagingGrid::default_grid`].
    fn default() -> Self {
        Self {
            altitude_km: Axis {
                min: 2.0,
                max: 20.0,
                n: 10,
            },
            speed_m_s: Axis {
                min: 300.0,
                max: 1800.0,
                n: 10,
            },
            gamma_deg: Axis {
                min: -60.0,
                max: 10.0,
                n: 6,
            },
        }
    }
}

impl StagingAxes {
    pub fn grid(&self) -> Result<StagingGrid> {
        for (name, a) in [
            ("staging.altitude_km", self.altitude_km),
            ("staging.speed_m_s", self.speed_m_s),
            ("staging.gamma_deg", self.gamma_deg),
        ] {
            if !(2..=MAX_STAGING_AXIS).contains(&a.n) || !(a.max > a.min) {
                return Err(SizingError::InvalidInput {
                    field: name,
                    value: a.n as f64,
                    expected: format!("needs n in 2..={MAX_STAGING_AXIS} and max > min"),
                });
            }
        }
        let states = self.altitude_km.n * self.speed_m_s.n * self.gamma_deg.n;
        if states > MAX_STAGING_STATES {
            return Err(SizingError::InvalidInput {
                field: "staging",
                value: states as f64,
                expected: format!(
                    "at most {MAX_STAGING_STATES} staging states (altitude n x speed n x gamma n)"
                ),
            });
        }
        if !(self.altitude_km.min >= 0.0) || !(self.speed_m_s.min > 0.0) {
            return Err(SizingError::InvalidInput {
                field: "staging.altitude_km / staging.speed_m_s",
                value: self.altitude_km.min.min(self.speed_m_s.min),
                expected: "altitudes must be >= 0 km and speeds > 0 m/s".into(),
            });
        }
        if !(self.altitude_km.max <= MAX_STAGING_ALTITUDE_KM)
            || !(self.speed_m_s.max <= MAX_STAGING_SPEED_M_S)
        {
            return Err(SizingError::InvalidInput {
                field: "staging.altitude_km / staging.speed_m_s",
                value: self.altitude_km.max.max(self.speed_m_s.max),
                expected: format!(
                    "altitudes up to {MAX_STAGING_ALTITUDE_KM} km and speeds up to \
                     {MAX_STAGING_SPEED_M_S} m/s (above any Mars entry interface)"
                ),
            });
        }
        if !(self.gamma_deg.min >= -90.0 && self.gamma_deg.max <= 90.0) {
            return Err(SizingError::InvalidInput {
                field: "staging.gamma_deg",
                value: self.gamma_deg.min,
                expected: "must be within -90..=90 degrees".into(),
            });
        }
        Ok(StagingGrid {
            altitude_m: self.altitude_km.nodes(1e3),
            speed_m_s: self.speed_m_s.nodes(1.0),
            gamma_rad: self.gamma_deg.nodes(1f64.to_radians()),
        })
    }
}

const ENTRY_AND_DRY_MASS: &str = "vehicle.entry_mass_kg: fixes the entry mass, so \
    vehicle.dry_mass_kg is not read; give one of them";

/// Vehicle and model choices shared by every design of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleSettings {
    pub dry_mass_kg: f64,
    /// Fix the entry mass instead (dry mass = entry − propellant), kg.
    pub entry_mass_kg: Option<f64>,
    /// Highest Mach at which the impulsive burn may start (1.0: subsonic impulsive).
    pub max_impulsive_mach: Option<f64>,
    /// The terminal maneuver: `"flown"` (default), `"instantaneous"` (the thesis's, idealized)
    /// or `"vertical_burn"` (`impulsive = ...` is accepted for older configs).
    #[serde(alias = "impulsive")]
    pub landing: LandingModel,
    /// Settings of the flown landing.
    pub landing_options: LandingOptions,
    /// The verification flight's hypersonic phase: `"mach_table"` (default) or
    /// `"predictor_corrector"`.
    pub entry_guidance: crate::evaluate::EntryControl,
    /// Lowest altitude the hypersonic path may dip to before staging, m (default 0: none,
    /// as the thesis's GA; [`crate::evaluate::ROBUST_MIN_ENTRY_ALTITUDE_M`] = 3000 keeps
    /// ground clearance).
    pub min_entry_altitude_m: f64,
    /// Rocket-Only's powered descent with the flown landing: `"guided"` (default: descent
    /// and landing rockets as one guided landing engine) or `"constant_thrust"` (the thesis's
    /// sequence).
    pub rocket_only_descent: crate::evaluate::RocketOnlyDescent,
    pub tank_pressure: TankPressure,
    pub mass: MassParams,
    pub t_max_s: f64,
    /// Compressor power required against available (§4.8; reported always, required only
    /// with `rule = "required_le_available"`).
    pub compressor: crate::compressor::CompressorConstraint,
}

impl Default for VehicleSettings {
    fn default() -> Self {
        Self {
            dry_mass_kg: THESIS_DRY_MASS_KG,
            entry_mass_kg: None,
            max_impulsive_mach: None,
            landing: LandingModel::default(),
            landing_options: LandingOptions::default(),
            entry_guidance: crate::evaluate::EntryControl::MachTable,
            min_entry_altitude_m: 0.0,
            rocket_only_descent: crate::evaluate::RocketOnlyDescent::Guided,
            tank_pressure: TankPressure::default(),
            mass: MassParams::default(),
            t_max_s: 3000.0,
            compressor: Default::default(),
        }
    }
}

/// A design listed in a config (study kind "designs").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignEntry {
    pub architecture: Architecture,
    pub aeroshell: AeroshellKind,
    #[serde(flatten)]
    pub design: Design,
}

/// A sweep configuration (TOML).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepConfig {
    #[serde(default = "default_name")]
    pub name: String,
    #[serde(default)]
    pub study: Study,
    #[serde(default = "all_architectures")]
    pub architectures: Vec<Architecture>,
    #[serde(default = "both_aeroshells")]
    pub aeroshells: Vec<AeroshellKind>,
    #[serde(default)]
    pub ga: GaSettings,
    #[serde(default)]
    pub staging: StagingAxes,
    #[serde(default)]
    pub vehicle: VehicleSettings,
    /// `model = "mars_gram"` (default, the embedded Mars-GRAM mean table), `"mars_mean"` (its
    /// layered fit), `"exponential"` or `"table"` (as in `absrp-sweep fly`).
    #[serde(default = "mars_gram")]
    pub atmosphere: AtmosphereConfig,
    #[serde(default)]
    pub designs: Vec<DesignEntry>,
    /// Latin hypercube ranges overriding Table 10's, by variable name (e.g.
    /// `ranges.of = { min = 4.0, max = 12.0 }`).
    #[serde(default)]
    pub ranges: BTreeMap<String, crate::design::Range>,
    /// Best designs per (architecture, aeroshell) whose full trajectories are kept.
    #[serde(default = "one")]
    pub trajectories_per_configuration: usize,
    /// Where the propulsion maps come from (`[maps] dir`).
    #[serde(default)]
    pub maps: MapsConfig,
    /// Size every closed design's propellant for a landing probability by Monte Carlo
    /// instead of the nominal flight ([`crate::margins`], [`crate::robust`]); `[robust]` is
    /// the same section.
    #[serde(default, alias = "robust")]
    pub margins: Option<crate::margins::MarginSettings>,
    /// Fly every ABSRP engine's air-breathing operation on a response surface of an
    /// exploration study instead of the maps (thesis §4.3's reduced-order question,
    /// [`crate::explore::surrogate`]); the stored-oxidizer burns keep the maps.
    #[serde(default)]
    pub surrogate: Option<SurrogateSettings>,
    /// The aeroshell `aeroshells = ["custom"]` (and `[[designs]] aeroshell = "custom"`)
    /// flies: `[custom_aeroshell.shell]` and optionally `[custom_aeroshell.mass]`.
    #[serde(default)]
    pub custom_aeroshell: Option<crate::evaluate::CustomAeroshell>,
    /// What the ABSRP engine's compressor power, oxidizer store and ingestion hardware cost
    /// (`[subsystems] mode = "thesis" | "report" | "enforce"`, default enforce;
    /// [`crate::subsystems`]).
    #[serde(default)]
    pub subsystems: crate::subsystems::SubsystemsConfig,
}

/// `[surrogate]`: the basis and, in `[surrogate.study]`, the exploration study (the
/// `absrp-sweep explore` schema) it is fitted to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurrogateSettings {
    #[serde(default = "default_surrogate_basis")]
    pub basis: String,
    pub study: crate::explore::ExploreConfig,
}

fn default_surrogate_basis() -> String {
    "log_quadratic_by_regime".into()
}

fn mars_gram() -> AtmosphereConfig {
    AtmosphereConfig::MarsGram {}
}
fn default_name() -> String {
    "sweep".into()
}
fn all_architectures() -> Vec<Architecture> {
    vec![
        Architecture::AbsrpOnly,
        Architecture::RocketImpulsive,
        Architecture::RocketOnly,
    ]
}
fn both_aeroshells() -> Vec<AeroshellKind> {
    vec![AeroshellKind::Blunt, AeroshellKind::Slender]
}
fn one() -> usize {
    1
}

/// Highest staging altitude and speed a staging grid may reach: above the 125 km entry
/// interface and faster than any Mars entry (Pathfinder entered at 7.26 km/s, the fastest
/// of the landers; NASA Mars Pathfinder EDL reconstruction, Spencer et al. 1999).
pub const MAX_STAGING_ALTITUDE_KM: f64 = 150.0;
pub const MAX_STAGING_SPEED_M_S: f64 = 8000.0;

impl SweepConfig {
    /// Parse and validate TOML; errors name the line and field.
    pub fn from_toml(text: &str) -> Result<Self> {
        let c: SweepConfig = absrp_core::parse_toml(text).map_err(SizingError::Config)?;
        // a dry mass written out is refused beside a fixed entry mass even when it equals the
        // default (the struct cannot tell a default from a given value)
        if let Ok(raw) = text.parse::<toml::Table>() {
            let vehicle = raw.get("vehicle").and_then(|v| v.as_table());
            if vehicle
                .is_some_and(|v| v.contains_key("dry_mass_kg") && v.contains_key("entry_mass_kg"))
            {
                return Err(SizingError::Config(ENTRY_AND_DRY_MASS.into()));
            }
        }
        c.validate()?;
        Ok(c)
    }

    fn validate(&self) -> Result<()> {
        let bad = |field, value: f64, expected: &str| {
            Err(SizingError::InvalidInput {
                field,
                value,
                expected: expected.into(),
            })
        };
        if self.architectures.is_empty() || self.aeroshells.is_empty() {
            return bad(
                "architectures / aeroshells",
                0.0,
                "needs at least one of each",
            );
        }
        // keys another key makes dead are refused, not ignored
        let is_designs = matches!(self.study, Study::Designs {});
        if !self.designs.is_empty() && !is_designs {
            return Err(SizingError::Config(
                "designs: [[designs]] entries are only read by [study] kind = \"designs\"".into(),
            ));
        }
        if !self.ranges.is_empty() && !matches!(self.study, Study::Lhs { .. }) {
            return Err(SizingError::Config(
                "ranges: [ranges] is only read by [study] kind = \"lhs\"".into(),
            ));
        }
        if is_designs
            && (self.architectures != all_architectures() || self.aeroshells != both_aeroshells())
        {
            return Err(SizingError::Config(
                "architectures / aeroshells: not read by [study] kind = \"designs\" (each \
                 [[designs]] entry names its architecture and aeroshell)"
                    .into(),
            ));
        }
        for (field, names) in [
            (
                "architectures",
                self.architectures
                    .iter()
                    .map(|a| *a as u8)
                    .collect::<Vec<_>>(),
            ),
            (
                "aeroshells",
                self.aeroshells.iter().map(|a| *a as u8).collect::<Vec<_>>(),
            ),
        ] {
            let mut seen = names.clone();
            seen.sort_unstable();
            seen.dedup();
            if seen.len() != names.len() {
                return Err(SizingError::Config(format!(
                    "{field}: an entry is listed twice (each configuration runs once)"
                )));
            }
        }
        if self.vehicle.entry_mass_kg.is_some()
            && self.vehicle.dry_mass_kg != VehicleSettings::default().dry_mass_kg
        {
            return Err(SizingError::Config(ENTRY_AND_DRY_MASS.into()));
        }
        if self.vehicle.landing != LandingModel::Flown
            && self.vehicle.landing_options != LandingOptions::default()
        {
            return Err(SizingError::Config(
                "vehicle.landing_options: only read with vehicle.landing = \"flown\"".into(),
            ));
        }
        if !(self.vehicle.dry_mass_kg > 0.0) {
            return bad(
                "vehicle.dry_mass_kg",
                self.vehicle.dry_mass_kg,
                "must be > 0",
            );
        }
        let floor = self.vehicle.min_entry_altitude_m;
        if !(0.0..=20_000.0).contains(&floor) {
            return bad(
                "vehicle.min_entry_altitude_m",
                floor,
                "must be in 0..=20000 m (0: no entry path floor)",
            );
        }
        self.vehicle
            .landing_options
            .validate()
            .map_err(|e| SizingError::Config(format!("vehicle.landing_options: {e}")))?;
        self.vehicle.compressor.validate()?;
        self.subsystems.validate()?;
        if let Some(m) = &self.margins {
            m.validate()?;
            if self.vehicle.landing != LandingModel::Flown {
                return Err(SizingError::Config(
                    "margins: sizing by Monte Carlo needs vehicle.landing = \"flown\"".into(),
                ));
            }
        }
        let uses_custom = self.aeroshells.contains(&AeroshellKind::Custom)
            || self
                .designs
                .iter()
                .any(|d| d.aeroshell == AeroshellKind::Custom);
        match (&self.custom_aeroshell, uses_custom) {
            (Some(c), true) => {
                c.shell
                    .validate()
                    .map_err(|e| SizingError::Config(format!("custom_aeroshell.shell: {e}")))?;
                if let crate::mass::Shape::Slender {
                    wetted_area_ratio,
                    backshell_area_ratio,
                } = c.mass
                {
                    for (f, v) in [
                        ("custom_aeroshell.mass.wetted_area_ratio", wetted_area_ratio),
                        (
                            "custom_aeroshell.mass.backshell_area_ratio",
                            backshell_area_ratio,
                        ),
                    ] {
                        if !(v.is_finite() && v > 0.0 && v <= 100.0) {
                            return bad(f, v, "must be in (0, 100]");
                        }
                    }
                }
            }
            (None, true) => {
                return Err(SizingError::Config(
                    "aeroshell \"custom\" needs a [custom_aeroshell.shell] table (cd or \
                     cd_mach, l_over_d, reference_area_m2, nose_radius_m)"
                        .into(),
                ))
            }
            (Some(_), false) => {
                return Err(SizingError::Config(
                    "custom_aeroshell is only read with \"custom\" in aeroshells or a \
                     [[designs]] entry"
                        .into(),
                ))
            }
            (None, false) => {}
        }
        if let Some(sg) = &self.surrogate {
            let b = sg.basis.as_str();
            if !(crate::explore::BASES.contains(&b) && b.starts_with("log")) {
                return Err(SizingError::Config(format!(
                    "surrogate.basis: `{b}` is not a surrogate basis (expected \
                     log_by_regime or log_quadratic_by_regime)"
                )));
            }
            sg.study
                .validate()
                .map_err(|e| SizingError::Config(format!("surrogate.study: {e}")))?;
        }
        if let Some(m) = self.vehicle.entry_mass_kg {
            if !(m > 0.0) {
                return bad("vehicle.entry_mass_kg", m, "must be > 0");
            }
        }
        if let Some(m) = self.vehicle.max_impulsive_mach {
            if !(m > 0.0) {
                return bad("vehicle.max_impulsive_mach", m, "must be > 0");
            }
        }
        if !(self.vehicle.t_max_s > 0.0) {
            return bad("vehicle.t_max_s", self.vehicle.t_max_s, "must be > 0");
        }
        if let Study::Lhs {
            samples_per_variable,
            ..
        } = self.study
        {
            if !(1..=1000).contains(&samples_per_variable) {
                return bad(
                    "study.samples_per_variable",
                    samples_per_variable as f64,
                    "must be in 1..=1000",
                );
            }
        }
        if matches!(self.study, Study::Designs {}) && self.designs.is_empty() {
            return bad(
                "designs",
                0.0,
                "study kind \"designs\" needs at least one [[designs]] entry",
            );
        }
        for d in &self.designs {
            d.design.validate_physical(d.architecture)?;
        }
        for (name, r) in &self.ranges {
            let Some((key, _)) = RANGES.iter().find(|(n, _)| n == name) else {
                return Err(SizingError::InvalidInput {
                    field: "ranges",
                    value: f64::NAN,
                    expected: format!(
                        "unknown variable \"{name}\"; known: {}",
                        RANGES.map(|(n, _)| n).join(", ")
                    ),
                });
            };
            if *key == "inlet_area_m2" && !(r.max < USABLE_AREA_FRACTION * REFERENCE_AREA_M2) {
                return bad(
                    "ranges.inlet_area_m2",
                    r.max,
                    "max must be below the usable area (85 % of 78.54 m^2): the exit area is the rest",
                );
            }
            if !(r.min.is_finite() && r.max.is_finite() && r.max > r.min) {
                return bad(key, r.min, "a range needs finite min < max");
            }
            let k = RANGES
                .iter()
                .position(|(n, _)| n == key)
                .expect("found above");
            for arch in all_architectures() {
                if !Design::used(arch)[k] {
                    continue;
                }
                for v in [r.min, r.max] {
                    let mut probe = Design::thesis_table10(arch, AeroshellKind::Blunt);
                    set(&mut probe, key, v);
                    probe.validate_physical(arch)?;
                }
            }
        }
        self.staging.grid()?;
        self.ga.validate()?;
        Ok(())
    }

    /// Frontal area of an aeroshell of this sweep, m² (the 10 m shells' or the custom one's).
    pub fn frontal_area_m2(&self, kind: AeroshellKind) -> f64 {
        match (kind, &self.custom_aeroshell) {
            (AeroshellKind::Custom, Some(c)) => c.shell.reference_area_m2,
            _ => REFERENCE_AREA_M2,
        }
    }

    /// The designs this sweep runs, in order. On a custom aeroshell the generated designs
    /// (Table 10, Latin hypercube, sensitivity) are the 10 m shells' with inlet and exit
    /// areas scaled by the frontal-area ratio, so that they keep the 85 % area budget; the
    /// `[[designs]]` entries run as given.
    pub fn cases(&self) -> Vec<Case> {
        let mut out = self.generated_cases();
        for c in &mut out {
            if c.aeroshell == AeroshellKind::Custom && !matches!(self.study, Study::Designs {}) {
                let r = self.frontal_area_m2(AeroshellKind::Custom) / REFERENCE_AREA_M2;
                c.design.inlet_area_m2 *= r;
                c.design.exit_area_m2 *= r;
            }
        }
        out
    }

    fn generated_cases(&self) -> Vec<Case> {
        let mut out = Vec::new();
        let configs = || {
            self.architectures
                .iter()
                .flat_map(|&a| self.aeroshells.iter().map(move |&k| (a, k)))
        };
        match &self.study {
            Study::Table10 {} => {
                for (a, k) in configs() {
                    out.push(Case {
                        architecture: a,
                        aeroshell: k,
                        label: "table10".into(),
                        design: Design::thesis_table10(a, k),
                    });
                }
            }
            Study::Lhs {
                samples_per_variable,
                seed,
            } => {
                for (ci, (a, k)) in configs().enumerate() {
                    let seed = seed.wrapping_add(1000 * ci as u64);
                    for (i, d) in latin_hypercube_in(a, *samples_per_variable, seed, &self.ranges)
                        .into_iter()
                        .enumerate()
                    {
                        out.push(Case {
                            architecture: a,
                            aeroshell: k,
                            label: format!("lhs {i}"),
                            design: d,
                        });
                    }
                }
            }
            Study::Sensitivity { expanded } => {
                for (a, k) in configs() {
                    for (label, d) in sensitivity_designs(a, *expanded) {
                        out.push(Case {
                            architecture: a,
                            aeroshell: k,
                            label,
                            design: d,
                        });
                    }
                }
            }
            Study::Designs {} => {
                for (i, d) in self.designs.iter().enumerate() {
                    out.push(Case {
                        architecture: d.architecture,
                        aeroshell: d.aeroshell,
                        label: format!("design {i}"),
                        design: d.design,
                    });
                }
            }
        }
        out
    }
}

/// Names of the variables an architecture's studies vary (exit area follows inlet in the
/// Latin hypercube).
pub fn study_variables(arch: Architecture) -> &'static [&'static str] {
    match arch {
        Architecture::AbsrpOnly => &[
            "inlet_area_m2",
            "expansion_ratio",
            "of",
            "pressure_ratio",
            "impulsive_pressure_ratio",
        ],
        Architecture::RocketImpulsive => &[
            "inlet_area_m2",
            "expansion_ratio",
            "of",
            "pressure_ratio",
            "impulsive_thrust_n",
        ],
        Architecture::RocketOnly => &["descent_thrust_n", "impulsive_thrust_n"],
    }
}

fn range_of(name: &str) -> (f64, f64) {
    let r = RANGES
        .iter()
        .find(|(n, _)| *n == name)
        .expect("a Table 10 variable")
        .1;
    (r.min, r.max)
}

fn set(d: &mut Design, name: &str, v: f64) {
    match name {
        "inlet_area_m2" => d.inlet_area_m2 = v,
        "exit_area_m2" => d.exit_area_m2 = v,
        "expansion_ratio" => d.expansion_ratio = v,
        "of" => d.of = v,
        "pressure_ratio" => d.pressure_ratio = v,
        "impulsive_pressure_ratio" => d.impulsive_pressure_ratio = v,
        "descent_thrust_n" => d.descent_thrust_n = v,
        "impulsive_thrust_n" => d.impulsive_thrust_n = v,
        _ => unreachable!("unknown design variable {name}"),
    }
}

/// Value of a design variable by name.
pub fn get(d: &Design, name: &str) -> f64 {
    match name {
        "inlet_area_m2" => d.inlet_area_m2,
        "exit_area_m2" => d.exit_area_m2,
        "expansion_ratio" => d.expansion_ratio,
        "of" => d.of,
        "pressure_ratio" => d.pressure_ratio,
        "impulsive_pressure_ratio" => d.impulsive_pressure_ratio,
        "descent_thrust_n" => d.descent_thrust_n,
        "impulsive_thrust_n" => d.impulsive_thrust_n,
        _ => f64::NAN,
    }
}

/// Table 10 design with only `arch`'s variables set (others at their neutral values).
fn blank() -> Design {
    Design {
        inlet_area_m2: 0.0,
        exit_area_m2: 0.0,
        expansion_ratio: 1.0,
        of: 4.0,
        pressure_ratio: 1.0,
        impulsive_pressure_ratio: 1.0,
        descent_thrust_n: 0.0,
        impulsive_thrust_n: 0.0,
    }
}

/// Latin hypercube (§4.4.1): n = `per_variable` × (number of variables) samples; each
/// variable's range is cut into n strata, one uniform draw per stratum, the strata randomly
/// permuted per variable. The inlet area spans 1 m² to the usable area minus 1 m², the exit
/// area takes the rest of the 85 % budget.
pub fn latin_hypercube(arch: Architecture, per_variable: usize, seed: u64) -> Vec<Design> {
    latin_hypercube_in(arch, per_variable, seed, &BTreeMap::new())
}

/// [`latin_hypercube`] with some ranges overridden (by variable name; an inlet-area override
/// still leaves the exit area the complement of the budget).
pub fn latin_hypercube_in(
    arch: Architecture,
    per_variable: usize,
    seed: u64,
    ranges: &BTreeMap<String, crate::design::Range>,
) -> Vec<Design> {
    let vars = study_variables(arch);
    let n = per_variable * vars.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut uniform = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let usable = USABLE_AREA_FRACTION * REFERENCE_AREA_M2;
    let mut out = vec![blank(); n];
    for name in vars {
        let (lo, hi) = match ranges.get(*name) {
            Some(r) => (r.min, r.max),
            None if *name == "inlet_area_m2" => (1.0, usable - 1.0),
            None => range_of(name),
        };
        // Fisher–Yates permutation of the strata
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = ((uniform() * (i + 1) as f64) as usize).min(i);
            perm.swap(i, j);
        }
        for (k, d) in out.iter_mut().enumerate() {
            let u = (perm[k] as f64 + uniform()) / n as f64;
            set(d, name, lo + (hi - lo) * u);
        }
    }
    if Design::used(arch)[0] {
        for d in &mut out {
            d.exit_area_m2 = usable - d.inlet_area_m2;
        }
    }
    out
}

/// The sensitivity study's designs (§4.5.1): the nominal and each variable at its low, max
/// and 1.5 × max values.
pub fn sensitivity_designs(arch: Architecture, expanded: bool) -> Vec<(String, Design)> {
    let a = REFERENCE_AREA_M2;
    let (area_nom, area_low) = if expanded {
        (0.75 * a, 0.5 * a)
    } else {
        (0.5 * a, 10.0)
    };
    let mut vars: Vec<(&str, f64, [f64; 3])> = Vec::new();
    let used = Design::used(arch);
    for (k, (name, r)) in RANGES.iter().enumerate() {
        if !used[k] {
            continue;
        }
        let entry = match *name {
            "inlet_area_m2" | "exit_area_m2" => (area_nom, [area_low, a, 1.5 * a]),
            "of" => (4.0, [2.0, 8.0, 12.0]),
            _ => (0.5 * (r.min + r.max), [r.min, r.max, 1.5 * r.max]),
        };
        vars.push((name, entry.0, entry.1));
    }
    let mut nominal = blank();
    for (name, nom, _) in &vars {
        set(&mut nominal, name, *nom);
    }
    let mut out = vec![("nominal".to_string(), nominal)];
    for (name, _, values) in &vars {
        for (tag, v) in ["low", "max", "1.5max"].iter().zip(values) {
            let mut d = nominal;
            set(&mut d, name, *v);
            out.push((format!("{name}={tag}"), d));
        }
    }
    out
}

mod execute;
pub use execute::*;
