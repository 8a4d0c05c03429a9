//! Sizing to a landing probability (`[robust]`, alias `[margins]`): choose among a case's
//! closed designs the one with the best payload at the landing probability, size its
//! reserve on the vehicle that carries it, and verify it with fresh draws.
//!
//! 1. **Candidates.** The design run closes its nominal optimum and, with
//!    `candidates > 1`, designs that stage earlier along the same entry
//!    ([`crate::run::run_design_candidates`]): the staging instant is the design variable
//!    the dispersions punish (a late staging leaves the descent and the landing too little
//!    altitude). Each is sized by [`size_with_margin`](crate::margins::size_with_margin) on the *same* draws (run k of every
//!    candidate uses stream k of `seed`: common random numbers, so the comparison is not
//!    noise). The best margined payload wins; ties go to the nominal one.
//!    With `path_floors_m`, the case is designed again above each entry path floor (its
//!    GA and design loop as with `[vehicle] min_entry_altitude_m`) and those designs join
//!    the comparison: the entry profile becomes a design variable of the sizing.
//! 2. **Mass iterations.** The reserve makes the vehicle heavier, and a heavier vehicle burns
//!    more: the reserve x must satisfy x = g(x), g being the reserve sized on a vehicle with
//!    x aboard. With `mass_iterations = n`, the chosen design is sized again up to n − 1
//!    times (until g(x) − x is under 1 kg): first with x_1 = g(0) aboard, then with
//!    x + (g(x) − x)/(1 − s), s being the undispersed flight's extra burn per kg aboard
//!    (measured, not assumed), each on `sizing_runs`
//!    draws of the same seed (a larger sample than the screening's: the 99 % quantile of 200
//!    runs sizes a vehicle that lands 97 % of fresh runs, measured on Rocket-Only blunt).
//!    When the best candidate's reserve cannot be sized on that larger sample (fewer than
//!    the probability land at all), the next best that could be sized on the screening draws
//!    is sized instead, and so on; the candidates list says which fell short
//!    (`failed_sizing`).
//! 3. **Verification.** `verify_runs` fresh runs (seed `verify_seed`) fly the sized vehicle
//!    (the verification flight with the reserve aboard); a run lands only if it lands and burns no more than the propellant
//!    aboard (the verification flight's burn + the reserve, i.e. the quantile sized for; the
//!    10 % propellant margin is not spent). The success
//!    fraction and its one-sided 95 % Clopper–Pearson lower bound are reported.

use crate::context::RunContext;
use crate::design::Case;
use crate::error::{Result, SizingError};
use crate::margins::{fly_set, size_with_margin, Draws, MarginResult, MarginRun, MarginSettings};
use crate::run::{run_design_candidates, Alternatives, DesignResult};
use absrp_propmap::PropMap;
use absrp_traj::mission::AtmosphereConfig;
use absrp_traj::montecarlo::stats::clopper_pearson_lower;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

/// One design a sizing to a landing probability compared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// The entry path floor its design was searched with, m (0: none).
    #[serde(default)]
    pub path_floor_m: f64,
    /// Staging Mach number (the flown trigger) and the altitude it staged at on its
    /// verification flight, m.
    pub staging_mach: f64,
    pub staging_altitude_m: f64,
    pub nominal_payload_fraction: f64,
    pub landed: usize,
    /// Runs flown: fewer than the screening's when it stopped early (more failures than the
    /// probability allows, `stop_early`).
    pub runs: usize,
    #[serde(default)]
    pub stopped_early: bool,
    /// Payload fraction with its Monte Carlo reserve (−∞ when it cannot be sized).
    pub payload_fraction: f64,
    pub chosen: bool,
    /// Best on the screening draws but not sizable on the larger `sizing_runs` sample with
    /// its reserve aboard: the next candidate was sized instead.
    #[serde(default)]
    pub failed_sizing: bool,
}

/// The fresh Monte Carlo of the sized vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verification {
    pub runs: usize,
    pub seed: u64,
    /// Entry mass flown: the verification flight's plus the reserve, kg.
    pub entry_mass_kg: f64,
    /// Propellant aboard a run may burn (the verification flight's burn + the reserve), kg.
    pub usable_propellant_kg: f64,
    /// Runs that landed on the propellant aboard.
    pub landed: usize,
    pub landing_probability: f64,
    /// One-sided 95 % Clopper–Pearson lower bound of the landing probability.
    pub landing_probability_lower95: f64,
    /// The undispersed run of the sized vehicle.
    pub undispersed: MarginRun,
    /// Failures by cause (the reason's words; "propellant exhausted" for a landing that
    /// burned more than aboard), most common first.
    pub failures: Vec<(String, usize)>,
}

/// Run one case sized to `m.landing_probability`: see the module docs. Returns the design
/// run's own result unchanged when it does not close feasibly.
pub fn run_robust(
    ctx: &RunContext,
    atmosphere: &AtmosphereConfig,
    index: usize,
    case: &Case,
    map: Option<Arc<PropMap>>,
    m: &MarginSettings,
) -> Result<DesignResult> {
    let alternatives = Alternatives {
        count: m.candidates - 1,
        step_s: m.staging_step_s,
    };
    let own_floor = ctx.setup.min_entry_altitude_m;
    let mut candidates: Vec<(f64, DesignResult)> =
        run_design_candidates(ctx, index, case, map.clone(), alternatives)?
            .into_iter()
            .map(|r| (own_floor, r))
            .collect();
    // the same case designed again above each entry path floor
    for &floor in m.path_floors_m.iter().filter(|&&h| h != own_floor) {
        let mut floored = ctx.clone();
        floored.setup.min_entry_altitude_m = floor;
        let designs = run_design_candidates(&floored, index, case, map.clone(), alternatives)?;
        candidates.extend(
            designs
                .into_iter()
                .filter(|r| r.feasible)
                .map(|r| (floor, r)),
        );
    }
    if !candidates.iter().any(|(_, r)| r.feasible) {
        return candidates
            .into_iter()
            .next()
            .map(|(_, r)| r)
            .ok_or_else(no_mission(index));
    }
    candidates.retain(|(_, r)| r.feasible);
    // every candidate on the same draws
    let mut sized: Vec<(f64, DesignResult, MarginResult)> = Vec::with_capacity(candidates.len());
    for (floor, r) in candidates {
        let margin = size_with_margin(ctx, atmosphere, &nominal(&r)?, map.clone(), m)?;
        sized.push((floor, r, margin));
    }
    // best payload at the probability first (ties: the earlier, i.e. nominal, candidate)
    let mut order: Vec<usize> = (0..sized.len()).collect();
    order.sort_by(|&a, &b| {
        sized[b]
            .2
            .payload_fraction
            .total_cmp(&sized[a].2.payload_fraction)
            .then(a.cmp(&b))
    });
    let mut summary: Vec<Candidate> = sized
        .iter()
        .map(|(floor, r, mr)| Candidate {
            path_floor_m: *floor,
            staging_mach: r.staging_mach,
            staging_altitude_m: r.staging.as_ref().map_or(f64::NAN, |s| s.altitude_m),
            nominal_payload_fraction: r.payload_fraction,
            landed: mr.landed,
            runs: mr.runs,
            stopped_early: mr.stopped_early,
            payload_fraction: mr.payload_fraction,
            chosen: false,
            failed_sizing: false,
        })
        .collect();
    // size the best; when its reserve cannot be sized on the larger sample, the next one
    // that could be sized on the screening draws
    let (best, mut margin, failed) = first_sizable(
        &order,
        |k| sized[k].2.payload_fraction.is_finite(),
        |k| {
            let margin = size_reserve(ctx, atmosphere, &sized[k].1, sized[k].2.clone(), &map, m)?;
            let ok = margin.mass.as_ref().is_some_and(|x| x.feasible);
            Ok((margin, ok))
        },
    )?
    .ok_or_else(no_mission(index))?;
    for k in failed {
        summary[k].failed_sizing = true;
    }
    summary[best].chosen = true;
    let (_, mut r, _) = sized.swap_remove(best);
    margin.candidates = summary;
    // a design that cannot be sized (or does not close with its reserve) is not verified
    if m.verify_runs > 0 && margin.mass.as_ref().is_some_and(|x| x.feasible) {
        margin.verification = Some(verify_sized(ctx, atmosphere, &r, &margin, map, m)?);
    }
    apply_margin(&mut r, margin);
    Ok(r)
}

/// The first candidate of `order` that `size` sizes (its `bool`), trying beyond the first
/// only those `screened` (sizable on the screening draws). Returns it, its sizing and the
/// candidates that fell short before it; when none is sized, the first with its sizing (and
/// the others that fell short). None for an empty `order`.
#[allow(clippy::type_complexity)]
fn first_sizable<T>(
    order: &[usize],
    screened: impl Fn(usize) -> bool,
    mut size: impl FnMut(usize) -> Result<(T, bool)>,
) -> Result<Option<(usize, T, Vec<usize>)>> {
    let mut first: Option<(usize, T)> = None;
    let mut failed = Vec::new();
    for (rank, &k) in order.iter().enumerate() {
        if rank > 0 && !screened(k) {
            break;
        }
        let (t, ok) = size(k)?;
        if ok {
            return Ok(Some((k, t, failed)));
        }
        failed.push(k);
        if first.is_none() {
            first = Some((k, t));
        }
    }
    Ok(first.map(|(k, t)| {
        failed.retain(|&f| f != k);
        (k, t, failed)
    }))
}

/// Step 2 of the module docs: the reserve sized on the vehicle that carries it, starting from
/// the screening's `margin` of design `r`.
fn size_reserve(
    ctx: &RunContext,
    atmosphere: &AtmosphereConfig,
    r: &DesignResult,
    mut margin: MarginResult,
    map: &Option<Arc<PropMap>>,
    m: &MarginSettings,
) -> Result<MarginResult> {
    let resize = MarginSettings {
        runs: m.sizing_runs.unwrap_or(m.runs),
        ..m.clone()
    };
    // the vehicle flown is the verification flight with the reserve aboard: x_0 = 0, then
    // x_1 = g(0) and Newton-like steps x + (g(x) − x)/(1 − s) towards the fixed point
    // x = g(x), s being the undispersed flight's extra burn per kg aboard
    let mut flown_reserve = 0.0;
    for _ in 1..m.mass_iterations {
        let Some(mass) = margin.mass.as_ref().filter(|x| x.feasible) else {
            break;
        };
        let gap = mass.reserve_kg - flown_reserve;
        if gap.abs() < 1.0 {
            break;
        }
        let s = if flown_reserve > 0.0 {
            let extra = margin.undispersed.propellant_kg - r.verified_propellant_kg;
            (extra / flown_reserve).clamp(0.0, MAX_BURN_PER_KG)
        } else {
            0.0
        };
        let next_reserve = (flown_reserve + gap / (1.0 - s)).max(0.0);
        let heavier = with_reserve(r, next_reserve)?;
        let mut nd = nominal(r)?;
        nd.mission = &heavier;
        let next = size_with_margin(ctx, atmosphere, &nd, map.clone(), &resize)?;
        flown_reserve = next_reserve;
        margin = MarginResult {
            mass_iterations: margin.mass_iterations + 1,
            reserve_flown_kg: flown_reserve,
            // the nominal sizing stays that of the verification flight
            nominal_propellant_kg: margin.nominal_propellant_kg,
            nominal_payload_fraction: margin.nominal_payload_fraction,
            ..next
        };
    }
    Ok(margin)
}

/// Most extra burn per kg of reserve aboard the fixed-point step trusts (a burn that grows
/// faster than this has no useful fixed point; measured 0.15–0.26 on the Table 10 rocket
/// designs).
const MAX_BURN_PER_KG: f64 = 0.9;

fn no_mission(index: usize) -> impl Fn() -> SizingError {
    move || SizingError::InvalidInput {
        field: "design",
        value: index as f64,
        expected: "a sized design with its verification flight".into(),
    }
}

/// The verification flight of `r` with `reserve_kg` more propellant aboard (its entry mass
/// that much higher; the triggers, bank profile and guidance unchanged).
fn with_reserve(r: &DesignResult, reserve_kg: f64) -> Result<absrp_traj::mission::MissionConfig> {
    let mut m = r.mission.clone().ok_or_else(no_mission(r.index))?;
    m.vehicle.mass_kg += reserve_kg;
    Ok(m)
}

fn nominal(r: &DesignResult) -> Result<crate::margins::NominalDesign<'_>> {
    r.nominal().ok_or_else(no_mission(r.index))
}

/// Fly `m.verify_runs` fresh dispersed runs of the design `r` sized by `margin`: see the
/// module docs.
pub fn verify_sized(
    ctx: &RunContext,
    atmosphere: &AtmosphereConfig,
    r: &DesignResult,
    margin: &MarginResult,
    map: Option<Arc<PropMap>>,
    m: &MarginSettings,
) -> Result<Verification> {
    let Some(mass) = margin.mass.as_ref() else {
        return Err(SizingError::InvalidInput {
            field: "margins.landing_probability",
            value: m.landing_probability,
            expected: "a design that can be sized for it before it is verified".into(),
        });
    };
    let sized = with_reserve(r, mass.reserve_kg)?;
    let mut nd = nominal(r)?;
    nd.mission = &sized;
    // the quantile sized for: the verification flight's burn plus the reserve (the mass
    // model's propellant differs from that burn by the closed loop's residual, < 1 kg)
    let usable = r.verified_propellant_kg + mass.reserve_kg;
    let seed = m.verify_seed();
    let draws = Draws {
        dispersions: &m.dispersions,
        seed,
        runs: m.verify_runs,
        max_failures: None,
    };
    let (undispersed, runs) = fly_set(ctx, atmosphere, &nd, map, &draws)?;
    let mut causes: BTreeMap<String, usize> = BTreeMap::new();
    let mut landed = 0;
    for run in &runs {
        match run_cause(run, usable) {
            None => landed += 1,
            Some(c) => *causes.entry(c).or_default() += 1,
        }
    }
    let mut failures: Vec<(String, usize)> = causes.into_iter().collect();
    failures.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    Ok(Verification {
        runs: m.verify_runs,
        seed,
        entry_mass_kg: sized.vehicle.mass_kg,
        usable_propellant_kg: usable,
        landed,
        landing_probability: landed as f64 / m.verify_runs as f64,
        landing_probability_lower95: clopper_pearson_lower(landed, m.verify_runs, 0.95),
        undispersed,
        failures,
    })
}

/// Why a verification run did not land on `usable` kg of propellant (None: it did).
pub fn run_cause(run: &MarginRun, usable_kg: f64) -> Option<String> {
    if run.landed {
        return (run.propellant_kg > usable_kg).then(|| "propellant exhausted".to_string());
    }
    // group by the reason's words, not its numbers
    let words: Vec<&str> = run
        .reason
        .split_whitespace()
        .filter(|w| !w.chars().any(|c| c.is_ascii_digit()))
        .collect();
    Some(if words.is_empty() {
        "failed".into()
    } else {
        words.join(" ")
    })
}

/// The design sized with its margin: payload fraction, mass and feasibility are the
/// margined ones (the nominal ones stay in the margin result).
pub fn apply_margin(r: &mut DesignResult, m: MarginResult) {
    r.payload_fraction = m.payload_fraction;
    match m.mass {
        Some(mass) if mass.feasible => r.mass = Some(mass),
        Some(mass) => {
            r.mass = Some(mass);
            r.feasible = false;
            r.reason = "negative payload with the Monte Carlo propellant margin".into();
        }
        None => {
            r.feasible = false;
            r.reason = format!(
                "{} of {} dispersed runs land{}, below the {:.1} % sized for; most common \
                 failure: {}",
                m.landed,
                m.runs,
                if m.stopped_early {
                    " (stopped early)"
                } else {
                    ""
                },
                100.0 * m.target_probability,
                m.failure
            );
        }
    }
    r.margin = Some(m);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(landed: bool, kg: f64, reason: &str) -> MarginRun {
        MarginRun {
            landed,
            reason: reason.into(),
            propellant_kg: kg,
        }
    }

    #[test]
    fn the_next_candidate_is_sized_when_the_best_falls_short() {
        // candidates 2, 0, 1, 3 best first; 3 was not sizable on the screening draws
        let order = [2, 0, 1, 3];
        let screened = |k: usize| k != 3;
        let mut tried = Vec::new();
        let (k, t, failed) = first_sizable(&order, screened, |k| {
            tried.push(k);
            Ok((10 * k, k == 1))
        })
        .unwrap()
        .unwrap();
        assert_eq!((k, t, failed), (1, 10, vec![2, 0]));
        assert_eq!(tried, [2, 0, 1]);
        // none sizes: the best is reported with the others that fell short, and candidates
        // the screening could not size are never flown
        let mut tried = Vec::new();
        let (k, _, failed) = first_sizable(&order, screened, |k| {
            tried.push(k);
            Ok(((), false))
        })
        .unwrap()
        .unwrap();
        assert_eq!((k, failed), (2, vec![0, 1]));
        assert_eq!(tried, [2, 0, 1]);
        // the best is always sized, even when the screening could not size it
        let (k, _, failed) = first_sizable(&[3, 1], |_| false, |_| Ok(((), false)))
            .unwrap()
            .unwrap();
        assert_eq!((k, failed), (3, vec![]));
        assert!(first_sizable(&[], |_| true, |_| Ok(((), true)))
            .unwrap()
            .is_none());
    }

    #[test]
    fn a_landing_beyond_the_propellant_aboard_is_a_failure() {
        assert_eq!(run_cause(&run(true, 999.0, ""), 1000.0), None);
        assert_eq!(
            run_cause(&run(true, 1000.5, ""), 1000.0).as_deref(),
            Some("propellant exhausted")
        );
        // causes group by words, not numbers
        assert_eq!(
            run_cause(&run(false, f64::NAN, "touchdown 3.2 m/s too fast"), 1e9),
            run_cause(&run(false, f64::NAN, "touchdown 7.9 m/s too fast"), 1e9)
        );
    }
}
