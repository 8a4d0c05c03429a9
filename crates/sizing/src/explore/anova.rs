//! Variance decomposition of a metric over a full factorial (functional ANOVA): on a full
//! factorial with every level combination once, the sample means per level are the exact
//! conditional expectations, so the main-effect and total shares are exact, not estimates.

/// Shares of a metric's variance per factor.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Anova {
    /// Variance of the metric over the factorial.
    pub variance: f64,
    /// Main-effect share S_i = Var(E[Y | X_i]) / Var(Y), per factor.
    pub main: Vec<f64>,
    /// Total share T_i = E[Var(Y | X_~i)] / Var(Y) (main effect and every interaction of
    /// factor i), per factor.
    pub total: Vec<f64>,
    /// The share of all interactions, 1 − Σ S_i, so that Σ S_i + interactions = 1.
    pub interactions: f64,
}

/// Decompose `y`, the metric on a full factorial with `dims[i]` levels of factor i stored in
/// row-major order (the last factor varies fastest). None when the lengths disagree or the
/// metric has a non-finite value. A constant metric has every share 0.
pub fn anova(y: &[f64], dims: &[usize]) -> Option<Anova> {
    let n: usize = dims.iter().product();
    if n == 0 || y.len() != n || y.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mean = y.iter().sum::<f64>() / n as f64;
    let variance = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
    let m = dims.len();
    let mut main = vec![0.0; m];
    let mut total = vec![0.0; m];
    for i in 0..m {
        let d = dims[i];
        let stride: usize = dims[i + 1..].iter().product();
        // main effect: the variance of the level means
        let mut level_sum = vec![0.0; d];
        for (k, v) in y.iter().enumerate() {
            level_sum[(k / stride) % d] += v;
        }
        let per_level = (n / d) as f64;
        let v_main = level_sum
            .iter()
            .map(|s| (s / per_level - mean).powi(2))
            .sum::<f64>()
            / d as f64;
        // total effect: the mean variance over factor i with every other factor fixed
        let mut within = 0.0;
        let outer = n / (stride * d);
        for o in 0..outer {
            for s in 0..stride {
                let at = |l: usize| y[(o * d + l) * stride + s];
                let g_mean = (0..d).map(at).sum::<f64>() / d as f64;
                within += (0..d).map(|l| (at(l) - g_mean).powi(2)).sum::<f64>() / d as f64;
            }
        }
        let v_total = within / (outer * stride) as f64;
        if variance > 0.0 {
            main[i] = v_main / variance;
            total[i] = v_total / variance;
        }
    }
    let interactions = if variance > 0.0 {
        1.0 - main.iter().sum::<f64>()
    } else {
        0.0
    };
    Some(Anova {
        variance,
        main,
        total,
        interactions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(dims: &[usize], f: impl Fn(&[usize]) -> f64) -> Vec<f64> {
        let n: usize = dims.iter().product();
        (0..n)
            .map(|mut k| {
                let mut idx = vec![0; dims.len()];
                for i in (0..dims.len()).rev() {
                    idx[i] = k % dims[i];
                    k /= dims[i];
                }
                f(&idx)
            })
            .collect()
    }

    #[test]
    fn an_additive_function_recovers_its_shares_exactly() {
        // y = 3 a + b² + 0·c on levels 0..4, 0..3, 0..2: shares are the component variances
        let dims = [5, 4, 3];
        let y = grid(&dims, |i| 3.0 * i[0] as f64 + (i[1] as f64).powi(2));
        let var = |v: Vec<f64>| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64
        };
        let va = var((0..5).map(|a| 3.0 * a as f64).collect());
        let vb = var((0..4).map(|b| (b as f64).powi(2)).collect());
        let a = anova(&y, &dims).unwrap();
        assert!((a.main[0] - va / (va + vb)).abs() < 1e-14, "{a:?}");
        assert!((a.main[1] - vb / (va + vb)).abs() < 1e-14);
        assert!(a.main[2].abs() < 1e-14);
        for i in 0..3 {
            assert!((a.total[i] - a.main[i]).abs() < 1e-13, "additive: T = S");
        }
        assert!(a.interactions.abs() < 1e-13);
        assert!((a.main.iter().sum::<f64>() + a.interactions - 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_pure_interaction_has_no_main_effect() {
        // y = x1 x2 with x in {−1, 1}: no main effects, everything is the interaction
        let y = grid(&[2, 2], |i| {
            (2.0 * i[0] as f64 - 1.0) * (2.0 * i[1] as f64 - 1.0)
        });
        let a = anova(&y, &[2, 2]).unwrap();
        assert!(a.main.iter().all(|s| s.abs() < 1e-15), "{a:?}");
        assert!(a.total.iter().all(|t| (t - 1.0).abs() < 1e-15));
        assert!((a.interactions - 1.0).abs() < 1e-15);
    }

    #[test]
    fn total_is_main_plus_the_interaction_for_two_factors() {
        // y = a + a b on a 3 × 4 grid: T_a = S_a + S_ab and T_b = S_b + S_ab
        let y = grid(&[3, 4], |i| {
            let (a, b) = (i[0] as f64, i[1] as f64 * 0.5);
            a + a * b
        });
        let a = anova(&y, &[3, 4]).unwrap();
        let s_ab = a.interactions;
        assert!(s_ab > 0.01);
        assert!((a.total[0] - (a.main[0] + s_ab)).abs() < 1e-13, "{a:?}");
        assert!((a.total[1] - (a.main[1] + s_ab)).abs() < 1e-13);
    }

    #[test]
    fn bad_input_is_refused() {
        assert!(anova(&[1.0, 2.0], &[3]).is_none());
        assert!(anova(&[1.0, f64::NAN], &[2]).is_none());
        let c = anova(&[2.0; 6], &[2, 3]).unwrap();
        assert_eq!(c.main, vec![0.0, 0.0]);
    }
}
