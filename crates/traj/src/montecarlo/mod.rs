//! Monte Carlo dispersion analysis of one flown mission: every random input of a run is drawn
//! from a seeded stream of its own (so the set does not depend on thread count or order), the
//! mission is flown closed loop (the configured phase triggers fire on the flown state and the
//! landing guidance is re-solved from the actual state; bank profiles stay open loop), and the
//! outcomes are reduced to a landing probability with its confidence interval, percentiles and
//! rank sensitivities.

pub mod stats;
pub mod taxonomy;

pub use taxonomy::{CauseCount, FailureCause};

use crate::atmosphere::{Atmosphere, PerturbedAtmosphere, Windy};
use crate::error::{Result, TrajError};
use crate::landing::NavigationError;
use crate::mission::{AtmosphereConfig, FlightEnv, MissionConfig};
use crate::planet::{MARS_GM_M3_S2, MARS_MEAN_RADIUS_M};
use absrp_propmap::PropMap;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Most runs one Monte Carlo set may ask for.
pub const MAX_RUNS: usize = 1_000_000;

/// Distribution of one dispersed input (a deviation from the nominal value, or for scale
/// inputs a relative deviation: factor = 1 + x).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "dist", rename_all = "snake_case", deny_unknown_fields)]
pub enum Dist {
    /// Normal N(mean, sigma²), truncated to [min, max] when bounds are given.
    Normal {
        #[serde(default)]
        mean: f64,
        sigma: f64,
        #[serde(default)]
        min: Option<f64>,
        #[serde(default)]
        max: Option<f64>,
    },
    /// Uniform on [min, max].
    Uniform { min: f64, max: f64 },
}

impl Dist {
    fn validate(&self, field: &'static str) -> Result<()> {
        let bad = |v: f64, e: &str| TrajError::InvalidInput {
            field,
            value: v,
            expected: e.to_string(),
        };
        match *self {
            Dist::Normal {
                mean,
                sigma,
                min,
                max,
            } => {
                if !(mean.is_finite() && sigma.is_finite() && sigma >= 0.0) {
                    return Err(bad(sigma, "a finite mean and sigma >= 0"));
                }
                let (lo, hi) = (
                    min.unwrap_or(f64::NEG_INFINITY),
                    max.unwrap_or(f64::INFINITY),
                );
                if lo.is_nan() || hi.is_nan() || !(lo <= mean && mean <= hi) {
                    return Err(bad(mean, "bounds min <= mean <= max"));
                }
                if sigma > 0.0 && (hi - lo) < 0.1 * sigma {
                    return Err(bad(hi - lo, "max - min of at least 0.1 sigma"));
                }
            }
            Dist::Uniform { min, max } => {
                if !(min.is_finite() && max.is_finite() && min <= max) {
                    return Err(bad(min, "finite min <= max"));
                }
            }
        }
        Ok(())
    }

    /// The range of its draws: the bounds, an unbounded normal judged by mean ± 6σ.
    fn six_sigma_range(&self) -> (f64, f64) {
        match *self {
            Dist::Normal {
                mean,
                sigma,
                min,
                max,
            } => (
                min.unwrap_or(mean - 6.0 * sigma),
                max.unwrap_or(mean + 6.0 * sigma),
            ),
            Dist::Uniform { min, max } => (min, max),
        }
    }

    fn sample(&self, rng: &mut Stream) -> f64 {
        match *self {
            Dist::Normal {
                mean,
                sigma,
                min,
                max,
            } => {
                if sigma == 0.0 {
                    return mean;
                }
                let (lo, hi) = (
                    min.unwrap_or(f64::NEG_INFINITY),
                    max.unwrap_or(f64::INFINITY),
                );
                // rejection: bounds span >= 0.1 sigma around the mean, so the acceptance
                // rate is >= 4 %; the draw is clamped only after 10,000 rejections
                for _ in 0..10_000 {
                    let x = mean + sigma * rng.normal();
                    if (lo..=hi).contains(&x) {
                        return x;
                    }
                }
                mean.clamp(lo, hi)
            }
            Dist::Uniform { min, max } => min + (max - min) * rng.uniform(),
        }
    }
}

/// Altitude-correlated density perturbations: ln f(h) = ln S + σ(h)·z(h), with S the global
/// scale (seasonal or dust state, from `density_scale`) and z a unit first-order Gauss–Markov
/// process in altitude (correlation exp(−Δh/L)); σ grows linearly from `sigma_surface` at 0 km
/// to `sigma_top` at `top_altitude_m` and is held above.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AtmosphereDispersion {
    /// Relative global density deviation: S = 1 + x.
    #[serde(default)]
    pub density_scale: Option<Dist>,
    #[serde(default)]
    pub sigma_surface: f64,
    #[serde(default)]
    pub sigma_top: f64,
    #[serde(default = "default_top")]
    pub top_altitude_m: f64,
    #[serde(default = "default_corr")]
    pub correlation_length_m: f64,
}

fn default_top() -> f64 {
    100_000.0
}
fn default_corr() -> f64 {
    10_000.0
}

/// Spacing of the perturbation nodes, m, and the altitude they reach.
const PERTURBATION_DH_M: f64 = 500.0;
const PERTURBATION_TOP_M: f64 = 130_000.0;

/// The dispersed inputs (`[dispersions]`); an absent entry is not dispersed.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dispersions {
    /// Entry flight-path angle deviation, deg.
    #[serde(default)]
    pub entry_gamma_deg: Option<Dist>,
    /// Entry speed deviation, m/s.
    #[serde(default)]
    pub entry_speed_m_s: Option<Dist>,
    /// Entry heading deviation, deg.
    #[serde(default)]
    pub entry_heading_deg: Option<Dist>,
    /// Relative C_D deviation (the whole C_D(Mach) table is scaled).
    #[serde(default)]
    pub cd_scale: Option<Dist>,
    /// Relative L/D deviation.
    #[serde(default)]
    pub l_over_d_scale: Option<Dist>,
    /// Entry mass deviation, kg (dry mass, payload and propellant load together: a fly config
    /// states only the entry mass).
    #[serde(default)]
    pub mass_kg: Option<Dist>,
    /// Relative deviation of every ABSRP map I_SP (engine efficiency).
    #[serde(default)]
    pub isp_factor: Option<Dist>,
    /// Relative deviation of the rocket's thrust and I_SP (every rocket of the mission: the
    /// `[rocket]` descent engine and a rocket `[landing]` or `[impulsive]`).
    #[serde(default)]
    pub rocket_thrust_scale: Option<Dist>,
    #[serde(default)]
    pub rocket_isp_scale: Option<Dist>,
    #[serde(default)]
    pub atmosphere: Option<AtmosphereDispersion>,
    /// Relative error of the navigated altitude the landing guidance and the ignition
    /// predictor see (h_nav = h (1 + x); see [`crate::landing::NavigationError`]).
    #[serde(default)]
    pub nav_altitude_fraction: Option<Dist>,
    /// Relative error of the navigated velocity (every local component scaled by 1 + x).
    #[serde(default)]
    pub nav_velocity_fraction: Option<Dist>,
    /// Horizontal wind, east and north components, m/s: constant in altitude over the run
    /// ([`crate::atmosphere::Windy`]); the guidance does not know it.
    #[serde(default)]
    pub wind_east_m_s: Option<Dist>,
    #[serde(default)]
    pub wind_north_m_s: Option<Dist>,
}

/// Number of scalar inputs of a run ([`INPUT_NAMES`]).
pub const N_INPUTS: usize = 16;

/// Names of the scalar dispersed inputs, in `runs.csv` column order (the atmosphere adds
/// `density_scale` and the perturbation at 10 and 40 km; the navigation errors, then the
/// wind, are drawn after the atmosphere, so adding them left every earlier draw of a seed
/// unchanged).
pub const INPUT_NAMES: [&str; N_INPUTS] = [
    "entry_gamma_deg",
    "entry_speed_m_s",
    "entry_heading_deg",
    "cd_scale",
    "l_over_d_scale",
    "mass_kg",
    "isp_factor",
    "rocket_thrust_scale",
    "rocket_isp_scale",
    "density_scale",
    "density_perturbation_10km",
    "density_perturbation_40km",
    "nav_altitude_fraction",
    "nav_velocity_fraction",
    "wind_east_m_s",
    "wind_north_m_s",
];

impl Dispersions {
    fn scalars(&self) -> [Option<&Dist>; 10] {
        [
            self.entry_gamma_deg.as_ref(),
            self.entry_speed_m_s.as_ref(),
            self.entry_heading_deg.as_ref(),
            self.cd_scale.as_ref(),
            self.l_over_d_scale.as_ref(),
            self.mass_kg.as_ref(),
            self.isp_factor.as_ref(),
            self.rocket_thrust_scale.as_ref(),
            self.rocket_isp_scale.as_ref(),
            self.atmosphere
                .as_ref()
                .and_then(|a| a.density_scale.as_ref()),
        ]
    }

    pub fn validate(&self) -> Result<()> {
        for (d, name) in self.scalars().iter().zip(INPUT_NAMES) {
            if let Some(d) = d {
                d.validate(field_name(name))?;
            }
        }
        for (d, field) in [
            (
                &self.nav_altitude_fraction,
                "dispersions.nav_altitude_fraction",
            ),
            (
                &self.nav_velocity_fraction,
                "dispersions.nav_velocity_fraction",
            ),
        ] {
            if let Some(d) = d {
                d.validate(field)?;
                let (lo, hi) = d.six_sigma_range();
                if !(lo >= -0.5 && hi <= 0.5) {
                    return Err(TrajError::InvalidInput {
                        field,
                        value: if lo < -0.5 { lo } else { hi },
                        expected:
                            "bounds (or mean -/+ 6 sigma) within [-0.5, 0.5] (a relative error)"
                                .into(),
                    });
                }
            }
        }
        for (d, field) in [
            (&self.wind_east_m_s, "dispersions.wind_east_m_s"),
            (&self.wind_north_m_s, "dispersions.wind_north_m_s"),
        ] {
            if let Some(d) = d {
                d.validate(field)?;
                let (lo, hi) = d.six_sigma_range();
                let lim = crate::atmosphere::MAX_WIND_M_S;
                if !(lo >= -lim && hi <= lim) {
                    return Err(TrajError::InvalidInput {
                        field,
                        value: if lo < -lim { lo } else { hi },
                        expected: format!(
                            "bounds (or mean -/+ 6 sigma) within [-{lim}, {lim}] m/s"
                        ),
                    });
                }
            }
        }
        if let Some(a) = &self.atmosphere {
            let chk = |field: &'static str, v: f64, ok: bool, e: &str| -> Result<()> {
                if v.is_finite() && ok {
                    Ok(())
                } else {
                    Err(TrajError::InvalidInput {
                        field,
                        value: v,
                        expected: e.into(),
                    })
                }
            };
            chk(
                "dispersions.atmosphere.sigma_surface",
                a.sigma_surface,
                (0.0..=1.0).contains(&a.sigma_surface),
                "a relative sigma in [0, 1]",
            )?;
            chk(
                "dispersions.atmosphere.sigma_top",
                a.sigma_top,
                (0.0..=1.0).contains(&a.sigma_top),
                "a relative sigma in [0, 1]",
            )?;
            chk(
                "dispersions.atmosphere.top_altitude_m",
                a.top_altitude_m,
                a.top_altitude_m > 0.0 && a.top_altitude_m <= 200_000.0,
                "an altitude in (0, 200 km]",
            )?;
            chk(
                "dispersions.atmosphere.correlation_length_m",
                a.correlation_length_m,
                a.correlation_length_m >= 100.0 && a.correlation_length_m <= 1e6,
                "a length in [100 m, 1000 km]",
            )?;
        }
        Ok(())
    }
}

fn field_name(input: &str) -> &'static str {
    match input {
        "entry_gamma_deg" => "dispersions.entry_gamma_deg",
        "entry_speed_m_s" => "dispersions.entry_speed_m_s",
        "entry_heading_deg" => "dispersions.entry_heading_deg",
        "cd_scale" => "dispersions.cd_scale",
        "l_over_d_scale" => "dispersions.l_over_d_scale",
        "mass_kg" => "dispersions.mass_kg",
        "isp_factor" => "dispersions.isp_factor",
        "rocket_thrust_scale" => "dispersions.rocket_thrust_scale",
        "rocket_isp_scale" => "dispersions.rocket_isp_scale",
        _ => "dispersions.atmosphere.density_scale",
    }
}

/// A seeded stream of one run: ChaCha8 on the set's seed, stream = run index, so run k
/// draws the same numbers whatever ran before it.
struct Stream(ChaCha8Rng);

impl Stream {
    fn new(seed: u64, run: usize) -> Self {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        r.set_stream(run as u64);
        Self(r)
    }
    /// Uniform in [0, 1) with 53 random bits.
    fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Standard normal (Box–Muller, one of the pair).
    fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// The dispersed inputs of one run, and the density factor profile (None: nominal
/// atmosphere).
#[derive(Debug, Clone, PartialEq)]
pub struct RunInputs {
    /// One value per [`INPUT_NAMES`] entry (0 or 1-relative deviations; 0 when not
    /// dispersed).
    pub values: [f64; N_INPUTS],
    pub density_factor: Option<Vec<f64>>,
}

impl RunInputs {
    /// Every input at zero and the nominal atmosphere: the nominal flight.
    pub fn undispersed() -> Self {
        Self {
            values: [0.0; N_INPUTS],
            density_factor: None,
        }
    }

    /// The run's wind, [east, north] m/s.
    pub fn wind_m_s(&self) -> [f64; 2] {
        [self.values[14], self.values[15]]
    }

    /// The navigation error of the run.
    pub fn navigation(&self) -> NavigationError {
        NavigationError {
            altitude_fraction: self.values[12],
            velocity_fraction: [self.values[13]; 3],
        }
    }
}

/// Draw the inputs of run `run` of a set seeded with `seed`.
pub fn sample_inputs(d: &Dispersions, seed: u64, run: usize) -> RunInputs {
    let mut rng = Stream::new(seed, run);
    let mut values = [0.0; N_INPUTS];
    for (k, dist) in d.scalars().iter().enumerate() {
        values[k] = dist.map_or(0.0, |x| x.sample(&mut rng));
    }
    let mut density_factor = None;
    if let Some(a) = &d.atmosphere {
        let scale = 1.0 + values[9];
        let n = (PERTURBATION_TOP_M / PERTURBATION_DH_M) as usize + 1;
        let rho = (-PERTURBATION_DH_M / a.correlation_length_m).exp();
        let mut z = rng.normal();
        let mut f = Vec::with_capacity(n);
        for k in 0..n {
            if k > 0 {
                z = rho * z + (1.0 - rho * rho).sqrt() * rng.normal();
            }
            let h = k as f64 * PERTURBATION_DH_M;
            let w = (h / a.top_altitude_m).min(1.0);
            let sigma = a.sigma_surface + w * (a.sigma_top - a.sigma_surface);
            f.push(scale * (sigma * z).exp());
        }
        let at = |h: f64| f[(h / PERTURBATION_DH_M) as usize] / scale - 1.0;
        values[10] = at(10_000.0);
        values[11] = at(40_000.0);
        if f.iter().any(|&x| x != 1.0) {
            density_factor = Some(f);
        }
    }
    values[12] = d.nav_altitude_fraction.map_or(0.0, |x| x.sample(&mut rng));
    values[13] = d.nav_velocity_fraction.map_or(0.0, |x| x.sample(&mut rng));
    values[14] = d.wind_east_m_s.map_or(0.0, |x| x.sample(&mut rng));
    values[15] = d.wind_north_m_s.map_or(0.0, |x| x.sample(&mut rng));
    RunInputs {
        values,
        density_factor,
    }
}

/// The mission of one run: the nominal one with the inputs applied. Inputs at their
/// zero value leave the config untouched (a zero-dispersion run is the nominal flight).
pub fn dispersed_mission(nominal: &MissionConfig, x: &RunInputs) -> Result<MissionConfig> {
    let v = &x.values;
    let mut m = nominal.clone();
    m.entry.gamma_deg += v[0];
    m.entry.speed_m_s += v[1];
    m.entry.heading_deg += v[2];
    if v[3] != 0.0 || v[4] != 0.0 {
        let mut shell = nominal.aeroshell()?;
        shell.cd *= 1.0 + v[3];
        shell.cd_mach = shell.cd_mach.map(|t| t.scaled(1.0 + v[3]));
        shell.l_over_d *= 1.0 + v[4];
        m.vehicle.aeroshell = "custom".into();
        m.vehicle.shell = Some(shell);
    }
    m.vehicle.mass_kg += v[5];
    if let Some(e) = m.engine.as_mut() {
        if v[6] != 0.0 {
            e.isp_factor *= 1.0 + v[6];
        }
    }
    if v[7] != 0.0 || v[8] != 0.0 {
        let (ft, fi) = (1.0 + v[7], 1.0 + v[8]);
        if let Some(r) = m.rocket.as_mut() {
            r.thrust_n *= ft;
            r.isp_s *= fi;
        }
        if let Some(l) = m.landing.as_mut() {
            if l.engine == "rocket" {
                l.thrust_n = l.thrust_n.map(|t| t * ft);
                l.isp_s *= fi;
            }
        }
        if let crate::mission::ImpulsiveConfig::Rocket { thrust_n, isp_s } = &mut m.impulsive {
            *thrust_n *= ft;
            *isp_s *= fi;
        }
    }
    Ok(m)
}

/// Outcome of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunOutcome {
    pub run: usize,
    pub landed: bool,
    /// Why it did not land (or an error of the flight); empty when it landed.
    pub reason: String,
    pub touchdown_speed_m_s: f64,
    /// Carried propellant consumed over the whole flight, kg (rocket propellant, Mg fuel).
    pub propellant_kg: f64,
    pub peak_heat_flux_w_cm2: f64,
    pub heat_load_j_cm2: f64,
    pub peak_deceleration_g: f64,
    /// State where the first phase ended (the propulsive initiation trigger).
    pub staging_altitude_m: f64,
    pub staging_mach: f64,
    pub landing_ignition_altitude_m: f64,
    pub landing_ignition_mach: f64,
    /// Most oxidizer held in the tank (ingested for a stored-oxidizer landing), kg.
    pub oxidizer_stored_max_kg: f64,
    /// Why it failed, classified (None when it landed).
    pub cause: Option<FailureCause>,
    /// The rule that ignited the landing (empty when it did not ignite).
    pub ignition_rule: String,
    /// Landing re-solves that needed full thrust, and maximum-braking fallbacks flown.
    pub full_thrust_plans: usize,
    pub fallbacks: usize,
}

/// The atmosphere `config` names with run `x`'s hydrostatic density perturbation (None: the
/// run does not perturb the atmosphere).
pub fn perturbed_atmosphere(
    config: &AtmosphereConfig,
    x: &RunInputs,
) -> Result<Option<PerturbedAtmosphere>> {
    match &x.density_factor {
        Some(f) => Ok(Some(PerturbedAtmosphere::new(
            config.build()?,
            0.0,
            PERTURBATION_DH_M,
            f.clone(),
            |h| MARS_GM_M3_S2 / (MARS_MEAN_RADIUS_M + h).powi(2),
        )?)),
        None => Ok(None),
    }
}

/// The true atmosphere of run `x`: the one `config` names with the run's density
/// perturbation and wind (None: the run flies the undisturbed atmosphere).
pub fn run_atmosphere(
    config: &AtmosphereConfig,
    x: &RunInputs,
) -> Result<Option<Box<dyn Atmosphere>>> {
    let perturbed: Option<Box<dyn Atmosphere>> = match perturbed_atmosphere(config, x)? {
        Some(a) => Some(Box::new(a)),
        None => None,
    };
    let [we, wn] = x.wind_m_s();
    if we == 0.0 && wn == 0.0 {
        return Ok(perturbed);
    }
    let base = match perturbed {
        Some(a) => a,
        None => config.build()?,
    };
    Ok(Some(Box::new(Windy::new(base, we, wn)?)))
}

/// Fly the dispersed mission `m` of run `x` in its true atmosphere `truth` (None: the
/// mission's own), the guidance planning on the unperturbed, still model of the atmosphere
/// from the navigated state.
fn fly_dispersed_mission(
    m: &MissionConfig,
    truth: Option<&dyn Atmosphere>,
    map: Option<Arc<PropMap>>,
    x: &RunInputs,
) -> Result<crate::mission::MissionResult> {
    let model = m.atmosphere.build()?;
    let env = FlightEnv {
        atmosphere: truth,
        map,
        guidance_atmosphere: Some(model.as_ref()),
        navigation: x.navigation(),
        ..FlightEnv::default()
    };
    m.fly_in(&env)
}

/// Fly run `x` again and return the whole flight (trajectory, events, landing report): the
/// replay of one run of a set, e.g. to see why it failed. Same inputs, same flight as
/// [`fly_run`].
pub fn replay_run(
    nominal: &MissionConfig,
    map: Option<Arc<PropMap>>,
    x: &RunInputs,
) -> Result<(MissionConfig, crate::mission::MissionResult)> {
    let m = dispersed_mission(nominal, x)?;
    let atm = run_atmosphere(&m.atmosphere, x)?;
    let r = fly_dispersed_mission(&m, atm.as_deref(), map, x)?;
    Ok((m, r))
}

/// Fly run `run`: the dispersed mission in its perturbed atmosphere. A flight that fails
/// (e.g. its landing guidance finds no landing) is an outcome, not an error.
pub fn fly_run(
    nominal: &MissionConfig,
    map: Option<Arc<PropMap>>,
    x: &RunInputs,
    run: usize,
) -> Result<RunOutcome> {
    let m = dispersed_mission(nominal, x)?;
    let atm = run_atmosphere(&m.atmosphere, x)?;
    let mut out = RunOutcome {
        run,
        landed: false,
        reason: String::new(),
        touchdown_speed_m_s: f64::NAN,
        propellant_kg: f64::NAN,
        peak_heat_flux_w_cm2: f64::NAN,
        heat_load_j_cm2: f64::NAN,
        peak_deceleration_g: f64::NAN,
        staging_altitude_m: f64::NAN,
        staging_mach: f64::NAN,
        landing_ignition_altitude_m: f64::NAN,
        landing_ignition_mach: f64::NAN,
        oxidizer_stored_max_kg: f64::NAN,
        cause: None,
        ignition_rule: String::new(),
        full_thrust_plans: 0,
        fallbacks: 0,
    };
    let res = match fly_dispersed_mission(&m, atm.as_deref(), map, x) {
        Ok(r) => r,
        Err(e @ (TrajError::InvalidInput { .. } | TrajError::Config(_))) => {
            // the dispersed vehicle itself is invalid (e.g. a mass pushed below zero): a
            // failed run, named
            out.reason = format!("invalid dispersed input: {e}");
            out.cause = Some(FailureCause::InvalidInput);
            return Ok(out);
        }
        Err(e) => {
            out.reason = format!("flight failed: {e}");
            out.cause = Some(FailureCause::FlightError);
            return Ok(out);
        }
    };
    let tr = &res.trajectory;
    let end = tr.last();
    out.propellant_kg = end.fuel_used_kg;
    out.peak_heat_flux_w_cm2 = tr.peak(|s| s.heat_flux_w_cm2);
    out.heat_load_j_cm2 = end.heat_load_j_cm2;
    out.peak_deceleration_g = tr.peak(|s| s.deceleration_g);
    out.oxidizer_stored_max_kg = tr.peak(|s| s.oxidizer_stored_kg);
    if let Some(s) = tr.samples.iter().rev().find(|s| s.phase == 0) {
        out.staging_altitude_m = s.altitude_m;
        out.staging_mach = s.mach;
    }
    match &res.landing {
        Some(l) => {
            out.landed = l.landed;
            out.reason = if l.landed {
                String::new()
            } else {
                l.reason.clone()
            };
            out.landing_ignition_altitude_m = l.start_altitude_m;
            out.landing_ignition_mach = l.start_mach;
            out.ignition_rule = l.ignition_rule.clone();
            out.full_thrust_plans = l.full_thrust_plans;
            out.fallbacks = l.fallbacks;
        }
        None => {
            out.reason = "no [landing] in the mission".into();
        }
    }
    if !out.landed {
        let kind = |i: usize| m.phases.get(i).map(|p| p.propulsion);
        let ended = tr.last().phase;
        out.cause = Some(
            if out.ignition_rule == crate::mission::GUIDED_FLOOR_UNSCREENED {
                FailureCause::NoFeasibleIgnition
            } else {
                FailureCause::classify(
                    &out.reason,
                    ended == 0 && m.phases.len() > 1,
                    kind(ended) == Some(crate::mission::PropulsionKind::Ingest),
                )
            },
        );
    }
    // a touchdown speed only for a touchdown (a run that stopped above the ground has none)
    let touched = tr.last().altitude_m <= 0.5;
    if let (Some(l), true) = (&res.landing, touched) {
        out.touchdown_speed_m_s = l.touchdown_vertical_m_s.hypot(l.touchdown_horizontal_m_s);
    } else if touched && res.landing.is_none() {
        out.touchdown_speed_m_s = end.speed_m_s;
    }
    Ok(out)
}

/// Percentiles of one output.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Percentiles {
    pub p01: f64,
    pub p50: f64,
    pub p99: f64,
}

impl Percentiles {
    pub fn of(v: &[f64]) -> Self {
        Self {
            p01: stats::percentile(v, 1.0),
            p50: stats::percentile(v, 50.0),
            p99: stats::percentile(v, 99.0),
        }
    }
}

/// One input's Spearman rank correlation with each output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensitivity {
    pub input: String,
    pub landed: f64,
    pub propellant_kg: f64,
    pub peak_heat_flux_w_cm2: f64,
    pub peak_deceleration_g: f64,
    pub touchdown_speed_m_s: f64,
    /// Largest |correlation| over the outputs (the ranking key).
    pub max_abs: f64,
}

/// Reduction of a set of runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub runs: usize,
    pub landed: usize,
    pub landing_probability: f64,
    /// 95 % Wilson score interval of the landing probability.
    pub landing_probability_ci95: (f64, f64),
    /// Exact one-sided 95 % lower bound of the landing probability (Clopper–Pearson): the
    /// figure a "lands with ≥ 99 %" claim is held to.
    pub landing_probability_lower95: f64,
    /// Over the landed runs (a failed run's propellant is that of an unfinished flight).
    pub propellant_kg: Percentiles,
    pub peak_heat_flux_w_cm2: Percentiles,
    pub peak_deceleration_g: Percentiles,
    /// Over the landed runs.
    pub touchdown_speed_m_s: Percentiles,
    /// Propellant the design must carry so that 99 % of runs land: the 99th percentile of the
    /// demand, a run that fails for any other reason demanding infinitely much; None when
    /// more than 1 % of the runs fail whatever the propellant.
    pub propellant_for_99pct_landing_kg: Option<f64>,
    /// Dispersed inputs ranked by their largest |Spearman| correlation with an output.
    pub sensitivity: Vec<Sensitivity>,
    /// The dispersed input with the largest |Spearman| correlation with landing (None when
    /// every run landed or none did: landing then correlates with nothing).
    pub most_influential_on_landing: Option<(String, f64)>,
    /// Failed runs by cause, most frequent first, each with the inputs that drive it.
    pub failures: Vec<CauseCount>,
}

/// Reduce runs and their inputs (same order) to the summary.
pub fn summarize(
    inputs: &[RunInputs],
    runs: &[RunOutcome],
    dispersed: &[bool; N_INPUTS],
) -> Summary {
    let n = runs.len();
    let landed = runs.iter().filter(|r| r.landed).count();
    let col = |f: fn(&RunOutcome) -> f64| runs.iter().map(f).collect::<Vec<_>>();
    let of_landed =
        |f: fn(&RunOutcome) -> f64| runs.iter().filter(|r| r.landed).map(f).collect::<Vec<_>>();
    let need =
        stats::propellant_for_landing(runs.iter().map(|r| (r.landed, r.propellant_kg)), 99.0);
    let landed_flag = col(|r| if r.landed { 1.0 } else { 0.0 });
    let outputs = [
        landed_flag,
        col(|r| r.propellant_kg),
        col(|r| r.peak_heat_flux_w_cm2),
        col(|r| r.peak_deceleration_g),
        col(|r| r.touchdown_speed_m_s),
    ];
    let mut sensitivity: Vec<Sensitivity> = INPUT_NAMES
        .iter()
        .enumerate()
        .filter(|(k, _)| dispersed[*k])
        .map(|(k, name)| {
            let x: Vec<f64> = inputs.iter().map(|i| i.values[k]).collect();
            let r: Vec<f64> = outputs.iter().map(|y| stats::spearman(&x, y)).collect();
            Sensitivity {
                input: name.to_string(),
                landed: r[0],
                propellant_kg: r[1],
                peak_heat_flux_w_cm2: r[2],
                peak_deceleration_g: r[3],
                touchdown_speed_m_s: r[4],
                max_abs: r
                    .iter()
                    .filter(|v| v.is_finite())
                    .fold(0.0f64, |a, v| a.max(v.abs())),
            }
        })
        .collect();
    sensitivity.sort_by(|a, b| b.max_abs.total_cmp(&a.max_abs));
    let most_influential_on_landing = sensitivity
        .iter()
        .filter(|s| s.landed.is_finite())
        .max_by(|a, b| a.landed.abs().total_cmp(&b.landed.abs()))
        .map(|s| (s.input.clone(), s.landed));
    let mut failures: Vec<CauseCount> = FailureCause::ALL
        .iter()
        .filter_map(|&c| {
            let ind: Vec<f64> = runs
                .iter()
                .map(|r| if r.cause == Some(c) { 1.0 } else { 0.0 })
                .collect();
            let count = ind.iter().filter(|&&v| v > 0.0).count();
            (count > 0).then(|| {
                let mut drivers: Vec<(String, f64)> = INPUT_NAMES
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| dispersed[*k])
                    .map(|(k, name)| {
                        let x: Vec<f64> = inputs.iter().map(|i| i.values[k]).collect();
                        (name.to_string(), stats::spearman(&x, &ind))
                    })
                    .filter(|(_, r)| r.is_finite())
                    .collect();
                drivers.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
                CauseCount {
                    cause: c,
                    count,
                    drivers,
                }
            })
        })
        .collect();
    failures.sort_by(|a, b| b.count.cmp(&a.count).then(a.cause.cmp(&b.cause)));
    Summary {
        runs: n,
        landed,
        landing_probability: if n > 0 {
            landed as f64 / n as f64
        } else {
            f64::NAN
        },
        landing_probability_ci95: stats::wilson_interval(landed, n, stats::Z95),
        landing_probability_lower95: stats::clopper_pearson_lower(landed, n, 0.95),
        propellant_kg: Percentiles::of(&of_landed(|r| r.propellant_kg)),
        peak_heat_flux_w_cm2: Percentiles::of(&outputs[2]),
        peak_deceleration_g: Percentiles::of(&outputs[3]),
        touchdown_speed_m_s: Percentiles::of(&of_landed(|r| r.touchdown_speed_m_s)),
        propellant_for_99pct_landing_kg: need,
        sensitivity,
        most_influential_on_landing,
        failures,
    }
}

/// Which of [`INPUT_NAMES`] a dispersion set actually disperses.
pub fn dispersed_inputs(d: &Dispersions) -> [bool; N_INPUTS] {
    let mut out = [false; N_INPUTS];
    let varies = |x: &Dist| {
        !matches!(x, Dist::Normal { sigma, .. } if *sigma == 0.0)
            && !matches!(x, Dist::Uniform { min, max } if min == max)
    };
    for (k, s) in d.scalars().iter().enumerate() {
        out[k] = s.is_some_and(varies);
    }
    out[12] = d.nav_altitude_fraction.as_ref().is_some_and(varies);
    out[13] = d.nav_velocity_fraction.as_ref().is_some_and(varies);
    if let Some(a) = &d.atmosphere {
        let perturbs = a.sigma_surface > 0.0 || a.sigma_top > 0.0;
        out[10] = perturbs;
        out[11] = perturbs;
    }
    out
}

/// A Monte Carlo config (`absrp-sweep mc --config F`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct McConfig {
    pub name: String,
    /// The nominal mission: a fly config, relative to this file's directory.
    pub mission: String,
    #[serde(default = "default_runs")]
    pub runs: usize,
    #[serde(default = "default_seed")]
    pub seed: u64,
    #[serde(default)]
    pub dispersions: Dispersions,
    /// Fly the mission's first lifting phase under the entry guidance toward the nominal
    /// flight's staging altitude ([`MissionConfig::with_guided_entry`]); false: the mission
    /// as configured (its bank profile open loop unless it has `[phases.guidance]`).
    #[serde(default)]
    pub entry_guidance: bool,
}

fn default_runs() -> usize {
    200
}
fn default_seed() -> u64 {
    1
}

impl McConfig {
    /// Parse and validate TOML; errors name the line and field.
    pub fn from_toml(text: &str) -> Result<Self> {
        let c: McConfig = absrp_propmap::config::parse_toml(text).map_err(TrajError::Config)?;
        c.validate()?;
        Ok(c)
    }

    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_RUNS).contains(&self.runs) {
            return Err(TrajError::InvalidInput {
                field: "runs",
                value: self.runs as f64,
                expected: format!("1..={MAX_RUNS} runs"),
            });
        }
        self.dispersions.validate()
    }
}
