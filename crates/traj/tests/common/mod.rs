//! Shared fixtures of the trajectory tests.

use absrp_traj::atmosphere::Atmosphere;
use absrp_traj::integrator::Settings;
use absrp_traj::planet::Planet;
use absrp_traj::sim::Flight;
use absrp_traj::vehicle::Aeroshell;

/// The blunt 10 m vehicle over Mars in `atm`, logged every 0.5 s.
pub fn flight(atm: &dyn Atmosphere) -> Flight<'_> {
    Flight {
        planet: Planet::mars(),
        atmosphere: atm,
        aeroshell: Aeroshell::blunt_10m(),
        settings: Settings {
            log_interval_s: 0.5,
            ..Settings::default()
        },
    }
}
