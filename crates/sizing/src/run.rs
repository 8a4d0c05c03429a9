//! One design run (thesis §3.3.2, §3.3.4.5): the design's supersonic staging map, the
//! hypersonic bank GA reading it, verification by flying the best GA points, the refinement of
//! the staging instant along the chosen entry and, with the flown landing, the guided landing
//! flown to touchdown and the design re-sized with it.

use crate::closure::{close, evaluate_closure, landing_report, Closure, DesignCase, FlightPlan};
use crate::design::Case;
use crate::design::{AeroshellKind, Architecture, Design};
use crate::error::Result;
use crate::evaluate::landing::{resize, verify_landing, LandingVerification};
use crate::evaluate::{evaluate_flown, Evaluation, LandingModel, Staging};
use crate::hypersonic::{fly_entry, optimise};
use crate::mass::MassBreakdown;
use crate::staging::{StagingGrid, StagingMap};

/// Staging points flown at most when verifying a design (the best points of the best GA
/// members of the last generation, [`VERIFY_PER_MEMBER`] each).
pub const VERIFY_ATTEMPTS: usize = 24;
/// Staging points tried per GA member: its best and the next-best along its entry.
pub const VERIFY_PER_MEMBER: usize = 8;
use absrp_propmap::PropMap;
use absrp_traj::sim::Trajectory;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Result of one design run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DesignResult {
    pub index: usize,
    pub architecture: Architecture,
    pub aeroshell: AeroshellKind,
    pub label: String,
    pub design: Design,
    pub feasible: bool,
    pub reason: String,
    /// Payload fraction of the verified (flown) design; −∞ when no staging point closed.
    pub payload_fraction: f64,
    pub mass: Option<MassBreakdown>,
    pub evaluation: Option<Evaluation>,
    pub staging: Option<Staging>,
    pub staging_mach: f64,
    pub impulsive_mach: f64,
    pub bank_deg: Vec<f64>,
    pub staging_feasible_states: usize,
    pub staging_states: usize,
    pub ga_evaluations: usize,
    pub ga_history: Vec<f64>,
    /// The GA's own (map-interpolated) estimate of the payload fraction.
    pub ga_payload_fraction: f64,
    pub verification_attempts: usize,
    /// Flights of the staging-instant refinement along the chosen entry.
    pub refinement_flights: usize,
    /// The verifying flown landing (flown landing model).
    pub landing: Option<LandingVerification>,
    /// The worst compressor state of the flown design (§4.8; None without an ABSRP engine).
    pub compressor: Option<crate::compressor::CompressorWorst>,
    /// Sized for a landing probability by Monte Carlo (`[margins]`); then `payload_fraction`,
    /// `mass` and `feasible` are the margined ones.
    pub margin: Option<crate::margins::MarginResult>,
    /// Entry mass of the verification flight (the design's entry mass), kg.
    pub entry_flight_mass_kg: f64,
    /// The verification flight (entry interface to touchdown at the design's own mass) landed
    /// within the touchdown limits (flown landing), or its impulsive burn is feasible (the
    /// thesis's models), and the design loop converged.
    pub verified: bool,
    /// Touchdown speed of the verification flight, m/s (NaN for the thesis's models).
    pub verified_touchdown_m_s: f64,
    /// Carried propellant the verification flight burned, kg.
    pub verified_propellant_kg: f64,
    /// Flights of the closed design loop and its last entry-mass change, kg.
    pub closure_iterations: usize,
    pub closure_residual_kg: f64,
    /// The verification flight as an `absrp-sweep fly` config.
    pub mission: Option<absrp_traj::mission::MissionConfig>,
    /// Entry + powered descent of the verified design (kept only for the best designs).
    #[serde(skip)]
    pub trajectory: Option<Trajectory>,
}

pub use crate::context::RunContext;

impl DesignResult {
    /// The design as a Monte Carlo disperses it (None before it is sized and verified).
    pub fn nominal(&self) -> Option<crate::margins::NominalDesign<'_>> {
        Some(crate::margins::NominalDesign {
            index: self.index,
            architecture: self.architecture,
            of: self.design.of,
            mission: self.mission.as_ref()?,
            evaluation: self.evaluation.as_ref()?,
            verified_propellant_kg: self.verified_propellant_kg,
            payload_fraction: self.payload_fraction,
        })
    }
}

/// Run one design (staging map + GA + verification), see the module docs.
pub fn run_design(
    ctx: &RunContext,
    index: usize,
    case: &Case,
    map: Option<Arc<PropMap>>,
) -> Result<DesignResult> {
    let mut v = run_design_candidates(ctx, index, case, map, Alternatives::NONE)?;
    Ok(v.swap_remove(0))
}

/// [`run_design`] and, when it closes feasibly, up to `alternatives` more closed designs of the
/// same case that stage earlier along the same entry (see `earlier_stagings`): the
/// candidates a sizing to a landing probability chooses from ([`crate::margins`]). The first
/// element is always [`run_design`]'s result.
pub fn run_design_candidates(
    ctx: &RunContext,
    index: usize,
    case: &Case,
    map: Option<Arc<PropMap>>,
    alternatives: Alternatives,
) -> Result<Vec<DesignResult>> {
    let (arch, kind, d) = (case.architecture, case.aeroshell, &case.design);
    let sm = StagingMap::build(
        &ctx.setup,
        arch,
        kind,
        d,
        map.clone(),
        ctx.grid.clone(),
        ctx.entry.heading_rad,
    )?;
    let rockets = d.rocket_thrusts_n(arch);
    let mut res = DesignResult {
        index,
        architecture: arch,
        aeroshell: kind,
        label: case.label.clone(),
        design: *d,
        feasible: false,
        reason: String::new(),
        payload_fraction: f64::NEG_INFINITY,
        mass: None,
        evaluation: None,
        staging: None,
        staging_mach: f64::NAN,
        impulsive_mach: f64::NAN,
        bank_deg: vec![],
        staging_feasible_states: sm.feasible_states,
        staging_states: sm.grid.len(),
        ga_evaluations: 0,
        ga_history: vec![],
        ga_payload_fraction: f64::NEG_INFINITY,
        verification_attempts: 0,
        refinement_flights: 0,
        landing: None,
        compressor: None,
        margin: None,
        entry_flight_mass_kg: f64::NAN,
        verified: false,
        verified_touchdown_m_s: f64::NAN,
        verified_propellant_kg: f64::NAN,
        closure_iterations: 0,
        closure_residual_kg: f64::NAN,
        mission: None,
        trajectory: None,
    };
    if sm.feasible_states == 0 {
        res.reason = format!(
            "no feasible staging state ({} of {}); most common: {}",
            0,
            sm.grid.len(),
            most_common(&sm.reasons)
        );
        return Ok(vec![res]);
    }
    let ga = optimise(&ctx.setup, kind, &sm, &ctx.entry, &rockets, &ctx.ga)?;
    res.ga_evaluations = ga.evaluations;
    res.ga_history = ga.history.clone();
    res.ga_payload_fraction = ga.best.payload_fraction;
    let mut first_failure: Option<(String, Evaluation)> = None;
    let mut seen: Vec<&[f64]> = Vec::new();
    // best flown point and the bank profile of its entry
    let mut best: Option<(FlownPoint, &[f64])> = None;
    'members: for m in &ga.population {
        if m.staging.is_none() || seen.contains(&m.bank_deg.as_slice()) {
            continue;
        }
        seen.push(&m.bank_deg);
        let points = m
            .staging
            .map(|st| (st, m.staging_t_s, m.staging_mach))
            .into_iter()
            .chain(
                m.alternatives
                    .iter()
                    .map(|a| (a.staging, a.staging_t_s, a.staging_mach)),
            )
            .take(VERIFY_PER_MEMBER);
        for (st, t_s, mach) in points {
            if res.verification_attempts >= VERIFY_ATTEMPTS {
                break 'members;
            }
            res.verification_attempts += 1;
            let (ev, powered) = evaluate_flown(&ctx.setup, arch, kind, d, map.clone(), &st)?;
            if !ev.feasible {
                keep_failure(&mut first_failure, ev);
                continue;
            }
            if best
                .as_ref()
                .is_none_or(|b| ev.mass.payload_fraction > b.0.ev.mass.payload_fraction)
            {
                let p = FlownPoint {
                    ev,
                    powered,
                    t_s,
                    mach,
                };
                best = Some((p, &m.bank_deg));
            }
        }
    }
    // refine the staging instant along the chosen entry by flying (the map is coarse; the
    // flown optimum along the same bank profile can be elsewhere, and when no GA point closed
    // a neighbouring instant on the GA's best entry may)
    let (bank, m_entry): (&[f64], f64) = match &best {
        Some(b) => (b.1, b.0.ev.mass.entry_mass_kg),
        None => (
            &ga.best.bank_deg,
            ga.best
                .mass
                .map_or(ctx.setup.dry_mass_kg, |m| m.entry_mass_kg),
        ),
    };
    let entry = fly_entry(&ctx.setup, kind, &ctx.entry, bank, m_entry)?;
    res.entry_flight_mass_kg = m_entry;
    let states = staging_states(&entry, &ctx.grid);
    let ga_point = best.map(|(p, _)| p);
    let mut best: Option<FlownPoint> = None;
    // every closing point of the refinement, for the closed loop to fall back on
    let mut closing: Vec<FlownPoint> = Vec::new();
    let mut tried = vec![false; states.len()];
    let mut n = 0;
    let mut consider = |k: usize, best: &mut Option<FlownPoint>| -> Result<()> {
        if tried[k] {
            return Ok(());
        }
        tried[k] = true;
        n += 1;
        let (ev, tr) = evaluate_flown(&ctx.setup, arch, kind, d, map.clone(), &states[k].0)?;
        if !ev.feasible {
            keep_failure(&mut first_failure, ev);
            return Ok(());
        }
        let (_, t_s, mach) = states[k];
        let p = FlownPoint {
            ev,
            powered: tr,
            t_s,
            mach,
        };
        if best
            .as_ref()
            .is_none_or(|b| p.ev.mass.payload_fraction > b.ev.mass.payload_fraction)
        {
            if let Some(b) = best.replace(p) {
                closing.push(b);
            }
        } else {
            closing.push(p);
        }
        Ok(())
    };
    // coarse pass every REFINE_STRIDE samples, then a local pass around the best
    for k in (0..states.len()).step_by(REFINE_STRIDE) {
        consider(k, &mut best)?;
    }
    let centre = best
        .as_ref()
        .and_then(|b| states.iter().position(|x| x.1 == b.t_s));
    if let Some(c) = centre {
        for k in c.saturating_sub(REFINE_STRIDE)..(c + REFINE_STRIDE + 1).min(states.len()) {
            consider(k, &mut best)?;
        }
    }
    res.refinement_flights = n;
    // the points to close, best screened payload first (the GA's own point flew on an entry at
    // another mass; it stays a candidate when the refinement found nothing)
    let mut points: Vec<FlownPoint> = best.into_iter().collect();
    closing.sort_by(|a, b| {
        b.ev.mass
            .payload_fraction
            .total_cmp(&a.ev.mass.payload_fraction)
    });
    points.extend(closing);
    if points.is_empty() {
        points.extend(ga_point);
    }
    let mut closure_failure: Option<(String, Evaluation)> = None;
    let mut closed_at = None;
    for (k, p) in points.iter().enumerate().take(CLOSURE_CANDIDATES) {
        let attempt = close_point(ctx, case, map.clone(), bank, p)?;
        let Some((ev, closure, landing)) = attempt.closed else {
            if closure_failure.is_none() {
                closure_failure = Some((attempt.reason, p.ev.clone()));
            }
            continue;
        };
        match fill_closed(ctx, &mut res, bank, p, ev, closure, landing) {
            Filled::Feasible | Filled::VerifiedInfeasible => {
                closed_at = Some(k);
                break;
            }
            Filled::Failed(why, ev) => {
                // verified flights that do not close (e.g. a negative payload) are reported
                // as such; a failed landing tries the next point
                if closure_failure.is_none() {
                    closure_failure = Some((why, *ev));
                }
            }
        }
    }
    if let Some(k) = closed_at {
        let mut out = vec![res];
        if alternatives.count > 0 && out[0].feasible {
            let chosen = Chosen {
                points: &points,
                k,
                result: &out[0],
            };
            let more = earlier_stagings(ctx, case, map, bank, chosen, alternatives)?;
            out.extend(more);
        }
        return Ok(out);
    }
    if let Some((why, ev)) = closure_failure {
        res.reason = format!("not closed: {why}");
        if res.evaluation.is_none() {
            res.mass = Some(ev.mass);
            res.evaluation = Some(ev);
        }
        return Ok(vec![res]);
    }
    res.reason = match first_failure {
        Some((r, ev)) => {
            res.mass = Some(ev.mass);
            res.evaluation = Some(ev);
            format!("GA staging point does not close when flown: {r}")
        }
        None => format!(
            "no GA entry reaches a feasible staging state ({} of {} states feasible)",
            sm.feasible_states,
            sm.grid.len()
        ),
    };
    Ok(vec![res])
}

/// Keep the first failure of a design's screened points, unless a later one flew to the end
/// and failed only on its mass or its enforced subsystems while the kept one failed in flight:
/// that one says what the design costs, which a flight failure at another point does not.
fn keep_failure(kept: &mut Option<(String, Evaluation)>, ev: Evaluation) {
    let flown = |e: &Evaluation| {
        e.reason.starts_with(crate::evaluate::NEGATIVE_PAYLOAD)
            || crate::evaluate::subsystems_violation(e.subsystems.as_ref()).is_some()
    };
    if kept.as_ref().is_none_or(|(_, k)| !flown(k) && flown(&ev)) {
        *kept = Some((ev.reason.clone(), ev));
    }
}

/// A staging point flown to touchdown: evaluation, powered trajectory, state, time, Mach.
struct FlownPoint {
    ev: Evaluation,
    powered: Trajectory,
    t_s: f64,
    mach: f64,
}

/// Closing points tried per design (best screened payload first) before it is reported not
/// closed.
pub const CLOSURE_CANDIDATES: usize = 3;

/// What closing one screened point gave: the evaluation of its verification flight, the
/// closure and its landing report, or why it could not be closed.
struct Attempt {
    closed: Option<(Evaluation, Closure, Option<LandingVerification>)>,
    reason: String,
}

/// Close the design loop from one screened point (see [`crate::closure`]): the flown landing
/// first verified from the screened ignition (its ignition altitude becomes the trigger), then
/// the whole vehicle flown at one mass until it converges.
fn close_point(
    ctx: &RunContext,
    case: &Case,
    map: Option<Arc<PropMap>>,
    bank: &[f64],
    p: &FlownPoint,
) -> Result<Attempt> {
    let (arch, kind, d) = (case.architecture, case.aeroshell, &case.design);
    let (ignition_altitude_m, m0, search_landing) = if ctx.setup.landing == LandingModel::Flown {
        let v = verify_landing(&ctx.setup, arch, kind, d, map.clone(), &p.ev, &p.powered)?;
        if !v.landed {
            return Ok(Attempt {
                closed: None,
                reason: format!("flown landing failed: {}", v.reason),
            });
        }
        let ev = resize(&ctx.setup, &p.ev, &v)?;
        (v.start_altitude_m, ev.mass.entry_mass_kg, Some(v))
    } else {
        (
            p.ev.impulsive_start_altitude_m,
            p.ev.mass.entry_mass_kg,
            None,
        )
    };
    if !ignition_altitude_m.is_finite() {
        return Ok(Attempt {
            closed: None,
            reason: "the screened point has no landing start".into(),
        });
    }
    let plan = FlightPlan {
        bank_deg: bank.to_vec(),
        staging_mach: p.mach,
        staging_altitude_m: p.powered.samples.first().map_or(f64::NAN, |s| s.altitude_m),
        ignition_altitude_m,
    };
    let c = close(
        ctx,
        DesignCase {
            label: &case.label,
            arch,
            kind,
            design: d,
        },
        map.clone(),
        &plan,
        m0,
        p.ev.oxidizer_stored_kg,
    )?;
    let ev = evaluate_closure(ctx, arch, kind, d, map, &c, &p.ev)?;
    let landing = search_landing.and_then(|v| landing_report(&c, &v));
    Ok(Attempt {
        closed: Some((ev, c, landing)),
        reason: String::new(),
    })
}

/// How a closed design loop came out: feasible, verified but not closing (e.g. a negative
/// payload; reported as it is), or failed (the next point is tried).
enum Filled {
    Feasible,
    VerifiedInfeasible,
    Failed(String, Box<Evaluation>),
}

/// Write the closed design loop of point `p` into `res` (every field a closure sets).
fn fill_closed(
    ctx: &RunContext,
    res: &mut DesignResult,
    bank: &[f64],
    p: &FlownPoint,
    ev: Evaluation,
    closure: Closure,
    landing: Option<LandingVerification>,
) -> Filled {
    res.entry_flight_mass_kg = closure.entry_mass_kg;
    res.closure_iterations = closure.iterations;
    res.closure_residual_kg = closure.residual_kg;
    res.verified_propellant_kg = closure.flight.fuel_kg;
    res.verified_touchdown_m_s = ev.touchdown_speed_m_s;
    res.verified = closure.converged && closure.flight.landed;
    res.mission = Some(closure.flight.mission.clone());
    let tr = closure.flight.trajectory;
    if let Some((st, _)) = crate::closure::staging_of(&tr) {
        res.staging = Some(st);
    }
    res.staging_mach = p.mach;
    res.impulsive_mach = ev.landing_start_mach;
    res.bank_deg = bank.to_vec();
    res.landing = landing;
    res.compressor = crate::compressor::worst(&tr, ctx.compressor.model);
    res.mass = Some(ev.mass);
    res.trajectory = Some(tr);
    if !ev.feasible {
        let why = ev.reason.clone();
        if res.verified {
            res.reason = why;
            res.evaluation = Some(ev);
            return Filled::VerifiedInfeasible;
        }
        let kept = Box::new(ev.clone());
        res.evaluation = Some(ev);
        return Filled::Failed(why, kept);
    }
    res.feasible = true;
    res.reason.clear();
    if let Some(why) = ctx.compressor.violation(res.compressor.as_ref()) {
        res.feasible = false;
        res.reason = why;
    }
    res.payload_fraction = ev.mass.payload_fraction;
    res.evaluation = Some(ev);
    Filled::Feasible
}

/// Default spacing of the earlier staging instants a sizing to a landing probability
/// compares, s (the refinement's coarse stride on the 1 s entry log).
pub const EARLIER_STAGING_STEP_S: f64 = REFINE_STRIDE as f64;

/// The alternative designs [`run_design_candidates`] closes besides the chosen one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alternatives {
    /// How many (0: none).
    pub count: usize,
    /// Their spacing in staging time along the entry, s.
    pub step_s: f64,
}

impl Alternatives {
    pub const NONE: Alternatives = Alternatives {
        count: 0,
        step_s: EARLIER_STAGING_STEP_S,
    };
}

/// The design closed at the chosen staging point: the screened `points`, the index `k` of
/// the chosen one, and its closed design.
struct Chosen<'a> {
    points: &'a [FlownPoint],
    k: usize,
    result: &'a DesignResult,
}

/// Up to `alt.count` more closed, feasible designs staging earlier than the chosen point
/// `chosen.points[chosen.k]` (of `chosen.result`, its closed design) along the same entry: the latest screened
/// point at least `j × alt.step_s` before it for j = 1, 2, … (at most 4 × count tries), each
/// closed by the same design loop.
/// Staging earlier costs propellant on the nominal and buys time and altitude for the
/// descent and the landing under dispersions; which is worth more is for the Monte Carlo
/// to judge, with the same draws for every candidate.
fn earlier_stagings(
    ctx: &RunContext,
    case: &Case,
    map: Option<Arc<PropMap>>,
    bank: &[f64],
    chosen: Chosen,
    alt: Alternatives,
) -> Result<Vec<DesignResult>> {
    let Chosen {
        points,
        k,
        result: first,
    } = chosen;
    let t0 = points[k].t_s;
    let (n, step) = (alt.count, alt.step_s);
    let mut used = vec![k];
    let mut out = Vec::new();
    let mut j = 1;
    // the screened points by staging time, latest first
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[b].t_s.total_cmp(&points[a].t_s));
    while out.len() < n && j <= 4 * n {
        let target = t0 - j as f64 * step;
        j += 1;
        let Some(&i) = order
            .iter()
            .find(|&&i| points[i].t_s <= target + 1e-9 && !used.contains(&i))
        else {
            break;
        };
        used.push(i);
        let p = &points[i];
        let attempt = close_point(ctx, case, map.clone(), bank, p)?;
        let Some((ev, closure, landing)) = attempt.closed else {
            continue;
        };
        let mut r = first.clone();
        if let Filled::Feasible = fill_closed(ctx, &mut r, bank, p, ev, closure, landing) {
            if r.feasible {
                out.push(r);
            }
        }
    }
    Ok(out)
}

/// Sample stride of the coarse pass of the staging-instant refinement (entry log: 1 s).
pub const REFINE_STRIDE: usize = 4;

/// Staging states along an entry inside the staging grid's box: (state with the heat load
/// and peak dynamic pressure so far, time, Mach).
fn staging_states(entry: &Trajectory, grid: &StagingGrid) -> Vec<(Staging, f64, f64)> {
    let inside = |x: f64, ax: &[f64]| x >= ax[0] && x <= ax[ax.len() - 1];
    let mut q_max: f64 = 0.0;
    let mut out = Vec::new();
    for s in &entry.samples {
        q_max = q_max.max(s.dynamic_pressure_pa);
        let gamma = s.gamma_deg.to_radians();
        if inside(s.altitude_m, &grid.altitude_m)
            && inside(s.speed_m_s, &grid.speed_m_s)
            && inside(gamma, &grid.gamma_rad)
        {
            out.push((Staging::from_sample(s, q_max), s.t_s, s.mach));
        }
    }
    out
}

fn most_common(reasons: &[String]) -> String {
    let mut h: BTreeMap<String, usize> = BTreeMap::new();
    for r in reasons {
        // group by the reason's words, not its numbers
        let key: String = r
            .split_whitespace()
            .filter(|w| !w.chars().any(|c| c.is_ascii_digit()))
            .collect::<Vec<_>>()
            .join(" ");
        *h.entry(key).or_default() += 1;
    }
    h.into_iter()
        .max_by_key(|(_, n)| *n)
        .map(|(k, n)| format!("{k} ({n} states)"))
        .unwrap_or_default()
}
