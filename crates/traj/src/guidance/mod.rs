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
//! ‖u‖ = σ; [`crate::guidance::GuidanceSolution::relaxation_gap`] reports how tight it came out.
//!
//! Aerodynamic drag a_D = −ρ(z) C_D A ‖v‖ v / (2m) is not convex in the state; it enters as
//! a known acceleration evaluated on the previous solution (a fixed-point iteration on the
//! iterate, converged to [`crate::guidance::GuidanceSettings::drag_tol_m_s2`]; iterations and residual are
//! reported). The final time is found by a one-dimensional search on the propellant, which
//! is convex and V-shaped in t_f over the feasible interval (a steep branch towards the
//! shortest feasible time, a nearly straight one of gravity loss beyond the optimum): a
//! bracket, then steps to where the secant lines of the two branches meet, which bound the
//! minimum from below. Trial solves use 10 intervals; without a hint the search is then
//! repeated at the full interval count from the coarse optimum (steps of 2 %, to 2·10⁻⁴ of
//! the propellant), and the final solve converges the drag at the full count.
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
    /// Glide slope: the vehicle stays above the cone of this elevation angle (from the
    /// horizontal) about the landing site, altitude ≥ tan γ_gs · horizontal distance
    /// (Açıkmeşe & Ploen 2007, Eq. 7; about the plan's own site when the site is free), rad;
    /// None: only above the ground.
    pub glide_slope_rad: Option<f64>,
    /// Fraction of the plan's duration, at its end, flown vertically: horizontal velocity
    /// zero on the last ⌈fraction · N⌉ + 1 nodes (a terminal vertical descent, so that a
    /// touchdown reached a little early or late errs in vertical speed, not horizontal; 0:
    /// none).
    pub vertical_descent_fraction: f64,
    /// A final time near the optimum (e.g. the previous plan's time to go), s: the search
    /// then brackets tightly around it and looks for a feasible final time only within a
    /// factor 1.4 of it (a hinted solve that finds none there reports no landing).
    pub t_f_hint_s: Option<f64>,
}

/// Discretisation and tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GuidanceSettings {
    /// Time intervals N.
    pub nodes: usize,
    /// Relative width of the t_f bracket at which the search stops.
    pub tf_rel_tol: f64,
    /// The search also stops once the propellant is within this fraction of the propellant
    /// of the best t_f found (a lower bound from the convexity of the propellant in t_f).
    pub fuel_rel_tol: f64,
    /// Largest change of the drag acceleration between fixed-point iterates, m/s².
    pub drag_tol_m_s2: f64,
    pub max_drag_iterations: usize,
    /// Drag iterations per trial t_f during the search (the final t_f is converged fully).
    pub search_drag_iterations: usize,
    /// Interior-point iteration cap of one SOCP.
    pub max_solver_iterations: u32,
    /// Relative gap and feasibility tolerance of the final solve (Clarabel's default 1e-8;
    /// the final-time search's trials use 1e-6 or this, whichever is looser).
    pub solver_tol: f64,
    /// After the coarse final-time search, search again at the full interval count from its
    /// optimum (the coarse optimum can sit up to a few ‰ of propellant off the full model's,
    /// most near the infeasibility edge). Not for hinted solves (closed-loop re-solves).
    pub refine_final_time: bool,
    /// A hinted solve first tries the hint itself as the final time (one full-resolution
    /// solve, drag converged) and searches only when that finds no landing.
    pub hold_final_time: bool,
}

impl Default for GuidanceSettings {
    fn default() -> Self {
        Self {
            nodes: 40,
            tf_rel_tol: 1e-3,
            fuel_rel_tol: 1e-3,
            drag_tol_m_s2: 1e-3,
            max_drag_iterations: 20,
            search_drag_iterations: 2,
            max_solver_iterations: 200,
            solver_tol: 1e-8,
            refine_final_time: true,
            hold_final_time: false,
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

/// How the final SOCP of a solved landing ended: the two Clarabel outcomes the guidance
/// accepts (every other one is an infeasible trial or an error). Serialised by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum GuidanceStatus {
    /// Within the solver's full tolerances.
    Solved,
    /// Within its reduced tolerances (Clarabel's `AlmostSolved`).
    AlmostSolved,
}

impl GuidanceStatus {
    /// The status as written in outputs ("Solved", "AlmostSolved").
    pub fn name(&self) -> &'static str {
        match self {
            Self::Solved => "Solved",
            Self::AlmostSolved => "AlmostSolved",
        }
    }
}

impl std::fmt::Display for GuidanceStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A solved landing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GuidanceSolution {
    /// How the final SOCP ended.
    pub status: GuidanceStatus,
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
    /// The constant gravity of the plan's flat planet, m/s² (for [`Self::reference_at`]).
    pub gravity_m_s2: f64,
    /// d(propellant)/d(t_f) at the solution with the drag held, kg/s (from the SOCP's duals;
    /// zero at an interior optimum, where the search stops, up to its tolerance).
    pub dprop_dtf_kg_s: f64,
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

    /// The planned position and velocity at time `t_s` from the start (local frame, m and
    /// m/s): integrated exactly over the interval from its first node with the first-order
    /// hold of thrust acceleration and drag the program used (held at the last node after
    /// t_f, before the first before 0).
    pub fn reference_at(&self, t_s: f64) -> ([f64; 3], [f64; 3]) {
        let n = self.nodes.len();
        if n < 2 || t_s <= self.nodes[0].t_s {
            return (self.nodes[0].position_m, self.nodes[0].velocity_m_s);
        }
        if t_s >= self.nodes[n - 1].t_s {
            return (self.nodes[n - 1].position_m, self.nodes[n - 1].velocity_m_s);
        }
        let dt = self.nodes[1].t_s - self.nodes[0].t_s;
        let k = ((t_s / dt) as usize).min(n - 2);
        let tau = t_s - self.nodes[k].t_s;
        let acc = |nd: &PlanNode| {
            [0, 1, 2].map(|c| {
                nd.thrust_n[c] / nd.mass_kg
                    + nd.drag_m_s2[c]
                    + if c == 2 { -self.gravity_m_s2 } else { 0.0 }
            })
        };
        let (a, b) = (acc(&self.nodes[k]), acc(&self.nodes[k + 1]));
        let (r0, v0) = (self.nodes[k].position_m, self.nodes[k].velocity_m_s);
        let r = [0, 1, 2].map(|c| {
            r0[c] + v0[c] * tau + a[c] * tau * tau / 2.0 + (b[c] - a[c]) * tau.powi(3) / (6.0 * dt)
        });
        let v = [0, 1, 2].map(|c| v0[c] + a[c] * tau + (b[c] - a[c]) * tau * tau / (2.0 * dt));
        (r, v)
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

/// A plan flown open loop by an integrator over the guidance's flat planet with the true
/// (exponential-table) drag: where and how fast it arrives at t_f.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reflown {
    pub altitude_m: f64,
    pub vertical_speed_m_s: f64,
    pub horizontal_speed_m_s: f64,
    /// Speed at t_f (the touchdown speed when the altitude there is ~0), m/s.
    pub touchdown_speed_m_s: f64,
    pub propellant_kg: f64,
}

/// Fly `plan` open loop (RK4, 10 ms steps) from the problem's initial state: thrust = mass ×
/// the planned acceleration, clamped to the thrust bounds; drag from the atmosphere at the
/// flown altitude and speed (the guidance converged it on its own iterate).
pub fn reflow(p: &LandingProblem, plan: &GuidanceSolution) -> Reflown {
    let alpha = 1.0 / (G0_M_S2 * p.isp_s);
    let deriv = |t: f64, y: &[f64; 7]| -> [f64; 7] {
        let u = plan.acceleration_at(t);
        let m = y[6];
        let mut thrust = [u[0] * m, u[1] * m, u[2] * m];
        let tn = (thrust[0].powi(2) + thrust[1].powi(2) + thrust[2].powi(2)).sqrt();
        let tc = tn.clamp(p.thrust_min_n, p.thrust_max_n);
        if tn > 0.0 {
            for c in &mut thrust {
                *c *= tc / tn;
            }
        }
        let v = [y[3], y[4], y[5]];
        let sp = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let k = match p.drag {
            Some(d) => -0.5 * d.atmosphere.state(y[2].max(0.0)).rho_kg_m3 * d.cd_area_m2 * sp / m,
            None => 0.0,
        };
        [
            v[0],
            v[1],
            v[2],
            thrust[0] / m + k * v[0],
            thrust[1] / m + k * v[1],
            thrust[2] / m + k * v[2] - p.gravity_m_s2,
            -alpha * tc,
        ]
    };
    let mut y = [
        p.position_m[0],
        p.position_m[1],
        p.position_m[2],
        p.velocity_m_s[0],
        p.velocity_m_s[1],
        p.velocity_m_s[2],
        p.mass_kg,
    ];
    let n = (plan.t_f_s / 0.01).ceil().max(1.0) as usize;
    let h = plan.t_f_s / n as f64;
    let add = |a: &[f64; 7], b: &[f64; 7], s: f64| {
        let mut o = *a;
        for i in 0..7 {
            o[i] += s * b[i];
        }
        o
    };
    for i in 0..n {
        let t = i as f64 * h;
        let k1 = deriv(t, &y);
        let k2 = deriv(t + 0.5 * h, &add(&y, &k1, 0.5 * h));
        let k3 = deriv(t + 0.5 * h, &add(&y, &k2, 0.5 * h));
        let k4 = deriv(t + h, &add(&y, &k3, h));
        for c in 0..7 {
            y[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
        }
    }
    let vh = (y[3] * y[3] + y[4] * y[4]).sqrt();
    Reflown {
        altitude_m: y[2],
        vertical_speed_m_s: y[5],
        horizontal_speed_m_s: vh,
        touchdown_speed_m_s: (vh * vh + y[5] * y[5]).sqrt(),
        propellant_kg: p.mass_kg - y[6],
    }
}
