//! The flown powered landing: from a state of the 3DOF simulation, the fuel-optimal guidance
//! ([`crate::guidance`]) is solved in the local flat frame, the simulation flies its thrust
//! over the rotating spherical planet with the true atmosphere, drag and engine, and the
//! guidance is re-solved from the flown state every `resolve_interval_s` (and every third of
//! the time to go near the end) until the plan has less than `final_lock_s` to go; then the plan is flown out and a terminal descent at
//! `terminal_rate_m_s` takes the vehicle to the ground. The touchdown is judged by the
//! simulation: vertical speed ≤ `touchdown_vertical_m_s` and horizontal speed ≤
//! `touchdown_horizontal_m_s`.
//!
//! Powered phases fly at zero lift (thesis §4.2); drag acts along −v̂ whatever the thrust
//! direction. The thrust may point at most `pointing_max_deg` from the local vertical (default
//! 90°: never towards the ground; the engine is in the forebody and the vehicle pitches to
//! point it).
//!
//! The ignition search of [`crate::landing::latest_ignition`] finds, along a flown descent, the last state from
//! which a full-thrust burn against the velocity (a gravity turn) stops the vehicle above the
//! ground: the flyable counterpart of the thesis's instantaneous impulsive point.

mod engine;
mod ignition;
mod knowledge;
mod options;
mod report;

pub use engine::{LandingEngine, LandingFlow, StoredOxidizerEngine, ThrottleLevel};
pub use ignition::{gravity_turn_burn, latest_ignition, GravityTurn};
pub use knowledge::{navigated_state, Knowledge, NavigationError};
pub use options::LandingOptions;
pub use report::{LandingFlight, LandingReport};

use crate::atmosphere::Atmosphere;
use crate::error::{Result, TrajError};
use crate::guidance::{self, GuidanceDrag, GuidanceSettings, GuidanceSolution, LandingProblem};
use crate::sim::{
    ix, Flight, Initial, LandingThrust, Phase, Propulsion, Sample, State, Steering, Stop,
    Trajectory, VehicleState,
};
use nalgebra::Vector3;
use std::sync::Arc;

/// `Ok` when `ok`, else an input error naming `field` with what was expected.
pub(crate) fn check(field: &'static str, value: f64, ok: bool, expected: &str) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(TrajError::InvalidInput {
            field,
            value,
            expected: expected.into(),
        })
    }
}

/// Engine cut-off once a free fall would touch down within this fraction of the limits.
pub const CUTOFF_FRACTION: f64 = 0.75;

/// Below this speed an infeasible re-solve coasts (engine off) instead of braking, m/s.
pub const FALLBACK_COAST_SPEED_M_S: f64 = 5.0;

/// East, north, up at the position of state `y`, the altitude and the local velocity.
pub fn local_frame(flight: &Flight, y: &State) -> ([Vector3<f64>; 3], f64, [f64; 3]) {
    let r = y.position_m();
    let v = y.velocity_m_s();
    let rn = r.norm();
    let up = r / rn;
    let lon = r.y.atan2(r.x);
    let east = Vector3::new(-lon.sin(), lon.cos(), 0.0);
    let north = up.cross(&east);
    (
        [east, north, up],
        rn - flight.planet.radius_m,
        [v.dot(&east), v.dot(&north), v.dot(&up)],
    )
}

/// The state vector of a logged sample (position, velocity, mass, heat load, stored oxidizer,
/// fuel used).
pub fn state_of_sample(flight: &Flight, s: &Sample) -> State {
    let mut y = flight.state_from(&Initial {
        altitude_m: s.altitude_m,
        latitude_rad: s.latitude_deg.to_radians(),
        longitude_rad: s.longitude_deg.to_radians(),
        speed_m_s: s.speed_m_s,
        gamma_rad: s.gamma_deg.to_radians(),
        heading_rad: s.heading_deg.to_radians(),
        mass_kg: s.mass_kg,
    });
    y[ix::HEAT_LOAD] = s.heat_load_j_cm2 * 1e4;
    y[ix::OXIDIZER_STORED] = s.oxidizer_stored_kg;
    y[ix::FUEL_USED] = s.fuel_used_kg;
    y
}

/// A vehicle about to land, or landing: what its guidance plans and flies with.
#[derive(Clone, Copy)]
pub struct Lander<'a> {
    /// Planet, true atmosphere and aeroshell.
    pub flight: &'a Flight<'a>,
    /// What the vehicle knows: its navigation error and its own atmosphere model.
    pub knowledge: &'a Knowledge<'a>,
    pub engine: &'a LandingEngine,
    /// The lowest mass the carried propellant allows, kg (the dry mass when it is known;
    /// sizing passes a floor and sizes the propellant from what was burned).
    pub carried_min_mass_kg: f64,
    pub opts: &'a LandingOptions,
}

impl<'a> Lander<'a> {
    /// The landing problem seen from state `y`: thrust bounds and full-thrust I_SP
    /// conservative over the ambient pressures between here and the ground (in the vehicle's
    /// own atmosphere model), the upper bound `thrust_fraction` of the available maximum.
    fn problem_at(
        &self,
        y: &State,
        cd_area_m2: f64,
        min_mass_kg: f64,
        thrust_fraction: f64,
    ) -> LandingProblem<'a> {
        let Lander {
            flight,
            knowledge: k,
            engine,
            opts,
            ..
        } = *self;
        let (_, h_true, v_true) = local_frame(flight, y);
        let (h, vloc) = k.navigation.navigated(h_true, v_true);
        let atm: &'a dyn Atmosphere = k.atmosphere.unwrap_or(flight.atmosphere);
        let p_here = atm.state(h.max(0.0)).p_pa;
        let p_ground = atm.state(0.0).p_pa;
        let (lo_h, hi_h) = engine.thrust_range(p_here);
        let (lo_g, hi_g) = engine.thrust_range(p_ground);
        let drag = (opts.guidance_drag && cd_area_m2 > 0.0).then_some(GuidanceDrag {
            cd_area_m2,
            atmosphere: atm,
        });
        let thrust_max_n = thrust_fraction * hi_h.min(hi_g);
        LandingProblem {
            mass_kg: y.mass_kg(),
            min_mass_kg,
            position_m: [0.0, 0.0, h.max(0.0)],
            velocity_m_s: vloc,
            gravity_m_s2: flight.planet.g_at_altitude(h.max(0.0)),
            thrust_min_n: lo_h.max(lo_g).min(thrust_max_n),
            thrust_max_n,
            isp_s: engine
                .isp_eff_full_s(p_here)
                .min(engine.isp_eff_full_s(p_ground)),
            pointing_max_rad: opts.pointing_max_deg.to_radians(),
            drag,
            target_m: None,
            glide_slope_rad: opts.glide_slope_deg.map(f64::to_radians),
            vertical_descent_fraction: opts.vertical_descent_fraction,
            t_f_hint_s: None,
        }
    }

    /// Solve the landing guidance from state `y` (no flight) with the guidance drag area
    /// `cd_area_m2`, planning at `thrust_fraction` of the available maximum thrust.
    pub fn plan(
        &self,
        y: &State,
        cd_area_m2: f64,
        thrust_fraction: f64,
        t_f_hint_s: Option<f64>,
    ) -> Result<GuidanceSolution> {
        self.replan(
            y,
            cd_area_m2,
            thrust_fraction,
            t_f_hint_s,
            &self.opts.guidance_settings(),
        )
    }

    /// [`Lander::plan`] with the guidance's `settings` (a closed-loop re-solve's are
    /// [`LandingOptions::resolve_settings`]).
    fn replan(
        &self,
        y: &State,
        cd_area_m2: f64,
        thrust_fraction: f64,
        t_f_hint_s: Option<f64>,
        settings: &GuidanceSettings,
    ) -> Result<GuidanceSolution> {
        let min_mass = min_mass_at(y, self.engine, self.carried_min_mass_kg);
        if !(min_mass < y.mass_kg()) {
            return Err(TrajError::LandingInfeasible(
                "no propellant left for the landing (stored oxidizer exhausted)".into(),
            ));
        }
        let mut p = self.problem_at(y, cd_area_m2, min_mass, thrust_fraction);
        p.t_f_hint_s = t_f_hint_s;
        guidance::solve(&p, settings)
    }
}

/// Lowest mass a landing from `y` may reach: the stored oxidizer bounds an ABSRP landing;
/// a rocket is bounded by `carried_min_mass_kg`.
fn min_mass_at(y: &State, engine: &LandingEngine, carried_min_mass_kg: f64) -> f64 {
    match engine.of() {
        Some(of) => (y.mass_kg() - y.oxidizer_stored_kg().max(0.0) * (1.0 + of) / of)
            .max(carried_min_mass_kg),
        None => carried_min_mass_kg,
    }
}

/// Solve the landing guidance from state `y` (no flight), planning inside the thrust margin
/// of `opts` with the true state and atmosphere.
pub fn plan_from(
    flight: &Flight,
    y: &State,
    engine: &LandingEngine,
    cd_area_m2: f64,
    carried_min_mass_kg: f64,
    opts: &LandingOptions,
    t_f_hint_s: Option<f64>,
) -> Result<GuidanceSolution> {
    Lander {
        flight,
        knowledge: &Knowledge::default(),
        engine,
        carried_min_mass_kg,
        opts,
    }
    .plan(y, cd_area_m2, opts.thrust_margin, t_f_hint_s)
}

/// The guidance's drag model for a landing from `y`: C_D at that Mach number times the
/// reference area (constant over the landing).
pub fn guidance_cd_area(flight: &Flight, k: &Knowledge, y: &State) -> f64 {
    let (_, h, vl) = local_frame(flight, y);
    let speed = (vl[0] * vl[0] + vl[1] * vl[1] + vl[2] * vl[2]).sqrt();
    let atm = k.atmosphere.unwrap_or(flight.atmosphere);
    let mach = speed / atm.state(h.max(0.0)).sound_speed_m_s;
    flight.aeroshell.cd_at(mach) * flight.aeroshell.reference_area_m2
}

/// Fly the closed-loop landing from state `y0` at time `t0_s` with perfect knowledge.
/// `carried_min_mass_kg`: the lowest mass the carried propellant allows (the dry mass when it
/// is known; sizing passes a floor and sizes the propellant from what was burned).
pub fn fly_landing(
    flight: &Flight,
    y0: &State,
    t0_s: f64,
    engine: &LandingEngine,
    carried_min_mass_kg: f64,
    opts: &LandingOptions,
    t_max_s: f64,
) -> Result<LandingFlight> {
    Lander {
        flight,
        knowledge: &Knowledge::default(),
        engine,
        carried_min_mass_kg,
        opts,
    }
    .fly(y0, t0_s, t_max_s)
}

/// One guidance cycle's plan: inside the thrust margin, else at full thrust (the reserve),
/// each with the terminal vertical descent or, when that is infeasible, without it; else
/// infeasible (the caller flies maximum braking).
/// The flag: the plan keeps the terminal vertical descent.
enum CyclePlan {
    Margin(GuidanceSolution, bool),
    FullThrust(GuidanceSolution, bool),
    Infeasible(String),
}

impl Lander<'_> {
    /// Fly the closed-loop landing from state `y0` at time `t0_s`. Every cycle the guidance is
    /// solved from the navigated state inside the thrust margin; when that is infeasible it is
    /// solved at full thrust (spending the reserve), and when even that is infeasible the
    /// vehicle brakes at full thrust against its velocity for `fallback_braking_s` and tries
    /// again, up to `max_fallbacks` times.
    pub fn fly(&self, y0: &State, t0_s: f64, t_max_s: f64) -> Result<LandingFlight> {
        let Lander {
            flight,
            knowledge: k,
            engine,
            opts,
            ..
        } = *self;
        opts.validate()?;
        let (_, h0, vl0) = local_frame(flight, y0);
        let speed0 = (vl0[0] * vl0[0] + vl0[1] * vl0[1] + vl0[2] * vl0[2]).sqrt();
        let mach0 = speed0 / flight.atmosphere.state(h0.max(0.0)).sound_speed_m_s;
        // the guidance's drag model is constant: C_D at the ignition Mach number
        let cd_area = guidance_cd_area(flight, k, y0);
        let stored = engine.of().is_some();
        let (saturated, p_cmd) = match engine {
            LandingEngine::StoredAbsrp(e) => {
                (e.clamped, e.levels.last().map_or(f64::NAN, |l| l.p_comb_pa))
            }
            LandingEngine::Rocket { .. } => (false, f64::NAN),
        };
        let mut out = LandingFlight {
            trajectory: Trajectory {
                samples: vec![],
                events: vec![],
                final_state: *y0,
                final_time_s: t0_s,
                steps: 0,
                rejected: 0,
            },
            landed: false,
            reason: String::new(),
            touchdown_vertical_m_s: f64::NAN,
            touchdown_horizontal_m_s: f64::NAN,
            start_altitude_m: h0,
            start_speed_m_s: speed0,
            start_mach: mach0,
            duration_s: 0.0,
            propellant_kg: 0.0,
            stored_oxidizer_kg: 0.0,
            first_plan: None,
            guidance_solves: 0,
            socp_solves: 0,
            max_relaxation_gap: 0.0,
            max_drag_residual_m_s2: 0.0,
            thrust_margin: opts.thrust_margin,
            full_thrust_plans: 0,
            plans_without_vertical_descent: 0,
            fallbacks: 0,
            engine_saturated: saturated,
            p_comb_command_pa: p_cmd,
        };
        let (mut y, mut t) = (*y0, t0_s);
        let mut hint: Option<f64> = None;
        // the terminal vertical descent is given up before the thrust reserve is spent
        let without_vertical = LandingOptions {
            vertical_descent_fraction: 0.0,
            ..*opts
        };
        let mut variants = vec![(opts.thrust_margin, opts)];
        if opts.vertical_descent_fraction > 0.0 {
            variants.push((opts.thrust_margin, &without_vertical));
        }
        if opts.thrust_margin < 1.0 {
            variants.push((1.0, opts));
            if opts.vertical_descent_fraction > 0.0 {
                variants.push((1.0, &without_vertical));
            }
        }
        // the first variant is solved near the previous plan's time to go (a narrow feasibility
        // scan), the others over the whole range, as is the first again when none of them lands
        // (fallback variants stay unhinted: a shorter hinted reserve plan can steer a marginal
        // state into the ground, see `an_infeasible_plan_inside_the_margin_falls_back_and_lands`).
        // `resolve`: a plan was flown before (a closed-loop re-solve's settings; the first plan
        // is solved to the guidance's full tolerances)
        let plan_at =
            |y: &State, hint: Option<f64>, hold: bool, resolve: bool| -> Result<CyclePlan> {
                let mut first_why = None;
                let mut attempts: Vec<(usize, Option<f64>)> = vec![(0, hint)];
                attempts.extend((1..variants.len()).map(|i| (i, None)));
                if hint.is_some() {
                    attempts.push((0, None));
                }
                for (i, h) in attempts {
                    let (frac, o) = variants[i];
                    let settings = if resolve {
                        o.resolve_settings(hold && h.is_some())
                    } else {
                        o.guidance_settings()
                    };
                    match (Lander { opts: o, ..*self }).replan(y, cd_area, frac, h, &settings) {
                        Ok(p) => {
                            let vertical =
                                o.vertical_descent_fraction == opts.vertical_descent_fraction;
                            return Ok(if frac < 1.0 || opts.thrust_margin >= 1.0 {
                                CyclePlan::Margin(p, vertical)
                            } else {
                                CyclePlan::FullThrust(p, vertical)
                            });
                        }
                        // the reason reported is that of a whole-range search
                        Err(TrajError::LandingInfeasible(why)) if h.is_none() => {
                            first_why.get_or_insert(why);
                        }
                        // a plan whose drag model does not settle is not flown: the next variant is
                        Err(e @ TrajError::DragNotConverged { .. }) if h.is_none() => {
                            first_why.get_or_insert(e.to_string());
                        }
                        Err(
                            TrajError::LandingInfeasible(_) | TrajError::DragNotConverged { .. },
                        ) => {}
                        Err(e) => return Err(e),
                    }
                }
                Ok(CyclePlan::Infeasible(first_why.unwrap_or_default()))
            };
        // re-solves since the last final-time search
        let mut since_search = 0usize;
        loop {
            let hold = hint.is_some() && since_search + 1 < opts.full_search_every;
            let cycle = plan_at(&y, hint, hold, out.guidance_solves > 0)?;
            since_search = if hold { since_search + 1 } else { 0 };
            if let CyclePlan::Margin(_, false) | CyclePlan::FullThrust(_, false) = cycle {
                out.plans_without_vertical_descent += 1;
            }
            let plan = match cycle {
                CyclePlan::Margin(p, _) => p,
                CyclePlan::FullThrust(p, _) => {
                    out.full_thrust_plans += 1;
                    p
                }
                CyclePlan::Infeasible(why) => {
                    let (_, h, vl) = local_frame(flight, &y);
                    let speed = vl.iter().map(|c| c * c).sum::<f64>().sqrt();
                    if out.fallbacks >= opts.max_fallbacks {
                        out.reason = format!(
                        "guidance infeasible: cannot land from {h:.0} m at {:.1} m/s horizontal, \
                         {:.1} m/s vertical ({:.1} s into the landing, {} braking fallbacks): \
                         {why}",
                        (vl[0] * vl[0] + vl[1] * vl[1]).sqrt(),
                        vl[2],
                        t - t0_s,
                        out.fallbacks
                    );
                        break;
                    }
                    // maximum braking, then solve again; a vehicle braked to (near) rest above
                    // the ground whose minimum thrust exceeds its weight cannot descend under
                    // power: it cuts the engine and falls for the same time instead
                    out.fallbacks += 1;
                    hint = None;
                    let coast = speed < FALLBACK_COAST_SPEED_M_S;
                    let mut stops = vec![Stop::Duration(opts.fallback_braking_s)];
                    if !coast {
                        stops.push(Stop::SpeedBelow(1.0));
                    }
                    if stored && !coast {
                        stops.push(Stop::OxidizerStoredBelow(0.0));
                    }
                    let brake = Phase {
                        name: "landing".into(),
                        propulsion: if coast {
                            Propulsion::None
                        } else {
                            Propulsion::Landing(Box::new(LandingThrust {
                                engine: engine.clone(),
                                steering: Steering::Retrograde(1.0),
                            }))
                        },
                        bank: None,
                        stops,
                    };
                    let tr = flight.fly_state(&y, t, std::slice::from_ref(&brake), t_max_s)?;
                    out.trajectory.append(tr);
                    y = out.trajectory.final_state;
                    t = out.trajectory.final_time_s;
                    match out
                        .trajectory
                        .events
                        .last()
                        .map(|e| (e.what.clone(), e.stop))
                    {
                        Some((w, _)) if w == "ground" => break,
                        Some((_, Some(Stop::OxidizerStoredBelow(_)))) => {
                            let (_, h, _) = local_frame(flight, &y);
                            out.reason = format!(
                                "propellant exhausted: the stored oxidizer ran out {h:.0} m above \
                             the ground at {:.1} m/s while braking",
                                y.velocity_m_s().norm()
                            );
                            break;
                        }
                        _ => continue,
                    }
                }
            };
            out.guidance_solves += 1;
            out.socp_solves += plan.socp_solves;
            out.max_relaxation_gap = out.max_relaxation_gap.max(plan.relaxation_gap);
            out.max_drag_residual_m_s2 = out.max_drag_residual_m_s2.max(plan.drag_residual_m_s2);
            // re-solve more often as the ground nears (a third of the time to go, not below
            // 0.5 s) until the plan has less than final_lock_s to go
            let last = plan.t_f_s <= opts.final_lock_s;
            let interval = opts
                .resolve_interval_s
                .min((plan.t_f_s / 3.0).max(0.5))
                .min(plan.t_f_s);
            hint = Some(plan.t_f_s - interval);
            let segment = if last {
                plan.t_f_s + opts.terminal_max_s
            } else {
                interval
            };
            let (basis, _, _) = local_frame(flight, &y);
            if out.first_plan.is_none() {
                out.first_plan = Some(plan.clone());
            }
            let mut stops = vec![Stop::Duration(segment)];
            if last {
                // engine cut-off once a free fall touches down softly (lets an engine whose
                // minimum thrust exceeds the weight land instead of climbing)
                stops.push(Stop::SoftFallWithin {
                    vertical_m_s: CUTOFF_FRACTION * opts.touchdown_vertical_m_s,
                    horizontal_m_s: CUTOFF_FRACTION * opts.touchdown_horizontal_m_s,
                });
            }
            if stored {
                stops.push(Stop::OxidizerStoredBelow(0.0));
            }
            let phase = Phase {
                name: "landing".into(),
                propulsion: Propulsion::Landing(Box::new(LandingThrust {
                    engine: engine.clone(),
                    steering: Steering::Plan {
                        t0_s: t,
                        plan: Arc::new(plan),
                        basis,
                        terminal_rate_m_s: opts.terminal_rate_m_s,
                        navigation: k.navigation,
                        tracking_rad_s: opts.tracking_bandwidth_rad_s,
                    },
                })),
                bank: None,
                stops,
            };
            let tr = flight.fly_state(&y, t, std::slice::from_ref(&phase), t_max_s)?;
            out.trajectory.append(tr);
            y = out.trajectory.final_state;
            t = out.trajectory.final_time_s;
            let last_event = out.trajectory.events.last();
            let (what, stop) = (
                last_event.map(|e| e.what.clone()).unwrap_or_default(),
                last_event.and_then(|e| e.stop),
            );
            match (what.as_str(), stop) {
                ("ground", _) => break,
                ("time limit", _) => {
                    out.reason = "the flight time limit was reached during the landing".into();
                    break;
                }
                (_, Some(Stop::SoftFallWithin { .. })) => {
                    // engine off: fall to the ground
                    let coast = Phase {
                        name: "cut-off".into(),
                        propulsion: Propulsion::None,
                        bank: None,
                        stops: vec![Stop::Duration(opts.terminal_max_s)],
                    };
                    let tr = flight.fly_state(&y, t, std::slice::from_ref(&coast), t_max_s)?;
                    out.trajectory.append(tr);
                    y = out.trajectory.final_state;
                    t = out.trajectory.final_time_s;
                    break;
                }
                (_, Some(Stop::OxidizerStoredBelow(_))) => {
                    let (_, h, _) = local_frame(flight, &y);
                    out.reason = format!(
                        "propellant exhausted: the stored oxidizer ran out {h:.0} m above the \
                     ground at {:.1} m/s",
                        y.velocity_m_s().norm()
                    );
                    break;
                }
                _ if last => {
                    let (_, h, _) = local_frame(flight, &y);
                    out.reason = format!(
                        "still {h:.1} m above the ground {:.0} s after the plan ended (minimum \
                     thrust above weight?)",
                        opts.terminal_max_s
                    );
                    break;
                }
                _ => {}
            }
        }
        // the re-solve intervals are not events of the flight
        out.trajectory
            .events
            .retain(|e| !matches!(e.stop, Some(Stop::Duration(_))));
        let (_, h, vl) = local_frame(flight, &y);
        out.touchdown_vertical_m_s = -vl[2];
        out.touchdown_horizontal_m_s = (vl[0] * vl[0] + vl[1] * vl[1]).sqrt();
        out.duration_s = t - t0_s;
        out.propellant_kg = y0.mass_kg() - y.mass_kg();
        out.stored_oxidizer_kg = y0.oxidizer_stored_kg() - y.oxidizer_stored_kg();
        if out.reason.is_empty() {
            if h > 0.5 {
                out.reason = format!("the landing ended {h:.1} m above the ground");
            } else if out.touchdown_vertical_m_s.abs() > opts.touchdown_vertical_m_s
                || out.touchdown_horizontal_m_s > opts.touchdown_horizontal_m_s
            {
                out.reason = format!(
                "touchdown too fast: {:.2} m/s vertical, {:.2} m/s horizontal (limits {} and {} \
                 m/s)",
                out.touchdown_vertical_m_s,
                out.touchdown_horizontal_m_s,
                opts.touchdown_vertical_m_s,
                opts.touchdown_horizontal_m_s
            );
            } else {
                out.landed = true;
            }
        }
        Ok(out)
    }
}
