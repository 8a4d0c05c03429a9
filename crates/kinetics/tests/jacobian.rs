//! The exact Jacobian (Eq K8) against central finite differences of the right-hand side,
//! over random states at constant pressure and constant volume.

use absrp_kinetics::reactor::Work;
use absrp_kinetics::{Mechanism, Reactor, ReactorKind};
use nalgebra::DMatrix;
use proptest::prelude::*;

fn check(kind: ReactorKind, t: f64, n: &[f64]) -> Result<(), TestCaseError> {
    let mech = Mechanism::mg_co2().unwrap();
    let r = Reactor::new(&mech, kind, t, n).unwrap();
    let y = Reactor::state(t, n);
    let dim = y.len();
    let mut w = Work::new(&mech);
    let mut f = vec![0.0; dim];
    let mut jac = DMatrix::zeros(dim, dim);
    r.rhs_jacobian(&y, &mut f, &mut jac, &mut w);
    let mut f_plain = vec![0.0; dim];
    r.rhs(&y, &mut f_plain, &mut w);
    for i in 0..dim {
        prop_assert!((f[i] - f_plain[i]).abs() <= 1e-12 * f[i].abs().max(1e-300));
    }
    let mut fp = vec![0.0; dim];
    let mut fm = vec![0.0; dim];
    for j in 0..dim {
        let h = if j == 0 {
            1e-6 * t
        } else {
            1e-6 * y[j].abs().max(1e-8)
        };
        let mut yp = y.clone();
        let mut ym = y.clone();
        yp[j] += h;
        ym[j] -= h;
        r.rhs(&yp, &mut fp, &mut w);
        r.rhs(&ym, &mut fm, &mut w);
        for i in 0..dim {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            // scale: the largest entry of row i times the column's magnitude
            let row_scale = (0..dim)
                .map(|k| (jac[(i, k)] * y[k].abs().max(1e-8)).abs())
                .fold(0.0, f64::max)
                / y[j].abs().max(1e-8);
            let err = (jac[(i, j)] - fd).abs();
            prop_assert!(
                err <= 2e-5 * jac[(i, j)].abs().max(fd.abs()) + 1e-7 * row_scale,
                "J[{i},{j}] = {:.6e}, finite difference {:.6e} (T {t:.0} K)",
                jac[(i, j)],
                fd
            );
        }
    }
    Ok(())
}

fn amounts() -> impl Strategy<Value = Vec<f64>> {
    // CO2, CO, O, O2, C, Mg, MgO, MgO(L): log-uniform amounts, mol/kg
    prop::collection::vec(-8.0f64..1.3, 8).prop_map(|v| v.iter().map(|e| 10f64.powf(*e)).collect())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]
    #[test]
    fn jacobian_matches_finite_differences_constant_pressure(
        t in 600.0f64..4000.0, lp in 3.0f64..6.7, n in amounts()
    ) {
        check(ReactorKind::ConstantPressure { p_pa: 10f64.powf(lp) }, t, &n)?;
    }

    #[test]
    fn jacobian_matches_finite_differences_constant_volume(
        t in 600.0f64..4000.0, lv in -1.0f64..2.0, n in amounts()
    ) {
        check(ReactorKind::ConstantVolume { v_m3_kg: 10f64.powf(lv) }, t, &n)?;
    }
}
