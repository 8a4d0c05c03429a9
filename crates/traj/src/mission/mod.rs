//! A whole flight from a TOML description (`absrp-sweep fly --config vehicle.toml`): vehicle,
//! entry state, atmosphere, phases, the ABSRP engine and rocket, and the final impulsive
//! maneuver (thesis §3.3.3 architectures).
//!
//! The ABSRP impulsive burn runs on stored oxidizer; its tank holds the oxidizer at the
//! compressor outlet pressure at the end of ingestion (P_stag · PR, Eqs 40–41), and the engine
//! burns at that pressure times the impulsive pressure ratio (thesis §3.3.4.4 keeps the tank
//! pressure for the whole burn).

use crate::atmosphere::{Atmosphere, Exponential, LayeredExponential, TableAtmosphere, GAMMA_CO2};
use crate::continuity::{check_join, DeclaredJump, JoinTolerance};
use crate::engine::{AbsrpEngine, FlowModel, ImpulsiveEngine};
use crate::entry_guidance::{fly_guided_phase, EntryGuidanceConfig, EntryGuidanceReport};
use crate::error::{Result, TrajError};
use crate::impulsive::{solve_burn_from_start, ImpulsiveBurn};
use crate::integrator::Settings;
use crate::landing::{
    latest_ignition, navigated_state, state_of_sample, GravityTurn, Knowledge, Lander,
    LandingEngine, LandingOptions, NavigationError, StoredOxidizerEngine,
};
use crate::planet::Planet;
use crate::shock::normal_shock;
use crate::sim::{EventRecord, Flight, Initial, Phase, Propulsion, Sample, Stop, Trajectory};
use crate::vehicle::{Aeroshell, BankProfile, DEFAULT_MACH_NODES};
use absrp_propmap::{MapModel, PropMap};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleConfig {
    /// "blunt" (70° sphere-cone) or "slender" (mid-L/D), both 10 m (thesis §4.2), or "custom"
    /// with the shape in `[vehicle.shell]`.
    pub aeroshell: String,
    pub mass_kg: f64,
    /// A user-defined aeroshell (`aeroshell = "custom"`): `cd` (or a `cd_mach` table),
    /// `l_over_d`, `reference_area_m2`, `nose_radius_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shell: Option<Aeroshell>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntryConfig {
    pub altitude_m: f64,
    pub speed_m_s: f64,
    pub gamma_deg: f64,
    #[serde(default = "default_heading")]
    pub heading_deg: f64,
    #[serde(default)]
    pub latitude_deg: f64,
    #[serde(default)]
    pub longitude_deg: f64,
}

fn default_heading() -> f64 {
    90.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum AtmosphereConfig {
    /// The embedded Mars-GRAM mean table (the default).
    MarsGram {},
    /// The embedded layered exponential fit to the Mars-GRAM mean.
    MarsMean {},
    Exponential {
        rho0_kg_m3: f64,
        scale_height_m: f64,
        t_k: f64,
    },
    /// CSV: altitude m, T K, p Pa, rho kg/m³.
    Table { file: String },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PropulsionKind {
    None,
    Ingest,
    Absrp,
    Rocket,
    FirstOrder,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseConfig {
    pub name: String,
    pub propulsion: PropulsionKind,
    /// Bank angles (deg) at `bank_mach` nodes (default: the 12 nodes of
    /// [`DEFAULT_MACH_NODES`]); given = a lifting phase.
    #[serde(default)]
    pub bank_deg: Option<Vec<f64>>,
    #[serde(default)]
    pub bank_mach: Option<Vec<f64>>,
    pub stop: Vec<Stop>,
    /// First-order (§3.2) engine parameters.
    #[serde(default)]
    pub isp_s: Option<f64>,
    #[serde(default)]
    pub of: Option<f64>,
    #[serde(default)]
    pub inlet_area_m2: Option<f64>,
    /// Closed-loop entry guidance of a lifting phase: the bank profile becomes the
    /// reference that a predictor–corrector shifts toward a target altitude at the
    /// staging Mach ([`crate::entry_guidance`]); absent: the profile is flown open loop.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guidance: Option<EntryGuidanceConfig>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineConfig {
    pub of: f64,
    #[serde(default = "default_model")]
    pub model: MapModel,
    /// The map file (`absrp-sweep fly` generates the map in memory when it is absent).
    #[serde(default)]
    pub map_file: Option<String>,
    pub inlet_area_m2: f64,
    pub exit_area_m2: f64,
    pub expansion_ratio: f64,
    pub pressure_ratio: f64,
    /// Multiplies every I_SP read from the map (default 1; 0.5–1.5).
    #[serde(default = "default_one")]
    pub isp_factor: f64,
    /// Where the stored oxidizer's tank pressure (compressor outlet, P_stag · PR) is taken:
    /// `"ingestion_end"` (default) or `"ingestion_start"` (the thesis's assumption, §4.7.2.1).
    #[serde(default = "ingestion_end", skip_serializing_if = "is_ingestion_end")]
    pub tank_pressure: TankPressure,
}

/// Where the stored oxidizer's tank pressure (compressor outlet, P_stag · PR) is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TankPressure {
    /// At the start of ingestion (the thesis's assumption, §4.7.2.1: "the impulsive propellant
    /// was assumed to be tanked starting at Mach 4").
    #[default]
    IngestionStart,
    /// At the end of ingestion, the lowest compressor outlet pressure of the fill
    /// (conservative).
    IngestionEnd,
}

fn ingestion_end() -> TankPressure {
    TankPressure::IngestionEnd
}

fn is_ingestion_end(t: &TankPressure) -> bool {
    *t == TankPressure::IngestionEnd
}

/// When the landing engine ignites (`[landing] ignition`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ignition {
    /// A flight rule (the default): every `ignition_cycle_s` of the last phase the vehicle
    /// predicts, from its navigated state and in its own atmosphere model, the gravity-turn
    /// burn at the guidance's thrust margin; it ignites when that burn would stop less than
    /// `ignition_altitude_margin_m` above the ground, or (once within
    /// [`GUIDED_ARM_WINDOW_M`] of that margin) when the guidance's predicted propellant stops
    /// falling or its plan inside the margin becomes infeasible (Lu 2018's adaptive trigger
    /// with Noyes & Mease's altitude margin). A last phase that ends by one of its stops
    /// before the rule fires ignites there. Nothing after the current cycle is looked at.
    #[default]
    Guided,
    /// At the latest logged state of the last phase from which a full-thrust burn stops the
    /// vehicle above the ground: a screen over the path still to be flown (the earlier
    /// sequencing, kept to reproduce it; not a flight rule).
    Latest,
    /// When the last phase ends by one of its stops (a state trigger, e.g.
    /// `altitude_below`): a flight rule. A last phase that ends at the ground or the time
    /// limit does not ignite.
    EndOfPhase,
}

fn is_guided(i: &Ignition) -> bool {
    *i == Ignition::Guided
}

/// The guided ignition solves the landing guidance each cycle once its predictor's burn
/// stops within this height of `ignition_altitude_margin_m` (above it the propellant keeps
/// falling as the descent goes on, and the cheap predictor alone decides), m.
pub const GUIDED_ARM_WINDOW_M: f64 = 2_000.0;

/// The guided ignition's rule name when the last phase's floor stop ignited the landing
/// although no cycle of the predictor had found a burn that stops above the ground (a run
/// that then fails is counted as "no feasible ignition").
pub const GUIDED_FLOOR_UNSCREENED: &str = "floor, predictor never feasible";

fn default_one() -> f64 {
    1.0
}

fn default_model() -> MapModel {
    MapModel::Mean
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RocketConfig {
    pub thrust_n: f64,
    #[serde(default = "default_isp")]
    pub isp_s: f64,
}

fn default_isp() -> f64 {
    370.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "engine", rename_all = "snake_case", deny_unknown_fields)]
pub enum ImpulsiveConfig {
    /// ABSRP on stored oxidizer.
    Absrp { impulsive_pressure_ratio: f64 },
    /// Rocket.
    Rocket {
        thrust_n: f64,
        #[serde(default = "default_isp")]
        isp_s: f64,
    },
    /// No impulsive maneuver. A struct variant (not a unit one) so that serde refuses keys
    /// beside `engine = "none"`: an internally tagged unit variant ignores them.
    None {},
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionConfig {
    pub name: String,
    pub vehicle: VehicleConfig,
    pub entry: EntryConfig,
    #[serde(default = "default_atm")]
    pub atmosphere: AtmosphereConfig,
    #[serde(default)]
    pub j2: bool,
    #[serde(default = "default_true")]
    pub rotating: bool,
    pub phases: Vec<PhaseConfig>,
    #[serde(default)]
    pub engine: Option<EngineConfig>,
    #[serde(default)]
    pub rocket: Option<RocketConfig>,
    /// The thesis's idealized impulsive maneuver evaluated at the end of the flight (it is not
    /// flown); prefer `[landing]`.
    #[serde(default = "default_impulsive")]
    pub impulsive: ImpulsiveConfig,
    /// The flown landing: ignition at the latest state of the last phase from which a
    /// full-thrust burn stops the vehicle, then the closed-loop fuel-optimal guided landing.
    #[serde(default)]
    pub landing: Option<LandingConfig>,
    #[serde(default = "default_tmax")]
    pub max_time_s: f64,
    /// Interval of the logged samples, s (dense output; 0 = integrator steps only).
    #[serde(default = "default_log")]
    pub log_interval_s: f64,
}

/// The flown landing of a mission (`[landing]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandingConfig {
    /// "rocket" (`thrust_n`, `isp_s`) or "absrp" (the `[engine]` on stored oxidizer,
    /// `impulsive_pressure_ratio`).
    pub engine: String,
    #[serde(default)]
    pub thrust_n: Option<f64>,
    #[serde(default = "default_isp")]
    pub isp_s: f64,
    #[serde(default)]
    pub impulsive_pressure_ratio: Option<f64>,
    /// Lowest mass the carried propellant allows, kg (default: 25 % of the ignition mass).
    #[serde(default)]
    pub min_mass_kg: Option<f64>,
    /// `"guided"` (default: the flight rule of [`Ignition::Guided`]), `"end_of_phase"` (the
    /// last phase's stop is the ignition trigger) or `"latest"` (the full-thrust screen over
    /// the flown path, not a flight rule).
    #[serde(default, skip_serializing_if = "is_guided")]
    pub ignition: Ignition,
    /// Guidance, throttle and touchdown settings (`[landing.options]`).
    #[serde(default)]
    pub options: LandingOptions,
}

/// The flown landing of a mission: the landing report of [`crate::landing`].
pub type LandingOutcome = crate::landing::LandingReport;

impl AtmosphereConfig {
    /// The atmosphere this config names (a table is read from its file).
    pub fn build(&self) -> Result<Box<dyn Atmosphere>> {
        Ok(match self {
            AtmosphereConfig::MarsGram {} => Box::new(TableAtmosphere::mars_gram_mean()),
            AtmosphereConfig::MarsMean {} => Box::new(LayeredExponential::mars_mean()),
            AtmosphereConfig::Exponential {
                rho0_kg_m3,
                scale_height_m,
                t_k,
            } => {
                if !(*rho0_kg_m3 >= 0.0 && *scale_height_m > 0.0 && *t_k > 0.0) {
                    return Err(bad(
                        "atmosphere",
                        *rho0_kg_m3,
                        "rho0_kg_m3 >= 0, scale_height_m > 0, t_k > 0",
                    ));
                }
                Box::new(Exponential {
                    rho0_kg_m3: *rho0_kg_m3,
                    scale_height_m: *scale_height_m,
                    t_k: *t_k,
                })
            }
            AtmosphereConfig::Table { file } => {
                let text =
                    std::fs::read_to_string(file).map_err(|e| TrajError::AtmosphereTable {
                        line: 0,
                        message: format!("cannot read {file}: {e}"),
                    })?;
                Box::new(TableAtmosphere::from_csv(&text)?)
            }
        })
    }
}

fn default_atm() -> AtmosphereConfig {
    AtmosphereConfig::MarsGram {}
}
fn default_true() -> bool {
    true
}
fn default_impulsive() -> ImpulsiveConfig {
    ImpulsiveConfig::None {}
}
fn default_tmax() -> f64 {
    5000.0
}
fn default_log() -> f64 {
    0.5
}

/// The impulsive maneuver at the end of the flight.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImpulsiveOutcome {
    pub feasible: bool,
    pub reason: String,
    pub thrust_n: f64,
    pub isp_eff_s: f64,
    pub burn: Option<ImpulsiveBurnOut>,
    /// Altitude at the start of the burn and the altitude the burn needs, m.
    pub altitude_available_m: f64,
    /// Oxidizer the ABSRP burn needs and the stored amount, kg.
    pub oxidizer_needed_kg: f64,
    pub oxidizer_stored_kg: f64,
    pub tank_pressure_pa: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImpulsiveBurnOut {
    pub m_prop_kg: f64,
    pub duration_s: f64,
    pub delta_v_m_s: f64,
    pub altitude_needed_m: f64,
}

impl From<ImpulsiveBurn> for ImpulsiveBurnOut {
    fn from(b: ImpulsiveBurn) -> Self {
        Self {
            m_prop_kg: b.m_prop_kg,
            duration_s: b.duration_s,
            delta_v_m_s: b.delta_v_m_s,
            altitude_needed_m: b.altitude_needed_m,
        }
    }
}

/// Altitude by which an impulsive burn may overrun the altitude left before it is called
/// infeasible, m (the log and event-location resolution of the start).
pub const IMPULSIVE_ALTITUDE_SLACK_M: f64 = 1.0;

/// What a mission flies in besides its config (each None: the config's own).
#[derive(Clone, Default)]
pub struct FlightEnv<'a> {
    /// The atmosphere (e.g. a perturbed one, or a sweep's).
    pub atmosphere: Option<&'a dyn Atmosphere>,
    /// The ABSRP engine's map (instead of `engine.map_file`).
    pub map: Option<Arc<PropMap>>,
    /// A reduced-order model flown by the ABSRP engine in place of its map.
    pub flow_model: Option<Arc<dyn FlowModel>>,
    /// The atmosphere the landing guidance and the ignition predictor plan with (None: the
    /// one flown, i.e. perfect knowledge; a Monte Carlo passes the unperturbed model).
    pub guidance_atmosphere: Option<&'a dyn Atmosphere>,
    /// Navigation error of the landing guidance and the ignition predictor.
    pub navigation: NavigationError,
}

/// A flown mission.
pub struct MissionResult {
    pub trajectory: Trajectory,
    pub impulsive: Option<ImpulsiveOutcome>,
    pub landing: Option<LandingOutcome>,
    /// What the entry guidance did, per guided phase (phase index, report).
    pub entry_guidance: Vec<(usize, EntryGuidanceReport)>,
}

mod terminal;
mod validate;

pub use validate::{MAX_ENTRY_ALTITUDE_M, MAX_ENTRY_SPEED_M_S, MAX_FLIGHT_TIME_S, MAX_LOG_SAMPLES};

fn bad(field: &'static str, value: f64, expected: &str) -> TrajError {
    TrajError::InvalidInput {
        field,
        value,
        expected: expected.to_string(),
    }
}

impl MissionConfig {
    /// Parse and validate TOML; errors name the line and field.
    pub fn from_toml(text: &str) -> Result<Self> {
        let c: MissionConfig = absrp_core::parse_toml(text).map_err(TrajError::Config)?;
        c.validate()?;
        Ok(c)
    }

    /// The vehicle's aeroshell: a built-in 10 m shell or the user's `[vehicle.shell]`.
    pub fn aeroshell(&self) -> Result<Aeroshell> {
        let v = &self.vehicle;
        match (v.aeroshell.as_str(), &v.shell) {
            ("blunt", None) => Ok(Aeroshell::blunt_10m()),
            ("slender", None) => Ok(Aeroshell::slender_10m()),
            ("custom", Some(s)) => {
                s.validate()?;
                Ok(*s)
            }
            ("custom", None) => Err(bad(
                "vehicle.shell",
                f64::NAN,
                "aeroshell = \"custom\" needs a [vehicle.shell] table (cd or cd_mach, \
                 l_over_d, reference_area_m2, nose_radius_m)",
            )),
            ("blunt" | "slender", Some(_)) => Err(bad(
                "vehicle.shell",
                f64::NAN,
                "a [vehicle.shell] table is only read with aeroshell = \"custom\"",
            )),
            _ => Err(TrajError::InvalidInput {
                field: "vehicle.aeroshell",
                value: f64::NAN,
                expected: format!(
                    "\"{}\" is not one of \"blunt\", \"slender\", \"custom\"",
                    v.aeroshell
                ),
            }),
        }
    }

    fn atmosphere(&self) -> Result<Box<dyn Atmosphere>> {
        self.atmosphere.build()
    }

    /// Validate and fly. `map` overrides the engine's map (e.g. a preloaded one).
    pub fn run(&self, map: Option<Arc<PropMap>>) -> Result<MissionResult> {
        self.run_with(map, None)
    }

    /// [`MissionConfig::run`] in a given atmosphere instead of the configured one (e.g. a
    /// perturbed one for Monte Carlo).
    pub fn run_with(
        &self,
        map: Option<Arc<PropMap>>,
        atmosphere: Option<Box<dyn Atmosphere>>,
    ) -> Result<MissionResult> {
        let atm = match atmosphere {
            Some(a) => a,
            None => self.atmosphere()?,
        };
        self.fly_in(&FlightEnv {
            atmosphere: Some(atm.as_ref()),
            map,
            ..FlightEnv::default()
        })
    }

    /// Validate and fly in `env` (what it leaves None comes from the config).
    pub fn fly_in(&self, env: &FlightEnv) -> Result<MissionResult> {
        self.validate()?;
        let shell = self.aeroshell()?;
        let own;
        let atm: &dyn Atmosphere = match env.atmosphere {
            Some(a) => a,
            None => {
                own = self.atmosphere()?;
                own.as_ref()
            }
        };
        let map = env.map.clone();
        let mut planet = if self.j2 {
            Planet::mars_j2()
        } else {
            Planet::mars()
        };
        if !self.rotating {
            planet.rotation_rad_s = 0.0;
        }
        let engine = match &self.engine {
            Some(e) => {
                let map = match (map, &e.map_file) {
                    (Some(m), _) => m,
                    (None, Some(f)) => Arc::new(PropMap::open(f)?),
                    (None, None) => {
                        return Err(bad(
                            "engine.map_file",
                            e.of,
                            "an ABSRP engine flies on a map file (generate one with absrp-map)",
                        ))
                    }
                };
                if (map.of_ratio() - e.of).abs() > 1e-9 {
                    return Err(bad(
                        "engine.of",
                        e.of,
                        &format!("the map is for O/F {}", map.of_ratio()),
                    ));
                }
                if map.model() != e.model {
                    return Err(bad(
                        "engine.model",
                        f64::NAN,
                        &format!(
                            "the engine asks for the {} combustion model but the map is for {}",
                            e.model.name(),
                            map.model().name()
                        ),
                    ));
                }
                Some(
                    AbsrpEngine::new(
                        map,
                        e.inlet_area_m2,
                        e.exit_area_m2,
                        e.expansion_ratio,
                        e.pressure_ratio,
                    )?
                    .with_isp_factor(e.isp_factor)
                    .map(|e| match &env.flow_model {
                        Some(m) => e.with_flow_model(m.clone()),
                        None => e,
                    })?,
                )
            }
            None => None,
        };
        let mut phases = Vec::with_capacity(self.phases.len());
        for p in &self.phases {
            let propulsion = match p.propulsion {
                PropulsionKind::None => Propulsion::None,
                PropulsionKind::Ingest => Propulsion::Ingest {
                    inlet_area_m2: p
                        .inlet_area_m2
                        .or(self.engine.as_ref().map(|e| e.inlet_area_m2))
                        .ok_or_else(|| {
                            bad(
                                "phases.inlet_area_m2",
                                f64::NAN,
                                "an ingest phase needs an inlet area (or an [engine])",
                            )
                        })?,
                    // without an [engine] nothing compresses on board: stored at P_stag
                    pressure_ratio: self.engine.as_ref().map_or(1.0, |e| e.pressure_ratio),
                },
                PropulsionKind::Absrp => Propulsion::Absrp(engine.clone().ok_or_else(|| {
                    bad("engine", f64::NAN, "an absrp phase needs an [engine] table")
                })?),
                PropulsionKind::Rocket => {
                    let r = self.rocket.as_ref().ok_or_else(|| {
                        bad("rocket", f64::NAN, "a rocket phase needs a [rocket] table")
                    })?;
                    Propulsion::Rocket {
                        thrust_n: r.thrust_n,
                        isp_s: r.isp_s,
                    }
                }
                PropulsionKind::FirstOrder => Propulsion::FirstOrder {
                    isp_s: p
                        .isp_s
                        .ok_or_else(|| bad("phases.isp_s", f64::NAN, "first_order needs isp_s"))?,
                    of: p
                        .of
                        .ok_or_else(|| bad("phases.of", f64::NAN, "first_order needs of"))?,
                    inlet_area_m2: p.inlet_area_m2.ok_or_else(|| {
                        bad(
                            "phases.inlet_area_m2",
                            f64::NAN,
                            "first_order needs inlet_area_m2",
                        )
                    })?,
                },
            };
            let bank = match &p.bank_deg {
                Some(b) => {
                    let mach = p
                        .bank_mach
                        .clone()
                        .unwrap_or_else(|| DEFAULT_MACH_NODES.to_vec());
                    Some(BankProfile::new(
                        mach,
                        b.iter().map(|d| d.to_radians()).collect(),
                    )?)
                }
                None => None,
            };
            let stops = p.stop.clone();
            phases.push(Phase {
                name: p.name.clone(),
                propulsion,
                bank,
                stops,
            });
        }
        let flight = Flight {
            planet,
            atmosphere: atm,
            aeroshell: shell,
            settings: Settings {
                log_interval_s: self.log_interval_s,
                ..Settings::default()
            },
        };
        let ic = Initial {
            altitude_m: self.entry.altitude_m,
            latitude_rad: self.entry.latitude_deg.to_radians(),
            longitude_rad: self.entry.longitude_deg.to_radians(),
            speed_m_s: self.entry.speed_m_s,
            gamma_rad: self.entry.gamma_deg.to_radians(),
            heading_rad: self.entry.heading_deg.to_radians(),
            mass_kg: self.vehicle.mass_kg,
        };
        let guidance_model = env.guidance_atmosphere.unwrap_or(atm);
        let (mut trajectory, entry_guidance) =
            self.fly_phases(&flight, guidance_model, &ic, &phases)?;
        let impulsive = self.impulsive_outcome(&flight, &trajectory, engine.as_ref())?;
        let landing = match &self.landing {
            Some(l) => {
                let k = Knowledge {
                    atmosphere: env.guidance_atmosphere,
                    navigation: env.navigation,
                };
                Some(self.fly_landing(&flight, &k, &mut trajectory, engine.as_ref(), l)?)
            }
            None => None,
        };
        Ok(MissionResult {
            trajectory,
            impulsive,
            landing,
            entry_guidance,
        })
    }

    /// This mission with its first lifting phase under the entry guidance, targeting the
    /// altitude at which this mission's own (open-loop) flight of that phase reaches its
    /// `mach_below` stop: the guidance then steers a dispersed vehicle to the nominal
    /// staging state. Errors when no lifting phase ends by a Mach stop in the nominal flight.
    pub fn with_guided_entry(&self) -> Result<MissionConfig> {
        let k = self
            .phases
            .iter()
            .position(|p| p.bank_deg.is_some())
            .ok_or_else(|| {
                bad(
                    "entry_guidance",
                    f64::NAN,
                    "the mission has no lifting phase",
                )
            })?;
        let mut entry = self.clone();
        entry.phases.truncate(k + 1);
        entry.phases[k].guidance = None;
        entry.landing = None;
        entry.impulsive = ImpulsiveConfig::None {};
        entry.engine = None;
        entry.rocket = None;
        let r = entry.run(None)?;
        let staged = r
            .trajectory
            .events
            .last()
            .filter(|e| e.phase == k && matches!(e.stop, Some(Stop::MachBelow(_))));
        if staged.is_none() {
            return Err(bad(
                "entry_guidance",
                f64::NAN,
                &format!(
                    "the nominal flight of phase \"{}\" does not end by a mach_below stop",
                    self.phases[k].name
                ),
            ));
        }
        let mut out = self.clone();
        out.phases[k].guidance = Some(EntryGuidanceConfig::new(r.trajectory.last().altitude_m));
        Ok(out)
    }

    /// Fly the phases from entry; a phase with `guidance` is flown by the entry guidance on
    /// the vehicle's atmosphere `model`, the others as configured.
    fn fly_phases(
        &self,
        flight: &Flight,
        model: &dyn Atmosphere,
        ic: &Initial,
        phases: &[Phase],
    ) -> Result<(Trajectory, Vec<(usize, EntryGuidanceReport)>)> {
        if self.phases.iter().all(|p| p.guidance.is_none()) {
            return Ok((flight.fly(ic, phases, self.max_time_s)?, Vec::new()));
        }
        let mut reports = Vec::new();
        let mut out: Option<Trajectory> = None;
        let (mut y, mut t) = (flight.state_from(ic), 0.0);
        for (k, (p, cfg)) in phases.iter().zip(&self.phases).enumerate() {
            let (mut tr, rep) = match &cfg.guidance {
                Some(g) => {
                    let (tr, rep) = fly_guided_phase(flight, model, &y, t, p, g, self.max_time_s)?;
                    (tr, Some(rep))
                }
                None => (
                    flight.fly_state(&y, t, std::slice::from_ref(p), self.max_time_s)?,
                    None,
                ),
            };
            if let Some(r) = rep {
                reports.push((k, r));
            }
            for s in &mut tr.samples {
                s.phase = k;
            }
            for e in &mut tr.events {
                e.phase = k;
            }
            y = tr.final_state;
            t = tr.final_time_s;
            // the ground or the time limit end the flight (a stop ends only the phase)
            let ended = tr.events.last().is_none_or(|e| e.stop.is_none());
            match &mut out {
                None => out = Some(tr),
                Some(o) => o.append(tr),
            }
            if ended {
                break;
            }
        }
        let tr = out.ok_or_else(|| bad("phases", 0.0, "at least one phase"))?;
        Ok((tr, reports))
    }
}
