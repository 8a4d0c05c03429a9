//! Sizing with Monte Carlo margins: a design sized on the nominal flight is flown again with
//! the dispersions of `absrp-sweep mc` (entry state, aerodynamics, mass, engines, atmosphere,
//! wind, navigation), closed loop, and its
//! propellant is sized for a landing probability instead of the nominal flight.
//!
//! Each run flies the sized vehicle as it is: its verification flight ([`crate::closure`])
//! with the dispersions applied — its entry mass plus the mass dispersion, the design's
//! hypersonic bank profile (open loop), propulsive initiation when the flown Mach number
//! falls to the design's staging Mach, the powered descent with the design's engines
//! (ABSRP-Only stores the oxidizer mass its tank was sized for, no more) until the ignition
//! altitude, and the flown landing with the guidance re-solved from the actual state. A run demands the propellant it burned; a run that does not land demands
//! infinitely much. The propellant for landing probability P is the P-quantile of the
//! demand (type-7 percentile; with `confidence`, its distribution-free upper confidence
//! bound), and the vehicle is re-sized with it by the same mass model.
//! The heavier re-sized vehicle is not flown again (first order: its extra propellant is a
//! few percent of the entry mass).

use crate::closure::fly_mission;
use crate::context::RunContext;
use crate::design::Architecture;
use crate::error::{Result, SizingError};
use crate::evaluate::Evaluation;
use crate::mass::{size, FlownVehicle, MassBreakdown};
use absrp_propmap::PropMap;
use absrp_traj::mission::MissionConfig;
use absrp_traj::mission::{AtmosphereConfig, FlightEnv};
use absrp_traj::montecarlo::stats::{
    propellant_for_landing, propellant_for_landing_at_confidence, quantile_upper_bound_rank,
    wilson_interval, Z95,
};
use absrp_traj::montecarlo::{
    dispersed_mission, run_atmosphere, sample_inputs, Dispersions, RunInputs,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

fn hundred() -> usize {
    100
}

/// `[margins]` of a sweep config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarginSettings {
    /// Landing probability the propellant is sized for, e.g. 0.99.
    pub landing_probability: f64,
    /// Dispersed runs per design.
    #[serde(default = "hundred")]
    pub runs: usize,
    #[serde(default)]
    pub seed: u64,
    /// Designs compared per case: the nominal one and `candidates − 1` that stage earlier
    /// along the same entry ([`crate::run::run_design_candidates`]), every one flown on the
    /// same draws (common random numbers); the best margined payload is kept.
    #[serde(default = "one")]
    pub candidates: usize,
    /// Spacing of those earlier staging instants, s.
    #[serde(default = "staging_step")]
    pub staging_step_s: f64,
    /// Monte Carlo sizings per design: 1 flies the verification flight's mass; each further
    /// one flies the vehicle re-sized by the previous one (its reserve aboard), on the same
    /// draws, so the reserve is that of the vehicle that carries it.
    #[serde(default = "one")]
    pub mass_iterations: usize,
    /// Runs of those further sizings (default: `runs`; the first `runs` of them are the
    /// screening's draws).
    #[serde(default)]
    pub sizing_runs: Option<usize>,
    /// Fresh dispersed runs that verify the sized design (0: none): the re-sized vehicle at
    /// its own entry mass, on draws of `verify_seed`, landing only on the propellant it
    /// carries.
    #[serde(default)]
    pub verify_runs: usize,
    /// Seed of the verification runs (default: `seed` + 1; must differ from `seed`).
    #[serde(default)]
    pub verify_seed: Option<u64>,
    /// Confidence that the propellant covers the `landing_probability` quantile of the
    /// demand (e.g. 0.95): the reserve is then the distribution-free upper confidence bound
    /// of that quantile (an order statistic of the runs,
    /// [`absrp_traj::montecarlo::stats::quantile_upper_bound_rank`]) instead of its point
    /// estimate (type-7 percentile). It needs enough runs: at 0.99 and 0.95, at least 299.
    #[serde(default)]
    pub confidence: Option<f64>,
    /// Entry path floors, m, whose designs join the candidates: for each, the case is
    /// designed again as with `[vehicle] min_entry_altitude_m` = floor (its GA counts no
    /// staging point after the path went below it; docs/FLIGHT_RULES.md, "Entry path
    /// floor"), and its nominal and earlier-staging designs are compared with the others on
    /// the same draws. The entry profile is then a design variable of the sizing: a path
    /// that dips low decelerates hard on the nominal and reaches the ground first when
    /// dispersed. Empty (default): the sweep's own floor only.
    #[serde(default)]
    pub path_floors_m: Vec<f64>,
    /// Stop a screening or sizing sample once more of its runs have failed than the landing
    /// probability allows (checked every [`EARLY_STOP_CHUNK`] runs): no propellant sizes it
    /// then, so the rest are not flown, and its landed count is that of the runs flown. The
    /// decision is the one the whole sample gives; the verification always flies every run.
    #[serde(default)]
    pub stop_early: bool,
    /// As in `absrp-sweep mc` configs (every input, applied by the same
    /// [`dispersed_mission`] and [`run_atmosphere`]).
    pub dispersions: Dispersions,
}

fn one() -> usize {
    1
}

fn staging_step() -> f64 {
    crate::run::EARLIER_STAGING_STEP_S
}

/// Most designs compared per case, and most Monte Carlo sizings per design.
pub const MAX_CANDIDATES: usize = 16;
pub const MAX_MASS_ITERATIONS: usize = 5;

/// Most entry path floors per case, and the highest (the staging grid's highest altitude
/// is 20 km in the bundled configs).
pub const MAX_PATH_FLOORS: usize = 4;
pub const MAX_PATH_FLOOR_M: f64 = 20_000.0;

/// Most runs per design.
pub const MAX_MARGIN_RUNS: usize = 100_000;

impl MarginSettings {
    pub fn validate(&self) -> Result<()> {
        let p = self.landing_probability;
        if !(p.is_finite() && p > 0.0 && p < 1.0) {
            return Err(SizingError::InvalidInput {
                field: "margins.landing_probability",
                value: p,
                expected: "a probability in (0, 1), e.g. 0.99".into(),
            });
        }
        if !(10..=MAX_MARGIN_RUNS).contains(&self.runs) {
            return Err(SizingError::InvalidInput {
                field: "margins.runs",
                value: self.runs as f64,
                expected: format!("must be in 10..={MAX_MARGIN_RUNS}"),
            });
        }
        if !(1..=MAX_CANDIDATES).contains(&self.candidates) {
            return Err(SizingError::InvalidInput {
                field: "margins.candidates",
                value: self.candidates as f64,
                expected: format!("must be in 1..={MAX_CANDIDATES}"),
            });
        }
        let step = self.staging_step_s;
        if !(step.is_finite() && (1.0..=120.0).contains(&step)) {
            return Err(SizingError::InvalidInput {
                field: "margins.staging_step_s",
                value: step,
                expected: "seconds in [1, 120]".into(),
            });
        }
        if !(1..=MAX_MASS_ITERATIONS).contains(&self.mass_iterations) {
            return Err(SizingError::InvalidInput {
                field: "margins.mass_iterations",
                value: self.mass_iterations as f64,
                expected: format!("must be in 1..={MAX_MASS_ITERATIONS}"),
            });
        }
        if let Some(n) = self.sizing_runs {
            if !(10..=MAX_MARGIN_RUNS).contains(&n) {
                return Err(SizingError::InvalidInput {
                    field: "margins.sizing_runs",
                    value: n as f64,
                    expected: format!("must be in 10..={MAX_MARGIN_RUNS}"),
                });
            }
        }
        if self.verify_runs != 0 && !(10..=MAX_MARGIN_RUNS).contains(&self.verify_runs) {
            return Err(SizingError::InvalidInput {
                field: "margins.verify_runs",
                value: self.verify_runs as f64,
                expected: format!("0 (no verification) or 10..={MAX_MARGIN_RUNS}"),
            });
        }
        if self.verify_runs > 0 && self.verify_seed() == self.seed {
            return Err(SizingError::InvalidInput {
                field: "margins.verify_seed",
                value: self.seed as f64,
                expected: "a seed other than margins.seed (the verification draws are fresh)"
                    .into(),
            });
        }
        if self.path_floors_m.len() > MAX_PATH_FLOORS {
            return Err(SizingError::InvalidInput {
                field: "margins.path_floors_m",
                value: self.path_floors_m.len() as f64,
                expected: format!("at most {MAX_PATH_FLOORS} floors"),
            });
        }
        for &h in &self.path_floors_m {
            if !(h.is_finite() && (0.0..=MAX_PATH_FLOOR_M).contains(&h)) {
                return Err(SizingError::InvalidInput {
                    field: "margins.path_floors_m",
                    value: h,
                    expected: format!("altitudes in [0, {MAX_PATH_FLOOR_M}] m"),
                });
            }
        }
        if let Some(c) = self.confidence {
            if !(c.is_finite() && (0.5..1.0).contains(&c)) {
                return Err(SizingError::InvalidInput {
                    field: "margins.confidence",
                    value: c,
                    expected: "a confidence level in [0.5, 1), e.g. 0.95".into(),
                });
            }
            // every sizing sample must be able to bound the quantile at that confidence
            let n = self.runs.min(self.sizing_runs.unwrap_or(self.runs));
            if quantile_upper_bound_rank(n, p, c).is_none() {
                let mut need = n;
                while quantile_upper_bound_rank(need, p, c).is_none() && need < MAX_MARGIN_RUNS {
                    need += 1;
                }
                return Err(SizingError::InvalidInput {
                    field: "margins.runs",
                    value: n as f64,
                    expected: format!(
                        "at least {need} runs (and sizing_runs) to bound the {p} quantile at \
                         confidence {c}"
                    ),
                });
            }
        }
        let d = &self.dispersions;
        d.validate()
            .map_err(|e| SizingError::Config(format!("margins.dispersions: {e}")))
    }
}

impl MarginSettings {
    /// The seed of the verification runs.
    pub fn verify_seed(&self) -> u64 {
        self.verify_seed.unwrap_or(self.seed.wrapping_add(1))
    }
}

/// The sized design a Monte Carlo disperses: its verification flight and nominal sizing.
#[derive(Debug, Clone, Copy)]
pub struct NominalDesign<'a> {
    /// Index of the design in its study (named in errors).
    pub index: usize,
    pub architecture: Architecture,
    /// O/F of the ABSRP engine (its carried-propellant share).
    pub of: f64,
    /// The verification flight.
    pub mission: &'a MissionConfig,
    pub evaluation: &'a Evaluation,
    /// Carried propellant the verification flight burned, kg.
    pub verified_propellant_kg: f64,
    pub payload_fraction: f64,
}

/// One dispersed flight of a sized design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarginRun {
    pub landed: bool,
    pub reason: String,
    /// Carried propellant burned (Mg fuel for ABSRP, all propellant for rockets), kg.
    pub propellant_kg: f64,
}

/// A design sized for a landing probability.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarginResult {
    /// Runs flown (fewer than asked when the sample stopped early).
    pub runs: usize,
    /// The sample stopped once more runs had failed than the probability allows
    /// ([`MarginSettings::stop_early`]).
    #[serde(default)]
    pub stopped_early: bool,
    pub landed: usize,
    pub landing_probability: f64,
    pub landing_probability_ci95: (f64, f64),
    /// The landing probability sized for.
    pub target_probability: f64,
    /// The confidence the propellant covers it with (None: the point quantile).
    #[serde(default)]
    pub confidence: Option<f64>,
    /// The run with every dispersion at zero (the Monte Carlo's own nominal flight).
    pub undispersed: MarginRun,
    /// Propellant of the nominal sizing, kg.
    pub nominal_propellant_kg: f64,
    pub nominal_payload_fraction: f64,
    /// Propellant for the target probability (None: more runs fail than it allows, whatever
    /// the propellant).
    pub propellant_kg: Option<f64>,
    pub mass: Option<MassBreakdown>,
    /// Payload fraction sized with the margin (−∞ when there is none).
    pub payload_fraction: f64,
    /// The most common reason of the failed runs.
    pub failure: String,
    /// Monte Carlo sizings flown ([`crate::robust`]: 1 = at the verification flight's mass).
    #[serde(default = "one")]
    pub mass_iterations: usize,
    /// Reserve aboard the flights of this sizing, kg (0: the verification flight's mass; the
    /// sized reserve minus this is what the mass iterations left unconverged).
    #[serde(default)]
    pub reserve_flown_kg: f64,
    /// The designs compared (empty when only the nominal one was, [`crate::robust`]).
    #[serde(default)]
    pub candidates: Vec<crate::robust::Candidate>,
    /// The fresh Monte Carlo of the sized vehicle (`verify_runs > 0`).
    #[serde(default)]
    pub verification: Option<crate::robust::Verification>,
}

/// Runs flown between two checks of a sample that may stop early ([`MarginSettings::stop_early`]);
/// fixed, so which runs are flown does not depend on the threads.
pub const EARLY_STOP_CHUNK: usize = 50;

/// Propellant that `m.landing_probability` of the runs `demand` (landed, kg) land on: the
/// point quantile, or its upper bound at `m.confidence`; None when more runs fail than that
/// allows.
fn quantile_demand(m: &MarginSettings, demand: impl Iterator<Item = (bool, f64)>) -> Option<f64> {
    match m.confidence {
        Some(c) => propellant_for_landing_at_confidence(demand, m.landing_probability, c),
        None => propellant_for_landing(demand, 100.0 * m.landing_probability),
    }
}

/// Most failed runs of `n` that the quantile of `m` still sizes (None: not even zero).
pub fn allowed_failures(m: &MarginSettings, n: usize) -> Option<usize> {
    let sizes = |f: usize| quantile_demand(m, (0..n).map(|k| (k >= f, 1.0))).is_some();
    (0..=n).take_while(|&f| sizes(f)).last()
}

/// Fly run `x` of the sized design `r`: its verification flight's mission with
/// the dispersions applied (as the Monte Carlo applies them), flown by
/// the same triggers, guidance and landing rule. Every dispersion at zero flies the
/// verification flight itself.
pub fn fly_dispersed(
    ctx: &RunContext,
    atmosphere: &AtmosphereConfig,
    r: &NominalDesign,
    map: Option<Arc<PropMap>>,
    x: &RunInputs,
) -> Result<MarginRun> {
    let failed = |reason: String| MarginRun {
        landed: false,
        reason,
        propellant_kg: f64::NAN,
    };
    // the same dispersed mission and true atmosphere as `absrp-sweep mc` flies
    let mission = dispersed_mission(r.mission, x)?;
    if !(mission.vehicle.mass_kg > 0.0) {
        return Ok(failed(format!(
            "dispersed entry mass {:.0} kg",
            mission.vehicle.mass_kg
        )));
    }
    let truth = run_atmosphere(atmosphere, x)?;
    let env = FlightEnv {
        atmosphere: Some(match &truth {
            Some(a) => a.as_ref(),
            None => ctx.setup.atmosphere,
        }),
        map,
        flow_model: ctx.setup.flow_model.clone(),
        // the guidance plans on the run's model atmosphere, not the perturbed one
        guidance_atmosphere: Some(ctx.setup.atmosphere),
        navigation: x.navigation(),
    };
    match fly_mission(mission, r.architecture, r.of, ctx.setup.landing, &env) {
        Ok(f) => Ok(MarginRun {
            landed: f.landed,
            reason: if f.landed { String::new() } else { f.reason },
            propellant_kg: if f.landed { f.fuel_kg } else { f64::NAN },
        }),
        Err(e) => Ok(failed(e.to_string())),
    }
}

/// The dispersed runs a sample flies: runs 0..`runs` drawn from stream k of `seed`.
#[derive(Debug, Clone, Copy)]
pub struct Draws<'a> {
    pub dispersions: &'a Dispersions,
    pub seed: u64,
    pub runs: usize,
    /// Stop after the first [`EARLY_STOP_CHUNK`] runs that hold more failures than this
    /// (None: every run is flown).
    pub max_failures: Option<usize>,
}

/// The undispersed run of `r` and the runs of `draws` (in parallel; run k from stream k, so
/// the result does not depend on the threads).
pub fn fly_set(
    ctx: &RunContext,
    atmosphere: &AtmosphereConfig,
    r: &NominalDesign,
    map: Option<Arc<PropMap>>,
    draws: &Draws,
) -> Result<(MarginRun, Vec<MarginRun>)> {
    let undispersed = fly_dispersed(ctx, atmosphere, r, map.clone(), &RunInputs::undispersed())?;
    let n = draws.runs;
    let chunk = if draws.max_failures.is_some() {
        EARLY_STOP_CHUNK
    } else {
        n.max(1)
    };
    let mut runs: Vec<MarginRun> = Vec::with_capacity(n);
    while runs.len() < n {
        let (a, b) = (runs.len(), (runs.len() + chunk).min(n));
        let more: Vec<MarginRun> = (a..b)
            .into_par_iter()
            .map(|k| {
                let x = sample_inputs(draws.dispersions, draws.seed, k);
                fly_dispersed(ctx, atmosphere, r, map.clone(), &x)
            })
            .collect::<Result<_>>()?;
        runs.extend(more);
        let failed = runs.iter().filter(|r| !r.landed).count();
        if draws.max_failures.is_some_and(|f| failed > f) {
            break;
        }
    }
    Ok((undispersed, runs))
}

/// Size the feasible design `r` for `m.landing_probability` by `m.runs` dispersed flights
/// (in parallel; run k draws its inputs from stream k of `m.seed`, so the result does not
/// depend on the threads).
pub fn size_with_margin(
    ctx: &RunContext,
    atmosphere: &AtmosphereConfig,
    r: &NominalDesign,
    map: Option<Arc<PropMap>>,
    m: &MarginSettings,
) -> Result<MarginResult> {
    let ev = r.evaluation;
    let max_failures = if m.stop_early {
        allowed_failures(m, m.runs)
    } else {
        None
    };
    let draws = Draws {
        dispersions: &m.dispersions,
        seed: m.seed,
        runs: m.runs,
        max_failures,
    };
    let (undispersed, runs) = fly_set(ctx, atmosphere, r, map, &draws)?;
    let stopped_early = runs.len() < m.runs;
    let landed = runs.iter().filter(|r| r.landed).count();
    let demand = runs.iter().map(|r| (r.landed, r.propellant_kg));
    // a sample stopped early has already failed more runs than the probability allows
    let need = if stopped_early {
        None
    } else {
        quantile_demand(m, demand)
    };
    let mut reasons: Vec<&str> = runs
        .iter()
        .filter(|r| !r.landed)
        .map(|r| r.reason.as_str())
        .collect();
    reasons.sort_unstable();
    let failure = reasons
        .chunk_by(|a, b| a == b)
        .max_by_key(|c| c.len())
        .map_or(String::new(), |c| c[0].to_string());
    let mass = match need {
        Some(kg) => {
            // the propellant the nominal flight carries stays its own part; what the landing
            // probability needs beyond what the verification flight burns is the reserve
            // (none when the quantile is below it)
            let vehicle = FlownVehicle {
                reserve_kg: (kg - r.verified_propellant_kg).max(0.0),
                ..ev.vehicle.clone()
            };
            Some(size(&vehicle, &ctx.setup.params)?)
        }
        None => None,
    };
    let payload_fraction = match &mass {
        Some(m) if m.feasible => m.payload_fraction,
        _ => f64::NEG_INFINITY,
    };
    Ok(MarginResult {
        runs: runs.len(),
        stopped_early,
        landed,
        landing_probability: landed as f64 / runs.len() as f64,
        landing_probability_ci95: wilson_interval(landed, runs.len(), Z95),
        target_probability: m.landing_probability,
        confidence: m.confidence,
        undispersed,
        nominal_propellant_kg: ev.propellant_kg,
        nominal_payload_fraction: r.payload_fraction,
        propellant_kg: need,
        mass,
        payload_fraction,
        failure,
        mass_iterations: 1,
        reserve_flown_kg: 0.0,
        candidates: vec![],
        verification: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn settings(p: f64, runs: usize, confidence: Option<f64>) -> MarginSettings {
        let c = confidence.map_or(String::new(), |c| format!("confidence = {c}\n"));
        toml::from_str(&format!(
            "landing_probability = {p}\nruns = {runs}\n{c}[dispersions]\n"
        ))
        .unwrap()
    }

    /// The failures a sample may hold and still be sized, checked by hand: the type-7 99 %
    /// point of 200 runs interpolates between the 198th and 199th demand (both must be
    /// finite), of 500 between the 495th and 496th; the 95 % upper bound of the 99 % quantile
    /// of 500 runs is the 499th demand, of 299 the maximum (Wilks).
    #[test]
    fn allowed_failures_match_the_order_statistics() {
        assert_eq!(allowed_failures(&settings(0.99, 200, None), 200), Some(1));
        assert_eq!(allowed_failures(&settings(0.99, 500, None), 500), Some(4));
        assert_eq!(allowed_failures(&settings(0.9, 10, None), 10), Some(0));
        assert_eq!(
            allowed_failures(&settings(0.99, 500, Some(0.95)), 500),
            Some(1)
        );
        assert_eq!(
            allowed_failures(&settings(0.99, 299, Some(0.95)), 299),
            Some(0)
        );
        // too few runs to bound the quantile at that confidence: none sizes
        assert_eq!(
            allowed_failures(&settings(0.99, 200, Some(0.95)), 200),
            None
        );
    }

    proptest! {
        /// A sample is sized exactly when it holds no more failures than allowed: stopping
        /// once a prefix exceeds that count never changes the decision of the whole sample.
        #[test]
        fn stopping_early_keeps_the_whole_sample_decision(
            landed in proptest::collection::vec(proptest::bool::weighted(0.97), 10..400),
            p in 0.8f64..0.995,
            conf in proptest::option::of(0.5f64..0.99),
        ) {
            let n = landed.len();
            let m = settings(p, n, conf);
            let demand = landed.iter().enumerate().map(|(k, &l)| (l, 100.0 + k as f64));
            let sized = quantile_demand(&m, demand).is_some();
            let failed = landed.iter().filter(|l| !**l).count();
            let allowed = allowed_failures(&m, n);
            prop_assert_eq!(sized, allowed.is_some_and(|a| failed <= a));
        }
    }
}
