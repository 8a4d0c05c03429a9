//! Generate one propulsion map in memory, save it, read it back and look up the engine's
//! performance at a few combustion and expansion pressures:
//! `cargo run --release -p absrp-propmap --example lookup`.
use absrp_propmap::{generate_one, MapModel, PropMap};
use absrp_thermo::ThermoDb;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let db = ThermoDb::embedded();
    // O/F 4 with the mean of the constant-pressure and constant-volume chambers (thesis §2.6.3)
    let map = generate_one(&db, 4.0, MapModel::Mean)?;
    let path = std::env::temp_dir().join("absrp_example_of4_mean.map");
    std::fs::write(&path, map.to_bytes()?)?;
    let map = PropMap::open(&path)?;
    let (lo, hi) = map.p_comb_range_pa();
    println!("O/F {} map, P_comb {lo:.0}-{hi:.0} Pa", map.of_ratio());
    for p_comb in [1e4, 1e5, 1e6] {
        let p_throat = map.p_throat_pa(p_comb)?;
        for p_exp in [p_throat / 10.0, p_throat / 100.0] {
            let isp = map.isp_s(p_comb, p_exp)?;
            let flux = map.mdot_per_area(p_comb, p_exp)?;
            // the inverse lookup recovers the expansion pressure from the mass flux
            let back = map.p_exp_pa(p_comb, flux)?;
            println!(
                "P_comb {p_comb:>9.0} Pa  P_exp {p_exp:>9.1} Pa  I_SP {isp:6.1} s  \
                 mdot/A {flux:8.3} kg/(m2 s)  P_exp from mdot/A {back:9.1} Pa"
            );
        }
    }
    let _ = std::fs::remove_file(&path);
    Ok(())
}
