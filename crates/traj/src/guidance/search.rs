//! The final-time search and the drag fixed-point around [`super::socp::solve_fixed_tf`].

use super::socp::{solve_fixed_tf, FixedTf, Solved};
use super::{GuidanceSettings, GuidanceSolution, LandingProblem, PlanNode};
use crate::error::{Result, TrajError};

/// Golden ratio conjugate.
const INV_PHI: f64 = 0.618_033_988_749_894_9;
/// Factor between trial final times while bracketing.
const BRACKET_STEP: f64 = 1.25;
/// Intervals of the trial solves of the t_f search (the final solve uses the full count).
const SEARCH_NODES: usize = 20;

/// A node profile resampled to `n` intervals on normalised time (linear).
fn resample(v: &[[f64; 3]], n: usize) -> Vec<[f64; 3]> {
    let m = v.len() - 1;
    if m == n {
        return v.to_vec();
    }
    (0..=n)
        .map(|k| {
            let x = k as f64 / n as f64 * m as f64;
            let i = (x.floor() as usize).min(m.saturating_sub(1));
            let w = x - i as f64;
            let j = (i + 1).min(m);
            [0, 1, 2].map(|c| v[i][c] + w * (v[j][c] - v[i][c]))
        })
        .collect()
}

/// The same around a hinted final time.
const HINTED_BRACKET_STEP: f64 = 1.05;
/// Largest relative gap σ − ‖u‖ of a plan that can be flown. Where the thrust would rather
/// point below the horizon than brake at its minimum, the relaxation is not lossless (Carson,
/// Açıkmeşe & Blackmore, ACC 2011): the solver then "burns" σ without thrust, which no engine
/// can. Such final times are treated as having no landing, and the search keeps to the final
/// times whose plan is exact.
pub const RELAXATION_GAP_TOL: f64 = 1e-4;

fn bad(field: &'static str, value: f64, expected: &str) -> TrajError {
    TrajError::InvalidInput {
        field,
        value,
        expected: expected.into(),
    }
}

fn validate(p: &LandingProblem, s: &GuidanceSettings) -> Result<()> {
    let fin = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !(p.mass_kg > 0.0 && p.mass_kg.is_finite()) {
        return Err(bad("mass_kg", p.mass_kg, "must be > 0 and finite"));
    }
    if !(p.min_mass_kg > 0.0 && p.min_mass_kg < p.mass_kg) {
        return Err(bad(
            "min_mass_kg",
            p.min_mass_kg,
            "must be > 0 and below the mass (the propellant available must be positive)",
        ));
    }
    if !(fin(&p.position_m) && fin(&p.velocity_m_s)) {
        return Err(bad(
            "state",
            f64::NAN,
            "position and velocity must be finite",
        ));
    }
    if !(p.position_m[2] >= 0.0) {
        return Err(bad("altitude_m", p.position_m[2], "must be >= 0"));
    }
    if !(p.gravity_m_s2 > 0.0 && p.gravity_m_s2.is_finite()) {
        return Err(bad("gravity_m_s2", p.gravity_m_s2, "must be > 0"));
    }
    if !(p.thrust_max_n > 0.0 && p.thrust_max_n.is_finite()) {
        return Err(bad("thrust_max_n", p.thrust_max_n, "must be > 0"));
    }
    if !(p.thrust_min_n >= 0.0 && p.thrust_min_n <= p.thrust_max_n) {
        return Err(bad(
            "thrust_min_n",
            p.thrust_min_n,
            "must be in 0..=thrust_max_n",
        ));
    }
    if !(p.isp_s > 0.0 && p.isp_s.is_finite()) {
        return Err(bad("isp_s", p.isp_s, "must be > 0"));
    }
    if !(p.pointing_max_rad >= 0.0 && p.pointing_max_rad <= std::f64::consts::PI) {
        return Err(bad(
            "pointing_max_rad",
            p.pointing_max_rad,
            "must be in [0, pi] (0: thrust vertical only)",
        ));
    }
    if let Some(d) = p.drag {
        if !(d.cd_area_m2 >= 0.0 && d.cd_area_m2.is_finite()) {
            return Err(bad("cd_area_m2", d.cd_area_m2, "must be >= 0"));
        }
    }
    if let Some(t) = p.target_m {
        if !fin(&t) {
            return Err(bad("target_m", f64::NAN, "must be finite"));
        }
    }
    if !(4..=400).contains(&s.nodes) {
        return Err(bad("nodes", s.nodes as f64, "must be in 4..=400"));
    }
    if !(s.tf_rel_tol > 0.0 && s.tf_rel_tol < 0.5) {
        return Err(bad("tf_rel_tol", s.tf_rel_tol, "must be in (0, 0.5)"));
    }
    Ok(())
}

/// Drag accelerations along a plan, m/s².
fn drag_along(p: &LandingProblem, nodes: &[PlanNode]) -> Vec<[f64; 3]> {
    let Some(d) = p.drag else {
        return vec![[0.0; 3]; nodes.len()];
    };
    nodes
        .iter()
        .map(|nd| {
            let v = nd.velocity_m_s;
            let sp = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let rho = d.atmosphere.state(nd.position_m[2].max(0.0)).rho_kg_m3;
            let k = -0.5 * rho * d.cd_area_m2 * sp / nd.mass_kg;
            [k * v[0], k * v[1], k * v[2]]
        })
        .collect()
}

/// A solve at one t_f with its converged (or capped) drag iteration.
struct Trial {
    solved: Solved,
    drag: Vec<[f64; 3]>,
    drag_iterations: usize,
    drag_residual: f64,
}

struct Search<'p, 'a> {
    p: &'p LandingProblem<'a>,
    s: GuidanceSettings,
    socp_solves: usize,
    solver_iterations: usize,
    /// Drag profile of the latest feasible trial (on the normalised time grid).
    drag_guess: Vec<[f64; 3]>,
    /// Intervals of the current trials (coarser during the t_f search).
    nodes: usize,
    last_status: String,
}

impl<'p, 'a> Search<'p, 'a> {
    fn new(p: &'p LandingProblem<'a>, settings: &GuidanceSettings, nodes: usize) -> Self {
        Self {
            p,
            s: *settings,
            socp_solves: 0,
            solver_iterations: 0,
            drag_guess: vec![[0.0; 3]; settings.nodes + 1],
            last_status: String::new(),
            nodes,
        }
    }

    /// Solve at `t_f` with up to `iterations` drag fixed-point iterations; None: infeasible.
    fn trial(&mut self, t_f: f64, iterations: usize) -> Result<Option<Trial>> {
        let mut drag = resample(&self.drag_guess, self.nodes);
        let mut residual = 0.0;
        let mut last: Option<Solved> = None;
        let mut used = drag.clone();
        let mut it = 0;
        while it < iterations.max(1) {
            it += 1;
            let r = solve_fixed_tf(self.p, self.nodes, t_f, &drag, self.s.max_solver_iterations)?;
            self.socp_solves += 1;
            let solved = match r {
                FixedTf::Solved(s) => *s,
                FixedTf::Infeasible(st) => {
                    self.last_status = format!("{st:?}");
                    // with drag from a neighbouring t_f the problem may still be feasible
                    // from a fresh start; without drag infeasible is final
                    return Ok(None);
                }
            };
            self.solver_iterations += solved.iterations as usize;
            if solved.relaxation_gap > RELAXATION_GAP_TOL {
                self.last_status = format!(
                    "relaxation not tight (gap {:.1e}): minimum thrust would have to point down",
                    solved.relaxation_gap
                );
                return Ok(None);
            }
            used = drag.clone();
            let new = drag_along(self.p, &solved.nodes);
            residual = new
                .iter()
                .zip(&drag)
                .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs()))
                .fold(0.0, f64::max);
            drag = new;
            last = Some(solved);
            if self.p.drag.is_none() || residual <= self.s.drag_tol_m_s2 {
                break;
            }
        }
        let solved = last.expect("at least one iteration ran");
        self.drag_guess = drag;
        Ok(Some(Trial {
            solved,
            drag: used,
            drag_iterations: it,
            drag_residual: residual,
        }))
    }

    fn fuel(&mut self, t_f: f64) -> Result<f64> {
        let it = self.s.search_drag_iterations;
        Ok(self
            .trial(t_f, it)?
            .map_or(f64::INFINITY, |t| t.solved.propellant_kg))
    }
}

/// Solve the fuel-optimal landing: search t_f, converge the drag, return the plan. Errors
/// with [`TrajError::LandingInfeasible`] when no final time gives a landing.
pub fn solve(p: &LandingProblem, settings: &GuidanceSettings) -> Result<GuidanceSolution> {
    validate(p, settings)?;
    let mut se = Search::new(p, settings, settings.nodes.min(SEARCH_NODES));
    // first guess: stop the speed at a mean deceleration of half the spare thrust
    let v0 = p.velocity_m_s;
    let speed = (v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2]).sqrt();
    let a_max = p.thrust_max_n / p.mass_kg;
    let g = p.gravity_m_s2;
    let fall = (2.0 * p.position_m[2] / g).sqrt();
    let t_guess = match p.t_f_hint_s {
        Some(t) if t > 0.0 && t.is_finite() => t,
        _ if a_max > g => {
            ((speed + (2.0 * g * p.position_m[2]).sqrt()) / (0.5 * (a_max - g))).max(1.0)
        }
        _ => (speed / a_max).max(fall).max(1.0),
    };
    let step = if p.t_f_hint_s.is_some() {
        HINTED_BRACKET_STEP
    } else {
        BRACKET_STEP
    };
    // find a feasible final time: up from the guess, then down
    let mut feasible: Option<(f64, f64)> = None;
    let mut t = t_guess;
    for _ in 0..10 {
        let f = se.fuel(t)?;
        if f.is_finite() {
            feasible = Some((t, f));
            break;
        }
        t *= 1.5;
    }
    if feasible.is_none() {
        t = t_guess;
        for _ in 0..6 {
            t /= 1.5;
            let f = se.fuel(t)?;
            if f.is_finite() {
                feasible = Some((t, f));
                break;
            }
        }
    }
    let Some((t1, f1)) = feasible else {
        return Err(TrajError::LandingInfeasible(format!(
            "no landing exists from here: every final time from {:.1} s to {:.1} s is infeasible \
             ({} SOCPs, last status {})",
            t_guess / 1.5f64.powi(6),
            t_guess * 1.5f64.powi(9),
            se.socp_solves,
            se.last_status
        )));
    };
    // bracket the minimum: a < b < c with f(b) below f(a) and f(c)
    let t2 = t1 * step;
    let f2 = se.fuel(t2)?;
    let (a, mut b, c, mut fb) = if f2 < f1 {
        let (mut a, mut b, mut fb) = (t1, t2, f2);
        let mut c = t2 * step;
        let mut fc = se.fuel(c)?;
        for _ in 0..30 {
            if fc >= fb {
                break;
            }
            (a, b, fb) = (b, c, fc);
            c *= step;
            fc = se.fuel(c)?;
        }
        (a, b, c, fb)
    } else {
        let (mut c, mut b, mut fb) = (t2, t1, f1);
        let mut a = t1 / step;
        let mut fa = se.fuel(a)?;
        for _ in 0..30 {
            if fa >= fb {
                break;
            }
            (c, b, fb) = (b, a, fa);
            a /= step;
            fa = se.fuel(a)?;
        }
        (a, b, c, fb)
    };
    // golden section on [a, c]; the best point seen is kept
    let (mut lo, mut hi) = (a, c);
    let mut x1 = hi - INV_PHI * (hi - lo);
    let mut x2 = lo + INV_PHI * (hi - lo);
    let mut f_x1 = se.fuel(x1)?;
    let mut f_x2 = se.fuel(x2)?;
    loop {
        for (x, f) in [(x1, f_x1), (x2, f_x2)] {
            if f < fb {
                (b, fb) = (x, f);
            }
        }
        if hi - lo <= settings.tf_rel_tol * b {
            break;
        }
        if f_x1 <= f_x2 {
            hi = x2;
            (x2, f_x2) = (x1, f_x1);
            x1 = hi - INV_PHI * (hi - lo);
            f_x1 = se.fuel(x1)?;
        } else {
            lo = x1;
            (x1, f_x1) = (x2, f_x2);
            x2 = lo + INV_PHI * (hi - lo);
            f_x2 = se.fuel(x2)?;
        }
    }
    // the best final time at full resolution, drag converged
    se.nodes = settings.nodes;
    let final_trial = match se.trial(b, settings.max_drag_iterations)? {
        Some(t) => t,
        None => {
            return Err(TrajError::LandingInfeasible(format!(
                "the landing at t_f = {b:.2} s became infeasible when its drag was converged"
            )))
        }
    };
    if p.drag.is_some() && final_trial.drag_residual > settings.drag_tol_m_s2 {
        return Err(TrajError::Guidance(format!(
            "drag fixed-point did not converge in {} iterations (last change {:.2e} m/s²)",
            final_trial.drag_iterations, final_trial.drag_residual
        )));
    }
    Ok(assemble(p, &se, b, final_trial))
}

/// The landing at a fixed final time `t_f_s` (drag converged); None when no landing arrives
/// then.
pub fn solve_fixed_final_time(
    p: &LandingProblem,
    settings: &GuidanceSettings,
    t_f_s: f64,
) -> Result<Option<GuidanceSolution>> {
    validate(p, settings)?;
    if !(t_f_s > 0.0 && t_f_s.is_finite()) {
        return Err(bad("t_f_s", t_f_s, "must be > 0"));
    }
    let mut se = Search::new(p, settings, settings.nodes);
    Ok(se
        .trial(t_f_s, settings.max_drag_iterations)?
        .map(|t| assemble(p, &se, t_f_s, t)))
}

fn assemble(p: &LandingProblem, se: &Search, t_f_s: f64, trial: Trial) -> GuidanceSolution {
    let Trial {
        solved,
        drag,
        drag_iterations,
        drag_residual,
    } = trial;
    let mut nodes = solved.nodes;
    for (n, d) in nodes.iter_mut().zip(drag) {
        n.drag_m_s2 = d;
    }
    GuidanceSolution {
        status: format!("{:?}", solved.status),
        t_f_s,
        propellant_kg: solved.propellant_kg,
        nodes,
        socp_solves: se.socp_solves,
        solver_iterations: se.solver_iterations,
        final_solver_iterations: solved.iterations,
        primal_residual: solved.r_prim,
        dual_residual: solved.r_dual,
        drag_iterations: if p.drag.is_some() { drag_iterations } else { 0 },
        drag_residual_m_s2: if p.drag.is_some() { drag_residual } else { 0.0 },
        relaxation_gap: solved.relaxation_gap,
    }
}
