//! Stiff integration: the L-stable Rosenbrock–W pair of Shampine & Reichelt ("The MATLAB
//! ODE suite", SIAM J. Sci. Comput. 18(1), 1997; the method of `ode23s`): order 2 with an
//! order-3 error estimate, one LU of W = I − h d J per step, three right-hand sides.
//!
//! Linear invariants (element amounts) are preserved to round-off because every stage is a
//! combination of W⁻¹ f and eᵀJ = 0 for any element vector e. After each accepted step the
//! temperature is re-solved from the conserved energy (the thesis's Eq 20), so energy holds
//! to the Newton tolerance at every accepted step.

use crate::error::{KineticsError, Result};
use crate::reactor::{Reactor, Work, T_CEILING_K, T_FLOOR_K};
use nalgebra::{DMatrix, DVector};

/// Tolerances and limits of one integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Relative tolerance on every state component.
    pub rtol: f64,
    /// Absolute tolerance on species amounts, as a fraction of the total element amount.
    pub atol_fraction: f64,
    /// Absolute tolerance on temperature, K.
    pub atol_t_k: f64,
    /// First step, s.
    pub h0_s: f64,
    /// Largest step, s.
    pub h_max_s: f64,
    pub max_steps: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-5,
            atol_fraction: 1e-12,
            atol_t_k: 1e-3,
            h0_s: 1e-10,
            h_max_s: f64::INFINITY,
            max_steps: 200_000,
        }
    }
}

/// Counters and conservation diagnostics of one integration.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Stats {
    pub steps: usize,
    pub rejected: usize,
    pub rhs_evals: usize,
    pub jacobians: usize,
    /// Largest relative element-balance error over accepted steps, max_e |b_e − b0_e| / Σ b0.
    pub max_element_error: f64,
    /// Largest relative energy error over accepted steps, |E − E0| / Σ|n_i e_i|.
    pub max_energy_error: f64,
    /// Largest temperature change made by the energy projection in one step, K.
    pub max_projection_k: f64,
}

/// Accepted steps of an integration: times and flat states (T, n) per step.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    pub t_s: Vec<f64>,
    /// Row-major: state k is `y[k * dim .. (k + 1) * dim]`.
    pub y: Vec<f64>,
    pub dim: usize,
    pub stats: Stats,
}

impl Solution {
    pub fn len(&self) -> usize {
        self.t_s.len()
    }
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }
    pub fn state(&self, k: usize) -> &[f64] {
        &self.y[k * self.dim..(k + 1) * self.dim]
    }
    pub fn temperature(&self, k: usize) -> f64 {
        self.y[k * self.dim]
    }
    pub fn last(&self) -> &[f64] {
        self.state(self.len() - 1)
    }
    /// State at time `t` by linear interpolation between accepted steps.
    pub fn interpolate(&self, t: f64) -> Vec<f64> {
        let k = self.t_s.partition_point(|&x| x < t);
        if k == 0 {
            return self.state(0).to_vec();
        }
        if k >= self.len() {
            return self.last().to_vec();
        }
        let (t0, t1) = (self.t_s[k - 1], self.t_s[k]);
        let a = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        self.state(k - 1)
            .iter()
            .zip(self.state(k))
            .map(|(p, q)| p + a * (q - p))
            .collect()
    }
}

const D: f64 = 0.292_893_218_813_452_5; // 1/(2 + √2)
const E32: f64 = 7.414_213_562_373_095; // 6 + √2

/// Integrate the reactor from state `y0` over [0, `t_end_s`].
pub fn integrate(
    reactor: &Reactor,
    y0: &[f64],
    t_end_s: f64,
    opts: &SolverOptions,
) -> Result<Solution> {
    integrate_until(reactor, y0, t_end_s, opts, |_, _| false)
}

/// Integrate until `t_end_s` or until `stop(t, y)` returns true after an accepted step.
pub fn integrate_until(
    reactor: &Reactor,
    y0: &[f64],
    t_end_s: f64,
    opts: &SolverOptions,
    mut stop: impl FnMut(f64, &[f64]) -> bool,
) -> Result<Solution> {
    let dim = y0.len();
    if !(t_end_s.is_finite() && t_end_s > 0.0) {
        return Err(KineticsError::InvalidInput {
            field: "end time (s)",
            value: t_end_s,
            expected: "must be finite and > 0".into(),
        });
    }
    let mech = reactor.mech;
    let total: f64 = reactor.b0.iter().sum();
    let atol_n = opts.atol_fraction * total;
    let mut w = Work::new(mech);
    let mut jac = DMatrix::<f64>::zeros(dim, dim);
    let mut wm = DMatrix::<f64>::zeros(dim, dim);
    let mut y = DVector::from_column_slice(y0);
    let mut f0 = DVector::<f64>::zeros(dim);
    let mut f1 = DVector::<f64>::zeros(dim);
    let mut f2 = DVector::<f64>::zeros(dim);
    let mut ytmp = DVector::<f64>::zeros(dim);
    let mut stats = Stats::default();
    let mut sol = Solution {
        t_s: vec![0.0],
        y: y0.to_vec(),
        dim,
        stats,
    };
    let mut t = 0.0;
    let mut h = opts.h0_s.min(t_end_s);
    let mut need_jac = true;
    let mut err_norm = 0.0;
    let fail = |t: f64, steps: usize, h: f64, e: f64, reason: String| KineticsError::Integration {
        solver: "Rosenbrock-W (ode23s pair)",
        t_s: t,
        steps,
        h_s: h,
        error_norm: e,
        reason,
    };
    while t < t_end_s {
        if stats.steps + stats.rejected >= opts.max_steps {
            return Err(fail(
                t,
                stats.steps,
                h,
                err_norm,
                format!("step limit {} reached", opts.max_steps),
            ));
        }
        if h < 1e-14 * t.max(1e-12) || h < 1e-22 {
            return Err(fail(
                t,
                stats.steps,
                h,
                err_norm,
                "step size underflow".into(),
            ));
        }
        let last = t + h >= t_end_s * (1.0 - 1e-12);
        if last {
            h = t_end_s - t;
        }
        if need_jac {
            reactor.rhs_jacobian(y.as_slice(), f0.as_mut_slice(), &mut jac, &mut w);
            stats.jacobians += 1;
            stats.rhs_evals += 1;
            need_jac = false;
        }
        // W = I − h d J
        wm.copy_from(&jac);
        wm *= -h * D;
        for i in 0..dim {
            wm[(i, i)] += 1.0;
        }
        let lu = wm.clone().lu();
        let solve = |b: &DVector<f64>| lu.solve(b);
        let k1 = match solve(&f0) {
            Some(k) => k,
            None => {
                h *= 0.25;
                stats.rejected += 1;
                continue;
            }
        };
        ytmp.copy_from(&y);
        ytmp.axpy(0.5 * h, &k1, 1.0);
        if !stage_ok(&ytmp) {
            h *= 0.25;
            stats.rejected += 1;
            continue;
        }
        reactor.rhs(ytmp.as_slice(), f1.as_mut_slice(), &mut w);
        let k2 = match solve(&(&f1 - &k1)) {
            Some(k) => k + &k1,
            None => {
                h *= 0.25;
                stats.rejected += 1;
                continue;
            }
        };
        let mut ynew = y.clone();
        ynew.axpy(h, &k2, 1.0);
        if !stage_ok(&ynew) {
            h *= 0.25;
            stats.rejected += 1;
            continue;
        }
        reactor.rhs(ynew.as_slice(), f2.as_mut_slice(), &mut w);
        stats.rhs_evals += 2;
        let rhs3 = &f2 - (&k2 - &f1) * E32 - (&k1 - &f0) * 2.0;
        let k3 = match solve(&rhs3) {
            Some(k) => k,
            None => {
                h *= 0.25;
                stats.rejected += 1;
                continue;
            }
        };
        // error estimate (h/6)(k1 − 2 k2 + k3), max norm
        err_norm = 0.0;
        for i in 0..dim {
            let e = h / 6.0 * (k1[i] - 2.0 * k2[i] + k3[i]);
            let atol = if i == 0 { opts.atol_t_k } else { atol_n };
            let sc = atol + opts.rtol * y[i].abs().max(ynew[i].abs());
            err_norm = f64::max(err_norm, (e / sc).abs());
        }
        if !err_norm.is_finite() {
            h *= 0.25;
            stats.rejected += 1;
            continue;
        }
        let factor = (0.8 * err_norm.max(1e-10).powf(-1.0 / 3.0)).clamp(0.1, 5.0);
        if err_norm > 1.0 {
            h *= factor.min(0.9);
            stats.rejected += 1;
            continue;
        }
        // accepted: enforce the energy balance (Eq 20) by re-solving T
        let n = &ynew.as_slice()[1..];
        let (t_proj, _, energy_error) = reactor.temperature_for_energy(ynew[0], n)?;
        let dt_proj = (t_proj - ynew[0]).abs();
        ynew[0] = t_proj;
        t = if last { t_end_s } else { t + h };
        y = ynew;
        stats.steps += 1;
        stats.max_projection_k = stats.max_projection_k.max(dt_proj);
        // conservation diagnostics
        let n = &y.as_slice()[1..];
        let b = mech.element_amounts(n);
        let eb = b
            .iter()
            .zip(&reactor.b0)
            .map(|(x, x0)| (x - x0).abs())
            .fold(0.0, f64::max)
            / total;
        stats.max_element_error = stats.max_element_error.max(eb);
        stats.max_energy_error = stats.max_energy_error.max(energy_error);
        if !(T_FLOOR_K..=T_CEILING_K).contains(&y[0]) {
            return Err(fail(
                t,
                stats.steps,
                h,
                err_norm,
                format!(
                    "temperature {:.1} K left the model range {T_FLOOR_K}-{T_CEILING_K} K",
                    y[0]
                ),
            ));
        }
        sol.t_s.push(t);
        sol.y.extend_from_slice(y.as_slice());
        if stop(t, y.as_slice()) {
            break;
        }
        h = (h * factor).min(opts.h_max_s);
        need_jac = true;
    }
    sol.stats = stats;
    Ok(sol)
}

/// A stage state the rate law can be evaluated at: finite, temperature in range.
fn stage_ok(y: &DVector<f64>) -> bool {
    y.iter().all(|v| v.is_finite()) && y[0] > 0.5 * T_FLOOR_K && y[0] < 1.5 * T_CEILING_K
}
