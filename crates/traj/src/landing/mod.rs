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

pub use engine::{LandingEngine, LandingFlow, StoredOxidizerEngine, ThrottleLevel};

use crate::atmosphere::Atmosphere;
use crate::error::{Result, TrajError};
use crate::guidance::{self, GuidanceDrag, GuidanceSettings, GuidanceSolution, LandingProblem};
use crate::sim::{
    ix, EventRecord, Flight, Initial, LandingThrust, Phase, Propulsion, Sample, State, Steering,
    Stop, Trajectory, VehicleState,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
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

/// Settings of a flown landing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LandingOptions {
    /// Guidance time intervals N.
    pub guidance_nodes: usize,
    /// Interval between guidance solves from the flown state, s.
    pub resolve_interval_s: f64,
    /// No re-solve once the plan has less than this to go, s.
    pub final_lock_s: f64,
    /// Largest thrust angle from the local vertical, deg.
    pub pointing_max_deg: f64,
    /// Lowest throttle: fraction of full thrust (rocket) or of full combustion pressure
    /// (ABSRP on stored oxidizer). An assumption (deep-throttling engines reach 0.1–0.2;
    /// 0.4 keeps the engine well inside its tested range).
    pub throttle_min: f64,
    pub touchdown_vertical_m_s: f64,
    pub touchdown_horizontal_m_s: f64,
    /// Descent rate of the terminal phase after the plan's end, m/s.
    pub terminal_rate_m_s: f64,
    /// Longest terminal phase, s.
    pub terminal_max_s: f64,
    /// Drag in the guidance model (the simulation always flies it).
    pub guidance_drag: bool,
    /// Stored oxidizer carried beyond what the ignition screen's full-thrust burn needs, as a
    /// fraction (sizing of ABSRP-Only; a design choice, not from the thesis).
    pub stored_oxidizer_margin: f64,
    /// Fraction of the available maximum thrust the guidance and the ignition predictor plan
    /// with; the rest is the reserve that absorbs dispersions (Açıkmeşe & Ploen 2007 plan
    /// within 0.8 T_max; Apollo braked at ~92.5 % with guidance asking for more). 1: no margin
    /// (the thesis's full-thrust burn).
    pub thrust_margin: f64,
    /// Interval of the ignition predictor's cycles during the descent (`ignition = "guided"`), s.
    pub ignition_cycle_s: f64,
    /// The guided ignition fires at the latest the predictor's burn at `thrust_margin` stops
    /// the vehicle this far above the ground, m (Noyes & Mease: an altitude trigger with a
    /// margin above the minimum; the value is an assumption: ~8 s of terminal descent at
    /// 60 m/s).
    pub ignition_altitude_margin_m: f64,
    /// On an infeasible re-solve the landing flies maximum braking (full thrust against the
    /// velocity) for this long and solves again, s.
    pub fallback_braking_s: f64,
    /// Most fallback segments per landing before the run is given up.
    pub max_fallbacks: usize,
}

impl Default for LandingOptions {
    fn default() -> Self {
        Self {
            guidance_nodes: 40,
            resolve_interval_s: 2.0,
            final_lock_s: 1.5,
            pointing_max_deg: 90.0,
            throttle_min: 0.4,
            touchdown_vertical_m_s: 2.0,
            touchdown_horizontal_m_s: 1.0,
            terminal_rate_m_s: 1.0,
            terminal_max_s: 60.0,
            guidance_drag: true,
            stored_oxidizer_margin: 0.1,
            thrust_margin: 0.8,
            ignition_cycle_s: 1.0,
            ignition_altitude_margin_m: 500.0,
            fallback_braking_s: 1.0,
            max_fallbacks: 30,
        }
    }
}

impl LandingOptions {
    pub fn validate(&self) -> Result<()> {
        let chk = check;
        let n = self.guidance_nodes as f64;
        chk(
            "landing.guidance_nodes",
            n,
            (4..=400).contains(&self.guidance_nodes),
            "must be in 4..=400",
        )?;
        let pos = |v: f64| v > 0.0 && v.is_finite();
        chk(
            "landing.resolve_interval_s",
            self.resolve_interval_s,
            self.resolve_interval_s >= 0.1 && self.resolve_interval_s.is_finite(),
            "must be >= 0.1 s",
        )?;
        chk(
            "landing.final_lock_s",
            self.final_lock_s,
            self.final_lock_s >= 0.0 && self.final_lock_s.is_finite(),
            "must be >= 0 s",
        )?;
        chk(
            "landing.pointing_max_deg",
            self.pointing_max_deg,
            (0.0..=180.0).contains(&self.pointing_max_deg),
            "must be in 0..=180",
        )?;
        chk(
            "landing.throttle_min",
            self.throttle_min,
            self.throttle_min > 0.0 && self.throttle_min <= 1.0,
            "must be in (0, 1]",
        )?;
        chk(
            "landing.touchdown_vertical_m_s",
            self.touchdown_vertical_m_s,
            pos(self.touchdown_vertical_m_s),
            "must be > 0",
        )?;
        chk(
            "landing.touchdown_horizontal_m_s",
            self.touchdown_horizontal_m_s,
            pos(self.touchdown_horizontal_m_s),
            "must be > 0",
        )?;
        chk(
            "landing.terminal_rate_m_s",
            self.terminal_rate_m_s,
            pos(self.terminal_rate_m_s),
            "must be > 0",
        )?;
        chk(
            "landing.stored_oxidizer_margin",
            self.stored_oxidizer_margin,
            (0.0..=2.0).contains(&self.stored_oxidizer_margin),
            "must be in 0..=2",
        )?;
        chk(
            "landing.thrust_margin",
            self.thrust_margin,
            self.thrust_margin >= 0.3 && self.thrust_margin <= 1.0,
            "must be in [0.3, 1] (the fraction of the maximum thrust the guidance plans with)",
        )?;
        chk(
            "landing.ignition_cycle_s",
            self.ignition_cycle_s,
            self.ignition_cycle_s >= 0.05 && self.ignition_cycle_s <= 10.0,
            "must be in [0.05, 10] s",
        )?;
        chk(
            "landing.ignition_altitude_margin_m",
            self.ignition_altitude_margin_m,
            self.ignition_altitude_margin_m >= 0.0 && self.ignition_altitude_margin_m <= 20_000.0,
            "must be in [0, 20000] m",
        )?;
        chk(
            "landing.fallback_braking_s",
            self.fallback_braking_s,
            self.fallback_braking_s >= 0.1 && self.fallback_braking_s <= 30.0,
            "must be in [0.1, 30] s",
        )?;
        chk(
            "landing.max_fallbacks",
            self.max_fallbacks as f64,
            self.max_fallbacks <= 1000,
            "must be in 0..=1000",
        )?;
        chk(
            "landing.terminal_max_s",
            self.terminal_max_s,
            pos(self.terminal_max_s) && self.terminal_max_s <= 3600.0,
            "must be in (0, 3600] s",
        )
    }

    fn guidance_settings(&self) -> GuidanceSettings {
        GuidanceSettings {
            nodes: self.guidance_nodes,
            ..GuidanceSettings::default()
        }
    }
}

/// What a flown landing reports: the one landing report of the toolkit (a mission's
/// `[landing]`, a sized design's verification flight, a Monte Carlo run).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LandingReport {
    pub landed: bool,
    /// Why it did not land (empty when it landed).
    pub reason: String,
    pub ignition_t_s: f64,
    pub start_altitude_m: f64,
    pub start_speed_m_s: f64,
    pub start_mach: f64,
    pub duration_s: f64,
    /// Propellant burned (all of it, carried and stored), kg.
    pub propellant_kg: f64,
    /// Of which stored oxidizer, kg.
    pub stored_oxidizer_kg: f64,
    /// Tank pressure of the stored oxidizer an ABSRP landing burns (NaN for a rocket), Pa.
    pub tank_pressure_pa: f64,
    /// Propellant of the first guidance plan (from ignition), kg.
    pub planned_propellant_kg: f64,
    pub touchdown_vertical_m_s: f64,
    pub touchdown_horizontal_m_s: f64,
    pub guidance_solves: usize,
    pub socp_solves: usize,
    /// Largest relaxation gap of any guidance solve.
    pub max_relaxation_gap: f64,
    /// Fraction of the maximum thrust the guidance planned with.
    #[serde(default = "one")]
    pub thrust_margin: f64,
    /// Re-solves infeasible inside the margin that found a plan at full thrust, and maximum-
    /// braking segments flown when even that failed.
    #[serde(default)]
    pub full_thrust_plans: usize,
    #[serde(default)]
    pub fallbacks: usize,
    /// Which rule ignited the landing ("propellant minimum", "altitude margin", "end of
    /// phase", "latest screen"; empty when it did not ignite).
    #[serde(default)]
    pub ignition_rule: String,
    /// The engine's command reached beyond its propulsion map (the stored-oxidizer engine's
    /// full combustion pressure above the map's last pressure): the map edge was flown, and
    /// this says so.
    #[serde(default)]
    pub engine_saturated: bool,
    /// Full combustion pressure the stored-oxidizer engine asks for (NaN for a rocket), Pa.
    #[serde(default = "nan")]
    pub p_comb_command_pa: f64,
}

fn one() -> f64 {
    1.0
}
fn nan() -> f64 {
    f64::NAN
}

impl LandingReport {
    /// A landing that was not flown, and why (every number NaN or 0).
    pub fn not_flown(reason: String) -> Self {
        Self {
            landed: false,
            reason,
            ignition_t_s: f64::NAN,
            start_altitude_m: f64::NAN,
            start_speed_m_s: f64::NAN,
            start_mach: f64::NAN,
            duration_s: 0.0,
            propellant_kg: 0.0,
            stored_oxidizer_kg: 0.0,
            tank_pressure_pa: f64::NAN,
            planned_propellant_kg: f64::NAN,
            touchdown_vertical_m_s: f64::NAN,
            touchdown_horizontal_m_s: f64::NAN,
            guidance_solves: 0,
            socp_solves: 0,
            max_relaxation_gap: 0.0,
            thrust_margin: f64::NAN,
            full_thrust_plans: 0,
            fallbacks: 0,
            ignition_rule: String::new(),
            engine_saturated: false,
            p_comb_command_pa: f64::NAN,
        }
    }

    /// The report of a flown landing ignited at `ignition_t_s` (`tank_pressure_pa`: NaN for a
    /// rocket).
    pub fn of_flight(f: &LandingFlight, ignition_t_s: f64, tank_pressure_pa: f64) -> Self {
        Self {
            landed: f.landed,
            reason: f.reason.clone(),
            ignition_t_s,
            start_altitude_m: f.start_altitude_m,
            start_speed_m_s: f.start_speed_m_s,
            start_mach: f.start_mach,
            duration_s: f.duration_s,
            propellant_kg: f.propellant_kg,
            stored_oxidizer_kg: f.stored_oxidizer_kg,
            tank_pressure_pa,
            planned_propellant_kg: f.first_plan.as_ref().map_or(f64::NAN, |p| p.propellant_kg),
            touchdown_vertical_m_s: f.touchdown_vertical_m_s,
            touchdown_horizontal_m_s: f.touchdown_horizontal_m_s,
            guidance_solves: f.guidance_solves,
            socp_solves: f.socp_solves,
            max_relaxation_gap: f.max_relaxation_gap,
            thrust_margin: f.thrust_margin,
            full_thrust_plans: f.full_thrust_plans,
            fallbacks: f.fallbacks,
            ignition_rule: String::new(),
            engine_saturated: f.engine_saturated,
            p_comb_command_pa: f.p_comb_command_pa,
        }
    }
}

/// A flown landing.
#[derive(Debug, Clone)]
pub struct LandingFlight {
    /// The landing burn (from ignition to touchdown or failure).
    pub trajectory: Trajectory,
    pub landed: bool,
    /// Why the landing failed (empty when it landed).
    pub reason: String,
    pub touchdown_vertical_m_s: f64,
    pub touchdown_horizontal_m_s: f64,
    pub start_altitude_m: f64,
    pub start_speed_m_s: f64,
    pub start_mach: f64,
    pub duration_s: f64,
    /// Propellant burned (all of it, carried and stored), kg.
    pub propellant_kg: f64,
    /// Of which stored oxidizer, kg.
    pub stored_oxidizer_kg: f64,
    /// The first plan (from ignition) and what it promised.
    pub first_plan: Option<GuidanceSolution>,
    pub guidance_solves: usize,
    pub socp_solves: usize,
    /// Largest relaxation gap and drag residual of any solve.
    pub max_relaxation_gap: f64,
    pub max_drag_residual_m_s2: f64,
    /// See [`LandingReport`].
    pub thrust_margin: f64,
    pub full_thrust_plans: usize,
    pub fallbacks: usize,
    pub engine_saturated: bool,
    pub p_comb_command_pa: f64,
}

/// What the vehicle knows while it flies the landing: the atmosphere model its guidance plans
/// with and its navigation error. The simulation always flies the true state in the true
/// atmosphere.
#[derive(Clone, Copy, Default)]
pub struct Knowledge<'a> {
    /// The guidance's own atmosphere (None: it knows the true one, as the thesis assumes).
    pub atmosphere: Option<&'a dyn Atmosphere>,
    pub navigation: NavigationError,
}

/// A filter-free navigation error: the navigated altitude is h (1 + `altitude_fraction`) and
/// each local velocity component v_i (1 + `velocity_fraction[i]`) (east, north, up). Errors
/// proportional to the measured quantity model a radar altimeter and Doppler velocimeter whose
/// errors shrink as the vehicle nears the ground and slows (an assumption stated in
/// docs/MONTE_CARLO.md, not a navigation filter).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct NavigationError {
    pub altitude_fraction: f64,
    pub velocity_fraction: [f64; 3],
}

impl NavigationError {
    /// The navigated altitude and local velocity of a true one.
    pub fn navigated(&self, h_m: f64, v_local: [f64; 3]) -> (f64, [f64; 3]) {
        (
            h_m * (1.0 + self.altitude_fraction),
            [0, 1, 2].map(|i| v_local[i] * (1.0 + self.velocity_fraction[i])),
        )
    }
}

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

/// The state the vehicle believes it is in: `y` with the navigated altitude and local
/// velocity of `nav` (horizontal position, mass and the rest unchanged).
pub fn navigated_state(flight: &Flight, y: &State, nav: &NavigationError) -> State {
    if *nav == NavigationError::default() {
        return *y;
    }
    let ([east, north, up], h, vl) = local_frame(flight, y);
    let (h_nav, v_nav) = nav.navigated(h, vl);
    let mut out = *y;
    let r = up * (flight.planet.radius_m + h_nav);
    let v = east * v_nav[0] + north * v_nav[1] + up * v_nav[2];
    out.fixed_rows_mut::<3>(ix::POSITION).copy_from(&r);
    out.fixed_rows_mut::<3>(ix::VELOCITY).copy_from(&v);
    out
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

/// The landing problem seen from state `y` by a vehicle with knowledge `k`: thrust bounds
/// and full-thrust I_SP conservative over the ambient pressures between here and the ground
/// (in its own atmosphere model), the upper bound `thrust_fraction` of the available maximum.
#[allow(clippy::too_many_arguments)]
fn problem_at<'a>(
    flight: &'a Flight,
    k: &Knowledge<'a>,
    y: &State,
    engine: &LandingEngine,
    cd_area_m2: f64,
    min_mass_kg: f64,
    opts: &LandingOptions,
    thrust_fraction: f64,
) -> LandingProblem<'a> {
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
        t_f_hint_s: None,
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
    plan_with(
        flight,
        &Knowledge::default(),
        y,
        engine,
        cd_area_m2,
        carried_min_mass_kg,
        opts,
        opts.thrust_margin,
        t_f_hint_s,
    )
}

/// [`plan_from`] with the vehicle's knowledge `k` and the planning thrust fraction.
#[allow(clippy::too_many_arguments)]
pub fn plan_with(
    flight: &Flight,
    k: &Knowledge,
    y: &State,
    engine: &LandingEngine,
    cd_area_m2: f64,
    carried_min_mass_kg: f64,
    opts: &LandingOptions,
    thrust_fraction: f64,
    t_f_hint_s: Option<f64>,
) -> Result<GuidanceSolution> {
    let min_mass = min_mass_at(y, engine, carried_min_mass_kg);
    if !(min_mass < y.mass_kg()) {
        return Err(TrajError::LandingInfeasible(
            "no propellant left for the landing (stored oxidizer exhausted)".into(),
        ));
    }
    let mut p = problem_at(
        flight,
        k,
        y,
        engine,
        cd_area_m2,
        min_mass,
        opts,
        thrust_fraction,
    );
    p.t_f_hint_s = t_f_hint_s;
    guidance::solve(&p, &opts.guidance_settings())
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
    fly_landing_with(
        flight,
        &Knowledge::default(),
        y0,
        t0_s,
        engine,
        carried_min_mass_kg,
        opts,
        t_max_s,
    )
}

/// One guidance cycle's plan: inside the thrust margin, else at full thrust (the reserve),
/// else None (the caller flies maximum braking).
enum CyclePlan {
    Margin(GuidanceSolution),
    FullThrust(GuidanceSolution),
    Infeasible(String),
}

/// Fly the closed-loop landing from state `y0` at time `t0_s` by a vehicle with knowledge
/// `k`. Every cycle the guidance is solved from the navigated state inside the thrust margin;
/// when that is infeasible it is solved at full thrust (spending the reserve), and when even
/// that is infeasible the vehicle brakes at full thrust against its velocity for
/// `fallback_braking_s` and tries again, up to `max_fallbacks` times.
#[allow(clippy::too_many_arguments)]
pub fn fly_landing_with(
    flight: &Flight,
    k: &Knowledge,
    y0: &State,
    t0_s: f64,
    engine: &LandingEngine,
    carried_min_mass_kg: f64,
    opts: &LandingOptions,
    t_max_s: f64,
) -> Result<LandingFlight> {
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
        fallbacks: 0,
        engine_saturated: saturated,
        p_comb_command_pa: p_cmd,
    };
    let (mut y, mut t) = (*y0, t0_s);
    let mut hint: Option<f64> = None;
    let plan_at = |y: &State, frac: f64, hint: Option<f64>| {
        plan_with(
            flight,
            k,
            y,
            engine,
            cd_area,
            carried_min_mass_kg,
            opts,
            frac,
            hint,
        )
    };
    loop {
        let cycle = match plan_at(&y, opts.thrust_margin, hint) {
            Ok(p) => CyclePlan::Margin(p),
            Err(TrajError::LandingInfeasible(why)) if opts.thrust_margin < 1.0 => {
                match plan_at(&y, 1.0, None) {
                    Ok(p) => CyclePlan::FullThrust(p),
                    Err(TrajError::LandingInfeasible(_)) => CyclePlan::Infeasible(why),
                    Err(e) => return Err(e),
                }
            }
            Err(TrajError::LandingInfeasible(why)) => CyclePlan::Infeasible(why),
            Err(e) => return Err(e),
        };
        let plan = match cycle {
            CyclePlan::Margin(p) => p,
            CyclePlan::FullThrust(p) => {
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
                            steering: Steering::Retrograde,
                        }))
                    },
                    bank: None,
                    stops,
                };
                let tr = flight.fly_state(&y, t, std::slice::from_ref(&brake), t_max_s)?;
                append(&mut out.trajectory, tr);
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
                },
            })),
            bank: None,
            stops,
        };
        let tr = flight.fly_state(&y, t, std::slice::from_ref(&phase), t_max_s)?;
        append(&mut out.trajectory, tr);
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
                append(&mut out.trajectory, tr);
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

/// Append a continuation to a trajectory (its first sample repeats the last one).
fn append(to: &mut Trajectory, tr: Trajectory) {
    let skip = usize::from(!to.samples.is_empty());
    to.samples.extend(tr.samples.into_iter().skip(skip));
    to.events.extend(tr.events);
    to.final_state = tr.final_state;
    to.final_time_s = tr.final_time_s;
    to.steps += tr.steps;
    to.rejected += tr.rejected;
}

/// A full-thrust retrograde burn (gravity turn) from `y`: Some(altitude where the speed falls
/// below 1 m/s, the burn) or None when it reaches the ground first. `respect_storage`: the
/// burn also fails when the stored oxidizer runs out (otherwise the store may go negative,
/// which tells how much the burn needs).
pub fn gravity_turn_burn(
    flight: &Flight,
    y: &State,
    t_s: f64,
    engine: &LandingEngine,
    respect_storage: bool,
    t_max_s: f64,
) -> Result<Option<(f64, Trajectory)>> {
    gravity_turn_burn_at(flight, y, t_s, engine, 1.0, respect_storage, t_max_s)
}

/// [`gravity_turn_burn`] at `thrust_fraction` of the available maximum thrust.
pub fn gravity_turn_burn_at(
    flight: &Flight,
    y: &State,
    t_s: f64,
    engine: &LandingEngine,
    thrust_fraction: f64,
    respect_storage: bool,
    t_max_s: f64,
) -> Result<Option<(f64, Trajectory)>> {
    let mut stops = vec![Stop::SpeedBelow(1.0)];
    if respect_storage && engine.of().is_some() {
        stops.push(Stop::OxidizerStoredBelow(0.0));
    }
    let phase = Phase {
        name: "gravity turn".into(),
        propulsion: Propulsion::Landing(Box::new(LandingThrust {
            engine: engine.clone(),
            steering: if thrust_fraction < 1.0 {
                Steering::RetrogradeAt(thrust_fraction)
            } else {
                Steering::Retrograde
            },
        })),
        bank: None,
        stops,
    };
    let tr = flight.fly_state(y, t_s, std::slice::from_ref(&phase), t_max_s)?;
    let stopped = tr
        .events
        .last()
        .is_some_and(|e: &EventRecord| matches!(e.stop, Some(Stop::SpeedBelow(_))));
    Ok(stopped.then(|| (tr.last().altitude_m, tr)))
}

/// The latest sample of `descent` among `candidates` (increasing indices) from which a
/// gravity-turn burn of `engine` at `thrust_fraction` of its maximum stops the vehicle at
/// least `margin_m` above the ground, and that burn: bisection on the candidates (feasible
/// early, infeasible late). None when even the first candidate cannot stop. A screen over a
/// flown path (sizing's), not a flight rule: the flight rule is [`crate::mission::Ignition::Guided`].
#[allow(clippy::too_many_arguments)]
pub fn latest_ignition(
    flight: &Flight,
    descent: &Trajectory,
    candidates: &[usize],
    engine: &LandingEngine,
    thrust_fraction: f64,
    respect_storage: bool,
    margin_m: f64,
    t_max_s: f64,
) -> Result<Option<(usize, Trajectory)>> {
    if candidates.is_empty() {
        return Ok(None);
    }
    let burn = |k: usize| -> Result<Option<Trajectory>> {
        let s = &descent.samples[candidates[k]];
        let y = state_of_sample(flight, s);
        Ok(gravity_turn_burn_at(
            flight,
            &y,
            s.t_s,
            engine,
            thrust_fraction,
            respect_storage,
            t_max_s,
        )?
        .filter(|(h, _)| *h >= margin_m)
        .map(|(_, tr)| tr))
    };
    let n = candidates.len();
    if let Some(tr) = burn(n - 1)? {
        return Ok(Some((candidates[n - 1], tr)));
    }
    let Some(mut best) = burn(0)? else {
        return Ok(None);
    };
    let (mut lo, mut hi) = (0, n - 1);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        match burn(mid)? {
            Some(tr) => {
                lo = mid;
                best = tr;
            }
            None => hi = mid,
        }
    }
    Ok(Some((candidates[lo], best)))
}
