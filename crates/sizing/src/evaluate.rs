//! One design flown from a propulsive-initiation (staging) state to touchdown and sized
//! (thesis §3.3.2–3.3.4.5).
//!
//! Targeting (stated here because the thesis only names its SQP): the powered descent ends
//! when the altitude left equals what the impulsive burn needs to stop the vehicle
//! ([`Stop::ImpulsiveAltitude`]) — the latest start, hence the smallest impulsive Δv; for
//! ABSRP-Only the stored-oxidizer mass X is the root of g(X) = X_needed(X) − X (the ingestion
//! phase stores X, the impulsive burn needs X_needed), solved by the secant method on a
//! bracket with bisection safeguards; the entry mass is converged by fixed-point iteration
//! m0 = m_dry + m_propellant(m0) (the propellant-mass loop of §3.3.2).

use crate::design::{AeroshellKind, Architecture, Design};
use crate::error::{Result, SizingError};
use crate::mass::{size, FlownVehicle, MassBreakdown, MassParams, Shape};
use absrp_propmap::PropMap;
use absrp_traj::atmosphere::{Atmosphere, GAMMA_CO2};
use absrp_traj::engine::{AbsrpEngine, ImpulsiveEngine};
use absrp_traj::impulsive::solve_burn;
use absrp_traj::integrator::Settings;
use absrp_traj::planet::Planet;
use absrp_traj::shock::normal_shock;
use absrp_traj::sim::{Flight, Initial, Phase, Propulsion, Stop, Trajectory};
use absrp_traj::vehicle::Aeroshell;
use serde::Serialize;
use std::sync::Arc;

/// Rocket I_SP, s (LOX/CH4, thesis §4.2).
pub const ROCKET_ISP_S: f64 = 370.0;
/// Altitude kept below the impulsive burn as margin, m.
pub const IMPULSIVE_MARGIN_M: f64 = 0.0;

/// State at propulsive initiation, with the entry's heating and loads so far.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Staging {
    pub altitude_m: f64,
    pub speed_m_s: f64,
    pub gamma_rad: f64,
    pub heading_rad: f64,
    pub latitude_rad: f64,
    pub longitude_rad: f64,
    pub heat_load_j_cm2: f64,
    pub q_max_pa: f64,
}

/// Outcome of one design at one staging state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    pub feasible: bool,
    pub reason: String,
    /// Carried propellant (fuel for ABSRP, all propellant for rockets), kg, unmargined.
    pub propellant_kg: f64,
    pub oxidizer_stored_kg: f64,
    pub impulsive_m_prop_kg: f64,
    pub impulsive_start_altitude_m: f64,
    pub impulsive_start_speed_m_s: f64,
    pub absrp_max_thrust_n: f64,
    pub mass: MassBreakdown,
    /// Iterations of the entry-mass loop and of the oxidizer targeting.
    pub mass_iterations: usize,
    pub targeting_iterations: usize,
}

/// Entry dry mass of the thesis's vehicles (§4.2: chosen to land payloads near 40 t), kg.
pub const THESIS_DRY_MASS_KG: f64 = 70e3;

/// Environment shared by every evaluation.
pub struct Setup<'a> {
    pub planet: Planet,
    pub atmosphere: &'a dyn Atmosphere,
    pub dry_mass_kg: f64,
    pub params: MassParams,
    pub t_max_s: f64,
}

impl<'a> Setup<'a> {
    /// The thesis's study: Mars, 70 t dry mass, default mass relations, 3000 s flight limit.
    pub fn thesis(atmosphere: &'a dyn Atmosphere) -> Self {
        Self {
            planet: Planet::mars(),
            atmosphere,
            dry_mass_kg: THESIS_DRY_MASS_KG,
            params: MassParams::default(),
            t_max_s: 3000.0,
        }
    }
}

struct Flown {
    trajectory: Trajectory,
    fuel_kg: f64,
    oxidizer_needed_kg: f64,
    stored_kg: f64,
    impulsive: Option<(f64, f64, f64)>, // (m_prop, start altitude, start speed)
    absrp_max_thrust_n: f64,
    reason: String,
}

pub(crate) fn shell_of(kind: AeroshellKind) -> (Aeroshell, Shape) {
    match kind {
        AeroshellKind::Blunt => (Aeroshell::blunt_10m(), Shape::Blunt),
        AeroshellKind::Slender => (Aeroshell::slender_10m(), Shape::slender_thesis()),
    }
}

/// Evaluate one design from one staging state (`map`: the ABSRP engine's map at the design's
/// O/F; unused by Rocket-Only).
pub fn evaluate(
    setup: &Setup,
    arch: Architecture,
    kind: AeroshellKind,
    d: &Design,
    map: Option<Arc<PropMap>>,
    staging: &Staging,
) -> Result<Evaluation> {
    d.validate(arch)?;
    let (shell, shape) = shell_of(kind);
    let flight = Flight {
        planet: setup.planet,
        atmosphere: setup.atmosphere,
        aeroshell: shell,
        settings: Settings::default(),
    };
    let engine = match arch {
        Architecture::RocketOnly => None,
        _ => {
            let map = map.ok_or_else(|| SizingError::InvalidInput {
                field: "map",
                value: d.of,
                expected: "an ABSRP architecture needs the propulsion map of its O/F".into(),
            })?;
            if (map.of_ratio() - d.of).abs() > 1e-9 {
                return Err(SizingError::InvalidInput {
                    field: "of",
                    value: d.of,
                    expected: format!("the map is for O/F {}", map.of_ratio()),
                });
            }
            Some(
                AbsrpEngine::new(
                    map,
                    d.inlet_area_m2,
                    d.exit_area_m2,
                    d.expansion_ratio,
                    d.pressure_ratio,
                )
                .map_err(traj_err)?,
            )
        }
    };
    // entry-mass loop: m0 = dry + propellant(m0)
    let mut prop = 0.05 * setup.dry_mass_kg;
    let mut last = None;
    let mut targeting_iterations = 0;
    let mut mass_iterations = 0;
    for _ in 0..30 {
        mass_iterations += 1;
        let m0 = setup.dry_mass_kg + prop;
        let (flown, it) = fly_design(&flight, setup, arch, d, engine.as_ref(), staging, m0)?;
        targeting_iterations += it;
        let new_prop = flown.fuel_kg;
        let converged = (new_prop - prop).abs() <= 1e-4 * setup.dry_mass_kg;
        prop = new_prop;
        last = Some(flown);
        if converged {
            break;
        }
    }
    let flown = last.expect("one flight at least");
    let traj = &flown.trajectory;
    let heat = staging.heat_load_j_cm2 + traj.last().heat_load_j_cm2;
    let q_max = staging.q_max_pa.max(traj.peak(|s| s.dynamic_pressure_pa));
    let mut rockets = Vec::new();
    match arch {
        Architecture::RocketOnly => {
            rockets.push(d.descent_thrust_n);
            rockets.push(d.impulsive_thrust_n);
        }
        Architecture::RocketImpulsive => rockets.push(d.impulsive_thrust_n),
        Architecture::AbsrpOnly => {}
    }
    let mass = size(
        &FlownVehicle {
            dry_mass_kg: setup.dry_mass_kg,
            propellant_kg: prop,
            heat_load_j_cm2: heat,
            q_max_pa: q_max,
            shape,
            rocket_thrusts_n: rockets,
            absrp_max_thrust_n: flown.absrp_max_thrust_n,
        },
        &setup.params,
    )?;
    let (m_imp, h_imp, v_imp) = flown.impulsive.unwrap_or((0.0, f64::NAN, f64::NAN));
    let feasible = flown.reason.is_empty() && mass.feasible;
    let reason = if !flown.reason.is_empty() {
        flown.reason.clone()
    } else if !mass.feasible {
        "negative payload".into()
    } else {
        String::new()
    };
    Ok(Evaluation {
        feasible,
        reason,
        propellant_kg: prop,
        oxidizer_stored_kg: flown.stored_kg,
        impulsive_m_prop_kg: m_imp,
        impulsive_start_altitude_m: h_imp,
        impulsive_start_speed_m_s: v_imp,
        absrp_max_thrust_n: flown.absrp_max_thrust_n,
        mass,
        mass_iterations,
        targeting_iterations,
    })
}

fn traj_err(e: absrp_traj::TrajError) -> SizingError {
    SizingError::Flight(e.to_string())
}

/// Fly one design at entry mass `m0`; returns the flight and the targeting iterations.
fn fly_design(
    flight: &Flight,
    setup: &Setup,
    arch: Architecture,
    d: &Design,
    engine: Option<&AbsrpEngine>,
    st: &Staging,
    m0: f64,
) -> Result<(Flown, usize)> {
    let ic = Initial {
        altitude_m: st.altitude_m,
        latitude_rad: st.latitude_rad,
        longitude_rad: st.longitude_rad,
        speed_m_s: st.speed_m_s,
        gamma_rad: st.gamma_rad,
        heading_rad: st.heading_rad,
        mass_kg: m0,
    };
    let rocket_imp = |f: f64| ImpulsiveEngine::rocket(f, ROCKET_ISP_S);
    match arch {
        Architecture::RocketOnly | Architecture::RocketImpulsive => {
            let imp = rocket_imp(d.impulsive_thrust_n);
            let descent = match arch {
                Architecture::RocketOnly => Propulsion::Rocket {
                    thrust_n: d.descent_thrust_n,
                    isp_s: ROCKET_ISP_S,
                },
                _ => Propulsion::Absrp(engine.expect("ABSRP engine").clone()),
            };
            let phases = [Phase {
                name: "descent".into(),
                propulsion: descent,
                bank: None,
                stops: vec![
                    Stop::ImpulsiveAltitude {
                        mdot_kg_s: imp.mdot_kg_s,
                        isp_eff_s: imp.isp_eff_s(),
                        margin_m: IMPULSIVE_MARGIN_M,
                    },
                    Stop::SpeedBelow(0.1),
                ],
            }];
            let tr = flight.fly(&ic, &phases, setup.t_max_s).map_err(traj_err)?;
            let flown = finish(setup, &tr, imp, None, 0.0);
            Ok((flown, 0))
        }
        Architecture::AbsrpOnly => {
            let e = engine.expect("ABSRP engine");
            // secant on g(X) = needed(X) - X over the stored oxidizer X
            let eval = |x: f64| -> Result<Flown> { fly_absrp_only(flight, setup, d, e, &ic, x) };
            // start from a token store (a zero target would end the ingestion phase at once)
            let mut x0 = 1.0;
            let f0 = eval(x0)?;
            let g = |f: &Flown, x: f64| f.oxidizer_needed_kg - x;
            let mut g0 = g(&f0, x0);
            if !(g0 > 0.0) {
                return Ok((f0, 1));
            }
            let mut x1 = g0.max(1.0);
            let mut f1 = eval(x1)?;
            let mut g1 = g(&f1, x1);
            let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
            let mut it = 2;
            while it < 40 {
                if g1 > 0.0 {
                    lo = lo.max(x1);
                } else {
                    hi = hi.min(x1);
                }
                if g1.abs() <= 1e-3 * x1.max(1.0) {
                    return Ok((f1, it));
                }
                let mut x2 = if (g1 - g0).abs() > 1e-12 {
                    x1 - g1 * (x1 - x0) / (g1 - g0)
                } else {
                    x1 * 1.5
                };
                if !(x2 > lo && x2 < hi && x2.is_finite()) {
                    x2 = if hi.is_finite() {
                        0.5 * (lo + hi)
                    } else {
                        2.0 * lo.max(x1)
                    };
                }
                if x2 > 0.9 * m0 {
                    break;
                }
                x0 = x1;
                g0 = g1;
                x1 = x2;
                f1 = eval(x1)?;
                g1 = g(&f1, x1);
                it += 1;
            }
            let mut f = f1;
            if f.reason.is_empty() {
                f.reason = format!(
                    "oxidizer targeting did not converge (stored {x1:.0} kg, needed {:.0} kg)",
                    f.oxidizer_needed_kg
                );
            }
            Ok((f, it))
        }
    }
}

fn fly_absrp_only(
    flight: &Flight,
    setup: &Setup,
    d: &Design,
    e: &AbsrpEngine,
    ic: &Initial,
    x_kg: f64,
) -> Result<Flown> {
    let ingest = Phase {
        name: "ingestion".into(),
        propulsion: Propulsion::Ingest {
            inlet_area_m2: d.inlet_area_m2,
        },
        bank: None,
        stops: vec![Stop::OxidizerStoredAbove(x_kg)],
    };
    let t1 = flight
        .fly(ic, std::slice::from_ref(&ingest), setup.t_max_s)
        .map_err(traj_err)?;
    let s1 = *t1.last();
    // tank: compressor outlet pressure at the end of ingestion (P_stag · PR)
    let a = flight.atmosphere.state(s1.altitude_m);
    let tank =
        normal_shock(s1.mach, a.p_pa, a.t_k, s1.speed_m_s, GAMMA_CO2).p_stag_pa * d.pressure_ratio;
    let imp = e
        .impulsive(tank, d.impulsive_pressure_ratio, a.p_pa)
        .map_err(traj_err)?;
    if t1.events.last().is_some_and(|ev| ev.what == "ground") {
        let mut f = finish(setup, &t1, imp, Some(e.of_ratio()), x_kg);
        f.reason = "reached the ground while storing oxidizer".into();
        return Ok(f);
    }
    let descent = Phase {
        name: "descent".into(),
        propulsion: Propulsion::Absrp(e.clone()),
        bank: None,
        stops: vec![
            Stop::ImpulsiveAltitude {
                mdot_kg_s: imp.mdot_kg_s,
                isp_eff_s: imp.isp_eff_s(),
                margin_m: IMPULSIVE_MARGIN_M,
            },
            Stop::SpeedBelow(0.1),
        ],
    };
    let t2 = flight
        .fly_state(
            &t1.final_state,
            t1.final_time_s,
            std::slice::from_ref(&descent),
            setup.t_max_s,
        )
        .map_err(traj_err)?;
    let mut tr = t1;
    tr.samples.extend(t2.samples.iter().skip(1).map(|s| {
        let mut s = *s;
        s.phase = 1;
        s
    }));
    tr.events.extend(t2.events);
    tr.final_state = t2.final_state;
    tr.final_time_s = t2.final_time_s;
    Ok(finish(setup, &tr, imp, Some(e.of_ratio()), x_kg))
}

/// Impulsive burn at the end of `tr` and the totals.
fn finish(
    setup: &Setup,
    tr: &Trajectory,
    imp: ImpulsiveEngine,
    of: Option<f64>,
    stored: f64,
) -> Flown {
    let end = *tr.last();
    let g = setup.planet.g_at_altitude(end.altitude_m);
    let absrp_max = tr
        .samples
        .iter()
        .map(|s| {
            if s.isp_s > 0.0 && s.ram_drag_n > 0.0 {
                s.thrust_n
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max);
    let mut reason = String::new();
    let mut impulsive = None;
    let mut m_prop = 0.0;
    let landed = tr.events.last().is_some_and(|e| e.what == "ground");
    if landed && end.speed_m_s > 1.0 {
        reason = format!(
            "reached the ground at {:.1} m/s before the impulsive burn could start",
            end.speed_m_s
        );
    } else {
        let first = solve_burn(&imp, end.mass_kg, end.speed_m_s, end.speed_m_s, g);
        match first.and_then(|b| {
            solve_burn(
                &imp,
                end.mass_kg - b.m_prop_kg,
                end.speed_m_s,
                end.speed_m_s,
                g,
            )
        }) {
            Ok(b) => {
                m_prop = b.m_prop_kg;
                impulsive = Some((b.m_prop_kg, end.altitude_m, end.speed_m_s));
                if b.altitude_needed_m > end.altitude_m + 1.0 {
                    reason = format!(
                        "impulsive burn needs {:.0} m, {:.0} m left",
                        b.altitude_needed_m, end.altitude_m
                    );
                }
            }
            Err(e) => reason = format!("impulsive burn infeasible: {e}"),
        }
    }
    // carried propellant: fuel (ABSRP: ṁ/(1+OF) share of the impulsive burn) or all of it
    let (imp_fuel, ox_needed) = match of {
        Some(of) => (m_prop / (1.0 + of), m_prop * of / (1.0 + of)),
        None => (m_prop, 0.0),
    };
    let imp_thrust = if of.is_some() { imp.thrust_n() } else { 0.0 };
    Flown {
        fuel_kg: end.fuel_used_kg + imp_fuel,
        oxidizer_needed_kg: ox_needed,
        stored_kg: stored,
        impulsive,
        absrp_max_thrust_n: absrp_max.max(imp_thrust),
        reason,
        trajectory: tr.clone(),
    }
}
