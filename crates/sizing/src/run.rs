//! One design run (thesis §3.3.2, §3.3.4.5): the design's supersonic staging map, the
//! hypersonic bank GA reading it, verification by flying the best GA points, the refinement of
//! the staging instant along the chosen entry and, with the flown landing, the guided landing
//! flown to touchdown and the design re-sized with it.

use crate::design::{AeroshellKind, Architecture, Design};
use crate::error::Result;
use crate::evaluate::{evaluate_flown, Evaluation, LandingModel, Setup, Staging};
use crate::hypersonic::{fly_entry, optimise, EntryState, GaSettings};
use crate::landing::{resize, verify_landing, LandingVerification};
use crate::mass::MassBreakdown;
use crate::staging::{StagingGrid, StagingMap};
use crate::sweep::{Case, VERIFY_ATTEMPTS, VERIFY_PER_MEMBER};
use absrp_propmap::PropMap;
use absrp_traj::sim::{Sample, Trajectory};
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
    /// Mass the chosen entry was flown with (the GA point's estimate), kg.
    pub entry_flight_mass_kg: f64,
    /// Entry + powered descent of the verified design (kept only for the best designs).
    #[serde(skip)]
    pub trajectory: Option<Trajectory>,
}

/// Everything a design run needs besides the design.
pub struct RunContext<'a> {
    pub setup: Setup<'a>,
    pub grid: StagingGrid,
    pub entry: EntryState,
    pub ga: GaSettings,
    /// The compressor-power constraint of the flown design.
    pub compressor: crate::compressor::CompressorConstraint,
}

/// Run one design (staging map + GA + verification), see the module docs.
pub fn run_design(
    ctx: &RunContext,
    index: usize,
    case: &Case,
    map: Option<Arc<PropMap>>,
) -> Result<DesignResult> {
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
    let rockets = match arch {
        Architecture::AbsrpOnly => vec![],
        Architecture::RocketImpulsive => vec![d.impulsive_thrust_n],
        Architecture::RocketOnly => vec![d.descent_thrust_n, d.impulsive_thrust_n],
    };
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
        trajectory: None,
    };
    if sm.feasible_states == 0 {
        res.reason = format!(
            "no feasible staging state ({} of {}); most common: {}",
            0,
            sm.grid.len(),
            most_common(&sm.reasons)
        );
        return Ok(res);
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
                if first_failure.is_none() {
                    first_failure = Some((ev.reason.clone(), ev));
                }
                continue;
            }
            if best
                .as_ref()
                .is_none_or(|b| ev.mass.payload_fraction > b.0.ev.mass.payload_fraction)
            {
                let p = FlownPoint {
                    ev,
                    powered,
                    staging: st,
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
    let mut best: Option<FlownPoint> = best.map(|(p, _)| p);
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
            if first_failure.is_none() {
                first_failure = Some((ev.reason.clone(), ev));
            }
            return Ok(());
        }
        if best
            .as_ref()
            .is_none_or(|b| ev.mass.payload_fraction > b.ev.mass.payload_fraction)
        {
            let (staging, t_s, mach) = states[k];
            *best = Some(FlownPoint {
                ev,
                powered: tr,
                staging,
                t_s,
                mach,
            });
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
    if let Some(FlownPoint {
        mut ev,
        mut powered,
        staging: st,
        t_s,
        mach,
    }) = best
    {
        if ctx.setup.landing == LandingModel::Flown {
            let v = verify_landing(&ctx.setup, arch, kind, d, map.clone(), &ev, &powered)?;
            ev = resize(&ctx.setup, &ev, &v)?;
            if let Some(l) = &v.trajectory {
                // the powered descent up to the flown ignition, then the landing
                let t_ign = l.samples.first().map_or(f64::INFINITY, |s| s.t_s);
                powered.samples.retain(|s| s.t_s < t_ign);
                let phase = powered.samples.last().map_or(0, |s| s.phase) + 1;
                powered
                    .samples
                    .extend(l.samples.iter().map(|s| Sample { phase, ..*s }));
                powered.events.extend(l.events.iter().cloned());
                powered.final_state = l.final_state;
                powered.final_time_s = l.final_time_s;
            }
            res.landing = Some(v);
            if !ev.feasible {
                res.reason = ev.reason.clone();
                res.mass = Some(ev.mass);
                res.staging = Some(st);
                res.staging_mach = mach;
                res.evaluation = Some(ev);
                res.trajectory = Some(join(entry, t_s, powered));
                return Ok(res);
            }
        }
        let trajectory = join(entry, t_s, powered);
        res.compressor = crate::compressor::worst(&trajectory, ctx.compressor.model);
        res.feasible = true;
        if let Some(why) = ctx.compressor.violation(res.compressor.as_ref()) {
            res.feasible = false;
            res.reason = why;
        }
        res.payload_fraction = ev.mass.payload_fraction;
        res.mass = Some(ev.mass);
        res.staging = Some(st);
        res.staging_mach = mach;
        res.impulsive_mach = ev.landing_start_mach;
        res.bank_deg = bank.to_vec();
        res.trajectory = Some(trajectory);
        res.evaluation = Some(ev);
        return Ok(res);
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
    Ok(res)
}

/// A staging point flown to touchdown: evaluation, powered trajectory, state, time, Mach.
struct FlownPoint {
    ev: Evaluation,
    powered: Trajectory,
    staging: Staging,
    t_s: f64,
    mach: f64,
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

/// The entry up to the staging time followed by the powered flight (phases renumbered: 0 is
/// the entry).
fn join(entry: Trajectory, t_stage: f64, powered: Trajectory) -> Trajectory {
    let mut tr = entry;
    tr.samples.retain(|s| s.t_s <= t_stage + 1e-9);
    tr.events.retain(|e| e.t_s <= t_stage + 1e-9);
    let shift = |s: &Sample| {
        let mut s = *s;
        s.t_s += t_stage;
        s.phase += 1;
        s
    };
    tr.samples.extend(powered.samples.iter().map(shift));
    tr.events.extend(powered.events.into_iter().map(|mut e| {
        e.t_s += t_stage;
        e.phase += 1;
        e
    }));
    tr.final_state = powered.final_state;
    tr.final_time_s = powered.final_time_s + t_stage;
    tr.steps += powered.steps;
    tr.rejected += powered.rejected;
    tr
}
