use absrp_propmap::*;
fn main() {
    let db = absrp_thermo::ThermoDb::embedded();
    let mut cfg = MapConfig::default();
    if std::env::args().nth(1).as_deref() == Some("one") {
        cfg.propellant.of = vec![4.0];
    }
    let t0 = std::time::Instant::now();
    let maps = generate(&db, &cfg, &|_, _| {}).unwrap();
    println!(
        "generated {} maps in {:.2} s",
        maps.len(),
        t0.elapsed().as_secs_f64()
    );
    for m in &maps {
        let s = &m.header.stats;
        println!("OF {} {:?}: points {} failures {} rt p {:.2e} rms {:.2e} mdot {:.2e} uncovered {}/{} {:?}",
            m.of_ratio(), m.model(), s.points_solved, s.failures, s.roundtrip_p_exp_max_rel, s.roundtrip_p_exp_rms_rel, s.roundtrip_mdot_max_rel, s.roundtrip_uncovered, s.roundtrip_nodes, s.failure_examples.first());
    }
    let m = maps
        .iter()
        .find(|m| m.of_ratio() == 4.0 && m.model() == MapModel::Cp)
        .unwrap();
    for pc in [1e3, 1e4, 1e5, 1e6, 2e6] {
        let pt = m.p_throat_pa(pc).unwrap();
        println!(
            "pc {pc:e}: pt {pt:.4e} choke {:.3} isp(pc/1e3) {:?} isp(pc/10) {:?}",
            m.mdot_per_area_choke(pc).unwrap(),
            m.isp_s(pc, pc / 1e3).ok(),
            m.isp_s(pc, pc / 10.0).ok()
        );
    }
}
