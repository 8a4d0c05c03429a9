//! The thesis's kinetics findings (§2.4.2–2.4.3) with the rebuilt mechanism: what is
//! reproduced is asserted; where the model differs it is printed with the measured gap
//! (see the kinetics crate docs: the magnesium steps run at the hard-sphere collision limit,
//! an upper bound, so the model ignites and burns faster than the thesis's rate set).

use absrp_jobs::kinetics::{compressed_oxidizer, TrajectoryPoint};
use absrp_kinetics::{burn_time, ignition, Feed, Magnesium, Mechanism, StudyOptions};
use absrp_thermo::ThermoDb;
use rayon::prelude::*;

fn points() -> Vec<TrajectoryPoint> {
    // data/config/kinetics_fig22.toml (thesis Table 2; Mach 2 and 3 interpolated)
    [
        (1.0, 430.0, 236.7),
        (2.0, 344.0, 231.6),
        (3.0, 275.0, 226.4),
        (4.0, 220.0, 221.3),
    ]
    .iter()
    .map(|&(mach, p_pa, t_k)| TrajectoryPoint {
        label: format!("M{mach}"),
        mach,
        p_pa,
        t_k,
        source: String::new(),
    })
    .collect()
}

/// log10 delay (None = not ignited) on a PR × preheat grid.
fn grid(
    mech: &Mechanism,
    db: &ThermoDb,
    pt: &TrajectoryPoint,
    mg: Magnesium,
    prs: &[f64],
    alphas: &[f64],
) -> Vec<Vec<Option<f64>>> {
    prs.par_iter()
        .map(|&pr| {
            alphas
                .iter()
                .map(|&a| {
                    let (p, t_ox) = compressed_oxidizer(pt, 1.3, pr);
                    let t_f = 298.15 + a * (t_ox - 298.15);
                    let feed = Feed {
                        of_ratio: 4.0,
                        p_pa: p,
                        t_oxidizer_k: t_ox,
                        t_fuel_k: t_f,
                        magnesium: mg,
                    };
                    ignition(mech, db, &feed, &StudyOptions::default())
                        .unwrap()
                        .delay_s()
                        .map(f64::log10)
                })
                .collect()
        })
        .collect()
}

#[test]
fn thesis_kinetics_findings() {
    let db = ThermoDb::embedded();
    let mech = Mechanism::mg_co2().unwrap();
    let prs: Vec<f64> = (0..13).map(|k| 10f64.powf(k as f64 / 6.0)).collect();
    let alphas = [0.0, 0.25, 0.5, 0.75, 1.0];
    let pts = points();
    println!("ignition (O/F 4, cap 0.1 s): runs ignited / lowest igniting pressure ratio");
    let mut min_pr = std::collections::HashMap::new();
    let mut g_m3 = Vec::new();
    for pt in &pts {
        for mg in [Magnesium::Gas, Magnesium::Solid] {
            let g = grid(&mech, &db, pt, mg, &prs, &alphas);
            let n = g.iter().flatten().filter(|v| v.is_some()).count();
            let lo = prs
                .iter()
                .zip(&g)
                .find(|(_, row)| row.iter().any(|v| v.is_some()))
                .map(|(p, _)| *p);
            let thesis = match (mg, pt.mach as i32) {
                (Magnesium::Solid, _) => "never",
                (Magnesium::Gas, 1 | 2) => "never",
                _ => "ignites with enough compression",
            };
            println!(
                "  {} Mg({:?}): {n:>2}/{} ignited, lowest PR {:?}   thesis: {thesis}",
                pt.label,
                mg,
                prs.len() * alphas.len(),
                lo
            );
            min_pr.insert((pt.label.clone(), format!("{mg:?}")), lo);
            if pt.mach == 3.0 && mg == Magnesium::Gas {
                g_m3 = g;
            }
        }
    }
    // reproduced: Mach 1 never ignites, Mg(s) never ignites at Mach 1-3
    assert_eq!(min_pr[&("M1".into(), "Gas".into())], None);
    for m in ["M1", "M2", "M3"] {
        assert_eq!(min_pr[&(m.into(), "Solid".into())], None, "{m} Mg(s)");
    }
    // reproduced: Mach 3 Mg(g) needs compression; Mach 4 ignites at lower compression
    let m3 = min_pr[&("M3".into(), "Gas".into())].expect("Mach 3 Mg(g) ignites at PR 100");
    let m4 = min_pr[&("M4".into(), "Gas".into())].expect("Mach 4 Mg(g) ignites");
    assert!(m3 > 1.0 && m4 < m3, "M3 {m3}, M4 {m4}");
    // reproduced: delay more sensitive to pressure ratio than to preheat (Mach 3, Mg(g))
    let span = |v: Vec<f64>| {
        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    let top = prs.len() - 1;
    let across_alpha = span(g_m3[top].iter().map(|v| v.unwrap()).collect());
    let across_pr = span(g_m3.iter().map(|row| row[4].unwrap_or(-1.0)).collect());
    println!("  Mach 3 Mg(g): log10 delay spans {across_pr:.2} over PR 1-100 (preheat 1), {across_alpha:.2} over preheat 0-1 (PR 100)");
    assert!(across_pr > 3.0 * across_alpha);

    // burning time (Mg(s), O/F 4, 4e-3..4 atm)
    let ps: Vec<f64> = (0..9)
        .map(|k| 405.3 * 10f64.powf(k as f64 * 3.0 / 8.0))
        .collect();
    println!("burning time, ms (Mg(s), O/F 4) at 4e-3 ... 4 atm:");
    for (t, thesis_ms) in [(3000.0, "< 1"), (2500.0, "< 2"), (2029.0, "15-25")] {
        let b: Vec<f64> = ps
            .par_iter()
            .map(|&p| {
                burn_time(
                    &mech,
                    &db,
                    t,
                    p,
                    4.0,
                    Magnesium::Solid,
                    &StudyOptions::default(),
                )
                .unwrap()
                .burn_time_s
                .expect("burns out within the cap")
                    * 1e3
            })
            .collect();
        let max = b.iter().cloned().fold(0.0, f64::max);
        println!(
            "  {t:.0} K: {}   max {max:.3e} ms   thesis: {thesis_ms} ms",
            b.iter()
                .map(|v| format!("{v:.2e}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        if t >= 2500.0 {
            assert!(max < if t >= 3000.0 { 1.0 } else { 2.0 });
        }
        // burning time falls with pressure over the range (Fig 23 trend)
        assert!(b[b.len() - 1] < b[0]);
    }
}
