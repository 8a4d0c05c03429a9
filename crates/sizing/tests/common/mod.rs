//! Shared fixtures of the sizing tests.

use absrp_sizing::evaluate::Staging;
use std::sync::Arc;

/// A coarse mean-model propulsion map at one O/F (28 × 32 × 48 grid: seconds to generate,
/// fine enough for the sizing tests' trajectories).
#[allow(dead_code)] // not every test file that includes `common` flies an ABSRP engine
pub fn coarse_map(of: f64) -> Arc<absrp_propmap::PropMap> {
    let db = absrp_thermo::ThermoDb::embedded();
    let mut mc = absrp_propmap::MapConfig::default();
    mc.propellant.of = vec![of];
    mc.propellant.models = vec![absrp_propmap::MapModel::Mean];
    mc.grid.n_p_comb = 28;
    mc.grid.n_p_exp = 32;
    mc.grid.n_mdot = 48;
    Arc::new(
        absrp_propmap::generate(&db, &mc, &|_, _| {})
            .unwrap()
            .remove(0),
    )
}

/// A Mach 5 staging state of the blunt 70 t vehicle flown lift-up from 125 km, 4 km/s, −14.5°
/// (this toolkit's entry, rounded).
pub fn staging() -> Staging {
    Staging {
        altitude_m: 8275.0,
        speed_m_s: 1117.0,
        gamma_rad: 2.0f64.to_radians(),
        heading_rad: std::f64::consts::FRAC_PI_2,
        latitude_rad: 0.0,
        longitude_rad: 0.3,
        heat_load_j_cm2: 2100.0,
        q_max_pa: 28_484.0,
    }
}
