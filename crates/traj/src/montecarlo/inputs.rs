//! The dispersed inputs of a Monte Carlo set: their distributions (`[dispersions]`), the
//! seeded per-run streams and the draw of one run's inputs.

use crate::error::{Result, TrajError};
use crate::landing::NavigationError;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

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
pub(super) const PERTURBATION_DH_M: f64 = 500.0;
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
    pub(super) fn scalars(&self) -> [Option<&Dist>; 10] {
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
        // the relative deviations scale a positive quantity by 1 + x
        for (i, d) in self.scalars().iter().enumerate() {
            let (Some(d), true) = (d, RELATIVE_INPUTS.contains(&i)) else {
                continue;
            };
            let (lo, hi) = d.six_sigma_range();
            if !(lo > -1.0 && hi <= MAX_RELATIVE_DEVIATION) {
                return Err(TrajError::InvalidInput {
                    field: field_name(INPUT_NAMES[i]),
                    value: if lo <= -1.0 { lo } else { hi },
                    expected: format!(
                        "bounds (or mean -/+ 6 sigma) in (-1, {MAX_RELATIVE_DEVIATION}]: a \
                         relative deviation, the factor 1 + x must stay positive"
                    ),
                });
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

/// Indices in [`INPUT_NAMES`] of the relative deviations (factor 1 + x): C_D, L/D, the ABSRP
/// I_SP, the rocket's thrust and I_SP, the density scale.
const RELATIVE_INPUTS: [usize; 6] = [3, 4, 6, 7, 8, 9];
/// Largest relative deviation accepted (a factor of 3).
pub const MAX_RELATIVE_DEVIATION: f64 = 2.0;

impl Dispersions {
    /// Checks against the nominal mission: the dispersed entry mass and speed stay positive,
    /// the flight-path angle within (−90°, 90°); with `require_effect`, an engine
    /// dispersion the mission has no engine for is refused (a Monte Carlo of one mission;
    /// a sweep's margins disperse every architecture with one table and pass false).
    pub fn validate_for(
        &self,
        nominal: &crate::mission::MissionConfig,
        require_effect: bool,
    ) -> Result<()> {
        let range = |d: &Option<Dist>| d.as_ref().map(|d| d.six_sigma_range());
        let bad = |field: &'static str, value: f64, expected: String| TrajError::InvalidInput {
            field,
            value,
            expected,
        };
        // a deviation that must leave a positive nominal quantity positive
        let keeps_positive =
            |d: &Option<Dist>, field: &'static str, nominal: f64, what: &str| match range(d) {
                Some((lo, _)) if !(nominal + lo > 0.0) => Err(bad(
                    field,
                    lo,
                    format!(
                        "a lower bound (or mean - 6 sigma) above -{nominal:.1}, the nominal {what}"
                    ),
                )),
                _ => Ok(()),
            };
        keeps_positive(
            &self.mass_kg,
            "dispersions.mass_kg",
            nominal.vehicle.mass_kg,
            "entry mass (kg)",
        )?;
        keeps_positive(
            &self.entry_speed_m_s,
            "dispersions.entry_speed_m_s",
            nominal.entry.speed_m_s,
            "entry speed (m/s)",
        )?;
        if let Some((lo, hi)) = range(&self.entry_gamma_deg) {
            let g = nominal.entry.gamma_deg;
            if !(g + lo > -90.0 && g + hi < 90.0) {
                return Err(bad(
                    "dispersions.entry_gamma_deg",
                    if g + lo <= -90.0 { lo } else { hi },
                    format!(
                        "bounds (or mean -/+ 6 sigma) in ({:.2}, {:.2}) deg: the dispersed \
                         flight-path angle (nominal {g:.2} deg) must stay within (-90, 90) deg",
                        -90.0 - g,
                        90.0 - g
                    ),
                ));
            }
        }
        if require_effect {
            let has_rocket = nominal.rocket.is_some()
                || nominal
                    .landing
                    .as_ref()
                    .is_some_and(|l| l.engine == "rocket")
                || matches!(
                    nominal.impulsive,
                    crate::mission::ImpulsiveConfig::Rocket { .. }
                );
            let unused = [
                (
                    self.isp_factor.is_some() && nominal.engine.is_none(),
                    "dispersions.isp_factor",
                    "ABSRP [engine]",
                ),
                (
                    self.rocket_thrust_scale.is_some() && !has_rocket,
                    "dispersions.rocket_thrust_scale",
                    "rocket",
                ),
                (
                    self.rocket_isp_scale.is_some() && !has_rocket,
                    "dispersions.rocket_isp_scale",
                    "rocket",
                ),
            ];
            if let Some((_, field, what)) = unused.iter().find(|u| u.0) {
                return Err(bad(
                    field,
                    f64::NAN,
                    format!("no dispersion here: the mission has no {what} for it to act on (remove the key)"),
                ));
            }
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
