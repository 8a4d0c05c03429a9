//! Dense solve of the small Newton systems of the equilibrium solver.
//!
//! The system size changes as condensed phases enter and leave (3–12 unknowns), so a
//! fixed-size nalgebra type does not fit and a heap `DMatrix` would allocate on every Newton
//! iteration; this partial-pivoting elimination works in place on a compact stack buffer.

/// Largest system the equilibrium solver assembles: elements + active condensed species + 2
/// (the phase rule keeps active condensed species at most elements + 1).
pub const MAXN: usize = 16;

/// Square matrix (row-major, stride `n`) with right-hand side, stored on the stack.
#[derive(Clone)]
pub struct SmallSystem {
    pub n: usize,
    a: [f64; MAXN * MAXN],
    pub b: [f64; MAXN],
}

impl std::ops::Index<(usize, usize)> for SmallSystem {
    type Output = f64;
    #[inline]
    fn index(&self, (r, c): (usize, usize)) -> &f64 {
        &self.a[r * self.n + c]
    }
}

impl std::ops::IndexMut<(usize, usize)> for SmallSystem {
    #[inline]
    fn index_mut(&mut self, (r, c): (usize, usize)) -> &mut f64 {
        &mut self.a[r * self.n + c]
    }
}

impl SmallSystem {
    pub fn new(n: usize) -> Self {
        assert!(n <= MAXN, "system of {n} equations exceeds {MAXN}");
        Self {
            n,
            a: [0.0; MAXN * MAXN],
            b: [0.0; MAXN],
        }
    }

    /// Reuse the buffer for an `n`-equation system: zero only the used block.
    pub fn reset(&mut self, n: usize) {
        assert!(n <= MAXN, "system of {n} equations exceeds {MAXN}");
        self.n = n;
        self.a[..n * n].fill(0.0);
        self.b[..n].fill(0.0);
    }

    /// Solve in place by Gaussian elimination with partial pivoting; the solution replaces
    /// `b`. Returns false when a pivot is negligible against the matrix scale (numerically
    /// singular) or the solution is not finite.
    pub fn solve(&mut self) -> bool {
        self.solve_with(None)
    }

    /// Like [`SmallSystem::solve`], also solving for a second right-hand side `extra` with the
    /// same elimination.
    pub fn solve_with(&mut self, mut extra: Option<&mut [f64; MAXN]>) -> bool {
        let n = self.n;
        let a = &mut self.a[..n * n];
        let b = &mut self.b[..n];
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if !(scale > 0.0 && scale.is_finite()) {
            return false;
        }
        let tiny = scale * 1e-14;
        for k in 0..n {
            let mut p = k;
            let mut best = a[k * n + k].abs();
            for r in (k + 1)..n {
                let v = a[r * n + k].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if !(best > tiny) {
                return false;
            }
            if p != k {
                for c in 0..n {
                    a.swap(p * n + c, k * n + c);
                }
                b.swap(p, k);
                if let Some(e) = extra.as_deref_mut() {
                    e.swap(p, k);
                }
            }
            let inv = 1.0 / a[k * n + k];
            let (top, bottom) = a.split_at_mut((k + 1) * n);
            let pivot_row = &top[k * n..k * n + n];
            for r in 0..(n - k - 1) {
                let row = &mut bottom[r * n..r * n + n];
                let f = row[k] * inv;
                if f != 0.0 {
                    for c in k..n {
                        row[c] -= f * pivot_row[c];
                    }
                    b[k + 1 + r] -= f * b[k];
                    if let Some(e) = extra.as_deref_mut() {
                        e[k + 1 + r] -= f * e[k];
                    }
                }
            }
        }
        for k in (0..n).rev() {
            let mut s = b[k];
            for c in (k + 1)..n {
                s -= a[k * n + c] * b[c];
            }
            b[k] = s / a[k * n + k];
        }
        if let Some(e) = extra {
            for k in (0..n).rev() {
                let mut s = e[k];
                for c in (k + 1)..n {
                    s -= a[k * n + c] * e[c];
                }
                e[k] = s / a[k * n + k];
            }
            if !e[..n].iter().all(|x| x.is_finite()) {
                return false;
            }
        }
        b.iter().all(|x| x.is_finite())
    }
}

impl SmallSystem {
    /// Minimum-norm least-squares solution by SVD (nalgebra), for systems that partial
    /// pivoting finds singular. Writes the solution into `b` and returns true when it satisfies
    /// the system (a consistent but degenerate system, e.g. two elements fixed in one ratio by a
    /// single major species), false when the system is inconsistent.
    pub fn solve_pinv(&mut self) -> bool {
        let n = self.n;
        let a = nalgebra::DMatrix::from_fn(n, n, |r, c| self.a[r * n + c]);
        let b = nalgebra::DVector::from_fn(n, |r, _| self.b[r]);
        let anorm = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let svd = a.clone().svd(true, true);
        let Ok(x) = svd.solve(&b, anorm * 1e-13) else {
            return false;
        };
        let resid = (&a * &x - &b).amax();
        for r in 0..n {
            self.b[r] = x[r];
        }
        // consistent: the residual is small against the right-hand side (a dropped direction that
        // carries only round-off), not of its size (an incompatible condensed set)
        x.iter().all(|v| v.is_finite()) && resid <= 1e-4 * b.amax() + 1e-10 * anorm * x.amax()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fill(s: &mut SmallSystem, rows: &[&[f64]]) {
        for (r, row) in rows.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                s[(r, c)] = *v;
            }
        }
    }

    #[test]
    fn solves_pivoting_system() {
        let mut s = SmallSystem::new(3);
        fill(
            &mut s,
            &[&[0.0, 2.0, 1.0], &[1.0, 1.0, 0.0], &[3.0, 0.0, 1.0]],
        );
        // x = (1, 2, 3)
        s.b[..3].copy_from_slice(&[7.0, 3.0, 6.0]);
        assert!(s.solve());
        for (i, want) in [1.0, 2.0, 3.0].iter().enumerate() {
            assert!((s.b[i] - want).abs() < 1e-14);
        }
    }

    #[test]
    fn pinv_solves_consistent_degenerate_system() {
        let mut s = SmallSystem::new(2);
        fill(&mut s, &[&[1.0, 2.0], &[2.0, 4.0]]);
        s.b[..2].copy_from_slice(&[1.0, 2.0]);
        assert!(s.solve_pinv());
        assert!((s.b[0] + 2.0 * s.b[1] - 1.0).abs() < 1e-12);
        let mut s = SmallSystem::new(2);
        fill(&mut s, &[&[1.0, 2.0], &[2.0, 4.0]]);
        s.b[..2].copy_from_slice(&[1.0, 3.0]);
        assert!(!s.solve_pinv(), "inconsistent system is reported");
    }

    #[test]
    fn detects_singular() {
        let mut s = SmallSystem::new(2);
        fill(&mut s, &[&[1.0, 2.0], &[2.0, 4.0]]);
        s.b[..2].copy_from_slice(&[1.0, 2.0]);
        assert!(!s.solve());
    }
}
