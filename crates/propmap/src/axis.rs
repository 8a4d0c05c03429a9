//! Uniform axes in the logarithm of a quantity, with O(1) cell location.

use serde::{Deserialize, Serialize};

/// n nodes x_k = start + k·step of a log-uniform axis (x = ln of the quantity).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogAxis {
    /// ln of the first node.
    pub start: f64,
    /// Spacing in ln (> 0).
    pub step: f64,
    pub n: usize,
}

impl LogAxis {
    /// From the quantity's first and last node values (both > 0, increasing).
    pub fn between(first: f64, last: f64, n: usize) -> Self {
        let (a, b) = (first.ln(), last.ln());
        Self {
            start: a,
            step: (b - a) / (n - 1) as f64,
            n,
        }
    }
    pub fn ln_at(&self, k: usize) -> f64 {
        self.start + self.step * k as f64
    }
    pub fn value_at(&self, k: usize) -> f64 {
        self.ln_at(k).exp()
    }
    pub fn ln_end(&self) -> f64 {
        self.ln_at(self.n - 1)
    }
    /// Cell index and fraction for ln-coordinate `x`, clamped to the axis; the flag is true
    /// when `x` lay outside (beyond a relative tolerance of 1e-9 of a cell).
    #[inline]
    pub fn locate(&self, x: f64) -> (usize, f64, bool) {
        let u = (x - self.start) / self.step;
        let last = (self.n - 1) as f64;
        let tol = 1e-9;
        let outside = !(u >= -tol && u <= last + tol);
        let u = u.clamp(0.0, last);
        let i = (u as usize).min(self.n - 2);
        (i, u - i as f64, outside)
    }
}

/// Flux coordinate of the inverted table: w = -ln(1 - sqrt(1 - φ)) for the normalised mass
/// flux φ = (ṁ/A)/(ṁ/A)_choke in (0, 1]. Near the throat P_exp(φ) has a square-root
/// singularity (ṁ/A is stationary there), which w makes linear (w ≈ sqrt(1 - φ)); far from it
/// w ≈ ln 2 - ln φ, a log axis. w = 0 at the throat and grows with expansion.
#[inline]
pub fn flux_coordinate(phi: f64) -> f64 {
    // round-off of φ at the throat (1 - 1e-16) would become w ~ 1e-8 through the root
    let d = 1.0 - phi.min(1.0);
    let s = if d < 1e-13 { 0.0 } else { d.sqrt() };
    -(1.0 - s).ln()
}

/// Uniform axis u = w / w_max(P_comb) in [0, 1] of the inverted table: each row is normalised
/// to its own supersonic range (u = 0 at the throat, u = 1 at the row's deepest expansion), so
/// every row covers the whole axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluxAxis {
    pub n: usize,
}

impl FluxAxis {
    pub fn new(n: usize) -> Self {
        Self { n }
    }
    pub fn step(&self) -> f64 {
        1.0 / (self.n - 1) as f64
    }
    pub fn u_at(&self, k: usize) -> f64 {
        self.step() * k as f64
    }
    /// Cell index, fraction and out-of-range flag for coordinate `u`.
    #[inline]
    pub fn locate(&self, u: f64) -> (usize, f64, bool) {
        let x = u / self.step();
        let last = (self.n - 1) as f64;
        let outside = !(x >= -1e-9 && x <= last + 1e-9);
        let x = x.clamp(0.0, last);
        let i = (x as usize).min(self.n - 2);
        (i, x - i as f64, outside)
    }
}
