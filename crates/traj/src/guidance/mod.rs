//! Fuel-optimal powered-landing guidance by lossless convexification (Açıkmeşe & Ploen,
//! JGCD 30(5), 2007; Blackmore, Açıkmeşe & Scharf, JGCD 33(4), 2010), solved as a
//! second-order cone program with Clarabel.
//!
//! # The problem
//!
//! Over a flat, non-rotating planet with constant gravity g (local frame: x east, y north,
//! z up, origin on the ground below the vehicle), from position r₀, velocity v₀ and mass m₀,
//! find the thrust T(t) that lands (z(t_f) = 0, v(t_f) = 0, z(t) ≥ 0) with the least
//! propellant:
//!
//! ```text
//!   max  ln m(t_f)
//!   r' = v,   v' = T/m + g + a_D,   m' = −‖T‖ / (g₀ I_SP)
//!   T_min ≤ ‖T‖ ≤ T_max,   T·ẑ ≥ ‖T‖ cos θ_max,   m(t_f) ≥ m_min
//! ```
//!
//! With z = ln m, u = T/m and the slack σ ≥ ‖u‖ the dynamics become linear
//! (z' = −σ/(g₀ I_SP)); the non-convex lower thrust bound is relaxed to σ ≥ ‖u‖ and the
//! bounds on σ·e^{z} are taken about the reference z₀(t) = ln(m₀ − T_max t/(g₀ I_SP)):
//!
//! ```text
//!   μ_min(t) [1 − δ + δ²/2] ≤ σ ≤ μ_max(t) [1 − δ],   δ = z − z₀(t),   μ = T/m₀(t)
//!   z₀(t) ≤ z ≤ ln(m₀ − T_min t/(g₀ I_SP))
//! ```
//!
//! (both bounds conservative for δ ≥ 0). The relaxation is lossless: at the optimum
//! ‖u‖ = σ; [`GuidanceSolution::relaxation_gap`] reports how tight it came out.
//!
//! Aerodynamic drag a_D = −ρ(z) C_D A ‖v‖ v / (2m) is not convex in the state; it enters as
//! a known acceleration evaluated on the previous solution (a fixed-point iteration on the
//! iterate, converged to [`GuidanceSettings::drag_tol_m_s2`]; iterations and residual are
//! reported). The final time is found by a one-dimensional search (bracket, then golden
//! section) on the propellant, which is unimodal in t_f over the feasible interval.
//!
//! Time is discretised on N equal intervals with the acceleration piecewise linear
//! (first-order hold); position and velocity are then integrated exactly.
//!
//! The 3DOF simulation ([`crate::landing`]) flies the result over the rotating spherical planet
//! with the true atmosphere and engine, re-solving from the flown state at an interval: it,
//! not this model, judges the landing.

mod search;
mod socp;

pub use search::{solve, solve_fixed_final_time, RELAXATION_GAP_TOL};

use crate::atmosphere::Atmosphere;
use serde::Serialize;

/// Standard gravity for I_SP, m/s².
pub use crate::engine::G0_M_S2;

/// Aerodynamic drag seen by the guidance: C_D·A and the atmosphere's density.
#[derive(Clone, Copy)]
pub struct GuidanceDrag<'a> {
    pub cd_area_m2: f64,
    pub atmosphere: &'a dyn Atmosphere,
}

/// One landing problem in the local flat frame (x east, y north, z up; SI).
#[derive(Clone, Copy)]
pub struct LandingProblem<'a> {
    pub mass_kg: f64,
    /// Lowest mass the landing may end at (the propellant available), kg.
    pub min_mass_kg: f64,
    /// Position: horizontal offset from the frame origin and altitude, m.
    pub position_m: [f64; 3],
    pub velocity_m_s: [f64; 3],
    pub gravity_m_s2: f64,
    pub thrust_min_n: f64,
    pub thrust_max_n: f64,
    /// Effective specific impulse of the propellant flow, s.
    pub isp_s: f64,
    /// Largest angle of the thrust from the local vertical, rad (π/2: never pointing down).
    pub pointing_max_rad: f64,
    pub drag: Option<GuidanceDrag<'a>>,
    /// Pinpoint landing site (x, y), m; None: free downrange and crossrange.
    pub target_m: Option<[f64; 2]>,
    /// A final time near the optimum (e.g. the previous plan's time to go), s: the search
    /// then brackets tightly around it.
    pub t_f_hint_s: Option<f64>,
}

/// Discretisation and tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GuidanceSettings {
    /// Time intervals N.
    pub nodes: usize,
    /// Relative width at which the t_f search stops.
    pub tf_rel_tol: f64,
    /// Largest change of the drag acceleration between fixed-point iterates, m/s².
    pub drag_tol_m_s2: f64,
    pub max_drag_iterations: usize,
    /// Drag iterations per trial t_f during the search (the final t_f is converged fully).
    pub search_drag_iterations: usize,
    /// Interior-point iteration cap of one SOCP.
    pub max_solver_iterations: u32,
}

impl Default for GuidanceSettings {
    fn default() -> Self {
        Self {
            nodes: 40,
            tf_rel_tol: 0.01,
            drag_tol_m_s2: 1e-3,
            max_drag_iterations: 20,
            search_drag_iterations: 2,
            max_solver_iterations: 200,
        }
    }
}

/// One node of the plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanNode {
    pub t_s: f64,
    pub position_m: [f64; 3],
    pub velocity_m_s: [f64; 3],
    pub mass_kg: f64,
    /// Thrust vector, N (local frame).
    pub thrust_n: [f64; 3],
    /// Drag acceleration the plan assumed, m/s².
    pub drag_m_s2: [f64; 3],
}

/// A solved landing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GuidanceSolution {
    /// Clarabel's status of the final SOCP ("Solved" or "AlmostSolved").
    pub status: String,
    pub t_f_s: f64,
    pub propellant_kg: f64,
    pub nodes: Vec<PlanNode>,
    /// SOCPs solved (t_f search × drag iterations) and their interior-point iterations.
    pub socp_solves: usize,
    pub solver_iterations: usize,
    /// Interior-point iterations, primal and dual residual of the final SOCP.
    pub final_solver_iterations: u32,
    pub primal_residual: f64,
    pub dual_residual: f64,
    /// Drag fixed-point iterations at the final t_f and the last change of the drag
    /// acceleration, m/s² (0 without drag).
    pub drag_iterations: usize,
    pub drag_residual_m_s2: f64,
    /// max over nodes of (σ − ‖u‖)/σ: zero when the relaxation is lossless.
    pub relaxation_gap: f64,
}

impl GuidanceSolution {
    /// Commanded acceleration u = T/m at time `t_s` from the start (linear between nodes,
    /// held after t_f), m/s²: flown as thrust = (actual mass) · u, so a mass that differs from
    /// the plan's does not change the path.
    pub fn acceleration_at(&self, t_s: f64) -> [f64; 3] {
        let n = self.nodes.len();
        let u = |k: usize| {
            let nd = &self.nodes[k];
            [
                nd.thrust_n[0] / nd.mass_kg,
                nd.thrust_n[1] / nd.mass_kg,
                nd.thrust_n[2] / nd.mass_kg,
            ]
        };
        if t_s <= self.nodes[0].t_s {
            return u(0);
        }
        if t_s >= self.nodes[n - 1].t_s {
            return u(n - 1);
        }
        let dt = self.nodes[1].t_s - self.nodes[0].t_s;
        let k = ((t_s / dt) as usize).min(n - 2);
        let w = (t_s - self.nodes[k].t_s) / dt;
        let (a, b) = (u(k), u(k + 1));
        [
            a[0] + w * (b[0] - a[0]),
            a[1] + w * (b[1] - a[1]),
            a[2] + w * (b[2] - a[2]),
        ]
    }

    /// Thrust vector at time `t_s` from the start (linear between nodes, held after t_f), N.
    pub fn thrust_at(&self, t_s: f64) -> [f64; 3] {
        let n = self.nodes.len();
        if t_s <= self.nodes[0].t_s {
            return self.nodes[0].thrust_n;
        }
        if t_s >= self.nodes[n - 1].t_s {
            return self.nodes[n - 1].thrust_n;
        }
        let dt = self.nodes[1].t_s - self.nodes[0].t_s;
        let k = ((t_s / dt) as usize).min(n - 2);
        let w = (t_s - self.nodes[k].t_s) / dt;
        let (a, b) = (self.nodes[k].thrust_n, self.nodes[k + 1].thrust_n);
        [
            a[0] + w * (b[0] - a[0]),
            a[1] + w * (b[1] - a[1]),
            a[2] + w * (b[2] - a[2]),
        ]
    }
}
