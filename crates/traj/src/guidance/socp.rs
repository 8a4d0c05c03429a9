//! The convexified landing at a fixed final time as one Clarabel SOCP (see the module docs of
//! [`crate::guidance`] for the problem). Variables per node k = 0..=N, in scaled units
//! (velocity unit V, time unit t_f, length V·t_f, acceleration V/t_f; z = ln(m/m₀)):
//! r (3), v (3), z, u (3), σ.

use super::{LandingProblem, PlanNode, G0_M_S2};
use crate::error::{GuidanceError, Result};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Where each variable of a node sits, and the frame its vector components are taken in.
///
/// With a free landing point (no target) the problem is symmetric about the vertical plane of
/// the initial velocity, so a planar optimum exists and the program is solved in that plane:
/// one horizontal and the vertical component of v and u, and only the altitude of r (the
/// horizontal position enters no constraint; it is integrated afterwards), or, with a glide
/// slope, the horizontal position in that plane too. A pinpoint target needs the full 3-D
/// layout.
struct Layout {
    /// Position components held as variables: 1 (altitude), 2 (in-plane horizontal and
    /// altitude) or 3 (x, y, z).
    np: usize,
    /// Velocity and acceleration components: 2 (horizontal, vertical) or 3 (x, y, z).
    nd: usize,
    /// Unit vectors of the velocity/acceleration components, vertical last.
    basis: [[f64; 3]; 3],
}

impl Layout {
    fn new(p: &LandingProblem) -> Self {
        if p.target_m.is_some() {
            return Self {
                np: 3,
                nd: 3,
                basis: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            };
        }
        let v = p.velocity_m_s;
        let vh = (v[0] * v[0] + v[1] * v[1]).sqrt();
        let e_h = if vh > 1e-9 * (vh + v[2].abs()) && vh > 0.0 {
            [v[0] / vh, v[1] / vh, 0.0]
        } else {
            [1.0, 0.0, 0.0]
        };
        Self {
            np: if p.glide_slope_rad.is_some() { 2 } else { 1 },
            nd: 2,
            basis: [e_h, [0.0, 0.0, 1.0], [0.0; 3]],
        }
    }
    /// Initial value of position component `c`: the coordinate itself in 3-D, the
    /// altitude, or (planar with a glide slope) 0 along the plane's horizontal axis (the
    /// frame origin is below the vehicle; only differences enter the constraints).
    fn initial_position(&self, p: &LandingProblem, c: usize) -> f64 {
        match (self.np, c) {
            (3, c) => p.position_m[c],
            (2, 0) => 0.0,
            _ => p.position_m[2],
        }
    }
    fn nv(&self) -> usize {
        self.np + 2 * self.nd + 2
    }
    fn r(&self) -> usize {
        0
    }
    fn v(&self) -> usize {
        self.np
    }
    fn z(&self) -> usize {
        self.np + self.nd
    }
    fn u(&self) -> usize {
        self.np + self.nd + 1
    }
    fn s(&self) -> usize {
        self.np + 2 * self.nd + 1
    }
    /// Component `c` of a physical vector in the layout's frame.
    fn comp(&self, a: &[f64; 3], c: usize) -> f64 {
        let e = self.basis[c];
        a[0] * e[0] + a[1] * e[1] + a[2] * e[2]
    }
    /// The physical vector of layout components `w` (length `nd`).
    fn vector(&self, w: &[f64]) -> [f64; 3] {
        let mut o = [0.0; 3];
        for (c, wc) in w.iter().enumerate() {
            for (oi, ei) in o.iter_mut().zip(self.basis[c]) {
                *oi += wc * ei;
            }
        }
        o
    }
    /// The velocity component a position component integrates.
    fn vel_of_pos(&self, c: usize) -> usize {
        if self.np == 1 {
            self.nd - 1
        } else {
            c
        }
    }
}

/// Outcome of one fixed-t_f SOCP.
pub(super) enum FixedTf {
    Solved(Box<Solved>),
    /// Clarabel certified infeasibility (or failed to find any solution): no landing at this t_f.
    Infeasible(SolverStatus),
}

pub(super) struct Solved {
    pub status: super::GuidanceStatus,
    pub nodes: Vec<PlanNode>,
    pub propellant_kg: f64,
    pub iterations: u32,
    pub r_prim: f64,
    pub r_dual: f64,
    pub relaxation_gap: f64,
    /// Derivative of the propellant with the final time at fixed drag, kg/s.
    pub dprop_dtf_kg_s: f64,
}

/// Where [`assemble`] writes the rows of one cone group (A x + s = b).
trait Sink {
    /// One row: its non-zero entries (column, value) and right-hand side.
    fn row(&mut self, entries: &[(usize, f64)], b: f64);
    /// Rows written so far.
    fn len(&self) -> usize;
}

/// Rows of one cone group: triplets and right-hand side.
#[derive(Default)]
struct Rows {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Sink for Rows {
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
    fn len(&self) -> usize {
        self.b.len()
    }
}

impl Rows {
    fn append(&mut self, other: Rows) {
        let off = self.b.len();
        self.i.extend(other.i.iter().map(|r| r + off));
        self.j.extend(other.j);
        self.v.extend(other.v);
        self.b.extend(other.b);
    }
}

/// A x − b of a cone group's rows at one x, row by row, without storing the rows (the same
/// sums in the same order as over the stored triplets, so bit for bit the same).
struct Residuals<'x> {
    x: &'x [f64],
    r: Vec<f64>,
}

impl Sink for Residuals<'_> {
    fn row(&mut self, entries: &[(usize, f64)], b: f64) {
        let mut acc = -b;
        for &(j, v) in entries {
            if v != 0.0 {
                acc += v * self.x[j];
            }
        }
        self.r.push(acc);
    }
    fn len(&self) -> usize {
        self.r.len()
    }
}

/// One assembled program: A x + s = b with s in the cones (the zero cone's rows, then the
/// non-negative cone's, then the second-order cones'), minimise −z_N.
struct Program<S> {
    eq: S,
    ineq: S,
    soc: S,
    cones: Vec<SupportedConeT<f64>>,
    nx: usize,
    /// Index of z_N (the objective).
    z_final: usize,
    /// The units the solution is read back in.
    lu: f64,
    vu: f64,
    au: f64,
    d: Vec<[f64; 3]>,
}

/// A x − b, row by row, of the program at final time `t_f_s` (see [`assemble`]).
fn residual_at(
    p: &LandingProblem,
    lay: &Layout,
    n: usize,
    t_f_s: f64,
    drag: &[[f64; 3]],
    xs: &[f64],
) -> Vec<f64> {
    let sink = || Residuals {
        x: xs,
        r: Vec::new(),
    };
    let prog = assemble(p, lay, n, t_f_s, drag, sink);
    let mut r = prog.eq.r;
    r.extend(prog.ineq.r);
    r.extend(prog.soc.r);
    r
}

/// Nodes of the terminal vertical descent (0: none; at least 2 when asked for, the last
/// interval flown vertically).
fn vertical_nodes(p: &LandingProblem, n: usize) -> usize {
    if p.vertical_descent_fraction > 0.0 {
        ((p.vertical_descent_fraction * n as f64).ceil() as usize + 1).clamp(2, n)
    } else {
        0
    }
}

/// The convexified landing at final time `t_f_s` (drag accelerations per node, m/s²).
fn assemble<S: Sink>(
    p: &LandingProblem,
    lay: &Layout,
    n: usize,
    t_f_s: f64,
    drag: &[[f64; 3]],
    sink: impl Fn() -> S,
) -> Program<S> {
    let (np, nd) = (lay.np, lay.nd);
    let (iv, iz, iu, is) = (lay.v(), lay.z(), lay.u(), lay.s());
    let nv = lay.nv();
    let nodes = n + 1;
    let nx = nv * nodes;
    let x = |k: usize, c: usize| nv * k + c;
    let v0 = p.velocity_m_s;
    let vu = (v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2])
        .sqrt()
        .max((2.0 * p.gravity_m_s2 * p.position_m[2].max(0.0)).sqrt())
        .max(1.0);
    let lu = vu * t_f_s;
    let au = vu / t_f_s;
    let dt = 1.0 / n as f64;
    // gravity acts on the vertical component only (last in every layout)
    let g = |c: usize| {
        if c == nd - 1 {
            -p.gravity_m_s2 / au
        } else {
            0.0
        }
    };
    let alpha = 1.0 / (G0_M_S2 * p.isp_s);
    let alpha_s = alpha * vu;
    let d: Vec<[f64; 3]> = drag
        .iter()
        .map(|a| [0, 1, 2].map(|c| if c < nd { lay.comp(a, c) / au } else { 0.0 }))
        .collect();
    let vert = np - 1;

    let mut eq = sink();
    // initial state (altitude, or the whole position with a target)
    for c in 0..np {
        eq.row(&[(x(0, lay.r() + c), 1.0)], lay.initial_position(p, c) / lu);
    }
    for c in 0..nd {
        eq.row(&[(x(0, iv + c), 1.0)], lay.comp(&v0, c) / vu);
    }
    eq.row(&[(x(0, iz), 1.0)], 0.0);
    // dynamics, first-order hold on the acceleration
    for k in 0..n {
        for c in 0..nd {
            let gk = g(c) + 0.5 * (d[k][c] + d[k + 1][c]);
            eq.row(
                &[
                    (x(k + 1, iv + c), 1.0),
                    (x(k, iv + c), -1.0),
                    (x(k, iu + c), -0.5 * dt),
                    (x(k + 1, iu + c), -0.5 * dt),
                ],
                dt * gk,
            );
        }
        for c in 0..np {
            let cv = lay.vel_of_pos(c);
            let rk = 0.5 * dt * dt * g(cv) + dt * dt / 6.0 * (2.0 * d[k][cv] + d[k + 1][cv]);
            eq.row(
                &[
                    (x(k + 1, c), 1.0),
                    (x(k, c), -1.0),
                    (x(k, iv + cv), -dt),
                    (x(k, iu + cv), -dt * dt / 3.0),
                    (x(k + 1, iu + cv), -dt * dt / 6.0),
                ],
                rk,
            );
        }
        eq.row(
            &[
                (x(k + 1, iz), 1.0),
                (x(k, iz), -1.0),
                (x(k, is), 0.5 * alpha_s * dt),
                (x(k + 1, is), 0.5 * alpha_s * dt),
            ],
            0.0,
        );
    }
    // touchdown: on the ground, at rest, optionally at the target
    eq.row(&[(x(n, vert), 1.0)], 0.0);
    for c in 0..nd {
        eq.row(&[(x(n, iv + c), 1.0)], 0.0);
    }
    // terminal vertical descent: no horizontal velocity on the last nodes (the horizontal
    // thrust is left free to cancel the planned drag's horizontal part there)
    let n_vert = vertical_nodes(p, n);
    for k in (n + 1 - n_vert)..n {
        for c in 0..nd - 1 {
            eq.row(&[(x(k, iv + c), 1.0)], 0.0);
        }
    }
    if let Some(tg) = p.target_m {
        eq.row(&[(x(n, 0), 1.0)], tg[0] / lu);
        eq.row(&[(x(n, 1), 1.0)], tg[1] / lu);
    }

    let mut ineq = sink();
    let mut soc = sink();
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
        ineq.row(&[(x(k, is), 1.0), (x(k, iz), mu_max)], mu_max * (1.0 + z0));
        // z₀ ≤ z ≤ z_hi
        ineq.row(&[(x(k, iz), -1.0)], -z0);
        ineq.row(&[(x(k, iz), 1.0)], z_hi.max(z0));
        // above the ground
        ineq.row(&[(x(k, vert), -1.0)], 0.0);
        // glide slope about the landing site: tan γ ‖r_h,k − r_h,N‖ ≤ z_k
        if let (Some(gs), true) = (p.glide_slope_rad, k < n) {
            let tg = gs.tan();
            if np == 2 {
                for sgn in [1.0, -1.0] {
                    ineq.row(
                        &[
                            (x(k, 0), sgn * tg),
                            (x(n, 0), -sgn * tg),
                            (x(k, vert), -1.0),
                        ],
                        0.0,
                    );
                }
            } else {
                soc.row(&[(x(k, vert), -1.0)], 0.0);
                for c in 0..2 {
                    soc.row(&[(x(k, c), -tg), (x(n, c), tg)], 0.0);
                }
                cones_soc.push(SupportedConeT::SecondOrderConeT(3));
            }
        }
        // pointing: u_z ≥ σ cos θ_max
        ineq.row(&[(x(k, is), cos_point), (x(k, iu + nd - 1), -1.0)], 0.0);
        // ‖u‖ ≤ σ
        soc.row(&[(x(k, is), -1.0)], 0.0);
        for c in 0..nd {
            soc.row(&[(x(k, iu + c), -1.0)], 0.0);
        }
        cones_soc.push(SupportedConeT::SecondOrderConeT(1 + nd));
        // σ ≥ μ_min (1 − δ + δ²/2) as the cone a² ≤ w: ‖(w − 1, 2a)‖ ≤ w + 1 with
        // w = σ − μ_min (1 − δ), a = sqrt(μ_min/2) δ, δ = z − z₀
        if mu_min > 0.0 {
            let c = (0.5 * mu_min).sqrt();
            let w_b = -mu_min * (1.0 + z0);
            soc.row(&[(x(k, is), -1.0), (x(k, iz), -mu_min)], 1.0 + w_b);
            soc.row(&[(x(k, is), -1.0), (x(k, iz), -mu_min)], -1.0 + w_b);
            soc.row(&[(x(k, iz), -2.0 * c)], -2.0 * c * z0);
            cones_soc.push(SupportedConeT::SecondOrderConeT(3));
        }
    }
    // propellant available
    ineq.row(&[(x(n, iz), -1.0)], -z_min);

    let mut cones = vec![
        SupportedConeT::ZeroConeT(eq.len()),
        SupportedConeT::NonnegativeConeT(ineq.len()),
    ];
    cones.extend(cones_soc);
    Program {
        eq,
        ineq,
        soc,
        cones,
        nx,
        z_final: x(n, iz),
        lu,
        vu,
        au,
        d,
    }
}

/// Relative step of the central difference of the program data in t_f.
const TF_STEP: f64 = 1e-4;

/// Largest factor between a solve's final time and the one its reused solver was set up at:
/// a reused solver keeps the equilibration of its first data, which suits final times near
/// that one only.
const REUSE_TF_FACTOR: f64 = 1.5;

/// Clarabel solvers kept between the solves of one search. At a given node count the program
/// has the same sparsity at every final time and drag, so a later solve overwrites the data
/// of a kept solver ([`DefaultSolver::update_A`], `update_b`) instead of setting one up again
/// (ordering, symbolic factorisation, allocation: about an eighth of a solve).
#[derive(Default)]
pub(super) struct SolverCache {
    slots: Vec<Slot>,
    /// Solves that reused a kept solver.
    pub reused: usize,
}

thread_local! {
    /// The patterns this thread has built: the searches of one flown landing (and of the next
    /// flight on the same worker) build the same few, a pair per node count and layout.
    static PATTERNS: std::cell::RefCell<Patterns> = std::cell::RefCell::new(Patterns::default());
}

/// The sparsity patterns of the constraint matrices built so far. The triplets of a program
/// at one node count and layout fall in the same order at every final time and drag, so the
/// column-major matrix of a seen pattern is filled by its stored permutation instead of
/// sorting the triplets again (the same matrix, bit for bit, as
/// [`CscMatrix::new_from_triplets`]). Only the matrix's construction is shared: every search
/// still sets up its own solvers.
#[derive(Default)]
struct Patterns {
    seen: Vec<Pattern>,
}

struct Pattern {
    i: Vec<usize>,
    j: Vec<usize>,
    /// Triplet index of each stored entry, in column-major order.
    perm: Vec<usize>,
    a: CscMatrix<f64>,
}

/// Patterns kept (the coarse and the full node count, with and without the terminal vertical
/// descent, planar or with a target).
const PATTERNS_KEPT: usize = 8;

impl Patterns {
    /// The `m` × `nx` matrix of triplets (`i`, `j`, `v`).
    fn matrix(
        &mut self,
        nx: usize,
        i: Vec<usize>,
        j: Vec<usize>,
        v: &[f64],
        m: usize,
    ) -> CscMatrix<f64> {
        if let Some(pt) = self
            .seen
            .iter_mut()
            .find(|pt| pt.a.m == m && pt.a.n == nx && pt.i == i && pt.j == j)
        {
            for (z, &k) in pt.a.nzval.iter_mut().zip(&pt.perm) {
                *z = v[k];
            }
            return pt.a.clone();
        }
        let mut perm: Vec<usize> = (0..v.len()).collect();
        perm.sort_by(|&a, &b| j[a].cmp(&j[b]).then(i[a].cmp(&i[b])));
        let a = CscMatrix::new_from_triplets(m, nx, i.clone(), j.clone(), v.to_vec());
        // a repeated (row, column) is summed by the triplet constructor: no permutation
        // refills that matrix, so such a pattern is not kept
        let repeated = perm
            .windows(2)
            .any(|w| (i[w[0]], j[w[0]]) == (i[w[1]], j[w[1]]));
        if !repeated && a.nzval.len() == perm.len() {
            if self.seen.len() >= PATTERNS_KEPT {
                self.seen.remove(0);
            }
            self.seen.push(Pattern {
                i,
                j,
                perm,
                a: a.clone(),
            });
        }
        a
    }
}

struct Slot {
    n: usize,
    tol: f64,
    max_iter: u32,
    t_f_s: f64,
    cones: Vec<(u8, usize)>,
    solver: DefaultSolver<f64>,
}

/// The cones as (kind, dimension), to compare two programs' layouts.
fn cone_signature(cones: &[SupportedConeT<f64>]) -> Vec<(u8, usize)> {
    cones
        .iter()
        .map(|c| match c {
            SupportedConeT::ZeroConeT(d) => (0, *d),
            SupportedConeT::NonnegativeConeT(d) => (1, *d),
            SupportedConeT::SecondOrderConeT(d) => (2, *d),
            _ => (255, 0),
        })
        .collect()
}

/// One program's data for Clarabel: minimise qᵀx subject to A x + s = b, s in `cones`.
struct ProgramData<'a> {
    a: &'a CscMatrix<f64>,
    b: &'a [f64],
    q: &'a [f64],
    cones: &'a [SupportedConeT<f64>],
}

/// What a kept solver must share with a new program to be reused: its interval count,
/// tolerance and iteration cap.
#[derive(Clone, Copy)]
struct SolverKey {
    n: usize,
    tol: f64,
    max_iter: u32,
}

impl SolverCache {
    /// A solver holding program `prog` at final time `t_f_s`: a kept one whose data could be
    /// overwritten, else a new one (which is kept).
    fn solver_for(
        &mut self,
        key: SolverKey,
        t_f_s: f64,
        prog: ProgramData,
    ) -> Result<&mut DefaultSolver<f64>> {
        let SolverKey { n, tol, max_iter } = key;
        let ProgramData { a, b, q, cones } = prog;
        let sig = cone_signature(cones);
        let found = self.slots.iter().position(|s| {
            s.n == n
                && s.tol == tol
                && s.max_iter == max_iter
                && (t_f_s / s.t_f_s).max(s.t_f_s / t_f_s) <= REUSE_TF_FACTOR
                && s.cones == sig
        });
        if let Some(i) = found {
            let slot = &mut self.slots[i];
            if slot.solver.update_A(a).is_ok() && slot.solver.update_b(&b.to_vec()).is_ok() {
                self.reused += 1;
                return Ok(&mut self.slots[i].solver);
            }
            self.slots.swap_remove(i);
        }
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(max_iter)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            // the KKT system is small and well scaled (unit-scaled variables): refinement
            // steps cost more than they gain at the default tolerances
            .iterative_refinement_enable(false)
            // data updates need the program as given (nothing presolved away)
            .presolve_enable(false)
            .build()
            .map_err(GuidanceError::Settings)?;
        let pm = CscMatrix::zeros((a.n, a.n));
        let solver =
            DefaultSolver::new(&pm, q, a, b, cones, settings).map_err(GuidanceError::Setup)?;
        // one kept solver per node count and tolerance
        self.slots
            .retain(|s| !(s.n == n && s.tol == tol && s.max_iter == max_iter));
        self.slots.push(Slot {
            n,
            tol,
            max_iter,
            t_f_s,
            cones: sig,
            solver,
        });
        Ok(&mut self.slots.last_mut().expect("just pushed").solver)
    }
}

/// Solve the landing at final time `t_f_s` with the drag accelerations `drag` (m/s², one per
/// node; zeros without drag). `tol` is the solver's relative gap and feasibility tolerance.
pub(super) fn solve_fixed_tf(
    cache: &mut SolverCache,
    p: &LandingProblem,
    n: usize,
    t_f_s: f64,
    drag: &[[f64; 3]],
    max_iter: u32,
    tol: f64,
) -> Result<FixedTf> {
    let lay = Layout::new(p);
    let (np, nd) = (lay.np, lay.nd);
    let (iv, iz, iu, is) = (lay.v(), lay.z(), lay.u(), lay.s());
    let nv = lay.nv();
    let nodes = n + 1;
    let x = |k: usize, c: usize| nv * k + c;
    let dt = 1.0 / n as f64;
    let prog = assemble(p, &lay, n, t_f_s, drag, Rows::default);
    let (lu, vu, au) = (prog.lu, prog.vu, prog.au);
    let d = &prog.d;
    let mut rows = prog.eq;
    rows.append(prog.ineq);
    rows.append(prog.soc);
    let m_rows = rows.b.len();
    let a = PATTERNS.with_borrow_mut(|pt| pt.matrix(prog.nx, rows.i, rows.j, &rows.v, m_rows));
    let mut q = vec![0.0; prog.nx];
    q[prog.z_final] = -1.0;
    let solver = cache.solver_for(
        SolverKey { n, tol, max_iter },
        t_f_s,
        ProgramData {
            a: &a,
            b: &rows.b,
            q: &q,
            cones: &prog.cones,
        },
    )?;
    solver.solve();
    let sol = &solver.solution;
    let status = match sol.status {
        SolverStatus::Solved => super::GuidanceStatus::Solved,
        SolverStatus::AlmostSolved => super::GuidanceStatus::AlmostSolved,
        SolverStatus::PrimalInfeasible
        | SolverStatus::AlmostPrimalInfeasible
        | SolverStatus::MaxIterations
        | SolverStatus::InsufficientProgress
        | SolverStatus::NumericalError => return Ok(FixedTf::Infeasible(sol.status)),
        other => {
            return Err(GuidanceError::Ended {
                status: other,
                iterations: sol.iterations,
                primal_residual: sol.r_prim,
            }
            .into())
        }
    };
    let xs = &sol.x;
    if xs.iter().any(|v| !v.is_finite()) {
        return Err(GuidanceError::NonFinite.into());
    }
    // d(−z_N)/dt_f = zᵀ ∂(A x − b)/∂t_f at the optimum (envelope theorem on the
    // Lagrangian −z_N + zᵀ(A x + s − b)), the program data differenced centrally
    let r_up = residual_at(p, &lay, n, t_f_s * (1.0 + TF_STEP), drag, xs);
    let r_dn = residual_at(p, &lay, n, t_f_s * (1.0 - TF_STEP), drag, xs);
    let dj_dtf = sol
        .z
        .iter()
        .zip(r_up.iter().zip(&r_dn))
        .map(|(y, (u, l))| y * (u - l))
        .sum::<f64>()
        / (2.0 * TF_STEP * t_f_s);
    // horizontal position of the planar layout, integrated with the same first-order hold
    let mut r_h = vec![0.0; nodes];
    if np == 1 {
        for k in 0..n {
            r_h[k + 1] = r_h[k]
                + dt * xs[x(k, iv)]
                + dt * dt / 3.0 * xs[x(k, iu)]
                + dt * dt / 6.0 * xs[x(k + 1, iu)]
                + dt * dt / 6.0 * (2.0 * d[k][0] + d[k + 1][0]);
        }
    }
    let mut gap: f64 = 0.0;
    let plan: Vec<PlanNode> = (0..nodes)
        .map(|k| {
            let m = p.mass_kg * xs[x(k, iz)].exp();
            let u: Vec<f64> = (0..nd).map(|c| xs[x(k, iu + c)]).collect();
            let vel: Vec<f64> = (0..nd).map(|c| xs[x(k, iv + c)] * vu).collect();
            let un = u.iter().map(|c| c * c).sum::<f64>().sqrt();
            let sg = xs[x(k, is)];
            if sg > 1e-9 {
                gap = gap.max((sg - un) / sg);
            }
            let position_m = if np == 3 {
                [0, 1, 2].map(|c| xs[x(k, c)] * lu)
            } else {
                let e = lay.basis[0];
                let rh = if np == 2 { xs[x(k, 0)] } else { r_h[k] };
                [
                    p.position_m[0] + rh * lu * e[0],
                    p.position_m[1] + rh * lu * e[1],
                    xs[x(k, np - 1)] * lu,
                ]
            };
            let a = lay.vector(&u);
            PlanNode {
                t_s: t_f_s * k as f64 / n as f64,
                position_m,
                velocity_m_s: lay.vector(&vel),
                mass_kg: m,
                thrust_n: [a[0] * au * m, a[1] * au * m, a[2] * au * m],
                drag_m_s2: drag[k],
            }
        })
        .collect();
    let propellant = p.mass_kg - plan[n].mass_kg;
    // propellant = m₀ (1 − e^{z_N})
    let dprop_dtf = plan[n].mass_kg * dj_dtf;
    Ok(FixedTf::Solved(Box::new(Solved {
        status,
        nodes: plan,
        propellant_kg: propellant,
        iterations: sol.iterations,
        r_prim: sol.r_prim,
        r_dual: sol.r_dual,
        relaxation_gap: gap,
        dprop_dtf_kg_s: dprop_dtf,
    })))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::atmosphere::Exponential;

    fn problem(atm: &Exponential, target: bool) -> LandingProblem<'_> {
        LandingProblem {
            mass_kg: 80e3,
            min_mass_kg: 50e3,
            position_m: [0.0, 0.0, 3000.0],
            velocity_m_s: [250.0, 40.0, -150.0],
            gravity_m_s2: 3.71,
            thrust_min_n: 480e3,
            thrust_max_n: 1.2e6,
            isp_s: 370.0,
            pointing_max_rad: 1.2,
            drag: Some(super::super::GuidanceDrag {
                cd_area_m2: 111.8,
                atmosphere: atm,
            }),
            target_m: target.then_some([900.0, 100.0]),
            glide_slope_rad: Some(0.5),
            vertical_descent_fraction: 0.1,
            t_f_hint_s: None,
        }
    }

    fn drag(n: usize) -> Vec<[f64; 3]> {
        (0..=n)
            .map(|k| [-0.3 - 0.01 * k as f64, 0.02, 0.4 + 0.003 * k as f64])
            .collect()
    }

    /// The residual computed while assembling equals, bit for bit, A x − b over the stored
    /// triplets (the sums the derivative in t_f used before).
    #[test]
    fn residual_while_assembling_equals_the_stored_rows() {
        let atm = Exponential {
            rho0_kg_m3: 0.0132,
            scale_height_m: 11_100.0,
            t_k: 210.0,
        };
        for target in [false, true] {
            let p = problem(&atm, target);
            let lay = Layout::new(&p);
            let n = 12;
            let d = drag(n);
            let prog = assemble(&p, &lay, n, 31.7, &d, Rows::default);
            let mut rows = prog.eq;
            rows.append(prog.ineq);
            rows.append(prog.soc);
            let xs: Vec<f64> = (0..prog.nx).map(|k| (k as f64 * 0.37).sin()).collect();
            let mut stored: Vec<f64> = rows.b.iter().map(|b| -b).collect();
            for ((&i, &j), &v) in rows.i.iter().zip(&rows.j).zip(&rows.v) {
                stored[i] += v * xs[j];
            }
            let streamed = residual_at(&p, &lay, n, 31.7, &d, &xs);
            assert_eq!(streamed.len(), stored.len());
            for (a, b) in streamed.iter().zip(&stored) {
                assert_eq!(a.to_bits(), b.to_bits(), "{a} vs {b}");
            }
        }
    }

    fn same(a: &CscMatrix<f64>, b: &CscMatrix<f64>) -> bool {
        a.m == b.m
            && a.n == b.n
            && a.colptr == b.colptr
            && a.rowval == b.rowval
            && a.nzval
                .iter()
                .map(|v| v.to_bits())
                .eq(b.nzval.iter().map(|v| v.to_bits()))
    }

    /// A refilled pattern is the matrix the triplet constructor builds, at another final time
    /// and drag; a pattern with a repeated entry is summed, never refilled.
    #[test]
    fn a_refilled_pattern_equals_the_triplet_constructor() {
        let atm = Exponential {
            rho0_kg_m3: 0.0132,
            scale_height_m: 11_100.0,
            t_k: 210.0,
        };
        let p = problem(&atm, true);
        let lay = Layout::new(&p);
        let n = 10;
        let mut pats = Patterns::default();
        for (k, t_f) in [25.0, 31.0, 44.0].into_iter().enumerate() {
            let d: Vec<[f64; 3]> = drag(n)
                .into_iter()
                .map(|a| a.map(|c| c * (1.0 + k as f64)))
                .collect();
            let prog = assemble(&p, &lay, n, t_f, &d, Rows::default);
            let mut rows = prog.eq;
            rows.append(prog.ineq);
            rows.append(prog.soc);
            let m = rows.b.len();
            let expect = CscMatrix::new_from_triplets(
                m,
                prog.nx,
                rows.i.clone(),
                rows.j.clone(),
                rows.v.clone(),
            );
            let got = pats.matrix(prog.nx, rows.i, rows.j, &rows.v, m);
            assert!(same(&got, &expect), "t_f = {t_f}");
        }
        assert_eq!(pats.seen.len(), 1);
        // (0, 1) twice: summed to 3
        let mut pats = Patterns::default();
        for _ in 0..2 {
            let a = pats.matrix(2, vec![0, 0, 1], vec![1, 1, 0], &[1.0, 2.0, 5.0], 2);
            assert_eq!(a.nzval, vec![5.0, 3.0]);
        }
        assert!(pats.seen.is_empty());
    }
}
