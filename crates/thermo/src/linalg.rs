//! Dense solve of the small Newton systems of the equilibrium solver.
//!
//! The system size changes as condensed phases enter and leave (3–12 unknowns), so a
//! fixed-size nalgebra type does not fit and a heap `DMatrix` would allocate on every Newton
//! iteration; this partial-pivoting elimination works in place on a stack buffer.

/// Largest system the equilibrium solver assembles: elements + condensed species + 2.
pub const MAXN: usize = 24;

/// Row-major square matrix with right-hand side, stored on the stack.
pub struct SmallSystem {
    pub n: usize,
    pub a: [[f64; MAXN]; MAXN],
    pub b: [f64; MAXN],
}

impl SmallSystem {
    pub fn new(n: usize) -> Self {
        debug_assert!(n <= MAXN);
        Self { n, a: [[0.0; MAXN]; MAXN], b: [0.0; MAXN] }
    }

    /// Solve in place by Gaussian elimination with partial pivoting; the solution replaces
    /// `b`. Returns false when a pivot is negligible against the largest entry of its column
    /// scale (numerically singular).
    pub fn solve(&mut self) -> bool {
        let n = self.n;
        let mut scale = 0.0f64;
        for r in 0..n {
            for c in 0..n {
                scale = scale.max(self.a[r][c].abs());
            }
        }
        if !(scale > 0.0) || !scale.is_finite() {
            return false;
        }
        let tiny = scale * 1e-14;
        for k in 0..n {
            let mut p = k;
            let mut best = self.a[k][k].abs();
            for r in (k + 1)..n {
                let v = self.a[r][k].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if !(best > tiny) {
                return false;
            }
            if p != k {
                self.a.swap(p, k);
                self.b.swap(p, k);
            }
            let inv = 1.0 / self.a[k][k];
            for r in (k + 1)..n {
                let f = self.a[r][k] * inv;
                if f != 0.0 {
                    for c in k..n {
                        self.a[r][c] -= f * self.a[k][c];
                    }
                    self.b[r] -= f * self.b[k];
                }
            }
        }
        for k in (0..n).rev() {
            let mut s = self.b[k];
            for c in (k + 1)..n {
                s -= self.a[k][c] * self.b[c];
            }
            self.b[k] = s / self.a[k][k];
        }
        self.b[..n].iter().all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_pivoting_system() {
        let mut s = SmallSystem::new(3);
        s.a[0][..3].copy_from_slice(&[0.0, 2.0, 1.0]);
        s.a[1][..3].copy_from_slice(&[1.0, 1.0, 0.0]);
        s.a[2][..3].copy_from_slice(&[3.0, 0.0, 1.0]);
        // x = (1, 2, 3)
        s.b[..3].copy_from_slice(&[7.0, 3.0, 6.0]);
        assert!(s.solve());
        for (i, want) in [1.0, 2.0, 3.0].iter().enumerate() {
            assert!((s.b[i] - want).abs() < 1e-14);
        }
    }

    #[test]
    fn detects_singular() {
        let mut s = SmallSystem::new(2);
        s.a[0][..2].copy_from_slice(&[1.0, 2.0]);
        s.a[1][..2].copy_from_slice(&[2.0, 4.0]);
        s.b[..2].copy_from_slice(&[1.0, 2.0]);
        assert!(!s.solve());
    }
}
