//! What a flown landing reports: the flight itself ([`LandingFlight`]) and the toolkit's one
//! landing report ([`LandingReport`]).

use crate::guidance::GuidanceSolution;
use crate::sim::Trajectory;
use serde::{Deserialize, Serialize};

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
    /// Plans flown without the terminal vertical descent (infeasible with it).
    #[serde(default)]
    pub plans_without_vertical_descent: usize,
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
            plans_without_vertical_descent: 0,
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
            plans_without_vertical_descent: f.plans_without_vertical_descent,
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
    pub plans_without_vertical_descent: usize,
    pub fallbacks: usize,
    pub engine_saturated: bool,
    pub p_comb_command_pa: f64,
}
