//! The final-time search and the drag fixed-point around [`super::socp::solve_fixed_tf`].

use super::socp::{solve_fixed_tf, FixedTf, Solved, SolverCache};
use super::{GuidanceSettings, GuidanceSolution, LandingProblem, PlanNode};
use crate::error::{Result, TrajError};

/// Factor between trial final times while bracketing.
const BRACKET_STEP: f64 = 1.25;
/// Intervals of the trial solves of the t_f search (the final solve uses the full count).
const SEARCH_NODES: usize = 10;
/// Relative gap and feasibility tolerance of the trials of the t_f search (their propellant
/// is compared to 1e-3); the final solve's is [`GuidanceSettings::solver_tol`].
const SEARCH_TOL: f64 = 1e-6;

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

/// Factors on the guessed final time tried, in order, until one lands.
const FEASIBILITY_SCAN: [f64; 21] = [
    1.0,
    1.05,
    1.0 / 1.05,
    1.1,
    1.0 / 1.1,
    1.2,
    1.0 / 1.2,
    1.4,
    1.0 / 1.4,
    1.8,
    1.0 / 1.8,
    2.5,
    1.0 / 2.5,
    4.0,
    1.0 / 4.0,
    7.0,
    1.0 / 7.0,
    12.0,
    20.0,
    35.0,
    60.0,
];

/// The same around a hinted final time.
const HINTED_BRACKET_STEP: f64 = 1.05;
/// Factors of [`FEASIBILITY_SCAN`] tried around a hinted final time (1/1.4 to 1.4): a hint is
/// the time to go of a plan one guidance cycle old, so a landing that exists lies near it. A
/// hinted solve that finds none there reports no landing; its caller decides whether to search
/// the whole range ([`crate::landing`] does before it falls back to braking).
const HINTED_SCAN_LEN: usize = 9;
/// Factors on the best final time tried by the final solve, in order.
const FINAL_NEIGHBOURS: [f64; 9] = [
    1.0,
    1.002,
    1.0 / 1.002,
    1.005,
    1.0 / 1.005,
    1.01,
    1.0 / 1.01,
    1.02,
    1.0 / 1.02,
];
/// Step and tolerances of the full-resolution refinement of the final time.
const REFINE_STEP: f64 = 1.02;
const REFINE_FUEL_REL_TOL: f64 = 2e-4;
const REFINE_TF_REL_TOL: f64 = 2e-4;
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
    if let Some(g) = p.glide_slope_rad {
        if !(g >= 0.0 && g < 89.0_f64.to_radians()) {
            return Err(bad(
                "glide_slope_deg",
                g.to_degrees(),
                "must be in [0, 89) deg (elevation above the horizontal)",
            ));
        }
    }
    if !(0.0..=0.5).contains(&p.vertical_descent_fraction) {
        return Err(bad(
            "vertical_descent_fraction",
            p.vertical_descent_fraction,
            "must be in [0, 0.5]",
        ));
    }
    if !(4..=400).contains(&s.nodes) {
        return Err(bad("nodes", s.nodes as f64, "must be in 4..=400"));
    }
    if !(s.solver_tol >= 1e-12 && s.solver_tol <= 1e-3) {
        return Err(bad("solver_tol", s.solver_tol, "must be in [1e-12, 1e-3]"));
    }
    if !(s.drag_tol_m_s2 > 0.0 && s.drag_tol_m_s2.is_finite()) {
        return Err(bad("drag_tol_m_s2", s.drag_tol_m_s2, "must be > 0"));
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
    /// Solver tolerance of the current trials.
    tol: f64,
    last_status: String,
    solvers: SolverCache,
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
            solvers: SolverCache::default(),
            nodes,
            tol: settings.solver_tol,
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
            let r = solve_fixed_tf(
                &mut self.solvers,
                self.p,
                self.nodes,
                t_f,
                &drag,
                self.s.max_solver_iterations,
                self.tol,
            )?;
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

    /// Propellant and its derivative at `t_f` (infinite and NaN: no landing).
    fn fuel(&mut self, t_f: f64) -> Result<Point> {
        let it = self.s.search_drag_iterations;
        let (f, g) = self.trial(t_f, it)?.map_or((f64::INFINITY, f64::NAN), |t| {
            (t.solved.propellant_kg, t.solved.dprop_dtf_kg_s)
        });
        Ok(Point { t: t_f, f, g })
    }
}

/// Solve the fuel-optimal landing: search t_f, converge the drag, return the plan. Errors
/// with [`TrajError::LandingInfeasible`] when no final time gives a landing.
pub fn solve(p: &LandingProblem, settings: &GuidanceSettings) -> Result<GuidanceSolution> {
    validate(p, settings)?;
    if let (true, Some(t)) = (settings.hold_final_time, p.t_f_hint_s) {
        // keep the time to go: one full-resolution solve at the hint
        let mut held = Search::new(p, settings, settings.nodes);
        if t > 0.0 && t.is_finite() {
            if let Some(tr) = held.trial(t, settings.max_drag_iterations)? {
                if p.drag.is_none() || tr.drag_residual <= settings.drag_tol_m_s2 {
                    return Ok(assemble(p, &held, t, tr));
                }
            }
        }
    }
    let mut se = Search::new(p, settings, settings.nodes.min(SEARCH_NODES));
    se.tol = SEARCH_TOL.max(settings.solver_tol);
    // first guess: stop the speed and the fall at the spare thrust
    let v0 = p.velocity_m_s;
    let speed = (v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2]).sqrt();
    let a_max = p.thrust_max_n / p.mass_kg;
    let g = p.gravity_m_s2;
    let fall = (2.0 * p.position_m[2] / g).sqrt();
    let t_guess = match p.t_f_hint_s {
        Some(t) if t > 0.0 && t.is_finite() => t,
        _ if a_max > g => ((speed + (2.0 * g * p.position_m[2]).sqrt()) / (a_max - g)).max(1.0),
        _ => (speed / a_max).max(fall).max(1.0),
    };
    let step = if p.t_f_hint_s.is_some() {
        HINTED_BRACKET_STEP
    } else {
        BRACKET_STEP
    };
    let mut b = minimise(&mut se, settings, t_guess, step)?;
    se.nodes = settings.nodes;
    // a hinted solve (a closed-loop re-solve) starts next to the previous full-resolution
    // plan's time to go and keeps to the coarse search: re-solving every 2 s would otherwise
    // triple the cost of a flown landing
    if settings.refine_final_time && settings.nodes > SEARCH_NODES && p.t_f_hint_s.is_none() {
        // the same search on the full model from the coarse optimum
        let fine = GuidanceSettings {
            fuel_rel_tol: REFINE_FUEL_REL_TOL.min(settings.fuel_rel_tol),
            tf_rel_tol: REFINE_TF_REL_TOL.min(settings.tf_rel_tol),
            ..*settings
        };
        b = minimise(&mut se, &fine, b, REFINE_STEP)?;
    }
    // the best final time at full resolution, drag converged
    se.tol = settings.solver_tol;
    // the search's trials are solved to a looser tolerance (and with the drag held after two
    // iterations): at the edge of the feasible interval the final solve may find none at the
    // best t_f, so the nearest feasible neighbour is taken
    let mut final_trial = None;
    for f in FINAL_NEIGHBOURS {
        if let Some(t) = se.trial(b * f, settings.max_drag_iterations)? {
            b *= f;
            final_trial = Some(t);
            break;
        }
    }
    let Some(final_trial) = final_trial else {
        return Err(TrajError::LandingInfeasible(if p.drag.is_some() {
            format!(
                "no landing near t_f = {b:.2} s once the drag is converged (the search's \
                 trials held the drag of a neighbouring final time)"
            )
        } else {
            format!(
                "no landing near t_f = {b:.2} s at the final solve's tolerance: the feasible \
                 interval of final times is narrower than the search resolved"
            )
        }));
    };
    if p.drag.is_some() && final_trial.drag_residual > settings.drag_tol_m_s2 {
        return Err(TrajError::DragNotConverged {
            iterations: final_trial.drag_iterations,
            residual_m_s2: final_trial.drag_residual,
        });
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
        status: solved.status,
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
        gravity_m_s2: p.gravity_m_s2,
        dprop_dtf_kg_s: solved.dprop_dtf_kg_s,
    }
}

/// One trial of the final-time search: propellant (infinite: no landing) and its derivative.
#[derive(Clone, Copy, Debug)]
struct Point {
    t: f64,
    f: f64,
    g: f64,
}

/// Where the tangents at `l` (falling) and `r` (rising) meet, and their value there: for a
/// convex propellant curve a lower bound of the minimum between them.
fn tangent_meet(l: Point, r: Point) -> Option<(f64, f64)> {
    let dg = r.g - l.g;
    (dg > 0.0).then(|| {
        let t = (l.f - r.f + r.g * r.t - l.g * l.t) / dg;
        (t, l.f + l.g * (t - l.t))
    })
}

/// The final time of least propellant. The propellant is convex in t_f with a kink-like
/// minimum (steep towards the shortest feasible time, nearly straight beyond), and every trial
/// also gives the derivative (from the duals): once trials fall on both sides of the
/// minimum, the next one goes where their tangents meet (exact for straight branches), and
/// the search stops when the best propellant is within `fuel_rel_tol` of the tangents'
/// lower bound or the bracket is narrower than `tf_rel_tol`. Before that it steps by `step`
/// towards the minimum and bisects towards the edge of the feasible interval.
fn minimise(se: &mut Search, settings: &GuidanceSettings, t_guess: f64, step: f64) -> Result<f64> {
    // a feasible final time: outwards from the guess, alternately longer and shorter, the
    // steps growing (the feasible interval can be narrow: a closed-loop re-solve near the
    // shortest feasible time, or a landing short of propellant)
    let mut first: Option<Point> = None;
    let mut infeasible = Vec::new();
    let scan = if se.p.t_f_hint_s.is_some() {
        &FEASIBILITY_SCAN[..HINTED_SCAN_LEN]
    } else {
        &FEASIBILITY_SCAN[..]
    };
    for &f in scan {
        let t = t_guess * f;
        let pt = se.fuel(t)?;
        if pt.f.is_finite() {
            first = Some(pt);
            break;
        }
        infeasible.push(t);
    }
    let Some(first) = first else {
        return Err(TrajError::LandingInfeasible(format!(
            "no landing exists from here: every final time from {:.1} s to {:.1} s is infeasible \
             ({} SOCPs, last status {})",
            t_guess * scan.iter().copied().fold(f64::INFINITY, f64::min),
            t_guess * scan.iter().copied().fold(0.0, f64::max),
            se.socp_solves,
            se.last_status
        )));
    };
    // the tried final times nearest the feasible one bound its interval
    let mut inf_below = infeasible
        .iter()
        .copied()
        .filter(|&t| t < first.t)
        .fold(None, |a: Option<f64>, t| Some(a.map_or(t, |a| a.max(t))));
    let mut inf_above = infeasible
        .iter()
        .copied()
        .filter(|&t| t > first.t)
        .fold(None, |a: Option<f64>, t| Some(a.map_or(t, |a| a.min(t))));
    // feasible trials on the falling (g ≤ 0) and rising (g > 0) side of the minimum
    let mut best = first;
    let (mut left, mut right) = (None::<Point>, None::<Point>);
    let place = |pt: Point, left: &mut Option<Point>, right: &mut Option<Point>| {
        if pt.g <= 0.0 {
            if left.is_none_or(|l| pt.t > l.t) {
                *left = Some(pt);
            }
        } else if right.is_none_or(|r| pt.t < r.t) {
            *right = Some(pt);
        }
    };
    place(first, &mut left, &mut right);
    for _ in 0..60 {
        let width_tol = settings.tf_rel_tol * best.t;
        let next = match (left, right) {
            (Some(l), Some(r)) => {
                if r.t - l.t <= width_tol {
                    break;
                }
                let w = r.t - l.t;
                match tangent_meet(l, r) {
                    Some((t, lb)) => {
                        if best.f - lb <= settings.fuel_rel_tol * best.f {
                            break;
                        }
                        t.clamp(l.t + 0.02 * w, r.t - 0.02 * w)
                    }
                    None => 0.5 * (l.t + r.t),
                }
            }
            // the minimum is below the rising trial: step down, or bisect towards the
            // shortest feasible time
            (None, Some(r)) => match inf_below {
                // the tangent at r bounds the propellant down to the last infeasible time
                Some(tb) if r.t - tb <= width_tol => break,
                Some(tb) if r.g * (r.t - tb) <= settings.fuel_rel_tol * r.f => break,
                Some(tb) => 0.5 * (tb + r.t),
                None => r.t / step,
            },
            // above the falling trial: step up, or bisect towards the longest feasible time
            (Some(l), None) => match inf_above {
                Some(ta) if ta - l.t <= width_tol => break,
                Some(ta) if -l.g * (ta - l.t) <= settings.fuel_rel_tol * l.f => break,
                Some(ta) => 0.5 * (l.t + ta),
                None => l.t * step,
            },
            // both sides dropped (an infeasible trial at a known point): keep the best
            (None, None) => break,
        };
        let pt = se.fuel(next)?;
        if pt.f.is_finite() {
            if pt.f < best.f {
                best = pt;
            }
            place(pt, &mut left, &mut right);
        } else {
            let lo = left
                .into_iter()
                .chain(right)
                .map(|p| p.t)
                .fold(f64::INFINITY, f64::min);
            let hi = left
                .into_iter()
                .chain(right)
                .map(|p| p.t)
                .fold(0.0, f64::max);
            if next < lo {
                inf_below = Some(inf_below.map_or(next, |b| b.max(next)));
            } else if next > hi {
                inf_above = Some(inf_above.map_or(next, |a| a.min(next)));
            } else if best.t < next {
                // no landing between the sides (the drag iterate can do this): keep to the
                // side of the best trial
                right = None;
                inf_above = Some(next);
            } else {
                left = None;
                inf_below = Some(next);
            }
        }
    }
    Ok(best.t)
}
