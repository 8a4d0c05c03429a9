//! The convexified landing at a fixed final time as one Clarabel SOCP (see the module docs of
//! [`crate::guidance`] for the problem). Variables per node k = 0..=N, in scaled units
//! (velocity unit V, time unit t_f, length V·t_f, acceleration V/t_f; z = ln(m/m₀)):
//! r (3), v (3), z, u (3), σ.

use super::{LandingProblem, PlanNode, G0_M_S2};
use crate::error::{Result, TrajError};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

const NV: usize = 11;
const R: usize = 0;
const V: usize = 3;
const Z: usize = 6;
const U: usize = 7;
const S: usize = 10;

/// Outcome of one fixed-t_f SOCP.
pub(super) enum FixedTf {
    Solved(Box<Solved>),
    /// Clarabel certified infeasibility (or failed to find any solution): no landing at this t_f.
    Infeasible(SolverStatus),
}

pub(super) struct Solved {
    pub status: SolverStatus,
    pub nodes: Vec<PlanNode>,
    pub propellant_kg: f64,
    pub iterations: u32,
    pub r_prim: f64,
    pub r_dual: f64,
    pub relaxation_gap: f64,
}

/// Rows of one cone group: triplets and right-hand side (A x + s = b).
#[derive(Default)]
struct Rows {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Rows {
    fn row(&mut self, entries: &[(usize, f64)], b: f64) {
        let r = self.b.len();
        for &(j, v) in entries {
            if v != 0.0 {
                self.i.push(r);
                self.j.push(j);
                self.v.push(v);
            }
        }
        self.b.push(b);
    }
    fn append(&mut self, other: Rows) {
        let off = self.b.len();
        self.i.extend(other.i.iter().map(|r| r + off));
        self.j.extend(other.j);
        self.v.extend(other.v);
        self.b.extend(other.b);
    }
}

/// Solve the landing at final time `t_f_s` with the drag accelerations `drag` (m/s², one per
/// node; zeros without drag).
pub(super) fn solve_fixed_tf(
    p: &LandingProblem,
    n: usize,
    t_f_s: f64,
    drag: &[[f64; 3]],
    max_iter: u32,
) -> Result<FixedTf> {
    let nodes = n + 1;
    let nx = NV * nodes;
    let x = |k: usize, c: usize| NV * k + c;
    let v0 = p.velocity_m_s;
    let vu = (v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2])
        .sqrt()
        .max((2.0 * p.gravity_m_s2 * p.position_m[2].max(0.0)).sqrt())
        .max(1.0);
    let lu = vu * t_f_s;
    let au = vu / t_f_s;
    let dt = 1.0 / n as f64;
    let g = [0.0, 0.0, -p.gravity_m_s2 / au];
    let alpha = 1.0 / (G0_M_S2 * p.isp_s);
    let alpha_s = alpha * vu;
    let d: Vec<[f64; 3]> = drag
        .iter()
        .map(|a| [a[0] / au, a[1] / au, a[2] / au])
        .collect();

    let mut eq = Rows::default();
    // initial state
    for c in 0..3 {
        eq.row(&[(x(0, R + c), 1.0)], p.position_m[c] / lu);
        eq.row(&[(x(0, V + c), 1.0)], v0[c] / vu);
    }
    eq.row(&[(x(0, Z), 1.0)], 0.0);
    // dynamics, first-order hold on the acceleration
    for k in 0..n {
        for c in 0..3 {
            let gk = g[c] + 0.5 * (d[k][c] + d[k + 1][c]);
            eq.row(
                &[
                    (x(k + 1, V + c), 1.0),
                    (x(k, V + c), -1.0),
                    (x(k, U + c), -0.5 * dt),
                    (x(k + 1, U + c), -0.5 * dt),
                ],
                dt * gk,
            );
            let rk = 0.5 * dt * dt * g[c] + dt * dt / 6.0 * (2.0 * d[k][c] + d[k + 1][c]);
            eq.row(
                &[
                    (x(k + 1, R + c), 1.0),
                    (x(k, R + c), -1.0),
                    (x(k, V + c), -dt),
                    (x(k, U + c), -dt * dt / 3.0),
                    (x(k + 1, U + c), -dt * dt / 6.0),
                ],
                rk,
            );
        }
        eq.row(
            &[
                (x(k + 1, Z), 1.0),
                (x(k, Z), -1.0),
                (x(k, S), 0.5 * alpha_s * dt),
                (x(k + 1, S), 0.5 * alpha_s * dt),
            ],
            0.0,
        );
    }
    // touchdown: on the ground, at rest, optionally at the target
    eq.row(&[(x(n, R + 2), 1.0)], 0.0);
    for c in 0..3 {
        eq.row(&[(x(n, V + c), 1.0)], 0.0);
    }
    if let Some(tg) = p.target_m {
        eq.row(&[(x(n, R), 1.0)], tg[0] / lu);
        eq.row(&[(x(n, R + 1), 1.0)], tg[1] / lu);
    }

    let mut ineq = Rows::default();
    let mut soc = Rows::default();
    let mut cones_soc = Vec::new();
    let cos_point = p.pointing_max_rad.cos();
    let z_min = (p.min_mass_kg / p.mass_kg).ln();
    for k in 0..nodes {
        let t = t_f_s * k as f64 / n as f64;
        // reference mass of a full-thrust burn, kept above the lowest mass
        let m_ref = (p.mass_kg - alpha * p.thrust_max_n * t).max(p.min_mass_kg);
        let z0 = (m_ref / p.mass_kg).ln();
        let m_hi = (p.mass_kg - alpha * p.thrust_min_n * t).max(p.min_mass_kg);
        let z_hi = (m_hi / p.mass_kg).ln();
        let mu_max = p.thrust_max_n / m_ref / au;
        let mu_min = p.thrust_min_n / m_ref / au;
        // σ ≤ μ_max (1 − (z − z₀))
        ineq.row(&[(x(k, S), 1.0), (x(k, Z), mu_max)], mu_max * (1.0 + z0));
        // z₀ ≤ z ≤ z_hi
        ineq.row(&[(x(k, Z), -1.0)], -z0);
        ineq.row(&[(x(k, Z), 1.0)], z_hi.max(z0));
        // above the ground
        ineq.row(&[(x(k, R + 2), -1.0)], 0.0);
        // pointing: u_z ≥ σ cos θ_max
        ineq.row(&[(x(k, S), cos_point), (x(k, U + 2), -1.0)], 0.0);
        // ‖u‖ ≤ σ
        soc.row(&[(x(k, S), -1.0)], 0.0);
        for c in 0..3 {
            soc.row(&[(x(k, U + c), -1.0)], 0.0);
        }
        cones_soc.push(SupportedConeT::SecondOrderConeT(4));
        // σ ≥ μ_min (1 − δ + δ²/2) as the cone a² ≤ w: ‖(w − 1, 2a)‖ ≤ w + 1 with
        // w = σ − μ_min (1 − δ), a = sqrt(μ_min/2) δ, δ = z − z₀
        if mu_min > 0.0 {
            let c = (0.5 * mu_min).sqrt();
            let w_b = -mu_min * (1.0 + z0);
            soc.row(&[(x(k, S), -1.0), (x(k, Z), -mu_min)], 1.0 + w_b);
            soc.row(&[(x(k, S), -1.0), (x(k, Z), -mu_min)], -1.0 + w_b);
            soc.row(&[(x(k, Z), -2.0 * c)], -2.0 * c * z0);
            cones_soc.push(SupportedConeT::SecondOrderConeT(3));
        }
    }
    // propellant available
    ineq.row(&[(x(n, Z), -1.0)], -z_min);

    let (n_eq, n_in) = (eq.b.len(), ineq.b.len());
    let mut all = eq;
    all.append(ineq);
    all.append(soc);
    let m_rows = all.b.len();
    let a = CscMatrix::new_from_triplets(m_rows, nx, all.i, all.j, all.v);
    let pm = CscMatrix::zeros((nx, nx));
    let mut q = vec![0.0; nx];
    q[x(n, Z)] = -1.0;
    let mut cones = vec![
        SupportedConeT::ZeroConeT(n_eq),
        SupportedConeT::NonnegativeConeT(n_in),
    ];
    cones.extend(cones_soc);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(max_iter)
        // the KKT system is small and well scaled (unit-scaled variables): refinement steps
        // cost more than they gain at the default tolerances
        .iterative_refinement_enable(false)
        .build()
        .map_err(|e| TrajError::Guidance(format!("solver settings: {e}")))?;
    let mut solver = DefaultSolver::new(&pm, &q, &a, &all.b, &cones, settings)
        .map_err(|e| TrajError::Guidance(format!("SOCP set-up: {e:?}")))?;
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        SolverStatus::PrimalInfeasible
        | SolverStatus::AlmostPrimalInfeasible
        | SolverStatus::MaxIterations
        | SolverStatus::InsufficientProgress
        | SolverStatus::NumericalError => return Ok(FixedTf::Infeasible(sol.status)),
        other => {
            return Err(TrajError::Guidance(format!(
                "SOCP ended {other:?} after {} iterations (primal residual {:.2e})",
                sol.iterations, sol.r_prim
            )))
        }
    }
    let xs = &sol.x;
    if xs.iter().any(|v| !v.is_finite()) {
        return Err(TrajError::Guidance(
            "SOCP returned a non-finite solution".into(),
        ));
    }
    let mut gap: f64 = 0.0;
    let plan: Vec<PlanNode> = (0..nodes)
        .map(|k| {
            let m = p.mass_kg * xs[x(k, Z)].exp();
            let u = [xs[x(k, U)], xs[x(k, U + 1)], xs[x(k, U + 2)]];
            let un = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
            let sg = xs[x(k, S)];
            if sg > 1e-9 {
                gap = gap.max((sg - un) / sg);
            }
            PlanNode {
                t_s: t_f_s * k as f64 / n as f64,
                position_m: [xs[x(k, R)] * lu, xs[x(k, R + 1)] * lu, xs[x(k, R + 2)] * lu],
                velocity_m_s: [xs[x(k, V)] * vu, xs[x(k, V + 1)] * vu, xs[x(k, V + 2)] * vu],
                mass_kg: m,
                thrust_n: [u[0] * au * m, u[1] * au * m, u[2] * au * m],
                drag_m_s2: drag[k],
            }
        })
        .collect();
    let propellant = p.mass_kg - plan[n].mass_kg;
    Ok(FixedTf::Solved(Box::new(Solved {
        status: sol.status,
        nodes: plan,
        propellant_kg: propellant,
        iterations: sol.iterations,
        r_prim: sol.r_prim,
        r_dual: sol.r_dual,
        relaxation_gap: gap,
    })))
}
