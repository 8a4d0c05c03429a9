//! The closed design loop and the verification flight (one design = one vehicle flown at one
//! mass).
//!
//! The design search (`crate::run`) chooses what the vehicle does: the hypersonic bank
//! profile, the Mach number at which propulsion starts, and the altitude at which the landing
//! (or, in the thesis's models, the impulsive burn) starts. This module holds those choices
//! fixed as a [`FlightPlan`](crate::closure::FlightPlan) of state triggers and flies the vehicle whole, from entry interface
//! to touchdown, as one mission ([`absrp_traj::mission`]): entry on the bank profile until the
//! flown Mach number falls to the staging Mach; for ABSRP-Only, ingestion until the stored
//! oxidizer reaches its target; the powered descent until the landing ignites; then the
//! landing burn (the closed-loop guided landing, or the thesis's idealized impulsive Δv
//! evaluated at that state). The flown landing ignites by the guided flight rule
//! ([`absrp_traj::mission::Ignition::Guided`]: the vehicle's own prediction each cycle, inside
//! the guidance's thrust margin), with the planned ignition altitude as a floor; the impulsive
//! models start at the planned altitude.
//!
//! The loop flies that mission at the entry mass m_k and sets m_{k+1} = m_dry + (carried
//! propellant burned at m_k) — and, for ABSRP-Only, the oxidizer target X_{k+1} = (stored
//! oxidizer the landing burned) × (1 + margin) — until both move by less than
//! [`CLOSURE_TOLERANCE_KG`](crate::closure::CLOSURE_TOLERANCE_KG). The mass update is a secant step on h(m) = m_dry + fuel(m) − m
//! after two fixed-point steps, kept inside the bracket of landed masses short of and with a
//! surplus of propellant. A cycle-timed ignition rule makes the propellant jump where the
//! ignition moves by one cycle, so h may have no root: the loop then closes at the surplus end
//! of a bracket narrower than the tolerance (the vehicle carries at least what it burns; the
//! surplus is the reported residual). The flight at the converged (m_k, X_k) is the design's
//! verification flight: its trajectory is the one reported, its heat load and peak dynamic
//! pressure size the TPS and structure, its propellant is the sized propellant (within the
//! tolerance), and a design whose verification flight does not land is not closed. The
//! mission it flew is kept as a `absrp-sweep fly` config, so anyone can fly it again.

use crate::context::RunContext;
use crate::design::{AeroshellKind, Architecture, Design};
use crate::error::Result;
use crate::evaluate::landing::LandingVerification;
use crate::evaluate::{
    shell_of, EntryControl, Evaluation, LandingModel, RocketOnlyDescent, Staging, ROCKET_ISP_S,
};
use crate::mass::{size, FlownVehicle};
use absrp_propmap::{MapModel, PropMap};
use absrp_traj::continuity::{check_trajectory, JoinTolerance};
use absrp_traj::entry_guidance::EntryGuidanceConfig;
use absrp_traj::mission::{
    EngineConfig, EntryConfig, FlightEnv, Ignition, ImpulsiveConfig, ImpulsiveOutcome,
    LandingConfig, LandingOutcome, MissionConfig, PhaseConfig, PropulsionKind, RocketConfig,
    VehicleConfig,
};
use absrp_traj::sim::{Stop, Trajectory};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The loop stops when the entry mass and the oxidizer target both move by less than this, kg.
pub const CLOSURE_TOLERANCE_KG: f64 = 1.0;
/// Most flights of the loop.
pub const CLOSURE_MAX_ITERATIONS: usize = 30;
/// Log interval of the verification flight, s.
pub const VERIFICATION_LOG_INTERVAL_S: f64 = 0.25;
/// Speed at which the powered descent ends if it stops before the ignition altitude, m/s
/// (the same stop as the search's descent).
pub const DESCENT_REST_SPEED_M_S: f64 = 0.1;

/// What the design search chose, as state triggers the closed loop flies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlightPlan {
    /// Bank angles at the default Mach nodes, deg.
    pub bank_deg: Vec<f64>,
    /// Propulsion starts when the flown Mach number falls to this.
    pub staging_mach: f64,
    /// Altitude of the design's staging point, m: the entry guidance's target at
    /// `staging_mach` ([`crate::evaluate::EntryControl::PredictorCorrector`]).
    pub staging_altitude_m: f64,
    /// The landing (or impulsive burn) starts when the altitude falls to this, m.
    pub ignition_altitude_m: f64,
}

/// One flight of the loop.
pub struct ClosedFlight {
    pub mission: MissionConfig,
    /// Entry interface to touchdown (or to the impulsive start, for the thesis's models).
    pub trajectory: Trajectory,
    pub landing: Option<LandingOutcome>,
    pub impulsive: Option<ImpulsiveOutcome>,
    /// Carried propellant burned, the impulsive burn's included, kg.
    pub fuel_kg: f64,
    /// Stored oxidizer the landing burned or the impulsive burn needs (ABSRP-Only), kg.
    pub oxidizer_used_kg: f64,
    /// Did the flight land (flown), or is the impulsive burn feasible (thesis models)?
    pub landed: bool,
    pub reason: String,
}

/// The outcome of the loop: its verification flight and how it converged.
pub struct Closure {
    pub flight: ClosedFlight,
    pub entry_mass_kg: f64,
    pub stored_oxidizer_kg: f64,
    pub iterations: usize,
    /// m_{k+1} − m_k at the last flight, kg.
    pub residual_kg: f64,
    pub converged: bool,
}

fn aeroshell_name(kind: AeroshellKind) -> &'static str {
    match kind {
        AeroshellKind::Blunt => "blunt",
        AeroshellKind::Slender => "slender",
        AeroshellKind::Custom => "custom",
    }
}

/// One design of one configuration as the design loop flies it: its label, architecture,
/// aeroshell and design variables.
#[derive(Debug, Clone, Copy)]
pub struct DesignCase<'a> {
    pub label: &'a str,
    pub arch: Architecture,
    pub kind: AeroshellKind,
    pub design: &'a Design,
}

/// The mission of a design flown by `plan` at entry mass `m0_kg` storing `x_kg` of oxidizer
/// (ABSRP-Only), in the run's environment; the config `absrp-sweep fly` flies.
pub fn mission_of(
    ctx: &RunContext,
    case: DesignCase,
    plan: &FlightPlan,
    m0_kg: f64,
    x_kg: f64,
) -> Result<MissionConfig> {
    let DesignCase {
        label,
        arch,
        kind,
        design: d,
    } = case;
    let setup = &ctx.setup;
    let (shell, _) = shell_of(setup, kind)?;
    let guided_rocket_descent = arch == Architecture::RocketOnly
        && setup.landing == LandingModel::Flown
        && setup.rocket_only_descent == RocketOnlyDescent::Guided;
    let descent_stops = vec![
        Stop::AltitudeBelow(plan.ignition_altitude_m),
        Stop::SpeedBelow(DESCENT_REST_SPEED_M_S),
    ];
    let phase = |name: &str, propulsion: PropulsionKind, stop: Vec<Stop>| PhaseConfig {
        name: name.into(),
        propulsion,
        bank_deg: None,
        bank_mach: None,
        stop,
        isp_s: None,
        of: None,
        inlet_area_m2: None,
        guidance: None,
    };
    let guidance = (setup.entry_control == EntryControl::PredictorCorrector
        && plan.staging_altitude_m.is_finite())
    .then(|| EntryGuidanceConfig::new(plan.staging_altitude_m));
    let mut phases = vec![PhaseConfig {
        bank_deg: Some(plan.bank_deg.clone()),
        guidance,
        ..phase(
            "hypersonic",
            PropulsionKind::None,
            vec![Stop::MachBelow(plan.staging_mach)],
        )
    }];
    match arch {
        Architecture::AbsrpOnly => {
            phases.push(phase(
                "ingestion",
                PropulsionKind::Ingest,
                vec![Stop::OxidizerStoredAbove(x_kg)],
            ));
            phases.push(phase("absrp_descent", PropulsionKind::Absrp, descent_stops));
        }
        Architecture::RocketImpulsive => {
            phases.push(phase("absrp_descent", PropulsionKind::Absrp, descent_stops))
        }
        Architecture::RocketOnly if guided_rocket_descent => {
            // coast from staging; the guided ignition rule lights the combined engine, the
            // design's ignition altitude stays the floor
            phases.push(phase("descent", PropulsionKind::None, descent_stops))
        }
        Architecture::RocketOnly => phases.push(phase(
            "rocket_descent",
            PropulsionKind::Rocket,
            descent_stops,
        )),
    }
    let engine = (arch != Architecture::RocketOnly).then_some(EngineConfig {
        of: d.of,
        model: MapModel::Mean,
        map_file: None,
        inlet_area_m2: d.inlet_area_m2,
        exit_area_m2: d.exit_area_m2,
        expansion_ratio: d.expansion_ratio,
        pressure_ratio: d.pressure_ratio,
        isp_factor: 1.0,
        tank_pressure: setup.tank_pressure,
    });
    let rocket =
        (arch == Architecture::RocketOnly && !guided_rocket_descent).then_some(RocketConfig {
            thrust_n: d.descent_thrust_n,
            isp_s: ROCKET_ISP_S,
        });
    let (landing, impulsive) = match (setup.landing, arch) {
        (LandingModel::Flown, Architecture::AbsrpOnly) => (
            Some(LandingConfig {
                engine: "absrp".into(),
                thrust_n: None,
                isp_s: ROCKET_ISP_S,
                impulsive_pressure_ratio: Some(d.impulsive_pressure_ratio),
                min_mass_kg: None,
                ignition: Ignition::Guided,
                options: setup.landing_options,
            }),
            ImpulsiveConfig::None {},
        ),
        (LandingModel::Flown, _) => (
            Some(LandingConfig {
                engine: "rocket".into(),
                // the guided Rocket-Only descent throttles both rockets together
                thrust_n: Some(if guided_rocket_descent {
                    d.descent_thrust_n + d.impulsive_thrust_n
                } else {
                    d.impulsive_thrust_n
                }),
                isp_s: ROCKET_ISP_S,
                impulsive_pressure_ratio: None,
                min_mass_kg: None,
                ignition: Ignition::Guided,
                options: setup.landing_options,
            }),
            ImpulsiveConfig::None {},
        ),
        (_, Architecture::AbsrpOnly) => (
            None,
            ImpulsiveConfig::Absrp {
                impulsive_pressure_ratio: d.impulsive_pressure_ratio,
            },
        ),
        (_, _) => (
            None,
            ImpulsiveConfig::Rocket {
                thrust_n: d.impulsive_thrust_n,
                isp_s: ROCKET_ISP_S,
            },
        ),
    };
    let e = &ctx.entry;
    let arch_name = match arch {
        Architecture::AbsrpOnly => "absrp_only",
        Architecture::RocketImpulsive => "rocket_impulsive",
        Architecture::RocketOnly => "rocket_only",
    };
    let label: String = label
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    Ok(MissionConfig {
        name: format!("{arch_name}_{}_{label}", aeroshell_name(kind)),
        vehicle: VehicleConfig {
            aeroshell: aeroshell_name(kind).into(),
            mass_kg: m0_kg,
            shell: (kind == AeroshellKind::Custom).then_some(shell),
        },
        entry: EntryConfig {
            altitude_m: e.altitude_m,
            speed_m_s: e.speed_m_s,
            // to 1e-9 deg, so -14.5° reads -14.5 (and converts back to the same radians)
            gamma_deg: round_deg(e.gamma_rad.to_degrees()),
            heading_deg: round_deg(e.heading_rad.to_degrees()),
            latitude_deg: 0.0,
            longitude_deg: 0.0,
        },
        atmosphere: ctx.atmosphere_config.clone(),
        j2: setup.planet.j2 != 0.0,
        rotating: setup.planet.rotation_rad_s != 0.0,
        phases,
        engine,
        rocket,
        impulsive,
        landing,
        max_time_s: setup.t_max_s,
        log_interval_s: VERIFICATION_LOG_INTERVAL_S,
    })
}

fn round_deg(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

/// The run's environment for a mission: its atmosphere and flow model, and `map`.
fn run_env<'a>(ctx: &RunContext<'a>, map: Option<Arc<PropMap>>) -> FlightEnv<'a> {
    FlightEnv {
        atmosphere: Some(ctx.setup.atmosphere),
        map,
        flow_model: ctx.setup.flow_model.clone(),
        ..FlightEnv::default()
    }
}

/// Fly a design's mission once at (`m0_kg`, `x_kg`) in the run's environment.
pub fn fly_closed(
    ctx: &RunContext,
    case: DesignCase,
    map: Option<Arc<PropMap>>,
    plan: &FlightPlan,
    m0_kg: f64,
    x_kg: f64,
) -> Result<ClosedFlight> {
    let DesignCase {
        arch, design: d, ..
    } = case;
    let mission = mission_of(ctx, case, plan, m0_kg, x_kg)?;
    fly_mission(mission, arch, d.of, ctx.setup.landing, &run_env(ctx, map))
}

/// Fly a design's mission (as [`mission_of`] wrote it, possibly dispersed) in `env`, check
/// its continuity and total its propellant; `of`: the ABSRP engine's O/F. Under the
/// instantaneous model the impulsive burn spends no altitude, so only its existence and the
/// stored oxidizer decide it; the vertical burn also needs the altitude it covers.
pub fn fly_mission(
    mission: MissionConfig,
    arch: Architecture,
    of: f64,
    model: LandingModel,
    env: &FlightEnv,
) -> Result<ClosedFlight> {
    let r = mission.fly_in(env)?;
    check_trajectory(&r.trajectory, &JoinTolerance::default())?;
    let end = *r.trajectory.last();
    let (fuel_kg, oxidizer_used_kg, landed, reason) = match (&r.landing, &r.impulsive) {
        (Some(l), _) => (
            end.fuel_used_kg,
            l.stored_oxidizer_kg,
            l.landed,
            l.reason.clone(),
        ),
        (None, Some(i)) => {
            let m_prop = i.burn.map_or(0.0, |b| b.m_prop_kg);
            let fuel = match arch {
                Architecture::AbsrpOnly => m_prop / (1.0 + of),
                _ => m_prop,
            };
            let within_store = i.oxidizer_needed_kg <= i.oxidizer_stored_kg * (1.0 + 1e-3) + 1.0;
            let ok = match model {
                LandingModel::Instantaneous => {
                    i.burn.is_some() && (arch != Architecture::AbsrpOnly || within_store)
                }
                _ => i.feasible,
            };
            let reason = if ok {
                String::new()
            } else if i.burn.is_some() && !within_store {
                format!(
                    "impulsive burn needs {:.0} kg of stored oxidizer, {:.0} kg stored",
                    i.oxidizer_needed_kg, i.oxidizer_stored_kg
                )
            } else {
                format!("impulsive burn infeasible: {}", i.reason)
            };
            (end.fuel_used_kg + fuel, i.oxidizer_needed_kg, ok, reason)
        }
        (None, None) => (
            end.fuel_used_kg,
            0.0,
            false,
            "the mission has neither a landing nor an impulsive burn".into(),
        ),
    };
    Ok(ClosedFlight {
        mission,
        trajectory: r.trajectory,
        landing: r.landing,
        impulsive: r.impulsive,
        fuel_kg,
        oxidizer_used_kg,
        landed,
        reason,
    })
}

/// Close the loop from the search's guesses (see the module docs).
pub fn close(
    ctx: &RunContext,
    case: DesignCase,
    map: Option<Arc<PropMap>>,
    plan: &FlightPlan,
    m0_guess_kg: f64,
    x_guess_kg: f64,
) -> Result<Closure> {
    let DesignCase { arch, .. } = case;
    let setup = &ctx.setup;
    let dry = setup.dry_mass_kg;
    let margin = match setup.landing {
        LandingModel::Flown => 1.0 + setup.landing_options.stored_oxidizer_margin,
        _ => 1.0,
    };
    let stores = arch == Architecture::AbsrpOnly;
    let mut plan = plan.clone();
    let mut replans = 0;
    let mut m = setup.entry_mass_kg.unwrap_or(m0_guess_kg);
    let mut x = if stores { x_guess_kg.max(1.0) } else { 0.0 };
    let mut prev: Option<(f64, f64)> = None;
    // landed entry masses short of propellant (h > 0) and with a surplus (h ≤ 0)
    let (mut m_short, mut m_surplus) = (None::<f64>, None::<f64>);
    let mut k = 0;
    loop {
        k += 1;
        let f = fly_closed(ctx, case, map.clone(), &plan, m, x)?;
        // a landing the trigger no longer suits (the vehicle is heavier or lighter than the
        // search flew it): choose the ignition again on this vehicle's own descent
        if !f.landed && setup.landing == LandingModel::Flown && replans < MAX_REPLANS {
            replans += 1;
            if let Some(h) = replan_ignition(ctx, case, map.clone(), &plan, m, x)? {
                if (h - plan.ignition_altitude_m).abs() > 1e-6 {
                    plan.ignition_altitude_m = h;
                    continue;
                }
            }
        }
        let m_next = setup.entry_mass_kg.unwrap_or(dry + f.fuel_kg);
        let x_next = if stores {
            (margin * f.oxidizer_used_kg).max(1.0)
        } else {
            0.0
        };
        let h = m_next - m;
        if f.landed && setup.entry_mass_kg.is_none() {
            if h > 0.0 {
                m_short = Some(m_short.map_or(m, |a: f64| a.max(m)));
            } else {
                m_surplus = Some(m_surplus.map_or(m, |b: f64| b.min(m)));
            }
        }
        // the propellant jumps where the ignition moves by one guidance cycle, so h(m) may
        // have no root: a surplus mass within the tolerance of a short one closes the loop
        // (it carries at least what it burns; the surplus is reported as the residual)
        let bracketed = matches!((m_short, m_surplus), (Some(a), Some(b)) if b - a < CLOSURE_TOLERANCE_KG && b > a);
        let x_ok = (x_next - x).abs() < CLOSURE_TOLERANCE_KG || (bracketed && x >= x_next);
        let converged = (h.abs() < CLOSURE_TOLERANCE_KG
            || (bracketed && f.landed && h <= 0.0 && Some(m) == m_surplus))
            && x_ok;
        // a vehicle that keeps failing to land will not be closed by more flights
        let hopeless = !f.landed && k >= 3 && replans >= MAX_REPLANS;
        if converged || hopeless || k >= CLOSURE_MAX_ITERATIONS {
            return Ok(Closure {
                flight: f,
                entry_mass_kg: m,
                stored_oxidizer_kg: x,
                iterations: k,
                residual_kg: h,
                converged,
            });
        }
        // secant on h(m) = dry + fuel(m) - m after two fixed-point steps (the slope of the
        // propellant against the entry mass is kept in [0, 0.9]: propellant grows with mass)
        let step = match prev {
            Some((m0, h0)) if k > 2 && (m - m0).abs() > 1e-9 => {
                let slope = (1.0 + (h - h0) / (m - m0)).clamp(0.0, 0.9);
                h / (1.0 - slope)
            }
            _ => h,
        };
        prev = Some((m, h));
        if setup.entry_mass_kg.is_none() {
            let mut m_new = (m + step).max(dry);
            // keep inside the bracket of landed masses (bisect when the secant leaves it);
            // once it is narrower than the tolerance fly its surplus end
            if let (Some(a), Some(b)) = (m_short, m_surplus) {
                if b > a {
                    if b - a < CLOSURE_TOLERANCE_KG {
                        m_new = b;
                    } else if !(m_new > a && m_new < b) {
                        m_new = 0.5 * (a + b);
                    }
                }
            }
            m = m_new;
        }
        x = x_next;
    }
}

/// Most re-plans of the landing ignition per closure.
pub const MAX_REPLANS: usize = 3;

/// The landing ignition chosen again, as the search chooses it, on the descent of the
/// vehicle at (`m0_kg`, `x_kg`): the descent flown to rest, the full-thrust screen's latest
/// ignition, the guided landing verified from it and from earlier states; the ignition
/// altitude of the best landing that lands, or None.
fn replan_ignition(
    ctx: &RunContext,
    case: DesignCase,
    map: Option<Arc<PropMap>>,
    plan: &FlightPlan,
    m0_kg: f64,
    x_kg: f64,
) -> Result<Option<f64>> {
    let DesignCase {
        arch,
        kind,
        design: d,
        ..
    } = case;
    let setup = &ctx.setup;
    let mut mission = mission_of(ctx, case, plan, m0_kg, x_kg)?;
    mission.landing = None;
    mission.impulsive = ImpulsiveConfig::None {};
    let descent_phase = mission.phases.len() - 1;
    mission.phases[descent_phase].stop = vec![Stop::SpeedBelow(DESCENT_REST_SPEED_M_S)];
    let tr = mission.fly_in(&run_env(ctx, map.clone()))?.trajectory;
    let tank = match arch {
        Architecture::AbsrpOnly => mission
            .tank_pressure_pa(setup.atmosphere, &tr, d.pressure_ratio)
            .unwrap_or(f64::NAN),
        _ => f64::NAN,
    };
    if arch == Architecture::AbsrpOnly && !tank.is_finite() {
        return Ok(None);
    }
    let le = crate::evaluate::landing::landing_engine(setup, arch, d, map.clone(), tank)?;
    let (shell, _) = shell_of(setup, kind)?;
    let flight = crate::evaluate::descent_flight(setup, shell);
    let stored = (arch == Architecture::AbsrpOnly).then_some(x_kg);
    let screened =
        crate::evaluate::landing::place_flown(setup, &flight, tr, descent_phase, &le, stored)?;
    let Some((m_prop, ..)) = screened.impulsive else {
        return Ok(None);
    };
    let screen = crate::evaluate::landing::ScreenedLanding {
        tank_pressure_pa: tank,
        propellant_kg: m_prop,
    };
    let v = crate::evaluate::landing::verify_landing_from(
        setup,
        arch,
        kind,
        d,
        map,
        screen,
        &screened.trajectory,
    )?;
    Ok(v.landed.then_some(v.start_altitude_m))
}

/// The mass report and evaluation of a closed design from its verification flight.
/// `search`: the evaluation the search chose the plan from (its targeting iterations and the
/// models' labels are kept).
pub fn evaluate_closure(
    ctx: &RunContext,
    arch: Architecture,
    kind: AeroshellKind,
    d: &Design,
    map: Option<Arc<PropMap>>,
    c: &Closure,
    search: &Evaluation,
) -> Result<Evaluation> {
    let setup = &ctx.setup;
    let f = &c.flight;
    let tr = &f.trajectory;
    let (_, shape) = shell_of(setup, kind)?;
    let end = tr.last();
    let heat = end.heat_load_j_cm2;
    let q_max = tr.peak(|s| s.dynamic_pressure_pa);
    let rockets = d.rocket_thrusts_n(arch);
    // the ABSRP engine: the largest steady-state thrust flown, and the stored-oxidizer
    // landing's (or impulsive burn's) full thrust
    let steady = crate::evaluate::absrp_peak_thrust_n(tr);
    let terminal = match (arch, &f.landing, &f.impulsive) {
        (Architecture::AbsrpOnly, Some(l), _) if l.tank_pressure_pa.is_finite() => {
            let le =
                crate::evaluate::landing::landing_engine(setup, arch, d, map, l.tank_pressure_pa)?;
            le.thrust_range(setup.atmosphere.state(0.0).p_pa).1
        }
        (Architecture::AbsrpOnly, None, Some(i)) => i.thrust_n,
        _ => 0.0,
    };
    let fixed_entry = setup.entry_mass_kg.is_some();
    let (dry_mass_kg, propellant_kg) = if fixed_entry {
        (c.entry_mass_kg - f.fuel_kg, f.fuel_kg)
    } else {
        (setup.dry_mass_kg, c.entry_mass_kg - setup.dry_mass_kg)
    };
    let mut vehicle = FlownVehicle {
        dry_mass_kg,
        propellant_kg,
        heat_load_j_cm2: heat,
        q_max_pa: q_max,
        shape,
        rocket_thrusts_n: rockets,
        absrp_max_thrust_n: if arch == Architecture::RocketOnly {
            0.0
        } else {
            steady.max(terminal)
        },
        reserve_kg: 0.0,
        subsystems_kg: 0.0,
    };
    let subsystems = crate::evaluate::charge_subsystems(setup, arch, kind, d, tr, &mut vehicle)?;
    let mass = size(&vehicle, &setup.params)?;
    let violation = crate::evaluate::subsystems_violation(subsystems.as_ref());
    let reason = if !c.converged && f.landed {
        format!(
            "design loop did not converge in {} flights (entry mass residual {:.1} kg)",
            c.iterations, c.residual_kg
        )
    } else if !f.landed {
        format!("verification flight: {}", f.reason)
    } else if !mass.feasible {
        crate::evaluate::negative_payload_reason(&mass, subsystems.as_ref())
    } else if let Some(v) = violation {
        v.to_string()
    } else {
        String::new()
    };
    let (start_alt, start_speed, start_mach, duration, landing_prop) =
        match (&f.landing, &f.impulsive) {
            (Some(l), _) => (
                l.start_altitude_m,
                l.start_speed_m_s,
                l.start_mach,
                l.duration_s,
                l.propellant_kg,
            ),
            (None, Some(i)) => (
                end.altitude_m,
                end.speed_m_s,
                end.mach,
                i.burn.map_or(f64::NAN, |b| b.duration_s),
                i.burn.map_or(f64::NAN, |b| b.m_prop_kg),
            ),
            _ => (f64::NAN, f64::NAN, f64::NAN, f64::NAN, f64::NAN),
        };
    Ok(Evaluation {
        feasible: reason.is_empty(),
        reason,
        propellant_kg,
        oxidizer_stored_kg: c.stored_oxidizer_kg,
        impulsive_m_prop_kg: landing_prop,
        impulsive_start_altitude_m: start_alt,
        impulsive_start_speed_m_s: start_speed,
        impulsive_altitude_needed_m: f
            .impulsive
            .as_ref()
            .and_then(|i| i.burn)
            .map_or(f64::NAN, |b| b.altitude_needed_m),
        absrp_max_thrust_n: vehicle.absrp_max_thrust_n,
        mass,
        vehicle,
        landing_model: search.landing_model.clone(),
        engine_model: search.engine_model.clone(),
        landing_start_mach: start_mach,
        landing_duration_s: duration,
        landed: f.landing.as_ref().map(|l| l.landed),
        touchdown_speed_m_s: f.landing.as_ref().map_or(f64::NAN, |l| {
            l.touchdown_vertical_m_s.hypot(l.touchdown_horizontal_m_s)
        }),
        tank_pressure_pa: match (&f.landing, &f.impulsive) {
            (Some(l), _) => l.tank_pressure_pa,
            (None, Some(i)) => i.tank_pressure_pa,
            _ => f64::NAN,
        },
        mass_iterations: c.iterations,
        targeting_iterations: search.targeting_iterations,
        descent_mass_kg: c.entry_mass_kg,
        subsystems,
    })
}

/// The staging state of a verification flight: the end of its entry phase (phase 0), with
/// the heat load and the peak dynamic pressure flown up to it.
pub fn staging_of(tr: &Trajectory) -> Option<(Staging, f64)> {
    let i = tr.samples.iter().rposition(|s| s.phase == 0)?;
    if i + 1 >= tr.samples.len() {
        return None;
    }
    let q = tr.samples[..=i]
        .iter()
        .map(|s| s.dynamic_pressure_pa)
        .fold(0.0, f64::max);
    let s = &tr.samples[i];
    Some((Staging::from_sample(s, q), s.t_s))
}

/// The landing report of a verification flight (flown landing model).
pub fn landing_report(c: &Closure, search: &LandingVerification) -> Option<LandingVerification> {
    let l = c.flight.landing.as_ref()?;
    Some(LandingVerification {
        flown: l.clone(),
        ignition_advance_s: search.ignition_advance_s,
        screen_propellant_kg: search.screen_propellant_kg,
        total_propellant_kg: c.flight.fuel_kg,
        trajectory: None,
    })
}
