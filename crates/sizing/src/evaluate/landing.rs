//! The flown landing in sizing (the default [`crate::evaluate::LandingModel::Flown`]).
//!
//! Screening (every evaluation: staging map, GA, entry-mass loop, oxidizer targeting): the
//! powered descent is flown to the ground or to rest, and the landing ignites at the latest
//! logged state from which a full-thrust burn against the velocity (a gravity turn, drag and
//! all, in the 3DOF simulation) stops the vehicle above the ground
//! ([`absrp_traj::landing::latest_ignition`]); its propellant is that burn's. A gravity turn
//! is one flyable landing, so this is an upper bound on the fuel-optimal landing from the same
//! ignition.
//!
//! Verification (the design a run reports): from the screened ignition and from states
//! 1, 2, 4, 8 and 16 s earlier, the fuel-optimal landing guidance ([`absrp_traj::guidance`]) is
//! solved and the ignition with the least total propellant (descent so far plus landing) is
//! flown closed loop to touchdown ([`absrp_traj::landing::fly_landing`]); if that landing fails
//! the next-best ignition is flown. The design is re-sized with the flown landing's propellant.

use crate::design::{AeroshellKind, Architecture, Design};
use crate::error::{Result, SizingError};
use crate::evaluate::{
    absrp_peak_thrust_n, descent_flight, shell_of, traj_err, Evaluation, Flown, LandingModel,
    Setup, ROCKET_ISP_S,
};
use crate::mass::{size, FlownVehicle};
use absrp_propmap::PropMap;
use absrp_traj::engine::AbsrpEngine;
use absrp_traj::landing::{
    fly_landing, latest_ignition, plan_from, state_of_sample, GravityTurn, LandingEngine,
    LandingReport, StoredOxidizerEngine,
};
use absrp_traj::sim::{Flight, Trajectory};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Place the landing on a flown descent by the gravity-turn screen (see the module docs) and
/// total the propellant; the trajectory is cut at the ignition. `ox_limit`: the stored
/// oxidizer (ABSRP-Only), which the screen may overdraw (the targeting then stores more).
pub(crate) fn place_flown(
    setup: &Setup,
    flight: &Flight,
    mut tr: Trajectory,
    descent_phase: usize,
    engine: &LandingEngine,
    ox_limit: Option<f64>,
) -> Result<Flown> {
    let stored = ox_limit.unwrap_or(0.0);
    let mach_ok = |i: usize| {
        setup
            .max_impulsive_mach
            .is_none_or(|m| tr.samples[i].mach <= m)
    };
    let candidates: Vec<usize> = (0..tr.samples.len())
        .filter(|&i| {
            tr.samples[i].phase == descent_phase && tr.samples[i].altitude_m >= 0.0 && mach_ok(i)
        })
        .collect();
    // the screening burns need only their end state
    let quiet = flight.without_log();
    let turn = GravityTurn {
        engine,
        thrust_fraction: setup.landing_options.thrust_margin,
        respect_storage: false,
        t_max_s: setup.t_max_s,
    };
    let found = latest_ignition(&quiet, &tr, &candidates, &turn, 0.0).map_err(traj_err)?;
    let of = engine.of();
    let share = |m_prop: f64| match of {
        Some(of) => (m_prop / (1.0 + of), m_prop * of / (1.0 + of)),
        None => (m_prop, 0.0),
    };
    let landing_peak = match engine {
        LandingEngine::StoredAbsrp(_) => engine.thrust_range(flight.atmosphere.state(0.0).p_pa).1,
        LandingEngine::Rocket { .. } => 0.0,
    };
    let Some((i, burn)) = found else {
        let reason = if candidates.is_empty() {
            match setup.max_impulsive_mach {
                Some(m) => format!("the descent never slows to the landing-start Mach limit ({m})"),
                None => format!(
                    "the descent reaches the ground at {:.1} m/s with no state to ignite from",
                    tr.last().speed_m_s
                ),
            }
        } else {
            let s = &tr.samples[candidates[0]];
            format!(
                "no flyable landing: a burn at {:.0} % of full thrust (the guidance's margin) \
                 from the first descent state ({:.0} m, {:.0} m/s) already reaches the ground",
                100.0 * setup.landing_options.thrust_margin,
                s.altitude_m,
                s.speed_m_s
            )
        };
        return Ok(Flown {
            fuel_kg: tr.last().fuel_used_kg,
            oxidizer_needed_kg: 0.0,
            stored_kg: stored,
            impulsive: None,
            absrp_max_thrust_n: absrp_peak_thrust_n(&tr),
            reason,
            trajectory: tr,
            tank_pressure_pa: 0.0,
            landing_duration_s: 0.0,
        });
    };
    let s = tr.samples[i];
    let end = burn.last();
    let m_prop = s.mass_kg - end.mass_kg;
    let (fuel, ox) = share(m_prop);
    tr.samples.truncate(i + 1);
    Ok(Flown {
        fuel_kg: s.fuel_used_kg + fuel,
        oxidizer_needed_kg: ox,
        stored_kg: stored,
        impulsive: Some((
            m_prop,
            s.altitude_m,
            s.speed_m_s,
            s.altitude_m - end.altitude_m,
        )),
        absrp_max_thrust_n: absrp_peak_thrust_n(&tr).max(landing_peak),
        reason: String::new(),
        trajectory: tr,
        tank_pressure_pa: 0.0,
        landing_duration_s: end.t_s - s.t_s,
    })
}

/// Earlier ignitions tried by the verification, s before the screened one.
pub const IGNITION_ADVANCES_S: [f64; 6] = [0.0, 1.0, 2.0, 4.0, 8.0, 16.0];

/// The verified, flown landing of a design: the toolkit's landing report
/// ([`LandingReport`], read through `Deref`) and what the search knew about it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LandingVerification {
    #[serde(flatten)]
    pub flown: LandingReport,
    /// Ignition before the screened one, s.
    pub ignition_advance_s: f64,
    /// The screen's full-thrust gravity turn from the screened ignition, kg.
    pub screen_propellant_kg: f64,
    /// Carried propellant of the whole flight with the flown landing, kg.
    pub total_propellant_kg: f64,
    /// The landing burn (not serialised).
    #[serde(skip)]
    pub trajectory: Option<Trajectory>,
}

impl std::ops::Deref for LandingVerification {
    type Target = LandingReport;
    fn deref(&self) -> &LandingReport {
        &self.flown
    }
}

/// The landing engine of a design (rocket, or ABSRP on stored oxidizer at `tank_pressure_pa`).
pub fn landing_engine(
    setup: &Setup,
    arch: Architecture,
    d: &Design,
    map: Option<Arc<PropMap>>,
    tank_pressure_pa: f64,
) -> Result<LandingEngine> {
    let tmin = setup.landing_options.throttle_min;
    match arch {
        Architecture::RocketOnly | Architecture::RocketImpulsive => {
            LandingEngine::rocket(d.impulsive_thrust_n, ROCKET_ISP_S, tmin).map_err(traj_err)
        }
        Architecture::AbsrpOnly => {
            let map = map.ok_or_else(|| SizingError::InvalidInput {
                field: "map",
                value: d.of,
                expected: "an ABSRP architecture needs the propulsion map of its O/F".into(),
            })?;
            let e = AbsrpEngine::new(
                map,
                d.inlet_area_m2,
                d.exit_area_m2,
                d.expansion_ratio,
                d.pressure_ratio,
            )
            .map_err(traj_err)?;
            Ok(LandingEngine::StoredAbsrp(
                StoredOxidizerEngine::new(&e, tank_pressure_pa, d.impulsive_pressure_ratio, tmin)
                    .map_err(traj_err)?,
            ))
        }
    }
}

/// Verify a screened design by the fuel-optimal landing flown closed loop (module docs).
/// `powered`: the powered trajectory of `ev`, cut at the screened ignition.
pub fn verify_landing(
    setup: &Setup,
    arch: Architecture,
    kind: AeroshellKind,
    d: &Design,
    map: Option<Arc<PropMap>>,
    ev: &Evaluation,
    powered: &Trajectory,
) -> Result<LandingVerification> {
    let screened = ScreenedLanding {
        tank_pressure_pa: ev.tank_pressure_pa,
        propellant_kg: ev.impulsive_m_prop_kg,
    };
    verify_landing_from(setup, arch, kind, d, map, screened, powered)
}

/// What the screen found for a design's landing.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ScreenedLanding {
    /// The stored-oxidizer tank pressure, Pa (the ABSRP engine's feed on stored oxidizer).
    pub tank_pressure_pa: f64,
    /// The screened landing propellant, kg (reported beside the flown one).
    pub propellant_kg: f64,
}

/// [`verify_landing`] from the screen's results.
pub(crate) fn verify_landing_from(
    setup: &Setup,
    arch: Architecture,
    kind: AeroshellKind,
    d: &Design,
    map: Option<Arc<PropMap>>,
    screened: ScreenedLanding,
    powered: &Trajectory,
) -> Result<LandingVerification> {
    let ScreenedLanding {
        tank_pressure_pa,
        propellant_kg: screen_kg,
    } = screened;
    if setup.landing != LandingModel::Flown {
        return Err(SizingError::InvalidInput {
            field: "landing",
            value: f64::NAN,
            expected: "only the flown landing model is verified by flight".into(),
        });
    }
    let (shell, _) = shell_of(setup, kind)?;
    let flight = descent_flight(setup, shell);
    let engine = landing_engine(setup, arch, d, map, tank_pressure_pa)?;
    let share = |m: f64| match engine.of() {
        Some(of) => m / (1.0 + of),
        None => m,
    };
    let opts = &setup.landing_options;
    let cd_area = shell.cd * shell.reference_area_m2;
    let last = powered.samples.len() - 1;
    let descent_phase = powered.samples[last].phase;
    let steps_per_s = (1.0 / crate::evaluate::DESCENT_LOG_INTERVAL_S).round() as usize;
    // candidate ignitions with the guidance's landing propellant, best total first
    let mut ranked: Vec<(f64, usize, f64, f64)> = Vec::new();
    let mut first_err = String::new();
    for adv in IGNITION_ADVANCES_S {
        let k = (adv * steps_per_s as f64).round() as usize;
        if k > last || powered.samples[last - k].phase != descent_phase {
            break;
        }
        let s = &powered.samples[last - k];
        let y = state_of_sample(&flight, s);
        match plan_from(&flight, &y, &engine, cd_area, 0.25 * s.mass_kg, opts, None) {
            Ok(p) => ranked.push((
                s.fuel_used_kg + share(p.propellant_kg),
                last - k,
                adv,
                p.propellant_kg,
            )),
            Err(e) => {
                if first_err.is_empty() {
                    first_err = e.to_string();
                }
            }
        }
    }
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
    let screen = screen_kg;
    let mut out = LandingVerification {
        flown: LandingReport::not_flown(String::new()),
        ignition_advance_s: f64::NAN,
        screen_propellant_kg: screen,
        total_propellant_kg: f64::NAN,
        trajectory: None,
    };
    if ranked.is_empty() {
        out.flown.reason = format!("the guidance finds no landing from the ignition: {first_err}");
        return Ok(out);
    }
    for (_, i, adv, planned) in ranked.iter().take(3) {
        let s = &powered.samples[*i];
        let y = state_of_sample(&flight, s);
        let l = fly_landing(
            &flight,
            &y,
            s.t_s,
            &engine,
            0.25 * s.mass_kg,
            opts,
            setup.t_max_s,
        )
        .map_err(traj_err)?;
        let (solves, socps, gap) = (
            out.guidance_solves + l.guidance_solves,
            out.socp_solves + l.socp_solves,
            out.max_relaxation_gap.max(l.max_relaxation_gap),
        );
        let keep = l.landed || out.trajectory.is_none();
        if keep {
            out.flown = LandingReport::of_flight(&l, s.t_s, tank_pressure_pa);
            out.flown.planned_propellant_kg = *planned;
            out.ignition_advance_s = *adv;
            out.total_propellant_kg = s.fuel_used_kg + share(l.propellant_kg);
        }
        out.flown.guidance_solves = solves;
        out.flown.socp_solves = socps;
        out.flown.max_relaxation_gap = gap;
        let landed = l.landed;
        if keep {
            out.trajectory = Some(l.trajectory);
        }
        if landed {
            break;
        }
    }
    Ok(out)
}

/// The design re-sized with the verified landing's propellant.
pub fn resize(setup: &Setup, ev: &Evaluation, v: &LandingVerification) -> Result<Evaluation> {
    let mut out = ev.clone();
    out.landed = Some(v.landed);
    if !v.total_propellant_kg.is_finite() {
        out.feasible = false;
        out.reason = format!("flown landing failed: {}", v.reason);
        return Ok(out);
    }
    let vehicle = FlownVehicle {
        propellant_kg: v.total_propellant_kg,
        ..ev.vehicle.clone()
    };
    out.mass = size(&vehicle, &setup.params)?;
    out.propellant_kg = v.total_propellant_kg;
    out.vehicle = vehicle;
    out.landed = Some(v.landed);
    out.touchdown_speed_m_s =
        (v.touchdown_vertical_m_s.powi(2) + v.touchdown_horizontal_m_s.powi(2)).sqrt();
    out.impulsive_m_prop_kg = v.propellant_kg;
    out.impulsive_start_altitude_m = v.start_altitude_m;
    out.impulsive_start_speed_m_s = v.start_speed_m_s;
    out.landing_start_mach = v.start_mach;
    out.landing_duration_s = v.duration_s;
    if !v.landed {
        out.feasible = false;
        out.reason = format!("flown landing failed: {}", v.reason);
    } else if !out.mass.feasible {
        out.feasible = false;
        out.reason = crate::evaluate::NEGATIVE_PAYLOAD.into();
    }
    Ok(out)
}
