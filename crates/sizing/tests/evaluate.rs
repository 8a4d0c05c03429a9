//! One design from one staging state: targeting and the entry-mass loop converge, and the
//! result is consistent with the mass model.

mod common;
use common::coarse_map as map;

use absrp_sizing::design::*;
use absrp_sizing::evaluate::*;
use absrp_traj::atmosphere::{Atmosphere, LayeredExponential};

use common::staging;

/// ABSRP-Only slender (Table 10 design) from a lofted Mach 4.6 state near the one the GA
/// picks for it (13 km, 1130 m/s, +2.5°).
#[test]
fn absrp_only_targets_stored_oxidizer_and_converges_mass() {
    let atm = LayeredExponential::mars_mean();
    let setup = Setup::thesis(&atm);
    let d = Design::thesis_table10(Architecture::AbsrpOnly, AeroshellKind::Slender);
    let st = Staging {
        altitude_m: 13e3,
        speed_m_s: 1130.0,
        gamma_rad: 2.5f64.to_radians(),
        ..staging()
    };
    let ev = evaluate(
        &setup,
        Architecture::AbsrpOnly,
        AeroshellKind::Slender,
        &d,
        Some(map(12.0)),
        &st,
    )
    .unwrap();
    assert!(ev.feasible, "{}", ev.reason);
    // stored oxidizer equals what the impulsive burn needs (O/F 12 share of its propellant)
    let needed = ev.impulsive_m_prop_kg * 12.0 / 13.0;
    assert!(
        (ev.oxidizer_stored_kg - needed).abs() <= 2e-3 * needed.max(1.0),
        "{} vs {needed}",
        ev.oxidizer_stored_kg
    );
    assert!((ev.mass.entry_mass_kg - 70e3 - ev.propellant_kg).abs() < 1e-6);
    assert!(
        ev.mass.payload_fraction > 0.05 && ev.mass.payload_fraction < 0.3,
        "{}",
        ev.mass.payload_fraction
    );
    assert!(ev.mass_iterations < 30);
}

#[test]
fn rocket_architectures_evaluate_and_validate_ranges() {
    let atm = LayeredExponential::mars_mean();
    let setup = Setup::thesis(&atm);
    for arch in [Architecture::RocketOnly, Architecture::RocketImpulsive] {
        let d = Design::thesis_table10(arch, AeroshellKind::Blunt);
        let m = (arch != Architecture::RocketOnly).then(|| map(12.0));
        let ev = evaluate(&setup, arch, AeroshellKind::Blunt, &d, m, &staging()).unwrap();
        assert!(ev.feasible, "{arch:?}: {}", ev.reason);
        assert!(ev.impulsive_m_prop_kg > 0.0 && ev.propellant_kg >= ev.impulsive_m_prop_kg);
    }
    let mut bad = Design::thesis_table10(Architecture::RocketOnly, AeroshellKind::Blunt);
    bad.descent_thrust_n = 3e6;
    // outside Table 10 (the sensitivity study goes there) but physical
    assert!(bad
        .validate(Architecture::RocketOnly)
        .unwrap_err()
        .to_string()
        .contains("descent_thrust_n"));
    bad.descent_thrust_n = -1.0;
    let e = evaluate(
        &setup,
        Architecture::RocketOnly,
        AeroshellKind::Blunt,
        &bad,
        None,
        &staging(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("descent_thrust_n"), "{e}");
    let mut area = Design::thesis_table10(Architecture::AbsrpOnly, AeroshellKind::Blunt);
    area.inlet_area_m2 = 60.0;
    assert!(area
        .validate(Architecture::AbsrpOnly)
        .unwrap_err()
        .to_string()
        .contains("85 %"));
}

/// Staging map: every node equals a direct evaluation, interpolation returns node values at
/// nodes, and states that cannot be stopped are flagged with a reason.
#[test]
fn staging_map_nodes_and_interpolation() {
    use absrp_sizing::staging::{StagingGrid, StagingMap};
    let atm = LayeredExponential::mars_mean();
    let setup = Setup::thesis(&atm);
    let d = Design::thesis_table10(Architecture::RocketOnly, AeroshellKind::Blunt);
    let grid = StagingGrid {
        altitude_m: vec![500.0, 6e3, 12e3],
        speed_m_s: vec![400.0, 900.0, 1400.0],
        gamma_rad: vec![-30f64.to_radians(), 0.0],
    };
    let heading = std::f64::consts::FRAC_PI_2;
    let sm = StagingMap::build(
        &setup,
        Architecture::RocketOnly,
        AeroshellKind::Blunt,
        &d,
        None,
        grid.clone(),
        heading,
    )
    .unwrap();
    assert_eq!(sm.propellant_kg.len(), 18);
    assert!(
        sm.feasible_states > 0 && sm.feasible_states < 18,
        "some states feasible, some not: {}",
        sm.feasible_states
    );
    for (n, (p, r)) in sm.propellant_kg.iter().zip(&sm.reasons).enumerate() {
        assert_eq!(p.is_finite(), r.is_empty(), "state {n}: {p} {r}");
    }
    // a node equals the direct evaluation
    let st = Staging {
        altitude_m: 12e3,
        speed_m_s: 900.0,
        gamma_rad: 0.0,
        heading_rad: heading,
        latitude_rad: 0.0,
        longitude_rad: 0.0,
        heat_load_j_cm2: 0.0,
        q_max_pa: 0.0,
    };
    let ev = evaluate(
        &setup,
        Architecture::RocketOnly,
        AeroshellKind::Blunt,
        &d,
        None,
        &st,
    )
    .unwrap();
    let at = sm.propellant_at(12e3, 900.0, 0.0).unwrap();
    assert!(
        (at - ev.propellant_kg).abs() < 1e-9 * ev.propellant_kg,
        "{at} vs {}",
        ev.propellant_kg
    );
    assert!(
        sm.propellant_at(25e3, 900.0, 0.0).is_none(),
        "outside the grid"
    );
    assert_eq!(
        sm.absrp_thrust_at(12e3, 900.0, 0.0),
        Some(ev.absrp_max_thrust_n),
        "the map carries the flown ABSRP thrust (none for Rocket-Only)"
    );
    assert_eq!(ev.absrp_max_thrust_n, 0.0);
}

/// The GA: same seed, same result with one thread or many; the best never gets worse
/// (elitism); a Rocket-Only blunt design lands a positive payload.
#[test]
fn hypersonic_ga_is_deterministic_and_elitist() {
    use absrp_sizing::hypersonic::{optimise, EntryState, GaSettings};
    use absrp_sizing::staging::{StagingGrid, StagingMap};
    let atm = LayeredExponential::mars_mean();
    let setup = Setup::thesis(&atm);
    let d = Design::thesis_table10(Architecture::RocketOnly, AeroshellKind::Blunt);
    let grid = StagingGrid {
        altitude_m: vec![3e3, 8e3, 13e3, 18e3],
        speed_m_s: vec![500.0, 900.0, 1300.0, 1700.0],
        gamma_rad: vec![-30f64.to_radians(), -10f64.to_radians(), 5f64.to_radians()],
    };
    let heading = std::f64::consts::FRAC_PI_2;
    let sm = StagingMap::build(
        &setup,
        Architecture::RocketOnly,
        AeroshellKind::Blunt,
        &d,
        None,
        grid,
        heading,
    )
    .unwrap();
    let ga = GaSettings {
        population: 8,
        generations: 4,
        seed: 7,
        ..GaSettings::default()
    };
    let thrusts = [d.descent_thrust_n, d.impulsive_thrust_n];
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            optimise(
                &setup,
                AeroshellKind::Blunt,
                &sm,
                &EntryState::thesis(),
                &thrusts,
                &ga,
            )
            .unwrap()
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a, b, "same seed, same result on 1 and 2 threads");
    assert!(
        a.history.windows(2).all(|w| w[1] >= w[0]),
        "elitism: {:?}",
        a.history
    );
    assert!(
        a.best.feasible && a.best.payload_fraction > 0.2,
        "{:?}",
        a.best
    );
    assert_eq!(a.evaluations, 32);
    let other = optimise(
        &setup,
        AeroshellKind::Blunt,
        &sm,
        &EntryState::thesis(),
        &thrusts,
        &GaSettings { seed: 8, ..ga },
    )
    .unwrap();
    assert!(
        other.population != a.population,
        "a different seed explores differently"
    );
}

/// Fixed entry mass (the convergence the thesis could not afford): the vehicle enters at the
/// set mass whatever its propellant, and the dry mass is what is left. A subsonic-impulsive
/// limit starts the burn at Mach ≤ 1 and reports the altitude the burn would really need.
#[test]
fn fixed_entry_mass_and_subsonic_impulsive_limit() {
    let atm = LayeredExponential::mars_mean();
    let d = Design::thesis_table10(Architecture::RocketImpulsive, AeroshellKind::Slender);
    // a lofted Mach 3.6 state the slender GA stages from
    let st = Staging {
        altitude_m: 6100.0,
        speed_m_s: 820.0,
        gamma_rad: 5.8f64.to_radians(),
        ..staging()
    };
    let setup = Setup {
        entry_mass_kg: Some(80e3),
        ..Setup::thesis(&atm)
    };
    let ev = evaluate(
        &setup,
        Architecture::RocketImpulsive,
        AeroshellKind::Slender,
        &d,
        Some(map(12.0)),
        &st,
    )
    .unwrap();
    assert!(ev.feasible, "{}", ev.reason);
    assert!(
        (ev.mass.entry_mass_kg - 80e3).abs() < 1e-6,
        "{}",
        ev.mass.entry_mass_kg
    );
    assert_eq!(ev.mass_iterations, 1);
    let sub = Setup {
        max_impulsive_mach: Some(1.0),
        ..Setup::thesis(&atm)
    };
    let free = evaluate(
        &Setup::thesis(&atm),
        Architecture::RocketImpulsive,
        AeroshellKind::Slender,
        &d,
        Some(map(12.0)),
        &st,
    )
    .unwrap();
    let ev = evaluate(
        &sub,
        Architecture::RocketImpulsive,
        AeroshellKind::Slender,
        &d,
        Some(map(12.0)),
        &st,
    )
    .unwrap();
    assert!(ev.feasible, "{}", ev.reason);
    let a = atm.state(ev.impulsive_start_altitude_m).sound_speed_m_s;
    assert!(ev.impulsive_start_speed_m_s / a <= 1.0 + 1e-9);
    // a constraint cannot beat the unconstrained optimum (0.1 % of dry mass: the mass-loop
    // tolerance)
    assert!(
        ev.propellant_kg >= free.propellant_kg - 70.0,
        "{} vs {}",
        ev.propellant_kg,
        free.propellant_kg
    );
    assert!(ev.impulsive_altitude_needed_m > 0.0 && ev.impulsive_altitude_needed_m.is_finite());
}

/// The entry path floor: a staging point after the path dipped below
/// `min_entry_altitude_m` is not a design. The sized Rocket-Only blunt profile dips to ~2.8 km
/// at Mach 8.3 and climbs back to stage at ~5.3 km; with a 4 km floor it keeps no candidate
/// (it passes no staging state before the dip) and no staging state of an earlier mass
/// iteration either.
#[test]
fn entry_path_floor_excludes_staging_after_a_dip() {
    use absrp_sizing::hypersonic::{fly_entry, fly_member, EntryState};
    use absrp_sizing::staging::{StagingGrid, StagingMap};
    let atm = LayeredExponential::mars_mean();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/config/fly_rocket_only.toml"
    ))
    .unwrap();
    let bank = absrp_traj::MissionConfig::from_toml(&text).unwrap().phases[0]
        .bank_deg
        .clone()
        .unwrap();
    let d = Design::thesis_table10(Architecture::RocketOnly, AeroshellKind::Blunt);
    let grid = StagingGrid {
        altitude_m: vec![2e3, 5e3, 8e3, 11e3, 14e3],
        speed_m_s: vec![300.0, 700.0, 1100.0, 1500.0, 1900.0],
        gamma_rad: [-40.0f64, -20.0, 0.0, 10.0].map(f64::to_radians).to_vec(),
    };
    let base = Setup::flown(&atm);
    let sm = StagingMap::build(
        &base,
        Architecture::RocketOnly,
        AeroshellKind::Blunt,
        &d,
        None,
        grid,
        std::f64::consts::FRAC_PI_2,
    )
    .unwrap();
    let thrusts = [d.descent_thrust_n, d.impulsive_thrust_n];
    let member = |floor: f64| {
        let setup = Setup {
            min_entry_altitude_m: floor,
            ..base.clone()
        };
        fly_member(
            &setup,
            AeroshellKind::Blunt,
            &sm,
            &EntryState::thesis(),
            &bank,
            &thrusts,
            3,
        )
        .unwrap()
    };
    let free = member(0.0);
    let tr = fly_entry(
        &base,
        AeroshellKind::Blunt,
        &EntryState::thesis(),
        &bank,
        88e3,
    )
    .unwrap();
    // the lowest point before the free design's staging
    let dip = tr
        .samples
        .iter()
        .filter(|s| s.t_s < free.staging_t_s)
        .min_by(|a, b| a.altitude_m.total_cmp(&b.altitude_m))
        .unwrap();
    println!(
        "dip {:.0} m at Mach {:.2}, t = {:.1} s; free staging {:.0} m at t = {:.1} s",
        dip.altitude_m, dip.mach, dip.t_s, free.staging_altitude_m, free.staging_t_s
    );
    assert!(dip.altitude_m < 4000.0, "the profile dips below the floor");
    assert!(
        free.feasible && free.staging_t_s > dip.t_s,
        "without a floor it stages after the dip"
    );
    let floored = member(4000.0);
    let times: Vec<f64> = std::iter::once(floored.staging_t_s)
        .chain(floored.alternatives.iter().map(|a| a.staging_t_s))
        .filter(|t| t.is_finite())
        .collect();
    println!(
        "with the 4 km floor: {:?}, payload {:.3}",
        times, floored.payload_fraction
    );
    assert!(times.is_empty(), "{times:?}");
    assert!(!floored.feasible && floored.staging.is_none());
    assert!(floored.payload_fraction < free.payload_fraction);
}
