//! Initial estimate for the equilibrium iteration by linear programming.
//!
//! Dropping the mixing term of the Gibbs energy turns equilibrium at fixed (T, P) into the
//! linear program  min Σ_j c_j n_j  s.t.  Σ_j a_ij n_j = b_i, n_j ≥ 0, with c_j = g°_j/RT
//! (+ ln P/P° for gases). Its optimal basis holds the dominant species and its dual
//! solution is a first estimate of the element potentials π_i; the Newton iteration then
//! starts close to the answer instead of from equal amounts of every species.
//! Dense two-phase simplex with Bland's rule (no cycling); sizes are tiny (≤ 8 rows).

/// Optimal primal amounts (per column) and duals (per row) of the LP, or None if the
/// simplex failed (the caller then falls back to the uniform estimate).
pub struct LpSolution {
    pub x: Vec<f64>,
    pub pi: Vec<f64>,
}

/// Solve min c·x, A x = b, x ≥ 0 with `a` given column-wise (`cols[j][i]` = a_ij), b > 0.
pub fn solve_lp(cols: &[&[f64]], c: &[f64], b: &[f64]) -> Option<LpSolution> {
    let m = b.len();
    let n = cols.len();
    let w = n + m + 1; // real columns, artificials, rhs
    let mut t = vec![0.0f64; (m + 1) * w];
    let idx = |r: usize, k: usize| r * w + k;
    for i in 0..m {
        for (j, col) in cols.iter().enumerate() {
            t[idx(i, j)] = col[i];
        }
        t[idx(i, n + i)] = 1.0;
        t[idx(i, w - 1)] = b[i];
    }
    let mut basis: Vec<usize> = (n..n + m).collect();
    let bscale = b.iter().cloned().fold(0.0, f64::max).max(1e-300);
    let eps = 1e-12;
    // phase I cost row: minimise the sum of artificials
    for k in 0..w {
        let mut s = 0.0;
        for i in 0..m {
            s += t[idx(i, k)];
        }
        t[idx(m, k)] = if k < n || k == w - 1 { -s } else { 0.0 };
    }
    if !simplex(&mut t, &mut basis, m, w, n + m, eps) {
        return None;
    }
    if -t[idx(m, w - 1)] > 1e-9 * bscale {
        return None; // infeasible: b is not reachable by the species
    }
    // phase II cost row: reduced costs c_j - c_B B^-1 A_j (artificials cost 0, cannot enter)
    for k in 0..w {
        let ck = if k < n { c[k] } else { 0.0 };
        let mut s = 0.0;
        for i in 0..m {
            let cb = if basis[i] < n { c[basis[i]] } else { 0.0 };
            s += cb * t[idx(i, k)];
        }
        t[idx(m, k)] = if k == w - 1 { -s } else { ck - s };
    }
    if !simplex(&mut t, &mut basis, m, w, n, eps) {
        return None;
    }
    let mut x = vec![0.0; n];
    for i in 0..m {
        if basis[i] < n {
            x[basis[i]] = t[idx(i, w - 1)].max(0.0);
        }
    }
    // reduced cost of artificial i is 0 - π_i
    let pi = (0..m).map(|i| -t[idx(m, n + i)]).collect();
    Some(LpSolution { x, pi })
}

/// Pivot until no column below `enter_limit` has a negative reduced cost (Bland's rule).
fn simplex(
    t: &mut [f64],
    basis: &mut [usize],
    m: usize,
    w: usize,
    enter_limit: usize,
    eps: f64,
) -> bool {
    for _ in 0..(50 * (m + w)) {
        let Some(e) = (0..enter_limit).find(|&k| t[m * w + k] < -1e-10 && !basis.contains(&k))
        else {
            return true;
        };
        let mut leave: Option<(usize, f64)> = None;
        for i in 0..m {
            let a = t[i * w + e];
            if a > eps {
                let r = t[i * w + w - 1] / a;
                match leave {
                    None => leave = Some((i, r)),
                    Some((li, lr)) => {
                        if r < lr - 1e-15 || (r <= lr + 1e-15 && basis[i] < basis[li]) {
                            leave = Some((i, r));
                        }
                    }
                }
            }
        }
        let Some((p, _)) = leave else {
            return false; // unbounded (cannot happen with positive element rows)
        };
        let inv = 1.0 / t[p * w + e];
        for k in 0..w {
            t[p * w + k] *= inv;
        }
        for r in 0..=m {
            if r != p {
                let f = t[r * w + e];
                if f != 0.0 {
                    for k in 0..w {
                        t[r * w + k] -= f * t[p * w + k];
                    }
                }
            }
        }
        basis[p] = e;
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_lp_with_duals() {
        // min -x0 - 2 x1 + 0 x2 s.t. x0 + x1 + x2 = 4, x1 = 1  -> x = (3, 1, 0)
        let c0 = [1.0, 0.0];
        let c1 = [1.0, 1.0];
        let c2 = [1.0, 0.0];
        let s = solve_lp(&[&c0, &c1, &c2], &[-1.0, -2.0, 0.0], &[4.0, 1.0]).unwrap();
        assert!(
            (s.x[0] - 3.0).abs() < 1e-12 && (s.x[1] - 1.0).abs() < 1e-12 && s.x[2].abs() < 1e-12
        );
        // duals: basic columns satisfy c_j = Σ a_ij π_i: π0 = -1, π0 + π1 = -2
        assert!((s.pi[0] + 1.0).abs() < 1e-12 && (s.pi[1] + 1.0).abs() < 1e-12);
    }
}
