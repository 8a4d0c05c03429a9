//! Embed a trajectory in Rust: a 70 t blunt lander enters at 125 km and 4 km/s, glides with
//! full lift up to Mach 5, brakes on a 1 MN rocket to Mach 1.5, coasts, and lands on the
//! same rocket with the closed-loop fuel-optimal guidance, ignited at the latest state of the
//! coast from which a full-thrust burn stops it (what `absrp-sweep fly` does with `[landing]`):
//! `cargo run --release -p absrp-traj --example entry_and_landing`.
use absrp_traj::landing::{latest_ignition, state_of_sample, GravityTurn};
use absrp_traj::{
    fly_landing, Aeroshell, BankProfile, Flight, Initial, LandingEngine, LandingOptions, Phase,
    Planet, Propulsion, Settings, Stop, TableAtmosphere,
};

fn main() -> Result<(), absrp_traj::TrajError> {
    let atmosphere = TableAtmosphere::mars_gram_mean();
    let flight = Flight {
        planet: Planet::mars(),
        atmosphere: &atmosphere,
        aeroshell: Aeroshell::blunt_10m(),
        settings: Settings::default(),
    };
    let entry = Initial {
        altitude_m: 125e3,
        latitude_rad: 0.0,
        longitude_rad: 0.0,
        speed_m_s: 4000.0,
        gamma_rad: (-14.5f64).to_radians(),
        heading_rad: 90f64.to_radians(),
        mass_kg: 70e3,
    };
    // full lift up on the sizing GA's 12 Mach nodes
    let lift_up = BankProfile::new(
        absrp_traj::vehicle::DEFAULT_MACH_NODES.to_vec(),
        vec![0.0; absrp_traj::vehicle::DEFAULT_MACH_NODES.len()],
    )?;
    let phases = [
        Phase {
            name: "hypersonic".into(),
            propulsion: Propulsion::None,
            bank: Some(lift_up),
            stops: vec![Stop::MachBelow(5.0)],
        },
        Phase {
            name: "rocket descent".into(),
            propulsion: Propulsion::Rocket {
                thrust_n: 1e6,
                isp_s: 370.0,
            },
            bank: None,
            stops: vec![Stop::MachBelow(1.5), Stop::AltitudeBelow(3000.0)],
        },
        Phase {
            name: "coast".into(),
            propulsion: Propulsion::None,
            bank: None,
            stops: vec![Stop::SpeedBelow(1.0)],
        },
    ];
    let descent = flight.fly(&entry, &phases, 3000.0)?;
    for e in &descent.events {
        println!("{:>7.1} s  {} ended: {}", e.t_s, e.phase_name, e.what);
    }
    let engine = LandingEngine::rocket(1e6, 370.0, 0.4)?;
    let opts = LandingOptions::default();
    // ignition: the latest coast sample from which a gravity turn inside the guidance's thrust
    // margin stops the vehicle
    let coast: Vec<usize> = (0..descent.samples.len())
        .filter(|&k| descent.samples[k].phase == 2)
        .collect();
    let turn = GravityTurn {
        engine: &engine,
        thrust_fraction: opts.thrust_margin,
        respect_storage: false,
        t_max_s: 600.0,
    };
    let Some((k, _)) = latest_ignition(&flight, &descent, &coast, &turn, 0.0)? else {
        println!("no state of the coast lets the rocket stop the vehicle");
        return Ok(());
    };
    let ignition = &descent.samples[k];
    let landing = fly_landing(
        &flight,
        &state_of_sample(&flight, ignition),
        ignition.t_s,
        &engine,
        20e3,
        &opts,
        600.0,
    )?;
    println!(
        "landing from {:.0} m at Mach {:.2}: {} after {:.1} s, {:.0} kg of propellant, touchdown {:.2} m/s down, {:.2} m/s across",
        landing.start_altitude_m,
        landing.start_mach,
        if landing.landed { "landed" } else { "did not land" },
        landing.duration_s,
        landing.propellant_kg,
        landing.touchdown_vertical_m_s,
        landing.touchdown_horizontal_m_s
    );
    Ok(())
}
